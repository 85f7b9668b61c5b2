// Branching bisimulation (divergence-blind, tau = action 0, as mCRL2's
// `branching-bisim`) by partition refinement, and formulas that tell apart
// states it separates.
//
// Collapsing. States on a common tau-cycle are branching bisimilar, so the
// tau strongly connected components (an iterative Tarjan: no recursion, a
// million states deep or not) become single states, and the tau steps inside
// a component, tau self-loops among them, are dropped (divergence does not
// count). What remains is tau-acyclic.
//
// Stability (Groote and Vaandrager, 1990). A tau step between two states of
// the same block is inert; a state without inert steps is a bottom state of
// its block. As the inert steps are acyclic, every state reaches a bottom
// state of its block by inert steps, and a block B is stable under a
// splitter (a, C), a an action and C a set of blocks (not a = tau with B in
// C), exactly when no state of B reaches, by inert steps, an a-step into C,
// or every bottom state of B has an a-step into C itself. When B is not
// stable, the states that reach such a step and the others are not
// branching bisimilar, and B is split into the two.
//
// Refinement, with constellations as Groote, Jansen, Keiren and Wijs (2017)
// do: the blocks are grouped into constellations, and every block is stable
// under every (action, constellation), tau steps inside its own
// constellation aside, but for the block's "unverified" bottom states (new
// bottom states not checked yet). A constellation of two blocks or more
// gives up its lighter block b (states plus incoming transitions) as a
// constellation of its own; then (`refine`), for each action a of a step
// into b, one pass over b's incoming a-steps marks their sources, and
// - a block with a marked state and an unmarked bottom state is split into
//   the states that reach a marked one by inert steps and the others;
// - the part with the marked states was stable under (a, b + rest), so its
//   bottom states lacking an a-step into the rest of the constellation are
//   among the marked ones; if there are any, the states that cannot reach
//   such a step by inert steps split off. That part is computed from the
//   lacking bottom states (a state is in when all its inert steps lead into
//   it) and, for big blocks, also from the other side at the same pace,
//   backwards from the states with such a step (bottom states known, the
//   others from per-block lists of steps by action and constellation), and
//   the first one complete is taken, so that the cost is the smaller part's.
// A split can make states bottom states (all their inert steps led to the
// other part); such a block is checked (`stabilise`) against one of its
// verified bottom states, whose steps are exactly what the block's states
// can reach (or, without one, as a whole). Every split is justified, so the
// refinement ends, when every constellation is a single block, at the
// coarsest branching bisimulation. The smaller part of a split becomes the
// new block, and a state is in the lighter block b O(log m) times. Each
// refinement step costs O(m) at worst, so the worst case is O(n m) as
// Groote and Vaandrager's; on random and structured LTSs of a million
// states it behaves like O(m log n) (the bookkeeping of new bottom states
// and of the lacking states is not bounded as tightly as in that paper).
// Everything lives in flat arrays: per transition, its entry in each
// direction and, when there are tau steps, two links of the step lists.
//
// Evidence. With its history kept, the refinement is a binary tree of blocks:
// each split block records its splitter (a, C), C being a constellation as
// it was then, and its two halves. Two states are told apart at the block
// where they were separated, the one in the half that reaches the step (s)
// from the other (t), by
//     f <a> g
// where f holds along an inert path from s to the a-step and fails at every
// state outside the split block that t reaches by tau steps inside it, and g
// holds at the target in C and fails at every a-successor of those states
// (and at those states themselves when a = tau). g is a conjunction of
// formulas telling the target from each of those successors; f, for each
// exit u, a disjunction over the path's states x of formulas telling x from
// u (written with negation and conjunction). All of them tell apart pairs of
// states separated earlier, so the recursion ends; formulas are cached per
// pair of final blocks, since a formula holds in all branching bisimilar
// states alike. On LTSs of moderate size the states where each formula holds
// are kept too, and a conjunct or disjunct is left out when the others
// already do its work.
#include "branching.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace xpmc::fsm_export {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct Arc {
  ActionId action;
  StateId state;
  friend bool operator==(const Arc&, const Arc&) = default;
};

// The LTS with its tau-SCCs collapsed, as flat compressed rows in both
// directions. A state's outgoing arcs are sorted by (action, target), its
// incoming arcs have the tau arcs first; either way the out_tau/in_tau first
// arcs of a state are its tau arcs.
struct TauAcyclic {
  std::vector<StateId> of;  // original state -> state here
  StateId n = 0;
  ActionId actions = 1;  // every action id is below it
  std::vector<std::uint64_t> out_begin, in_begin;  // n + 1 each
  std::vector<Arc> out, in;                        // out: target in .state; in: source in .state
  std::vector<std::uint32_t> out_tau, in_tau;
};

// The component of every state in the graph of its tau transitions, and how
// many components there are (Tarjan's algorithm with an explicit stack).
std::vector<StateId> tau_components(const Lts& lts, StateId& count) {
  const auto n = static_cast<StateId>(lts.state_count());
  std::vector<std::uint64_t> begin(std::size_t{n} + 1, 0);
  for (StateId s = 0; s < n; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId) {
      if (a == kTau) ++begin[s + 1];
    });
  }
  for (StateId s = 0; s < n; ++s) begin[s + 1] += begin[s];
  std::vector<StateId> succ(begin[n]);
  for (StateId s = 0; s < n; ++s) {
    auto at = begin[s];
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      if (a == kTau) succ[at++] = t;
    });
  }
  std::vector<StateId> comp(n, kNone), index(n, kNone), low(n, 0), stack;
  struct Frame {
    StateId state;
    std::uint64_t next;
  };
  std::vector<Frame> calls;
  StateId counter = 0;
  count = 0;
  for (StateId root = 0; root < n; ++root) {
    if (index[root] != kNone) continue;
    index[root] = low[root] = counter++;
    stack.push_back(root);
    calls.push_back({root, begin[root]});
    while (!calls.empty()) {
      const StateId v = calls.back().state;
      if (calls.back().next < begin[v + 1]) {
        const StateId w = succ[calls.back().next++];
        if (index[w] == kNone) {
          index[w] = low[w] = counter++;
          stack.push_back(w);
          calls.push_back({w, begin[w]});
        } else if (comp[w] == kNone) {  // visited and not yet in a component: on the stack
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      calls.pop_back();
      if (!calls.empty()) {
        const StateId u = calls.back().state;
        low[u] = std::min(low[u], low[v]);
      }
      if (low[v] == index[v]) {
        StateId w = kNone;
        do {
          w = stack.back();
          stack.pop_back();
          comp[w] = count;
        } while (w != v);
        ++count;
      }
    }
  }
  return comp;
}

TauAcyclic collapse(const Lts& lts) {
  if (lts.state_count() >= kNone) throw std::length_error("branching bisimulation: too many states");
  TauAcyclic g;
  g.of = tau_components(lts, g.n);
  const auto n0 = static_cast<StateId>(lts.state_count());
  auto& ob = g.out_begin;
  ob.assign(std::size_t{g.n} + 1, 0);
  for (StateId s = 0; s < n0; ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      if (a == kTau && g.of[s] == g.of[t]) return;
      ++ob[g.of[s] + 1];
      g.actions = std::max(g.actions, a + 1);
    });
  }
  for (StateId c = 0; c < g.n; ++c) ob[c + 1] += ob[c];
  g.out.resize(ob[g.n]);
  {
    std::vector<std::uint64_t> at(ob.begin(), ob.end() - 1);
    for (StateId s = 0; s < n0; ++s) {
      lts.for_each_out(s, [&](ActionId a, StateId t) {
        if (a == kTau && g.of[s] == g.of[t]) return;
        g.out[at[g.of[s]]++] = Arc{a, g.of[t]};
      });
    }
  }
  // Sort each state's arcs and drop the duplicates collapsing made, in place.
  g.out_tau.assign(g.n, 0);
  std::uint64_t w = 0;
  for (StateId c = 0; c < g.n; ++c) {
    const std::uint64_t lo = ob[c], hi = ob[c + 1];
    std::sort(g.out.begin() + static_cast<std::ptrdiff_t>(lo), g.out.begin() + static_cast<std::ptrdiff_t>(hi),
              [](const Arc& x, const Arc& y) {
                return x.action != y.action ? x.action < y.action : x.state < y.state;
              });
    ob[c] = w;
    for (std::uint64_t i = lo; i < hi; ++i) {
      if (w > ob[c] && g.out[w - 1] == g.out[i]) continue;
      g.out[w++] = g.out[i];
      if (g.out[i].action == kTau) ++g.out_tau[c];
    }
  }
  ob[g.n] = w;
  g.out.resize(w);
  if (w >= kNone) throw std::length_error("branching bisimulation: too many transitions");
  // Incoming arcs: the tau ones first.
  auto& ib = g.in_begin;
  ib.assign(std::size_t{g.n} + 1, 0);
  g.in_tau.assign(g.n, 0);
  for (const Arc& arc : g.out) {
    ++ib[arc.state + 1];
    if (arc.action == kTau) ++g.in_tau[arc.state];
  }
  for (StateId c = 0; c < g.n; ++c) ib[c + 1] += ib[c];
  g.in.resize(w);
  std::vector<std::uint64_t> at(ib.begin(), ib.end() - 1);
  for (int pass = 0; pass < 2; ++pass) {
    for (StateId c = 0; c < g.n; ++c) {
      for (std::uint64_t e = ob[c]; e < ob[c + 1]; ++e) {
        const Arc& arc = g.out[e];
        if ((arc.action == kTau) == (pass == 0)) g.in[at[arc.state]++] = Arc{arc.action, c};
      }
    }
  }
  return g;
}

