#include "trace_format.hpp"

#include <algorithm>
#include <limits>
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

// ---------------------------------------------------------------------------
// Replay

namespace xpmc::cli {

namespace {

std::string joined_field(std::string_view field, std::string_view key) {
  if (field.empty()) return std::string(key);
  return fmt::format("{}.{}", field, key);
}

std::string steps_plural(std::uint64_t n, std::string_view unit) {
  return fmt::format("{} {}{}", n, unit, n == 1 ? "" : "s");
}

}  // namespace

TraceMismatch::TraceMismatch(const std::string& where, std::string_view field, const std::string& why)
    : std::runtime_error(where.empty() ? fmt::format("{}: {}", field, why)
                                       : fmt::format("{}: {}: {}", where, field, why)) {}

void reject(const std::string& where, std::string_view field, const std::string& why) {
  throw TraceMismatch(where, field, why);
}

std::string json_text(const nlohmann::json& value) {
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  constexpr std::size_t kMax = 200;
  if (text.size() > kMax) text = text.substr(0, kMax) + "...";
  return text;
}

const nlohmann::json& trace_field(const nlohmann::json& object, std::string_view key, const std::string& where,
                                  std::string_view field) {
  if (!object.is_object()) reject(where, field.empty() ? "trace" : field, "not a JSON object: " + json_text(object));
  const auto it = object.find(key);
  if (it == object.end()) reject(where, joined_field(field, key), "missing");
  return *it;
}

std::string trace_string(const nlohmann::json& object, std::string_view key, const std::string& where,
                         std::string_view field) {
  const auto& v = trace_field(object, key, where, field);
  if (!v.is_string()) reject(where, joined_field(field, key), fmt::format("{} is not a string", json_text(v)));
  return v.get<std::string>();
}

std::uint64_t trace_value_count(const nlohmann::json& value, const std::string& where, std::string_view field,
                                std::uint64_t max) {
  if (!value.is_number_integer()) reject(where, field, fmt::format("{} is not an integer", json_text(value)));
  if (value.is_number_unsigned()) {
    const auto n = value.get<std::uint64_t>();
    if (n > max) reject(where, field, fmt::format("{} is too large (at most {})", n, max));
    return n;
  }
  const auto n = value.get<std::int64_t>();
  if (n < 0) reject(where, field, fmt::format("{} is negative", n));
  if (static_cast<std::uint64_t>(n) > max) reject(where, field, fmt::format("{} is too large (at most {})", n, max));
  return static_cast<std::uint64_t>(n);
}

std::uint64_t trace_count(const nlohmann::json& object, std::string_view key, const std::string& where,
                          std::uint64_t max, std::string_view field) {
  return trace_value_count(trace_field(object, key, where, field), where, joined_field(field, key), max);
}

void trace_fields_only(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                       const std::string& where, std::string_view field) {
  if (!object.is_object()) reject(where, field.empty() ? "trace" : field, "not a JSON object: " + json_text(object));
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string known;
      for (auto a : allowed) known += fmt::format("{}{}", known.empty() ? "" : ", ", a);
      reject(where, joined_field(field, key), fmt::format("not a field of this part of the trace (it has {})", known));
    }
  }
}

void check_trace_version(const nlohmann::json& trace) {
  const auto version = trace_count(trace, "version", "", std::numeric_limits<std::uint64_t>::max());
  if (version != 1) {
    reject("", "version",
           fmt::format("this xpmc replays version 1 of {}, not {}", trace_string(trace, "format", ""), version));
  }
}

void require_header(const nlohmann::json& trace, const nlohmann::json& derived) {
  for (const auto& [key, value] : derived.items()) {
    if (key == "format") continue;
    require_same(trace_field(trace, key, ""), value, "", key);
  }
}

