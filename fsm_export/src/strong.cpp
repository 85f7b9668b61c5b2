// Strong bisimulation by Paige and Tarjan's relational coarsest partition
// algorithm ("Three partition refinement algorithms", 1987), labelled: the
// splitters are (action, block) pairs, and each refinement round processes
// the smaller half of a compound super-block, which gives O(m log n).
//
// Two partitions of the states are kept: the blocks P (the answer in the
// making) and the super-blocks X, each a union of blocks, with P stable with
// respect to every (a, S), S in X: for every block B and every action a,
// either every state of B has an a-transition into S or none has. A
// super-block holding two blocks or more is compound; the loop takes one,
// moves its smaller first-or-second block B out into a super-block of its
// own, and makes P stable with respect to (a, B) and (a, S \ B) for every a.
// Stability with respect to (a, S \ B) costs nothing more than the scan of
// the transitions into B thanks to a counter per (state, action,
// super-block): a state that had a-transitions into S and has no more
// outside B after the scan goes to B only.
//
// The blocks are a refinable partition in arrays (Valmari and Lehtinen's
// layout: the states of a block are contiguous, marking moves a state to
// the front of its block, splitting cuts the marked prefix off), so there
// are no per-state or per-edge heap nodes: 16 bytes per transition and about
// 40 per state, plus up to 8 per transition into the block being scanned
// (bench/lts_bench.cpp: a peak of 290 MiB for 10^6 states and 10^7
// transitions).
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

#include "xpmc/fsm_export/equivalence.hpp"

namespace xpmc::fsm_export {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

class Refiner {
 public:
  explicit Refiner(const Lts& lts) : lts_(lts), n_(static_cast<StateId>(lts.state_count())) {
    if (lts.transition_count() >= kNone) {
      throw std::length_error("strong_bisimulation: more than 2^32 - 1 transitions");
    }
  }

  Partition run() {
    if (n_ == 0) return {};
    init_states();
    init_transitions();
    split_by_enabled_actions();
    refine();
    return result();
  }

 private:
  // ---- the refinable partition of the states into blocks ----------------
  struct Block {
    std::uint32_t first, end, marked;
    std::uint32_t super;       // the super-block holding it
    std::uint32_t prev, next;  // its neighbours in the super-block's list
  };
  struct Super {
    std::uint32_t head;   // first block of the list
    std::uint32_t count;  // number of blocks
  };

  void init_states() {
    elems_.resize(n_);
    where_.resize(n_);
    for (StateId s = 0; s < n_; ++s) {
      elems_[s] = s;
      where_[s] = Where{s, 0};
    }
    blocks_.push_back(Block{0, n_, 0, 0, kNone, kNone});
    supers_.push_back(Super{0, 1});
  }

  void mark(StateId s) {
    Where& w = where_[s];
    Block& b = blocks_[w.block];
    const std::uint32_t i = w.loc, j = b.first + b.marked;
    if (i < j) return;  // already marked
    const StateId other = elems_[j];
    elems_[i] = other;
    where_[other].loc = i;
    elems_[j] = s;
    w.loc = j;
    if (b.marked++ == 0) touched_.push_back(w.block);
  }

  // Splits every touched block into its marked and unmarked states; the
  // smaller part becomes the new block (relabelling costs at most the
  // number of marked states) and joins the same super-block.
  void split() {
    for (const std::uint32_t id : touched_) {
      Block& b = blocks_[id];
      const std::uint32_t size = b.end - b.first, marked = b.marked;
      b.marked = 0;
      if (marked == size) continue;
      const auto z = static_cast<std::uint32_t>(blocks_.size());
      Block fresh{0, 0, 0, b.super, id, b.next};
      if (marked <= size - marked) {
        fresh.first = b.first;
        fresh.end = b.first + marked;
        b.first = fresh.end;
      } else {
        fresh.first = b.first + marked;
        fresh.end = b.end;
        b.end = fresh.first;
      }
      if (b.next != kNone) blocks_[b.next].prev = z;
      b.next = z;
      for (std::uint32_t i = fresh.first; i < fresh.end; ++i) where_[elems_[i]].block = z;
      Super& sup = supers_[fresh.super];
      if (++sup.count == 2) compound_.push_back(fresh.super);
      blocks_.push_back(fresh);  // invalidates b
    }
    touched_.clear();
  }