// How many a-steps lead from a state into a constellation, kept only for
// the (state, action) pairs with many steps (BranchingTuning::many_steps),
// where looking through them for one into the constellation would cost too
// much (a collapsed tau-SCC can have a step to nearly every state): an
// open-addressing table of (state, action, constellation) -> count, with
// backward-shift deletion of an entry whose count drops to 0.
class StepCounts {
 public:
  void reserve(std::size_t entries) {
    std::size_t capacity = 16;
    while (capacity < 2 * entries) capacity <<= 1;
    slots_.assign(capacity, Slot{});
    used_ = 0;
  }

  std::uint32_t get(std::uint32_t s, ActionId a, std::uint32_t c) const {
    if (slots_.empty()) return 0;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = home(s, a, c) & mask;; i = (i + 1) & mask) {
      const Slot& slot = slots_[i];
      if (slot.count == 0) return 0;
      if (slot.state == s && slot.action == a && slot.con == c) return slot.count;
    }
  }

  void add(std::uint32_t s, ActionId a, std::uint32_t c, std::uint32_t n) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    Slot& slot = find(s, a, c);
    if (slot.count == 0) {
      slot = Slot{s, a, c, 0};
      ++used_;
    }
    slot.count += n;
  }

  void remove_one(std::uint32_t s, ActionId a, std::uint32_t c) {
    Slot& slot = find(s, a, c);
    if (slot.count == 0) throw std::logic_error("branching bisimulation: step count out of step (internal error)");
    if (--slot.count == 0) erase(static_cast<std::size_t>(&slot - slots_.data()));
  }

 private:
  struct Slot {
    std::uint32_t state = 0;
    ActionId action = 0;
    std::uint32_t con = 0;
    std::uint32_t count = 0;  // 0: empty
  };

  static std::size_t home(std::uint32_t s, ActionId a, std::uint32_t c) {
    std::uint64_t k = (std::uint64_t{s} << 32 | a) * 0x9e3779b97f4a7c15ull ^ (std::uint64_t{c} * 0xc2b2ae3d27d4eb4full);
    k ^= k >> 31;
    return static_cast<std::size_t>(k);
  }

  Slot& find(std::uint32_t s, ActionId a, std::uint32_t c) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = home(s, a, c) & mask;; i = (i + 1) & mask) {
      Slot& slot = slots_[i];
      if (slot.count == 0 || (slot.state == s && slot.action == a && slot.con == c)) return slot;
    }
  }

  // Backward-shift deletion keeps every probe sequence without holes.
  void erase(std::size_t i) {
    const std::size_t mask = slots_.size() - 1;
    slots_[i].count = 0;
    --used_;
    for (std::size_t j = (i + 1) & mask; slots_[j].count != 0; j = (j + 1) & mask) {
      const std::size_t k = home(slots_[j].state, slots_[j].action, slots_[j].con) & mask;
      const bool stays = i <= j ? (i < k && k <= j) : (i < k || k <= j);
      if (stays) continue;
      slots_[i] = slots_[j];
      slots_[j].count = 0;
      i = j;
    }
  }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    reserve(std::max<std::size_t>(used_ * 2, 8));
    for (const Slot& slot : old) {
      if (slot.count != 0) add(slot.state, slot.action, slot.con, slot.count);
    }
  }

  std::vector<Slot> slots_;
  std::size_t used_ = 0;
};

// The steps of a block's states that are not bottom states, by (block,
// action, constellation): how many, and a list of them through per-step
// links, so that the few there may be can be found without looking at the
// block (split_lacking). An open-addressing table with backward-shift
// deletion; an entry without steps is removed. Steps are numbered as in
// TauAcyclic::out.
class BlockSteps {
 public:
  void init(std::size_t steps) {
    next_.assign(steps, kNone);
    prev_.assign(steps, kNone);
    slots_.assign(16, Slot{});
    used_ = 0;
  }

  std::uint32_t count(std::uint32_t b, ActionId a, std::uint32_t c) const {
    const Slot* slot = lookup(b, a, c);
    return slot == nullptr ? 0 : slot->count;
  }
  std::uint32_t first(std::uint32_t b, ActionId a, std::uint32_t c) const {
    const Slot* slot = lookup(b, a, c);
    return slot == nullptr ? kNone : slot->head;
  }
  std::uint32_t next(std::uint32_t e) const { return next_[e]; }

  void link(std::uint32_t b, ActionId a, std::uint32_t c, std::uint32_t e) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    Slot& slot = find(b, a, c);
    if (slot.count == 0) {
      slot = Slot{b, a, c, 0, kNone};
      ++used_;
    }
    next_[e] = slot.head;
    prev_[e] = kNone;
    if (slot.head != kNone) prev_[slot.head] = e;
    slot.head = e;
    ++slot.count;
  }

  void unlink(std::uint32_t b, ActionId a, std::uint32_t c, std::uint32_t e) {
    Slot& slot = find(b, a, c);
    if (slot.count == 0) {
      throw std::logic_error("branching bisimulation: block step lists out of step (internal error)");
    }
    if (prev_[e] == kNone) {
      slot.head = next_[e];
    } else {
      next_[prev_[e]] = next_[e];
    }
    if (next_[e] != kNone) prev_[next_[e]] = prev_[e];
    next_[e] = prev_[e] = kNone;
    if (--slot.count == 0) erase(static_cast<std::size_t>(&slot - slots_.data()));
  }

 private:
  struct Slot {
    std::uint32_t block = 0;
    ActionId action = 0;
    std::uint32_t con = 0;
    std::uint32_t count = 0;  // 0: empty
    std::uint32_t head = kNone;
  };

  static std::size_t home(std::uint32_t b, ActionId a, std::uint32_t c) {
    std::uint64_t k = (std::uint64_t{b} << 32 | a) * 0x9e3779b97f4a7c15ull ^ (std::uint64_t{c} * 0xc2b2ae3d27d4eb4full);
    k ^= k >> 31;
    return static_cast<std::size_t>(k);
  }

  const Slot* lookup(std::uint32_t b, ActionId a, std::uint32_t c) const {
    if (slots_.empty()) return nullptr;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = home(b, a, c) & mask;; i = (i + 1) & mask) {
      const Slot& slot = slots_[i];
      if (slot.count == 0) return nullptr;
      if (slot.block == b && slot.action == a && slot.con == c) return &slot;
    }
  }

  Slot& find(std::uint32_t b, ActionId a, std::uint32_t c) {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = home(b, a, c) & mask;; i = (i + 1) & mask) {
      Slot& slot = slots_[i];
      if (slot.count == 0 || (slot.block == b && slot.action == a && slot.con == c)) return slot;
    }
  }

  void erase(std::size_t i) {
    const std::size_t mask = slots_.size() - 1;
    slots_[i].count = 0;
    --used_;
    for (std::size_t j = (i + 1) & mask; slots_[j].count != 0; j = (j + 1) & mask) {
      const std::size_t k = home(slots_[j].block, slots_[j].action, slots_[j].con) & mask;
      const bool stays = i <= j ? (i < k && k <= j) : (i < k || k <= j);
      if (stays) continue;
      slots_[i] = slots_[j];
      slots_[j].count = 0;
      i = j;
    }
  }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(old.size() * 2, Slot{});
    const std::size_t mask = slots_.size() - 1;
    for (const Slot& slot : old) {
      if (slot.count == 0) continue;
      std::size_t i = home(slot.block, slot.action, slot.con) & mask;
      while (slots_[i].count != 0) i = (i + 1) & mask;
      slots_[i] = slot;
    }
  }

  std::vector<Slot> slots_;
  std::size_t used_ = 0;
  std::vector<std::uint32_t> next_, prev_;  // per step
};

