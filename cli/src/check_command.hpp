// `xpmc check FILE`: parse and validate a Lulu file, then summarise it,
// print it canonically (--print) or describe it as JSON (--json).
#pragma once

#include <iosfwd>
#include <string>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct CheckOptions {
  std::string file;
  bool strict = false;
  bool print = false;
  bool json = false;
  bool expand = false;  // print the model with its wildcards expanded
  ExpansionOptions expansion{};
};

/// Registers the `check` subcommand; `options` is filled when it is parsed.
CLI::App* add_check_command(CLI::App& app, CheckOptions& options);

/// Runs the check; returns the process exit code.
int run_check(const CheckOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
