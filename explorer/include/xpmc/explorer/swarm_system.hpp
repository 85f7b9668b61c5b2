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

  kilobot::SwarmLoop& swarm() noexcept { return swarm_; }
  const kilobot::SwarmLoop& swarm() const noexcept { return swarm_; }

  std::uint32_t word_count() const override { return swarm_.word_count(); }
  std::vector<WordDomain> domains() const override;
  std::vector<std::vector<std::uint32_t>> initial_states() const override { return {swarm_.initial()}; }
  model::StepStatus expand(std::span<const std::uint32_t> state) override { return swarm_.expand(state); }
  bool error_state(std::span<const std::uint32_t> state) const override { return swarm_.error_state(state); }
  std::size_t successor_count() const override { return swarm_.successor_count(); }
  std::span<const std::uint32_t> successor(std::size_t i) const override { return swarm_.successor(i); }
  std::string state_text(std::span<const std::uint32_t> state) const override;
  std::string word_text(std::uint32_t word) const override;
  std::unique_ptr<Term> resolve(const Expr& atom, model::Diagnostics& diagnostics) const override;

 private:
  kilobot::SwarmLoop swarm_;
  std::vector<std::unique_ptr<RobotSystem>> parts_;  // per follower: its domains and atoms, at offset 0
};

}  // namespace xpmc::explorer
