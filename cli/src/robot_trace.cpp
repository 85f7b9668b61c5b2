#include "robot_trace.hpp"

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <ostream>
#include <sstream>

#include <fmt/format.h>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "trace_format.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"

namespace xpmc::cli {

namespace {

using model::Configuration;

constexpr std::size_t kShownTicks = 15;  // a longer text trace shows its first and last ticks

Configuration colony_part(const kilobot::RobotLoop& loop, const std::vector<std::uint32_t>& state) {
  const auto n = loop.model().word_count();
  return Configuration{{state.begin(), state.begin() + n}};
}

std::vector<std::string> flagged(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> state,
                                 const std::vector<model::ObjectId>& objects, std::uint32_t first) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (state[first + i] != 0) out.push_back(loop.object_names()[objects[i]]);
  }
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

std::string shows(const kilobot::RobotLoop& loop, const std::vector<std::uint32_t>& state) {
  return fmt::format("LED {}, motion {}, broadcasting {{{}}}{}",
                     kilobot::to_string(static_cast<kilobot::Colour>(state[loop.led_word()])),
                     kilobot::to_string(static_cast<kilobot::Motion>(state[loop.motion_word()])),
                     joined(flagged(loop, state, loop.sendable(), loop.sent_word(0))),
                     state[loop.halted_word()] != 0 ? " (halted: the robot stopped for good)"
                     : loop.error_state(state)      ? " (error: the robot stopped for good)"
                                                    : "");
}

nlohmann::json input_json(const kilobot::RobotLoop& loop, const kilobot::TickInput& input) {
  const auto& objects = loop.object_names();
  nlohmann::json received = nlohmann::json::array();
  for (auto o : input.received) received.push_back(objects[o]);
  nlohmann::json answers = nlohmann::json::array();
  for (const auto& [a, response] : input.answers) {
    if (loop.is_fsm()) {
      answers.push_back({{"sensor", objects[loop.fsm().sensors[a].request]}, {"response", objects[response]}});
    } else {
      answers.push_back({{"agent", loop.model().agents()[a].name}, {"response", objects[response]}});
    }
  }
  return {{"received", std::move(received)}, {"answers", std::move(answers)}};
}

// What an FSM did in a tick, in words.
std::string reaction_text(const kilobot::RobotLoop& loop, const kilobot::TickRecord& rec,
                          const std::vector<std::uint32_t>& after) {
  const auto& fsm = loop.fsm();
  std::string last = rec.fsm_last_message
                         ? fmt::format("the last message carried {}; ", loop.object_names()[*rec.fsm_last_message])
                         : std::string();
  if (!rec.fsm_transition) return last + fmt::format("no transition fires ({})", loop.controller_text(after));
  const auto& t = fsm.transitions[*rec.fsm_transition];
  return last + fmt::format("on {} the transition at line {} fires: {}", fsm.events[t.event].name,
                            t.where.begin.line, loop.controller_text(after));
}

nlohmann::json reaction_json(const kilobot::RobotLoop& loop, const kilobot::TickRecord& rec) {
  nlohmann::json j;
  j["transition"] = rec.fsm_transition ? nlohmann::json(*rec.fsm_transition) : nlohmann::json(nullptr);
  j["last_message"] =
      rec.fsm_last_message ? nlohmann::json(loop.object_names()[*rec.fsm_last_message]) : nlohmann::json(nullptr);
  return j;
}

// One robot's tick as the traces write it, but its number (`tick`) or
// robot (`robot`) and its whole state (`state`).
nlohmann::json tick_json(const kilobot::RobotLoop& loop, const kilobot::TickRecord& rec,
                         std::span<const std::uint32_t> after) {
  nlohmann::json j = input_json(loop, rec.input);
  j["status"] = model::to_string(rec.status);
  if (loop.is_fsm()) {
    j["fsm"] = reaction_json(loop, rec);
  } else {
    const auto& m = loop.model();
    j["choices"] = rec.status == model::StepStatus::halted ? nlohmann::json::array() : choices_json(m, rec.choice);
    if (rec.status == model::StepStatus::error) j["error"] = error_json(m, rec.error);
  }
  j["configuration"] = loop.controller_text(after);
  j["led"] = kilobot::to_string(static_cast<kilobot::Colour>(after[loop.led_word()]));
  j["motion"] = kilobot::to_string(static_cast<kilobot::Motion>(after[loop.motion_word()]));
  j["sent"] = flagged(loop, after, loop.sendable(), loop.sent_word(0));
  return j;
}

// The header of a trace: the colony's (trace_format.hpp), or the FSM's.
nlohmann::json header_of(const kilobot::RobotLoop& loop, const RunnableModel* r, const std::string& file,
                         model::Mode mode) {
  if (r) return trace_header(file, mode, r->expansion, r->uses_wildcards, *r->compiled);
  return {{"format", "xpmc-trace"},
          {"version", 1},
          {"file", file},
          {"controller", "fsm"},
          {"mode", std::string(model::to_string(mode))},
          {"expansion", {{"robots", 1}, {"id", 0}, {"wildcards", "every-id"}, {"used", false}}},
          {"initial", loop.controller_text(loop.initial())}};
}

}  // namespace

