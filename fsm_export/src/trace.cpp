// Trace equivalence over weak traces (tau abstracted): reduction, subset
// construction, and the shortest distinguishing trace of two deterministic
// LTSs.
//
// Before determinising, tau-cycles are collapsed (the states of a cycle
// have the same weak traces) and the LTS is reduced by strong bisimulation
// (bisimilar states have the same traces); both are sound for traces,
// cost O(m log n), and shrink what the exponential step works on. Branching
// bisimulation would shrink more but is not needed for correctness here.
#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "trace.hpp"

namespace xpmc::fsm_export {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The tau-successors of every state, in CSR form.
struct TauGraph {
  std::vector<std::uint32_t> start;
  std::vector<StateId> succ;
};

TauGraph tau_graph(const Lts& lts) {
  const auto n = static_cast<StateId>(lts.state_count());
  TauGraph g;
  g.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (StateId s = 0; s < n; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId) {
      if (a == kTau) ++g.start[s + 1];
    });
  }
  for (StateId s = 0; s < n; ++s) g.start[s + 1] += g.start[s];
  g.succ.reserve(g.start[n]);
  for (StateId s = 0; s < n; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      if (a == kTau) g.succ.push_back(t);
    });
  }
  return g;
}

// The strongly connected components of the tau-graph (Tarjan's algorithm
// with an explicit stack): comp[s] for every state, and their number.
std::uint32_t tau_components(const Lts& lts, std::vector<std::uint32_t>& comp) {
  const auto n = static_cast<StateId>(lts.state_count());
  const TauGraph g = tau_graph(lts);
  std::vector<std::uint32_t> index(n, kNone), low(n, 0);
  comp.assign(n, kNone);
  std::vector<StateId> stack;
  struct Frame {
    StateId v;
    std::uint32_t next;
  };
  std::vector<Frame> frames;
  std::uint32_t counter = 0, count = 0;
  for (StateId root = 0; root < n; ++root) {
    if (index[root] != kNone) continue;
    const auto enter = [&](StateId v) {
      index[v] = low[v] = counter++;
      stack.push_back(v);
      frames.push_back(Frame{v, g.start[v]});
    };
    enter(root);
    while (!frames.empty()) {
      Frame& f = frames.back();
      const StateId v = f.v;
      if (f.next < g.start[v + 1]) {
        const StateId w = g.succ[f.next++];
        if (index[w] == kNone) {
          enter(w);  // invalidates f
        } else if (comp[w] == kNone) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      frames.pop_back();
      if (low[v] == index[v]) {
        StateId w = 0;
        do {
          w = stack.back();
          stack.pop_back();
          comp[w] = count;
        } while (w != v);
        ++count;
      }
      if (!frames.empty()) low[frames.back().v] = std::min(low[frames.back().v], low[v]);
    }
  }
  return count;
}

// FNV-style mixing of a sorted set of states.
std::uint64_t hash_set(const StateId* first, const StateId* last) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(last - first);
  for (; first != last; ++first) {
    h ^= *first;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 32;
  }
  return h;
}

std::string limit_message(const char* what, std::size_t limit, const char* unit, std::size_t built, const char* items) {
  return fmt::format(
      "trace equivalence: the subset construction passed its limit of {} {} ({}) after {} {}; the determinised LTS "
      "can be exponentially larger than the input",
      limit, unit, what, built, items);
}

// The tau-closed subsets of states found so far, in one pool, with an open
// addressing table over their ids.
class SubsetStore {
 public:
  explicit SubsetStore(const SubsetLimits& limits) : limits_(limits) {
    offsets_.push_back(0);
    table_.assign(1024, kNone);
  }

  std::uint32_t size() const { return static_cast<std::uint32_t>(offsets_.size() - 1); }
  const StateId* begin(std::uint32_t id) const { return pool_.data() + offsets_[id]; }
  const StateId* end(std::uint32_t id) const { return pool_.data() + offsets_[id + 1]; }