std::vector<AgentChoice> read_choices(const CompiledModel& m, const nlohmann::json& choices, const std::string& where) {
  if (!choices.is_array()) reject(where, "choices", fmt::format("{} is not an array", json_text(choices)));
  std::vector<AgentChoice> out(m.agents().size());
  std::vector<std::size_t> given_at(m.agents().size(), 0);
  for (std::size_t i = 0; i < choices.size(); ++i) {
    const auto& c = choices[i];
    const std::string f = fmt::format("choices[{}]", i);
    trace_fields_only(c, {"colony", "agent", "program", "line", "text", "alternatives"}, where, f);
    const std::string colony = trace_string(c, "colony", where, f), agent = trace_string(c, "agent", where, f);
    std::uint32_t a = 0;
    while (a < m.agents().size() &&
           !(m.agents()[a].name == agent && m.colonies()[m.agents()[a].colony].name == colony)) {
      ++a;
    }
    if (a == m.agents().size()) reject(where, f + ".agent", fmt::format("no agent '{}' in colony '{}'", agent, colony));
    if (out[a].program >= 0) {
      reject(
          where, f + ".agent",
          fmt::format("agent '{}' of colony '{}' is chosen twice (also in choices[{}])", agent, colony, given_at[a]));
    }
    given_at[a] = i;
    const auto& info = m.agents()[a];
    const auto& pv = trace_field(c, "program", where, f);
    if (!pv.is_number_integer()) {
      reject(where, f + ".program", fmt::format("{} is not a program number (an integer)", json_text(pv)));
    }
    const bool negative = pv.is_number_integer() && !pv.is_number_unsigned() && pv.get<std::int64_t>() < 1;
    if (negative || pv.get<std::uint64_t>() < 1 || pv.get<std::uint64_t>() > info.program_count) {
      reject(where, f + ".program",
             fmt::format("agent '{}' has no program {} (it has {})", agent, json_text(pv), info.program_count));
    }
    const auto p = static_cast<std::uint32_t>(pv.get<std::uint64_t>() - 1);
    const auto& program = m.programs()[info.first_program + p];
    const auto line = trace_count(c, "line", where, std::numeric_limits<std::uint32_t>::max(), f);
    if (line != program.source->range.begin.line) {
      reject(where, f + ".line",
             fmt::format("program {} of agent '{}' is at line {}, not {}", p + 1, agent,
                         program.source->range.begin.line, line));
    }
    const std::string text = trace_string(c, "text", where, f), written = model::print(*program.source);
    if (text != written) {
      reject(where, f + ".text",
             fmt::format("program {} of agent '{}' is '{}', not '{}'", p + 1, agent, written, text));
    }
    const auto& alternatives = trace_field(c, "alternatives", where, f);
    if (!alternatives.is_array()) {
      reject(where, f + ".alternatives", fmt::format("{} is not an array", json_text(alternatives)));
    }
    AgentChoice choice;
    choice.program = static_cast<std::int32_t>(p);
    std::uint64_t last = 0;
    for (std::size_t k = 0; k < alternatives.size(); ++k) {
      const std::string af = fmt::format("{}.alternatives[{}]", f, k);
      const auto& rv = alternatives[k];
      if (!rv.is_number_integer())
        reject(where, af, fmt::format("{} is not a rule number (an integer)", json_text(rv)));
      const bool below = !rv.is_number_unsigned() && rv.get<std::int64_t>() < 1;
      if (below || rv.get<std::uint64_t>() < 1 || rv.get<std::uint64_t>() > program.rule_count) {
        reject(where, af,
               fmt::format("program {} of agent '{}' has no rule {} (it has {})", p + 1, agent, json_text(rv),
                           program.rule_count));
      }
      const auto r = rv.get<std::uint64_t>();
      if (r == last) reject(where, af, fmt::format("rule {} is listed twice", r));
      if (r < last)
        reject(where, af, fmt::format("rule {} comes after rule {}: the rules are in increasing order", r, last));
      last = r;
      choice.alternatives |= std::uint64_t{1} << (r - 1);
    }
    for (std::size_t k = 0; k < alternatives.size(); ++k) {
      const auto r = alternatives[k].get<std::uint64_t>();
      if (!m.rules()[program.first_rule + r - 1].checking) {
        reject(where, fmt::format("{}.alternatives[{}]", f, k),
               fmt::format("rule {} of program {} of agent '{}' is no checking rule: it has no alternative", r, p + 1,
                           agent));
      }
    }
    out[a] = choice;
  }
  return out;
}

