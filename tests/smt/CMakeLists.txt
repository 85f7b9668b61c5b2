# The SMT engine against model::Stepper and the explicit explorer.
xpmc_test(smt_test
  SOURCES smt_test.cpp
  LIBS xpmc::smt xpmc::explorer)