std::optional<RobotSetup> read_robot_setup(const std::string& profile_path, const std::string& scenario_path,
                                           std::ostream& err) {
  RobotSetup s;
  s.profile_path = profile_path;
  s.scenario_path = scenario_path;
  s.profile = kilobot::builtin_profile();
  auto read = [&](const std::string& path, std::unique_ptr<model::SourceFile>& into) {
    std::string why;
    auto file = model::read_source_file(path, why);
    if (!file) {
      err << fmt::format("xpmc: error: {}\n", why);
      return false;
    }
    into = std::make_unique<model::SourceFile>(std::move(*file));
    return true;
  };
  if (!profile_path.empty()) {
    if (!read(profile_path, s.profile_file)) return std::nullopt;
    model::Diagnostics d;
    auto p = kilobot::parse_profile(*s.profile_file, d);
    err << model::render(d, *s.profile_file);
    if (!p) return std::nullopt;
    s.profile = std::move(*p);
  }
  if (!scenario_path.empty()) {
    if (!read(scenario_path, s.scenario_file)) return std::nullopt;
    model::Diagnostics d;
    auto sc = kilobot::parse_scenario(*s.scenario_file, d);
    err << model::render(d, *s.scenario_file);
    if (!sc) return std::nullopt;
    s.scenario = std::move(*sc);
  }
  return s;
}

namespace {

// One robot's tick, indented: its inputs, its colony's step, what it shows.
void print_tick(const kilobot::RobotLoop& loop, std::size_t tick, const kilobot::TickRecord& rec,
                const std::vector<std::uint32_t>& before_state, const std::vector<std::uint32_t>& after_state,
                const std::string& indent, std::ostream& out) {
  if (loop.is_fsm()) {
    out << indent << "the FSM: " << reaction_text(loop, rec, after_state) << "\n";
    return;
  }
  const auto& m = loop.model();
  const Configuration before = colony_part(loop, before_state), after = colony_part(loop, after_state);
  if (rec.status == model::StepStatus::halted) {
    out << indent << "the colony does not act (halted): the robot stays stopped\n";
  } else {
    std::ostringstream step;
    print_step_text(m, tick, rec.status, rec.choice, before, after, step);
    std::istringstream lines(step.str());
    std::string heading;
    std::getline(lines, heading);  // "step N: status": the caller says which tick it is
    for (std::string line; std::getline(lines, line);) out << indent << line.substr(std::min<std::size_t>(2, line.size())) << "\n";
    if (rec.status == model::StepStatus::error) out << indent << error_text(m, rec.error) << "\n";
  }
}

}  // namespace

RobotTrace robot_trace(const explorer::Trace& trace, const explorer::RobotSystem& system) {
  RobotTrace t{trace.states, {}, trace.loop_start, trace.terminal_loop};
  for (const auto& label : trace.labels) t.ticks.push_back(system.tick_record(label));
  return t;
}

void print_robot_trace(const RobotTrace& t, const kilobot::RobotLoop& loop, std::ostream& out) {
  out << fmt::format("      initial: {}\n               {}\n", loop.controller_text(t.states.front()),
                     shows(loop, t.states.front()));
  const std::size_t n = t.ticks.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (n > 2 * kShownTicks && i == kShownTicks) {
      out << fmt::format("      ... {} ticks not shown (every tick is in the trace of --trace-dir and --json) ...\n",
                         n - 2 * kShownTicks);
      i = n - kShownTicks - 1;
      continue;
    }
    const auto& rec = t.ticks[i];
    out << fmt::format("      tick {}: {}\n", i + 1, loop.input_text(rec.input));
    print_tick(loop, i + 1, rec, t.states[i], t.states[i + 1], "        ", out);
    out << fmt::format("        robot: {}\n", shows(loop, t.states[i + 1]));
    if (t.loop_start && i + 1 == n && !t.terminal_loop) {
      out << fmt::format("      (back to the state after tick {}: the cycle repeats)\n", *t.loop_start);
    }
  }
  if (t.terminal_loop) out << "      (a terminal state: it stays so forever)\n";
}

std::optional<SwarmModels> swarm_models(const RunnableModel& base, const std::string& file, bool strict,
                                        const kilobot::Scenario& scenario, std::ostream& err) {
  SwarmModels out;
  for (std::size_t r = 0; r < scenario.robots.size(); ++r) {
    if (scenario.robots[r].leader) continue;
    if (!base.uses_wildcards) {
      out.models.push_back(base.compiled.get());
      continue;
    }
    ExpansionOptions e;
    e.robots = static_cast<std::uint32_t>(scenario.robots.size());
    e.id = static_cast<std::uint32_t>(r);
    e.wildcards = std::string(model::to_string(base.expansion.flavour));
    e.robots_given = true;
    auto m = read_runnable(file, strict, e, err);
    if (!m) return std::nullopt;
    out.models.push_back(m->compiled.get());
    out.owned.push_back(std::move(m));
  }
  return out;
}

SwarmTrace swarm_trace(const explorer::Trace& trace, const explorer::SwarmSystem& system) {
  SwarmTrace t{trace.states, {}, trace.loop_start, trace.terminal_loop};
  for (const auto& label : trace.labels) t.ticks.push_back(system.swarm_record(label));
  return t;
}