class Refiner {
 public:
  // A block at some point of the refinement; if it was split, `pos` and
  // `neg` are its halves: the states that reach, by inert steps, a step
  // labelled `action` into constellation `con` as it was at time `time`, and
  // the others.
  struct Node {
    std::uint32_t parent = kNone;
    std::uint32_t pos = kNone, neg = kNone;
    ActionId action = kTau;
    std::uint32_t con = kNone;
    std::uint32_t time = 0;
  };
  // From `time` on, `state` is in constellation `con` (every state starts in 0).
  struct ConChange {
    StateId state;
    std::uint32_t time, con;
  };

  Refiner(const TauAcyclic& g, bool record, const BranchingTuning& tuning)
      : g_(g), record_(record), big_block_(tuning.big_block), many_steps_(tuning.many_steps) {}

  void run() {
    const StateId n = g_.n;
    if (n == 0) return;
    st_.assign(n, StateInfo{});
    perm_.resize(n);
    where_.resize(n);
    rest_.assign(n, 0);
    mark_.assign(n, 0);
    bmark_.assign(n, 0);
    bcount_.assign(n, 0);
    bbottom_.assign(n, 0);
    boffset_.assign(n, 0);
    action_count_.assign(g_.actions, 0);
    std::uint32_t bottoms = 0;
    for (StateId s = 0; s < n; ++s) {
      perm_[s] = where_[s] = s;
      st_[s].inert = g_.out_tau[s];
      if (st_[s].inert == 0) ++bottoms;
      for (std::uint64_t e = g_.out_begin[s], end = g_.out_begin[s + 1]; e < end;) {
        std::uint64_t run = e + 1;
        while (run < end && g_.out[run].action == g_.out[e].action) ++run;
        if (run - e > many_steps_) {
          st_[s].heavy = 1;
          counts_.add(s, g_.out[e].action, 0, static_cast<std::uint32_t>(run - e));
        }
        e = run;
      }
    }
    if (n > big_block_ && bottoms < n) {
      block_steps_.init(g_.out.size());
      mark2_.assign(n, 0);
      for (StateId s = 0; s < n; ++s) {
        if (st_[s].inert == 0) continue;
        for (std::uint64_t e = g_.out_begin[s]; e < g_.out_begin[s + 1]; ++e) {
          block_steps_.link(0, g_.out[e].action, 0, static_cast<std::uint32_t>(e));
        }
      }
    }
    const std::uint64_t weight = std::uint64_t{n} + g_.in.size();
    // At most n of each; reserving spares the copies of growing (pages never
    // touched cost nothing).
    blocks_.reserve(n);
    cons_.reserve(n);
    blocks_.push_back(Block{0, n, weight, bottoms, 0, kNone, kNone});
    cons_.push_back(Constellation{0, 1, weight, false});
    if (record_) {
      nodes_.emplace_back();
      node_of_block_.push_back(0);
    }
    next_unverified_.assign(n, kNone);
    stabilise_fully(0);
    stabilise_pending();
    while (!con_worklist_.empty()) {
      const std::uint32_t c = con_worklist_.back();
      con_worklist_.pop_back();
      cons_[c].in_worklist = false;
      if (cons_[c].blocks >= 2) refine(c);
    }
  }

  std::uint32_t block_of(StateId s) const { return st_[s].blk; }
  std::uint32_t block_count() const noexcept { return static_cast<std::uint32_t>(blocks_.size()); }
  const std::vector<Node>& nodes() const noexcept { return nodes_; }
  const std::vector<std::uint32_t>& node_of_block() const noexcept { return node_of_block_; }
  const std::vector<ConChange>& con_changes() const noexcept { return con_log_; }

 private:
  struct Block {
    std::uint32_t begin, end;  // its states are perm_[begin, end)
    std::uint64_t weight;      // its states and the transitions into them
    std::uint32_t bottoms;
    std::uint32_t con;         // its constellation
    std::uint32_t prev, next;  // in its constellation's list of blocks
    // The bottom states not known to have a step for every (action,
    // constellation) some state of the block reaches by inert steps (a list
    // through next_unverified_); the block is stable but for them.
    std::uint32_t unverified = kNone, unverified_count = 0;
    std::uint32_t reference = kNone;  // a bottom state known to have them all, if still there
    bool queued = false;              // in checks_
  };
  struct Constellation {
    std::uint32_t first;   // block
    std::uint32_t blocks;  // how many
    std::uint64_t weight;  // of its blocks
    bool in_worklist;
  };
  // One (action, constellation) that some state of a block being stabilised
  // has a step into.
  struct Entry {
    std::uint64_t key;
    std::uint32_t last;     // the last source counted
    std::uint32_t sources;  // distinct sources
    std::uint32_t bottoms;  // distinct bottom sources
    std::uint32_t offset;   // of its sources in members_
  };

  std::uint32_t size(std::uint32_t b) const { return blocks_[b].end - blocks_[b].begin; }
  std::uint32_t con_of(StateId s) const { return st_[s].con; }
  // Whether block b keeps counts of the steps of its states that are not
  // bottom states. When every bottom state of a block lacks a step into a
  // constellation, finding out whether some other state has one by going
  // through the states that reach the bottom states by inert steps
  // (split_lacking) could cost the whole block each time; the counts tell at
  // once, for the blocks where that would matter.
  bool counted(std::uint32_t b) const { return size(b) > big_block_ && blocks_[b].bottoms < size(b); }

  std::uint32_t next_stamp() {
    if (++stamp_ == 0) {
      std::fill(mark_.begin(), mark_.end(), 0);
      std::fill(bmark_.begin(), bmark_.end(), 0);
      stamp_ = 1;
    }
    return stamp_;
  }

  std::uint32_t next_stamp2() {
    if (++stamp2_ == 0) {
      std::fill(mark2_.begin(), mark2_.end(), 0);
      stamp2_ = 1;
    }
    return stamp2_;
  }

  // The number of step s -a-> t in TauAcyclic::out.
  std::uint32_t step_index(StateId s, ActionId a, StateId t) const {
    const Arc* first = g_.out.data() + g_.out_begin[s];
    const Arc* last = g_.out.data() + g_.out_begin[s + 1];
    const Arc* at = std::lower_bound(first, last, Arc{a, t}, [](const Arc& x, const Arc& y) {
      return x.action != y.action ? x.action < y.action : x.state < y.state;
    });
    return static_cast<std::uint32_t>(at - g_.out.data());
  }
  // The state a step (numbered as in TauAcyclic::out) leaves.
  StateId source_of(std::uint32_t e) const {
    const auto at = std::upper_bound(g_.out_begin.begin(), g_.out_begin.end(), std::uint64_t{e});
    return static_cast<StateId>(at - g_.out_begin.begin() - 1);
  }

  void need_check(std::uint32_t b) {
    if (blocks_[b].queued) return;
    blocks_[b].queued = true;
    checks_.push_back(b);
  }

  void count_block_in(std::uint32_t c) {
    if (cons_[c].blocks >= 2 && !cons_[c].in_worklist) {
      cons_[c].in_worklist = true;
      con_worklist_.push_back(c);
    }
  }

  // s's a-steps.
  std::pair<const Arc*, const Arc*> steps(StateId s, ActionId a) const {
    const Arc* first = g_.out.data() + g_.out_begin[s];
    const Arc* last = g_.out.data() + g_.out_begin[s + 1];
    if (last - first > 16) {
      first = std::lower_bound(first, last, a, [](const Arc& arc, ActionId x) { return arc.action < x; });
      last = std::upper_bound(first, last, a, [](ActionId x, const Arc& arc) { return x < arc.action; });
      return {first, last};
    }
    while (first != last && first->action < a) ++first;
    const Arc* end = first;
    while (end != last && end->action == a) ++end;
    return {first, end};
  }
  bool many_steps(StateId s, ActionId a) const {
    if (!st_[s].heavy) return false;
    const auto [first, last] = steps(s, a);
    return static_cast<std::uint64_t>(last - first) > many_steps_;
  }

  // Whether s has an a-step into constellation c.
  bool has_step(StateId s, ActionId a, std::uint32_t c) const {
    const auto [first, last] = steps(s, a);
    if (static_cast<std::uint64_t>(last - first) > many_steps_) return counts_.get(s, a, c) > 0;
    for (const Arc* arc = first; arc != last; ++arc) {
      if (con_of(arc->state) == c) return true;
    }
    return false;
  }

