// Reading a model for a command that runs it: load, validate, expand the
// wildcards with the robot ids given on the command line, compile.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/runnable.hpp"

namespace xpmc::cli {

struct ExpansionOptions {
  std::uint32_t robots = 1;
  std::uint32_t id = 0;
  std::string wildcards = "every-id";
  bool robots_given = false;  // set when --robots appeared
};

/// Adds --robots, --id and --wildcards to `cmd`.
void add_expansion_options(CLI::App* cmd, ExpansionOptions& options);

/// A model read, expanded and compiled (model/runnable.hpp).
using RunnableModel = model::Runnable;

/// Reads, validates, expands and compiles `file`; prints the diagnostics on
/// `err` and returns nothing when any error stops it. Polls `stop` while it
/// reads (and between the steps) and throws model::Stopped when it says to
/// stop: a time limit covers loading.
std::unique_ptr<RunnableModel> read_runnable(const std::string& file, bool strict, const ExpansionOptions& options,
                                             std::ostream& err, const model::StopCheck& stop = {});

/// Expands `parsed` as the options say; reports on `err` and returns false
/// on bad options (a wildcard model without --robots, an unknown flavour).
/// A model without wildcards is moved into `expanded`.
bool expand_model(model::Model parsed, const model::SourceFile& source, const ExpansionOptions& options,
                  model::Model& expanded, model::ExpandOptions& used, std::ostream& err);

}  // namespace xpmc::cli
