#include "xpmc/fsm_export/controller_diff.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

namespace xpmc::fsm_export {

namespace {

using Words = std::vector<std::uint32_t>;

// The message objects a loop can receive, by name.
std::vector<std::string> receivable_names(const kilobot::RobotLoop& loop) {
  std::vector<std::string> out;
  for (auto o : loop.receivable()) out.push_back(loop.object_names()[o]);
  return out;
}

// The objects of `names` a loop can receive, in its ids (the others arrive
// but nothing takes them: dropped).
std::vector<model::ObjectId> heard_of(const kilobot::RobotLoop& loop, const std::vector<std::string>& names) {
  std::vector<model::ObjectId> out;
  for (const auto& n : names) {
    auto o = loop.find_object(n);
    if (o && std::find(loop.receivable().begin(), loop.receivable().end(), *o) != loop.receivable().end()) {
      out.push_back(*o);
    }
  }
  return out;
}

// A stimulus whose graph passes the state limit: that row has no figure,
// the others are still tried.
class StimulusStateLimit : public LimitExceeded {
 public:
  using LimitExceeded::LimitExceeded;
};

// The states of one side under a stimulus: `prefix` ticks with the given
// messages, then `held` in every tick; settled states are those from which
// no tick can change an observable.
class Settler {
 public:
  Settler(kilobot::RobotLoop& loop, const Observe& observe, std::size_t max_states, Budget* budget)
      : loop_(loop), observe_(observe), max_states_(max_states), budget_(budget) {}

  // The phase's name, for the budget's messages and the progress line.
  std::string phase;