  // Takes a block b, the lighter of the first two of constellation c, out
  // of c into a constellation k of its own, and makes every block stable
  // again under both: under (a, k) by splitting off the states that reach
  // an a-step into b, under (a, c) by splitting off the states that no
  // longer reach an a-step into c once b is out of it.
  void refine(std::uint32_t c) {
    const std::uint32_t first = cons_[c].first, second = blocks_[first].next;
    // The lighter of the two: the refinement costs what it weighs, and each
    // state and transition is in the lighter part O(log m) times.
    const std::uint32_t b = blocks_[first].weight <= blocks_[second].weight ? first : second;
    const auto k = static_cast<std::uint32_t>(cons_.size());
    cons_.push_back(Constellation{b, 1, blocks_[b].weight, false});
    Block& block = blocks_[b];
    if (block.prev != kNone) blocks_[block.prev].next = block.next;
    if (block.next != kNone) blocks_[block.next].prev = block.prev;
    if (cons_[c].first == b) cons_[c].first = block.next;
    block.prev = block.next = kNone;
    block.con = k;
    for (std::uint32_t i = block.begin; i < block.end; ++i) st_[perm_[i]].con = k;
    --cons_[c].blocks;
    cons_[c].weight -= blocks_[b].weight;
    count_block_in(c);
    moved_.assign(perm_.begin() + blocks_[b].begin, perm_.begin() + blocks_[b].end);
    ++time_;
    if (record_) {
      for (StateId s : moved_) con_log_.push_back(ConChange{s, time_, k});
    }
    for (StateId t : moved_) {
      for (std::uint64_t e = g_.in_begin[t]; e < g_.in_begin[t + 1]; ++e) {
        const Arc& arc = g_.in[e];
        if (many_steps(arc.state, arc.action)) {
          counts_.remove_one(arc.state, arc.action, c);
          counts_.add(arc.state, arc.action, k, 1);
        }
        if (const std::uint32_t x = st_[arc.state].blk; st_[arc.state].inert != 0 && counted(x)) {
          const std::uint32_t step = step_index(arc.state, arc.action, t);
          block_steps_.unlink(x, arc.action, c, step);
          block_steps_.link(x, arc.action, k, step);
        }
      }
    }
    // b's tau-steps into c were inside one constellation and are not any more.
    tau_sources_.clear();
    for (StateId s : moved_) {
      for (std::uint64_t e = g_.out_begin[s], end = e + g_.out_tau[s]; e < end; ++e) {
        if (con_of(g_.out[e].state) == c) {
          tau_sources_.push_back(s);
          break;
        }
      }
    }
    if (!tau_sources_.empty()) split_by(tau_sources_.data(), tau_sources_.data() + tau_sources_.size(), kTau, c);
    // The sources of the steps into b grouped by action (a counting sort
    // over the actions that occur), tau steps inside constellation k left out.
    touched_actions_.clear();
    for (StateId t : moved_) {
      for (std::uint64_t e = g_.in_begin[t]; e < g_.in_begin[t + 1]; ++e) {
        const Arc& arc = g_.in[e];
        if (arc.action == kTau && con_of(arc.state) == k) continue;
        if (action_count_[arc.action]++ == 0) touched_actions_.push_back(arc.action);
      }
    }
    if (!touched_actions_.empty()) {
      std::sort(touched_actions_.begin(), touched_actions_.end());
      std::uint64_t total = 0;
      for (ActionId a : touched_actions_) total += std::exchange(action_count_[a], total);
      sources_.resize(total);
      for (StateId t : moved_) {
        for (std::uint64_t e = g_.in_begin[t]; e < g_.in_begin[t + 1]; ++e) {
          const Arc& arc = g_.in[e];
          if (arc.action == kTau && con_of(arc.state) == k) continue;
          sources_[action_count_[arc.action]++] = arc.state;
        }
      }
      std::uint64_t lo = 0;
      for (ActionId a : touched_actions_) {
        const std::uint64_t hi = std::exchange(action_count_[a], 0);
        split_by_both(sources_.data() + lo, sources_.data() + hi, a, k, c);
        lo = hi;
      }
    }
    stabilise_pending();
  }

  // Marks the distinct states among [first, last) and groups them by block
  // in grouped_ (the blocks in touched_blocks_, each one's states ending at
  // boffset_); only the blocks that `keep` accepts (given the block and the
  // number of its bottom states marked) are kept.
  template <class Keep>
  void group(const StateId* first, const StateId* last, Keep&& keep) {
    const std::uint32_t stamp = next_stamp();
    touched_blocks_.clear();
    unique_.clear();
    for (const StateId* p = first; p != last; ++p) {
      const StateId s = *p;
      if (mark_[s] == stamp) continue;
      mark_[s] = stamp;
      unique_.push_back(s);
      const std::uint32_t x = st_[s].blk;
      if (bmark_[x] != stamp) {
        bmark_[x] = stamp;
        bcount_[x] = bbottom_[x] = 0;
        touched_blocks_.push_back(x);
      }
      ++bcount_[x];
      if (st_[s].inert == 0) ++bbottom_[x];
    }
    std::uint32_t total = 0;
    std::size_t kept = 0;
    for (std::uint32_t x : touched_blocks_) {
      if (keep(x, bbottom_[x])) {
        boffset_[x] = total;
        total += bcount_[x];
        touched_blocks_[kept++] = x;
      } else {
        boffset_[x] = kNone;
      }
    }
    touched_blocks_.resize(kept);
    grouped_.resize(total);
    for (StateId s : unique_) {
      const std::uint32_t x = st_[s].blk;
      if (boffset_[x] != kNone) grouped_[boffset_[x]++] = s;
    }
  }

  // Splits every block with a state among [first, last) (the sources of
  // a-steps into constellation c) whose bottom states are not all among them.
  void split_by(const StateId* first, const StateId* last, ActionId a, std::uint32_t c) {
    group(first, last, [&](std::uint32_t x, std::uint32_t bottoms) { return bottoms < blocks_[x].bottoms; });
    blocks_to_split_.assign(touched_blocks_.begin(), touched_blocks_.end());
    for (std::uint32_t x : blocks_to_split_) {
      const std::uint32_t hi = boffset_[x];
      split_reaching(x, grouped_.data() + (hi - bcount_[x]), grouped_.data() + hi, a, c);
    }
  }

  // [first, last) are the sources of the a-steps into the new constellation
  // k, taken out of c. Every block with such a source is split under (a, k);
  // then the part with the sources under (a, c): it was stable under
  // (a, k + c) but for its unverified bottom states, so each other bottom
  // state has an a-step into k or c, and those without one into c are among
  // the sources.
  void split_by_both(const StateId* first, const StateId* last, ActionId a, std::uint32_t k, std::uint32_t c) {
    group(first, last, [](std::uint32_t, std::uint32_t) { return true; });
    blocks_to_split_.assign(touched_blocks_.begin(), touched_blocks_.end());
    const StateId* srcs = grouped_.data();  // nothing below groups again
    for (std::uint32_t x : blocks_to_split_) {
      std::uint32_t z = x;
      const std::uint32_t hi = boffset_[x], lo = hi - bcount_[x];
      if (bbottom_[x] < blocks_[z].bottoms) z = split_reaching(z, srcs + lo, srcs + hi, a, k);
      if (a == kTau && blocks_[z].con == c) continue;
      const std::uint32_t stamp = next_stamp();
      lacking_.clear();
      for (std::uint32_t j = lo; j < hi; ++j) {
        const StateId s = srcs[j];
        mark_[s] = stamp;
        if (st_[s].inert == 0 && !has_step(s, a, c)) lacking_.push_back(s);
      }
      for (StateId u = blocks_[z].unverified; u != kNone; u = next_unverified_[u]) {
        if (mark_[u] != stamp && st_[u].inert == 0 && !has_step(u, a, c)) lacking_.push_back(u);
      }
      if (lacking_.empty()) continue;
      // With every bottom state lacking the step, only another state can have it.
      if (lacking_.size() == blocks_[z].bottoms && counted(z) && block_steps_.count(z, a, c) == 0) continue;
      // The states known to have the step: the other bottom states, and
      // the counted block's other states that have it.
      if (counted(z)) {
        const std::uint32_t stamp2 = next_stamp2();
        for (StateId s : lacking_) mark2_[s] = stamp2;
        having_.clear();
        for (std::uint32_t j = lo; j < hi; ++j) {
          const StateId s = srcs[j];
          if (st_[s].inert == 0 && mark2_[s] != stamp2) {
            mark2_[s] = stamp2;
            having_.push_back(s);
          }
        }
        for (StateId u = blocks_[z].unverified; u != kNone; u = next_unverified_[u]) {
          if (st_[u].inert == 0 && mark2_[u] != stamp2) {
            mark2_[u] = stamp2;
            having_.push_back(u);
          }
        }
        split_lacking(z, a, c, true);
      } else {
        split_lacking(z, a, c, false);
      }
    }
  }

