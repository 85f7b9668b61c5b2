# The counted heap and --max-memory (model/heap.hpp): the executable links
# the counting allocator (it replaces the global operator new and delete),
# so it stays a test of its own.
xpmc_test(heap_test SOURCES heap_test.cpp LIBS xpmc::explorer xpmc::heap_counter)
target_include_directories(heap_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/explorer)
