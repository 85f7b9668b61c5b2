#include "xpmc/fsm_export/controller_lts.hpp"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include <fmt/format.h>

#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/model/heap.hpp"

namespace xpmc::fsm_export {

bool same_observation(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> a,
                      std::span<const std::uint32_t> b, const Observe& observe) {
  if (observe.led && a[loop.led_word()] != b[loop.led_word()]) return false;
  if (observe.motion && a[loop.motion_word()] != b[loop.motion_word()]) return false;
  if (observe.sent) {
    for (std::size_t i = 0; i < loop.sendable().size(); ++i) {
      if (a[loop.sent_word(i)] != b[loop.sent_word(i)]) return false;
    }
  }
  // halting shows (a green LED), but is also a change of its own
  return a[loop.halted_word()] == b[loop.halted_word()];
}

std::string observation_label(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> state,
                              const Observe& observe) {
  std::vector<std::string> parts;
  if (observe.led) {
    parts.push_back(fmt::format("led={}", kilobot::to_string(static_cast<kilobot::Colour>(state[loop.led_word()]))));
  }
  if (observe.motion) {
    parts.push_back(
        fmt::format("motion={}", kilobot::to_string(static_cast<kilobot::Motion>(state[loop.motion_word()]))));
  }
  if (observe.sent) {
    std::vector<std::string> sent;
    for (std::size_t i = 0; i < loop.sendable().size(); ++i) {
      if (state[loop.sent_word(i)] != 0) sent.push_back(loop.object_names()[loop.sendable()[i]]);
    }
    std::sort(sent.begin(), sent.end());
    parts.push_back(fmt::format("sent={{{}}}", fmt::join(sent, ",")));
  }
  if (state[loop.halted_word()] != 0) parts.push_back("halted");
  return fmt::format("out({})", fmt::join(parts, ", "));
}

std::string input_label(const kilobot::RobotLoop& loop, const kilobot::TickInput& input) {
  std::vector<std::string> received;
  for (model::ObjectId o : input.received) received.push_back(loop.object_names()[o]);
  std::sort(received.begin(), received.end());
  std::vector<std::string> answers;
  // an answer by its object (S_all, B_all, l_S ...): the profile's answers name their request
  for (const auto& answer : input.answers) answers.push_back(loop.object_names()[answer.second]);
  std::sort(answers.begin(), answers.end());
  if (received.empty() && answers.empty()) return {};
  for (const auto& a : answers) received.push_back("answer=" + a);
  return fmt::format("in({})", fmt::join(received, ","));
}

namespace {

// The explorer's limits from a comparison's budget: the time and memory it
// has left, its interrupt and its progress line.
explorer::ExploreOptions explore_options(std::size_t max_states, Budget* budget, std::string_view phase) {
  explorer::ExploreOptions eo;
  eo.keep_edges = true;
  eo.keep_labels = true;
  if (max_states < std::numeric_limits<std::uint32_t>::max()) eo.max_states = max_states;
  if (budget == nullptr) return eo;
  const BudgetLimits& limits = budget->limits();
  if (limits.time_limit > 0) eo.time_limit = std::max(1e-9, limits.time_limit - budget->seconds());
  if (limits.max_memory != 0) {
    // as Budget::check: the process's heap less a sixteenth kept for the
    // report, else the comparison's own structures beside what it retains
    eo.max_memory = model::heap::counting()
                        ? limits.max_memory - limits.max_memory / 16
                        : limits.max_memory - std::min(limits.max_memory - 1, budget->retained());
  }
  eo.interrupt = limits.interrupt;
  if (limits.progress) {
    eo.progress_interval = limits.progress_interval;
    eo.progress = [budget, phase, &limits](const explorer::Progress& p) {
      limits.progress(DiffProgress{phase, p.states, budget->seconds(), p.memory_bytes});
    };
  }
  return eo;
}

// Why an exploration is not the whole loop, in the budget's words.
std::string limit_text(const explorer::ExploreResult& r, const explorer::ExploreOptions& eo, Budget* budget,
                       std::string_view phase, std::size_t max_states, const explorer::TransitionSystem& system) {
  using explorer::Limit;
  switch (r.limit) {
    case Limit::states: return fmt::format("more than {} robot states", max_states);
    case Limit::memory:
      return fmt::format("the memory limit ({} bytes) was reached while {}, with {} bytes in use",
                         budget ? budget->limits().max_memory : eo.max_memory, phase,
                         model::heap::counting() ? model::heap::live() : r.statistics.memory_bytes);
    case Limit::time:
      return fmt::format("the time limit ({} s) was reached while {}", budget ? budget->limits().time_limit : 0.0,
                         phase);
    case Limit::interrupted: return fmt::format("interrupted while {}", phase);
    case Limit::depth:
    case Limit::none: break;
  }
  if (r.internal_error) return fmt::format("internal error: a state outside its domain while {}", phase);
  if (!r.overflows.empty()) {
    return fmt::format("{} passed the count bound {} while {}", system.word_text(r.overflows.front().word),
                       eo.count_bound, phase);
  }
  return {};
}

}  // namespace

ControllerLts controller_lts(const kilobot::RobotLoop& loop, const Observe& observe, std::size_t max_states,
                             Budget* budget, std::string_view phase) {
  ControllerLts out;
  const explorer::RobotSystem system(loop);
  const auto eo = explore_options(max_states, budget, phase);
  const explorer::ExploreResult result = explorer::explore(system, eo);
  const explorer::ExploredGraph& graph = *result.graph;
  if (!result.complete() || !graph.has_labels()) {
    out.complete = false;
    out.limit = limit_text(result, eo, budget, phase, max_states, system);
    if (out.limit->empty()) out.limit = fmt::format("no room for the transitions' labels while {}", phase);
  }
  for (std::uint32_t s = 0; s < graph.size(); ++s) out.robot_states.push_back(graph.words(s));
  LtsBuilder builder;
  // LTS states: robot states get ids as they are found; intermediate states
  // are numbered after all of them.
  struct Pending {
    std::uint32_t from;
    std::string input;
    std::optional<std::string> output;  // none: tau
    std::uint32_t to;
  };
  std::vector<Pending> ticks;
  std::vector<std::pair<std::uint32_t, std::string>> stuck;  // halted or error states
  if (graph.has_labels()) {
    for (std::uint32_t s = 0; s < graph.size(); ++s) {
      if (graph.kind(s) == explorer::StateKind::halted || graph.kind(s) == explorer::StateKind::error) {
        stuck.emplace_back(s, graph.kind(s) == explorer::StateKind::halted ? "halted" : "error");
        continue;
      }
      const auto& state = out.robot_states[s];
      const auto targets = graph.successors(s);
      const auto labels = graph.edge_labels(s);
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const auto& next = out.robot_states[targets[i]];
        const std::string input = input_label(loop, system.tick_record(graph.labels().words(labels[i])).input);
        std::optional<std::string> output;
        if (!same_observation(loop, state, next, observe)) output = observation_label(loop, next, observe);
        if (loop.error_state(next) && !output) output = observation_label(loop, next, observe);
        ++out.ticks;
        ticks.push_back({s, input, std::move(output), targets[i]});
      }
    }
  }
  const auto robots = static_cast<std::uint32_t>(out.robot_states.size());
  builder.reserve_states(robots);
  out.robot_of.resize(robots);
  out.intermediate.assign(robots, false);
  for (std::uint32_t s = 0; s < robots; ++s) out.robot_of[s] = s;
  std::unordered_map<std::string, std::uint32_t> mids;  // (from, input) -> intermediate state
  for (const auto& t : ticks) {
    std::uint32_t from = t.from;
    if (!t.input.empty()) {
      const std::string key = fmt::format("{}|{}", t.from, t.input);
      auto it = mids.find(key);
      if (it == mids.end()) {
        const StateId mid = builder.add_state();
        out.robot_of.push_back(t.from);
        out.intermediate.push_back(true);
        it = mids.emplace(key, mid).first;
        builder.add_transition(t.from, t.input, mid);
      }
      from = it->second;
    }
    if (t.output) {
      builder.add_transition(from, *t.output, t.to);
    } else {
      builder.add_transition(from, kTau, t.to);
    }
  }
  for (const auto& [s, what] : stuck) builder.add_transition(s, what, s);
  builder.set_initial(0);
  out.lts = builder.build();
  return out;
}

}  // namespace xpmc::fsm_export
