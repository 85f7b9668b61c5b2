#include "trace_format.hpp"

#include <ostream>

#include <fmt/format.h>

#include "xpmc/model/printer.hpp"

namespace xpmc::cli {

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

nlohmann::json trace_header(const std::string& file, model::Mode mode, const model::ExpandOptions& expansion,
                            bool uses_wildcards, const model::CompiledModel& m) {
  return {{"format", "xpmc-trace"},
          {"version", 1},
          {"file", file},
          {"mode", std::string(model::to_string(mode))},
          {"expansion",
           {{"robots", expansion.robots},
            {"id", expansion.own_id},
            {"wildcards", std::string(model::to_string(expansion.flavour))},
            {"used", uses_wildcards}}},
          {"initial", m.to_text(m.initial())}};
}

}  // namespace xpmc::cli
