#include "simulate_command.hpp"

#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"
#include "option_names.hpp"
#include "output_file.hpp"
#include "robot_trace.hpp"
#include "run_limits.hpp"
#include "trace_format.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/model/printer.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::cli {

namespace {

using model::AgentChoice;
using model::CompiledModel;
using model::Configuration;
using model::StepStatus;

// Why configuration `c` is not halted: an agent that can still act.
std::string why_not_halted(model::Stepper& stepper, const CompiledModel& m, const Configuration& c) {
  if (c.words[m.status_word()] != 0) return "its last configuration is an error state";
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    if (stepper.mode() == model::Mode::lulu && c.words[m.halted_word(m.agents()[a].colony)] != 0) continue;
    const auto options = stepper.applicable(a, c);
    if (!options.empty()) {
      return fmt::format("agent '{}' can still apply program {}", m.agents()[a].name, options.front().program + 1);
    }
  }
  return "a step applies to its last configuration";
}

// The end of a simulated run (`xpmc simulate --json`): its result, final
// configuration and error, and every choice the seed draws.
void check_simulated_end(const nlohmann::json& trace, const CompiledModel& m, model::Mode mode,
                         const std::vector<Configuration>& configurations,
                         const std::vector<std::vector<AgentChoice>>& choices, const model::StepError& last_error) {
  model::Stepper stepper(m, mode);
  const std::uint64_t seed = trace_count(trace, "seed", "", std::numeric_limits<std::uint64_t>::max());
  const std::uint64_t limit = trace_count(trace, "step_limit", "", std::numeric_limits<std::uint64_t>::max());
  const std::size_t n = configurations.size() - 1;
  const std::string at = fmt::format("step {}", n);
  const Configuration& last = configurations.back();
  if (n > limit) reject("", "steps", fmt::format("{} steps, more than its step_limit {}", n, limit));
  const std::string result = trace_string(trace, "result", "");
  if (result != "step-limit" && result != "halted" && result != "error") {
    reject("", "result",
           fmt::format("'{}' is not the result of a run (one of 'step-limit', 'halted', 'error')", result));
  }
  const bool error = last.words[m.status_word()] != 0;
  if (error && result != "error") {
    reject(at, "result", fmt::format("the trace claims '{}' but step {} ends in an error state", result, n));
  }
  if (!error && result == "error")
    reject(at, "result", "the trace claims 'error' but its last configuration is no error state");
  if (result == "halted") {
    Configuration scratch = last;
    if (stepper.enumerate(scratch) != StepStatus::halted) {
      reject(at, "result", fmt::format("the trace claims 'halted' but {}", why_not_halted(stepper, m, last)));
    }
    if (n == limit) {
      reject(at, "result",
             fmt::format("the run stops at its step_limit ({} step{}) before it sees the halt: "
                         "'step-limit'",
                         limit, limit == 1 ? "" : "s"));
    }
  }
  if (result == "step-limit" && n != limit) {
    reject(at, "result", fmt::format("the trace claims 'step-limit' but has {} of its {} steps", n, limit));
  }
  const std::string final_text = trace_string(trace, "final", "");
  if (final_text != m.to_text(last)) {
    reject(at, "final",
           fmt::format("the trace says\n  {}\nbut the last configuration is\n  {}", final_text, m.to_text(last)));
  }
  if (result == "error") {
    require_same(trace_field(trace, "error", ""), error_json(m, last_error), at, "error");
  } else if (trace.contains("error")) {
    reject("", "error", "only a run that ends in an error state has one");
  }
  // The seed: each step is the one it draws.
  model::Random random(seed);
  Configuration current = configurations.front(), next;
  std::vector<AgentChoice> drawn;
  model::StepError drawn_error;
  for (std::size_t i = 0; i < n; ++i) {
    const StepStatus status = stepper.random_step(current, random, next, drawn, drawn_error);
    if (status == StepStatus::halted || drawn != choices[i]) {
      reject(fmt::format("step {}", i + 1), "choices",
             fmt::format("seed {} draws another step here: {}, where the trace has {}", seed,
                         status == StepStatus::halted ? "none (halted)" : choices_text(m, drawn),
                         choices_text(m, choices[i])));
    }
    current = next;
  }
}

