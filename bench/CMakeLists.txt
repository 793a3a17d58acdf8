# Wall-clock benchmarks (Google Benchmark). Virtual time never depends on them; each workload
# checks that its time units (or its `oops bench` signature) are the deterministic value before
# reporting a speed.
find_package(benchmark REQUIRED)
add_executable(oops_bench interpreter_bench.cpp search_bench.cpp)
target_link_libraries(oops_bench PRIVATE oops_run benchmark::benchmark)
set_target_properties(oops_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
