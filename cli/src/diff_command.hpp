// `xpmc diff A B`: compares two robot controllers in their Kilobot loops
// (each a colony, an FSM file or a built-in FSM): strong and branching
// bisimulation and trace equivalence of their LTSs, with the shortest
// distinguishing trace run on both sides and a distinguishing formula
// checked on both; their sizes before and after minimisation; a latency
// table per input class; and all of it again under each assumed
// environment (`--assume`). docs/diff.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "controller_input.hpp"
#include "model_input.hpp"
#include "xpmc/fsm_export/controller_diff.hpp"

namespace xpmc::cli {

struct DiffOptions {
  std::string a, b;
  std::vector<std::string> equivalences;  // strong, branching, trace, all; empty: all
  std::string observe = "led,motion,sent";
  std::string mode = "lulu";
  std::string profile;                  // a profile file; empty: the built-in one
  std::string scenario;                 // a scenario file (one robot); empty: free inputs
  std::vector<std::string> assume;      // scenario files, or "slow"
  std::uint64_t max_states = 1u << 22;  // robot states per side
  double time_limit = 0;                // seconds for the whole comparison; 0: none
  std::string max_memory;               // e.g. 512M; empty: none
  bool no_progress = false;
  bool progress_given = false;          // --progress: even when stderr is no terminal
  bool no_latency = false;
  bool json = false;
  bool strict = false;
  std::string write_lts;                // a directory for the LTSs (.aut), as built and minimised
  ExpansionOptions expansion{};
};

CLI::App* add_diff_command(CLI::App& app, DiffOptions& options);

/// A comparison made: the two controllers, one part per assumption (the
/// loops as given first), and the loops of that first part.
struct DiffRun {
  std::unique_ptr<ControllerInput> a, b;
  std::vector<fsm_export::DiffPart> parts;
  std::unique_ptr<kilobot::RobotLoop> loop_a, loop_b;
  bool latencies = true;
};

/// Compares as `options` say, writing nothing; on bad input a message on
/// `err` and nothing.
std::optional<DiffRun> compute_diff(const DiffOptions& options, std::ostream& err);

/// The `xpmc-diff` document of a comparison (docs/json.md).
nlohmann::json diff_document(const DiffRun& run, const DiffOptions& options);

/// 0 equivalent under every equivalence checked (the loops as given), 1
/// not equivalent under one, 3 none says "not equivalent" but one is
/// inconclusive.
int diff_exit_code(const DiffRun& run);

/// Exit code: 0 equivalent under every equivalence checked (with the
/// loops as given), 1 not equivalent under one, 2 bad input, 3 none says
/// "not equivalent" but one is inconclusive.
int run_diff(const DiffOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
