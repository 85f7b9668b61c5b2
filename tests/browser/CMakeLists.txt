# Real-browser checks of HTML pages: headless Chromium loads a page and
# check_html.py fails it on any console error, uncaught exception, failed or
# external load, missing expected element or picture that does not render
# (docs/testing.md). Screenshots are kept in ${XPMC_ARTIFACTS_DIR}.
#
# Without Chromium (Debian package `chromium`) these tests are skipped, saying
# so, except under CI (CI set), where its absence is a failure; the decision
# is taken when the test runs, so installing Chromium needs no reconfiguring.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(XPMC_CHROMIUM NAMES chromium chromium-browser DOC "Chromium, for the tests/browser checks")
set(XPMC_ARTIFACTS_DIR "${CMAKE_BINARY_DIR}/artifacts" CACHE PATH
    "Where tests keep files for people to look at (browser screenshots, reports)")
# for xpmc_browser_check() called from another directory, where the
# find_package() result is not visible
set_property(GLOBAL PROPERTY XPMC_BROWSER_PYTHON "${Python3_EXECUTABLE}")

# xpmc_browser_check(<name> HTML <file>
#                    [PRODUCE <command> <arg>...] [PRODUCE_EXIT <code>...]
#                    [CHECK_ARGS <arg>...] [SCREENSHOT <png>]
#                    [EXPECT_EXIT <code>] [EXPECT_OUTPUT <regex>...]
#                    [NO_CHROMIUM] [TIMEOUT <seconds>])
#
# One ctest test: runs PRODUCE (when given; it must write HTML and exit with
# one of PRODUCE_EXIT, default 0), then check_html.py HTML CHECK_ARGS, writing
# SCREENSHOT when given, and passes when check_html exits with EXPECT_EXIT
# (default 0) and its output matches every EXPECT_OUTPUT regex. A page that
# must fail gives EXPECT_EXIT 1 and a regex naming the reason. NO_CHROMIUM is
# for tests of check_html's own errors that pass their own --chromium.
# PRODUCE may use generator expressions ($<TARGET_FILE:xpmc>). The PRODUCE
# command cannot contain the argument `--check` (the driver's section marker).
# Callable anywhere after add_subdirectory(browser).
function(xpmc_browser_check name)
  cmake_parse_arguments(ARG "NO_CHROMIUM" "HTML;SCREENSHOT;EXPECT_EXIT;TIMEOUT"
                        "PRODUCE;PRODUCE_EXIT;CHECK_ARGS;EXPECT_OUTPUT" ${ARGN})
  if(NOT ARG_HTML)
    message(FATAL_ERROR "xpmc_browser_check(${name}): HTML <file> is required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "xpmc_browser_check(${name}): unexpected arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  get_property(python GLOBAL PROPERTY XPMC_BROWSER_PYTHON)
  set(here "${CMAKE_CURRENT_FUNCTION_LIST_DIR}")
  set(driver "${python}" "${here}/run_browser_check.py" --check-html "${here}/check_html.py")
  if(NOT ARG_NO_CHROMIUM)
    list(APPEND driver --chromium "${XPMC_CHROMIUM}")
  endif()
  if(DEFINED ARG_EXPECT_EXIT)
    list(APPEND driver --expect-exit ${ARG_EXPECT_EXIT})
  endif()
  foreach(regex IN LISTS ARG_EXPECT_OUTPUT)
    list(APPEND driver --expect-output "${regex}")
  endforeach()
  if(ARG_SCREENSHOT)
    list(APPEND driver --screenshot "${ARG_SCREENSHOT}")
  endif()
  if(ARG_PRODUCE)
    if(ARG_PRODUCE_EXIT)
      list(JOIN ARG_PRODUCE_EXIT "," codes)
      list(APPEND driver --produce-exit ${codes})
    endif()
    list(APPEND driver --produce ${ARG_PRODUCE})
  endif()
  list(APPEND driver --check "${ARG_HTML}" ${ARG_CHECK_ARGS})
  add_test(NAME ${name} COMMAND ${driver})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)  # above check_html's own --timeout (60 s), so it reports first
  endif()
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${ARG_TIMEOUT} LABELS browser)
endfunction()

