# cmake -DCMD=<program> -DARGS=<a;b;c> -DEXPECT=<code> -P expect_exit.cmake
execute_process(COMMAND ${CMD} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${EXPECT}")
  message(FATAL_ERROR "expected exit code ${EXPECT}, got ${rc}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(NOT "${err}${out}" MATCHES "[a-z]")
  message(FATAL_ERROR "exit code ${rc} without any message")
endif()
