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
  PUBLIC_DEPS xpmc::model xpmc::kilobot_abstraction Boost::headers)
