include(GoogleTest)

# The Lulu corpus lives beside the repository (../shared/corpus/lulu) on the
# project's machines and in CI; tests that need it skip, saying so, where it
# is absent, except under CI where its absence is a failure.
set(XPMC_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus/lulu" CACHE PATH "Directory of the Lulu corpus files")

# xpmc_test(<name> SOURCES ... [LIBS ...]): one GoogleTest executable.
function(xpmc_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main xpmc_flags)
  target_compile_definitions(${name} PRIVATE
    XPMC_CORPUS_DIR="${XPMC_CORPUS_DIR}"
    XPMC_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    XPMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  if(XPMC_UNITY)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(model)
add_subdirectory(kilobot_abstraction)
add_subdirectory(explorer)
add_subdirectory(fsm_export)
add_subdirectory(smt)
add_subdirectory(reports)
add_subdirectory(golden)
add_subdirectory(fuzz)
add_subdirectory(cli)
add_subdirectory(deps)
add_subdirectory(consumer)
add_subdirectory(headers)
add_subdirectory(alloc)
add_subdirectory(heap)
add_subdirectory(browser)
add_subdirectory(schema)
add_subdirectory(mutation)
add_subdirectory(architecture)
