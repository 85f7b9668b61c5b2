// Helpers of the LTS tests: small LTSs from edge lists, seeded random LTSs,
// and naive reference computations that share nothing with fsm_export's
// algorithms (they work on action names, by definition, in polynomial or
// exponential time): the greatest-fixpoint strong bisimulation, weak
// traces by enumeration, and HML evaluated state by state.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/fsm_export/hml.hpp"
#include "xpmc/fsm_export/lts.hpp"

namespace xpmc::testing {

using fsm_export::ActionId;
using fsm_export::Formula;
using fsm_export::Lts;
using fsm_export::StateId;

struct EdgeText {
  StateId from;
  std::string action;
  StateId to;
};

/// An LTS of `states` states (initial `initial`) with the given edges.
inline Lts make_lts(StateId states, StateId initial, const std::vector<EdgeText>& edges) {
  fsm_export::LtsBuilder builder;
  builder.reserve_states(states);
  builder.set_initial(initial);
  for (const auto& e : edges) builder.add_transition(e.from, e.action, e.to);
  return builder.build();
}

/// A random LTS: 1..max_states states, 1..max_actions visible actions named
/// a, b, c, ..., tau with probability tau_percent per transition, about
/// `density` transitions per state, and every state reachable from the
/// initial state 0 when `connected`.
struct RandomShape {
  StateId max_states = 30;
  std::uint32_t max_actions = 3;
  std::uint32_t tau_percent = 15;
  double density = 1.6;
  bool connected = true;
};

inline std::string action_name(std::uint32_t i) { return std::string(1, static_cast<char>('a' + i)); }

inline Lts random_lts(std::mt19937& rng, const RandomShape& shape) {
  const auto n = std::uniform_int_distribution<StateId>(1, shape.max_states)(rng);
  const auto actions = std::uniform_int_distribution<std::uint32_t>(1, shape.max_actions)(rng);
  std::uniform_int_distribution<StateId> state(0, n - 1);
  std::uniform_int_distribution<std::uint32_t> percent(0, 99), action(0, actions - 1);
  const auto label = [&]() { return percent(rng) < shape.tau_percent ? std::string("tau") : action_name(action(rng)); };
  std::vector<EdgeText> edges;
  if (shape.connected) {
    for (StateId s = 1; s < n; ++s) edges.push_back({std::uniform_int_distribution<StateId>(0, s - 1)(rng), label(), s});
  }
  const auto total = static_cast<std::size_t>(shape.density * n);
  while (edges.size() < total) edges.push_back({state(rng), label(), state(rng)});
  return make_lts(n, 0, edges);
}

/// An LTS over action names: the reference computations read this.
struct NaiveGraph {
  std::size_t n = 0;
  std::vector<std::vector<std::pair<std::string, std::size_t>>> out;
  std::size_t initial_a = 0, initial_b = 0;
};

/// Both LTSs side by side (b's states after a's), with their actions by name.
inline NaiveGraph naive_graph(const Lts& a, const Lts* b = nullptr) {
  NaiveGraph g;
  const std::size_t na = a.state_count(), nb = b ? b->state_count() : 0;
  g.n = na + nb;
  g.out.resize(g.n);
  for (StateId s = 0; s < na; ++s) {
    a.for_each_out(s, [&](ActionId x, StateId t) { g.out[s].emplace_back(a.actions().name(x), t); });
  }
  for (StateId s = 0; s < nb; ++s) {
    b->for_each_out(s, [&](ActionId x, StateId t) { g.out[na + s].emplace_back(b->actions().name(x), na + t); });
  }
  g.initial_a = a.initial();
  g.initial_b = b ? na + b->initial() : 0;
  return g;
}

/// The largest strong bisimulation: all pairs related at first, then pairs
/// removed while one side has a move the other cannot match.
inline std::vector<std::vector<bool>> naive_strong(const NaiveGraph& g) {
  std::vector<std::vector<bool>> r(g.n, std::vector<bool>(g.n, true));
  const auto matched = [&](std::size_t s, std::size_t t) {
    for (const auto& [a, s2] : g.out[s]) {
      bool found = false;
      for (const auto& [b, t2] : g.out[t]) found = found || (a == b && r[s2][t2]);
      if (!found) return false;
    }
    return true;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t s = 0; s < g.n; ++s) {
      for (std::size_t t = 0; t < g.n; ++t) {
        if (r[s][t] && !(matched(s, t) && matched(t, s))) {
          r[s][t] = false;
          changed = true;
        }
      }
    }
  }
  return r;
}

/// The states reachable from `from` by tau steps (zero or more).
inline std::set<std::size_t> naive_tau_closure(const NaiveGraph& g, std::set<std::size_t> from) {
  std::vector<std::size_t> stack(from.begin(), from.end());
  while (!stack.empty()) {
    const std::size_t s = stack.back();
    stack.pop_back();
    for (const auto& [a, t] : g.out[s]) {
      if (a == "tau" && from.insert(t).second) stack.push_back(t);
    }
  }
  return from;
}

