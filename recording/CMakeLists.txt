# vrg_recording: the .vrgrec container (schemas/RECORDING.md): framing, codecs, header, writer,
# reader, check and recover. The contract between the recorder and the renderer; it needs only the
# simulation model (the garment asset and the simulator's options) that a header stores.
vrg_add_library(vrg_recording
  SOURCES record_format.cc recording_check.cc recording_header.cc recording_json.cc
          recording_reader.cc recording_writer.cc
  PUBLIC vrg_sim_model nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE ZLIB::ZLIB)

if(VRG_BUILD_TESTS)
  vrg_add_test(recording_test SOURCES recording_test.cc LIBS vrg_recording vrg_garment)
  target_compile_definitions(recording_test PRIVATE
                             VRG_GOLDEN="${PROJECT_SOURCE_DIR}/tests/data/golden")

  # The reader under AddressSanitizer + UndefinedBehaviorSanitizer on damaged inputs, compiled
  # with the sources of every library it links so that the sanitizers see all of that code.
  vrg_sources_of(recording_fuzz_sources vrg_recording)
  add_executable(recording_fuzz_test recording_fuzz_test.cc ${recording_fuzz_sources})
  target_include_directories(recording_fuzz_test PRIVATE ${PROJECT_SOURCE_DIR}
                             ${PROJECT_BINARY_DIR}/core/generated)
  add_dependencies(recording_fuzz_test vrg_build_info)
  target_compile_definitions(recording_fuzz_test PRIVATE VRG_VERSION="${PROJECT_VERSION}")
  target_compile_options(recording_fuzz_test PRIVATE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(recording_fuzz_test PRIVATE -fsanitize=address,undefined)
  target_link_libraries(recording_fuzz_test PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB
                        Threads::Threads GTest::gtest_main)
  gtest_discover_tests(recording_fuzz_test DISCOVERY_TIMEOUT 60)
endif()