namespace {

std::vector<std::uint32_t> part(const kilobot::SwarmLoop& swarm, const std::vector<std::uint32_t>& state,
                                std::size_t k) {
  auto s = swarm.robot_state(state, k);
  return {s.begin(), s.end()};
}

// One tick of a swarm as the traces write it.
nlohmann::json swarm_tick_json(const kilobot::SwarmLoop& swarm, const kilobot::SwarmRecord& record,
                               std::span<const std::uint32_t> after, std::uint64_t tick) {
  nlohmann::json robots = nlohmann::json::array();
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
    nlohmann::json j = tick_json(swarm.loop(k), record.ticks[k], swarm.robot_state(after, k));
    j["robot"] = swarm.robot_of(k);
    robots.push_back(std::move(j));
  }
  nlohmann::json heard = nlohmann::json::array();
  for (auto l : record.heard) heard.push_back({swarm.scenario().links[l].from, swarm.scenario().links[l].to});
  return {
      {"tick", tick}, {"heard", std::move(heard)}, {"robots", std::move(robots)}, {"state", swarm.state_text(after)}};
}

std::string heard_text(const kilobot::SwarmLoop& swarm, const kilobot::SwarmRecord& rec, std::size_t robot) {
  std::string from;
  for (auto l : rec.heard) {
    if (swarm.scenario().links[l].to == robot) from += fmt::format("{}{}", from.empty() ? "" : ", ", swarm.scenario().links[l].from);
  }
  return from.empty() ? "hears nobody" : fmt::format("hears robot{} {}", from.find(',') == std::string::npos ? "" : "s", from);
}

}  // namespace

void print_swarm_trace(const SwarmTrace& t, const kilobot::SwarmLoop& swarm, std::ostream& out) {
  out << "      initial:\n";
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
    const auto& loop = swarm.loop(k);
    const auto s = part(swarm, t.states.front(), k);
    out << fmt::format("        robot {}: {}; {}\n", swarm.robot_of(k), loop.controller_text(s), shows(loop, s));
  }
  const std::size_t n = t.ticks.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (n > 2 * kShownTicks && i == kShownTicks) {
      out << fmt::format("      ... {} ticks not shown (every tick is in the trace of --trace-dir and --json) ...\n",
                         n - 2 * kShownTicks);
      i = n - kShownTicks - 1;
      continue;
    }
    out << fmt::format("      tick {}:\n", i + 1);
    for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
      const auto& loop = swarm.loop(k);
      const auto& rec = t.ticks[i].ticks[k];
      const auto before = part(swarm, t.states[i], k), after = part(swarm, t.states[i + 1], k);
      out << fmt::format("        robot {} {}: {}\n", swarm.robot_of(k), heard_text(swarm, t.ticks[i], swarm.robot_of(k)),
                         loop.input_text(rec.input));
      print_tick(loop, i + 1, rec, before, after, "          ", out);
      out << fmt::format("          now: {}\n", shows(loop, after));
    }
    if (t.loop_start && i + 1 == n && !t.terminal_loop) {
      out << fmt::format("      (back to the state after tick {}: the cycle repeats)\n", *t.loop_start);
    }
  }
  if (t.terminal_loop) out << "      (a terminal state: it stays so forever)\n";
}

nlohmann::json swarm_trace_json(const SwarmTrace& t, const kilobot::SwarmLoop& swarm, const RunnableModel* r,
                                const std::string& file, model::Mode mode, const RobotSetup& setup,
                                const std::string& what) {
  nlohmann::json doc = header_of(swarm.loop(0), r, file, mode);
  doc["format"] = "xpmc-swarm-trace";
  doc["profile"] = setup.profile_path.empty() ? nlohmann::json("kilobot") : nlohmann::json(setup.profile_path);
  doc["scenario"] = setup.scenario_path;
  doc["evidence"] = what;
  doc["initial_state"] = swarm.state_text(t.states.front());
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < t.ticks.size(); ++i)
    steps.push_back(swarm_tick_json(swarm, t.ticks[i], t.states[i + 1], i + 1));
  doc["steps"] = std::move(steps);
  doc["result"] = swarm.error_state(t.states.back()) ? "error" : t.loop_start ? "lasso" : "path";
  if (t.loop_start) doc["loop_start"] = *t.loop_start;
  doc["final"] = swarm.state_text(t.states.back());
  return doc;
}

nlohmann::json robot_trace_json(const RobotTrace& t, const kilobot::RobotLoop& loop, const RunnableModel* r,
                                const std::string& file, model::Mode mode, const RobotSetup& setup,
                                const std::string& what) {
  nlohmann::json doc = header_of(loop, r, file, mode);
  doc["format"] = "xpmc-robot-trace";
  doc["profile"] = setup.profile_path.empty() ? nlohmann::json("kilobot") : nlohmann::json(setup.profile_path);
  doc["scenario"] = setup.scenario_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(setup.scenario_path);
  doc["evidence"] = what;
  doc["initial_state"] = loop.state_text(t.states.front());
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < t.ticks.size(); ++i) {
    nlohmann::json j = tick_json(loop, t.ticks[i], t.states[i + 1]);
    j["tick"] = i + 1;
    j["state"] = loop.state_text(t.states[i + 1]);
    steps.push_back(std::move(j));
  }
  doc["steps"] = std::move(steps);
  const auto& last = t.states.back();
  doc["result"] = loop.error_state(last)         ? "error"
                  : last[loop.halted_word()] != 0 ? "halted"
                  : t.loop_start                 ? "lasso"
                                                 : "path";
  if (t.loop_start) doc["loop_start"] = *t.loop_start;
  doc["final"] = loop.state_text(last);
  return doc;
}

