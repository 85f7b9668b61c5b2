// The bare colony or P swarm as a transition system: its configurations
// (model/compiled.hpp) are the states, model::Stepper's successors are the
// transitions, and the atoms are object counts in agents and environments.
#pragma once

#include <memory>

#include "xpmc/explorer/system.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::explorer {

/// Objects that something outside the colony may put in: into an agent (a
/// robot's input module answering a request) or into an environment (a
/// message arriving), the latter any number of times.
struct Injections {
  std::vector<std::pair<std::uint32_t, model::ObjectId>> agent_objects;  // (agent, object)
  std::vector<std::pair<model::EnvId, model::ObjectId>> env_objects;     // (environment, object)
};

/// An atom of the property language resolved against a colony or P swarm:
/// a count over some objects of one agent or one environment (`e` is never
/// among an environment's), or a colony's halted flag. The explicit
/// checker and the SMT encoding read atoms through this one resolution.
struct ColonyAtom {
  enum class Kind : std::uint8_t { agent, environment, colony_halted };
  Kind kind = Kind::agent;
  std::uint32_t index = 0;    // the agent, the environment or the colony
  std::vector<bool> objects;  // per object: counted (not for colony_halted)
};
/// Resolves a count (`WHERE[PATTERN]`) or a name (`COLONY.halted`); reports
/// why not at the atom's range and returns nothing when it cannot.
std::optional<ColonyAtom> resolve_colony_atom(const model::CompiledModel& model, const Expr& atom,
                                              model::Diagnostics& diagnostics);

class ColonySystem final : public TransitionSystem {
 public:
  /// `model` must outlive the system. The domain analysis also counts what
  /// `injections` may bring.
  ColonySystem(const model::CompiledModel& model, model::Mode mode, Injections injections = {});

  const model::CompiledModel& model() const noexcept { return model_; }
  model::Mode mode() const noexcept { return mode_; }

  std::uint32_t word_count() const override { return model_.word_count(); }
  std::vector<WordDomain> domains() const override;
  std::vector<std::vector<std::uint32_t>> initial_states() const override;
  /// Labels: model::append_label (the status, every agent's choice, where an error step failed).
  model::StepStatus successors(std::span<const std::uint32_t> state, Successors& out) const override;
  bool error_state(std::span<const std::uint32_t> state) const override {
    return state[model_.status_word()] == static_cast<std::uint32_t>(model::RunStatus::error);
  }
  std::string label_text(std::span<const std::uint32_t> label) const override;
  /// A label of successors() read back.
  model::StepLabel step_label(std::span<const std::uint32_t> label) const;
  std::string state_text(std::span<const std::uint32_t> state) const override;
  std::string word_text(std::uint32_t word) const override;
  std::unique_ptr<Term> resolve(const Expr& atom, model::Diagnostics& diagnostics) const override;

  /// What the domain analysis found: the objects each agent can ever hold
  /// and each environment can ever contain (over-approximations, closed
  /// under every rule whose left side can be present), and which
  /// environments can grow without bound (a rule swaps a non-`e` object
  /// into them against their `e`).
  const std::vector<std::vector<bool>>& agent_objects() const noexcept { return agent_objects_; }
  const std::vector<std::vector<bool>>& env_objects() const noexcept { return env_objects_; }
  const std::vector<bool>& env_unbounded() const noexcept { return env_unbounded_; }

 private:
  void analyse();

  const model::CompiledModel& model_;
  model::Mode mode_;
  Injections injections_;
  std::vector<std::vector<bool>> agent_objects_;  // per agent, per object
  std::vector<std::vector<bool>> env_objects_;    // per environment, per object
  std::vector<bool> env_unbounded_;
  std::vector<std::uint32_t> env_total_;          // per environment: initial total (its bound when bounded)
};

}  // namespace xpmc::explorer
