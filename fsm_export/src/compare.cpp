// Quotients, minimisation, disjoint unions and the comparison of two LTSs
// with its evidence: a shortest distinguishing weak trace and a
// distinguishing formula, checked on both LTSs before it is returned.
#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include <fmt/format.h>

#include "branching.hpp"
#include "trace.hpp"
#include "xpmc/fsm_export/equivalence.hpp"

namespace xpmc::fsm_export {

namespace {

constexpr std::array<std::pair<Equivalence, std::string_view>, 3> kEquivalenceNames{{
    {Equivalence::strong, "strong"},
    {Equivalence::branching, "branching"},
    {Equivalence::trace, "trace"},
}};

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Formulas are trees evaluated and printed by recursion: deeper ones are
// not built (the same bound as branching evidence's); nor are larger ones,
// which nobody could read (the conjunctions of a strong formula can double
// its size at every level).
constexpr std::size_t kMaxNesting = BranchingEvidence::kMaxNesting;
constexpr std::size_t kMaxSize = 10'000;

}  // namespace

std::string_view to_string(Equivalence e) {
  for (const auto& [value, name] : kEquivalenceNames) {
    if (value == e) return name;
  }
  return "?";
}

std::optional<Equivalence> parse_equivalence(std::string_view text) {
  for (const auto& [value, name] : kEquivalenceNames) {
    if (name == text) return value;
  }
  return std::nullopt;
}

Lts quotient(const Lts& lts, const Partition& partition, Equivalence e) {
  if (e == Equivalence::trace) {
    throw std::invalid_argument("quotient: trace equivalence is not a bisimulation; use minimise");
  }
  const auto n = static_cast<StateId>(lts.state_count());
  if (partition.block.size() != n) {
    throw std::invalid_argument(
        fmt::format("quotient: the partition has {} states, the LTS {}", partition.block.size(), n));
  }
  LtsBuilder builder(lts.actions());
  builder.reserve_states(partition.count);
  builder.reserve_transitions(lts.transition_count());
  for (StateId s = 0; s < n; ++s) {
    if (partition.block[s] >= partition.count) {
      throw std::invalid_argument(fmt::format("quotient: state {} is in block {} of {}", s, partition.block[s], partition.count));
    }
  }
  if (n != 0) builder.set_initial(partition.block[lts.initial()]);
  // Block by block, so that the builder gets the transitions grouped by
  // source (its fast path).
  std::vector<std::uint32_t> start(static_cast<std::size_t>(partition.count) + 1, 0);
  for (StateId s = 0; s < n; ++s) ++start[partition.block[s] + 1];
  for (std::uint32_t b = 0; b < partition.count; ++b) start[b + 1] += start[b];
  std::vector<StateId> members(n);
  for (StateId s = 0; s < n; ++s) members[start[partition.block[s]]++] = s;
  for (const StateId s : members) {
    const std::uint32_t from = partition.block[s];
    lts.for_each_out(s, [&](ActionId a, StateId t) {
      const std::uint32_t to = partition.block[t];
      if (e == Equivalence::branching && a == kTau && from == to) return;  // inert
      builder.add_transition(from, a, to);
    });
  }
  return builder.build();
}

Lts minimise(const Lts& lts, Equivalence e, const SubsetLimits& limits) {
  if (lts.state_count() == 0) return LtsBuilder(lts.actions()).build();
  switch (e) {
    case Equivalence::strong: {
      const Lts r = reachable_part(lts);
      return quotient(r, strong_bisimulation(r), e);
    }
    case Equivalence::branching: {
      const Lts r = reachable_part(lts);
      return quotient(r, branching_bisimulation(r), e);
    }
    case Equivalence::trace: {
      // Deterministic and tau-free: strong bisimulation is language
      // equivalence there, so its quotient is the minimal deterministic LTS.
      const Lts d = determinise(lts, limits);
      return quotient(d, strong_bisimulation(d), Equivalence::strong);
    }
  }
  throw std::invalid_argument("minimise: unknown equivalence");
}

Union disjoint_union(const Lts& a, const Lts& b) {
  const std::size_t na = a.state_count(), nb = b.state_count();
  if (na + nb >= kNone) throw std::length_error("disjoint_union: too many states");
  LtsBuilder builder(a.actions());
  std::vector<ActionId> rename(b.actions().size());
  for (ActionId x = 0; x < rename.size(); ++x) rename[x] = builder.actions().intern(b.actions().name(x));
  const auto first_b = static_cast<StateId>(na);
  builder.reserve_states(static_cast<StateId>(na + nb));
  builder.reserve_transitions(a.transition_count() + b.transition_count());
  builder.set_initial(a.initial());
  for (StateId s = 0; s < na; ++s) {
    a.for_each_out(s, [&](ActionId x, StateId t) { builder.add_transition(s, x, t); });
  }
  for (StateId s = 0; s < nb; ++s) {
    b.for_each_out(s, [&](ActionId x, StateId t) { builder.add_transition(first_b + s, rename[x], first_b + t); });
  }
  Union u;
  u.lts = builder.build();
  u.initial_a = a.initial();
  u.initial_b = first_b + b.initial();
  u.first_b = first_b;
  return u;
}

namespace {

// Distinguishing formulas for strong bisimulation, after Cleaveland ("On
// automatically explaining bisimulation inequivalence", 1990): the naive
// refinement in rounds, P_0 = one block, P_{k+1} = P_k split by the set of
// (action, P_k-block) of the successors, separates two states s, t at some
// first round k+1; then one of them, say s, has an a-successor s' whose
// P_k-block none of t's a-successors shares, and
//     d(s, t) = <a> AND over t's a-successors t' of d(s', t')
// (or !d(t, s) the other way round). P_j is j-step bisimilarity, so a
// formula of modal depth j cannot tell apart states of one P_j-block: one
// conjunct per P_k-block of the t' is enough, and the candidate s' with the
// fewest blocks is taken.
//
// The rounds keep their history as a tree of blocks (each block that splits
// off records its round and its parent; the largest part keeps the old
// block), so the block of a state at any round k is found by walking up;
// a round only recomputes the states with a successor that moved, so long
// chains cost little. Rounds stop as soon as the two initial states part.
class StrongExplainer {
 public:
  explicit StrongExplainer(const Lts& lts) : lts_(lts), n_(static_cast<StateId>(lts.state_count())) {
    elems_.resize(n_);
    loc_.resize(n_);
    node_of_.assign(n_, 0);
    for (StateId s = 0; s < n_; ++s) elems_[s] = loc_[s] = s;
    nodes_.push_back(Node{0, kNone, 0, n_, 0});
    pred_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (StateId s = 0; s < n_; ++s) lts_.for_each_out(s, [&](ActionId, StateId t) { ++pred_start_[t + 1]; });
    for (StateId s = 0; s < n_; ++s) pred_start_[s + 1] += pred_start_[s];
    pred_.resize(pred_start_[n_]);
    std::vector<std::uint32_t> fill(pred_start_.begin(), pred_start_.end() - 1);
    for (StateId s = 0; s < n_; ++s) lts_.for_each_out(s, [&](ActionId, StateId t) { pred_[fill[t]++] = s; });
    dirty_.resize(n_);
    for (StateId s = 0; s < n_; ++s) dirty_[s] = s;
    dirty_stamp_.assign(n_, 0);
    ancestor_stamp_.assign(1, 0);
  }

