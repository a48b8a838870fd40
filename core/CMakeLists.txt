# vrg_core: conventions shared by every module; depends on nothing but the standard library.
# build_info_generated.h carries the git hash; regenerated at every build, rewritten only on change.
set(build_info_h ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info_generated.h)
add_custom_target(vrg_build_info
  BYPRODUCTS ${build_info_h}
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${build_info_h}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  COMMENT "Stamping the git hash"
  VERBATIM)

vrg_add_library(vrg_core
  SOURCES build_info.cc file_util.cc options.cc progress.cc random.cc rigid3.cc status.cc time.cc
  PUBLIC Threads::Threads)  # core/coroutine.h
target_include_directories(vrg_core PUBLIC ${PROJECT_SOURCE_DIR})
add_dependencies(vrg_core vrg_build_info)
set_source_files_properties(build_info.cc PROPERTIES
  INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMPILE_DEFINITIONS VRG_VERSION="${PROJECT_VERSION}")

if(VRG_BUILD_TESTS)
  vrg_add_test(core_test
    SOURCES coroutine_test.cc file_util_test.cc progress_test.cc random_test.cc rigid3_test.cc status_test.cc
            time_test.cc
    LIBS vrg_core)
endif()
