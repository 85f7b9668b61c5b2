xpmc_module(fsm_export SOURCES src/promela.cpp PUBLIC_DEPS xpmc::model)