/// The states reached from `from` by the weak step tau* a tau*.
inline std::set<std::size_t> naive_weak_after(const NaiveGraph& g, const std::set<std::size_t>& from,
                                              const std::string& a) {
  std::set<std::size_t> next;
  for (const std::size_t s : naive_tau_closure(g, from)) {
    for (const auto& [b, t] : g.out[s]) {
      if (b == a) next.insert(t);
    }
  }
  return naive_tau_closure(g, next);
}

inline bool naive_has_trace(const NaiveGraph& g, std::size_t s, const std::vector<std::string>& trace) {
  std::set<std::size_t> at = naive_tau_closure(g, {s});
  for (const auto& a : trace) {
    at = naive_weak_after(g, at, a);
    if (at.empty()) return false;
  }
  return true;
}

/// The visible action names of g, sorted.
inline std::vector<std::string> naive_visible_actions(const NaiveGraph& g) {
  std::set<std::string> names;
  for (const auto& edges : g.out) {
    for (const auto& [a, t] : edges) {
      if (a != "tau") names.insert(a);
    }
  }
  return {names.begin(), names.end()};
}

/// The length of a shortest weak trace that one of s, t has and the other
/// lacks, looking at traces of at most `bound` actions (enumerated word by
/// word, shortest first); nothing when there is none that short.
inline std::optional<std::size_t> naive_shortest_difference(const NaiveGraph& g, std::size_t s, std::size_t t,
                                                            std::size_t bound) {
  const auto actions = naive_visible_actions(g);
  // The words both have, with the states each reaches.
  std::vector<std::pair<std::set<std::size_t>, std::set<std::size_t>>> level{
      {naive_tau_closure(g, {s}), naive_tau_closure(g, {t})}};
  for (std::size_t length = 1; length <= bound && !level.empty(); ++length) {
    std::vector<std::pair<std::set<std::size_t>, std::set<std::size_t>>> next;
    for (const auto& [x, y] : level) {
      for (const auto& a : actions) {
        auto x2 = naive_weak_after(g, x, a), y2 = naive_weak_after(g, y, a);
        if (x2.empty() != y2.empty()) return length;
        if (!x2.empty()) next.emplace_back(std::move(x2), std::move(y2));
      }
    }
    level = std::move(next);
  }
  return std::nullopt;
}

/// Whether f holds in state s, by the definitions (names from `actions`).
inline bool naive_holds(const NaiveGraph& g, std::size_t s, const Formula& f, const fsm_export::ActionTable& actions) {
  using Op = Formula::Op;
  const auto name = [&] { return actions.name(f.action); };
  switch (f.op) {
    case Op::truth: return true;
    case Op::falsity: return false;
    case Op::negation: return !naive_holds(g, s, f.args[0], actions);
    case Op::conjunction:
      return std::all_of(f.args.begin(), f.args.end(), [&](const Formula& x) { return naive_holds(g, s, x, actions); });
    case Op::disjunction:
      return std::any_of(f.args.begin(), f.args.end(), [&](const Formula& x) { return naive_holds(g, s, x, actions); });
    case Op::diamond:
      for (const auto& [a, t] : g.out[s]) {
        if (a == name() && naive_holds(g, t, f.args[0], actions)) return true;
      }
      return false;
    case Op::box:
      for (const auto& [a, t] : g.out[s]) {
        if (a == name() && !naive_holds(g, t, f.args[0], actions)) return false;
      }
      return true;
    case Op::weak_diamond: {
      const auto reached = name() == "tau" ? naive_tau_closure(g, {s}) : naive_weak_after(g, {s}, name());
      return std::any_of(reached.begin(), reached.end(), [&](std::size_t t) { return naive_holds(g, t, f.args[0], actions); });
    }
    case Op::until: {
      // tau-paths through states where args[0] holds
      std::set<std::size_t> seen;
      std::vector<std::size_t> stack;
      if (naive_holds(g, s, f.args[0], actions)) {
        seen.insert(s);
        stack.push_back(s);
      }
      while (!stack.empty()) {
        const std::size_t x = stack.back();
        stack.pop_back();
        if (name() == "tau" && naive_holds(g, x, f.args[1], actions)) return true;
        for (const auto& [a, t] : g.out[x]) {
          if (a == name() && naive_holds(g, t, f.args[1], actions)) return true;
          if (a == "tau" && !seen.count(t) && naive_holds(g, t, f.args[0], actions)) {
            seen.insert(t);
            stack.push_back(t);
          }
        }
      }
      return false;
    }
  }
  return false;
}

/// Transitions as (from, action name, to), sorted: to compare LTSs exactly.
inline std::vector<std::tuple<StateId, std::string, StateId>> edge_list(const Lts& lts) {
  std::vector<std::tuple<StateId, std::string, StateId>> out;
  for (StateId s = 0; s < lts.state_count(); ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) { out.emplace_back(s, lts.actions().name(a), t); });
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace xpmc::testing