  // The id of the set (sorted, without repeats), added when new.
  std::uint32_t intern(const std::vector<StateId>& set, std::size_t extra_bytes) {
    const std::uint64_t h = hash_set(set.data(), set.data() + set.size());
    std::size_t mask = table_.size() - 1, i = static_cast<std::size_t>(h) & mask;
    while (table_[i] != kNone) {
      const std::uint32_t id = table_[i];
      if (static_cast<std::size_t>(end(id) - begin(id)) == set.size() && std::equal(set.begin(), set.end(), begin(id))) {
        return id;
      }
      i = (i + 1) & mask;
    }
    const std::uint32_t id = size();
    if (id >= limits_.max_states || id == kNone - 1) {
      throw LimitExceeded(limit_message("SubsetLimits::max_states", limits_.max_states, "states", id, "states"));
    }
    // The bytes held once the set is in, counting the old and the new
    // arrays of a vector that has to grow (both live while it moves): the
    // check comes before the allocation.
    const auto grown = [](std::size_t capacity, std::size_t needed, std::size_t item) {
      return (needed <= capacity ? capacity : capacity + std::max(needed, 2 * capacity)) * item;
    };
    const bool rehash = 2 * (static_cast<std::size_t>(id) + 1) > table_.size();
    const std::size_t bytes = grown(pool_.capacity(), pool_.size() + set.size(), sizeof(StateId)) +
                              grown(offsets_.capacity(), offsets_.size() + 1, sizeof(std::uint64_t)) +
                              table_.size() * (rehash ? 3 : 1) * sizeof(std::uint32_t) + extra_bytes;
    if (bytes > limits_.max_bytes) {
      throw LimitExceeded(limit_message("SubsetLimits::max_bytes", limits_.max_bytes, "bytes", id, "states"));
    }
    if (limits_.poll && (id & 1023u) == 0) limits_.poll(id, bytes);
    pool_.insert(pool_.end(), set.begin(), set.end());
    offsets_.push_back(pool_.size());
    table_[i] = id;
    if (rehash) grow();
    return id;
  }

 private:
  void grow() {
    std::vector<std::uint32_t> table(table_.size() * 2, kNone);
    const std::size_t mask = table.size() - 1;
    for (std::uint32_t id = 0; id < size(); ++id) {
      std::size_t i = static_cast<std::size_t>(hash_set(begin(id), end(id))) & mask;
      while (table[i] != kNone) i = (i + 1) & mask;
      table[i] = id;
    }
    table_.swap(table);
  }

  const SubsetLimits& limits_;
  std::vector<StateId> pool_;
  std::vector<std::uint64_t> offsets_;
  std::vector<std::uint32_t> table_;
};

}  // namespace

namespace detail {

TraceReduction reduce_for_traces(const Lts& lts) {
  const auto n = static_cast<StateId>(lts.state_count());
  std::vector<std::uint32_t> comp;
  const std::uint32_t components = tau_components(lts, comp);
  bool tau_loop = false;
  for (StateId s = 0; s < n && !tau_loop; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) { tau_loop = tau_loop || (a == kTau && t == s); });
  }
  // Without tau-cycles the input is its own collapse (no copy).
  Lts built;
  if (components != n || tau_loop) {
    // The quotient by the components, dropping the tau-steps inside one
    // (what a branching quotient drops).
    built = quotient(lts, Partition{comp, components}, Equivalence::branching);
  } else {
    for (StateId s = 0; s < n; ++s) comp[s] = s;
  }
  const Lts& collapsed = components != n || tau_loop ? built : lts;
  const Partition p = strong_bisimulation(collapsed);
  TraceReduction r{quotient(collapsed, p, Equivalence::strong), {}};
  r.state_of.resize(n);
  for (StateId s = 0; s < n; ++s) r.state_of[s] = p.block[comp[s]];
  return r;
}

