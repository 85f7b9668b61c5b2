// `xpmc render FILE --view V -o OUT`: pictures through Graphviz's libraries
// (reports/): a colony's structure, an FSM, an explored state graph with a
// trace highlighted. docs/render.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct RenderOptions {
  std::string file;
  std::string view;    // structure, states, fsm
  std::string output;  // OUT.svg, .png, .pdf, .dot (.gv)
  std::string layout;  // dot, neato, sfdp; empty: the view's own
  std::string trace;   // a trace file to highlight (states view)
  std::size_t max_nodes = 300;
  std::size_t max_edges = 600;
  std::string mode = "lulu";
  bool robot = false;
  std::string profile, scenario;
  std::uint64_t max_states = 1u << 20;  // the states view's exploration
  bool json = false;
  bool strict = false;
  ExpansionOptions expansion{};
};

CLI::App* add_render_command(CLI::App& app, RenderOptions& options);

/// Exit code 0 when the picture was written, 2 on bad input.
int run_render(const RenderOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
