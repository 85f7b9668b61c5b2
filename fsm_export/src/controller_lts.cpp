#include "xpmc/fsm_export/controller_lts.hpp"

#include <algorithm>
#include <deque>
#include <unordered_map>

#include <fmt/format.h>

#include "xpmc/fsm_export/equivalence.hpp"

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

ControllerLts controller_lts(kilobot::RobotLoop& loop, const Observe& observe, std::size_t max_states,
                             Budget* budget, std::string_view phase) {
  ControllerLts out;
  // The bytes of what the exploration holds: per robot state its words
  // twice (the list and the index) with the vectors' and the hash node's
  // overhead; per tick its record and labels.
  std::size_t bytes = 0;
  const std::size_t state_bytes = 2 * (loop.initial().size() * sizeof(std::uint32_t) + sizeof(std::vector<std::uint32_t>)) +
                                  4 * sizeof(void*);
  LtsBuilder builder;
  std::unordered_map<std::vector<std::uint32_t>, std::uint32_t, kilobot::StateWordsHash> index;
  std::deque<std::uint32_t> queue;
  auto robot_state = [&](std::vector<std::uint32_t> w) -> std::optional<std::uint32_t> {
    auto it = index.find(w);
    if (it != index.end()) return it->second;
    if (out.robot_states.size() >= max_states) {
      if (out.complete) out.limit = fmt::format("more than {} robot states", max_states);
      out.complete = false;
      return std::nullopt;
    }
    bytes += state_bytes;
    const auto id = static_cast<std::uint32_t>(out.robot_states.size());
    index.emplace(w, id);
    out.robot_states.push_back(std::move(w));
    queue.push_back(id);
    return id;
  };
  robot_state(loop.initial());
  // LTS states: robot states get ids as they are found; intermediate states
  // are numbered after all of them, once the exploration is over.
  struct Pending {
    std::uint32_t from;
    std::string input;
    std::optional<std::string> output;  // none: tau
    std::uint32_t to;
  };
  std::vector<Pending> ticks;
  std::vector<std::pair<std::uint32_t, std::string>> stuck;  // halted or error states
  while (!queue.empty()) {
    if (budget != nullptr) {
      try {
        budget->check(phase, out.robot_states.size(), bytes);
      } catch (const LimitExceeded& limit) {
        out.complete = false;
        out.limit = limit.what();
        break;
      }
    }
    const std::uint32_t s = queue.front();
    queue.pop_front();
    const std::vector<std::uint32_t> state = out.robot_states[s];
    const auto status = loop.expand(state);
    if (status != model::StepStatus::finished) {
      stuck.emplace_back(s, status == model::StepStatus::halted ? "halted" : "error");
      continue;
    }
    for (std::size_t i = 0; i < loop.successor_count(); ++i) {
      const auto succ = loop.successor(i);
      std::vector<std::uint32_t> next(succ.begin(), succ.end());
      const std::string input = input_label(loop, loop.successor_record(i).input);
      std::optional<std::string> output;
      if (!same_observation(loop, state, next, observe)) output = observation_label(loop, next, observe);
      if (loop.error_state(next) && !output) output = observation_label(loop, next, observe);
      const auto t = robot_state(std::move(next));
      if (!t) continue;
      ++out.ticks;
      bytes += sizeof(Pending) + input.capacity() + (output ? output->capacity() : 0);
      ticks.push_back({s, input, std::move(output), *t});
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
