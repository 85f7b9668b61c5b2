# One small test per third-party library: each proves the library is found,
# links and does what the project relies on it for.
xpmc_test(deps_z3_test SOURCES z3_test.cpp LIBS PkgConfig::Z3)
xpmc_test(deps_boost_graph_test SOURCES boost_graph_test.cpp LIBS Boost::headers)
xpmc_test(deps_graphviz_test SOURCES graphviz_test.cpp LIBS PkgConfig::GRAPHVIZ)
xpmc_test(deps_cli11_test SOURCES cli11_test.cpp LIBS CLI11::CLI11)
xpmc_test(deps_fmt_test SOURCES fmt_test.cpp LIBS fmt::fmt)
xpmc_test(deps_json_test SOURCES json_test.cpp LIBS nlohmann_json::nlohmann_json)