  /// A formula true in s and false in t; nothing when it would nest deeper
  /// than `max_depth` modal operators (the rounds stop there too).
  std::optional<Formula> explain(StateId s, StateId t, std::size_t max_depth, std::size_t max_size) {
    while (node_of_[s] == node_of_[t]) {
      if (round_ >= max_depth) return std::nullopt;
      if (!refine_round()) throw std::logic_error("compare: the states to tell apart are strongly bisimilar");
    }
    max_size_ = max_size;
    try {
      return distinguish(s, t).formula;
    } catch (const TooLarge&) {
      return std::nullopt;
    }
  }

 private:
  struct Node {
    std::uint32_t birth, parent, first, end, marked;
  };
  struct Sized {
    Formula formula;
    std::size_t size;
  };
  struct TooLarge {};

  // ---- the rounds --------------------------------------------------------

  void mark(StateId s) {
    Node& b = nodes_[node_of_[s]];
    const std::uint32_t i = loc_[s], j = b.first + b.marked;
    const StateId other = elems_[j];
    elems_[i] = other;
    loc_[other] = i;
    elems_[j] = s;
    loc_[s] = j;
    if (b.marked++ == 0) touched_.push_back(node_of_[s]);
  }

  // The signature of s against the current blocks, appended to the pool:
  // the sorted (action, block) pairs of its successors.
  std::pair<std::uint32_t, std::uint32_t> signature(StateId s) {
    const auto begin = static_cast<std::uint32_t>(pool_.size());
    lts_.for_each_out(s, [&](ActionId a, StateId t) {
      pool_.push_back((static_cast<std::uint64_t>(a) << 32) | node_of_[t]);
    });
    std::sort(pool_.begin() + begin, pool_.end());
    pool_.erase(std::unique(pool_.begin() + begin, pool_.end()), pool_.end());
    return {begin, static_cast<std::uint32_t>(pool_.size())};
  }

