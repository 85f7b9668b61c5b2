xpmc_module(kilobot_abstraction
  SOURCES
    src/fsm.cpp
    src/fsm_builtin.cpp
    src/profile.cpp
    src/robot.cpp
    src/scenario.cpp
    src/swarm.cpp
    src/toml_text.cpp
  PUBLIC_DEPS xpmc::model)
# toml++ is used header-only (TOML_HEADER_ONLY), so nothing is linked.
target_include_directories(xpmc_kilobot_abstraction PRIVATE ${TOMLPLUSPLUS_INCLUDE_DIRS})
# Its anonymous-namespace tables share names with fsm.cpp's: compiled on its own in unity builds (XPMC_UNITY).
set_source_files_properties(src/profile.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
