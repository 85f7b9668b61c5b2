# Unit tests of the Kilobot abstraction: the control-alphabet profile.
xpmc_test(kilobot_abstraction_test
  SOURCES
    fsm_test.cpp
    names_test.cpp
    profile_test.cpp
    robot_test.cpp
    scenario_test.cpp
    swarm_test.cpp
    toml_text_test.cpp
  LIBS xpmc::kilobot_abstraction)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(profile_test.cpp scenario_test.cpp names_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
