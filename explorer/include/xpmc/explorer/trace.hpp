// A trace: a path of a transition system with the label of every step, as
// the explorer's evidence becomes when it is shown or written (the states
// of a path, its lasso, the successor past the count bound it ends with).
// Its labels are the system's own (TransitionSystem::successors), read
// through the system that made them: a colony's step, a robot's tick, a
// swarm's tick.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/system.hpp"

namespace xpmc::explorer {

struct Trace {
  std::vector<std::vector<std::uint32_t>> states;  // [0] initial
  /// labels[i] and probabilities[i] (0 where the system gives none): the
  /// step from states[i] to states[i + 1].
  std::vector<std::vector<std::uint32_t>> labels;
  std::vector<double> probabilities;
  /// A lasso: the last state is states[*loop_start] again (the step back is
  /// the last one), or, with terminal_loop, a terminal state that stays.
  std::optional<std::size_t> loop_start;
  bool terminal_loop = false;
  std::size_t steps() const noexcept { return labels.size(); }
};

/// The trace of `evidence` on `graph`, which `system` explored: each step's
/// label from the graph when it keeps labels, else from the successors of
/// the step's state (the first successor that is the next state, the one
/// the graph's edge stands for). A step that is no transition of the
/// system is an internal error (std::logic_error).
Trace trace_of(const TransitionSystem& system, const ExploredGraph& graph, const Evidence& evidence);

}  // namespace xpmc::explorer
