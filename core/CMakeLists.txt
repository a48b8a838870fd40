# vrg_core: conventions shared by every module; depends on nothing but the standard library.
add_library(vrg_core
  file_util.cc
  options.cc
  progress.cc
  random.cc
  rigid3.cc
  status.cc
  time.cc
)
target_include_directories(vrg_core PUBLIC ${PROJECT_SOURCE_DIR})

if(VRG_BUILD_TESTS)
  vrg_add_test(core_test
    SOURCES file_util_test.cc progress_test.cc random_test.cc rigid3_test.cc status_test.cc
            time_test.cc
    LIBS vrg_core)
endif()
