# The one binary, `vrgarment`: thin subcommands (COLMAP-style RunX entry points) over the libraries.
add_executable(vrgarment
  dataset_commands.cc
  devices_commands.cc
  garment_commands.cc
  recording_commands.cc
  render_commands.cc
  sim_commands.cc
  validate_commands.cc
  version.cc
  view_command.cc
  vrgarment.cc
)
target_link_libraries(vrgarment PRIVATE vrg_recorder vrg_validation vrg_bench vrg_gl_osmesa
                      CLI11::CLI11)

# `vrgarment-view`, the GLFW viewer that `vrgarment view` runs: its own executable, since it draws
# with libGL and `vrgarment` links OSMesa's GL.
add_executable(vrgarment-view view_main.cc view_overlay.cc view_source.cc)
target_link_libraries(vrgarment-view PRIVATE vrg_gl_window vrg_render vrg_garment vrg_image glfw
                                             OpenGL::GL CLI11::CLI11)
target_compile_definitions(vrgarment-view PRIVATE GL_GLEXT_PROTOTYPES)