  // Splits block x into the states that reach one of [first, last) by inert
  // steps and the others; returns the block of the former.
  std::uint32_t split_reaching(std::uint32_t x, const StateId* first, const StateId* last, ActionId a,
                               std::uint32_t c) {
    const std::uint32_t stamp = next_stamp();
    part_.assign(first, last);
    for (StateId s : part_) mark_[s] = stamp;
    for (std::size_t i = 0; i < part_.size(); ++i) {
      const StateId s = part_[i];
      for (std::uint64_t e = g_.in_begin[s], end = e + g_.in_tau[s]; e < end; ++e) {
        const StateId p = g_.in[e].state;
        if (st_[p].blk == x && mark_[p] != stamp) {
          mark_[p] = stamp;
          part_.push_back(p);
        }
      }
    }
    return move_part(x, true, a, c);
  }

  // The bottom states of block z without an a-step into c are lacking_:
  // splits z into the states that cannot reach such a step by inert steps
  // (those whose inert steps all lead to such states) and those that can,
  // unless that is all of z. With `both` (z is counted), the bottom states
  // with such a step are having_ (marked with the current stamp2), and the
  // second part is computed at the same pace, backwards from them and from
  // the other states with such a step (z's step list): whichever is complete
  // first is the split, so that the cost is that of the smaller part.
  // Returns whether it split.
  bool split_lacking(std::uint32_t z, ActionId a, std::uint32_t c, bool both) {
    const std::uint32_t stamp = next_stamp();
    part_.assign(lacking_.begin(), lacking_.end());
    const std::uint32_t stamp2 = stamp2_;
    std::uint32_t listed = both ? block_steps_.first(z, a, c) : kNone;
    // Both searches advance one incoming tau step (or one state) at a time.
    std::size_t i = 0, j = 0;
    std::uint64_t e = 0, e_end = 0, f = 0, f_end = 0;
    for (;;) {
      if (e < e_end) {
        const StateId p = g_.in[e++].state;
        if (st_[p].blk == z) {
          if (mark_[p] != stamp) {
            mark_[p] = stamp;
            rest_[p] = st_[p].inert;
          }
          if (--rest_[p] == 0 && !has_step(p, a, c)) part_.push_back(p);
        }
      } else if (i < part_.size()) {
        const StateId s = part_[i++];
        e = g_.in_begin[s];
        e_end = e + g_.in_tau[s];
      } else {
        break;
      }
      if (!both) continue;
      if (f < f_end) {
        const StateId p = g_.in[f++].state;
        if (st_[p].blk == z && mark2_[p] != stamp2) {
          mark2_[p] = stamp2;
          having_.push_back(p);
        }
      } else if (j < having_.size()) {
        const StateId r = having_[j++];
        f = g_.in_begin[r];
        f_end = f + g_.in_tau[r];
      } else if (listed != kNone) {
        const StateId r = source_of(listed);
        listed = block_steps_.next(listed);
        if (mark2_[r] != stamp2) {
          mark2_[r] = stamp2;
          having_.push_back(r);
        }
      } else {
        // Every state that reaches the step is found first.
        if (having_.size() == size(z)) return false;
        part_.swap(having_);
        move_part(z, true, a, c);
        return true;
      }
    }
    if (part_.size() == size(z)) return false;
    move_part(z, false, a, c);
    return true;
  }

  // Splits block x into the states part_, which reach the splitter (a, c) or
  // not as `reaching` says, and the others: the smaller of the two moves to
  // a new block (what is done per state moved, such as the step counts,
  // then adds up to O(log n) per state). Updates the inert steps, bottom
  // states and constellation, and returns the block of the reaching states.
  std::uint32_t move_part(std::uint32_t x, bool reaching, ActionId a, std::uint32_t c) {
    if (2 * part_.size() > size(x)) {
      const std::uint32_t stamp = next_stamp();
      for (StateId s : part_) mark_[s] = stamp;
      other_.clear();
      for (std::uint32_t i = blocks_[x].begin; i < blocks_[x].end; ++i) {
        if (mark_[perm_[i]] != stamp) other_.push_back(perm_[i]);
      }
      part_.swap(other_);
      reaching = !reaching;
    }
    const auto count = static_cast<std::uint32_t>(part_.size());
    const auto p = static_cast<std::uint32_t>(blocks_.size());
    const bool was_counted = counted(x);
    const std::uint32_t begin = blocks_[x].end - count;
    blocks_[x].end = begin;
    std::uint32_t dst = begin;
    std::uint32_t moved_bottoms = 0;
    std::uint64_t weight = count;
    was_inner_.clear();
    new_bottoms_.clear();
    part_new_bottoms_.clear();
    std::uint32_t reference = kNone;
    for (StateId s : part_) {
      if (reference == kNone && st_[s].inert == 0 && st_[s].unverified == 0) reference = s;
      was_inner_.push_back(st_[s].inert != 0);
      weight += g_.in_begin[s + 1] - g_.in_begin[s];
      const std::uint32_t at = where_[s];
      const StateId other = perm_[dst];
      perm_[at] = other;
      where_[other] = at;
      perm_[dst] = s;
      where_[s] = dst++;
      st_[s].blk = p;
      if (st_[s].inert == 0) ++moved_bottoms;
    }
    std::uint32_t new_in_part = 0, new_in_x = 0;
    for (StateId s : part_) {
      if (st_[s].inert != 0) {
        for (std::uint64_t e = g_.out_begin[s], end = e + g_.out_tau[s]; e < end; ++e) {
          if (st_[g_.out[e].state].blk == x) --st_[s].inert;
        }
        if (st_[s].inert == 0) {
          ++new_in_part;
          part_new_bottoms_.push_back(s);
        }
      }
      for (std::uint64_t e = g_.in_begin[s], end = e + g_.in_tau[s]; e < end; ++e) {
        const StateId q = g_.in[e].state;
        if (st_[q].blk == x && --st_[q].inert == 0) {
          ++new_in_x;
          new_bottoms_.push_back(q);
        }
      }
    }
    const std::uint32_t con = blocks_[x].con;
    const std::uint32_t after = blocks_[x].next;
    blocks_.push_back(Block{begin, begin + count, weight, moved_bottoms + new_in_part, con, x, after});
    blocks_[x].weight -= weight;
    blocks_[x].next = p;
    if (after != kNone) blocks_[after].prev = p;
    blocks_[x].bottoms = blocks_[x].bottoms - moved_bottoms + new_in_x;
    if (was_counted) {
      // The counts of x were of its states that were not bottom states: the
      // part's leave, the new bottom states' too, and a block that is no
      // longer counted keeps none.
      const bool keep_p = counted(p), keep_x = counted(x);
      for (std::size_t i = 0; i < part_.size(); ++i) {
        if (!was_inner_[i]) continue;
        const StateId s = part_[i];
        const bool add = keep_p && st_[s].inert != 0;
        for (std::uint64_t e = g_.out_begin[s]; e < g_.out_begin[s + 1]; ++e) {
          const Arc& arc = g_.out[e];
          const auto step = static_cast<std::uint32_t>(e);
          block_steps_.unlink(x, arc.action, st_[arc.state].con, step);
          if (add) block_steps_.link(p, arc.action, st_[arc.state].con, step);
        }
      }
      const auto uncount = [&](StateId s) {
        for (std::uint64_t e = g_.out_begin[s]; e < g_.out_begin[s + 1]; ++e) {
          block_steps_.unlink(x, g_.out[e].action, st_[g_.out[e].state].con, static_cast<std::uint32_t>(e));
        }
      };
      if (keep_x) {
        for (StateId q : new_bottoms_) uncount(q);
      } else {
        for (StateId q : new_bottoms_) uncount(q);
        for (std::uint32_t i = blocks_[x].begin; i < blocks_[x].end; ++i) {
          if (st_[perm_[i]].inert != 0) uncount(perm_[i]);
        }
      }
    }
    ++cons_[con].blocks;
    count_block_in(con);
    // The unverified bottom states: x's old ones where they went, and the new ones.
    std::uint32_t list = std::exchange(blocks_[x].unverified, kNone);
    blocks_[x].unverified_count = 0;
    while (list != kNone) {
      const StateId u = list;
      list = next_unverified_[u];
      push_unverified(st_[u].blk, u);
    }
    for (StateId u : part_new_bottoms_) push_unverified(p, u);
    for (StateId u : new_bottoms_) push_unverified(x, u);
    const std::uint32_t old_reference = blocks_[x].reference;
    if (old_reference != kNone && st_[old_reference].blk == p) {
      blocks_[x].reference = kNone;
      if (reference == kNone) reference = old_reference;
    }
    blocks_[p].reference = reference;
    if (blocks_[p].unverified_count > 0) need_check(p);
    if (blocks_[x].unverified_count > 0) need_check(x);
    ++time_;
    if (record_) {
      const std::uint32_t nx = node_of_block_[x];
      const auto np = static_cast<std::uint32_t>(nodes_.size());
      nodes_.push_back(Node{nx, kNone, kNone, kTau, kNone, 0});
      nodes_.push_back(Node{nx, kNone, kNone, kTau, kNone, 0});
      Node& node = nodes_[nx];
      node.pos = reaching ? np : np + 1;
      node.neg = reaching ? np + 1 : np;
      node.action = a;
      node.con = c;
      node.time = time_;
      node_of_block_.push_back(np);
      node_of_block_[x] = np + 1;
    }
    return reaching ? p : x;
  }

