// The explicit-state search: every reachable state of a transition system,
// breadth-first (so that every trace to a state is a shortest one) or
// depth-first, within limits that end the search early and say so.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "xpmc/explorer/state_store.hpp"
#include "xpmc/explorer/system.hpp"
#include "xpmc/model/names.hpp"

namespace xpmc::explorer {

enum class SearchOrder : std::uint8_t { bfs, dfs };
inline constexpr model::NameTable<SearchOrder, 2> kSearchOrderNames{
    {{{SearchOrder::bfs, "bfs", "shortest counterexamples"}, {SearchOrder::dfs, "dfs"}}}};

/// What ended a search before it had expanded every state it found.
enum class Limit : std::uint8_t { none, states, depth, memory, time, interrupted };
std::string_view to_string(Limit limit) noexcept;

struct Progress {
  std::uint64_t states = 0;
  std::uint64_t transitions = 0;
  std::uint32_t depth = 0;
  double seconds = 0;
  std::size_t memory_bytes = 0;  // what max_memory is checked against (ExploreOptions)
};

struct ExploreOptions {
  SearchOrder order = SearchOrder::bfs;
  std::uint64_t max_states = 0;    // 0: no limit (the store's own limit applies)
  std::uint32_t max_depth = 0;     // 0: no limit; else states at this depth are not expanded
  std::size_t max_memory = 0;      // bytes: of the process's heap when it is counted (model/heap.hpp),
                                   // else of the search's own structures; 0: no limit
  double time_limit = 0;           // seconds; 0: no limit
  std::uint32_t count_bound = 255; // the largest value an unbounded count may take
  bool keep_edges = true;          // the transition relation (CTL and latency need it)
  bool keep_labels = false;        // with keep_edges: each transition's label (ExploredGraph::edge_labels)
  const std::atomic<bool>* interrupt = nullptr;  // set from elsewhere to stop the search
  // With max_memory: the bytes the work after the search will need on a
  // graph of that many states and transitions (PropertyChecker::
  // working_set); the search stops before its memory plus that passes
  // max_memory, leaving the room free.
  std::function<std::size_t(std::uint64_t states, std::uint64_t transitions)> after_search;
  std::function<void(const Progress&)> progress;  // called about every progress_interval seconds
  double progress_interval = 0.5;
};

/// How far a state got.
enum class StateKind : std::uint8_t {
  frontier,  // found but not expanded (a limit ended the search first)
  running,   // expanded: it has successors
  partial,   // expanded, but some successors were not stored (past the count bound, or a limit)
  halted,    // no agent can act: terminal
  error,     // an error state: terminal
};

/// A state past the count bound (or outside its domain): not stored, but
/// kept with the state it came from so that a trace can reach it.
struct Overflow {
  std::uint32_t parent = StateStore::kNone;  // kNone: an initial state
  std::vector<std::uint32_t> words;          // the successor
  std::uint32_t word = 0;                    // the count that passed the bound
  std::uint32_t depth = 0;                   // its depth
};

struct Statistics {
  std::uint64_t states = 0;
  std::uint64_t transitions = 0;   // edges found, stored or not, between distinct (state, successor) pairs
  std::uint32_t depth = 0;         // the largest depth of a stored state
  double seconds = 0;
  std::size_t memory_bytes = 0;    // the search's own structures at the end
  std::size_t peak_memory_bytes = 0;
  std::uint32_t state_bytes = 0;   // packed bytes of one state
  std::uint32_t state_bits = 0;
  std::uint32_t state_words = 0;   // words of one unpacked state
  double states_per_second() const noexcept { return seconds > 0 ? static_cast<double>(states) / seconds : 0; }
  double bytes_per_state() const noexcept {
    return states ? static_cast<double>(memory_bytes) / static_cast<double>(states) : 0;
  }
};

/// The distinct labels of a graph's transitions (with their
/// probabilities), each stored once and named by its index.
class LabelTable {
 public:
  std::uint32_t intern(std::span<const std::uint32_t> words, double probability);
  std::span<const std::uint32_t> words(std::uint32_t id) const noexcept {
    return {words_.data() + starts_[id], starts_[id + 1] - starts_[id]};
  }
  double probability(std::uint32_t id) const noexcept { return probabilities_[id]; }
  std::uint32_t size() const noexcept { return static_cast<std::uint32_t>(probabilities_.size()); }
  std::size_t memory_bytes() const noexcept;