int replay(const SimulateOptions& options, std::ostream& out, std::ostream& err) {
  std::ifstream in(options.replay);
  if (!in) {
    err << fmt::format("xpmc: error: cannot read trace '{}'\n", options.replay);
    return kExitBadInput;
  }
  nlohmann::json trace;
  try {
    trace = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    err << fmt::format("xpmc: error: {}: not a JSON trace: {}\n", options.replay, e.what());
    return kExitBadInput;
  }
  try {
    const std::string format = trace.is_object() && trace.contains("format") && trace["format"].is_string()
                                   ? trace["format"].get<std::string>()
                                   : std::string();
    if (format == "xpmc-robot-trace" || format == "xpmc-swarm-trace") {
      return replay_robot_trace(trace, options.replay, options.file, options.strict, out, err);
    }
    if (format != "xpmc-trace") {
      reject("", "format",
             "not an xpmc trace (no \"format\": \"xpmc-trace\", \"xpmc-robot-trace\" or \"xpmc-swarm-trace\")");
    }
    // A run of `simulate --json` has a seed; a piece of evidence of `verify` says what it shows.
    const bool simulated = !trace.contains("evidence");
    if (simulated) {
      trace_fields_only(trace,
                        {"format", "version", "file", "mode", "seed", "step_limit", "expansion", "initial", "steps",
                         "result", "final", "error"},
                        "");
    } else {
      trace_fields_only(trace,
                        {"format", "version", "file", "mode", "expansion", "initial", "evidence", "steps", "result",
                         "loop_start", "final"},
                        "");
    }
    check_trace_version(trace);
    const ExpansionOptions expansion = read_trace_expansion(trace);
    const std::string mode_name = trace_string(trace, "mode", "");
    const auto mode = model::parse_mode(mode_name);
    if (!mode) reject("", "mode", fmt::format("'{}' is not a mode ({})", mode_name, model::kModeNames.alternatives()));
    const std::string file = trace_string(trace, "file", "");
    auto runnable = read_runnable(options.file, options.strict, expansion, err);
    if (!runnable) return kExitBadInput;
    const CompiledModel& m = *runnable->compiled;
    require_header(trace, trace_header(file, *mode, runnable->expansion, runnable->uses_wildcards, m));
    model::Stepper stepper(m, *mode);
    std::vector<Configuration> configurations{m.initial()};
    std::vector<std::vector<AgentChoice>> choices;
    model::StepError last_error;
    const auto& steps = trace_field(trace, "steps", "");
    if (!steps.is_array()) reject("", "steps", fmt::format("{} is not an array", json_text(steps)));
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const auto& step = steps[i];
      const std::uint64_t n = i + 1;
      const std::string where = fmt::format("step {}", n);
      trace_fields_only(step, {"step", "status", "choices", "configuration", "error"}, where);
      const auto number = trace_count(step, "step", where, std::numeric_limits<std::uint64_t>::max());
      if (number != n) reject(where, "step", fmt::format("the trace numbers it {}", number));
      const Configuration& current = configurations.back();
      if (current.words[m.status_word()] != 0) {
        reject(where, "step",
               fmt::format("the trace goes on after the error state of step {}: an error state has no "
                           "successor",
                           n - 1));
      }
      const std::string status_text = trace_string(step, "status", where);
      auto choice = read_choices(m, trace_field(step, "choices", where), where);
      Configuration next;
      StepStatus status{};
      model::StepError error;
      std::string why;
      if (!stepper.apply(current, choice, next, status, error, why)) {
        reject(where, "choices", fmt::format("the step no longer applies: {}", why));
      }
      if (status_text != model::to_string(status)) {
        reject(where, "status",
               fmt::format("the trace says '{}' but the step ends '{}'{}", status_text, model::to_string(status),
                           status == StepStatus::error ? ": " + error_text(m, error) : std::string()));
      }
      const std::string recorded = trace_string(step, "configuration", where);
      if (recorded != m.to_text(next)) {
        reject(where, "configuration",
               fmt::format("the trace says\n  {}\nbut the step gives\n  {}", recorded, m.to_text(next)));
      }
      require_same(step, colony_step_json(m, n, status, choice, error, next), where);
      if (status == StepStatus::error) last_error = error;
      configurations.push_back(std::move(next));
      choices.push_back(std::move(choice));
    }
    const Configuration& last = configurations.back();
    if (simulated) {
      check_simulated_end(trace, m, *mode, configurations, choices, last_error);
    } else {
      ReplayedEnd end;
      end.kind = ReplayedEnd::Kind::colony;
      for (const auto& c : configurations) end.states.push_back(m.to_text(c));
      end.final_text = end.states.back();
      end.error = last.words[m.status_word()] != 0;
      Configuration scratch = last;
      const StepStatus at_end = stepper.enumerate(scratch);
      end.halted = at_end == StepStatus::halted;
      end.terminal = at_end != StepStatus::finished;
      end.why_not_halted = why_not_halted(stepper, m, last);
      end.why_not_terminal = end.why_not_halted;
      end.check_count = [&](const EvidenceClaim& claim) {
        const explorer::ColonySystem system(m, *mode);
        std::vector<std::span<const std::uint32_t>> states;
        for (const auto& c : configurations) states.emplace_back(c.words);
        return count_claim(system, states, claim);
      };
      check_trace_end(trace, end);
    }
    const std::size_t n = configurations.size() - 1;
    out << fmt::format("{}: replayed {} step{} of {}: every step applies and gives the recorded configuration\n",
                       options.replay, n, n == 1 ? "" : "s", options.file);
    return last.words[m.status_word()] != 0 ? kExitViolated : kExitHolds;
  } catch (const TraceMismatch& e) {
    err << fmt::format("xpmc: error: {}: {}\n", options.replay, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << fmt::format("xpmc: error: {}: malformed trace: {}\n", options.replay, e.what());
    return kExitBadInput;
  }
}

}  // namespace