set(fixtures "${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
set(expect_report --expect-selector "table#properties tr:2" --expect-svgs 1)

# A clean self-contained page passes, and its screenshot is kept.
xpmc_browser_check(browser.good_report
  HTML "${fixtures}/good_report.html"
  CHECK_ARGS --expect-selector "table#properties tr:6" --expect-selector "figure figcaption:3" --expect-svgs 3
  SCREENSHOT "${XPMC_ARTIFACTS_DIR}/browser.good_report.png"
  EXPECT_OUTPUT "^check_html: 0 console errors, 3 of 3 svgs rendered, 1 of 1 imgs rendered, 'table#properties tr' 6 found")

# Each bad page fails (exit 1) for its own reason.
xpmc_browser_check(browser.console_error_fails
  HTML "${fixtures}/console_error.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL console.error: fixture: deliberate console error")
xpmc_browser_check(browser.exception_fails
  HTML "${fixtures}/exception.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL uncaught exception: RangeError: fixture: deliberate exception")
xpmc_browser_check(browser.broken_img_fails
  HTML "${fixtures}/broken_img.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL picture img#states-png \\(src 'no-such-picture.png'\\) not rendered: naturalWidth 0"
                "^check_html: FAIL picture img\\[1\\] \\(no src\\) not rendered")
xpmc_browser_check(browser.external_resource_fails
  HTML "${fixtures}/external_resource.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL network request to https://cdn.example.invalid/report.css")
xpmc_browser_check(browser.missing_table_fails
  HTML "${fixtures}/missing_table.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL selector 'table#properties tr' matched 0 element\\(s\\), expected at least 2")
xpmc_browser_check(browser.empty_svg_fails
  HTML "${fixtures}/empty_svg.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL picture svg#collapsed not rendered: box 0x0"
                "^check_html: FAIL picture svg#blank draws nothing")
xpmc_browser_check(browser.csp_blocked_style_fails
  HTML "${fixtures}/csp_blocked_style.html" CHECK_ARGS ${expect_report} EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL browser log error \\(security\\): Applying inline style violates")
# the good page, but more pictures expected than it has
xpmc_browser_check(browser.too_few_svgs_fails
  HTML "${fixtures}/good_report.html" CHECK_ARGS --expect-svgs 4 EXPECT_EXIT 1
  EXPECT_OUTPUT "^check_html: FAIL 3 inline svg picture\\(s\\), expected at least 4")

# check_html's own troubles exit 2 with a clear message.
xpmc_browser_check(browser.missing_chromium_exits_2 NO_CHROMIUM
  HTML "${fixtures}/good_report.html" CHECK_ARGS --chromium /nonexistent/chromium EXPECT_EXIT 2
  EXPECT_OUTPUT "check_html: error: --chromium /nonexistent/chromium: not an executable file")
# a page that never finishes loading: check_html gives up and kills Chromium
xpmc_browser_check(browser.timeout_exits_2
  HTML "${fixtures}/never_loads.html" CHECK_ARGS --timeout 5 EXPECT_EXIT 2 TIMEOUT 60
  EXPECT_OUTPUT "check_html: error: timed out .*\\(raise --timeout\\?\\)")
xpmc_browser_check(browser.missing_file_exits_2
  HTML "${fixtures}/no-such-page.html" EXPECT_EXIT 2
  EXPECT_OUTPUT "check_html: error: .*no-such-page.html: no such file")

# A page written by a command is checked the same way: PRODUCE runs first.
# The test of `xpmc report` belongs here, for example:
#
#   xpmc_browser_check(browser.report_segregation
#     PRODUCE $<TARGET_FILE:xpmc> report ${PROJECT_SOURCE_DIR}/examples/segregation.lulu
#             --props ${PROJECT_SOURCE_DIR}/examples/segregation.props
#             -o ${XPMC_ARTIFACTS_DIR}/report_segregation.html
#     PRODUCE_EXIT 0 1
#     HTML ${XPMC_ARTIFACTS_DIR}/report_segregation.html
#     CHECK_ARGS --expect-selector "table#properties tr:61" --expect-svgs 12
#     SCREENSHOT ${XPMC_ARTIFACTS_DIR}/report_segregation.png
#     TIMEOUT 300)
#
# The driver deletes the HTML before running PRODUCE, so a stale file is never
# checked. This test shows PRODUCE at work without xpmc: it copies a fixture.
xpmc_browser_check(browser.produced_page
  PRODUCE "${CMAKE_COMMAND}" -E copy "${fixtures}/good_report.html" "${XPMC_ARTIFACTS_DIR}/browser.produced_page.html"
  HTML "${XPMC_ARTIFACTS_DIR}/browser.produced_page.html"
  CHECK_ARGS --expect-selector "table#properties tr:6" --expect-svgs 3
  EXPECT_OUTPUT "^check_html: passed")

# The report of a few segregation properties (tests/reports/data/): xpmc
# report writes it (exit 1: three are violated on purpose), Chromium loads
# it: every property a row, every picture drawn, no console error. The
# whole example's report is checked by scripts/check_example.py with the
# release build (its swarms are too slow under the sanitizers).
xpmc_browser_check(browser.report_segregation_small
  PRODUCE $<TARGET_FILE:xpmc> report ${PROJECT_SOURCE_DIR}/tests/reports/data/segregation_small.report.toml
          -o ${XPMC_ARTIFACTS_DIR}/report_segregation_small.html
  PRODUCE_EXIT 1
  HTML ${XPMC_ARTIFACTS_DIR}/report_segregation_small.html
  CHECK_ARGS --expect-selector "table#properties tr:9" --expect-selector "section#counterexamples article:3"
             --expect-selector "section#diff figure svg:2" --expect-svgs 8
  SCREENSHOT ${XPMC_ARTIFACTS_DIR}/report_segregation_small.png
  TIMEOUT 300)