  void stabilise_pending() {
    while (!checks_.empty()) {
      const std::uint32_t y = checks_.back();
      checks_.pop_back();
      if (!blocks_[y].queued) continue;
      blocks_[y].queued = false;
      stabilise(y);
    }
  }

  static std::uint64_t mix(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    return k;
  }

  // The entry of key in entries_, added if new (the table doubles when half full).
  std::uint32_t entry_of(std::uint64_t key) {
    std::uint32_t* slot = &slot_of(key);
    if (*slot != kNone) return *slot;
    if (2 * (entries_.size() + 1) > slots_.size()) {
      slots_.assign(2 * slots_.size(), kNone);
      mask_ = slots_.size() - 1;
      for (std::uint32_t i = 0; i < entries_.size(); ++i) slot_of(entries_[i].key) = i;
      slot = &slot_of(key);
    }
    *slot = static_cast<std::uint32_t>(entries_.size());
    entries_.push_back(Entry{key, kNone, 0, 0, kNone});
    return *slot;
  }

  std::uint32_t& slot_of(std::uint64_t key) {
    for (std::uint64_t i = mix(key) & mask_;; i = (i + 1) & mask_) {
      std::uint32_t& slot = slots_[i];
      if (slot == kNone || entries_[slot].key == key) return slot;
    }
  }

  void push_unverified(std::uint32_t b, StateId u) {
    st_[u].unverified = 1;
    next_unverified_[u] = blocks_[b].unverified;
    blocks_[b].unverified = u;
    ++blocks_[b].unverified_count;
  }

  void clear_unverified(std::uint32_t b) {
    for (StateId u = blocks_[b].unverified; u != kNone; u = next_unverified_[u]) st_[u].unverified = 0;
    blocks_[b].unverified = kNone;
    blocks_[b].unverified_count = 0;
  }

  // A bottom state of block y not on its unverified list, or kNone.
  StateId reference(std::uint32_t y) {
    const StateId r = blocks_[y].reference;
    if (r != kNone && st_[r].blk == y && st_[r].inert == 0 && st_[r].unverified == 0) return r;
    blocks_[y].reference = kNone;
    for (std::uint32_t i = blocks_[y].begin; i < blocks_[y].end; ++i) {
      const StateId s = perm_[i];
      if (st_[s].inert == 0 && st_[s].unverified == 0) return blocks_[y].reference = s;
    }
    return kNone;
  }

  std::uint64_t step_key(const Arc& arc) const { return (std::uint64_t{arc.action} << 32) | con_of(arc.state); }

  // Makes block y stable again after it got unverified bottom states. With
  // a verified bottom state r, what the block's states reach by inert steps
  // then one step is exactly r's steps, so only the unverified states need
  // looking at: one that lacks a step of r's splits y (after which the
  // parts are checked again); without one, the whole block is checked.
  void stabilise(std::uint32_t y) {
    if (blocks_[y].unverified_count == 0) return;
    const StateId r = reference(y);
    if (r == kNone) {
      clear_unverified(y);
      stabilise_fully(y);
      return;
    }
    const std::uint32_t own = blocks_[y].con;
    keys_.clear();
    for (std::uint64_t e = g_.out_begin[r]; e < g_.out_begin[r + 1]; ++e) {
      const Arc& arc = g_.out[e];
      if (arc.action == kTau && con_of(arc.state) == own) continue;
      keys_.push_back(step_key(arc));
    }
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
    key_count_.assign(keys_.size(), 0);
    key_last_.assign(keys_.size(), kNone);
    for (StateId u = blocks_[y].unverified; u != kNone; u = next_unverified_[u]) {
      for (std::uint64_t e = g_.out_begin[u]; e < g_.out_begin[u + 1]; ++e) {
        const auto at = std::lower_bound(keys_.begin(), keys_.end(), step_key(g_.out[e]));
        if (at == keys_.end() || *at != step_key(g_.out[e])) continue;
        const auto i = static_cast<std::size_t>(at - keys_.begin());
        if (key_last_[i] == u) continue;
        key_last_[i] = u;
        ++key_count_[i];
      }
    }
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      if (key_count_[i] == blocks_[y].unverified_count) continue;
      const auto a = static_cast<ActionId>(keys_[i] >> 32);
      const auto c = static_cast<std::uint32_t>(keys_[i]);
      lacking_.clear();
      for (StateId u = blocks_[y].unverified; u != kNone; u = next_unverified_[u]) {
        if (!has_step(u, a, c)) lacking_.push_back(u);
      }
      // r has the step, so this splits y, whose parts come back to checks_.
      if (!split_lacking(y, a, c, false)) throw std::logic_error("branching bisimulation: no split (internal error)");
      return;
    }
    clear_unverified(y);
  }

  // Splits block y (and its parts) until each bottom state has a step for
  // every (action, constellation) that some state of it has a step for
  // (tau steps inside y's constellation aside).
  void stabilise_fully(std::uint32_t y) {
    const std::uint32_t begin = blocks_[y].begin, end = blocks_[y].end, bottoms = blocks_[y].bottoms;
    const std::uint32_t own = blocks_[y].con;
    slots_.assign(16, kNone);
    mask_ = 15;
    entries_.clear();
    for (int pass = 0; pass < 2; ++pass) {
      for (std::uint32_t i = begin; i < end; ++i) {
        const StateId s = perm_[i];
        const bool bottom = st_[s].inert == 0;
        for (std::uint64_t e = g_.out_begin[s]; e < g_.out_begin[s + 1]; ++e) {
          const Arc& arc = g_.out[e];
          const std::uint32_t c = con_of(arc.state);
          if (arc.action == kTau && c == own) continue;
          const std::uint64_t key = (std::uint64_t{arc.action} << 32) | c;
          Entry& entry = entries_[entry_of(key)];
          if (entry.last == s) continue;
          entry.last = s;
          if (pass == 0) {
            ++entry.sources;
            if (bottom) ++entry.bottoms;
          } else if (entry.offset != kNone) {
            members_[entry.offset++] = s;
          }
        }
      }
      if (pass == 1) break;
      deficient_.clear();
      for (std::uint32_t i = 0; i < entries_.size(); ++i) {
        if (entries_[i].bottoms < bottoms) deficient_.push_back(i);
      }
      if (deficient_.empty()) return;
      std::sort(deficient_.begin(), deficient_.end(),
                [&](std::uint32_t p, std::uint32_t q) { return entries_[p].key < entries_[q].key; });
      std::uint32_t total = 0;
      for (std::uint32_t i : deficient_) {
        Entry& entry = entries_[i];
        entry.offset = total;
        total += entry.sources;
        entry.last = kNone;
      }
      members_.resize(total);
    }
    for (std::uint32_t i : deficient_) {
      const Entry& entry = entries_[i];
      split_by(members_.data() + (entry.offset - entry.sources), members_.data() + entry.offset,
               static_cast<ActionId>(entry.key >> 32), static_cast<std::uint32_t>(entry.key));
    }
  }

  const TauAcyclic& g_;
  const bool record_;
  const std::uint32_t big_block_, many_steps_;
  // What the refinement reads of a state at every step, together.
  struct StateInfo {
    std::uint32_t blk = 0;    // its block
    std::uint32_t con = 0;    // its block's constellation
    std::uint32_t inert = 0;       // its inert tau steps
    std::uint16_t heavy = 0;       // whether it has more than many_steps_ steps of one action
    std::uint16_t unverified = 0;  // a bottom state on its block's list of unverified ones
  };
  std::vector<StateInfo> st_;
  std::vector<StateId> perm_;         // the states, block by block
  std::vector<std::uint32_t> where_;  // state -> its index in perm_
  StepCounts counts_;                 // of the heavy states' steps
  BlockSteps block_steps_;            // of the big blocks' states that are not bottom states
  std::vector<Block> blocks_;
  std::vector<Constellation> cons_;
  std::vector<std::uint32_t> con_worklist_;  // constellations of two blocks or more
  std::vector<std::uint32_t> checks_;        // blocks with unverified bottom states (queued)
  std::uint32_t time_ = 0;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> node_of_block_;
  std::vector<ConChange> con_log_;

  // Scratch space, kept between calls.
  std::uint32_t stamp_ = 0;
  std::vector<std::uint32_t> mark_, rest_, mark2_;                 // per state
  std::uint32_t stamp2_ = 0;
  std::vector<std::uint32_t> bmark_, bcount_, bbottom_, boffset_;  // per block
  std::vector<std::uint64_t> action_count_;                        // per action
  std::vector<ActionId> touched_actions_;
  std::vector<StateId> moved_, tau_sources_, sources_, unique_, grouped_, part_, other_, lacking_, having_, members_;
  std::vector<std::uint32_t> touched_blocks_, blocks_to_split_, deficient_;
  std::vector<StateId> new_bottoms_, part_new_bottoms_;  // of x and of the part in move_part
  std::vector<std::uint32_t> next_unverified_;            // per state
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> key_count_, key_last_;
  std::vector<std::uint8_t> was_inner_;  // per state of part_ in move_part: not a bottom state before
  std::vector<std::uint32_t> slots_;
  std::uint64_t mask_ = 0;
  std::vector<Entry> entries_;
};

