# vrg_recorder: the session loop around the simulator (episode recorder, replay, gestures, the
# session controller and queue). Writes recordings through vrg_recording.
add_library(vrg_recorder
  episode_recorder.cc
  gestures.cc
  replay.cc
  session.cc
  session_controller.cc
)
target_link_libraries(vrg_recorder PUBLIC vrg_recording vrg_sim)

if(VRG_BUILD_TESTS)
  vrg_add_test(recorder_test
    SOURCES gestures_test.cc recorder_test.cc session_test.cc
    LIBS vrg_recorder)
endif()