 private:
  std::vector<std::uint32_t> words_;
  std::vector<std::size_t> starts_{0};
  std::vector<double> probabilities_;
  std::unordered_multimap<std::uint64_t, std::uint32_t> index_;  // by a hash of words and probability
};

/// The explored graph. States are numbered in the order found; with BFS
/// that order never decreases in depth.
class ExploredGraph {
 public:
  explicit ExploredGraph(StateCodec codec) : codec_(std::move(codec)), store_(codec_.bytes()) {}

  std::uint32_t size() const noexcept { return store_.size(); }
  const StateCodec& codec() const noexcept { return codec_; }
  void unpack(std::uint32_t state, std::span<std::uint32_t> words) const { codec_.unpack(store_.state(state), words); }
  std::vector<std::uint32_t> words(std::uint32_t state) const;
  /// The index of a state, or StateStore::kNone when it was not found.
  std::uint32_t find(std::span<const std::uint32_t> words) const;

  StateKind kind(std::uint32_t s) const noexcept { return kinds_[s]; }
  bool terminal(std::uint32_t s) const noexcept { return kinds_[s] == StateKind::halted || kinds_[s] == StateKind::error; }
  /// True when `s` may have successors the graph does not show.
  bool open(std::uint32_t s) const noexcept { return kinds_[s] == StateKind::frontier || kinds_[s] == StateKind::partial; }
  std::uint32_t parent(std::uint32_t s) const noexcept { return parents_[s]; }
  /// The length of the path to `s` that the search found (with BFS, the
  /// shortest).
  std::uint32_t depth(std::uint32_t s) const noexcept;
  const std::vector<std::uint32_t>& initial() const noexcept { return initial_; }

  bool has_edges() const noexcept { return !offsets_.empty(); }
  std::span<const std::uint32_t> successors(std::uint32_t s) const noexcept {
    return {targets_.data() + offsets_[s], targets_.data() + offsets_[s + 1]};
  }
  /// With ExploreOptions::keep_labels: the label of each of successors(s), in
  /// the same order, as an index into labels(); empty otherwise.
  bool has_labels() const noexcept { return keep_labels_ && has_edges(); }
  std::span<const std::uint32_t> edge_labels(std::uint32_t s) const noexcept {
    return {edge_labels_.data() + offsets_[s], edge_labels_.data() + offsets_[s + 1]};
  }
  const LabelTable& labels() const noexcept { return labels_; }
  /// Predecessors (computed on first use).
  std::span<const std::uint32_t> predecessors(std::uint32_t s) const;

  /// The path of states from an initial state to `s` along the search tree.
  std::vector<std::uint32_t> path_to(std::uint32_t s) const;

 private:
  friend class Explorer;
  StateCodec codec_;
  StateStore store_;
  std::vector<StateKind> kinds_;
  std::vector<std::uint32_t> parents_;
  std::vector<std::uint32_t> depths_;       // DFS: per state
  std::vector<std::uint32_t> level_starts_; // BFS: the first state of each depth
  std::vector<std::uint32_t> initial_;
  std::vector<std::uint64_t> offsets_;   // CSR, size() + 1 entries when edges are kept
  std::vector<std::uint32_t> targets_;
  std::vector<std::uint32_t> edge_labels_;  // parallel to targets_ with keep_labels
  bool keep_labels_ = false;
  LabelTable labels_;
  mutable std::vector<std::uint64_t> reverse_offsets_;
  mutable std::vector<std::uint32_t> reverse_sources_;
};

struct ExploreResult {
  std::unique_ptr<ExploredGraph> graph;
  Statistics statistics;
  SearchOrder order = SearchOrder::bfs;
  Limit limit = Limit::none;          // why the search ended early, if it did
  bool complete() const noexcept { return limit == Limit::none && overflows.empty() && !internal_error; }
  /// States past the count bound, the first (shallowest with BFS) per count word.
  std::vector<Overflow> overflows;
  /// A state outside its word domain: a bug of the system's domain analysis.
  std::optional<Overflow> internal_error;
};

/// Explores `system` from its initial states. Exceptions only for bugs.
ExploreResult explore(const TransitionSystem& system, const ExploreOptions& options);

}  // namespace xpmc::explorer
