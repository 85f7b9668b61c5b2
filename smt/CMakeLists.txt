# The SMT engine. Z3 is a private dependency: no Z3 type is in its headers.
# It reads properties through explorer/'s property language and atoms.
xpmc_module(smt
  SOURCES
    src/bmc.cpp
    src/encoding.cpp
    src/formula.cpp
    src/replay.cpp
    src/robot.cpp
    src/swarm.cpp
    src/system.cpp
  PUBLIC_DEPS xpmc::model xpmc::kilobot_abstraction xpmc::explorer
  PRIVATE_DEPS PkgConfig::Z3)