  bool refine_round() {
    if (dirty_.empty()) return false;
    const std::uint32_t round = ++round_;
    for (const StateId s : dirty_) mark(s);
    dirty_.clear();
    // Phase 1: every signature, against the blocks as they were.
    pool_.clear();
    sig_.resize(n_);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> rep_sig(touched_.size());
    for (std::size_t k = 0; k < touched_.size(); ++k) {
      const Node& b = nodes_[touched_[k]];
      for (std::uint32_t i = b.first; i < b.first + b.marked; ++i) sig_[elems_[i]] = signature(elems_[i]);
      if (b.first + b.marked < b.end) rep_sig[k] = signature(elems_[b.first + b.marked]);
    }
    // Phase 2: split.
    bool changed = false;
    const auto equal = [&](std::pair<std::uint32_t, std::uint32_t> x, std::pair<std::uint32_t, std::uint32_t> y) {
      return x.second - x.first == y.second - y.first &&
             std::equal(pool_.begin() + x.first, pool_.begin() + x.second, pool_.begin() + y.first);
    };
    const auto less = [&](StateId x, StateId y) {
      const auto sx = sig_[x], sy = sig_[y];
      const bool lex = std::lexicographical_compare(pool_.begin() + sx.first, pool_.begin() + sx.second,
                                                    pool_.begin() + sy.first, pool_.begin() + sy.second);
      if (lex) return true;
      if (std::lexicographical_compare(pool_.begin() + sy.first, pool_.begin() + sy.second, pool_.begin() + sx.first,
                                       pool_.begin() + sx.second)) {
        return false;
      }
      return x < y;
    };
    const auto touched = std::move(touched_);
    touched_.clear();
    for (std::size_t k = 0; k < touched.size(); ++k) {
      const std::uint32_t id = touched[k];
      const std::uint32_t first = nodes_[id].first, marked = nodes_[id].marked, end = nodes_[id].end;
      nodes_[id].marked = 0;
      const bool has_rest = first + marked < end;
      std::vector<StateId> dirty(elems_.begin() + first, elems_.begin() + first + marked);
      std::sort(dirty.begin(), dirty.end(), less);
      // The groups of equal signatures; the one equal to the rest's goes last.
      struct Group {
        std::uint32_t begin, end;
        bool with_rest;
      };
      std::vector<Group> groups;
      for (std::uint32_t i = 0; i < dirty.size();) {
        std::uint32_t j = i + 1;
        while (j < dirty.size() && equal(sig_[dirty[i]], sig_[dirty[j]])) ++j;
        groups.push_back(Group{i, j, has_rest && equal(sig_[dirty[i]], rep_sig[k])});
        i = j;
      }
      const auto with_rest = std::find_if(groups.begin(), groups.end(), [](const Group& g) { return g.with_rest; });
      if (with_rest != groups.end()) std::rotate(with_rest, with_rest + 1, groups.end());
      const std::size_t parts = groups.size() + (has_rest && (groups.empty() || !groups.back().with_rest) ? 1 : 0);
      if (parts <= 1) continue;
      changed = true;
      // Lay out: the groups in order, then the states not recomputed.
      std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;  // positions in elems_
      std::uint32_t pos = first;
      for (const Group& g : groups) {
        const std::uint32_t begin = pos;
        for (std::uint32_t i = g.begin; i < g.end; ++i) {
          elems_[pos] = dirty[i];
          loc_[dirty[i]] = pos++;
        }
        if (g.with_rest) pos = end;
        ranges.emplace_back(begin, pos);
      }
      if (pos != end) ranges.emplace_back(pos, end);
      std::size_t keep = 0;
      for (std::size_t r = 1; r < ranges.size(); ++r) {
        if (ranges[r].second - ranges[r].first > ranges[keep].second - ranges[keep].first) keep = r;
      }
      for (std::size_t r = 0; r < ranges.size(); ++r) {
        if (r == keep) {
          nodes_[id].first = ranges[r].first;
          nodes_[id].end = ranges[r].second;
          continue;
        }
        const auto z = static_cast<std::uint32_t>(nodes_.size());
        nodes_.push_back(Node{round, id, ranges[r].first, ranges[r].second, 0});
        for (std::uint32_t i = ranges[r].first; i < ranges[r].second; ++i) {
          const StateId s = elems_[i];
          node_of_[s] = z;
          for (std::uint32_t p = pred_start_[s]; p < pred_start_[s + 1]; ++p) {
            const StateId q = pred_[p];
            if (dirty_stamp_[q] != round) {
              dirty_stamp_[q] = round;
              dirty_.push_back(q);
            }
          }
        }
      }
    }
    return changed || !dirty_.empty();
  }

