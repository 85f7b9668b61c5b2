#include "simulate_command.hpp"

#include <fstream>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"
#include "output_file.hpp"
#include "robot_trace.hpp"
#include "run_limits.hpp"
#include "trace_format.hpp"
#include "xpmc/model/printer.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::cli {

namespace {

using model::AgentChoice;
using model::CompiledModel;
using model::Configuration;
using model::StepStatus;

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
    if (trace.value("format", "") == "xpmc-robot-trace" || trace.value("format", "") == "xpmc-swarm-trace") {
      return replay_robot_trace(trace, options.replay, options.file, options.strict, out, err);
    }
    if (trace.value("format", "") != "xpmc-trace") {
      throw std::runtime_error("not an xpmc trace (no \"format\": \"xpmc-trace\" or \"xpmc-robot-trace\")");
    }
    ExpansionOptions expansion;
    const auto& ex = trace.at("expansion");
    expansion.robots = ex.at("robots").get<std::uint32_t>();
    expansion.id = ex.at("id").get<std::uint32_t>();
    expansion.wildcards = ex.at("wildcards").get<std::string>();
    expansion.robots_given = true;
    const auto mode = model::parse_mode(trace.at("mode").get<std::string>());
    if (!mode) throw std::runtime_error("unknown mode '" + trace.at("mode").get<std::string>() + "'");
    auto runnable = read_runnable(options.file, options.strict, expansion, err);
    if (!runnable) return kExitBadInput;
    const CompiledModel& m = *runnable->compiled;
    model::Stepper stepper(m, *mode);
    Configuration current = m.initial(), next;
    if (m.to_text(current) != trace.at("initial").get<std::string>()) {
      err << fmt::format("xpmc: error: {}: the initial configuration differs:\n  trace: {}\n  model: {}\n",
                         options.replay, trace.at("initial").get<std::string>(), m.to_text(current));
      return kExitBadInput;
    }
    std::uint64_t n = 0;
    for (const auto& step : trace.at("steps")) {
      ++n;
      std::vector<AgentChoice> choice(m.agents().size());
      for (const auto& c : step.at("choices")) {
        const std::string agent = c.at("agent"), colony = c.at("colony");
        std::uint32_t a = 0;
        while (a < m.agents().size() &&
               !(m.agents()[a].name == agent && m.colonies()[m.agents()[a].colony].name == colony)) {
          ++a;
        }
        if (a == m.agents().size()) throw std::runtime_error(fmt::format("step {}: no agent '{}' in colony '{}'", n, agent, colony));
        // Numbers are 1-based in traces; anything out of range is a trace
        // that cannot apply, said as such.
        const auto& agent_info = m.agents()[a];
        const auto program = c.at("program").get<std::int64_t>();
        if (program < 1 || program > agent_info.program_count) {
          throw std::runtime_error(fmt::format("step {}: agent '{}' has no program {} (it has {})", n, agent,
                                               program, agent_info.program_count));
        }
        choice[a].program = static_cast<std::int32_t>(program - 1);
        const auto rules = m.programs()[agent_info.first_program + choice[a].program].rule_count;
        for (const auto& r : c.at("alternatives")) {
          const auto rule = r.get<std::int64_t>();
          if (rule < 1 || rule > rules) {
            throw std::runtime_error(fmt::format("step {}: program {} of agent '{}' has no rule {} (it has {})", n,
                                                 program, agent, rule, rules));
          }
          choice[a].alternatives |= std::uint64_t{1} << (rule - 1);
        }
      }
      StepStatus status{};
      model::StepError error;
      std::string why;
      if (!stepper.apply(current, choice, next, status, error, why)) {
        err << fmt::format("xpmc: error: {}: step {} no longer applies: {}\n", options.replay, n, why);
        return kExitBadInput;
      }
      const std::string expected = step.at("configuration");
      if (model::to_string(status) != step.at("status").get<std::string>() || m.to_text(next) != expected) {
        err << fmt::format("xpmc: error: {}: step {} gives a different result:\n  trace: {} {}\n  model: {} {}\n",
                           options.replay, n, step.at("status").get<std::string>(), expected, model::to_string(status),
                           m.to_text(next));
        return kExitBadInput;
      }
      current = next;
    }
    out << fmt::format("{}: replayed {} step{} of {}: every step applies and gives the recorded configuration\n",
                       options.replay, n, n == 1 ? "" : "s", options.file);
    return current.words[m.status_word()] != 0 ? kExitViolated : kExitHolds;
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
  cmd->add_option("--mode", options.mode, "Semantics: lulu (as the Lulu simulators and firmware) or formal")
      ->check(CLI::IsMember({"lulu", "formal"}));
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_flag("--json", options.json, "Print the whole trace as JSON (replayable with --replay)");
  cmd->add_option("--replay", options.replay, "Re-run a trace written by --json and check every step");
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

int run_simulate(const SimulateOptions& options, std::ostream& out, std::ostream& err) {
  if (!options.replay.empty()) return replay(options, out, err);
  const auto mode = model::parse_mode(options.mode);
  if (!mode) {
    err << fmt::format("xpmc: error: unknown mode '{}'\n", options.mode);
    return kExitBadInput;
  }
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
      nlohmann::json s = {{"step", step},
                          {"status", model::to_string(status)},
                          {"choices", choices_json(m, choice)},
                          {"configuration", m.to_text(next)}};
      if (status == StepStatus::error) s["error"] = error_json(m, error);
      steps.push_back(std::move(s));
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
