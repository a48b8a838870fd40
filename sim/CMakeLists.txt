# vrg_sim: garments (procedural generator, import, glTF I/O) and, later, the cloth simulator.
# CGAL stays private to pattern_mesher.cc; tinygltf and tinyobjloader to the I/O files.
add_library(vrg_sim
  bullet_cloth.cc
  canonical_box.cc
  cloth_sim.cc
  cloth_sim_options.cc
  coverage.cc
  episode_json.cc
  episode_metrics.cc
  garment_asset.cc
  garment_batch.cc
  garment_generator.cc
  garment_gltf.cc
  garment_import.cc
  garment_outline.cc
  garment_params.cc
  garment_summary.cc
  garment_types.cc
  hand_model.cc
  link_batches.cc
  mesh_topology.cc
  pattern_mesher.cc
  preview.cc
  scenarios.cc
  self_collision.cc
  sim_benchmark.cc
  volunteer.cc
)
target_link_libraries(vrg_sim
  PUBLIC vrg_core nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL PNG::PNG TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader ${BULLET_LIBRARIES})
# Bullet only in bullet_cloth.cc.
set_source_files_properties(bullet_cloth.cc PROPERTIES COMPILE_OPTIONS "-isystem;${BULLET_INCLUDE_DIRS}")

if(VRG_BUILD_TESTS)
  vrg_add_test(sim_test
    SOURCES bullet_cloth_test.cc cloth_sim_test.cc episode_metrics_test.cc garment_batch_test.cc volunteer_test.cc garment_generator_test.cc garment_gltf_test.cc garment_import_test.cc
            garment_params_test.cc link_batches_test.cc mesh_topology_test.cc
    LIBS vrg_sim)
endif()
