// Branching bisimulation (fsm_export/src/branching.cpp): the textbook tau
// examples that tell it from strong and weak bisimilarity, tau-cycles, and
// random LTSs against a naive greatest-fixpoint computation over pairs of
// states (and bigger ones, built as copies that only differ by inert taus,
// against a signature refinement), with the refinement's step counting
// thresholds at their defaults and at 0; every pair it separates gets a
// formula of the branching fragment of hml.hpp that holds in one state and
// not in the other.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "../../fsm_export/src/branching.hpp"
#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/fsm_export/hml.hpp"
#include "xpmc/fsm_export/lts.hpp"

namespace xpmc::fsm_export {
namespace {

using Steps = std::vector<std::tuple<StateId, std::string, StateId>>;

Lts make_lts(StateId states, const Steps& steps) {
  LtsBuilder builder;
  builder.reserve_states(states);
  for (const auto& [from, action, to] : steps) builder.add_transition(from, action, to);
  return builder.build();
}

bool same_block(const Partition& p, StateId s, StateId t) { return p.block.at(s) == p.block.at(t); }

// Only truth, falsity, negation, conjunction and until: the fragment that
// characterises branching bisimilarity.
bool in_branching_fragment(const Formula& f) {
  switch (f.op) {
    case Formula::Op::diamond:
    case Formula::Op::box:
    case Formula::Op::weak_diamond:
    case Formula::Op::disjunction: return false;
    default: break;
  }
  for (const Formula& g : f.args) {
    if (!in_branching_fragment(g)) return false;
  }
  return true;
}

// Checks the formula branching_distinguishing_formula builds for (s, t).
void expect_distinguished(const Lts& lts, const Partition& p, StateId s, StateId t) {
  const Formula f = branching_distinguishing_formula(lts, s, t, p);
  EXPECT_TRUE(in_branching_fragment(f)) << to_string(f, lts.actions());
  const std::vector<bool> sat = satisfying_states(lts, f);
  EXPECT_TRUE(sat[s]) << "state " << s << " should satisfy " << to_string(f, lts.actions());
  EXPECT_FALSE(sat[t]) << "state " << t << " should not satisfy " << to_string(f, lts.actions());
}

// ---- naive references ----------------------------------------------------

// The states reachable from each state by zero or more tau steps.
std::vector<std::vector<bool>> tau_closure(const Lts& lts) {
  const auto n = static_cast<StateId>(lts.state_count());
  std::vector<std::vector<bool>> reach(n, std::vector<bool>(n, false));
  for (StateId s = 0; s < n; ++s) {
    std::vector<StateId> todo{s};
    reach[s][s] = true;
    while (!todo.empty()) {
      const StateId x = todo.back();
      todo.pop_back();
      lts.for_each_out(x, [&](ActionId a, StateId y) {
        if (a == kTau && !reach[s][y]) {
          reach[s][y] = true;
          todo.push_back(y);
        }
      });
    }
  }
  return reach;
}

using Relation = std::vector<std::vector<bool>>;

// The greatest symmetric relation R where every step s -a-> s' of a pair
// (s, t) in R is matched as `matched(R, s, a, s', t)` says: start from all
// pairs and drop the pairs with an unmatched step until none is left.
Relation greatest_fixpoint(const Lts& lts,
                           const std::function<bool(const Relation&, StateId, ActionId, StateId, StateId)>& matched) {
  const auto n = static_cast<StateId>(lts.state_count());
  Relation r(n, std::vector<bool>(n, true));
  const auto simulates = [&](StateId s, StateId t) {
    bool ok = true;
    lts.for_each_out(s, [&](ActionId a, StateId s1) {
      if (ok && !matched(r, s, a, s1, t)) ok = false;
    });
    return ok;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (StateId s = 0; s < n; ++s) {
      for (StateId t = 0; t < n; ++t) {
        if (r[s][t] && !(simulates(s, t) && simulates(t, s))) {
          r[s][t] = r[t][s] = false;
          changed = true;
        }
      }
    }
  }
  return r;
}

// Branching bisimilarity: s -a-> s' is matched by t =tau*=> t'' -a-> t' with
// (s, t'') and (s', t') related, or, for a = tau, by (s', t) related.
Relation naive_branching(const Lts& lts) {
  const auto reach = tau_closure(lts);
  const auto n = static_cast<StateId>(lts.state_count());
  return greatest_fixpoint(lts, [&](const Relation& r, StateId s, ActionId a, StateId s1, StateId t) {
    if (a == kTau && r[s1][t]) return true;
    for (StateId t2 = 0; t2 < n; ++t2) {
      if (!reach[t][t2] || !r[s][t2]) continue;
      bool found = false;
      lts.for_each_out(t2, [&](ActionId b, StateId t1) {
        if (b == a && r[s1][t1]) found = true;
      });
      if (found) return true;
    }
    return false;
  });
}

// Weak bisimilarity: s -a-> s' is matched by t =tau* a tau*=> t' (for
// a = tau: t =tau*=> t') with (s', t') related.
Relation naive_weak(const Lts& lts) {
  const auto reach = tau_closure(lts);
  const auto n = static_cast<StateId>(lts.state_count());
  return greatest_fixpoint(lts, [&](const Relation& r, StateId, ActionId a, StateId s1, StateId t) {
    for (StateId t2 = 0; t2 < n; ++t2) {
      if (!reach[t][t2]) continue;
      if (a == kTau && r[s1][t2]) return true;
      bool found = false;
      lts.for_each_out(t2, [&](ActionId b, StateId t3) {
        if (b != a || a == kTau) return;
        for (StateId t1 = 0; t1 < n; ++t1) {
          if (reach[t3][t1] && r[s1][t1]) found = true;
        }
      });
      if (found) return true;
    }
    return false;
  });
}

// ---- textbook examples ---------------------------------------------------

// a.tau.b (states 0-3) and a.b (states 4-6).
TEST(Branching, TauAfterAnActionIsInert) {
  const Lts lts = make_lts(7, {{0, "a", 1}, {1, "tau", 2}, {2, "b", 3}, {4, "a", 5}, {5, "b", 6}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_TRUE(same_block(p, 0, 4));
  EXPECT_TRUE(same_block(p, 1, 5));
  EXPECT_TRUE(same_block(p, 2, 5));
  EXPECT_FALSE(same_block(strong_bisimulation(lts), 0, 4));
  EXPECT_EQ(p.count, 3u);
}

// tau.a + b (states 0-3) and a + b (states 4-5): after the tau, b is no
// longer possible, so the first tau is not inert.
TEST(Branching, InitialTauThatDropsAnOptionIsNotInert) {
  const Lts lts = make_lts(6, {{0, "tau", 1}, {1, "a", 2}, {0, "b", 3}, {4, "a", 5}, {4, "b", 5}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_FALSE(same_block(p, 0, 4));
  EXPECT_FALSE(same_block(p, 0, 1));
  expect_distinguished(lts, p, 0, 4);
  expect_distinguished(lts, p, 4, 0);
}

// a + tau.b (0-3) and a + tau.b + b (4-7) are weakly bisimilar but not
// branching bisimilar: the b-step of the second can only be answered by
// going through the tau first, to a state that can no longer do a; neither
// is a + b (8-9). Next to tau.(a + b), though, a b-summand is absorbed:
// b + tau.(a + b) (10-12) and tau.(a + b) (13-15) are branching bisimilar,
// and so is a + b itself (branching bisimilarity is not rooted: a tau that
// keeps every option counts for nothing, first step or not).
TEST(Branching, SummandAbsorbedOnlyWhenTheTauKeepsIt) {
  const Lts lts = make_lts(16, {{0, "a", 1}, {0, "tau", 2}, {2, "b", 3},                 //
                                {4, "a", 5}, {4, "tau", 6}, {6, "b", 7}, {4, "b", 7},  //
                                {8, "a", 9}, {8, "b", 9},                              //
                                {10, "b", 12}, {10, "tau", 11}, {11, "a", 12}, {11, "b", 12},  //
                                {13, "tau", 14}, {14, "a", 15}, {14, "b", 15}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_FALSE(same_block(p, 0, 4));
  EXPECT_TRUE(naive_weak(lts)[0][4]);
  EXPECT_FALSE(same_block(p, 0, 8));
  EXPECT_FALSE(same_block(p, 4, 8));
  expect_distinguished(lts, p, 4, 0);
  expect_distinguished(lts, p, 8, 4);
  expect_distinguished(lts, p, 0, 8);
  EXPECT_TRUE(same_block(p, 10, 13));
  EXPECT_TRUE(same_block(p, 10, 8));
  EXPECT_FALSE(same_block(strong_bisimulation(lts), 10, 13));
}

// The third tau-law of weak bisimilarity, a.(b + tau.c) + a.c =
// a.(b + tau.c), fails for branching bisimilarity (van Glabbeek and
// Weijland, 1996): the a-step to c has no branching match, since every
// a-step of the right-hand side leads to b + tau.c, which can still do b.
// Left: 0 -a-> 1 (b + tau.c) and 0 -a-> 4 (c); right: 6 -a-> 7 (b + tau.c).
TEST(Branching, WeakButNotBranchingBisimilar) {
  const Lts lts = make_lts(12, {{0, "a", 1}, {1, "b", 2}, {1, "tau", 3}, {3, "c", 5}, {0, "a", 4}, {4, "c", 5},  //
                                {6, "a", 7}, {7, "b", 8}, {7, "tau", 9}, {9, "c", 10}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_FALSE(same_block(p, 0, 6));
  EXPECT_TRUE(naive_weak(lts)[0][6]);
  EXPECT_FALSE(naive_branching(lts)[0][6]);
  expect_distinguished(lts, p, 0, 6);
  expect_distinguished(lts, p, 6, 0);
}

// The second tau-law of branching bisimilarity, a.(tau.(b + c) + b) =
// a.(b + c): the tau keeps every option the state had.
TEST(Branching, TauThatKeepsEveryOptionIsInert) {
  const Lts lts = make_lts(9, {{0, "a", 1}, {1, "tau", 2}, {1, "b", 3}, {2, "b", 3}, {2, "c", 3},  //
                               {5, "a", 6}, {6, "b", 7}, {6, "c", 7}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_TRUE(same_block(p, 0, 5));
  EXPECT_TRUE(same_block(p, 1, 6));
  EXPECT_FALSE(same_block(strong_bisimulation(lts), 0, 5));
}

// ---- tau-cycles ----------------------------------------------------------

// A tau self-loop and a tau-cycle are invisible (divergence-blind): a with a
// tau-loop in front (0-1), a tau-cycle 2 <-> 3 whose states have the
// options b and c between them (and b + c, 5), a cycle with a tau exit that
// drops b (p = 7, q = 8, r = 9) against b + tau.a (11-13).
TEST(Branching, TauCyclesCollapse) {
  const Lts lts = make_lts(15, {{0, "tau", 0}, {0, "a", 1}, {14, "a", 1},                                     //
                                {2, "tau", 3}, {3, "tau", 2}, {2, "b", 4}, {3, "c", 4}, {5, "b", 4}, {5, "c", 4},  //
                                {7, "tau", 8}, {8, "tau", 7}, {7, "b", 10}, {8, "tau", 9}, {9, "a", 10},        //
                                {11, "b", 10}, {11, "tau", 12}, {12, "a", 10}});
  const Partition p = branching_bisimulation(lts);
  EXPECT_TRUE(same_block(p, 0, 14));
  EXPECT_TRUE(same_block(p, 2, 3));
  EXPECT_TRUE(same_block(p, 2, 5));
  EXPECT_TRUE(same_block(p, 7, 8));
  EXPECT_TRUE(same_block(p, 7, 11));
  EXPECT_TRUE(same_block(p, 9, 12));
  EXPECT_FALSE(same_block(p, 7, 9));
  EXPECT_FALSE(same_block(p, 2, 7));
  expect_distinguished(lts, p, 7, 9);
  expect_distinguished(lts, p, 3, 8);
  const Relation naive = naive_branching(lts);
  for (StateId s = 0; s < 15; ++s) {
    for (StateId t = 0; t < 15; ++t) EXPECT_EQ(same_block(p, s, t), naive[s][t]) << s << " " << t;
  }
}

// A tau-cycle through every state of a long ring, and a long tau-chain:
// nothing recursive may run out of stack.
TEST(Branching, LongTauRingAndChain) {
  constexpr StateId kLength = 100000;
  LtsBuilder ring;
  for (StateId s = 0; s < kLength; ++s) ring.add_transition(s, kTau, (s + 1) % kLength);
  ring.add_transition(kLength / 2, "a", kLength);
  ring.add_transition(kLength + 1, "a", kLength);
  const Lts ring_lts = ring.build();
  const Partition p = branching_bisimulation(ring_lts);
  EXPECT_EQ(p.count, 2u);
  EXPECT_TRUE(same_block(p, 0, kLength + 1));

  LtsBuilder chain;
  const ActionId a = chain.actions().intern("a");
  for (StateId s = 0; s < kLength; ++s) chain.add_transition(s, s % 3 == 0 ? a : kTau, s + 1);
  const Lts chain_lts = chain.build();
  const Partition q = branching_bisimulation(chain_lts);
  // Every a-step leaves one class: the states between two a-steps are one.
  EXPECT_EQ(q.count, kLength / 3 + 1 + 1);
  EXPECT_TRUE(same_block(q, 1, 3));
  EXPECT_FALSE(same_block(q, 0, 1));
}

// ---- errors and corner cases ---------------------------------------------

TEST(Branching, EmptyAndSingleState) {
  EXPECT_EQ(branching_bisimulation(Lts{}).count, 0u);
  const Lts one = make_lts(1, {{0, "tau", 0}});
  const Partition p = branching_bisimulation(one);
  EXPECT_EQ(p.count, 1u);
  EXPECT_EQ(p.block, std::vector<std::uint32_t>{0});
}

TEST(Branching, FormulaArgumentsAreChecked) {
  const Lts lts = make_lts(4, {{0, "a", 1}, {2, "tau", 3}, {3, "a", 1}});
  const Partition p = branching_bisimulation(lts);
  ASSERT_TRUE(same_block(p, 0, 2));
  EXPECT_THROW(branching_distinguishing_formula(lts, 0, 2, p), std::invalid_argument);
  EXPECT_THROW(branching_distinguishing_formula(lts, 0, 9, p), std::invalid_argument);
  EXPECT_THROW(branching_distinguishing_formula(lts, 0, 1, Partition{}), std::invalid_argument);
  // A partition that wrongly separates bisimilar states.
  Partition wrong = p;
  wrong.block[2] = wrong.count;
  EXPECT_THROW(branching_distinguishing_formula(lts, 0, 2, wrong), std::invalid_argument);
  expect_distinguished(lts, p, 0, 1);
}

// a^n against a^(n-1): the formula nests n deep, so it is built up to
// BranchingEvidence::kMaxNesting and refused beyond, without running out of
// stack.
TEST(Branching, DeepFormulasAreBounded) {
  const auto chain = [](StateId length) {
    LtsBuilder builder;
    const ActionId a = builder.actions().intern("a");
    for (StateId s = 0; s < length; ++s) builder.add_transition(s, s % 2 == 0 ? a : kTau, s + 1);
    return builder.build();
  };
  const Lts shallow = chain(1200);  // 600 a-steps from state 0, 599 from state 2
  BranchingEvidence evidence(shallow);
  const Formula f = evidence.distinguish(0, 2);
  EXPECT_EQ(modal_depth(f), 600u);
  EXPECT_TRUE(holds(shallow, 0, f));
  EXPECT_FALSE(holds(shallow, 2, f));
  const Lts deep = chain(2 * static_cast<StateId>(BranchingEvidence::kMaxNesting) + 10);
  BranchingEvidence deep_evidence(deep);
  EXPECT_THROW(deep_evidence.distinguish(0, 2), std::length_error);
}

// States 0 and 8 are separated by an until whose inert path (8 -tau-> 9)
// crosses two final blocks: the part before the step must hold at both, so
// it cannot be a formula made for one of them only (found by a random search
// against a first version that did that).
TEST(Branching, FormulaHoldsAlongAPathThroughSeveralBlocks) {
  const Lts lts = make_lts(10, {{9, "tau", 0}, {9, "tau", 2}, {7, "a", 5}, {9, "a", 4}, {2, "a", 1}, {8, "tau", 9},
                                {7, "tau", 2}, {0, "a", 4}, {3, "a", 7}, {6, "tau", 4}, {0, "tau", 1}, {8, "a", 3},
                                {3, "a", 5}, {4, "a", 3}, {1, "tau", 3}, {3, "tau", 2}});
  const Partition p = branching_bisimulation(lts);
  ASSERT_FALSE(same_block(p, 0, 8));
  ASSERT_FALSE(same_block(p, 8, 9));
  expect_distinguished(lts, p, 0, 8);
  expect_distinguished(lts, p, 8, 0);
}

// ---- random LTSs ---------------------------------------------------------

// Odd rounds: up to 25 states; even rounds: up to 10 states, half the
// steps tau, as many steps as states or more.
Lts random_lts(std::mt19937& rng, bool small) {
  const auto n = static_cast<StateId>(1 + rng() % (small ? 10 : 25));
  const auto visible = 1 + rng() % (small ? 2 : 3);
  const auto tau_share = small ? 4 : 2 + rng() % 5;  // out of 8
  const auto steps = small ? n + rng() % (2 * n) : rng() % (3 * n + 1);
  LtsBuilder builder;
  builder.reserve_states(n);
  for (std::uint32_t i = 0; i < visible; ++i) builder.actions().intern(std::string(1, static_cast<char>('a' + i)));
  for (std::uint32_t i = 0; i < steps; ++i) {
    const auto from = static_cast<StateId>(rng() % n), to = static_cast<StateId>(rng() % n);
    const auto action = static_cast<ActionId>(rng() % 8 < tau_share ? kTau : 1 + rng() % visible);
    builder.add_transition(from, action, to);
  }
  return builder.build();
}

// Thresholds at 0: every block with a non-bottom state and every state keep
// step counts, so that bookkeeping runs on small LTSs too.
constexpr BranchingTuning kCountEverything{0, 0};

TEST(Branching, RandomLtsMatchNaiveFixpointWithFormulas) {
  std::mt19937 rng(20240611);
  std::size_t pairs = 0, largest = 0;
  for (int round = 0; round < 600; ++round) {
    const Lts lts = random_lts(rng, round % 2 == 0);
    const auto n = static_cast<StateId>(lts.state_count());
    const Partition p = branching_bisimulation(lts);
    ASSERT_EQ(p.block.size(), n);
    ASSERT_EQ(branching_bisimulation(lts, kCountEverything).block, p.block) << "round " << round;
    const Relation naive = naive_branching(lts);
    const Partition strong = strong_bisimulation(lts);
    BranchingEvidence evidence(lts, round % 2 == 0 ? BranchingTuning{} : kCountEverything);
    ASSERT_EQ(evidence.partition().block, p.block);
    for (StateId s = 0; s < n; ++s) {
      ASSERT_LT(p.block[s], p.count);
      for (StateId t = 0; t < n; ++t) {
        ASSERT_EQ(same_block(p, s, t), naive[s][t]) << "round " << round << ", states " << s << " and " << t;
        if (same_block(strong, s, t)) {
          ASSERT_TRUE(same_block(p, s, t)) << "round " << round;
        }
        if (same_block(p, s, t)) continue;
        const Formula f = evidence.distinguish(s, t);
        ASSERT_TRUE(in_branching_fragment(f)) << to_string(f, lts.actions());
        ASSERT_TRUE(holds(lts, s, f)) << "round " << round << ": " << s << " " << to_string(f, lts.actions());
        ASSERT_FALSE(holds(lts, t, f)) << "round " << round << ": " << t << " " << to_string(f, lts.actions());
        ++pairs;
        largest = std::max(largest, formula_size(f));
      }
    }
  }
  EXPECT_GT(pairs, 1000u);  // the random LTSs do separate states
  RecordProperty("largest_formula", static_cast<int>(largest));
}

// Branching bisimilarity by signatures (a second, independent reference for
// LTSs too big for the fixpoint over pairs): a state's signature is the set
// of (action, block) it reaches by inert tau steps then one step, inert tau
// steps aside; blocks are split by signature until nothing changes.
std::vector<std::uint32_t> signature_branching(const Lts& lts) {
  const auto n = static_cast<StateId>(lts.state_count());
  std::vector<std::uint32_t> block(n, 0);
  for (std::size_t count = 1;;) {
    std::map<std::pair<std::uint32_t, std::set<std::pair<ActionId, std::uint32_t>>>, std::uint32_t> numbers;
    std::vector<std::uint32_t> next(n);
    for (StateId s = 0; s < n; ++s) {
      std::set<std::pair<ActionId, std::uint32_t>> signature;
      std::vector<StateId> todo{s};
      std::set<StateId> seen{s};
      while (!todo.empty()) {
        const StateId x = todo.back();
        todo.pop_back();
        lts.for_each_out(x, [&](ActionId a, StateId y) {
          if (a == kTau && block[y] == block[s]) {
            if (seen.insert(y).second) todo.push_back(y);
          } else {
            signature.emplace(a, block[y]);
          }
        });
      }
      next[s] = numbers.try_emplace({block[s], std::move(signature)}, static_cast<std::uint32_t>(numbers.size()))
                    .first->second;
    }
    block = std::move(next);
    if (numbers.size() == count) return block;
    count = numbers.size();
  }
}

// Copies of a random LTS, each made different without changing what it does
// up to branching bisimilarity: a step s -a-> t may go through a new state,
// s -a-> u -tau-> t; a state may get a tau-cycle through a new state; a new
// state u with some of s's steps and u -tau-> s (so u and s are branching
// bisimilar) may take over steps into s. States copy_of[i][x] are copies of
// base state x, hence branching bisimilar for every i.
struct Copies {
  Lts lts;
  std::vector<std::vector<StateId>> copy_of;
};

Copies stuttering_copies(std::mt19937& rng) {
  const auto base_states = static_cast<StateId>(2 + rng() % 12);
  const auto visible = 1 + rng() % 3;
  std::vector<std::tuple<StateId, ActionId, StateId>> base;
  for (std::uint32_t i = 0, steps = base_states + rng() % (2 * base_states); i < steps; ++i) {
    const auto action = static_cast<ActionId>(rng() % 4 == 0 ? kTau : 1 + rng() % visible);
    base.emplace_back(static_cast<StateId>(rng() % base_states), action, static_cast<StateId>(rng() % base_states));
  }
  LtsBuilder builder;
  for (std::uint32_t i = 0; i < visible; ++i) builder.actions().intern(std::string(1, static_cast<char>('a' + i)));
  Copies out;
  const auto copies = 2 + rng() % 4;
  for (std::uint32_t copy = 0; copy < copies; ++copy) {
    std::vector<StateId> of(base_states);
    for (StateId& x : of) x = builder.add_state();
    // Targets: the copy of a state, or a stand-in that is bisimilar to it.
    std::vector<std::vector<StateId>> target(base_states);
    for (StateId x = 0; x < base_states; ++x) target[x].push_back(of[x]);
    std::vector<std::vector<std::pair<ActionId, StateId>>> out_steps(base_states);
    for (const auto& [from, action, to] : base) out_steps[from].emplace_back(action, to);
    for (StateId x = 0; x < base_states; ++x) {
      if (rng() % 3 == 0) {  // a stand-in with some of x's steps
        const StateId u = builder.add_state();
        builder.add_transition(u, kTau, of[x]);
        for (const auto& [action, to] : out_steps[x]) {
          if (rng() % 2 == 0) builder.add_transition(u, action, of[to]);
        }
        target[x].push_back(u);
      }
      if (rng() % 4 == 0) {  // a tau-cycle
        const StateId u = builder.add_state();
        builder.add_transition(of[x], kTau, u);
        builder.add_transition(u, kTau, of[x]);
      }
    }
    for (const auto& [from, action, to] : base) {
      const StateId t = target[to][rng() % target[to].size()];
      if (rng() % 3 == 0) {
        const StateId u = builder.add_state();
        builder.add_transition(of[from], action, u);
        builder.add_transition(u, kTau, t);
      } else {
        builder.add_transition(of[from], action, t);
      }
    }
    out.copy_of.push_back(std::move(of));
  }
  out.lts = builder.build();
  return out;
}

TEST(Branching, StutteringCopiesMatchSignatureRefinement) {
  std::mt19937 rng(777);
  std::size_t checked = 0;
  for (int round = 0; round < 150; ++round) {
    const Copies copies = stuttering_copies(rng);
    const Lts& lts = copies.lts;
    const Partition p = branching_bisimulation(lts);
    ASSERT_EQ(branching_bisimulation(lts, kCountEverything).block, p.block) << "round " << round;
    const std::vector<std::uint32_t> reference = signature_branching(lts);
    const auto n = static_cast<StateId>(lts.state_count());
    for (StateId s = 0; s < n; ++s) {
      for (StateId t = s + 1; t < n; ++t) {
        ASSERT_EQ(same_block(p, s, t), reference[s] == reference[t]) << "round " << round << ": " << s << " " << t;
      }
    }
    for (const auto& of : copies.copy_of) {
      for (std::size_t x = 0; x < of.size(); ++x) ASSERT_TRUE(same_block(p, copies.copy_of[0][x], of[x]));
    }
    // Formulas for the pairs of copies of base states that differ.
    BranchingEvidence evidence(lts, round % 2 == 0 ? BranchingTuning{} : kCountEverything);
    const auto& first = copies.copy_of.front();
    const auto& last = copies.copy_of.back();
    for (std::size_t x = 0; x < first.size(); ++x) {
      for (std::size_t y = 0; y < last.size(); ++y) {
        if (same_block(p, first[x], last[y])) continue;
        const Formula f = evidence.distinguish(first[x], last[y]);
        ASSERT_TRUE(in_branching_fragment(f));
        ASSERT_TRUE(holds(lts, first[x], f)) << "round " << round << ": " << to_string(f, lts.actions());
        ASSERT_FALSE(holds(lts, last[y], f)) << "round " << round << ": " << to_string(f, lts.actions());
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 500u);
}

}  // namespace
}  // namespace xpmc::fsm_export
