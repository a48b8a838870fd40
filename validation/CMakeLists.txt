# vrg_validation: the validation stage (tracker + GarmentTracking's metrics) on exported datasets.
add_library(vrg_validation mesh_tracker.cc tracking_eval.cc)
target_link_libraries(vrg_validation PUBLIC vrg_dataset)

if(VRG_BUILD_TESTS)
  vrg_add_test(validation_test SOURCES validation_test.cc LIBS vrg_validation)
endif()
