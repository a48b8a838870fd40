# Benchmarks (Google Benchmark); run with scripts/bench, results in docs/BENCHMARKS.md.
add_executable(garment_bench garment_bench.cc)
target_link_libraries(garment_bench PRIVATE vrg_sim benchmark::benchmark)
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE vrg_sim)
add_executable(recording_bench recording_bench.cc)
target_link_libraries(recording_bench PRIVATE vrg_recording)
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE vrg_render)
