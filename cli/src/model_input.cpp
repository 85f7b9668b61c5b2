#include "model_input.hpp"

#include <ostream>

#include <fmt/format.h>

#include "run_limits.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::cli {

void add_expansion_options(CLI::App* cmd, ExpansionOptions& options) {
  cmd->add_option("--robots", options.robots, "Number of robots: wildcards range over ids 0..N-1")
      ->check(whole_number<std::uint32_t>())
      ->check(CLI::Range(1u, 1u << 20))
      ->each([&options](const std::string&) { options.robots_given = true; });
  cmd->add_option("--id", options.id, "The robot's own id (what %id stands for)")->check(whole_number<std::uint32_t>());
  cmd->add_option("--wildcards", options.wildcards,
                  "What '*' ranges over: every-id (the Python simulator) or every-other-id (the C tool chain)")
      ->check(CLI::IsMember({"every-id", "every-other-id"}));
}

bool expand_model(model::Model parsed, const model::SourceFile& source, const ExpansionOptions& options,
                  model::Model& expanded, model::ExpandOptions& used, std::ostream& err) {
  const auto flavour = model::parse_wildcard_flavour(options.wildcards);
  if (!flavour) {
    err << fmt::format("xpmc: error: unknown wildcard flavour '{}'\n", options.wildcards);
    return false;
  }
  used = model::ExpandOptions{options.robots, options.id, *flavour};
  const bool wild = model::has_wildcards(parsed);
  if (wild && !options.robots_given) {
    err << fmt::format("xpmc: error: {} uses wildcards: give the robot ids with --robots N (and --id K)\n",
                       source.name());
    return false;
  }
  model::Diagnostics diagnostics;
  auto result = model::expand(std::move(parsed), used, diagnostics);
  if (!result) {
    err << model::render(diagnostics, source);
    return false;
  }
  expanded = std::move(*result);
  return true;
}

std::unique_ptr<RunnableModel> read_runnable(const std::string& file, bool strict, const ExpansionOptions& options,
                                             std::ostream& err, const model::StopCheck& stop) {
  const model::StopPoll between(stop);
  std::string read_error;
  auto source = model::read_source_file(file, read_error);
  if (!source) {
    err << fmt::format("xpmc: error: {}\n", read_error);
    return nullptr;
  }
  auto runnable = std::make_unique<RunnableModel>();
  runnable->source = std::make_unique<model::SourceFile>(std::move(*source));
  model::LoadOptions load_options;
  load_options.strict = strict;
  load_options.stop = stop;
  model::LoadResult loaded = model::load(*runnable->source, load_options);
  err << model::render(loaded.diagnostics, *runnable->source);
  if (!loaded.ok()) {
    err << fmt::format("{}: {} error{}\n", file, loaded.diagnostics.error_count(),
                       loaded.diagnostics.error_count() == 1 ? "" : "s");
    return nullptr;
  }
  runnable->parsed = std::move(*loaded.model);
  runnable->uses_wildcards = model::has_wildcards(runnable->parsed);
  between.now();
  // without wildcards the model as read is the one that runs: moved, not copied
  if (!expand_model(runnable->uses_wildcards ? runnable->parsed : std::move(runnable->parsed), *runnable->source,
                    options, runnable->expanded, runnable->expansion, err)) {
    return nullptr;
  }
  between.now();
  if (runnable->uses_wildcards) {
    // The expansion may break what validation checked on the source (a
    // wildcard in an agent's objects changes its size): check again.
    model::Diagnostics after;
    model::ValidateOptions again = load_options.validate;
    again.stop = stop;
    model::validate(runnable->expanded, after, again);
    if (after.has_errors()) {
      err << "xpmc: error: the model is not valid once its wildcards are expanded:\n"
          << model::render(after, *runnable->source);
      return nullptr;
    }
  }
  between.now();
  model::Diagnostics compile_diagnostics;
  auto compiled = model::CompiledModel::compile(runnable->expanded, compile_diagnostics);
  if (!compiled) {
    err << model::render(compile_diagnostics, *runnable->source);
    return nullptr;
  }
  runnable->compiled = std::make_unique<model::CompiledModel>(std::move(*compiled));
  return runnable;
}

}  // namespace xpmc::cli