std::string choices_text(const CompiledModel& m, std::span<const AgentChoice> choice) {
  std::string out;
  for (std::uint32_t a = 0; a < choice.size(); ++a) {
    if (choice[a].program < 0) continue;
    const auto& program = m.programs()[m.agents()[a].first_program + static_cast<std::uint32_t>(choice[a].program)];
    std::string alternatives;
    for (std::uint32_t r = 0; r < program.rule_count; ++r) {
      if ((choice[a].alternatives >> r) & 1)
        alternatives += fmt::format("{}{}", alternatives.empty() ? "" : ", ", r + 1);
    }
    out += fmt::format("{}{} runs program {}{}", out.empty() ? "" : "; ", m.agents()[a].name, choice[a].program + 1,
                       alternatives.empty() ? "" : fmt::format(" (alternative of rule {})", alternatives));
  }
  return out.empty() ? "every agent idles" : out;
}

nlohmann::json colony_step_json(const CompiledModel& m, std::uint64_t step, StepStatus status,
                                std::span<const AgentChoice> choice, const model::StepError& error,
                                const Configuration& after) {
  nlohmann::json j = {{"step", step},
                      {"status", model::to_string(status)},
                      {"choices", choices_json(m, choice)},
                      {"configuration", m.to_text(after)}};
  if (status == StepStatus::error) j["error"] = error_json(m, error);
  return j;
}

namespace {

// The same JSON scalar: the same kind (an integer is not a float, 1 is not
// true) and value.
bool same_scalar(const nlohmann::json& a, const nlohmann::json& b) {
  const bool same_kind = (a.is_number_integer() && b.is_number_integer()) || a.type() == b.type();
  return same_kind && a == b;
}

// Where `trace` first differs from `derived`: a field path and why.
std::optional<std::pair<std::string, std::string>> difference(const nlohmann::json& trace,
                                                              const nlohmann::json& derived, const std::string& path) {
  const auto name = [&](const std::string& p) { return p.empty() ? std::string("trace") : p; };
  if (derived.is_object()) {
    if (!trace.is_object()) return std::pair{name(path), fmt::format("{} is not an object", json_text(trace))};
    for (const auto& [key, value] : trace.items()) {
      if (!derived.contains(key)) {
        return std::pair{path.empty() ? key : path + "." + key, std::string("not a field of this part of the trace")};
      }
    }
    for (const auto& [key, value] : derived.items()) {
      const std::string p = path.empty() ? key : path + "." + key;
      if (!trace.contains(key)) return std::pair{p, fmt::format("missing (replay derives {})", json_text(value))};
      if (auto d = difference(trace.at(key), value, p)) return d;
    }
    return std::nullopt;
  }
  if (derived.is_array()) {
    if (!trace.is_array()) return std::pair{name(path), fmt::format("{} is not an array", json_text(trace))};
    const auto scalar = [](const nlohmann::json& v) { return !v.is_object() && !v.is_array(); };
    const bool scalars =
        std::all_of(trace.begin(), trace.end(), scalar) && std::all_of(derived.begin(), derived.end(), scalar);
    if (!scalars) {
      for (std::size_t i = 0; i < std::min(trace.size(), derived.size()); ++i) {
        if (auto d = difference(trace[i], derived[i], fmt::format("{}[{}]", path, i))) return d;
      }
      if (trace.size() == derived.size()) return std::nullopt;
      return std::pair{name(path),
                       fmt::format("the trace has {} entries, replay derives {}", trace.size(), derived.size())};
    }
    bool same = trace.size() == derived.size();
    for (std::size_t i = 0; same && i < trace.size(); ++i) same = same_scalar(trace[i], derived[i]);
    if (same) return std::nullopt;
    return std::pair{name(path),
                     fmt::format("the trace says {}, replay derives {}", json_text(trace), json_text(derived))};
  }
  if (same_scalar(trace, derived)) return std::nullopt;
  return std::pair{name(path),
                   fmt::format("the trace says {}, replay derives {}", json_text(trace), json_text(derived))};
}

}  // namespace

bool same_json(const nlohmann::json& a, const nlohmann::json& b) { return !difference(a, b, {}).has_value(); }

void require_same(const nlohmann::json& trace, const nlohmann::json& derived, const std::string& where,
                  const std::string& field_prefix) {
  if (auto d = difference(trace, derived, field_prefix)) reject(where, d->first, d->second);
}

