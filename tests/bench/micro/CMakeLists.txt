# Benchmarks are programs, not tests: nothing here is registered with ctest (docs/performance.md).
# pipeflow_micro_bench: Google Benchmark (Debian libbenchmark-dev), only when it is found.
# pipeflow_specialisation_bench: plain C++ (median of interleaved runs), always built.
if(benchmark_FOUND)
  add_executable(pipeflow_micro_bench
    contact_kernel_bench.cpp neighbor_bench.cpp step_bench.cpp bench_scenes.cpp)
  target_link_libraries(pipeflow_micro_bench PRIVATE pipeflow_engine benchmark::benchmark
    benchmark::benchmark_main pipeflow_warnings)
endif()
add_executable(pipeflow_specialisation_bench specialisation_bench.cpp bench_scenes.cpp)
target_link_libraries(pipeflow_specialisation_bench PRIVATE pipeflow_sweep pipeflow_warnings)
