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
  vrgarment.cc
)
target_link_libraries(vrgarment PRIVATE vrg_recorder vrg_validation vrg_bench vrg_render_gl
                      CLI11::CLI11)