  // ---- transitions ------------------------------------------------------
  // The transitions sorted by target (the only order the refinement reads
  // them in), each with its source, its action and its counter: the number
  // of transitions from the source with that action into the super-block of
  // the target. All transitions of one (source, action, super-block) share
  // one counter.
  void init_transitions() {
    const std::size_t m = lts_.transition_count();
    in_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (StateId s = 0; s < n_; ++s) lts_.for_each_out(s, [&](ActionId, StateId t) { ++in_start_[t + 1]; });
    for (StateId s = 0; s < n_; ++s) in_start_[s + 1] += in_start_[s];
    in_.resize(m);
    counts_.reserve(m);
    std::vector<std::uint32_t> fill(in_start_.begin(), in_start_.end() - 1);
    actions_ = static_cast<std::uint32_t>(lts_.actions().size());
    groups_per_action_.assign(static_cast<std::size_t>(actions_) + 1, 0);
    for (StateId s = 0; s < n_; ++s) {
      ActionId last = ActionTable::kNone;
      lts_.for_each_out(s, [&](ActionId a, StateId t) {
        // The out-edges come sorted by action: one counter per (s, a).
        if (a != last) {
          counts_.push_back(0);
          ++groups_per_action_[a + 1];
          last = a;
        }
        in_[fill[t]++] = InEdge{s, a, static_cast<std::uint32_t>(counts_.size() - 1)};
        ++counts_.back();
      });
    }
    pending_.assign(n_, Pending{kNone, kNone});
    label_count_.assign(actions_, 0);
  }