  Settling run(const std::vector<Words>& start, const std::vector<std::vector<std::string>>& prefix,
               const std::vector<std::string>& held, std::vector<Words>* settled_states) {
    // the prefix, tick by tick (a layered, acyclic part)
    std::vector<Words> layer = start;
    for (const auto& names : prefix) {
      const auto heard = heard_of(loop_, names);
      std::set<Words> next;
      for (const auto& s : layer) {
        if (loop_.expand_heard(s, heard) != model::StepStatus::finished) {
          next.insert(s);  // a stopped robot stays as it is
          continue;
        }
        for (std::size_t i = 0; i < loop_.successor_count(); ++i) {
          auto t = loop_.successor(i);
          next.insert(Words(t.begin(), t.end()));
        }
      }
      layer.assign(next.begin(), next.end());
    }
    // the graph under the held input, from the layer's states
    const auto heard = heard_of(loop_, held);
    std::unordered_map<Words, std::uint32_t, kilobot::StateWordsHash> index;
    std::vector<Words> states;
    std::vector<std::vector<std::uint32_t>> succ;
    std::vector<bool> changes;  // some tick from the state changes an observable
    std::deque<std::uint32_t> queue;
    Settling out;
    std::size_t bytes = 0;
    const std::size_t state_bytes =
        2 * (loop_.initial().size() * sizeof(std::uint32_t) + sizeof(Words)) + 4 * sizeof(void*) + sizeof(Words);
    auto id_of = [&](const Words& w) -> std::optional<std::uint32_t> {
      auto it = index.find(w);
      if (it != index.end()) return it->second;
      if (states.size() >= max_states_) return std::nullopt;
      bytes += state_bytes;
      const auto id = static_cast<std::uint32_t>(states.size());
      index.emplace(w, id);
      states.push_back(w);
      succ.emplace_back();
      changes.push_back(false);
      queue.push_back(id);
      return id;
    };
    std::vector<std::uint32_t> roots;
    for (const auto& s : layer) {
      if (auto id = id_of(s)) roots.push_back(*id);
    }
    bool truncated = false;
    while (!queue.empty()) {
      if (budget_ != nullptr) budget_->check(phase, states.size(), bytes);
      const auto s = queue.front();
      queue.pop_front();
      const Words state = states[s];
      if (loop_.expand_heard(state, heard) != model::StepStatus::finished) continue;
      std::vector<Words> next;
      for (std::size_t i = 0; i < loop_.successor_count(); ++i) {
        auto t = loop_.successor(i);
        next.emplace_back(t.begin(), t.end());
      }
      for (auto& t : next) {
        if (!same_observation(loop_, state, t, observe_)) changes[s] = true;
        auto id = id_of(t);
        if (!id) {
          truncated = true;
          continue;
        }
        succ[s].push_back(*id);
        bytes += sizeof(std::uint32_t);
      }
    }
    if (truncated) throw StimulusStateLimit(fmt::format("more than {} states under one stimulus", max_states_));
    const std::size_t n = states.size();
    // unsettled: a change is reachable (backwards from the changing states)
    std::vector<std::vector<std::uint32_t>> pred(n);
    for (std::uint32_t s = 0; s < n; ++s) {
      for (auto t : succ[s]) pred[t].push_back(s);
    }
    std::vector<bool> unsettled(n, false);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t s = 0; s < n; ++s) {
      if (changes[s]) {
        unsettled[s] = true;
        stack.push_back(s);
      }
    }
    while (!stack.empty()) {
      const auto t = stack.back();
      stack.pop_back();
      for (auto s : pred[t]) {
        if (!unsettled[s]) {
          unsettled[s] = true;
          stack.push_back(s);
        }
      }
    }
    // min: breadth-first to a settled state; max: the longest path through
    // unsettled states (none when they hold a cycle reachable from a root)
    const auto base = static_cast<std::uint64_t>(prefix.size());
    std::vector<std::int64_t> dist(n, -1);
    std::deque<std::uint32_t> bfs;
    for (auto r : roots) {
      if (dist[r] < 0) {
        dist[r] = 0;
        bfs.push_back(r);
      }
    }
    std::set<std::string> settled_in;
    std::set<Words> settled_set;
    while (!bfs.empty()) {
      const auto s = bfs.front();
      bfs.pop_front();
      if (!unsettled[s]) {
        if (!out.min) out.min = base + static_cast<std::uint64_t>(dist[s]);
        settled_in.insert(observation_label(loop_, states[s], observe_));
        settled_set.insert(states[s]);
        continue;  // runs stop at their first settled state
      }
      for (auto t : succ[s]) {
        if (dist[t] < 0) {
          dist[t] = dist[s] + 1;
          bfs.push_back(t);
        }
      }
    }
    // longest path: iterative DFS with colours over unsettled states
    std::vector<std::uint8_t> colour(n, 0);  // 0 new, 1 on the stack, 2 done
    std::vector<std::uint64_t> longest(n, 0);
    bool cycle = false;
    for (auto r : roots) {
      if (colour[r] != 0 || !unsettled[r]) continue;
      std::vector<std::pair<std::uint32_t, std::size_t>> dfs{{r, 0}};
      colour[r] = 1;
      while (!dfs.empty() && !cycle) {
        auto& [s, i] = dfs.back();
        if (i < succ[s].size()) {
          const auto t = succ[s][i++];
          if (!unsettled[t]) {
            longest[s] = std::max<std::uint64_t>(longest[s], 1);
            continue;
          }
          if (colour[t] == 1) {
            cycle = true;
            break;
          }
          if (colour[t] == 0) {
            colour[t] = 1;
            dfs.emplace_back(t, 0);
          } else {
            longest[s] = std::max(longest[s], longest[t] + 1);
          }
          continue;
        }
        colour[s] = 2;
        const auto done = s;
        dfs.pop_back();
        if (!dfs.empty()) longest[dfs.back().first] = std::max(longest[dfs.back().first], longest[done] + 1);
      }
      if (cycle) break;
    }
    // a stopped robot (halted, error) is settled by definition: it has no
    // successor and so no change (unsettled[] is false for it)
    out.may_never_settle = cycle;
    if (!cycle) {
      std::uint64_t m = 0;
      for (auto r : roots) m = std::max(m, unsettled[r] ? longest[r] : 0);
      out.max = base + m;
    }
    out.settled_in.assign(settled_in.begin(), settled_in.end());
    if (settled_states) {
      // every settled state reachable (what a later stimulus starts from)
      std::vector<bool> seen(n, false);
      std::vector<std::uint32_t> st(roots.begin(), roots.end());
      for (auto r : roots) seen[r] = true;
      while (!st.empty()) {
        const auto s = st.back();
        st.pop_back();
        if (!unsettled[s]) settled_states->push_back(states[s]);
        for (auto t : succ[s]) {
          if (!seen[t]) {
            seen[t] = true;
            st.push_back(t);
          }
        }
      }
    }
    return out;
  }