EvidenceClaim evidence_claim(std::string_view what) {
  EvidenceClaim c;
  const auto has = [&](std::string_view s) { return what.find(s) != std::string_view::npos; };
  c.halted = has("halted state") || has("halted configuration");
  c.error = has("error state") || has("error configuration");
  c.terminal = what == "a terminal state, which repeats";
  c.lasso = has("(a lasso");
  c.initial = what == "the initial configuration";
  // "a [shortest ]path to a state where WORD is N", "... where WORD passes the count bound"
  constexpr std::string_view kWhere = "path to a state where ";
  if (const auto at = what.find(kWhere); at != std::string_view::npos) {
    const std::string_view rest = what.substr(at + kWhere.size());
    constexpr std::string_view kPasses = " passes the count bound";
    const auto number = [](std::string_view digits) -> std::optional<std::uint64_t> {
      if (digits.empty() || digits.size() > 19) return std::nullopt;
      std::uint64_t n = 0;
      for (char ch : digits) {
        if (ch < '0' || ch > '9') return std::nullopt;
        n = n * 10 + static_cast<std::uint64_t>(ch - '0');
      }
      return n;
    };
    if (const auto passes = rest.rfind(kPasses);
        passes != std::string_view::npos &&
        (passes + kPasses.size() == rest.size() || number(rest.substr(passes + kPasses.size() + 1)))) {
      c.count_word = std::string(rest.substr(0, passes));
      if (passes + kPasses.size() < rest.size()) c.count_bound = number(rest.substr(passes + kPasses.size() + 1));
    } else if (const auto is = rest.rfind(" is "); is != std::string_view::npos) {
      if (const auto n = number(rest.substr(is + 4))) {
        c.count_word = std::string(rest.substr(0, is));
        c.count_value = n;
      }
    }
  }
  // "... does not come within N steps", "... latency (N steps), then ..."
  for (std::string_view lead : {"within ", "latency ("}) {
    const auto at = what.find(lead);
    if (at == std::string_view::npos) continue;
    std::uint64_t n = 0;
    std::size_t i = at + lead.size(), digits = 0;
    for (; i < what.size() && what[i] >= '0' && what[i] <= '9' && digits < 19; ++i, ++digits) {
      n = n * 10 + static_cast<std::uint64_t>(what[i] - '0');
    }
    if (digits > 0 && what.substr(i).starts_with(" step")) c.at_least_steps = std::max(c.at_least_steps, n);
  }
  return c;
}

