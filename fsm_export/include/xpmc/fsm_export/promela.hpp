// A Promela model of a compiled colony or P swarm, for the SPIN model
// checker, with exactly the reachable configurations of the step engine in
// mode lulu (semantics.md sections 4-6, model::Stepper): the states pan
// stores are one to one with the configurations Stepper::enumerate reaches
// from CompiledModel::initial(), error-marked and halted ones included.
// docs/promela.md describes the encoding.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/model/compiled.hpp"

namespace xpmc::fsm_export {

/// A program whose checking rules can take their alternative in more than
/// 2^kMaxUndecidedCheckingRules ways is refused: the export lists one
/// guarded option per way (see docs/promela.md).
inline constexpr std::uint32_t kMaxUndecidedCheckingRules = 12;

struct PromelaOptions {
  /// Emit `assert(status != ERROR)` where a step ends in error, so that pan
  /// reports every reachable error configuration as an assertion violation.
  bool assert_no_error = true;
  /// Label the loop head `end`, which makes halted configurations valid end
  /// states: for a run that only counts states. Without it, pan reports
  /// every reachable halted configuration as an invalid end state.
  bool end_label = false;
  /// Print every configuration a step reaches (`xpmc-state` and the values
  /// of promela_variables(), in order) at the end of the step: SPIN's
  /// simulations show them, and so does pan when built with -DPRINTF.
  bool print_states = false;
  /// Named in the header comment: the Lulu file and anything else worth
  /// saying about how the model was read (the wildcard expansion, say).
  std::string source_name;
  std::string note;
};

/// A configuration variable of the Promela text and where its value comes
/// from in a model::Configuration.
struct PromelaVariable {
  enum class Kind : std::uint8_t {
    agent_count,  // agent `index` holds `object` this many times
    env_count,    // environment `index` (an EnvId) holds `object` this many times
    halted,       // colony `index` is skipped (swarms of several colonies)
    status,       // RUNNING (0) or ERROR (1)
  };
  Kind kind = Kind::status;
  std::uint32_t index = 0;
  model::ObjectId object = 0;
  std::string name;
  /// Its value in `config`, a configuration of `model`.
  std::uint64_t value(const model::CompiledModel& model, const model::Configuration& config) const;
};

/// The configuration variables of to_promela(model), in declaration order:
/// every count that some reachable configuration may have other than 0 or
/// that a guard reads, then the halted flags, then the status. Every other
/// word of a reachable configuration is 0, so these values determine it.
std::vector<PromelaVariable> promela_variables(const model::CompiledModel& model);

/// Why `model` cannot be exported, or nothing when it can.
std::optional<std::string> promela_unsupported(const model::CompiledModel& model);

/// The Promela text of `model` (mode lulu). Throws std::invalid_argument
/// with the reason when promela_unsupported(model) has one.
std::string to_promela(const model::CompiledModel& model, const PromelaOptions& options = {});

}  // namespace xpmc::fsm_export
