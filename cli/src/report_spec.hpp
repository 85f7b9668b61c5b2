// A report specification (docs/report.md): a small TOML file that names
// what `xpmc report` checks and shows, so that a report can be made again
// from the same file:
//
//   title = "The segregation follower"
//   model = "segregation.lulu"              # paths relative to this file
//   properties = ["segregation.props"]
//   [verify]                                # as `xpmc verify`'s options
//   engine = "explicit"                     # explicit, smt or both
//   [compare]                               # optional: `xpmc diff` against it
//   controller = "fsm:segregation"
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::cli {

struct ReportSpec {
  std::string title;
  std::string model;                    // a path or fsm:NAME, resolved against the spec's folder
  std::vector<std::string> properties;  // property files, resolved
  // [verify]
  std::string mode = "lulu";
  std::string engine = "explicit";
  std::string theory = "int";
  std::uint32_t depth = 20;
  bool induction = false;
  std::uint64_t max_states = 0;
  double time_limit = 0;
  std::uint32_t count_bound = 255;
  std::string profile;  // resolved; empty: the built-in one
  // [compare]
  std::string compare;  // a controller (resolved), or empty: no diff
  std::string observe = "led,motion,sent";
  std::string compare_scenario;        // resolved; empty: free inputs
  std::vector<std::string> assume;     // "slow" or resolved scenario paths
  // [pictures]
  std::size_t max_trace_states = 41;
  std::size_t max_nodes = 300;
};

/// Reads the spec in `file` (named as its path, so that relative paths
/// resolve against its folder); every problem is a located diagnostic.
std::optional<ReportSpec> parse_report_spec(const model::SourceFile& file, model::Diagnostics& diagnostics);

}  // namespace xpmc::cli
