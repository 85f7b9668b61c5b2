xpmc_module(fsm_export
  SOURCES
    src/promela.cpp
    src/lts.cpp
    src/strong.cpp
    src/trace.cpp
    src/branching.cpp
    src/hml.cpp
    src/compare.cpp
    src/controller_lts.cpp
    src/controller_diff.cpp
    src/budget.cpp
    src/firmware.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/firmware_runtime_files.cpp
  PUBLIC_DEPS xpmc::model xpmc::kilobot_abstraction xpmc::explorer Boost::headers)

# The firmware runtime's C files, carried in the binary for xpmc export firmware.
set(XPMC_FIRMWARE_RUNTIME_FILES
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime/xpmc_runtime.h
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime/xpmc_runtime.c
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime/xpmc_kilobot.c
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime/kilolib.h
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime/xpmc_size_probe.c)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/firmware_runtime_files.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/firmware_runtime_files.cpp
          -DNAMESPACE=xpmc::fsm_export::detail -DFUNCTION=embedded_runtime_files
          "-DFILES=${XPMC_FIRMWARE_RUNTIME_FILES}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${XPMC_FIRMWARE_RUNTIME_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the firmware runtime"
  VERBATIM)
# xxHash header-only (the model hash in the stamp)
target_include_directories(xpmc_fsm_export PRIVATE ${XXHASH_INCLUDE_DIRS})
# Compiled on their own in unity builds (XPMC_UNITY): each has its own
# anonymous-namespace kNone, and branching.cpp keeps anonymous-namespace
# types in members, which GCC refuses from an included file.
set_source_files_properties(src/branching.cpp src/compare.cpp src/trace.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
