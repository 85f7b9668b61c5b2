// A robot's controller in its closed loop (a colony or an FSM,
// kilobot_abstraction/robot.hpp) as an LTS over an alphabet both kinds
// share, so that they can be compared (equivalence.hpp) and minimised.
//
// Per tick, from robot state s to s':
//   - messages arrived (or the input module answered): an input action
//     `in(G,R,answer=S_all)` to an intermediate state of (s, input), then
//   - the observables after the tick differ from before (the LED, the
//     motion, the message sent, as chosen by Observe): an output action
//     `out(led=red, motion=stop, sent={R})` giving the whole observation
//     after the tick; otherwise a silent step tau;
//   - nothing arrived: the output action alone, or tau when nothing
//     observable changed either.
// A halted or error robot state gets an output action `halted`/`error`
// looping on itself (a stopped robot is not silent: it can be told apart).
// Only what a user of the robot sees is visible, so strong bisimilarity
// compares tick by tick and branching bisimilarity abstracts from the
// ticks a controller needs to decide; the number of ticks is what the
// latency table (controller_diff.hpp) measures instead.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/fsm_export/budget.hpp"
#include "xpmc/fsm_export/lts.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace xpmc::fsm_export {

/// Which observables the output actions show.
struct Observe {
  bool led = true;
  bool motion = true;
  bool sent = true;
  friend bool operator==(const Observe&, const Observe&) = default;
};

struct ControllerLts {
  Lts lts;
  /// Per robot state (in discovery order, [0] initial): its words, and its
  /// LTS state (the robot states are LTS states 0..n-1).
  std::vector<std::vector<std::uint32_t>> robot_states;
  /// Per LTS state: the robot state it is, or for an intermediate state the
  /// robot state the tick left (and `intermediate` set).
  std::vector<std::uint32_t> robot_of;
  std::vector<bool> intermediate;
  std::size_t ticks = 0;  // transitions of the robot loop
  /// False when `max_states` robot states were reached before the end: the
  /// LTS is then a prefix and no verdict on it means anything.
  bool complete = true;
  /// When not complete: which limit stopped it.
  std::optional<std::string> limit;
};

/// Explores the loop breadth-first from its initial state (inputs as its
/// scenario allows: explorer::explore on the loop's RobotSystem, keeping
/// each tick's label) and builds the LTS. Past `max_states` robot states,
/// a count past the explorer's bound, or the time, memory or interrupt of
/// `budget` (its phase named by `phase`), the result is incomplete and
/// says why.
ControllerLts controller_lts(const kilobot::RobotLoop& loop, const Observe& observe,
                             std::size_t max_states = std::numeric_limits<std::size_t>::max(),
                             Budget* budget = nullptr, std::string_view phase = "exploring the loop");

/// The observation of a robot state, as the label of an output action:
/// `out(led=red, motion=stop, sent={R})` (the parts Observe asks for).
std::string observation_label(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> state,
                              const Observe& observe);
/// Whether two robot states show the same observation (what
/// observation_label would print), compared word by word.
bool same_observation(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> a,
                      std::span<const std::uint32_t> b, const Observe& observe);
/// The label of a tick's input action: `in(G,R)` (objects sorted by name),
/// `in(R,answer=S_all)` with the answers' objects; empty for a tick where nothing
/// arrived and nothing was answered.
std::string input_label(const kilobot::RobotLoop& loop, const kilobot::TickInput& input);

}  // namespace xpmc::fsm_export
