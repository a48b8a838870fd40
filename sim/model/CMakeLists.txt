# vrg_sim_model: what a recording stores about the simulation: the immutable garment asset (mesh,
# NOCS, labels) and every simulator parameter, and the mesh's exact self-intersection statistic
# (so that every stage that reads meshes can count it). Needs nothing but core and JSON.
vrg_add_library(vrg_sim_model
  SOURCES garment_types.cc garment_asset.cc cloth_sim_options.cc self_intersection.cc
  PUBLIC vrg_core nlohmann_json::nlohmann_json)

if(VRG_BUILD_TESTS)
  vrg_add_test(sim_model_test SOURCES self_intersection_test.cc LIBS vrg_sim_model)
endif()
