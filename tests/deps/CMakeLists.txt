# One small test per third-party library: each proves the library is found,
# links and does what the project relies on it for.
xpmc_test(deps_z3_test SOURCES z3_test.cpp LIBS PkgConfig::Z3)
xpmc_test(deps_boost_graph_test SOURCES boost_graph_test.cpp LIBS Boost::headers)
xpmc_test(deps_cli11_test SOURCES cli11_test.cpp LIBS CLI11::CLI11)
xpmc_test(deps_fmt_test SOURCES fmt_test.cpp LIBS fmt::fmt)
xpmc_test(deps_json_test SOURCES json_test.cpp LIBS nlohmann_json::nlohmann_json)

# Graphviz through its default context (plugins listed in libgvc6's config6a).
xpmc_test(deps_graphviz_test SOURCES graphviz_test.cpp LIBS PkgConfig::GRAPHVIZ)

# Graphviz with the core and dot plugins linked in (gvContextPlugins). The
# plugin libraries ship in libgvc6, in <libdir>/graphviz, with the
# development symlinks from libgraphviz-dev.
pkg_get_variable(XPMC_GRAPHVIZ_LIBDIR libgvc libdir)
find_library(XPMC_GVPLUGIN_CORE gvplugin_core HINTS "${XPMC_GRAPHVIZ_LIBDIR}/graphviz" NO_DEFAULT_PATH)
find_library(XPMC_GVPLUGIN_DOT_LAYOUT gvplugin_dot_layout HINTS "${XPMC_GRAPHVIZ_LIBDIR}/graphviz" NO_DEFAULT_PATH)
if(XPMC_GVPLUGIN_CORE AND XPMC_GVPLUGIN_DOT_LAYOUT)
  xpmc_test(deps_graphviz_builtin_test SOURCES graphviz_builtin_test.cpp
            LIBS PkgConfig::GRAPHVIZ ${XPMC_GVPLUGIN_CORE} ${XPMC_GVPLUGIN_DOT_LAYOUT})
else()
  message(WARNING "Graphviz plugin libraries not found in ${XPMC_GRAPHVIZ_LIBDIR}/graphviz; "
                  "deps_graphviz_builtin_test is not built")
endif()
