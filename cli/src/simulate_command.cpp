#include "simulate_command.hpp"

#include <fstream>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"
#include "xpmc/model/printer.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::cli {

namespace {

using model::AgentChoice;
using model::CompiledModel;
using model::Configuration;
using model::StepStatus;

nlohmann::json choices_json(const CompiledModel& m, std::span<const AgentChoice> choice) {
  nlohmann::json out = nlohmann::json::array();
  for (std::uint32_t a = 0; a < choice.size(); ++a) {
    if (choice[a].program < 0) continue;
    const auto& agent = m.agents()[a];
    const auto& program = m.programs()[agent.first_program + static_cast<std::uint32_t>(choice[a].program)];
    nlohmann::json alternatives = nlohmann::json::array();
    for (std::uint32_t r = 0; r < program.rule_count; ++r) {
      if ((choice[a].alternatives >> r) & 1) alternatives.push_back(r + 1);
    }
    out.push_back({{"colony", m.colonies()[agent.colony].name},
                   {"agent", agent.name},
                   {"program", choice[a].program + 1},
                   {"line", program.source->range.begin.line},
                   {"text", model::print(*program.source)},
                   {"alternatives", std::move(alternatives)}});
  }
  return out;
}

// What changed between two configurations, as short phrases.
std::vector<std::string> changes(const CompiledModel& m, const Configuration& before, const Configuration& after) {
  std::vector<std::string> out;
  for (const auto& agent : m.agents()) {
    bool same = true;
    for (std::uint32_t s = 0; s < agent.capacity; ++s) same = same && before.words[agent.first_slot + s] == after.words[agent.first_slot + s];
    if (same) continue;
    auto objects = [&](const Configuration& c) {
      std::string text;
      for (std::uint32_t s = 0; s < agent.capacity; ++s) {
        text += (s ? " " : "") + m.objects()[c.words[agent.first_slot + s]];
      }
      return text;
    };
    out.push_back(fmt::format("{}.{}: {} -> {}", m.colonies()[agent.colony].name, agent.name, objects(before),
                              objects(after)));
  }
  for (model::EnvId env = 0; env < m.environment_count(); ++env) {
    const std::string where = env < m.colonies().size() ? m.colonies()[env].name + ".env"
                                                        : std::string(m.environment_name(env));
    for (model::ObjectId o = 0; o < m.objects().size(); ++o) {
      const auto w = m.env_word(env, o);
      if (before.words[w] != after.words[w]) {
        out.push_back(fmt::format("{}: {} {} -> {}", where, m.objects()[o], before.words[w], after.words[w]));
      }
    }
  }
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) {
    if (before.words[m.halted_word(c)] != after.words[m.halted_word(c)]) {
      out.push_back(fmt::format("colony {} halted (Lulu skips it from now on)", m.colonies()[c].name));
    }
  }
  return out;
}

std::string error_text(const CompiledModel& m, const model::StepError& e) {
  const auto& agent = m.agents()[e.agent];
  const auto& program = m.programs()[agent.first_program + e.program];
  const auto& rule = m.rules()[program.first_rule + e.rule];
  const std::string where = e.in_agent ? fmt::format("agent '{}'", agent.name)
                                       : std::string(e.env < m.colonies().size() ? "env" : m.environment_name(e.env));
  return fmt::format("agent '{}', program {} (line {}), rule {} '{}': '{}' is missing from {}", agent.name,
                     e.program + 1, program.source->range.begin.line, e.rule + 1, model::print(*rule.source),
                     m.objects()[e.object], where);
}

nlohmann::json error_json(const CompiledModel& m, const model::StepError& e) {
  const auto& agent = m.agents()[e.agent];
  return {{"colony", m.colonies()[agent.colony].name},
          {"agent", agent.name},
          {"program", e.program + 1},
          {"rule", e.rule + 1},
          {"object", m.objects()[e.object]},
          {"missing_from", e.in_agent ? "agent" : std::string(m.environment_name(e.env))},
          {"message", error_text(m, e)}};
}

void print_step_text(const CompiledModel& m, std::uint64_t step, StepStatus status, std::span<const AgentChoice> choice,
                     const Configuration& before, const Configuration& after, std::ostream& out) {
  out << fmt::format("step {}: {}\n", step, model::to_string(status));
  for (std::uint32_t a = 0; a < choice.size(); ++a) {
    if (choice[a].program < 0) continue;
    const auto& agent = m.agents()[a];
    const auto& program = m.programs()[agent.first_program + static_cast<std::uint32_t>(choice[a].program)];
    std::string alternatives;
    for (std::uint32_t r = 0; r < program.rule_count; ++r) {
      if ((choice[a].alternatives >> r) & 1) alternatives += fmt::format("{}{}", alternatives.empty() ? "" : ", ", r + 1);
    }
    out << fmt::format("  {} runs program {} (line {}): {}{}\n", agent.name, choice[a].program + 1,
                       program.source->range.begin.line, model::print(*program.source),
                       alternatives.empty() ? "" : fmt::format("  [alternative of rule {}]", alternatives));
  }
  if (status != StepStatus::error) {
    for (const auto& c : changes(m, before, after)) out << "    " << c << "\n";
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
    if (trace.value("format", "") != "xpmc-trace") throw std::runtime_error("not an xpmc trace (no \"format\": \"xpmc-trace\")");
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
  cmd->add_option("--seed", options.seed, "Seed of the random choices (runs are deterministic for a seed)");
  cmd->add_option("--steps", options.steps, "Stop after this many steps");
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
    out << doc.dump(2) << "\n";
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
