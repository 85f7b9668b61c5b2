xpmc_module(explorer
  SOURCES
    src/check.cpp
    src/colony_system.cpp
    src/explore.cpp
    src/property.cpp
    src/property_printer.cpp
    src/property_syntax.cpp
    src/robot_system.cpp
    src/swarm_system.cpp
    src/state_store.cpp
    src/trace.cpp
  PUBLIC_DEPS xpmc::model xpmc::kilobot_abstraction)
# xxHash is used header-only (XXH_INLINE_ALL), so nothing is linked.
target_include_directories(xpmc_explorer PRIVATE ${XXHASH_INCLUDE_DIRS})
# Compiled on their own in unity builds (XPMC_UNITY): property.cpp's parse
# Node shares its name with another file's, and check.cpp keeps an
# anonymous-namespace type in a member, which GCC refuses from an included file.
set_source_files_properties(src/property.cpp src/check.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
