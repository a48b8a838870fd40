# vrg_episodes: the one episode loop and its pilot interface, the scripted volunteer that flattens
# and folds, the episode metrics and their JSON, and top-down preview sheets.
vrg_add_library(vrg_episodes
  SOURCES episode_json.cc episode_loop.cc episode_metrics.cc preview.cc volunteer.cc
  PUBLIC vrg_cloth
  PRIVATE vrg_image)

if(VRG_BUILD_TESTS)
  vrg_add_test(episodes_test
    SOURCES episode_loop_test.cc episode_metrics_test.cc volunteer_test.cc LIBS vrg_episodes)
endif()
