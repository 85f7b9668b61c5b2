// Checking properties on an explored graph.
//
// Formulas are evaluated by fixpoints over the graph in three values: a
// state that the search did not finish (a frontier state, or one with a
// successor past the count bound) may have successors the graph does not
// show, so every formula gets two state sets, the states where it surely
// holds and those where it may hold. A property holds when every initial
// state is in the first set, is violated when some initial state is outside
// the second, and is inconclusive otherwise; on a complete graph the two
// sets are equal and every verdict is decided. A terminal state (halted or
// error) repeats forever, as the robot stays stopped: it is its own only
// successor for CTL and latency.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/explorer/system.hpp"
#include "xpmc/model/diagnostic.hpp"

namespace xpmc::explorer {

enum class Verdict : std::uint8_t { holds, violated, inconclusive };
std::string_view to_string(Verdict verdict) noexcept;

/// A path of the explored graph, from an initial state.
struct Evidence {
  std::string what;                    // e.g. "a shortest path to a halted state"
  std::vector<std::uint32_t> states;   // graph states, states[0] initial
  /// A lasso: the last state steps back to states[*loop_start]. A path that
  /// ends in a terminal state loops there (loop_start = the last index).
  std::optional<std::size_t> loop_start;
  /// The path ends with this successor of states.back(), which was not
  /// stored (it passed the count bound).
  std::optional<Overflow> overflow;
};

struct LatencyFigures {
  std::uint64_t p_states = 0;          // reachable states satisfying P
  std::optional<std::uint64_t> min;    // exact on a complete graph; else an upper bound of the minimum
  std::optional<std::uint64_t> max;    // exact on a complete graph; else a lower bound of the maximum
  bool unbounded = false;              // Q can be avoided forever from some P-state
};

struct PropertyResult {
  const Property* property = nullptr;
  Verdict verdict = Verdict::inconclusive;
  std::string message;                 // one line: why this verdict
  std::vector<Evidence> evidence;      // counterexample or witness (latency: longest, then shortest)
  std::optional<LatencyFigures> latency;
};

class PropertyChecker {
 public:
  /// Resolves the atoms of every property against `system`. Reports what
  /// cannot be resolved into `diagnostics` (at the atoms' ranges in the
  /// property source) and returns nothing then. `properties` must outlive
  /// the checker.
  static std::unique_ptr<PropertyChecker> bind(const std::vector<Property>& properties, const TransitionSystem& system,
                                               model::Diagnostics& diagnostics);
  ~PropertyChecker();

  /// True when some property needs the transition relation (CTL operators,
  /// latency); state properties need only the states and the search tree.
  bool needs_edges() const noexcept;

  /// About the bytes check() needs besides the graph, on a graph of that
  /// many states and transitions (an upper estimate): what a memory-limited
  /// search leaves free for the check (ExploreOptions::after_search).
  std::size_t working_set(std::uint64_t states, std::uint64_t transitions) const noexcept;

  std::vector<PropertyResult> check(const ExploreResult& result) const;

 private:
  PropertyChecker();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The first stored state with a count above `limit` (with BFS, a shallowest
/// one), or an overflow above it, as counts_fit(limit) sees them.
struct CountFinding {
  std::uint32_t word = 0;
  std::uint32_t value = 0;
  Evidence evidence;
};
std::optional<CountFinding> find_count_above(const ExploreResult& result, const TransitionSystem& system,
                                             std::uint32_t limit);

}  // namespace xpmc::explorer