ExpansionOptions read_trace_expansion(const nlohmann::json& trace) {
  const auto& ex = trace_field(trace, "expansion", "");
  trace_fields_only(ex, {"robots", "id", "wildcards", "used"}, "", "expansion");
  ExpansionOptions e;
  e.robots =
      static_cast<std::uint32_t>(trace_count(ex, "robots", "", std::numeric_limits<std::uint32_t>::max(), "expansion"));
  if (e.robots == 0) reject("", "expansion.robots", "0: a model runs on at least one robot");
  e.id = static_cast<std::uint32_t>(trace_count(ex, "id", "", std::numeric_limits<std::uint32_t>::max(), "expansion"));
  e.wildcards = trace_string(ex, "wildcards", "", "expansion");
  if (!model::parse_wildcard_flavour(e.wildcards)) {
    reject("", "expansion.wildcards", fmt::format("'{}' is not every-id or every-other-id", e.wildcards));
  }
  if (!trace_field(ex, "used", "", "expansion").is_boolean()) {
    reject("", "expansion.used", fmt::format("{} is not true or false", json_text(ex.at("used"))));
  }
  e.robots_given = true;
  return e;
}

std::string count_claim(const explorer::TransitionSystem& system,
                        const std::vector<std::span<const std::uint32_t>>& states, const EvidenceClaim& claim) {
  const std::string& word = claim.count_word;
  std::uint32_t w = 0;
  while (w < system.word_count() && system.word_text(w) != word) ++w;
  if (w == system.word_count()) return fmt::format("nothing the model counts is '{}'", word);
  const std::uint64_t last = states.back()[w];
  if (claim.count_value && last != *claim.count_value) return fmt::format("{} is {} in the last state", word, last);
  if (claim.count_value) return {};
  if (claim.count_bound && last <= *claim.count_bound) {
    return fmt::format("{} is {} in the last state, within the bound", word, last);
  }
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    if (claim.count_bound && states[i][w] > *claim.count_bound) {
      return fmt::format(
          "{} is already {} in state {} of the trace (0: the initial one), past the bound before the last state", word,
          states[i][w], i);
    }
    if (states[i][w] >= last) {
      return fmt::format(
          "{} is {} in the last state, no more than the {} of state {} of the trace (0: the initial one)", word, last,
          states[i][w], i);
    }
  }
  return {};
}

namespace {

// Checks one robot's tick for the fields it has and their types, against
// the controller; returns the recorded choices (a colony) for messages.
void check_tick_fields(const kilobot::RobotLoop& loop, const nlohmann::json& tick, const std::string& where,
                       bool in_swarm) {
  if (loop.is_fsm() && in_swarm) {
    trace_fields_only(tick, {"received", "answers", "robot", "status", "fsm", "configuration", "led", "motion", "sent"},
                      where);
  } else if (loop.is_fsm()) {
    trace_fields_only(
        tick, {"received", "answers", "tick", "status", "fsm", "configuration", "led", "motion", "sent", "state"},
        where);
  } else if (in_swarm) {
    trace_fields_only(
        tick, {"received", "answers", "robot", "status", "choices", "error", "configuration", "led", "motion", "sent"},
        where);
  } else {
    trace_fields_only(tick,
                      {"received", "answers", "tick", "status", "choices", "error", "configuration", "led", "motion",
                       "sent", "state"},
                      where);
  }
  const std::string what = loop.is_fsm() ? "the FSM" : "the colony";
  auto objects = [&](std::string_view key) {
    const auto& list = trace_field(tick, key, where);
    if (!list.is_array()) reject(where, key, fmt::format("{} is not an array", json_text(list)));
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string f = fmt::format("{}[{}]", key, i);
      if (!list[i].is_string()) reject(where, f, fmt::format("{} is not an object's name", json_text(list[i])));
      if (!loop.find_object(list[i].get<std::string>())) {
        reject(where, f, fmt::format("'{}' is no object of {}", list[i].get<std::string>(), what));
      }
    }
  };
  objects("received");
  objects("sent");
  const auto& answers = trace_field(tick, "answers", where);
  if (!answers.is_array()) reject(where, "answers", fmt::format("{} is not an array", json_text(answers)));
  for (std::size_t i = 0; i < answers.size(); ++i) {
    const std::string f = fmt::format("answers[{}]", i);
    const std::string who = loop.is_fsm() ? "sensor" : "agent";
    trace_fields_only(answers[i], {who, "response"}, where, f);
    const std::string name = trace_string(answers[i], who, where, f);
    if (!loop.is_fsm()) {
      const auto& agents = loop.model().agents();
      if (std::none_of(agents.begin(), agents.end(), [&](const auto& a) { return a.name == name; })) {
        reject(where, f + ".agent", fmt::format("the colony has no agent '{}'", name));
      }
    } else if (!loop.find_object(name)) {
      reject(where, f + ".sensor", fmt::format("'{}' is no object of the FSM", name));
    }
    const std::string response = trace_string(answers[i], "response", where, f);
    if (!loop.find_object(response))
      reject(where, f + ".response", fmt::format("'{}' is no object of {}", response, what));
  }
  const std::string status = trace_string(tick, "status", where);
  if (status != "finished" && status != "halted" && status != "error") {
    reject(where, "status", fmt::format("'{}' is not finished, halted or error", status));
  }
  if (loop.is_fsm()) {
    const auto& fsm = trace_field(tick, "fsm", where);
    trace_fields_only(fsm, {"transition", "last_message"}, where, "fsm");
    const auto& t = trace_field(fsm, "transition", where, "fsm");
    if (!t.is_null()) {
      const auto n = trace_value_count(t, where, "fsm.transition", std::numeric_limits<std::uint32_t>::max());
      if (n >= loop.fsm().transitions.size()) {
        reject(where, "fsm.transition",
               fmt::format("the FSM has no transition {} (it has {})", n, loop.fsm().transitions.size()));
      }
    }
    const auto& last = trace_field(fsm, "last_message", where, "fsm");
    if (!last.is_null() && (!last.is_string() || !loop.find_object(last.get<std::string>()))) {
      reject(where, "fsm.last_message", fmt::format("{} is no object of the FSM", json_text(last)));
    }
  } else {
    read_choices(loop.model(), trace_field(tick, "choices", where), where);
    if (status == "error") trace_field(tick, "error", where);
    if (status != "error" && tick.contains("error")) reject(where, "error", "only a tick whose step fails has one");
  }
  trace_string(tick, "configuration", where);
  const std::string led = trace_string(tick, "led", where), motion = trace_string(tick, "motion", where);
  if (!kilobot::parse_colour(led)) reject(where, "led", fmt::format("'{}' is no LED colour", led));
  if (!kilobot::parse_motion(motion)) reject(where, "motion", fmt::format("'{}' is no motion", motion));
}

