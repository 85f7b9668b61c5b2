// One step of a colony or P swarm (semantics.md sections 4-6), in both
// modes: every successor of a configuration with the choice that produced
// it and its probability, and a seeded random step that draws among them
// with the same probabilities. A Stepper owns all its scratch space and
// allocates only to grow it, geometrically, when a configuration has more
// successors (or maximal choices) than any before: a run of any length
// allocates O(log n) times, and a step whose needs were met before
// allocates nothing.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "xpmc/model/compiled.hpp"

namespace xpmc::model {

enum class StepStatus : std::uint8_t {
  finished,  // some agent ran a program
  halted,    // no agent of any (running) colony had an applicable program: no successor
  error,     // a rule found its object missing while executing
};
std::string_view to_string(StepStatus status) noexcept;

/// What one agent did in a step: the index of its program (among the
/// agent's programs, in source order), or -1 when it had none to run; bit r
/// of `alternatives` is set when rule r ran its checking rule's alternative.
struct AgentChoice {
  std::int32_t program = -1;
  std::uint64_t alternatives = 0;
  friend bool operator==(const AgentChoice&, const AgentChoice&) = default;
};

/// Where an `error` step failed: the agent, its program and rule, and the
/// object that was missing from the agent (`in_agent`) or from `env`.
struct StepError {
  std::uint32_t agent = 0;
  std::uint32_t program = 0;
  std::uint32_t rule = 0;
  ObjectId object = 0;
  EnvId env = 0;
  bool in_agent = false;
};

/// One distinct successor. Combinations of choices that give the same
/// configuration are one successor, with their probabilities added and the
/// first combination (in enumeration order) as its choice.
struct Successor {
  StepStatus status = StepStatus::finished;  // finished or error
  std::span<const std::uint32_t> words;      // the configuration, in the Stepper's storage
  double probability = 0;
  std::span<const AgentChoice> choice;  // one per agent, in CompiledModel::agents() order
  StepError error;                       // when status == error
  /// A copy of the configuration (allocates: not for hot loops).
  Configuration configuration() const { return Configuration{{words.begin(), words.end()}}; }
};

/// What a step did, in words (the label of a transition between two
/// configurations, as the explorer keeps it): the status, then per agent
/// its program plus one (0: none) and the two halves of its alternatives,
/// then, for an error step, where it failed (agent, program, rule, object,
/// environment, in the agent).
struct StepLabel {
  StepStatus status = StepStatus::finished;
  std::vector<AgentChoice> choice;  // one per agent
  StepError error;                  // when status == error
};
void append_label(StepStatus status, std::span<const AgentChoice> choice, const StepError& error,
                  std::vector<std::uint32_t>& out);
/// Reads a label written by append_label from `words` at `at`, moving `at`
/// past it; std::invalid_argument when the words are not one.
StepLabel read_step_label(std::span<const std::uint32_t> words, std::size_t& at, std::size_t agents);

/// A seeded source of randomness whose draws are the same on every platform
/// (std::mt19937_64 and an unbiased bounded draw of its own).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, bound), bound >= 1.
  std::uint64_t below(std::uint64_t bound);

 private:
  std::mt19937_64 engine_;
};

class Stepper {
 public:
  Stepper(const CompiledModel& model, Mode mode);

  const CompiledModel& model() const noexcept { return model_; }
  Mode mode() const noexcept { return mode_; }

  /// Enumerates the successors of `from`. Returns halted (and no successor)
  /// when no agent can act; otherwise finished, with successors() valid
  /// until the next call. An error configuration has no successor either
  /// (it is terminal): the status returned for it is error.
  StepStatus enumerate(const Configuration& from);
  std::span<const Successor> successors() const noexcept { return {results_.data(), result_count_}; }

  /// One random step from `from` into `to`, choosing as Lulu does (each
  /// agent uniformly among its applicable programs in mode lulu; uniformly
  /// among the maximal choices in mode formal). `choice` gets one entry per
  /// agent. On halted, `to` equals `from`; on error, `to` is `from` marked
  /// error and `error` says where it failed.
  StepStatus random_step(const Configuration& from, Random& random, Configuration& to,
                         std::vector<AgentChoice>& choice, StepError& error);

