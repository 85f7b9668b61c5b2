# Unit tests of the Promela export, and the SPIN agreement test (needs spin
# and cc on PATH; see spin_agreement_test.cpp).
xpmc_test(fsm_export_test
  SOURCES
    promela_test.cpp
    spin_agreement_test.cpp
  LIBS xpmc::fsm_export xpmc::explorer)

# `xpmc export promela` through the CLI library (the binary's exit codes
# are checked in tests/cli/).
xpmc_test(export_command_test SOURCES export_command_test.cpp LIBS xpmc_cli_commands)

# LTSs, the equivalences, minimisation and distinguishing evidence
# (strong, branching, trace), against naive fixpoint computations on
# random LTSs.
xpmc_test(lts_test
  SOURCES
    lts_test.cpp
    equivalence_test.cpp
    hml_test.cpp
    branching_test.cpp
  LIBS xpmc::fsm_export)

# The controller diff: the segregation colony against the paper's FSM, with
# the differences pinned, and FSMs that become equivalent when the
# environment is slow.
xpmc_test(controller_diff_test SOURCES controller_diff_test.cpp LIBS xpmc::fsm_export xpmc::explorer)

# The exported firmware runtime, compiled for the host with cc and loaded,
# against model::Stepper and kilobot::RobotLoop on every example and corpus
# model (firmware_test.cpp).
# The same tables and runtime built with avr-gcc for the ATmega328P and run
# in simavr (firmware_avr_test.cpp, avr/): the runner links libsimavr.
# The Kilobot glue on a fake kilolib for the host (firmware_glue_test.cpp,
# glue/).
xpmc_test(firmware_test SOURCES firmware_test.cpp firmware_avr_test.cpp firmware_glue_test.cpp
          LIBS xpmc::fsm_export ${CMAKE_DL_LIBS})
if(XPMC_SANITIZE)
  target_compile_definitions(firmware_test PRIVATE XPMC_TEST_SANITIZED)
endif()
pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
if(SIMAVR_FOUND)
  add_executable(xpmc_run_avr avr/run_avr.c)
  target_link_libraries(xpmc_run_avr PRIVATE PkgConfig::SIMAVR)
  target_compile_options(xpmc_run_avr PRIVATE -Wall -Wextra)
  add_dependencies(firmware_test xpmc_run_avr)
  target_compile_definitions(firmware_test PRIVATE XPMC_RUN_AVR="$<TARGET_FILE:xpmc_run_avr>")
else()
  message(STATUS "simavr not found (libsimavr-dev): the firmware's simavr test will skip")
  target_compile_definitions(firmware_test PRIVATE XPMC_RUN_AVR="")
endif()

# `xpmc export firmware` through the CLI library.
xpmc_test(firmware_command_test SOURCES firmware_command_test.cpp LIBS xpmc_cli_commands nlohmann_json::nlohmann_json)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(firmware_avr_test.cpp firmware_glue_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