CLI::App* add_simulate_command(CLI::App& app, SimulateOptions& options) {
  CLI::App* cmd = app.add_subcommand("simulate", "Run a Lulu model step by step, or replay a trace");
  cmd->add_option("FILE", options.file, "Lulu file (.lulu)")->required();
  cmd->add_option("--seed", options.seed, "Seed of the random choices (runs are deterministic for a seed)")
      ->check(whole_number<std::uint64_t>());
  cmd->add_option("--steps", options.steps, "Stop after this many steps")->check(whole_number<std::uint64_t>());
  cmd->add_option("--mode", options.mode, "Semantics: " + model::kModeNames.alternatives(true))
      ->check(one_of(model::kModeNames));
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_flag("--json", options.json, "Print the whole trace as JSON (replayable with --replay)");
  cmd->add_option("--replay", options.replay, "Re-run a trace written by --json and check every step");
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err) {
  if (!options.replay.empty()) return replay(options, out, err);
  const auto mode = mode_option(options.mode, err);
  if (!mode) return kExitBadInput;
  auto runnable = read_runnable(options.file, options.strict, options.expansion, err);
  if (!runnable) return kExitBadInput;
  const CompiledModel& m = *runnable->compiled;
  model::Stepper stepper(m, *mode);
  model::Random random(options.seed);
  Configuration current = m.initial(), next;
  std::vector<AgentChoice> choice;
  model::StepError error;

  nlohmann::json steps = nlohmann::json::array();
  const std::string flavour(model::to_string(runnable->expansion.flavour));
  if (!options.json) {
    out << fmt::format("simulating {}: mode {}, seed {}, at most {} steps", options.file, options.mode, options.seed,
                       options.steps);
    if (runnable->uses_wildcards) {
      out << fmt::format(", wildcards {} over robots 0..{} (own id {})", flavour, runnable->expansion.robots - 1,
                         runnable->expansion.own_id);
    }
    out << fmt::format("\ninitial: {}\n", m.to_text(current));
  }
  std::string result = "step-limit";
  std::uint64_t step = 0;
  nlohmann::json error_doc;
  while (step < options.steps) {
    const StepStatus status = stepper.random_step(current, random, next, choice, error);
    if (status == StepStatus::halted) {
      result = "halted";
      break;
    }
    ++step;
    if (options.json) {
      steps.push_back(colony_step_json(m, step, status, choice, error, next));
    } else {
      print_step_text(m, step, status, choice, current, next, out);
    }
    current = next;
    if (status == StepStatus::error) {
      result = "error";
      error_doc = error_json(m, error);
      break;
    }
  }
  if (options.json) {
    nlohmann::json doc = {{"format", "xpmc-trace"},
                          {"version", 1},
                          {"file", options.file},
                          {"mode", options.mode},
                          {"seed", options.seed},
                          {"step_limit", options.steps},
                          {"expansion",
                           {{"robots", runnable->expansion.robots},
                            {"id", runnable->expansion.own_id},
                            {"wildcards", flavour},
                            {"used", runnable->uses_wildcards}}},
                          {"initial", m.to_text(m.initial())},
                          {"steps", std::move(steps)},
                          {"result", result},
                          {"final", m.to_text(current)}};
    if (result == "error") doc["error"] = error_doc;
    out << json_document(doc);
  } else if (result == "halted") {
    out << fmt::format("halted after {} step{}: no agent can act\n", step, step == 1 ? "" : "s");
  } else if (result == "error") {
    out << fmt::format("error at step {}: {}\n", step, error_doc["message"].get<std::string>());
  } else {
    out << fmt::format("stopped at the step limit ({} step{})\n", step, step == 1 ? "" : "s");
  }
  return result == "error" ? kExitViolated : kExitHolds;
}

}  // namespace xpmc::cli