Partition to_partition(const TauAcyclic& g, const Refiner& r) {
  Partition p;
  p.block.resize(g.of.size());
  std::vector<std::uint32_t> number(r.block_count(), kNone);
  for (std::size_t s = 0; s < g.of.size(); ++s) {
    std::uint32_t& b = number[r.block_of(g.of[s])];
    if (b == kNone) b = p.count++;
    p.block[s] = b;
  }
  return p;
}

}  // namespace

Partition branching_bisimulation(const Lts& lts) { return branching_bisimulation(lts, BranchingTuning{}); }

Partition branching_bisimulation(const Lts& lts, const BranchingTuning& tuning) {
  const TauAcyclic g = collapse(lts);
  Refiner r(g, false, tuning);
  r.run();
  return to_partition(g, r);
}

struct BranchingEvidence::Impl {
  Impl(const Lts& u, const BranchingTuning& tuning) : g(collapse(u)), refiner(g, true, tuning) {
    refiner.run();
    partition = to_partition(g, refiner);
    number_nodes();
    index_constellations();
    seen.assign(g.n, 0);
    block_seen.assign(refiner.block_count(), 0);
    small_enough = g.n + g.out.size() <= kSmallEnough;
  }

  // Numbers the refinement tree in depth-first order, so that "state c was
  // in the block of node x" is an interval test.
  void number_nodes() {
    const auto& nodes = refiner.nodes();
    enter.assign(nodes.size(), 0);
    leave.assign(nodes.size(), 0);
    depth.assign(nodes.size(), 0);
    if (nodes.empty()) return;
    std::uint32_t clock = 0;
    std::vector<std::pair<std::uint32_t, int>> stack{{0, 0}};
    while (!stack.empty()) {
      auto& [x, child] = stack.back();
      if (child == 0) enter[x] = clock++;
      const std::uint32_t next = child == 0 ? nodes[x].pos : child == 1 ? nodes[x].neg : kNone;
      ++child;
      if (child > 2 || nodes[x].pos == kNone) {
        leave[x] = clock;
        stack.pop_back();
      } else {
        depth[next] = depth[x] + 1;
        stack.emplace_back(next, 0);
      }
    }
  }

  // Where each state's constellation changes, by time (the refinement's log
  // sorted by state, each state's changes in order).
  void index_constellations() {
    const auto& log = refiner.con_changes();
    con_begin.assign(std::size_t{g.n} + 1, 0);
    for (const auto& change : log) ++con_begin[change.state + 1];
    for (StateId c = 0; c < g.n; ++c) con_begin[c + 1] += con_begin[c];
    con_changes.resize(log.size());
    std::vector<std::uint32_t> at(con_begin.begin(), con_begin.end() - 1);
    for (const auto& change : log) con_changes[at[change.state]++] = {change.time, change.con};
  }

  // The constellation of state c at time `time`.
  std::uint32_t con_at(StateId c, std::uint32_t time) const {
    std::uint32_t con = 0;
    for (std::uint32_t i = con_begin[c]; i < con_begin[c + 1] && con_changes[i].first <= time; ++i) {
      con = con_changes[i].second;
    }
    return con;
  }
  bool in_splitter(StateId c, const Refiner::Node& node) const { return con_at(c, node.time) == node.con; }

  std::uint32_t leaf(StateId c) const { return refiner.node_of_block()[refiner.block_of(c)]; }
  bool in_node(StateId c, std::uint32_t x) const {
    const std::uint32_t l = enter[leaf(c)];
    return enter[x] <= l && l < leave[x];
  }
  std::uint32_t separation(StateId x, StateId y) const {
    std::uint32_t p = leaf(x), q = leaf(y);
    const auto& nodes = refiner.nodes();
    while (depth[p] > depth[q]) p = nodes[p].parent;
    while (depth[q] > depth[p]) q = nodes[q].parent;
    while (p != q) {
      p = nodes[p].parent;
      q = nodes[q].parent;
    }
    return p;
  }

  std::uint32_t next_stamp() {
    if (++stamp == 0) {
      std::fill(seen.begin(), seen.end(), 0);
      stamp = 1;
    }
    return stamp;
  }

  // One state of each final block among `states`, in the order they come.
  std::vector<StateId> representatives(const std::vector<StateId>& states) {
    if (++block_stamp == 0) {
      std::fill(block_seen.begin(), block_seen.end(), 0);
      block_stamp = 1;
    }
    std::vector<StateId> out;
    for (StateId c : states) {
      std::uint32_t& seen_block = block_seen[refiner.block_of(c)];
      if (seen_block == block_stamp) continue;
      seen_block = block_stamp;
      out.push_back(c);
    }
    return out;
  }

  // A formula and, when kept, the states of the collapsed LTS where it holds
  // (a bit per state; empty when not kept).
  using Bits = std::vector<std::uint64_t>;
  struct Known {
    Formula formula;
    Bits sat;
  };

  static bool test(const Bits& bits, StateId s) { return (bits[s >> 6] >> (s & 63)) & 1; }
  static void set(Bits& bits, StateId s) { bits[s >> 6] |= std::uint64_t{1} << (s & 63); }
  Bits all_states() const {
    Bits bits((std::size_t{g.n} + 63) / 64, ~std::uint64_t{0});
    if (g.n % 64 != 0) bits.back() = (std::uint64_t{1} << (g.n % 64)) - 1;
    return bits;
  }
  // Whether one more set of states may be kept.
  bool keep_sets() {
    if (!small_enough) return false;
    const std::size_t words = (std::size_t{g.n} + 63) / 64;
    if (words_kept + words > kMaxWordsKept) return false;
    words_kept += words;
    return true;
  }

  // A formula true at x and false at y (states of the collapsed LTS in
  // different final blocks).
  const Known& distinguish(StateId x, StateId y) {
    const std::pair key{refiner.block_of(x), refiner.block_of(y)};
    if (auto it = memo.find(key); it != memo.end()) return it->second;
    if (nesting >= kMaxNesting) {
      throw std::length_error(
          fmt::format("branching distinguishing formula: would nest deeper than {} operators", kMaxNesting));
    }
    ++nesting;
    struct Leave {
      std::size_t& n;
      ~Leave() { --n; }
    } leave_level{nesting};
    const std::uint32_t split = separation(x, y);
    Known known;
    if (in_node(x, refiner.nodes()[split].neg)) {
      const Known& other = distinguish(y, x);
      known.formula = Formula::negate(other.formula);
      if (!other.sat.empty() && keep_sets()) {
        known.sat = all_states();
        for (std::size_t i = 0; i < known.sat.size(); ++i) known.sat[i] &= ~other.sat[i];
      }
    } else {
      known = until(x, y, split);
    }
    return memo.emplace(key, std::move(known)).first->second;
  }

