# Step benchmarks (Google Benchmark, Debian libbenchmark-dev): steps per
# second of Stepper::random_step and Stepper::enumerate, in modes lulu and
# formal, on the corpus dispersion colony and a generated 16 x 40 colony.
# Built only with -DXPMC_BUILD_BENCH=ON; see bench/README.md.
find_package(benchmark REQUIRED)

# The same cache entry tests/CMakeLists.txt defines (first definition wins).
set(XPMC_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus/lulu" CACHE PATH "Directory of the Lulu corpus files")
# The workloads are the tests' too: they live with the test support code.
set(XPMC_WORKLOADS_DIR ${PROJECT_SOURCE_DIR}/tests/support)

add_executable(xpmc_step_bench step_bench.cpp)
target_link_libraries(xpmc_step_bench PRIVATE xpmc::model benchmark::benchmark xpmc_flags)
target_include_directories(xpmc_step_bench PRIVATE ${XPMC_WORKLOADS_DIR})
target_compile_definitions(xpmc_step_bench PRIVATE XPMC_CORPUS_DIR="${XPMC_CORPUS_DIR}")

# The explorer: its state store against standard hash sets, and whole
# searches of the swarm family (bench/compare_spin.py runs the same family
# through xpmc and SPIN).
add_executable(xpmc_explore_bench explore_bench.cpp)
target_link_libraries(xpmc_explore_bench PRIVATE xpmc::explorer benchmark::benchmark Boost::headers xpmc_flags)
target_include_directories(xpmc_explore_bench PRIVATE ${XPMC_WORKLOADS_DIR})

# The same, with the heap counted as the xpmc binary counts it
# (model/heap.hpp): what counting every allocation costs the search.
add_executable(xpmc_explore_bench_counted explore_bench.cpp)
target_link_libraries(xpmc_explore_bench_counted PRIVATE xpmc::explorer xpmc::heap_counter benchmark::benchmark
                      Boost::headers xpmc_flags)
target_include_directories(xpmc_explore_bench_counted PRIVATE ${XPMC_WORKLOADS_DIR})

# Minimisation of random LTSs of 10^3, 10^5 and 10^6 states (strong,
# branching, trace), with time and peak memory.
add_executable(xpmc_lts_bench lts_bench.cpp)
target_link_libraries(xpmc_lts_bench PRIVATE xpmc::fsm_export benchmark::benchmark xpmc_flags)

# Keep the benchmark from rotting: the test suite runs it briefly (a smoke
# run that checks it works, not a timing).
if(XPMC_BUILD_TESTS)
  add_test(NAME bench.smoke COMMAND xpmc_step_bench --benchmark_filter=disperse --benchmark_min_time=0.01)
  set_tests_properties(bench.smoke PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "enumerate/disperse/formal")
  add_test(NAME bench.explore_smoke COMMAND xpmc_explore_bench "--benchmark_filter=explore/swarm/k:4"
           --benchmark_min_time=0.01)
  set_tests_properties(bench.explore_smoke PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "explore/swarm/k:4")
  # (the random trace family runs into its subset limit, which is slow under the sanitizers: left out)
  add_test(NAME bench.lts_smoke COMMAND xpmc_lts_bench
           "--benchmark_filter=^(partition/strong/random|minimise/strong/random|minimise/branching/random|minimise/trace/det)/n:1000$")
  set_tests_properties(bench.lts_smoke PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "minimise/trace/det/n:1000")
endif()

# Reading large inputs: a colony of 10^4 to 10^6 agents and an FSM of 10^4
# to 10^6 states (a plain program: one run per size, time per item).
add_executable(xpmc_load_bench load_bench.cpp)
target_link_libraries(xpmc_load_bench PRIVATE xpmc::kilobot_abstraction xpmc_flags)
target_include_directories(xpmc_load_bench PRIVATE ${XPMC_WORKLOADS_DIR})
if(XPMC_BUILD_TESTS)
  add_test(NAME bench.load_smoke COMMAND xpmc_load_bench all 10000)
  set_tests_properties(bench.load_smoke PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "fsm +10000")
endif()

# The SMT engine: the depth BMC reaches on the segregation robot's loop in
# a solver-time budget, with integers and with 8-bit vectors (a plain
# program: one long run per theory, not a repeated measurement).
add_executable(xpmc_smt_bench smt_bench.cpp)
target_link_libraries(xpmc_smt_bench PRIVATE xpmc::smt xpmc::explorer xpmc_flags)
target_include_directories(xpmc_smt_bench PRIVATE ${XPMC_WORKLOADS_DIR})
target_compile_definitions(xpmc_smt_bench PRIVATE XPMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