// A successor of the state before a tick, and the tick that leads there as the trace would write it.
struct Candidate {
  std::size_t index;
  nlohmann::json tick;
};

std::string value_text(const nlohmann::json& v, std::string_view field) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    return s.find('\n') == std::string::npos ? "'" + s + "'" : "\n" + s + "\n";
  }
  if (field == "choices" && v.is_array()) {  // as written by choices_json
    if (v.empty()) return "no program (every agent idles, or the colony halted)";
    std::string out;
    for (const auto& c : v) {
      if (!c.is_object()) return json_text(v);
      out += fmt::format("{}{} runs program {}", out.empty() ? "" : "; ", c.value("agent", "?"),
                         json_text(c.value("program", nlohmann::json())));
      if (c.contains("alternatives") && c["alternatives"].is_array() && !c["alternatives"].empty()) {
        out += fmt::format(" (alternatives {})", json_text(c["alternatives"]));
      }
    }
    return out;
  }
  return json_text(v);
}

// Sorted: received messages and heard links are compared as multisets.
nlohmann::json sorted(const nlohmann::json& v) {
  if (!v.is_array()) return v;
  std::vector<nlohmann::json> items(v.begin(), v.end());
  std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) { return a.dump() < b.dump(); });
  return nlohmann::json(items);
}

// One field a tick's candidates are narrowed by.
struct Stage {
  std::string where, field;
  const nlohmann::json* recorded;
  std::function<const nlohmann::json&(const Candidate&)> derived;
  bool multiset = false;
  std::string note;  // said when no candidate agrees
};

// Keeps the candidates that agree with the trace, stage after stage; the
// first stage none agrees with is the field the trace gets wrong.
void narrow(std::vector<Candidate>& candidates, const std::vector<Stage>& stages, bool reach_state) {
  for (const Stage& s : stages) {
    const nlohmann::json recorded = s.multiset ? sorted(*s.recorded) : *s.recorded;
    std::vector<Candidate> kept;
    for (auto& c : candidates) {
      if (same_json(recorded, s.multiset ? sorted(s.derived(c)) : s.derived(c))) kept.push_back(std::move(c));
    }
    if (!kept.empty()) {
      candidates = std::move(kept);
      continue;
    }
    std::vector<std::string> values;
    for (const auto& c : candidates) {
      std::string v = value_text(s.derived(c), s.field);
      if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(std::move(v));
    }
    constexpr std::size_t kShown = 6;
    std::string list;
    for (std::size_t i = 0; i < values.size() && i < kShown; ++i) list += (i ? " | " : "") + values[i];
    if (values.size() > kShown) list += fmt::format(" | ... ({} in all)", values.size());
    reject(
        s.where, s.field,
        fmt::format("the trace says {}, but {} {}{}", value_text(*s.recorded, s.field),
                    reach_state ? "the ticks that lead to the recorded state have" : "the ticks that can follow have",
                    values.size() == 1 ? list : "one of: " + list, s.note));
  }
}

// The stages of one robot's tick (`pick` gives the candidate's JSON of it).
void robot_stages(const kilobot::RobotLoop& loop, const nlohmann::json& tick, const std::string& where,
                  std::function<const nlohmann::json&(const Candidate&)> pick, std::vector<Stage>& out) {
  std::vector<std::string> keys = {"received", "answers", "status", loop.is_fsm() ? "fsm" : "choices"};
  if (!loop.is_fsm() && tick.contains("error")) keys.push_back("error");
  for (const char* k : {"configuration", "led", "motion", "sent"}) keys.push_back(k);
  for (const auto& key : keys) {
    out.push_back({where,
                   key,
                   &tick.at(key),
                   [pick, key](const Candidate& c) -> const nlohmann::json& {
                     static const nlohmann::json none;
                     const auto& j = pick(c);
                     return j.contains(key) ? j.at(key) : none;
                   },
                   key == "received" || key == "answers",
                   {}});
  }
}