  // The first refinement: P stable with respect to (a, all states) for
  // every a, i.e. states split by the set of actions they enable.
  void split_by_enabled_actions() {
    std::vector<std::uint32_t>& start = groups_per_action_;
    for (std::uint32_t a = 0; a < actions_; ++a) start[a + 1] += start[a];
    std::vector<StateId> by_action(start[actions_]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (StateId s = 0; s < n_; ++s) {
      ActionId last = ActionTable::kNone;
      lts_.for_each_out(s, [&](ActionId a, StateId) {
        if (a != last) by_action[fill[a]++] = s;
        last = a;
      });
    }
    for (std::uint32_t a = 0; a < actions_; ++a) {
      for (std::uint32_t i = start[a]; i < start[a + 1]; ++i) mark(by_action[i]);
      split();
    }
    std::vector<std::uint32_t>().swap(groups_per_action_);
  }

  std::uint32_t new_count() {
    if (!free_counters_.empty()) {
      const std::uint32_t c = free_counters_.back();
      free_counters_.pop_back();
      counts_[c] = 0;
      return c;
    }
    counts_.push_back(0);
    return static_cast<std::uint32_t>(counts_.size() - 1);
  }

  void refine() {
    while (!compound_.empty()) {
      const std::uint32_t s_id = compound_.back();
      if (supers_[s_id].count < 2) {
        compound_.pop_back();
        continue;
      }
      // B: the smaller of the first two blocks, so at most half of S.
      const std::uint32_t b1 = supers_[s_id].head, b2 = blocks_[b1].next;
      const std::uint32_t b =
          blocks_[b1].end - blocks_[b1].first <= blocks_[b2].end - blocks_[b2].first ? b1 : b2;
      unlink(b);
      if (supers_[s_id].count < 2) compound_.pop_back();
      blocks_[b].super = static_cast<std::uint32_t>(supers_.size());
      blocks_[b].prev = blocks_[b].next = kNone;
      supers_.push_back(Super{b, 1});

      // The transitions into B, grouped by action (a counting sort over the
      // actions that occur). Collected first: splitting moves B's states.
      scan_.clear();
      for (std::uint32_t i = blocks_[b].first; i < blocks_[b].end; ++i) {
        const StateId t = elems_[i];
        for (std::uint32_t p = in_start_[t]; p < in_start_[t + 1]; ++p) scan_.push_back(p);
      }
      group_by_action();
      for (std::size_t g = 0; g + 1 < group_start_.size(); ++g) {
        split_by(group_start_[g], group_start_[g + 1]);
      }
    }
  }

  void unlink(std::uint32_t b) {
    Block& blk = blocks_[b];
    Super& sup = supers_[blk.super];
    if (blk.prev != kNone) blocks_[blk.prev].next = blk.next; else sup.head = blk.next;
    if (blk.next != kNone) blocks_[blk.next].prev = blk.prev;
    --sup.count;
  }

  void group_by_action() {
    used_actions_.clear();
    for (const std::uint32_t p : scan_) {
      if (label_count_[in_[p].action]++ == 0) used_actions_.push_back(in_[p].action);
    }
    group_start_.clear();
    std::uint32_t total = 0;
    for (const ActionId a : used_actions_) {
      group_start_.push_back(total);
      const std::uint32_t c = label_count_[a];
      label_count_[a] = total;  // becomes the fill position
      total += c;
    }
    group_start_.push_back(total);
    sorted_.resize(scan_.size());
    for (const std::uint32_t p : scan_) sorted_[label_count_[in_[p].action]++] = p;
    for (const ActionId a : used_actions_) label_count_[a] = 0;
  }

  // Makes P stable with respect to (a, B) and (a, S \ B), where the
  // transitions sorted_[from, to) are all the a-transitions into B.
  void split_by(std::uint32_t from, std::uint32_t to) {
    visited_.clear();
    for (std::uint32_t i = from; i < to; ++i) {
      InEdge& edge = in_[sorted_[i]];
      Pending& pending = pending_[edge.source];
      const std::uint32_t old_c = edge.counter;
      if (pending.fresh == kNone) {
        pending.fresh = new_count();
        pending.old = old_c;
        visited_.push_back(edge.source);
      }
      ++counts_[pending.fresh];
      --counts_[old_c];
      edge.counter = pending.fresh;
    }
    // States with an a-transition into B against those without.
    for (const StateId x : visited_) mark(x);
    split();
    // Among them, those with no a-transition left into S \ B.
    for (const StateId x : visited_) {
      Pending& pending = pending_[x];
      if (counts_[pending.old] == 0) {
        mark(x);
        free_counters_.push_back(pending.old);
      }
      pending = Pending{kNone, kNone};
    }
    split();
  }

  // Blocks renumbered in the order of their smallest state, so that the
  // numbering does not depend on the order of refinement.
  Partition result() {
    Partition p;
    p.block.resize(n_);
    std::vector<std::uint32_t> renumber(blocks_.size(), kNone);
    for (StateId s = 0; s < n_; ++s) {
      std::uint32_t& r = renumber[where_[s].block];
      if (r == kNone) r = p.count++;
      p.block[s] = r;
    }
    return p;
  }

  const Lts& lts_;
  StateId n_;
  std::uint32_t actions_ = 0;

  // Per state: its position in elems_ and its block (together: one cache
  // line read for both).
  struct Where {
    std::uint32_t loc, block;
  };
  std::vector<StateId> elems_;
  std::vector<Where> where_;
  std::vector<Block> blocks_;
  std::vector<Super> supers_;
  std::vector<std::uint32_t> touched_, compound_;

  std::vector<std::uint32_t> in_start_;
  struct InEdge {
    StateId source;
    ActionId action;
    std::uint32_t counter;
  };
  std::vector<InEdge> in_;
  std::vector<std::uint32_t> counts_, free_counters_;
  std::vector<std::uint32_t> groups_per_action_;

  // Per state, during one split_by: its counter for (a, B) and the one it
  // had for (a, S).
  struct Pending {
    std::uint32_t fresh, old;
  };
  std::vector<Pending> pending_;
  std::vector<std::uint32_t> label_count_, scan_, sorted_, group_start_;
  std::vector<ActionId> used_actions_;
  std::vector<StateId> visited_;
};

}  // namespace

Partition strong_bisimulation(const Lts& lts) { return Refiner(lts).run(); }

}  // namespace xpmc::fsm_export
