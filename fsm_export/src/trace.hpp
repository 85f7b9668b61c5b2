// Internal to fsm_export: the pieces of trace equivalence that compare.cpp
// shares with trace.cpp (reduction, subset construction from any state,
// and the shortest trace that tells two deterministic LTSs apart).
#pragma once

#include <optional>
#include <vector>

#include "xpmc/fsm_export/equivalence.hpp"

namespace xpmc::fsm_export::detail {

/// An LTS with the same weak traces from every state as the input's states
/// it stands for: tau-cycles collapsed into one state, then the quotient by
/// strong bisimulation. state_of maps the input's states to its states.
struct TraceReduction {
  Lts lts;
  std::vector<StateId> state_of;
};
TraceReduction reduce_for_traces(const Lts& lts);

/// The subset construction over the weak traces from `start` (tau-closed
/// sets of states; its initial state 0 is the tau-closure of start). The
/// result has no tau and is deterministic, over the input's action table.
Lts subset_construction(const Lts& lts, StateId start, const SubsetLimits& limits);

/// A shortest sequence of actions that one of two deterministic tau-free
/// LTSs over one action table can perform from its initial state and the
/// other cannot; side 0 when the first has it. Of the shortest, the first
/// LTS's are preferred. Nothing when their traces are the same.
struct TraceDifference {
  std::vector<ActionId> trace;
  int side = 0;
};
std::optional<TraceDifference> shortest_difference(const Lts& first, const Lts& second, const SubsetLimits& limits);

}  // namespace xpmc::fsm_export::detail