Lts subset_construction(const Lts& lts, StateId start, const SubsetLimits& limits) {
  const auto n = static_cast<StateId>(lts.state_count());
  if (start >= n) throw std::out_of_range(fmt::format("subset_construction: no state {}", start));
  auto store = std::make_unique<SubsetStore>(limits);
  LtsBuilder builder(lts.actions());
  std::size_t edges = 0;
  // The builder's transitions: 12 bytes each, in a vector up to twice as
  // large as its contents, and the stamps of the closure.
  const std::size_t fixed_bytes = std::size_t{n} * sizeof(std::uint32_t);
  const auto edge_bytes = [&] { return fixed_bytes + (edges + 1) * 24; };

  // tau*-closure of `set` in place (sorted on return), by a search over the
  // tau-transitions with a stamp per state.
  std::vector<std::uint32_t> stamp(n, kNone);
  std::uint32_t epoch = 0;
  std::vector<StateId> stack;
  const auto close = [&](std::vector<StateId>& set) {
    ++epoch;
    stack.clear();
    std::size_t kept = 0;
    for (const StateId s : set) {
      if (stamp[s] != epoch) {
        stamp[s] = epoch;
        set[kept++] = s;
        stack.push_back(s);
      }
    }
    set.resize(kept);
    while (!stack.empty()) {
      const StateId s = stack.back();
      stack.pop_back();
      for (auto [it, last] = boost::out_edges(s, lts.graph()); it != last; ++it) {
        if (lts.graph()[*it].action != kTau) break;  // out-edges are sorted by action, tau first
        const auto t = static_cast<StateId>(boost::target(*it, lts.graph()));
        if (stamp[t] != epoch) {
          stamp[t] = epoch;
          set.push_back(t);
          stack.push_back(t);
        }
      }
    }
    std::sort(set.begin(), set.end());
  };

  std::vector<StateId> set{start};
  close(set);
  store->intern(set, edge_bytes());
  struct Step {
    ActionId action;
    StateId target;
  };
  std::vector<Step> steps;
  for (std::uint32_t id = 0; id < store->size(); ++id) {
    steps.clear();
    for (const StateId* s = store->begin(id); s != store->end(id); ++s) {
      lts.for_each_out(*s, [&](ActionId a, StateId t) {
        if (a != kTau) steps.push_back(Step{a, t});
      });
    }
    std::sort(steps.begin(), steps.end(),
              [](const Step& x, const Step& y) { return x.action != y.action ? x.action < y.action : x.target < y.target; });
    for (std::size_t i = 0; i < steps.size();) {
      const ActionId a = steps[i].action;
      set.clear();
      for (; i < steps.size() && steps[i].action == a; ++i) set.push_back(steps[i].target);
      close(set);
      const std::uint32_t target = store->intern(set, edge_bytes());
      builder.add_transition(id, a, target);
      ++edges;
    }
  }
  builder.reserve_states(store->size());
  builder.set_initial(0);
  store.reset();  // before the graph is built
  return builder.build();
}

