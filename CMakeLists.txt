cmake_minimum_required(VERSION 3.25)
project(xpmc VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Verifier of P colony / XP colony robot controllers written in Lulu")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(XPMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(XPMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(XPMC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(XPMC_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(XPMC_BUILD_BENCH "Build the Google Benchmark step benchmarks (bench/)" OFF)
option(XPMC_UNITY "Compile the command sources (cli/) as a few unity sources: about half the compile time" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(XpmcOptions)
include(XpmcDependencies)

add_subdirectory(model)
add_subdirectory(kilobot_abstraction)
add_subdirectory(explorer)
add_subdirectory(fsm_export)
add_subdirectory(smt)
add_subdirectory(reports)
add_subdirectory(cli)

if(XPMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(XPMC_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The exported package: find_package(xpmc) gives xpmc::model.
include(CMakePackageConfigHelpers)
install(EXPORT xpmcTargets NAMESPACE xpmc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xpmc)
configure_package_config_file(cmake/xpmcConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/xpmcConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xpmc)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/xpmcConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/xpmcConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/xpmcConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xpmc)
