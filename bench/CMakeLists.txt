# vrg_bench: the benchmark drivers behind `vrgarment bench sim|render` (always built); the
# stand-alone benchmark programs (Google Benchmark) with VRG_BUILD_BENCHMARKS. Run them with
# scripts/bench; current figures in docs/BENCHMARKS.md.
vrg_add_library(vrg_bench SOURCES render_benchmark.cc sim_benchmark.cc
                PUBLIC vrg_render vrg_cloth)

if(VRG_BUILD_BENCHMARKS)
  add_executable(garment_bench garment_bench.cc)
  target_link_libraries(garment_bench PRIVATE vrg_garment benchmark::benchmark)
  add_executable(sim_bench sim_bench.cc)
  target_link_libraries(sim_bench PRIVATE vrg_bench)
  add_executable(recording_bench recording_bench.cc)
  target_link_libraries(recording_bench PRIVATE vrg_recording vrg_cloth)
  add_executable(render_bench render_bench.cc)
  target_link_libraries(render_bench PRIVATE vrg_bench)
  add_executable(validation_bench validation_bench.cc)
  target_link_libraries(validation_bench PRIVATE vrg_validation vrg_recorder)
  add_executable(storage_bench storage_bench.cc)
  target_link_libraries(storage_bench PRIVATE vrg_recorder vrg_render PkgConfig::BLOSC)
  add_executable(bridge_bench bridge_bench.cc)
  target_link_libraries(bridge_bench PRIVATE vrg_devices)
  add_executable(self_collision_bench self_collision_bench.cc)
  target_link_libraries(self_collision_bench PRIVATE vrg_cloth benchmark::benchmark)
  add_executable(link_solve_bench link_solve_bench.cc)
  target_link_libraries(link_solve_bench PRIVATE vrg_cloth benchmark::benchmark)
endif()