  /// Replays a recorded choice: checks that it is one the step could have
  /// made from `from` (every agent's choice among its applicable ones, no
  /// agent idle that could act in mode lulu, a maximal choice in mode
  /// formal), then executes it into `to`. Returns false, with `why` set,
  /// when the choice does not apply; otherwise true, with `status`.
  bool apply(const Configuration& from, std::span<const AgentChoice> choice, Configuration& to, StepStatus& status,
             StepError& error, std::string& why);

  /// The applicable programs of `agent` in `config`, as choices (program
  /// and selected alternatives), in program order.
  std::span<const AgentChoice> applicable(std::uint32_t agent, const Configuration& config);

 private:
  struct Requirement {
    EnvId env;
    ObjectId object;
  };

  bool in_agent(const CompiledAgent& agent, const Configuration& c, ObjectId object) const;
  bool present(const CompiledSimpleRule& rule, const Configuration& c) const;
  bool applicable_alone(const CompiledAgent& agent, const CompiledSimpleRule& rule, const Configuration& c) const;
  bool check_program(const CompiledAgent& agent, std::uint32_t program, const Configuration& c, AgentChoice& out);
  bool collect_options(std::uint32_t colony, const Configuration& c);  // true when some agent has an option
  void mark_halted(std::uint32_t colony, Configuration& c) const;
  void mark_error(const Configuration& from, Configuration& to) const;
  std::uint32_t requirements(const CompiledAgent& agent, const AgentChoice& choice);
  bool execute(std::uint32_t agent, const AgentChoice& choice, Configuration& c, StepError& error) const;
  bool execute_colony(std::uint32_t colony, Configuration& c, StepError& error) const;
  void cache_requirements(const CompiledAgent& agent, std::uint32_t slot);
  AgentChoice set_choice(std::uint32_t colony, std::uint32_t set, std::uint32_t k) const;
  bool fits(std::uint32_t slot, const Configuration& remaining) const;
  void take(std::uint32_t slot, Configuration& remaining, bool give_back) const;
  void formal_sets(std::uint32_t colony, const Configuration& snapshot);
  void formal_dfs(std::uint32_t colony, std::uint32_t agent, Configuration& remaining);
  void level(std::uint32_t colony, const Configuration& state, double probability);
  void emit(StepStatus status, const Configuration& c, double probability, const StepError* error);

  const CompiledModel& model_;
  Mode mode_;
  // per agent, indexed by first_program: the applicable options, and their count
  std::vector<AgentChoice> options_;
  std::vector<std::uint32_t> option_count_;
  std::vector<AgentChoice> choice_;  // the combination being built, one per agent
  struct Need {
    EnvId env;
    ObjectId object;
    std::uint32_t count;
  };
  std::uint32_t max_capacity_ = 1;
  std::vector<Need> needs_;                // mode formal: per option slot, max_capacity_ entries
  std::vector<std::uint32_t> need_count_;  // per option slot
  std::vector<std::uint8_t> uncontended_;  // per option slot: no later agent of the colony needs its objects
  std::vector<ObjectId> lhs_scratch_;
  std::vector<Requirement> req_scratch_;
  // per colony: the formal mode's maximal choice sets, agent_count entries each
  std::vector<std::vector<std::int32_t>> sets_;
  std::vector<std::uint32_t> set_count_;
  std::vector<std::int32_t> set_scratch_;
  std::vector<Configuration> level_state_;  // per colony: the configuration being built
  Configuration remaining_;
  const Configuration* from_ = nullptr;
  bool acted_ = false;
  // results, reused from call to call
  std::vector<std::uint32_t> result_words_;   // word_count() words per result
  std::vector<AgentChoice> result_choices_;   // one per agent per result
  std::vector<Successor> results_;
  std::vector<std::uint64_t> result_hash_;
  std::size_t result_count_ = 0;
  struct Slot {
    std::uint64_t stamp = 0;
    std::uint32_t index = 0;
  };
  std::vector<Slot> table_;  // open addressing over result indices
  std::uint64_t stamp_ = 0;  // a slot belongs to the current enumeration when its stamp is this
};

}  // namespace xpmc::model