std::optional<TraceDifference> shortest_difference(const Lts& first, const Lts& second, const SubsetLimits& limits) {
  // Breadth-first over the pairs of states reached by one trace, level by
  // level, so the first level with a difference gives a shortest trace.
  struct Node {
    StateId x, y;
    std::uint32_t parent;
    ActionId action;
  };
  std::vector<Node> nodes;
  std::vector<std::uint64_t> keys(1024, ~std::uint64_t{0});
  const auto key_of = [](StateId x, StateId y) { return (static_cast<std::uint64_t>(x) << 32) | y; };
  const auto slot_of = [&](std::uint64_t key) {
    std::uint64_t h = key * 0x9e3779b97f4a7c15ull;
    h ^= h >> 31;
    return static_cast<std::size_t>(h) & (keys.size() - 1);
  };
  const auto visit = [&](StateId x, StateId y, std::uint32_t parent, ActionId a) {
    const std::uint64_t key = key_of(x, y);
    std::size_t i = slot_of(key);
    while (keys[i] != ~std::uint64_t{0}) {
      if (keys[i] == key) return;
      i = (i + 1) & (keys.size() - 1);
    }
    if (nodes.size() >= limits.max_states) {
      throw LimitExceeded(
          limit_message("SubsetLimits::max_states", limits.max_states, "pairs of states", nodes.size(), "pairs"));
    }
    if (limits.poll && (nodes.size() & 1023u) == 0) {
      limits.poll(nodes.size(), nodes.capacity() * sizeof(Node) + keys.size() * sizeof(std::uint64_t));
    }
    keys[i] = key;
    nodes.push_back(Node{x, y, parent, a});
    if (2 * nodes.size() > keys.size()) {
      keys.assign(keys.size() * 2, ~std::uint64_t{0});
      for (const Node& node : nodes) {
        const std::uint64_t k = key_of(node.x, node.y);
        std::size_t j = slot_of(k);
        while (keys[j] != ~std::uint64_t{0}) j = (j + 1) & (keys.size() - 1);
        keys[j] = k;
      }
      if (nodes.capacity() * sizeof(Node) + keys.size() * sizeof(std::uint64_t) > limits.max_bytes) {
        throw LimitExceeded(limit_message("SubsetLimits::max_bytes", limits.max_bytes, "bytes", nodes.size(), "pairs"));
      }
    }
  };

  // The actions of a deterministic LTS's state, with their targets, sorted.
  struct Out {
    ActionId action;
    StateId target;
  };
  std::vector<Out> xs, ys;
  const auto outs = [](const Lts& lts, StateId s, std::vector<Out>& out) {
    out.clear();
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      if (a == kTau) throw std::invalid_argument("shortest_difference: the LTSs must have no tau");
      if (!out.empty() && out.back().action == a) throw std::invalid_argument("shortest_difference: the LTSs must be deterministic");
      out.push_back(Out{a, t});
    });
  };

  visit(first.initial(), second.initial(), kNone, kTau);
  std::size_t level_begin = 0;
  while (level_begin < nodes.size()) {
    const std::size_t level_end = nodes.size();
    // The first difference of this level for each side: (node, action).
    std::optional<std::pair<std::uint32_t, ActionId>> found[2];
    for (std::size_t id = level_begin; id < level_end; ++id) {
      outs(first, nodes[id].x, xs);
      outs(second, nodes[id].y, ys);
      std::size_t i = 0, j = 0;
      while (i < xs.size() || j < ys.size()) {
        if (j == ys.size() || (i < xs.size() && xs[i].action < ys[j].action)) {
          if (!found[0]) found[0] = {static_cast<std::uint32_t>(id), xs[i].action};
          ++i;
        } else if (i == xs.size() || ys[j].action < xs[i].action) {
          if (!found[1]) found[1] = {static_cast<std::uint32_t>(id), ys[j].action};
          ++j;
        } else {
          if (!found[0] && !found[1]) {
            visit(xs[i].target, ys[j].target, static_cast<std::uint32_t>(id), xs[i].action);
          }
          ++i;
          ++j;
        }
      }
    }
    const int side = found[0] ? 0 : found[1] ? 1 : -1;
    if (side >= 0) {
      TraceDifference d;
      d.side = side;
      d.trace.push_back(found[side]->second);
      for (std::uint32_t id = found[side]->first; nodes[id].parent != kNone; id = nodes[id].parent) {
        d.trace.push_back(nodes[id].action);
      }
      std::reverse(d.trace.begin(), d.trace.end());
      return d;
    }
    level_begin = level_end;
  }
  return std::nullopt;
}

}  // namespace detail

Lts determinise(const Lts& lts, const SubsetLimits& limits) {
  if (lts.state_count() == 0) return LtsBuilder(lts.actions()).build();
  // Already deterministic and tau-free: the subsets would be single states.
  bool deterministic = true;
  for (StateId s = 0; s < lts.state_count() && deterministic; ++s) {
    ActionId last = ActionTable::kNone;
    lts.for_each_out(s, [&](ActionId a, StateId) {
      deterministic = deterministic && a != kTau && a != last;
      last = a;
    });
  }
  if (deterministic) return reachable_part(lts);
  const detail::TraceReduction r = detail::reduce_for_traces(lts);
  return detail::subset_construction(r.lts, r.state_of[lts.initial()], limits);
}

}  // namespace xpmc::fsm_export
