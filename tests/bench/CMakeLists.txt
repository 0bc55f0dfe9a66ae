# Benchmarks are not tests: built here, run by hand, results in BENCHMARKS.md.
find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE tihdp_sim benchmark::benchmark)
