// `xpmc simulate FILE`: runs the model step by step with a seeded random
// choice, prints what each agent did and what changed, or replays a trace.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct SimulateOptions {
  std::string file;
  std::uint64_t seed = 0;
  std::uint64_t steps = 100;
  std::string mode = "lulu";
  bool strict = false;
  bool json = false;
  std::string replay;  // a trace written by --json
  ExpansionOptions expansion{};
};

CLI::App* add_simulate_command(CLI::App& app, SimulateOptions& options);

/// Exit code: 0 when the run halts or reaches the step limit (or a replay
/// matches), 1 when it reaches an error state, 2 on bad input or a trace
/// that no longer applies.
int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
