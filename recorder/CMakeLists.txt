# vrg_recorder: the session loop around the simulator (episode recorder, replay, gestures, the
# session controller and queue, live episodes from device or bridge hands). Writes recordings
# through vrg_recording; live hands come from vrg_devices.
vrg_add_library(vrg_recorder
  SOURCES bridge_send.cc episode_recorder.cc gestures.cc live_episode.cc replay.cc session.cc
          session_controller.cc
  PUBLIC vrg_recording vrg_episodes vrg_devices)

if(VRG_BUILD_TESTS)
  vrg_add_test(recorder_test
    SOURCES gestures_test.cc live_episode_test.cc recorder_test.cc session_test.cc
    LIBS vrg_recorder)
  target_compile_definitions(recorder_test PRIVATE
    VRG_CAPTURES="${PROJECT_SOURCE_DIR}/tests/data/usb-captures")
endif()
