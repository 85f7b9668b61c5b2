# The SMT engine against model::Stepper and the explicit explorer.
xpmc_test(smt_test
  SOURCES smt_test.cpp hardening_test.cpp
  LIBS xpmc::smt xpmc::explorer)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(hardening_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
