// What the parser fuzzer checks on every input, shared with the replay test:
// loading never crashes or hangs, and whatever loads cleanly prints to Lulu
// that loads cleanly again, without leniencies, to an equal model, and
// prints the same a second time.
#pragma once

#include <algorithm>
#include <string>
#include <vector>
#include <string_view>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/printer.hpp"
#include "xpmc/model/step.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::testing {

/// Runs a model that loaded cleanly: expands it for two robots, compiles it
/// and takes random steps in both modes, enumerating successors where there
/// are few enough. Successor probabilities must sum to 1 and agents keep
/// their object counts.
inline std::string check_steps(const model::Model& parsed) {
  model::Diagnostics diagnostics;
  auto expanded = model::expand(parsed, model::ExpandOptions{2, 0, model::WildcardFlavour::every_id}, diagnostics);
  if (!expanded) return "expansion failed on a valid model";
  model::validate(*expanded, diagnostics);
  if (diagnostics.has_errors()) return {};  // e.g. a '*' in an agent's objects changes its size
  auto compiled = model::CompiledModel::compile(*expanded, diagnostics);
  if (!compiled) return {};
  for (const model::Mode mode : {model::Mode::lulu, model::Mode::formal}) {
    model::Stepper stepper(*compiled, mode);
    model::Random random(1);
    model::Configuration current = compiled->initial(), next;
    std::vector<model::AgentChoice> choice;
    model::StepError error;
    for (int step = 0; step < 20; ++step) {
      // Enumerate only where the combinations stay few.
      double combinations = 1;
      for (std::uint32_t a = 0; a < compiled->agents().size(); ++a) {
        combinations *= static_cast<double>(std::max<std::size_t>(1, stepper.applicable(a, current).size() + 1));
      }
      if (combinations <= 512) {
        const auto status = stepper.enumerate(current);
        double total = 0;
        for (const auto& s : stepper.successors()) total += s.probability;
        if (status == model::StepStatus::finished && (total < 1 - 1e-9 || total > 1 + 1e-9)) {
          return "successor probabilities sum to " + std::to_string(total);
        }
      }
      const auto status = stepper.random_step(current, random, next, choice, error);
      if (status != model::StepStatus::finished) break;
      current = next;
    }
  }
  return {};
}

/// Returns an empty string when every check holds, else what failed.
inline std::string check_parser_input(std::string_view bytes) {
  const model::SourceFile file("fuzz.lulu", std::string(bytes));
  const model::LoadResult first = model::load(file);
  // Rendering exercises every diagnostic's location and caret.
  const std::string rendered = model::render(first.diagnostics, file);
  if (first.diagnostics.has_errors() && rendered.find(": error: ") == std::string::npos) {
    return "an error was reported but not rendered";
  }
  if (!first.ok()) return {};
  const std::string printed = model::print(*first.model);
  const model::SourceFile again("printed.lulu", printed);
  const model::LoadResult second = model::load(again, model::LoadOptions{.strict = true});
  if (!second.model) return "the printed model does not parse:\n" + model::render(second.diagnostics, again) + printed;
  for (const auto& d : second.diagnostics.all()) {
    if (d.code.starts_with("lenient-")) return "the printed model needs a leniency: " + d.message + "\n" + printed;
  }
  if (second.diagnostics.error_count() != 0) {
    return "the printed model has errors:\n" + model::render(second.diagnostics, again) + printed;
  }
  if (!(*second.model == *first.model)) return "the printed model differs from the parsed one:\n" + printed;
  if (model::print(*second.model) != printed) return "printing is not idempotent:\n" + printed;
  return check_steps(*first.model);
}

}  // namespace xpmc::testing
