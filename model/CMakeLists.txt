xpmc_module(model
  SOURCES
    src/compiled.cpp
    src/diagnostic.cpp
    src/escape.cpp
    src/expand.cpp
    src/heap.cpp
    src/lexer.cpp
    src/load.cpp
    src/model.cpp
    src/parser.cpp
    src/printer.cpp
    src/runnable.cpp
    src/source.cpp
    src/step.cpp
    src/suggest.cpp
    src/summary.cpp
    src/validate.cpp
    src/wildcard.cpp
  PUBLIC_DEPS fmt::fmt)
# The counting allocator (heap.hpp): replacements of the global operator
# new and delete, for executables only (xpmc, and the tests of the limit).
add_library(xpmc_heap_counter OBJECT src/heap_counter.cpp)
add_library(xpmc::heap_counter ALIAS xpmc_heap_counter)
target_link_libraries(xpmc_heap_counter PUBLIC xpmc_model PRIVATE xpmc_flags)
