# vrg_render_gl: the OpenGL 3.3 renderer of the scene the Embree backend renders (depth, mask, NOCS,
# RGB). The shaders are plain files here, compiled into the library as strings. It calls GL but
# links no GL implementation: its context libraries do, one per executable, never both (glvnd's
# libGL would shadow OSMesa's entry points): osmesa/ (offscreen, llvmpipe) and glfw/ (a window).
set(VRG_GL_SHADERS_H ${CMAKE_CURRENT_BINARY_DIR}/generated/render/gl/gl_shaders.h)
add_custom_command(
  OUTPUT ${VRG_GL_SHADERS_H}
  COMMAND ${CMAKE_COMMAND} -DOUT=${VRG_GL_SHADERS_H}
          -DVERT=${CMAKE_CURRENT_SOURCE_DIR}/shaders/scene.vert
          -DFRAG=${CMAKE_CURRENT_SOURCE_DIR}/shaders/scene.frag
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS shaders/scene.vert shaders/scene.frag embed_shaders.cmake)
add_custom_target(vrg_gl_shaders DEPENDS ${VRG_GL_SHADERS_H})
vrg_add_library(vrg_render_gl SOURCES gl_renderer.cc PUBLIC vrg_render)
add_dependencies(vrg_render_gl vrg_gl_shaders)
target_include_directories(vrg_render_gl PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(vrg_render_gl PRIVATE GL_GLEXT_PROTOTYPES)

add_subdirectory(osmesa)
add_subdirectory(glfw)

if(VRG_BUILD_TESTS)
  vrg_add_test(render_gl_test SOURCES gl_renderer_test.cc LIBS vrg_gl_osmesa vrg_garment vrg_cloth)
endif()
