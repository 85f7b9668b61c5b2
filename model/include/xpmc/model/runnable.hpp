// A Lulu model ready to run, and the one way to get one: read (parse and
// validate), expand the wildcards, validate again when there were any,
// compile. A CompiledModel points into the Model it was compiled from, so
// the bundle owns the source, both models and the compiled form together.
// The command line, the tests, the benchmarks and the fuzzers all load
// through load_runnable.
#pragma once

#include <memory>
#include <string>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::model {

struct Runnable {
  std::unique_ptr<SourceFile> source;
  Model parsed;  // as read; empty when it has no wildcards (then `expanded` is it, moved, not copied)
  Model expanded;
  ExpandOptions expansion;  // what the wildcards were expanded with
  bool uses_wildcards = false;
  std::unique_ptr<CompiledModel> compiled;
};

struct RunnableOptions {
  LoadOptions load;  // --strict, what validation assumes, the stop check (polled between the steps too)
  ExpandOptions expansion;
  /// Whether the robot ids were given: a model with wildcards is refused
  /// without them (the command line's --robots), or expanded with
  /// `expansion` as it is (tests, benchmarks).
  bool require_robots = false;
  bool robots_given = false;
};

/// Where loading stopped.
enum class LoadStep : std::uint8_t {
  none,           // it did not: the model runs
  read,           // a syntax or validation error (diagnostics)
  needs_robots,   // wildcards, but no robot ids (require_robots without robots_given)
  expand,         // the expansion failed (diagnostics)
  revalidate,     // the expanded model is not valid (diagnostics)
  compile,        // (diagnostics)
};

struct LoadedRunnable {
  std::unique_ptr<Runnable> runnable;  // null unless failed == none
  LoadStep failed = LoadStep::none;
  Diagnostics read;   // of parsing and validating the source: its warnings even when it runs
  Diagnostics later;  // of the step that failed after reading
  bool ok() const noexcept { return failed == LoadStep::none; }
  /// The source read (also when loading failed).
  const SourceFile& source() const noexcept { return runnable ? *runnable->source : *source_; }
  /// Every diagnostic rendered against the source, the reading's first.
  std::string rendered() const;

 private:
  friend LoadedRunnable load_runnable(std::unique_ptr<SourceFile> source, const RunnableOptions& options);
  std::unique_ptr<SourceFile> source_;  // when failed
};

/// Loads `source` (throws Stopped when options.load.stop says to stop).
LoadedRunnable load_runnable(std::unique_ptr<SourceFile> source, const RunnableOptions& options = {});

/// Loads Lulu text; throws std::runtime_error with the rendered diagnostics
/// when it does not run (tests and benchmarks, whose models must load).
std::unique_ptr<Runnable> runnable_from_text(std::string name, std::string text, const RunnableOptions& options = {});

}  // namespace xpmc::model
