// Static checks of a parsed model, reported as located diagnostics.
#pragma once

#include <string>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/stop.hpp"

namespace xpmc::model {

/// An object that something outside the colony puts into an agent: on a
/// Kilobot, the input module replaces a request the agent holds by one of
/// its responses (semantics.md section 7).
struct ExternalInput {
  std::string agent;
  std::string request;
  std::vector<std::string> responses;
};

struct ValidateOptions {
  /// Inputs the impossible-program check must assume can happen.
  std::vector<ExternalInput> external_inputs;
  /// Polled now and then; when it says to stop, validate throws Stopped.
  StopCheck stop = {};
};

/// The input module of the Lulu Kilobot firmware: `msg_distance` turns
/// `d_all` into `S_all`/`B_all` and `d_next` into `S_<id>`/`B_<id>`/`B_all`;
/// `light_sensor` turns `l` into `l_S`/`l_B`; `timer` turns `t_start` into
/// `T_ON`, which then raises `T_I`. (Kept here until the Kilobot abstraction
/// module owns the control alphabet.)
const std::vector<ExternalInput>& kilobot_input_layer();

/// Reports, as errors: missing `e`, `f`, `n` or `B`; capacity 0; an agent
/// whose object count or a program whose rule count differs from `n`; agents
/// or colonies listed but not defined, defined but not listed, defined
/// before their list, or defined or listed twice; exteroceptive rules in a
/// colony outside a P swarm. As warnings: objects missing from the alphabet
/// `A` (Lulu allows them), agents without programs, and programs that can
/// never run because a rule needs an object that no multiset or rule can
/// ever bring where the rule needs it (`options.external_inputs` and, for
/// `in_global_env`, messages from other robots, count as bringing objects).
/// Takes about linear time in the size of the model.
void validate(const Model& model, Diagnostics& diagnostics, const ValidateOptions& options = {});

}  // namespace xpmc::model
