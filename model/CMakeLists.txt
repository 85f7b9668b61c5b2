xpmc_module(model
  SOURCES
    src/compiled.cpp
    src/diagnostic.cpp
    src/escape.cpp
    src/expand.cpp
    src/lexer.cpp
    src/load.cpp
    src/model.cpp
    src/parser.cpp
    src/printer.cpp
    src/source.cpp
    src/step.cpp
    src/suggest.cpp
    src/summary.cpp
    src/validate.cpp
    src/wildcard.cpp
  PUBLIC_DEPS fmt::fmt)