  [[noreturn]] static void broken(const char* what) {
    throw std::logic_error(fmt::format("branching distinguishing formula: {} (internal error)", what));
  }

  // x in the half of node `split` that reaches its splitter, y in the other.
  Known until(StateId x, StateId y, std::uint32_t split) {
    const Refiner::Node& node = refiner.nodes()[split];
    const ActionId a = node.action;
    // The shortest inert path from x to a state with an a-step into the
    // splitter block.
    std::vector<StateId> queue{x}, parent;
    std::uint32_t stamp_x = next_stamp();
    seen[x] = stamp_x;
    parent.push_back(kNone);
    StateId target = kNone;
    std::size_t found = 0;
    for (std::size_t i = 0; i < queue.size() && target == kNone; ++i) {
      const StateId q = queue[i];
      for (std::uint64_t e = g.out_begin[q]; e < g.out_begin[q + 1]; ++e) {
        const Arc& arc = g.out[e];
        if (arc.action == a && in_splitter(arc.state, node)) {
          target = arc.state;
          found = i;
          break;
        }
      }
      for (std::uint64_t e = g.out_begin[q], end = e + g.out_tau[q]; e < end && target == kNone; ++e) {
        const StateId t = g.out[e].state;
        if (seen[t] != stamp_x && in_node(t, split)) {
          seen[t] = stamp_x;
          queue.push_back(t);
          parent.push_back(static_cast<StateId>(i));
        }
      }
    }
    if (target == kNone) broken("no path to the splitter");
    std::vector<StateId> path;
    for (std::size_t i = found; i != kNone; i = parent[i]) path.push_back(queue[i]);
    // What y reaches by tau steps inside the split block: the states there,
    // the tau-successors outside it, and their a-successors.
    const std::uint32_t stamp_y = next_stamp();
    std::vector<StateId> region{y}, exits, after;
    seen[y] = stamp_y;
    for (std::size_t i = 0; i < region.size(); ++i) {
      const StateId r = region[i];
      if (!in_node(r, node.neg)) broken("a tau-successor reaches the splitter");
      if (a == kTau) after.push_back(r);
      for (std::uint64_t e = g.out_begin[r]; e < g.out_begin[r + 1]; ++e) {
        const Arc& arc = g.out[e];
        if (arc.action == a) after.push_back(arc.state);
        if (arc.action != kTau || seen[arc.state] == stamp_y) continue;
        seen[arc.state] = stamp_y;
        if (in_node(arc.state, split)) {
          region.push_back(arc.state);
        } else {
          exits.push_back(arc.state);
        }
      }
    }
    for (StateId v : after) {
      if (in_splitter(v, node)) broken("a step into the splitter from the other half");
    }
    const std::vector<StateId> path_reps = representatives(path), exit_reps = representatives(exits),
                               after_reps = representatives(after);
    std::size_t size = 3;
    const auto grow = [&](const Formula& f) {
      size += formula_size(f) + 2;
      if (size > kMaxSize) {
        throw std::length_error(
            fmt::format("branching distinguishing formula: would have more than {} operators", kMaxSize));
      }
    };
    // While the sets of states are known, a formula that is false where it
    // must be already is left out.
    bool sets = small_enough;
    Bits before_sat = sets ? all_states() : Bits{}, then_sat = before_sat;
    // Before the step: for each exit, true along the whole path and false at
    // the exit, so a disjunction over the path's blocks (as !(!f && !g):
    // the fragment has no disjunction).
    std::vector<Formula> before, then;
    for (StateId u : exit_reps) {
      if (sets && !test(before_sat, u)) continue;
      std::vector<Formula> none;
      Bits any = sets ? Bits(before_sat.size(), 0) : Bits{};
      for (StateId p : path_reps) {
        if (sets && test(any, p)) continue;
        const Known& d = distinguish(p, u);
        none.push_back(Formula::negate(d.formula));
        grow(none.back());
        if (d.sat.empty()) sets = false;
        if (sets) {
          for (std::size_t i = 0; i < any.size(); ++i) any[i] |= d.sat[i];
        }
      }
      if (sets) {
        for (std::size_t i = 0; i < any.size(); ++i) before_sat[i] &= any[i];
      }
      before.push_back(Formula::negate(Formula::all(std::move(none))));
    }
    for (StateId v : after_reps) {
      if (sets && !test(then_sat, v)) continue;
      const Known& d = distinguish(target, v);
      then.push_back(d.formula);
      grow(then.back());
      if (d.sat.empty()) sets = false;
      if (sets) {
        for (std::size_t i = 0; i < then_sat.size(); ++i) then_sat[i] &= d.sat[i];
      }
    }
    Known known{Formula::until(Formula::all(std::move(before)), a, Formula::all(std::move(then))), {}};
    if (sets && keep_sets()) known.sat = until_states(before_sat, a, then_sat);
    return known;
  }

  // Where f <a> g holds, given where f and g hold.
  Bits until_states(const Bits& before, ActionId a, const Bits& then) const {
    Bits out(before.size(), 0);
    std::vector<StateId> todo;
    for (StateId s = 0; s < g.n; ++s) {
      if (!test(before, s)) continue;
      bool holds = a == kTau && test(then, s);
      for (std::uint64_t e = g.out_begin[s]; e < g.out_begin[s + 1] && !holds; ++e) {
        holds = g.out[e].action == a && test(then, g.out[e].state);
      }
      if (holds) {
        set(out, s);
        todo.push_back(s);
      }
    }
    while (!todo.empty()) {
      const StateId s = todo.back();
      todo.pop_back();
      for (std::uint64_t e = g.in_begin[s], end = e + g.in_tau[s]; e < end; ++e) {
        const StateId p = g.in[e].state;
        if (test(before, p) && !test(out, p)) {
          set(out, p);
          todo.push_back(p);
        }
      }
    }
    return out;
  }

  TauAcyclic g;
  Refiner refiner;
  Partition partition;
  std::vector<std::uint32_t> enter, leave, depth;  // per node
  std::vector<std::uint32_t> seen;                // per state
  std::vector<std::uint32_t> block_seen;          // per block of the refinement
  std::uint32_t block_stamp = 0;
  std::vector<std::uint32_t> con_begin;           // per state, into con_changes
  std::vector<std::pair<std::uint32_t, std::uint32_t>> con_changes;  // (time, constellation)
  std::uint32_t stamp = 0;
  std::size_t nesting = 0;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Known> memo;  // per pair of final blocks
  // Sets of states are kept, to leave out conjuncts that are not needed, on
  // LTSs small enough that computing one costs little, and up to a bound.
  static constexpr std::size_t kSmallEnough = 1 << 18, kMaxWordsKept = std::size_t{1} << 22;
  bool small_enough = false;
  std::size_t words_kept = 0;
};

BranchingEvidence::BranchingEvidence(const Lts& u, const BranchingTuning& tuning)
    : impl_(std::make_unique<Impl>(u, tuning)) {}
BranchingEvidence::~BranchingEvidence() = default;

const Partition& BranchingEvidence::partition() const { return impl_->partition; }

Formula BranchingEvidence::distinguish(StateId s, StateId t) {
  const std::size_t n = impl_->g.of.size();
  if (s >= n || t >= n) {
    throw std::invalid_argument(
        fmt::format("branching distinguishing formula: state {} is not in the LTS ({} states)", s >= n ? s : t, n));
  }
  if (impl_->partition.block[s] == impl_->partition.block[t]) {
    throw std::invalid_argument(
        fmt::format("branching distinguishing formula: states {} and {} are branching bisimilar", s, t));
  }
  return impl_->distinguish(impl_->g.of[s], impl_->g.of[t]).formula;
}

Formula branching_distinguishing_formula(const Lts& u, StateId s, StateId t, const Partition& p) {
  if (p.block.size() != u.state_count()) {
    throw std::invalid_argument(fmt::format(
        "branching distinguishing formula: the partition has {} states, the LTS {}", p.block.size(), u.state_count()));
  }
  if (s >= u.state_count() || t >= u.state_count()) {
    throw std::invalid_argument(fmt::format("branching distinguishing formula: state {} is not in the LTS ({} states)",
                                            s >= u.state_count() ? s : t, u.state_count()));
  }
  if (p.block[s] == p.block[t]) {
    throw std::invalid_argument(
        fmt::format("branching distinguishing formula: states {} and {} are in the same block", s, t));
  }
  BranchingEvidence evidence(u);
  return evidence.distinguish(s, t);
}

}  // namespace xpmc::fsm_export
