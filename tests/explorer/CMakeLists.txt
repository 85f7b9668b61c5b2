# Unit tests of the explorer: the property language, state encoding and
# store, exploration with its limits, CTL and latency checking.
xpmc_test(explorer_test
  SOURCES
    check_test.cpp
    explore_test.cpp
    fsm_system_test.cpp
    property_parser_test.cpp
    robot_system_test.cpp
    segregation_test.cpp
    swarm_system_test.cpp
    trace_test.cpp
  LIBS xpmc::explorer)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(swarm_system_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
