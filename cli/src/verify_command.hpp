// `xpmc verify FILE`: explores every reachable configuration of a colony or
// swarm and checks properties on them, with a replayable trace as evidence
// for each verdict that has one.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "model_input.hpp"
#include "run_limits.hpp"

namespace xpmc::cli {

struct VerifyOptions {
  std::string file;
  std::vector<std::string> property_files;  // --props
  std::vector<std::string> properties;      // --property, one property each
  std::string mode = "lulu";
  std::string search = "bfs";
  std::uint64_t max_states = 0;
  std::uint32_t max_depth = 0;
  std::string max_memory;                   // e.g. 512M, 2G; empty: no limit
  double time_limit = 0;                    // seconds
  std::uint32_t count_bound = 255;
  bool json = false;
  std::string trace_dir;                    // writes each trace there as FILE.json
  bool strict = false;
  bool no_progress = false;
  bool progress_given = false;              // --progress: even when stderr is no terminal
  bool robot = false;                       // the colony in its Kilobot control loop
  std::string profile;                      // a profile file (implies --robot); empty: the built-in one
  std::string scenario;                     // a scenario file (implies --robot); empty: free inputs
  ExpansionOptions expansion{};
  std::string engine = "explicit";          // explicit, smt or both
  std::uint32_t depth = 20;                 // SMT: the BMC bound
  bool induction = false;                   // SMT: k-induction
  std::string theory = "int";               // SMT: int or bv
  double query_time_limit = 0;              // SMT: seconds per property; 0: none
  std::uint64_t rlimit = 0;                 // SMT: Z3 resource units per property; 0: none
  std::uint64_t probe_rlimit = 20'000'000;  // SMT: the diameter probe's units (smt::kDefaultProbeRlimit); 0: none
  /// With json: the text report is written here too (export firmware
  /// prints it when it refuses); its traces are those of the document.
  std::ostream* text_copy = nullptr;
};

CLI::App* add_verify_command(CLI::App& app, VerifyOptions& options);

/// Exit code: 0 every property holds, 1 one is violated, 2 bad input, 3
/// none is violated but one is inconclusive (a limit or the count bound
/// was reached first), 4 an internal error (the engines disagree, or a
/// trace the SMT engine found does not replay).
int run_verify(const VerifyOptions& options, std::ostream& out, std::ostream& err);


}  // namespace xpmc::cli