 private:
  kilobot::RobotLoop& loop_;
  Observe observe_;
  std::size_t max_states_;
  Budget* budget_;
};

std::string set_text(const std::vector<std::string>& names) { return fmt::format("{{{}}}", fmt::join(names, ",")); }

}  // namespace

TraceRun run_trace(const ControllerLts& c, kilobot::RobotLoop& loop, const std::vector<std::string>& trace) {
  const Lts& lts = c.lts;
  const auto n = lts.state_count();
  std::vector<ActionId> wanted;
  for (const auto& a : trace) wanted.push_back(lts.actions().find(a));
  // breadth-first over (state, actions matched)
  struct Node {
    StateId state;
    std::uint32_t pos;
    std::int64_t parent;
    ActionId action;
  };
  std::vector<Node> nodes;
  std::unordered_map<std::uint64_t, std::size_t> seen;
  auto key = [&](StateId s, std::uint32_t pos) { return static_cast<std::uint64_t>(pos) * n + s; };
  nodes.push_back({lts.initial(), 0, -1, kTau});
  seen.emplace(key(lts.initial(), 0), 0);
  std::size_t best = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node cur = nodes[i];
    if (cur.pos > nodes[best].pos) best = i;
    if (cur.pos == wanted.size()) break;
    lts.for_each_out(cur.state, [&](ActionId a, StateId t) {
      std::uint32_t pos = cur.pos;
      if (a != kTau) {
        if (a != wanted[pos]) return;
        ++pos;
      }
      if (seen.emplace(key(t, pos), nodes.size()).second) {
        nodes.push_back({t, pos, static_cast<std::int64_t>(i), a});
      }
    });
  }
  TraceRun out;
  out.matched = nodes[best].pos;
  out.complete = out.matched == wanted.size();
  std::vector<std::size_t> path;
  for (std::int64_t i = static_cast<std::int64_t>(best); i >= 0; i = nodes[static_cast<std::size_t>(i)].parent) {
    path.push_back(static_cast<std::size_t>(i));
  }
  std::reverse(path.begin(), path.end());
  // LTS steps to ticks: a tick ends at a robot state
  TickLine tick;
  bool open = false;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Node& node = nodes[path[k]];
    const std::string& name = lts.actions().name(node.action);
    if (node.action != kTau && name.starts_with("in(")) {
      tick.input = name;
    } else if (node.action != kTau) {
      tick.output = name;
    }
    open = true;
    if (!c.intermediate[node.state]) {
      tick.state = loop.state_text(c.robot_states[c.robot_of[node.state]]);
      out.ticks.push_back(std::move(tick));
      tick = {};
      open = false;
    }
  }
  if (open) {
    tick.partial = true;
    out.ticks.push_back(std::move(tick));
  }
  if (!out.complete) {
    // what it offers after the matched prefix: visible actions after tau*
    std::set<std::string> offered;
    std::vector<bool> visited(n, false);
    std::vector<StateId> stack;
    for (const auto& node : nodes) {
      if (node.pos == out.matched && !visited[node.state]) {
        visited[node.state] = true;
        stack.push_back(node.state);
      }
    }
    while (!stack.empty()) {
      const auto s = stack.back();
      stack.pop_back();
      lts.for_each_out(s, [&](ActionId a, StateId t) {
        if (a != kTau) {
          offered.insert(lts.actions().name(a));
        } else if (!visited[t]) {
          visited[t] = true;
          stack.push_back(t);
        }
      });
    }
    out.offered.assign(offered.begin(), offered.end());
  }
  return out;
}

