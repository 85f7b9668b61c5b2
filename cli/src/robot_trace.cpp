#include "robot_trace.hpp"

#include <fstream>
#include <ostream>
#include <sstream>

#include <fmt/format.h>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "trace_format.hpp"

namespace xpmc::cli {

namespace {

using model::Configuration;

constexpr std::size_t kShownTicks = 15;  // a longer text trace shows its first and last ticks

Configuration colony_part(const kilobot::RobotLoop& loop, const std::vector<std::uint32_t>& state) {
  const auto n = loop.model().word_count();
  return Configuration{{state.begin(), state.begin() + n}};
}

std::vector<std::string> flagged(const kilobot::RobotLoop& loop, const std::vector<std::uint32_t>& state,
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

template <typename Trace, typename Loop>
Trace rebuild_ticks(const explorer::Evidence& evidence, const explorer::ExploredGraph& graph, Loop& loop) {
  Trace t;
  for (std::uint32_t s : evidence.states) t.states.push_back(graph.words(s));
  if (evidence.overflow) t.states.push_back(evidence.overflow->words);
  if (evidence.loop_start) {
    if (*evidence.loop_start + 1 == evidence.states.size() && graph.terminal(evidence.states.back())) {
      t.terminal_loop = true;
    } else {
      t.states.push_back(t.states[*evidence.loop_start]);
    }
    t.loop_start = *evidence.loop_start;
  }
  for (std::size_t i = 0; i + 1 < t.states.size(); ++i) {
    loop.expand(t.states[i]);
    bool found = false;
    for (std::size_t k = 0; k < loop.successor_count() && !found; ++k) {
      const auto s = loop.successor(k);
      if (std::equal(s.begin(), s.end(), t.states[i + 1].begin(), t.states[i + 1].end())) {
        t.ticks.push_back(loop.successor_record(k));
        found = true;
      }
    }
    if (!found) {
      throw std::logic_error(fmt::format("internal error: tick {} of the evidence is not a tick of the robot", i + 1));
    }
  }
  return t;
}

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

RobotTrace rebuild_robot_trace(const explorer::Evidence& evidence, const explorer::ExploredGraph& graph,
                               kilobot::RobotLoop& loop) {
  return rebuild_ticks<RobotTrace>(evidence, graph, loop);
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

SwarmTrace rebuild_swarm_trace(const explorer::Evidence& evidence, const explorer::ExploredGraph& graph,
                               kilobot::SwarmLoop& swarm) {
  return rebuild_ticks<SwarmTrace>(evidence, graph, swarm);
}

namespace {

std::vector<std::uint32_t> part(const kilobot::SwarmLoop& swarm, const std::vector<std::uint32_t>& state,
                                std::size_t k) {
  auto s = swarm.robot_state(state, k);
  return {s.begin(), s.end()};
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
  for (std::size_t i = 0; i < t.ticks.size(); ++i) {
    nlohmann::json robots = nlohmann::json::array();
    for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
      const auto& loop = swarm.loop(k);
      const auto& rec = t.ticks[i].ticks[k];
      const auto after = part(swarm, t.states[i + 1], k);
      nlohmann::json j = input_json(loop, rec.input);
      j["robot"] = swarm.robot_of(k);
      j["status"] = model::to_string(rec.status);
      if (loop.is_fsm()) {
        j["fsm"] = reaction_json(loop, rec);
      } else {
        j["choices"] =
            rec.status == model::StepStatus::halted ? nlohmann::json::array() : choices_json(loop.model(), rec.choice);
        if (rec.status == model::StepStatus::error) j["error"] = error_json(loop.model(), rec.error);
      }
      j["configuration"] = loop.controller_text(after);
      j["led"] = kilobot::to_string(static_cast<kilobot::Colour>(after[loop.led_word()]));
      j["motion"] = kilobot::to_string(static_cast<kilobot::Motion>(after[loop.motion_word()]));
      j["sent"] = flagged(loop, after, loop.sendable(), loop.sent_word(0));
      robots.push_back(std::move(j));
    }
    nlohmann::json heard = nlohmann::json::array();
    for (auto l : t.ticks[i].heard) heard.push_back({swarm.scenario().links[l].from, swarm.scenario().links[l].to});
    steps.push_back({{"tick", i + 1}, {"heard", std::move(heard)}, {"robots", std::move(robots)},
                     {"state", swarm.state_text(t.states[i + 1])}});
  }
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
    const auto& rec = t.ticks[i];
    const auto& after = t.states[i + 1];
    nlohmann::json j = input_json(loop, rec.input);
    j["tick"] = i + 1;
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
    j["state"] = loop.state_text(after);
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

int replay_robot_trace(const nlohmann::json& trace, const std::string& trace_path, const std::string& file,
                       bool strict, std::ostream& out, std::ostream& err) {
  ExpansionOptions expansion;
  const auto& ex = trace.at("expansion");
  expansion.robots = ex.at("robots").get<std::uint32_t>();
  expansion.id = ex.at("id").get<std::uint32_t>();
  expansion.wildcards = ex.at("wildcards").get<std::string>();
  expansion.robots_given = true;
  const auto mode = model::parse_mode(trace.at("mode").get<std::string>());
  if (!mode) throw std::runtime_error("unknown mode '" + trace.at("mode").get<std::string>() + "'");
  const std::string profile = trace.at("profile").get<std::string>();
  const std::string scenario = trace.at("scenario").is_null() ? "" : trace.at("scenario").get<std::string>();
  auto setup = read_robot_setup(profile == "kilobot" ? "" : profile, scenario, err);
  if (!setup) return kExitBadInput;
  const bool fsm = trace.contains("controller") && trace.at("controller") == "fsm";
  if (fsm != names_fsm(file)) {
    throw std::runtime_error(fsm ? "the trace is an FSM's: replay it with the FSM it names"
                                 : "the trace is a colony's: replay it with its Lulu file");
  }
  auto controller = read_controller(file, strict, expansion, err);
  if (!controller) return kExitBadInput;
  const RunnableModel* runnable = controller->colony.get();
  model::Diagnostics d;
  if (trace.at("format") == "xpmc-swarm-trace") {
    if (!setup->scenario.swarm()) throw std::runtime_error("a swarm trace needs the scenario of a swarm");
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
    kilobot::SwarmLoop swarm(controllers, setup->profile, *mode, setup->scenario, d);
    if (d.has_errors()) {
      err << model::render(d, *setup->scenario_file);
      return kExitBadInput;
    }
    std::vector<std::uint32_t> current = swarm.initial();
    if (swarm.state_text(current) != trace.at("initial_state").get<std::string>()) {
      err << fmt::format("xpmc: error: {}: the initial state differs:\n  trace: {}\n  swarm: {}\n", trace_path,
                         trace.at("initial_state").get<std::string>(), swarm.state_text(current));
      return kExitBadInput;
    }
    std::uint64_t n = 0;
    for (const auto& step : trace.at("steps")) {
      ++n;
      swarm.expand(current);
      std::optional<std::size_t> hit;
      for (std::size_t k = 0; k < swarm.successor_count() && !hit; ++k) {
        if (swarm.state_text(swarm.successor(k)) == step.at("state").get<std::string>()) hit = k;
      }
      if (!hit) {
        err << fmt::format("xpmc: error: {}: tick {} cannot happen: no way the links carry messages and no choice "
                           "of the colonies leads from\n{}\nto the recorded\n{}\n",
                           trace_path, n, swarm.state_text(current), step.at("state").get<std::string>());
        return kExitBadInput;
      }
      const auto s = swarm.successor(*hit);
      current.assign(s.begin(), s.end());
    }
    out << fmt::format("{}: replayed {} tick{} of the swarm of {}: every tick is allowed and gives the recorded "
                       "state\n",
                       trace_path, n, n == 1 ? "" : "s", file);
    return swarm.error_state(current) ? kExitViolated : kExitHolds;
  }
  kilobot::RobotLoop loop(controller->controller(), setup->profile, *mode, setup->scenario, d);
  if (d.has_errors()) {
    if (setup->scenario_file) {
      err << model::render(d, *setup->scenario_file);
    } else if (runnable) {
      err << model::render(d, *runnable->source);
    } else {
      for (const auto& x : d.all()) err << fmt::format("xpmc: error: {}\n", x.message);
    }
    return kExitBadInput;
  }
  std::vector<std::uint32_t> current = loop.initial();
  if (loop.state_text(current) != trace.at("initial_state").get<std::string>()) {
    err << fmt::format("xpmc: error: {}: the initial state differs:\n  trace: {}\n  robot: {}\n", trace_path,
                       trace.at("initial_state").get<std::string>(), loop.state_text(current));
    return kExitBadInput;
  }
  std::uint64_t n = 0;
  for (const auto& step : trace.at("steps")) {
    ++n;
    const std::string expected = step.at("state");
    loop.expand(current);
    std::optional<std::size_t> hit;
    for (std::size_t k = 0; k < loop.successor_count() && !hit; ++k) {
      const auto s = loop.successor(k);
      if (loop.state_text(s) == expected) hit = k;
    }
    if (!hit) {
      err << fmt::format("xpmc: error: {}: tick {} cannot happen: no input the scenario allows and no choice of the "
                         "colony leads from\n  {}\n  to the recorded\n  {}\n",
                         trace_path, n, loop.state_text(current), expected);
      return kExitBadInput;
    }
    const auto& rec = loop.successor_record(*hit);
    const nlohmann::json inputs = input_json(loop, rec.input);
    if (inputs.at("received") != step.at("received") || inputs.at("answers") != step.at("answers")) {
      err << fmt::format("xpmc: error: {}: tick {} reaches the recorded state with other inputs ({}) than the "
                         "trace's (received {}, answers {})\n",
                         trace_path, n, loop.input_text(rec.input), step.at("received").dump(),
                         step.at("answers").dump());
      return kExitBadInput;
    }
    const auto s = loop.successor(*hit);
    current.assign(s.begin(), s.end());
  }
  out << fmt::format("{}: replayed {} tick{} of {} in its control loop: every tick is allowed and gives the "
                     "recorded state\n",
                     trace_path, n, n == 1 ? "" : "s", file);
  return loop.error_state(current) ? kExitViolated : kExitHolds;
}

}  // namespace xpmc::cli
