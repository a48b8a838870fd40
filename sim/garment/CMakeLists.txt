# vrg_garment: garments: shape parameters, outlines, the pattern mesher, the procedural generator,
# worn shapes, canonical boxes, glTF and OBJ I/O, import checks, batches, summaries and previews.
# CGAL stays private to pattern_mesher.cc, Eigen to worn_shape.cc, tinygltf and tinyobjloader to
# the I/O files.
vrg_add_library(vrg_garment
  SOURCES canonical_box.cc garment_batch.cc garment_generator.cc garment_gltf.cc garment_import.cc
          garment_labels.cc garment_outline.cc garment_params.cc garment_summary.cc mesh_topology.cc
          garment_preview.cc pattern_mesher.cc worn_shape.cc
  PUBLIC vrg_sim_model vrg_image
  PRIVATE CGAL::CGAL Eigen3::Eigen TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)

if(VRG_BUILD_TESTS)
  vrg_add_test(garment_test
    SOURCES garment_batch_test.cc garment_generator_test.cc garment_gltf_test.cc
            garment_import_test.cc garment_labels_test.cc garment_params_test.cc
            mesh_topology_test.cc
    LIBS vrg_garment)
endif()
