# "A step does not allocate": the executable replaces the global operator
# new/delete with counting versions, so it must stay a test of its own.
# Its workloads (corpus dispersion colony, generated 16 x 40 colony) are the
# benchmarks' (bench/workload.hpp, header-only).
xpmc_test(alloc_test SOURCES alloc_test.cpp LIBS xpmc::model)
target_include_directories(alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/bench)
