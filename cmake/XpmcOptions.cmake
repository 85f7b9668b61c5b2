# Compiler flags shared by every xpmc target, through the interface target
# xpmc_flags (build-only: it is not installed with the libraries).
add_library(xpmc_flags INTERFACE)
target_compile_options(xpmc_flags INTERFACE -Wall -Wextra -Wpedantic)
if(XPMC_WARNINGS_AS_ERRORS)
  target_compile_options(xpmc_flags INTERFACE -Werror)
endif()
if(XPMC_FUZZ)
  # coverage instrumentation for libFuzzer in every library it exercises
  target_compile_options(xpmc_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(XPMC_SANITIZE)
  target_compile_options(xpmc_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(xpmc_flags INTERFACE -fsanitize=address,undefined)
endif()

# xpmc_module(<name> SOURCES ... [DEPS ...]): a library target per module
# folder, aliased and exported as xpmc::<name>, with its public headers in
# <folder>/include/xpmc/<name>/.
function(xpmc_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(xpmc_${name} ${ARG_SOURCES})
  add_library(xpmc::${name} ALIAS xpmc_${name})
  set_target_properties(xpmc_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME xpmc_${name})
  target_include_directories(xpmc_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_features(xpmc_${name} PUBLIC cxx_std_20)
  target_link_libraries(xpmc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS}
                        $<BUILD_INTERFACE:xpmc_flags>)
  if(XPMC_UNITY)
    set_target_properties(xpmc_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  endif()
  install(TARGETS xpmc_${name} EXPORT xpmcTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
