pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)  # reading SVG back (tests/reports/svg_testing.hpp)
xpmc_test(cli_test SOURCES check_command_test.cpp diff_command_test.cpp output_file_test.cpp render_command_test.cpp
                          readers_test.cpp replay_test.cpp report_command_test.cpp simulate_command_test.cpp
                          verify_command_test.cpp verify_robot_test.cpp verify_smt_test.cpp
                          verify_hardening_test.cpp memory_limit_test.cpp
          LIBS xpmc_cli_commands nlohmann_json::nlohmann_json PkgConfig::LIBXML2)
# output_file_test.cpp runs the binary itself (stdout into /dev/full, what reaches a terminal)
add_dependencies(cli_test xpmc)
target_compile_definitions(cli_test PRIVATE XPMC_BINARY="$<TARGET_FILE:xpmc>")

# The binary itself: exit codes as docs/cli.md promises them.
set(example ${PROJECT_SOURCE_DIR}/examples/light_follower.lulu)
add_test(NAME cli.check_example COMMAND xpmc check ${example})
set_tests_properties(cli.check_example PROPERTIES PASS_REGULAR_EXPRESSION "colony pi_light: capacity n = 3, 4 agents")
add_test(NAME cli.help COMMAND xpmc --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "check")
add_test(NAME cli.usage_error_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc> -DARGS=check|--no-such-flag
         -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.missing_file_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=check|/nonexistent/file.lulu -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.no_subcommand_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc> -DARGS=
         -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.verify_example COMMAND xpmc verify ${example} -p "no_error; counts_fit(255)")
set_tests_properties(cli.verify_example PROPERTIES PASS_REGULAR_EXPRESSION "holds: 2 hold, 0 violated, 0 inconclusive")
add_test(NAME cli.verify_bad_property_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         "-DARGS=verify|${example}|-p|AG nosuch[x]" -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.verify_limit_exits_3 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=verify|${example}|--max-depth|1 -DEXPECT=3 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
# xpmc export promela (tests/fsm_export/ checks the Promela itself against SPIN)
add_test(NAME cli.export_promela_example COMMAND xpmc export promela ${example})
set_tests_properties(cli.export_promela_example PROPERTIES PASS_REGULAR_EXPRESSION "active proctype lulu\\(\\)")
add_test(NAME cli.export_promela_invalid_model_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=export|promela|${PROJECT_SOURCE_DIR}/tests/fsm_export/bad/missing_rule.lulu -DEXPECT=2
         -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.export_promela_missing_file_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=export|promela|/nonexistent/file.lulu -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.export_without_format_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc> -DARGS=export
         -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
# xpmc diff: 1 when the controllers differ (the segregation colony and the paper's FSM), 0 when equal
add_test(NAME cli.diff_colony_fsm_exits_1 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=diff|${PROJECT_SOURCE_DIR}/examples/segregation.lulu|fsm:segregation|--no-latency|-e|branching
         -DEXPECT=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.diff_fsm_file_builtin_exits_0 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=diff|${PROJECT_SOURCE_DIR}/examples/fsm/segregation.toml|fsm:segregation -DEXPECT=0
         -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME cli.diff_unknown_fsm_exits_2 COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:xpmc>
         -DARGS=diff|fsm:segregation|fsm:nosuch -DEXPECT=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(output_file_test.cpp readers_test.cpp replay_test.cpp report_command_test.cpp
                            simulate_command_test.cpp verify_command_test.cpp verify_robot_test.cpp verify_smt_test.cpp
                            verify_hardening_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
