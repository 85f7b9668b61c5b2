# The pictures: every view rendered, its SVG parsed back with libxml2.
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
xpmc_test(reports_test SOURCES views_test.cpp
          LIBS xpmc::reports xpmc::explorer PkgConfig::LIBXML2 fmt::fmt)
# The quotient and diff views of controller LTSs, read back the same way.
xpmc_test(lts_views_test SOURCES lts_views_test.cpp
          LIBS xpmc::reports xpmc::fsm_export PkgConfig::LIBXML2 fmt::fmt)
