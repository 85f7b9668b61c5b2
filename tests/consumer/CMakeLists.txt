# The installed package works for another CMake project: install this build
# tree into a fresh prefix, build tests/consumer/project against it, run it.

# The library archives are compiled with xpmc_flags' sanitizer (and fuzzer
# coverage) options, so the consumer must compile and link with the same ones.
get_target_property(_compile_options xpmc_flags INTERFACE_COMPILE_OPTIONS)
get_target_property(_link_options xpmc_flags INTERFACE_LINK_OPTIONS)
set(_consumer_cxx_flags "")
set(_consumer_linker_flags "")
foreach(option IN LISTS _compile_options)
  if(option MATCHES "^-f(no-)?sanitize" OR option STREQUAL "-fno-omit-frame-pointer")
    string(APPEND _consumer_cxx_flags " ${option}")
  endif()
endforeach()
foreach(option IN LISTS _link_options)
  if(option MATCHES "^-f(no-)?sanitize")
    string(APPEND _consumer_linker_flags " ${option}")
  endif()
endforeach()
if(XPMC_FUZZ)
  # fuzzer-no-link is a compile option only; linking needs its runtime too
  string(APPEND _consumer_linker_flags " -fsanitize=fuzzer-no-link")
endif()
string(STRIP "${_consumer_cxx_flags}" _consumer_cxx_flags)
string(STRIP "${_consumer_linker_flags}" _consumer_linker_flags)

if(CMAKE_BUILD_TYPE)
  set(_consumer_build_type "${CMAKE_BUILD_TYPE}")
else()
  set(_consumer_build_type "$<CONFIG>")
endif()

add_test(NAME consumer.find_package
  COMMAND "${CMAKE_COMMAND}"
    "-DXPMC_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project"
    "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work"
    "-DGENERATOR=${CMAKE_GENERATOR}"
    "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
    "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DBUILD_TYPE=${_consumer_build_type}"
    "-DCXX_FLAGS=${_consumer_cxx_flags}"
    "-DLINKER_FLAGS=${_consumer_linker_flags}"
    "-DEXPECTED=agents: 2"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake")
set_tests_properties(consumer.find_package PROPERTIES TIMEOUT 300 LABELS "install")
