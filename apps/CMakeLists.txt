# The one binary, `vrgarment`: thin subcommands (COLMAP-style RunX entry points) over the libraries.
set(build_info_h ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.h)
add_custom_target(vrg_build_info
  BYPRODUCTS ${build_info_h}
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${build_info_h}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${PROJECT_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  COMMENT "Stamping the git hash"
  VERBATIM)

add_executable(vrgarment
  garment_commands.cc
  sim_commands.cc
  version.cc
  vrgarment.cc
)
add_dependencies(vrgarment vrg_build_info)
target_include_directories(vrgarment PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated
                                             ${BULLET_INCLUDE_DIRS})
target_compile_definitions(vrgarment PRIVATE VRG_VERSION="${PROJECT_VERSION}")
target_link_libraries(vrgarment PRIVATE vrg_sim CLI11::CLI11)
