# "A step does not allocate": the executable replaces the global operator
# new/delete with counting versions, so it must stay a test of its own.
# Its workloads (corpus dispersion colony, generated 16 x 40 colony) are the
# benchmarks' (tests/support/workload.hpp, header-only).
xpmc_test(alloc_test SOURCES alloc_test.cpp LIBS xpmc::model)
