# vrg_render: headless re-rendering of recordings (docs/RENDERING.md): camera rigs and lights, the
# Embree backend, point-cloud fusion, the render store (zarr) and per-view files. Embree and TBB
# stay private to embree_renderer.cc, OpenEXR to image_files.cc.
vrg_add_library(vrg_render
  SOURCES camera.cc depth_noise.cc embree_renderer.cc image_compare.cc fusion.cc image_files.cc pixel_rows.cc render_config.cc
          render_group.cc render_preview.cc render_store.cc render_store_layout.cc view_images.cc view_renderer.cc
          files_render_sink.cc zarr_render_sink.cc
  PUBLIC vrg_recording vrg_zarr
  PRIVATE vrg_image embree TBB::tbb OpenEXR::OpenEXR PkgConfig::STB)

if(VRG_BUILD_TESTS)
  vrg_add_test(render_test SOURCES depth_noise_test.cc render_test.cc render_store_test.cc
               LIBS vrg_render vrg_cloth vrg_image)
  target_compile_definitions(render_test PRIVATE VRG_SCHEMAS="${PROJECT_SOURCE_DIR}/schemas")
endif()

# The OpenGL backend (OSMesa), a library of its own: render/gl/.
add_subdirectory(gl)
