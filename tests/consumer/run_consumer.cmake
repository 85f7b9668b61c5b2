# cmake -P run_consumer.cmake: installs an xpmc build tree into a fresh prefix,
# then configures, builds and runs the consumer project against it.
#
# -D variables: XPMC_BUILD_DIR, CONSUMER_SOURCE_DIR, WORK_DIR, GENERATOR,
# MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE, CXX_FLAGS, LINKER_FLAGS, EXPECTED.
foreach(var XPMC_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER BUILD_TYPE EXPECTED)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer: ${step} failed (${rc})\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

run("install" "${CMAKE_COMMAND}" --install "${XPMC_BUILD_DIR}" --prefix "${prefix}" --config "${BUILD_TYPE}")

set(configure_args
  -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
  # only the fresh prefix may provide xpmc: not the user package registry
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
run("configure" "${CMAKE_COMMAND}" ${configure_args})
string(REGEX MATCH "xpmc_DIR=[^\n]*" found "${run_output}")
string(FIND "${found}" "xpmc_DIR=${prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "consumer: xpmc was not found in the fresh prefix ${prefix}: '${found}'")
endif()

run("build" "${CMAKE_COMMAND}" --build "${build}" --config "${BUILD_TYPE}")

set(exe "${build}/consumer")
if(NOT EXISTS "${exe}" AND EXISTS "${build}/${BUILD_TYPE}/consumer")
  set(exe "${build}/${BUILD_TYPE}/consumer")
endif()
run("run" "${exe}")
if(NOT run_output STREQUAL "${EXPECTED}\n")
  message(FATAL_ERROR "consumer: expected output '${EXPECTED}', got '${run_output}'")
endif()
message(STATUS "consumer: ${found}; printed '${EXPECTED}'")
