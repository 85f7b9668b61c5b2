# Golden diagnostics: every diagnostics/*.lulu input and every corpus file is
# loaded and its rendered diagnostics compared with the .expect file beside
# it. Regenerate with XPMC_UPDATE_GOLDEN=1 (then read every changed file).
xpmc_test(golden_test SOURCES golden_test.cpp LIBS xpmc::model)

# The test finds its inputs at run time, but ctest learns the test names when
# gtest_discover_tests runs the executable after linking it. Relink it (and so
# rediscover) whenever an input or expectation is added, removed or changed.
file(GLOB xpmc_golden_inputs CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/diagnostics/*.lulu"
  "${CMAKE_CURRENT_SOURCE_DIR}/diagnostics/*.expect"
  "${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.expect"
  "${XPMC_CORPUS_DIR}/*.lulu")
# The list itself is a dependency too, so that removing a file also relinks
# (file(CONFIGURE) rewrites it only when the list changes).
list(JOIN xpmc_golden_inputs "\n" xpmc_golden_list)
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/golden_inputs.txt" CONTENT "${xpmc_golden_list}\n" @ONLY)
set_property(TARGET golden_test APPEND PROPERTY LINK_DEPENDS
  ${xpmc_golden_inputs} "${CMAKE_CURRENT_BINARY_DIR}/golden_inputs.txt")
