# vrg_dataset: export to the VR-Folding layout (vrfolding_export) and of episodes to animated glTF
# (episode_gltf; tinygltf stays private), winding-number volumes, splits
# reproducing GarmentTracking's (numpy's legacy MT19937 permutation), dataset info and check.
vrg_add_library(vrg_dataset
  SOURCES dataset_check.cc episode_gltf.cc numpy_random.cc splits.cc vrfolding_export.cc
          vrfolding_layout.cc winding_number.cc
  PUBLIC vrg_render
  PRIVATE TBB::tbb TinyGLTF::TinyGLTF)

if(VRG_BUILD_TESTS)
  vrg_add_test(dataset_test SOURCES dataset_test.cc LIBS vrg_dataset vrg_garment)
  target_compile_definitions(dataset_test PRIVATE VRG_DOCS="${PROJECT_SOURCE_DIR}/docs")
endif()