  // The block of s at round k.
  std::uint32_t block_at(StateId s, std::uint32_t k) const {
    std::uint32_t b = node_of_[s];
    while (nodes_[b].birth > k) b = nodes_[b].parent;
    return b;
  }

  // The first round at which s and t are in different blocks.
  std::uint32_t level(StateId s, StateId t) {
    ancestor_stamp_.resize(nodes_.size(), 0);
    ++epoch_;
    for (std::uint32_t b = node_of_[s]; b != kNone; b = nodes_[b].parent) ancestor_stamp_[b] = epoch_;
    std::uint32_t common = node_of_[t];
    while (ancestor_stamp_[common] != epoch_) common = nodes_[common].parent;
    std::uint32_t level = std::numeric_limits<std::uint32_t>::max();
    for (const StateId x : {s, t}) {
      for (std::uint32_t b = node_of_[x]; b != common; b = nodes_[b].parent) {
        if (nodes_[b].parent == common) level = std::min(level, nodes_[b].birth);
      }
    }
    return level;
  }

  struct Succ {
    ActionId action;
    std::uint32_t block;
    StateId state;
    friend bool operator<(const Succ& x, const Succ& y) {
      return x.action != y.action ? x.action < y.action : x.block != y.block ? x.block < y.block : x.state < y.state;
    }
  };

  std::vector<Succ> successors(StateId s, std::uint32_t k) const {
    std::vector<Succ> out;
    lts_.for_each_out(s, [&](ActionId a, StateId t) { out.push_back(Succ{a, block_at(t, k), t}); });
    std::sort(out.begin(), out.end());
    return out;
  }

  // The number of distinct blocks among the a-successors in `succ`.
  static std::size_t blocks_for(const std::vector<Succ>& succ, ActionId a) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < succ.size(); ++i) {
      if (succ[i].action == a && (i == 0 || succ[i - 1].action != a || succ[i - 1].block != succ[i].block)) ++count;
    }
    return count;
  }

  static bool has(const std::vector<Succ>& succ, ActionId a, std::uint32_t block) {
    return std::any_of(succ.begin(), succ.end(), [&](const Succ& x) { return x.action == a && x.block == block; });
  }

  Sized distinguish(StateId s, StateId t) {
    const std::uint64_t key = (static_cast<std::uint64_t>(s) << 32) | t;
    if (const auto it = memo_.find(key); it != memo_.end()) return it->second;
    const std::uint32_t k = level(s, t) - 1;
    const std::vector<Succ> succ[2] = {successors(s, k), successors(t, k)};
    // The candidate (side, successor) with the fewest conjuncts, a negation
    // counting as one; the first side wins ties, so the formula is positive
    // when that costs nothing.
    std::size_t best_cost = std::numeric_limits<std::size_t>::max();
    int best_side = -1;
    Succ best{};
    for (int side = 0; side < 2; ++side) {
      const auto& mine = succ[side];
      const auto& theirs = succ[1 - side];
      for (std::size_t i = 0; i < mine.size(); ++i) {
        if (i > 0 && mine[i - 1].action == mine[i].action && mine[i - 1].block == mine[i].block) continue;
        if (has(theirs, mine[i].action, mine[i].block)) continue;
        // A negation costs about as much as a conjunct to read.
        const std::size_t cost = blocks_for(theirs, mine[i].action) + static_cast<std::size_t>(side);
        if (cost < best_cost) {
          best_cost = cost;
          best_side = side;
          best = mine[i];
        }
      }
    }
    if (best_side < 0) throw std::logic_error("compare: no distinguishing successor (refinement history inconsistent)");
    std::vector<Formula> conjuncts;
    std::size_t size = 2 + static_cast<std::size_t>(best_side);  // diamond, conjunction, negation
    const auto& theirs = succ[1 - best_side];
    for (std::size_t i = 0; i < theirs.size(); ++i) {
      if (theirs[i].action != best.action) continue;
      if (i > 0 && theirs[i - 1].action == best.action && theirs[i - 1].block == theirs[i].block) continue;
      Sized d = distinguish(best.state, theirs[i].state);
      size += d.size;
      if (size > max_size_) throw TooLarge{};
      conjuncts.push_back(std::move(d.formula));
    }
    Formula f = Formula::diamond(best.action, Formula::all(std::move(conjuncts)));
    if (best_side == 1) f = Formula::negate(std::move(f));
    Sized result{std::move(f), size};
    memo_.emplace(key, result);
    return result;
  }

