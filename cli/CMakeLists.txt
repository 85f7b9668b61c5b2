add_library(xpmc_cli_commands STATIC src/check_command.cpp src/controller_input.cpp src/diff_command.cpp
            src/export_command.cpp src/firmware_command.cpp src/model_input.cpp src/output_file.cpp
            src/render_command.cpp src/report_command.cpp src/report_spec.cpp src/robot_trace.cpp src/run_limits.cpp src/json_errors.cpp src/simulate_command.cpp src/trace_format.cpp src/verify_command.cpp)
target_include_directories(xpmc_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(xpmc_cli_commands PUBLIC XPMC_VERSION="${PROJECT_VERSION}")
target_link_libraries(xpmc_cli_commands PUBLIC xpmc::model xpmc::explorer xpmc::fsm_export xpmc::smt xpmc::reports CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt PRIVATE xpmc_flags)
if(XPMC_UNITY)
  set_target_properties(xpmc_cli_commands PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
endif()
# toml++ header-only: report specs (src/report_spec.cpp)
target_include_directories(xpmc_cli_commands PRIVATE ${TOMLPLUSPLUS_INCLUDE_DIRS})

add_executable(xpmc src/main.cpp)
target_link_libraries(xpmc PRIVATE xpmc_cli_commands xpmc::heap_counter xpmc_flags)
install(TARGETS xpmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
