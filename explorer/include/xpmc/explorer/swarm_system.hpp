// A swarm of robots in their control loops (kilobot_abstraction/swarm.hpp)
// as a transition system: one transition per tick of the whole swarm.
// Atoms name a robot: `robot[i].led`, `robot[i].motion`, `robot[i].quiet`,
// `robot[i].recv[X]`, `robot[i].sent[X]`, `robot[i].AGENT[X]` (a follower's
// colony counts); a leader has its fixed `led` and `sent[X]`. `quiet`
// alone: every follower is quiet.
#pragma once

#include <memory>
#include <vector>

#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/system.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"

namespace xpmc::explorer {

class SwarmSystem final : public TransitionSystem {
 public:
  /// `models[k]` is follower k's compiled colony; each must outlive the system.
  SwarmSystem(std::vector<const model::CompiledModel*> models, const kilobot::Profile& profile, model::Mode mode,
              const kilobot::Scenario& scenario, model::Diagnostics& diagnostics);
  /// Followers running colonies or FSMs, one controller each.
  SwarmSystem(std::vector<kilobot::Controller> controllers, const kilobot::Profile& profile, model::Mode mode,
              const kilobot::Scenario& scenario, model::Diagnostics& diagnostics);

  const kilobot::SwarmLoop& swarm() const noexcept { return swarm_; }

  std::uint32_t word_count() const override { return swarm_.word_count(); }
  std::vector<WordDomain> domains() const override;
  std::vector<std::vector<std::uint32_t>> initial_states() const override { return {swarm_.initial()}; }
  /// Labels: kilobot::append_label of the swarm's record (every follower's tick, the links heard).
  model::StepStatus successors(std::span<const std::uint32_t> state, Successors& out) const override;
  bool error_state(std::span<const std::uint32_t> state) const override { return swarm_.error_state(state); }
  /// Every follower's inputs, "robot R: in X" each.
  std::string label_text(std::span<const std::uint32_t> label) const override;
  /// A label of successors() read back.
  kilobot::SwarmRecord swarm_record(std::span<const std::uint32_t> label) const;
  std::string state_text(std::span<const std::uint32_t> state) const override;
  std::string word_text(std::uint32_t word) const override;
  std::unique_ptr<Term> resolve(const Expr& atom, model::Diagnostics& diagnostics) const override;

 private:
  kilobot::SwarmLoop swarm_;
  std::vector<std::unique_ptr<RobotSystem>> parts_;  // per follower: its domains and atoms, at offset 0
};

}  // namespace xpmc::explorer
