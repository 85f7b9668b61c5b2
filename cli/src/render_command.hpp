// `xpmc render FILE --view V -o OUT`: pictures through Graphviz's libraries
// (reports/): a colony's structure, an FSM, an explored state graph with a
// trace highlighted, a controller's LTS minimised, two controllers' product
// with the path that tells them apart. docs/render.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct RenderOptions {
  std::string file;
  std::string view;    // structure, states, fsm, quotient, diff
  std::string output;  // OUT.svg, .png, .pdf, .dot (.gv)
  std::string layout;  // dot, neato, sfdp; empty: the view's own
  std::string trace;   // a trace file to highlight (states view)
  std::size_t max_nodes = 300;
  std::size_t max_edges = 600;
  std::string mode = "lulu";
  bool robot = false;
  std::string profile, scenario;
  std::uint64_t max_states = 1u << 20;  // the states view's exploration; robot states (quotient, diff)
  std::string against;      // diff: the other controller (as FILE)
  std::string equivalence;  // quotient: strong, branching (empty: the default) or trace
  std::string observe;      // quotient, diff: a comma list of led, motion, sent (empty: all three)
  bool json = false;
  bool strict = false;
  ExpansionOptions expansion{};
  std::string max_memory;   // e.g. 512M: the whole run, Graphviz's layout included; empty: none
  double time_limit = 0;    // seconds, loading and layout included; 0: none
};

CLI::App* add_render_command(CLI::App& app, RenderOptions& options);

/// Exit code 0 when the picture was written, 2 on bad input, 3 when a limit
/// of the trace minimisation (quotient, diff) stopped it.
int run_render(const RenderOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