std::string robots_list(const kilobot::SwarmLoop& swarm) {
  std::string out;
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) out += fmt::format("{}{}", k ? ", " : "", swarm.robot_of(k));
  return out;
}

std::string links_list(const kilobot::Scenario& scenario) {
  std::string out;
  for (const auto& l : scenario.links) out += fmt::format("{}[{}, {}]", out.empty() ? "" : ", ", l.from, l.to);
  return out.empty() ? "none" : out;
}

// The structure of a swarm tick: its links and robots as the scenario has them.
void check_swarm_tick(const kilobot::SwarmLoop& swarm, const nlohmann::json& step, const std::string& where) {
  trace_fields_only(step, {"tick", "heard", "robots", "state"}, where);
  const auto& scenario = swarm.scenario();
  const auto& heard = trace_field(step, "heard", where);
  if (!heard.is_array()) reject(where, "heard", fmt::format("{} is not an array of links", json_text(heard)));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> seen;
  for (std::size_t i = 0; i < heard.size(); ++i) {
    const std::string f = fmt::format("heard[{}]", i);
    const auto& pair = heard[i];
    if (!pair.is_array() || pair.size() != 2)
      reject(where, f, fmt::format("{} is not a link [from, to]", json_text(pair)));
    const auto from = trace_value_count(pair[0], where, f, std::numeric_limits<std::uint32_t>::max());
    const auto to = trace_value_count(pair[1], where, f, std::numeric_limits<std::uint32_t>::max());
    for (std::uint64_t r : {from, to}) {
      if (r >= swarm.robot_count()) {
        reject(where, f,
               fmt::format("the scenario has no robot {} (it has robots 0 to {})", r, swarm.robot_count() - 1));
      }
    }
    if (from == to) reject(where, f, fmt::format("[{}, {}] is a self-link: a robot does not hear itself", from, to));
    if (std::none_of(scenario.links.begin(), scenario.links.end(),
                     [&](const auto& l) { return l.from == from && l.to == to; })) {
      reject(where, f,
             fmt::format("[{}, {}] is no link of the scenario (its links: {})", from, to, links_list(scenario)));
    }
    if (std::find(seen.begin(), seen.end(), std::pair{from, to}) != seen.end()) {
      reject(where, f, fmt::format("link [{}, {}] is heard twice", from, to));
    }
    if (swarm.follower_of(to) < 0) reject(where, f, fmt::format("robot {} is a leader: it hears nothing", to));
    seen.emplace_back(from, to);
  }
  const auto& robots = trace_field(step, "robots", where);
  if (!robots.is_array() || robots.size() != swarm.follower_count()) {
    reject(where, "robots",
           fmt::format("{} is not one tick per follower (robots {})",
                       robots.is_array() ? fmt::format("{} entries", robots.size()) : json_text(robots),
                       robots_list(swarm)));
  }
  for (std::size_t k = 0; k < robots.size(); ++k) {
    const std::string f = fmt::format("robots[{}]", k);
    const auto r = trace_count(robots[k], "robot", where, std::numeric_limits<std::uint32_t>::max(), f);
    if (r >= swarm.robot_count()) {
      reject(where, f + ".robot",
             fmt::format("the scenario has no robot {} (it has robots 0 to {})", r, swarm.robot_count() - 1));
    }
    if (swarm.follower_of(r) < 0) reject(where, f + ".robot", fmt::format("robot {} is a leader: it has no tick", r));
    if (r != swarm.robot_of(k)) {
      reject(where, f + ".robot",
             fmt::format("robot {} is not the follower at this place (the followers in order: robots {})", r,
                         robots_list(swarm)));
    }
    check_tick_fields(swarm.loop(k), robots[k], fmt::format("{}: robot {}", where, r), true);
  }
}

std::vector<Candidate> all_candidates(std::size_t count, const std::function<std::string(std::size_t)>& state_of,
                                      const std::string& recorded, bool& reach_state) {
  std::vector<Candidate> out;
  for (std::size_t k = 0; k < count; ++k) {
    if (state_of(k) == recorded) out.push_back({k, {}});
  }
  reach_state = !out.empty();
  if (!reach_state) {
    for (std::size_t k = 0; k < count; ++k) out.push_back({k, {}});
  }
  return out;
}

}  // namespace