std::optional<std::uint64_t> check_trace_end(const nlohmann::json& trace, const ReplayedEnd& end) {
  using Kind = ReplayedEnd::Kind;
  const std::size_t n = end.states.size() - 1;
  const std::string at = fmt::format("{} {}", end.unit, n);
  const std::string state = end.kind == Kind::colony ? "configuration" : "state";
  const std::string result = trace_string(trace, "result", "");
  const std::vector<std::string> results = end.kind == Kind::swarm
                                               ? std::vector<std::string>{"path", "lasso", "error"}
                                               : std::vector<std::string>{"path", "lasso", "halted", "error"};
  if (std::find(results.begin(), results.end(), result) == results.end()) {
    std::string list;
    for (const auto& r : results) list += fmt::format("{}'{}'", list.empty() ? "" : ", ", r);
    reject("", "result", fmt::format("'{}' is not a result of this trace (one of {})", result, list));
  }
  // What the last state is decides 'error' and, for a robot, 'halted'.
  if (end.error && result != "error") {
    reject(at, "result", fmt::format("the trace claims '{}' but its last {} is an error state", result, state));
  }
  if (!end.error && result == "error") {
    reject(at, "result", fmt::format("the trace claims 'error' but its last {} is no error state", state));
  }
  if (result == "halted" && !end.halted) {
    reject(at, "result", fmt::format("the trace claims 'halted' but {}", end.why_not_halted));
  }
  if (end.kind == Kind::robot && end.halted && !end.error && result != "halted") {
    reject(at, "result",
           fmt::format("the trace claims '{}' but the robot halted (its colony stopped for good)", result));
  }
  // loop_start: where the loop goes back to.
  std::optional<std::uint64_t> loop_start;
  if (trace.contains("loop_start")) {
    const auto& v = trace.at("loop_start");
    if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<std::int64_t>() < 0) ||
        v.get<std::uint64_t>() > n) {
      reject("", "loop_start",
             fmt::format("{} is not a position in the trace: it has {}, so loop_start is 0 (the initial {}) to {}",
                         json_text(v), steps_plural(n, end.unit), state, n));
    }
    loop_start = v.get<std::uint64_t>();
  }
  if (result == "path" && loop_start) {
    reject("", "loop_start", "a path has no loop (loop_start belongs to a lasso, a halted or a terminal trace)");
  }
  if (result == "lasso" && !loop_start) reject("", "loop_start", "missing: a lasso says where its loop starts");
  if (end.kind == Kind::colony && result == "halted" && !loop_start) {
    reject("", "loop_start",
           fmt::format("missing: a halted trace ends in a terminal configuration, which repeats "
                       "(loop_start {})",
                       n));
  }
  if (loop_start && *loop_start == n) {
    if (!end.terminal) {
      reject(at, "loop_start",
             fmt::format("{} says the last {} is terminal and repeats, but {}", n, state, end.why_not_terminal));
    }
  } else if (loop_start) {
    if (end.states[*loop_start] != end.states[n]) {
      reject(at, "loop_start",
             fmt::format("the loop does not close: the {} after {} {} is\n  {}\nnot the last one\n  {}", state,
                         end.unit, *loop_start, end.states[*loop_start], end.states[n]));
    }
    if (result != "lasso") {
      reject(at, "result",
             fmt::format("the trace claims '{}' but it ends in a loop back to {} {}: 'lasso'", result, end.unit,
                         *loop_start));
    }
  }
  if (end.kind == Kind::colony && !end.error && loop_start && *loop_start == n && result != "halted") {
    reject(at, "result",
           fmt::format("the trace claims '{}' but its last configuration is terminal (no step applies) "
                       "and repeats: 'halted'",
                       result));
  }
  if (end.kind != Kind::colony && result == "halted" && loop_start && *loop_start != n) {
    reject(at, "result", "the trace claims 'halted' but loops back before its end");
  }
  // final
  const std::string final_text = trace_string(trace, "final", "");
  if (final_text != end.final_text) {
    reject(at, "final",
           fmt::format("the trace says\n  {}\nbut the last {} is\n  {}", final_text, state, end.final_text));
  }
  // evidence: what the path claims to show
  if (trace.contains("evidence")) {
    const std::string what = trace_string(trace, "evidence", "");
    if (what.empty()) reject("", "evidence", "empty: it says what the path shows");
    const EvidenceClaim claim = evidence_claim(what);
    const std::string says = fmt::format("'{}'", what);
    if (claim.halted && !end.halted) reject(at, "evidence", fmt::format("{}, but {}", says, end.why_not_halted));
    if (claim.error && !end.error)
      reject(at, "evidence", fmt::format("{}, but the last {} is no error state", says, state));
    if ((claim.terminal || claim.halted) && !(loop_start && *loop_start == n && end.terminal)) {
      reject(
          at, "evidence",
          fmt::format("{}, but the trace does not end in a terminal {} that repeats (loop_start {})", says, state, n));
    }
    // A lasso without loop_start (the SMT engine's): the last state repeats an earlier one, or is terminal.
    if (claim.lasso && !loop_start && !end.terminal &&
        std::find(end.states.begin(), end.states.end() - 1, end.states.back()) == end.states.end() - 1) {
      reject(
          at, "evidence",
          fmt::format("{}, but the trace has no loop_start, and its last {} repeats no earlier one and is not terminal "
                      "({})",
                      says, state, end.why_not_terminal));
    }
    if (claim.initial && n != 0) {
      reject(at, "evidence", fmt::format("{}, but the trace has {}", says, steps_plural(n, end.unit)));
    }
    if (n < claim.at_least_steps) {
      reject(at, "evidence", fmt::format("{}, but the trace has only {}", says, steps_plural(n, end.unit)));
    }
    if (!claim.count_word.empty() && end.check_count) {
      if (const std::string why = end.check_count(claim); !why.empty()) {
        reject(at, "evidence", fmt::format("{}, but {}", says, why));
      }
    }
  }
  return loop_start;
}

}  // namespace xpmc::cli
