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
xpmc_test(firmware_test SOURCES firmware_test.cpp LIBS xpmc::fsm_export ${CMAKE_DL_LIBS})
if(XPMC_SANITIZE)
  target_compile_definitions(firmware_test PRIVATE XPMC_TEST_SANITIZED)
endif()
