# Google Benchmark programs; not tests. Run them with tools/run-benchmarks.sh.
find_package(benchmark REQUIRED)
add_executable(bench_framework bench_framework.cpp)
target_link_libraries(bench_framework PRIVATE mcakit::framework benchmark::benchmark)
add_executable(bench_loop_latency bench_loop_latency.cpp)
target_link_libraries(bench_loop_latency PRIVATE mcakit::framework)
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE mcakit::framework benchmark::benchmark)
mca_link_modules(bench_vision mcakit_vision mcakit_tactile mcakit_sim)
