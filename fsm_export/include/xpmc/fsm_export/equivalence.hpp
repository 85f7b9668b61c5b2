// Behavioural equivalences of LTSs (lts.hpp): strong bisimulation,
// branching bisimulation (tau = action 0, divergence-blind, as mCRL2's
// `branching-bisim`) and trace equivalence (the weak traces: tau
// abstracted), each computed by partition refinement; minimisation to the
// quotient; and the comparison of two LTSs with the evidence when they
// differ (a shortest distinguishing trace and a distinguishing
// Hennessy-Milner formula, hml.hpp).
#pragma once

#include <cstdint>
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "xpmc/fsm_export/hml.hpp"
#include "xpmc/fsm_export/lts.hpp"

namespace xpmc::fsm_export {

enum class Equivalence : std::uint8_t { strong, branching, trace };
std::string_view to_string(Equivalence e);
/// "strong", "branching", "trace"; nothing for anything else.
std::optional<Equivalence> parse_equivalence(std::string_view text);

/// A partition of the states: block[s] is the block of state s, blocks
/// numbered 0..count-1.
struct Partition {
  std::vector<std::uint32_t> block;
  std::uint32_t count = 0;
};

/// The coarsest strong bisimulation (O(m log n) partition refinement).
Partition strong_bisimulation(const Lts& lts);
/// The coarsest (divergence-blind) branching bisimulation.
Partition branching_bisimulation(const Lts& lts);

/// The bounds of the subset construction behind trace equivalence, which
/// can take exponentially many states: a construction that would pass one
/// throws LimitExceeded (the CLI reports it as an inconclusive result).
struct SubsetLimits {
  /// States of the determinised LTS (or pairs of them, when two are compared).
  std::size_t max_states = 10'000'000;
  /// Bytes of the subsets, the hash table and the transitions built.
  std::size_t max_bytes = std::size_t{2} << 30;
  /// Called about every thousand subsets built; it may throw LimitExceeded
  /// to stop the construction (a comparison's time limit, budget.hpp).
  std::function<void(std::size_t built, std::size_t bytes)> poll;
};

/// A limit of SubsetLimits was reached; the message names it.
class LimitExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The LTS made deterministic over its weak traces (subset construction
/// after tau-cycles are collapsed and the LTS is reduced by strong
/// bisimulation): no tau, at most one transition per action from a state,
/// the same weak traces. Not minimised (see minimise).
Lts determinise(const Lts& lts, const SubsetLimits& limits = {});

/// The quotient by a partition that is a strong or a branching
/// bisimulation: one state per block, the initial state's block initial. For
/// a branching bisimulation, tau transitions inside a block (inert) are
/// dropped.
Lts quotient(const Lts& lts, const Partition& partition, Equivalence e);

/// The smallest LTS equivalent to `lts` under `e` (reachable part,
/// quotient; for traces: determinised over the weak traces and minimised,
/// so the result has no tau and is deterministic). Minimising the result
/// again gives the same number of states and transitions.
Lts minimise(const Lts& lts, Equivalence e, const SubsetLimits& limits = {});

/// The disjoint union of two LTSs over one action table (actions matched by
/// name): a's states first, then b's. first_b is where b's states start.
struct Union {
  Lts lts;
  StateId initial_a = 0, initial_b = 0;
  StateId first_b = 0;
};
Union disjoint_union(const Lts& a, const Lts& b);

/// The result of comparing two LTSs under an equivalence.
struct Comparison {
  bool equivalent = false;
  /// When not equivalent: a shortest trace of visible actions (action names,
  /// tau never in it) that one side can perform and the other cannot
  /// (`trace_side` 0 = a, 1 = b), when their traces differ. It is always a
  /// weak trace (tau abstracted), whatever the equivalence: systems that are
  /// not bisimilar may have the same weak traces, and then there is none.
  std::optional<std::vector<std::string>> trace;
  int trace_side = 0;
  /// Strong and branching comparisons only: the search for the trace above
  /// stopped at a limit of SubsetLimits, so there may be a trace although
  /// none is given (a trace comparison throws LimitExceeded instead).
  bool trace_limit_reached = false;
  /// When not equivalent: a formula true in a's initial state and false in
  /// b's, already checked on both (hml.hpp) before it is returned. Absent
  /// only when it would nest more than 2000 modal operators deep (the two
  /// differ only after that many steps) or have more than 10000 operators.
  std::optional<Formula> formula;
  /// The actions the formula names: the disjoint union's table (a's actions
  /// and b's, by name); translate() moves it to either side.
  ActionTable actions;
};

/// Compares a and b under e. Throws std::logic_error when a formula it
/// built does not distinguish the two (an internal error, never expected),
/// and LimitExceeded when the subset construction of a trace comparison
/// passes a limit.
Comparison compare(const Lts& a, const Lts& b, Equivalence e, const SubsetLimits& limits = {});

}  // namespace xpmc::fsm_export
