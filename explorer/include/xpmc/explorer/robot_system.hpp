// One robot in its control loop as a transition system: a state is the
// colony's configuration with the LED, the motors, the halted flag, what
// arrived in the last tick and the message being sent
// (kilobot_abstraction/robot.hpp), one transition per tick. The robot runs
// an XP colony or an event-driven FSM. Atoms: the colony's counts (an FSM:
// `state` and `event`, compared with their names), `led` (off, red, green, blue, white), `motion` (stop,
// straight, left, right), `recv[X]` (X arrived in the last tick) and
// `sent[X]` (the robot broadcasts X), `quiet` (a tick without messages
// would change nothing).
#pragma once

#include <memory>

#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/system.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace xpmc::explorer {

class RobotSystem final : public TransitionSystem {
 public:
  /// `model` must outlive the system. Free inputs; problems throw
  /// std::invalid_argument.
  RobotSystem(const model::CompiledModel& model, const kilobot::Profile& profile, model::Mode mode);
  /// Inputs as `scenario` allows; problems go to `diagnostics`.
  RobotSystem(const model::CompiledModel& model, const kilobot::Profile& profile, model::Mode mode,
              const kilobot::Scenario& scenario, model::Diagnostics& diagnostics);
  /// The loop as it is (a copy: its controller must outlive the system).
  explicit RobotSystem(const kilobot::RobotLoop& loop);
  /// A colony or an FSM in the loop.
  RobotSystem(const kilobot::Controller& controller, const kilobot::Profile& profile, model::Mode mode,
              const kilobot::Scenario& scenario, model::Diagnostics& diagnostics);

  const kilobot::RobotLoop& loop() const noexcept { return loop_; }
  /// The colony's system (only for a colony).
  const ColonySystem& colony() const noexcept { return *colony_; }
  /// A message object neighbours may send although no `<I=>` rule takes
  /// it (a robot in a swarm): it lands in in_global_env all the same. Only
  /// before the first successors() call.
  void add_arriving(model::ObjectId object);

  std::uint32_t word_count() const override { return loop_.word_count(); }
  std::vector<WordDomain> domains() const override;
  std::vector<std::vector<std::uint32_t>> initial_states() const override { return {loop_.initial()}; }
  /// Labels: kilobot::append_label of the tick's record (its inputs, the colony's step or the FSM's reaction).
  model::StepStatus successors(std::span<const std::uint32_t> state, Successors& out) const override;
  bool error_state(std::span<const std::uint32_t> state) const override { return loop_.error_state(state); }
  /// The tick's inputs: "in X, Y" for the messages, then the answers.
  std::string label_text(std::span<const std::uint32_t> label) const override;
  /// A label of successors() read back.
  kilobot::TickRecord tick_record(std::span<const std::uint32_t> label) const;
  std::string state_text(std::span<const std::uint32_t> state) const override { return loop_.state_text(state); }
  std::string word_text(std::uint32_t word) const override;
  std::unique_ptr<Term> resolve(const Expr& atom, model::Diagnostics& diagnostics) const override;

 private:
  kilobot::RobotLoop loop_;
  std::unique_ptr<kilobot::RobotLoop> probe_;  // evaluates `quiet` without touching loop_'s successors
  std::unique_ptr<ColonySystem> colony_;  // the colony's domains (with what the loop brings in) and atoms
};

}  // namespace xpmc::explorer
