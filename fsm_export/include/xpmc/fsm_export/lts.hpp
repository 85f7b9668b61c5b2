// Labelled transition systems: states 0..n-1, one initial state, and
// transitions labelled by actions, action 0 being the silent step tau. The
// graph is a Boost.Graph compressed sparse row graph (out-edges grouped by
// source, each edge carrying its action), the compact form that LTSs of a
// million states and ten million transitions need; an LtsBuilder collects
// transitions in any order and builds it.
//
// The controller diff (`xpmc diff`) turns a robot's closed loop into an
// LTS (one input action and one output action per tick); the equivalences,
// minimisation and distinguishing evidence work on any LTS
// (equivalence.hpp, hml.hpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <boost/graph/compressed_sparse_row_graph.hpp>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::fsm_export {

using StateId = std::uint32_t;
using ActionId = std::uint32_t;
inline constexpr ActionId kTau = 0;

/// The property of a transition: its action.
struct Transition {
  ActionId action = kTau;
};

using LtsGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, Transition,
                                                    boost::no_property, StateId, std::uint64_t>;

/// The actions of an LTS by name, "tau" being action 0.
class ActionTable {
 public:
  ActionTable();
  /// The id of `name`, added when new ("tau" is kTau).
  ActionId intern(std::string_view name);
  /// The id of `name`, or kNone.
  static constexpr ActionId kNone = 0xffffffffu;
  ActionId find(std::string_view name) const;
  const std::string& name(ActionId a) const { return names_[a]; }
  std::size_t size() const noexcept { return names_.size(); }
  const std::vector<std::string>& names() const noexcept { return names_; }

 private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, ActionId> ids_;
};

class Lts {
 public:
  Lts() = default;
  /// The graph as LtsBuilder makes it, which the algorithms rely on: the
  /// out-edges of each state sorted by (action, target) without repeats
  /// (so tau ones first), actions from `actions`, initial < state count.
  Lts(LtsGraph graph, ActionTable actions, StateId initial)
      : graph_(std::move(graph)), actions_(std::move(actions)), initial_(initial) {}

  const LtsGraph& graph() const noexcept { return graph_; }
  const ActionTable& actions() const noexcept { return actions_; }
  StateId initial() const noexcept { return initial_; }
  std::size_t state_count() const { return boost::num_vertices(graph_); }
  std::size_t transition_count() const { return boost::num_edges(graph_); }

  /// Calls f(action, target) for every transition out of `s`, by action
  /// then target.
  template <class F>
  void for_each_out(StateId s, F&& f) const {
    for (auto [it, end] = boost::out_edges(s, graph_); it != end; ++it) {
      f(graph_[*it].action, static_cast<StateId>(boost::target(*it, graph_)));
    }
  }

 private:
  LtsGraph graph_;
  ActionTable actions_;
  StateId initial_ = 0;
};

/// Collects states and transitions; duplicate transitions are kept once.
class LtsBuilder {
 public:
  explicit LtsBuilder(ActionTable actions = {}) : actions_(std::move(actions)) {}
  ActionTable& actions() noexcept { return actions_; }
  StateId add_state() { return states_++; }
  /// Makes sure states 0..n-1 exist.
  void reserve_states(StateId n) {
    if (n > states_) states_ = n;
  }
  StateId state_count() const noexcept { return states_; }
  /// Room for m transitions (saves the regrowth of a large edge list).
  void reserve_transitions(std::size_t m) { edges_.reserve(m); }
  void set_initial(StateId s) { initial_ = s; }
  /// Adds from -action-> to; states up to from and to are created as needed
  /// (std::out_of_range for an action the table does not have).
  void add_transition(StateId from, ActionId action, StateId to);
  void add_transition(StateId from, std::string_view action, StateId to) {
    add_transition(from, actions_.intern(action), to);
  }
  /// Builds the LTS (sorting and deduplicating the transitions); the
  /// builder is left empty.
  Lts build();

 private:
  struct Edge {
    StateId from;
    ActionId action;
    StateId to;
  };
  ActionTable actions_;
  StateId states_ = 0, initial_ = 0;
  std::vector<Edge> edges_;
};

/// The LTS restricted to the states reachable from its initial state,
/// renumbered in breadth-first order (the initial state becomes 0).
Lts reachable_part(const Lts& lts);

/// Writes the LTS in the Aldebaran format (`.aut`, read by CADP and mCRL2):
/// `des (initial, transitions, states)` then one `(from,"action",to)` per
/// transition, the silent action written `"tau"` as mCRL2 does. Names are
/// written between double quotes as they are (the format has no escapes);
/// a name holding a line break cannot be written (std::invalid_argument).
void write_aut(std::ostream& out, const Lts& lts);

/// Reads an Aldebaran file (as written by write_aut, mCRL2 or CADP): the
/// header `des (initial, transitions, states)`, then one transition per
/// line, `(from, "label", to)` or `(from, label, to)` with an unquoted label
/// that holds no comma. A quoted label ends at the last double quote before
/// the line's last comma, so labels may hold quotes and commas. The label
/// `tau` is the silent action (CADP's `i` is an ordinary action here).
/// Every problem is reported with its location under the code "aut-syntax"
/// (at most 20, then reading stops); nothing is returned when there was one.
std::optional<Lts> read_aut(const model::SourceFile& file, model::Diagnostics& diagnostics);

}  // namespace xpmc::fsm_export
