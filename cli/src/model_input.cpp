#include "model_input.hpp"

#include <ostream>

#include <fmt/format.h>

#include "run_limits.hpp"
#include "xpmc/model/summary.hpp"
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

bool expand_model(const model::Model& parsed, const model::SourceFile& source, const ExpansionOptions& options,
                  model::Model& expanded, model::ExpandOptions& used, std::ostream& err) {
  const auto flavour = model::parse_wildcard_flavour(options.wildcards);
  if (!flavour) {
    err << fmt::format("xpmc: error: unknown wildcard flavour '{}'\n", options.wildcards);
    return false;
  }
  used = model::ExpandOptions{options.robots, options.id, *flavour};
  const bool wild = model::summarize(parsed).wildcards != 0;
  if (wild && !options.robots_given) {
    err << fmt::format("xpmc: error: {} uses wildcards: give the robot ids with --robots N (and --id K)\n",
                       source.name());
    return false;
  }
  model::Diagnostics diagnostics;
  auto result = model::expand(parsed, used, diagnostics);
  if (!result) {
    err << model::render(diagnostics, source);
    return false;
  }
  expanded = std::move(*result);
  return true;
}

std::unique_ptr<RunnableModel> read_runnable(const std::string& file, bool strict, const ExpansionOptions& options,
                                             std::ostream& err) {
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
  model::LoadResult loaded = model::load(*runnable->source, load_options);
  err << model::render(loaded.diagnostics, *runnable->source);
  if (!loaded.ok()) {
    err << fmt::format("{}: {} error{}\n", file, loaded.diagnostics.error_count(),
                       loaded.diagnostics.error_count() == 1 ? "" : "s");
    return nullptr;
  }
  runnable->parsed = std::move(*loaded.model);
  runnable->uses_wildcards = model::summarize(runnable->parsed).wildcards != 0;
  if (!expand_model(runnable->parsed, *runnable->source, options, runnable->expanded, runnable->expansion, err)) {
    return nullptr;
  }
  // The expansion may break what validation checked on the source (a
  // wildcard in an agent's objects changes its size): check again.
  model::Diagnostics after;
  model::validate(runnable->expanded, after, load_options.validate);
  if (after.has_errors()) {
    err << "xpmc: error: the model is not valid once its wildcards are expanded:\n" << model::render(after, *runnable->source);
    return nullptr;
  }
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
