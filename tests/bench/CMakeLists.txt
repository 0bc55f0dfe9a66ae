# Benchmarks are not tests: built here, run by hand, results in BENCHMARKS.md.
find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE tihdp_sim benchmark::benchmark)

# Training throughput: a MAPPO iteration on `train` plus GEMM/MLP references (BENCHMARKS.md).
# MakeTrainer loads tihdp_learned at run time; the references call torch directly.
if(TARGET tihdp_learned)
  add_executable(train_bench train_bench.cpp)
  target_link_libraries(train_bench PRIVATE tihdp_policy ${TORCH_LIBRARIES} benchmark::benchmark)
  add_dependencies(train_bench tihdp_learned)
endif()

# Rectangular linear assignment against SciPy (tests/bench/assignment_side_by_side.py).
add_executable(assignment_bench assignment_bench.cpp)
target_link_libraries(assignment_bench PRIVATE tihdp_analysis_optimality benchmark::benchmark)

# The FCL collision audit of a recorded 128 x 400-step run (goal: under 10 s with CCD).
add_executable(collision_bench collision_bench.cpp)
target_link_libraries(collision_bench PRIVATE tihdp_analysis_collisions benchmark::benchmark)

# The safety shield's cost: rollouts with and without it (goal: at most 10 % of the rollout).
add_executable(shield_bench shield_bench.cpp)
target_link_libraries(shield_bench PRIVATE tihdp_analysis_optimality benchmark::benchmark)
target_compile_definitions(shield_bench PRIVATE TIHDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET tihdp_learned)
  add_dependencies(shield_bench tihdp_learned)
endif()
