# vrg_recording: the .vrgrec container (schemas/RECORDING.md): framing, codecs, header, writer,
# reader, check and recover. The contract between the recorder and the renderer.
set(vrg_recording_sources
  record_format.cc
  recording_check.cc
  recording_header.cc
  recording_reader.cc
  recording_writer.cc
)
add_library(vrg_recording ${vrg_recording_sources})
target_link_libraries(vrg_recording PUBLIC vrg_sim nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE ZLIB::ZLIB)

if(VRG_BUILD_TESTS)
  vrg_add_test(recording_test SOURCES recording_test.cc LIBS vrg_recording)

  # The reader under AddressSanitizer + UndefinedBehaviorSanitizer on damaged inputs. It compiles
  # the reader with the few sim sources it needs, so the sanitizers see all of that code.
  add_executable(recording_fuzz_test recording_fuzz_test.cc ${vrg_recording_sources}
    ${PROJECT_SOURCE_DIR}/sim/garment_types.cc ${PROJECT_SOURCE_DIR}/sim/garment_asset.cc
    ${PROJECT_SOURCE_DIR}/sim/cloth_sim_options.cc ${PROJECT_SOURCE_DIR}/core/status.cc
    ${PROJECT_SOURCE_DIR}/core/options.cc ${PROJECT_SOURCE_DIR}/core/time.cc
    ${PROJECT_SOURCE_DIR}/core/random.cc ${PROJECT_SOURCE_DIR}/core/rigid3.cc
    ${PROJECT_SOURCE_DIR}/core/file_util.cc)
  target_include_directories(recording_fuzz_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(recording_fuzz_test PRIVATE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(recording_fuzz_test PRIVATE -fsanitize=address,undefined)
  target_link_libraries(recording_fuzz_test PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads
                        GTest::gtest_main)
  gtest_discover_tests(recording_fuzz_test DISCOVERY_TIMEOUT 60)
endif()
