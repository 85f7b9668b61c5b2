# Pictures and reports: Graphviz through libcgraph and libgvc, with the
# plugins the renderer needs linked in (reports/src/render.cpp).
pkg_get_variable(XPMC_GRAPHVIZ_LIBDIR libgvc libdir)
foreach(plugin core dot_layout neato_layout pango)
  string(TOUPPER ${plugin} _upper)
  find_library(XPMC_GVPLUGIN_${_upper} gvplugin_${plugin} HINTS "${XPMC_GRAPHVIZ_LIBDIR}/graphviz" NO_DEFAULT_PATH
               REQUIRED)
  list(APPEND XPMC_GVPLUGINS ${XPMC_GVPLUGIN_${_upper}})
endforeach()
xpmc_module(reports
  SOURCES
    src/render.cpp
    src/report.cpp
    src/views.cpp
    src/lts_views.cpp
  PUBLIC_DEPS xpmc::model xpmc::kilobot_abstraction xpmc::explorer xpmc::fsm_export nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::GRAPHVIZ ${XPMC_GVPLUGINS} fmt::fmt Boost::headers)
