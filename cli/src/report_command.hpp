// `xpmc report SPEC -o report.html` (docs/report.md): verifies what the
// spec names, compares it with an FSM when the spec names one, and writes
// one self-contained HTML page of the results: the model, the properties
// table, the explorations, the latencies, every counterexample as a step
// table and a picture, and the diff.
#pragma once

#include <iosfwd>
#include <string>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct ReportOptions {
  std::string spec;
  std::string output;
  bool json = false;        // a summary of what was written, as JSON
  bool strict = false;
  bool progress = false;    // the verifier's progress lines on stderr
  bool no_date = false;     // leave the date out (else SOURCE_DATE_EPOCH's date when set, or now)
  std::string verify_json;  // also write the xpmc-verify document the page shows here
  ExpansionOptions expansion{};
};

CLI::App* add_report_command(CLI::App& app, ReportOptions& options);

/// Exit code: verify's (0 every property holds, 1 one is violated, 3 one is
/// inconclusive) once the page is written; 2 bad input, 4 an internal error
/// (no page is written then).
int run_report(const ReportOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
