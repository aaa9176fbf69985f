skytrack_add_benchmark(bench_sim_render
  SOURCES bench_render.cc
  LIBS skytrack_render)
set_target_properties(bench_sim_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
