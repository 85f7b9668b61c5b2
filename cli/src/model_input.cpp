#include "model_input.hpp"

#include <ostream>

#include <fmt/format.h>

#include "option_names.hpp"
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
                  "What '*' ranges over: " + model::kWildcardFlavourNames.alternatives(true))
      ->check(one_of(model::kWildcardFlavourNames));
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
  const auto flavour = model::parse_wildcard_flavour(options.wildcards);
  if (!flavour) {  // (the command line's check refuses it first)
    err << fmt::format("xpmc: error: unknown wildcard flavour '{}'\n", options.wildcards);
    return nullptr;
  }
  std::string read_error;
  auto source = model::read_source_file(file, read_error);
  if (!source) {
    err << fmt::format("xpmc: error: {}\n", read_error);
    return nullptr;
  }
  model::RunnableOptions ro;
  ro.load.strict = strict;
  ro.load.stop = stop;
  ro.expansion = model::ExpandOptions{options.robots, options.id, *flavour};
  ro.require_robots = true;
  ro.robots_given = options.robots_given;
  model::LoadedRunnable loaded = model::load_runnable(std::make_unique<model::SourceFile>(std::move(*source)), ro);
  const model::SourceFile& from = loaded.source();
  err << model::render(loaded.read, from);
  switch (loaded.failed) {
    case model::LoadStep::none: break;
    case model::LoadStep::read:
      err << fmt::format("{}: {} error{}\n", file, loaded.read.error_count(), loaded.read.error_count() == 1 ? "" : "s");
      return nullptr;
    case model::LoadStep::needs_robots:
      err << fmt::format("xpmc: error: {} uses wildcards: give the robot ids with --robots N (and --id K)\n",
                         from.name());
      return nullptr;
    case model::LoadStep::revalidate:
      err << "xpmc: error: the model is not valid once its wildcards are expanded:\n" << model::render(loaded.later, from);
      return nullptr;
    case model::LoadStep::expand:
    case model::LoadStep::compile: err << model::render(loaded.later, from); return nullptr;
  }
  return std::move(loaded.runnable);
}

}  // namespace xpmc::cli
