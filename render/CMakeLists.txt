# vrg_render: headless re-rendering of recordings (rendering.md): camera rigs and lights, the
# Embree backend, point-cloud fusion, the zarr v2 render store and per-view files. Embree and TBB
# stay private to embree_renderer.cc, blosc to zarr_writer.cc, OpenEXR to image_files.cc.
add_library(vrg_render
  camera.cc
  embree_renderer.cc
  fusion.cc
  image_files.cc
  pixel_rows.cc
  render_benchmark.cc
  render_config.cc
  render_store.cc
  zarr_writer.cc
)
target_link_libraries(vrg_render PUBLIC vrg_recording PRIVATE embree TBB::tbb PkgConfig::BLOSC OpenEXR::OpenEXR PkgConfig::STB)

if(VRG_BUILD_TESTS)
  vrg_add_test(render_test SOURCES render_test.cc render_store_test.cc LIBS vrg_render)
endif()