  const Lts& lts_;
  StateId n_;
  std::vector<StateId> elems_;
  std::vector<std::uint32_t> loc_, node_of_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> touched_;
  std::uint32_t round_ = 0;
  std::vector<std::uint32_t> pred_start_;
  std::vector<StateId> pred_;
  std::vector<StateId> dirty_;
  std::vector<std::uint32_t> dirty_stamp_;
  std::vector<std::uint64_t> pool_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sig_;
  std::vector<std::uint32_t> ancestor_stamp_;
  std::uint32_t epoch_ = 0;
  std::size_t max_size_ = 0;
  std::unordered_map<std::uint64_t, Sized> memo_;
};

// The minimal deterministic LTS of `lts` from `start` (its weak traces).
Lts trace_automaton(const detail::TraceReduction& r, StateId start, const SubsetLimits& limits) {
  const Lts d = detail::subset_construction(r.lts, r.state_of[start], limits);
  return quotient(d, strong_bisimulation(d), Equivalence::strong);
}

void check_formula(const Formula& f, const Union& u, const Lts& a, const Lts& b, Equivalence e) {
  const bool on_a = holds(a, a.initial(), translate(f, u.lts.actions(), a.actions()));
  const bool on_b = holds(b, b.initial(), translate(f, u.lts.actions(), b.actions()));
  if (!on_a || on_b) {
    throw std::logic_error(fmt::format("compare ({}): the distinguishing formula {} is {} on the first LTS and {} on the "
                                       "second (internal error)",
                                       to_string(e), to_string(f, u.lts.actions()), on_a, on_b));
  }
}

}  // namespace

Comparison compare(const Lts& a, const Lts& b, Equivalence e, const SubsetLimits& limits) {
  if (a.state_count() == 0 || b.state_count() == 0) throw std::invalid_argument("compare: an LTS without states");
  const Union u = disjoint_union(a, b);
  Comparison c;
  c.actions = u.lts.actions();
  const auto trace_difference = [&] {
    const detail::TraceReduction r = detail::reduce_for_traces(u.lts);
    const Lts da = trace_automaton(r, u.initial_a, limits);
    const Lts db = trace_automaton(r, u.initial_b, limits);
    return detail::shortest_difference(da, db, limits);
  };
  std::optional<detail::TraceDifference> difference;
  if (e == Equivalence::trace) {
    difference = trace_difference();
    c.equivalent = !difference;
  } else {
    std::optional<BranchingEvidence> branching;
    if (e == Equivalence::branching) branching.emplace(u.lts);
    const Partition p = branching ? branching->partition() : strong_bisimulation(u.lts);
    c.equivalent = p.block[u.initial_a] == p.block[u.initial_b];
    if (c.equivalent) return c;
    try {
      difference = trace_difference();
    } catch (const LimitExceeded&) {
      c.trace_limit_reached = true;
    }
    if (!branching) {
      // Explained on the quotient: the same formulas hold there, and the
      // rounds have fewer states to go through.
      const Lts q = quotient(u.lts, p, Equivalence::strong);
      c.formula = StrongExplainer(q).explain(p.block[u.initial_a], p.block[u.initial_b], kMaxNesting, kMaxSize);
    } else {
      try {
        c.formula = branching->distinguish(u.initial_a, u.initial_b);
        if (formula_size(*c.formula) > kMaxSize) c.formula.reset();
      } catch (const std::length_error&) {
        // deeper than kMaxNesting: no formula
      }
    }
  }
  if (difference) {
    std::vector<std::string> names;
    for (const ActionId x : difference->trace) names.push_back(u.lts.actions().name(x));
    c.trace = std::move(names);
    c.trace_side = difference->side;
    if (e == Equivalence::trace && difference->trace.size() <= std::min(kMaxNesting, kMaxSize)) {
      // <<a1>><<a2>>...<<ak>>true holds where the trace is possible.
      Formula f = Formula::truth();
      for (auto it = difference->trace.rbegin(); it != difference->trace.rend(); ++it) f = Formula::weak_diamond(*it, std::move(f));
      c.formula = difference->side == 0 ? std::move(f) : Formula::negate(std::move(f));
    }
  }
  if (c.formula) check_formula(*c.formula, u, a, b, e);
  return c;
}

}  // namespace xpmc::fsm_export
