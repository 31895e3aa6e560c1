# One benchmark program; each bench_*.cc registers its benchmarks.
add_executable(umbra_bench bench_body.cc bench_io.cc bench_render.cc bench_mask.cc bench_evaluate.cc
  bench_simulate.cc bench_segment.cc bench_learn.cc)
target_link_libraries(umbra_bench PRIVATE umbra::body umbra::io umbra::render umbra::image
  umbra::observe umbra::sim umbra::learn TBB::tbb
  benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(umbra_bench PRIVATE UMBRA_SHARED_DIR="${UMBRA_SHARED_DIR}")