int replay_robot_trace(const nlohmann::json& trace, const std::string& trace_path, const std::string& file,
                       bool strict, std::ostream& out, std::ostream& err) {
  const bool is_swarm = trace.at("format") == "xpmc-swarm-trace";
  trace_fields_only(trace,
                    {"format", "version", "file", "controller", "mode", "expansion", "initial", "profile", "scenario",
                     "evidence", "initial_state", "steps", "result", "loop_start", "final"},
                    "");
  check_trace_version(trace);
  const ExpansionOptions expansion = read_trace_expansion(trace);
  const std::string mode_name = trace_string(trace, "mode", "");
  const auto mode = model::parse_mode(mode_name);
  if (!mode) reject("", "mode", fmt::format("'{}' is not a mode ({})", mode_name, model::kModeNames.alternatives()));
  const std::string traced_file = trace_string(trace, "file", "");
  const std::string profile = trace_string(trace, "profile", "");
  const auto& scenario_field = trace_field(trace, "scenario", "");
  if (!scenario_field.is_string() && !(scenario_field.is_null() && !is_swarm)) {
    reject("", "scenario",
           fmt::format("{} is not a scenario file{}", json_text(scenario_field), is_swarm ? "" : " or null"));
  }
  const std::string scenario = scenario_field.is_null() ? "" : scenario_field.get<std::string>();
  if (profile.empty()) reject("", "profile", "empty: it is \"kilobot\" (the built-in profile) or a profile file");
  if (scenario_field.is_string() && scenario.empty()) {
    reject("", "scenario", fmt::format("empty: it is a scenario file{}", is_swarm ? "" : ", or null for free inputs"));
  }
  trace_string(trace, "evidence", "");
  bool fsm = false;
  if (trace.contains("controller")) {
    if (trace.at("controller") != "fsm") {
      reject("", "controller",
             fmt::format("{} is not \"fsm\" (the field is there only for an FSM)", json_text(trace.at("controller"))));
    }
    fsm = true;
  }
  if (fsm != names_fsm(file)) {
    reject("", "controller",
           fsm ? "the trace is an FSM's: replay it with the FSM it names"
               : "the trace is a colony's: replay it with its Lulu file");
  }
  auto setup = read_robot_setup(profile == "kilobot" ? "" : profile, scenario, err);
  if (!setup) return kExitBadInput;
  if (is_swarm != setup->scenario.swarm()) {
    reject("", "scenario",
           is_swarm ? "a swarm trace needs the scenario of a swarm"
                    : "a robot trace has the scenario of one robot, not of a swarm");
  }
  auto controller = read_controller(file, strict, expansion, err);
  if (!controller) return kExitBadInput;
  const RunnableModel* runnable = controller->colony.get();
  model::Diagnostics d;
  auto report = [&]() {
    if (setup->scenario_file) {
      err << model::render(d, *setup->scenario_file);
    } else if (runnable) {
      err << model::render(d, *runnable->source);
    } else {
      for (const auto& x : d.all()) err << fmt::format("xpmc: error: {}\n", x.message);
    }
    return kExitBadInput;
  };
  const auto& steps = trace_field(trace, "steps", "");
  if (!steps.is_array()) reject("", "steps", fmt::format("{} is not an array", json_text(steps)));
  ReplayedEnd end;
  end.unit = "tick";
  std::vector<std::vector<std::uint32_t>> states;
  std::uint64_t n = 0;

  if (is_swarm) {
    std::vector<kilobot::Controller> controllers;
    std::optional<SwarmModels> models;
    if (fsm) {
      for (const auto& r : setup->scenario.robots) {
        if (!r.leader) controllers.push_back(controller->controller());
      }
    } else {
      models = swarm_models(*runnable, file, strict, setup->scenario, err);
      if (!models) return kExitBadInput;
      for (const auto* m : models->models) controllers.push_back({m, nullptr});
    }
    explorer::SwarmSystem system(controllers, setup->profile, *mode, setup->scenario, d);
    if (d.has_errors()) return report();
    kilobot::SwarmLoop swarm = system.swarm();  // replayed on its own copy
    nlohmann::json header = header_of(swarm.loop(0), runnable, traced_file, *mode);
    require_header(trace, header);
    states.push_back(swarm.initial());
    require_same(trace_field(trace, "initial_state", ""), swarm.state_text(states.back()), "", "initial_state");
    for (const auto& step : steps) {
      ++n;
      const std::string where = fmt::format("tick {}", n);
      check_swarm_tick(swarm, step, where);
      const auto number = trace_count(step, "tick", where, std::numeric_limits<std::uint64_t>::max());
      if (number != n) reject(where, "tick", fmt::format("the trace numbers it {}", number));
      const std::string recorded = trace_string(step, "state", where);
      const auto& current = states.back();
      const auto status = swarm.expand(current);
      if (status != model::StepStatus::finished || swarm.successor_count() == 0) {
        reject(where, "tick",
               fmt::format("no tick follows the state before it ({})",
                           status == model::StepStatus::error    ? "a robot is in its error state"
                           : status == model::StepStatus::halted ? "every follower halted"
                                                                 : "the scenario allows no input there"));
      }
      bool reach_state = false;
      auto candidates = all_candidates(
          swarm.successor_count(), [&](std::size_t k) { return swarm.state_text(swarm.successor(k)); }, recorded,
          reach_state);
      for (auto& c : candidates)
        c.tick = swarm_tick_json(swarm, swarm.successor_record(c.index), swarm.successor(c.index), n);
      std::vector<Stage> stages;
      stages.push_back(
          {where, "heard", &step.at("heard"),
           [](const Candidate& c) -> const nlohmann::json& { return c.tick.at("heard"); }, true,
           setup->scenario.hearing == kilobot::Hearing::always
               ? " (hearing = \"always\": a follower that can hear hears every link that carries a message)"
               : ""});
      for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
        robot_stages(
            swarm.loop(k), step.at("robots")[k], fmt::format("{}: robot {}", where, swarm.robot_of(k)),
            [k](const Candidate& c) -> const nlohmann::json& { return c.tick.at("robots")[k]; }, stages);
      }
      stages.push_back({where,
                        "state",
                        &step.at("state"),
                        [](const Candidate& c) -> const nlohmann::json& { return c.tick.at("state"); },
                        false,
                        {}});
      narrow(candidates, stages, reach_state);
      require_same(step, candidates.front().tick, where);
      const auto s = swarm.successor(candidates.front().index);
      states.emplace_back(s.begin(), s.end());
    }
    const auto& last = states.back();
    end.kind = ReplayedEnd::Kind::swarm;
    for (const auto& s : states) end.states.push_back(swarm.state_text(s));
    end.final_text = end.states.back();
    end.error = swarm.error_state(last);
    const auto status = swarm.expand(last);
    end.halted = status == model::StepStatus::halted;
    end.terminal = status != model::StepStatus::finished || swarm.successor_count() == 0;
    for (std::size_t k = 0; k < swarm.follower_count() && end.why_not_halted.empty(); ++k) {
      if (swarm.robot_state(last, k)[swarm.loop(k).halted_word()] == 0) {
        end.why_not_halted = fmt::format("robot {} has not halted", swarm.robot_of(k));
      }
    }
    end.why_not_terminal =
        fmt::format("{} tick{} can follow it", swarm.successor_count(), swarm.successor_count() == 1 ? "" : "s");
    end.check_count = [&](const EvidenceClaim& claim) {
      std::vector<std::span<const std::uint32_t>> spans(states.begin(), states.end());
      return count_claim(system, spans, claim);
    };
    check_trace_end(trace, end);
    out << fmt::format("{}: replayed {} tick{} of the swarm of {}: every tick is allowed and gives the recorded "
                       "state\n",
                       trace_path, n, n == 1 ? "" : "s", file);
    return end.error ? kExitViolated : kExitHolds;
  }

  explorer::RobotSystem system(controller->controller(), setup->profile, *mode, setup->scenario, d);
  if (d.has_errors()) return report();
  kilobot::RobotLoop loop = system.loop();  // replayed on its own copy
  require_header(trace, header_of(loop, runnable, traced_file, *mode));
  states.push_back(loop.initial());
  require_same(trace_field(trace, "initial_state", ""), loop.state_text(states.back()), "", "initial_state");
  for (const auto& step : steps) {
    ++n;
    const std::string where = fmt::format("tick {}", n);
    check_tick_fields(loop, step, where, false);
    const auto number = trace_count(step, "tick", where, std::numeric_limits<std::uint64_t>::max());
    if (number != n) reject(where, "tick", fmt::format("the trace numbers it {}", number));
    const std::string recorded = trace_string(step, "state", where);
    const auto& current = states.back();
    const auto status = loop.expand(current);
    if (status != model::StepStatus::finished || loop.successor_count() == 0) {
      reject(where, "tick",
             fmt::format("no tick follows the state before it ({})",
                         status == model::StepStatus::error    ? "the robot is in its error state"
                         : status == model::StepStatus::halted ? "the robot halted"
                                                               : "the scenario allows no input there"));
    }
    bool reach_state = false;
    auto candidates = all_candidates(
        loop.successor_count(), [&](std::size_t k) { return loop.state_text(loop.successor(k)); }, recorded,
        reach_state);
    for (auto& c : candidates) {
      c.tick = tick_json(loop, loop.successor_record(c.index), loop.successor(c.index));
      c.tick["tick"] = n;
      c.tick["state"] = loop.state_text(loop.successor(c.index));
    }
    std::vector<Stage> stages;
    robot_stages(
        loop, step, where, [](const Candidate& c) -> const nlohmann::json& { return c.tick; }, stages);
    stages.push_back({where,
                      "state",
                      &step.at("state"),
                      [](const Candidate& c) -> const nlohmann::json& { return c.tick.at("state"); },
                      false,
                      {}});
    narrow(candidates, stages, reach_state);
    require_same(step, candidates.front().tick, where);
    const auto s = loop.successor(candidates.front().index);
    states.emplace_back(s.begin(), s.end());
  }
  const auto& last = states.back();
  end.kind = ReplayedEnd::Kind::robot;
  for (const auto& s : states) end.states.push_back(loop.state_text(s));
  end.final_text = end.states.back();
  end.error = loop.error_state(last);
  end.halted = last[loop.halted_word()] != 0;
  const auto status = loop.expand(last);
  end.terminal = status != model::StepStatus::finished || loop.successor_count() == 0;
  end.why_not_halted = loop.is_fsm() ? "an FSM never halts" : "the robot has not halted (its colony can still act)";
  end.why_not_terminal =
      fmt::format("{} tick{} can follow it", loop.successor_count(), loop.successor_count() == 1 ? "" : "s");
  end.check_count = [&](const EvidenceClaim& claim) {
    std::vector<std::span<const std::uint32_t>> spans(states.begin(), states.end());
    return count_claim(system, spans, claim);
  };
  check_trace_end(trace, end);
  out << fmt::format("{}: replayed {} tick{} of {} in its control loop: every tick is allowed and gives the "
                     "recorded state\n",
                     trace_path, n, n == 1 ? "" : "s", file);
  return end.error ? kExitViolated : kExitHolds;
}

}  // namespace xpmc::cli