std::vector<LatencyRow> latency_table(kilobot::RobotLoop& a, kilobot::RobotLoop& b, const Observe& observe,
                                      std::size_t max_states, Budget* budget) {
  std::set<std::string> all;
  for (auto* loop : {&a, &b}) {
    for (const auto& name : receivable_names(*loop)) all.insert(name);
  }
  const std::vector<std::string> objects(all.begin(), all.end());
  std::vector<LatencyRow> rows;
  Settler sa(a, observe, max_states, budget), sb(b, observe, max_states, budget);
  const std::vector<Words> ia{a.initial()}, ib{b.initial()};
  std::map<std::string, std::pair<std::vector<Words>, std::vector<Words>>> settled;  // per held object
  std::map<std::string, std::pair<std::optional<std::string>, std::optional<std::string>>> unknown;  // per held object
  // Once a limit of the budget is reached, every later row is unknown too
  // (for the same reason), rather than searched past the limit.
  std::optional<std::string> stopped;
  auto settle = [&](Settler& s, const char* side, const std::string& stimulus, const std::vector<Words>& start,
                    const std::vector<std::vector<std::string>>& prefix, const std::vector<std::string>& held,
                    std::vector<Words>* keep) {
    Settling out;
    if (stopped) {
      out.unknown = stopped;
      return out;
    }
    s.phase = fmt::format("measuring the latency of {} under {}", side, stimulus);
    try {
      if (budget != nullptr) budget->check_now(s.phase);
      return s.run(start, prefix, held, keep);
    } catch (const StimulusStateLimit& limit) {
      out.unknown = limit.what();
    } catch (const LimitExceeded& limit) {  // the budget's: time, memory, interrupt
      out.unknown = limit.what();
      stopped = limit.what();
    }
    return out;
  };
  for (const auto& c : objects) {
    LatencyRow row{"one colour held", fmt::format("{} every tick", c), {}, {}};
    auto& keep = settled[c];
    row.a = settle(sa, "A", row.stimulus, ia, {}, {c}, &keep.first);
    row.b = settle(sb, "B", row.stimulus, ib, {}, {c}, &keep.second);
    unknown[c] = {row.a.unknown, row.b.unknown};
    rows.push_back(std::move(row));
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t j = i + 1; j < objects.size(); ++j) {
      const std::vector<std::string> both{objects[i], objects[j]};
      LatencyRow row{"two colours in a tick", fmt::format("{} in one tick, then nothing", set_text(both)), {}, {}};
      row.a = settle(sa, "A", row.stimulus, ia, {both}, {}, nullptr);
      row.b = settle(sb, "B", row.stimulus, ib, {both}, {}, nullptr);
      rows.push_back(std::move(row));
    }
  }
  for (const auto& c1 : objects) {
    for (const auto& c2 : objects) {
      if (c1 == c2) continue;
      LatencyRow row{"a colour change", fmt::format("{} every tick until settled, then {} every tick", c1, c2), {}, {}};
      const auto& from = settled[c1];
      const auto& from_unknown = unknown[c1];
      // from settled states that are not all known, no figure is known either
      auto after = [&](Settler& s, const char* side, const std::vector<Words>& start,
                       const std::optional<std::string>& before) {
        if (before) {
          Settling out;
          out.unknown = fmt::format("the settling under {} every tick is unknown: {}", c1, *before);
          return out;
        }
        return settle(s, side, row.stimulus, start, {}, {c2}, nullptr);
      };
      row.a = after(sa, "A", from.first, from_unknown.first);
      row.b = after(sb, "B", from.second, from_unknown.second);
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

DiffPart diff_controllers(kilobot::RobotLoop& a, kilobot::RobotLoop& b, const DiffOptions& options) {
  DiffPart part;
  Budget* budget = options.budget;
  // Whether the budget is spent (then nothing else is attempted).
  std::optional<std::string> stopped;
  auto spent = [&](std::string_view phase) {
    if (stopped || budget == nullptr) return stopped.has_value();
    try {
      budget->check_now(phase);
    } catch (const LimitExceeded& limit) {
      stopped = limit.what();
    }
    return stopped.has_value();
  };
  auto lts_bytes = [](const ControllerLts& c) {
    return c.lts.transition_count() * (2 * sizeof(std::uint32_t) + 4 * sizeof(void*)) +
           c.lts.state_count() * 8 * sizeof(void*) +
           c.robot_states.size() * (sizeof(std::vector<std::uint32_t>) +
                                    (c.robot_states.empty() ? 0 : c.robot_states[0].size() * sizeof(std::uint32_t)));
  };
  auto explore = [&](kilobot::RobotLoop& loop, const char* phase) {
    ControllerLts c;
    if (spent(phase)) {
      c.complete = false;
      c.limit = stopped;
      return c;
    }
    c = controller_lts(loop, options.observe, options.max_states, budget, phase);
    if (budget != nullptr) budget->retain(lts_bytes(c));
    return c;
  };
  part.lts_a = explore(a, "exploring A's loop");
  part.lts_b = explore(b, "exploring B's loop");
  const ControllerLts& la = part.lts_a;
  const ControllerLts& lb = part.lts_b;
  SubsetLimits subset;
  if (budget != nullptr) {
    subset.poll = [budget](std::size_t built, std::size_t bytes) {
      budget->check("determinising for trace equivalence", built, bytes);
    };
  }
  auto size_of = [&](const ControllerLts& c) {
    SideSize s;
    s.robot_states = c.robot_states.size();
    s.ticks = c.ticks;
    s.lts_states = c.lts.state_count();
    s.lts_transitions = c.lts.transition_count();
    s.complete = c.complete;
    for (Equivalence e : options.equivalences) {
      SideSize::Minimised m{e, 0, 0, false, std::nullopt};
      if (c.complete && !spent("minimising")) {
        try {
          Lts q = minimise(c.lts, e, subset);
          m.states = q.state_count();
          m.transitions = q.transition_count();
          m.done = true;
          m.quotient = std::move(q);
        } catch (const std::runtime_error&) {
          m.done = false;
          spent("minimising");  // a budget's limit stops what follows too
        }
      }
      s.minimised.push_back(m);
    }
    return s;
  };
  part.a = size_of(la);
  part.b = size_of(lb);
  for (Equivalence e : options.equivalences) {
    Verdict v;
    v.equivalence = e;
    if (!la.complete || !lb.complete) {
      const ControllerLts& cut = la.complete ? lb : la;
      v.inconclusive = fmt::format("{}'s loop was not explored to the end: {}", la.complete ? "B" : "A",
                                   cut.limit.value_or("a limit was reached"));
      part.verdicts.push_back(std::move(v));
      continue;
    }
    if (spent("comparing")) {
      v.inconclusive = *stopped;
      part.verdicts.push_back(std::move(v));
      continue;
    }
    try {
      Comparison c = compare(la.lts, lb.lts, e, subset);
      v.equivalent = c.equivalent;
      if (c.trace) {
        v.trace = c.trace;
        v.trace_side = c.trace_side;
        v.run_a = run_trace(la, a, *c.trace);
        v.run_b = run_trace(lb, b, *c.trace);
      }
      if (c.formula) {
        v.formula = to_string(*c.formula, c.actions);
        v.formula_size = formula_size(*c.formula);
      }
    } catch (const std::runtime_error& error) {
      v.inconclusive = error.what();
    }
    part.verdicts.push_back(std::move(v));
  }
  if (options.latencies) part.latencies = latency_table(a, b, options.observe, options.max_states, budget);
  return part;
}

}  // namespace xpmc::fsm_export
