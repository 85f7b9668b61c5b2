# Unit tests of the model library (lexer, parser, printer, validation,
# wildcards, summary, expansion, configurations, steps) and the per-file
# facts of the Lulu corpus.
xpmc_test(model_test
  SOURCES
    lexer_test.cpp
    parser_test.cpp
    printer_test.cpp
    validate_test.cpp
    wildcard_test.cpp
    summary_test.cpp
    corpus_test.cpp
    step_test.cpp
    step_property_test.cpp
    expand_test.cpp
    configuration_test.cpp
    escape_test.cpp
    load_scale_test.cpp
    names_test.cpp
  LIBS xpmc::model)
# compiled on its own in unity builds (XPMC_UNITY): helpers whose names other test files use too
set_source_files_properties(configuration_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
