# Google Benchmark programs; not tests. Run them with tools/run-benchmarks.sh.
find_package(benchmark REQUIRED)
add_executable(bench_framework bench_framework.cpp)
target_link_libraries(bench_framework PRIVATE mcakit::framework benchmark::benchmark)
add_executable(bench_loop_latency bench_loop_latency.cpp)
target_link_libraries(bench_loop_latency PRIVATE mcakit::framework)
