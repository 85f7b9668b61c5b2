# Golden diagnostics: every diagnostics/*.lulu input and every corpus file is
# loaded and its rendered diagnostics compared with the .expect file beside
# it. Regenerate with XPMC_UPDATE_GOLDEN=1 (then read every changed file).
xpmc_test(golden_test SOURCES golden_test.cpp LIBS xpmc::model)
