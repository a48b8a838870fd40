# vrg_validation: the validation stage (tracker + GarmentTracking's metrics) on exported datasets.
vrg_add_library(vrg_validation
                SOURCES mesh_tracker.cc metrics.cc predictions.cc report.cc samples.cc
                        trackers.cc tracking_eval.cc
                PUBLIC vrg_dataset PRIVATE vrg_image)

if(VRG_BUILD_TESTS)
  vrg_add_test(validation_test SOURCES validation_test.cc LIBS vrg_validation)
endif()
