// Equivalences and their evidence: textbook pairs, random LTSs against the
// naive greatest-fixpoint bisimulation and trace enumeration (every formula
// checked by the naive evaluator on both sides, every trace checked for
// membership and, within the enumeration bound, for being shortest),
// minimisation (idempotent, verdict-preserving), quotients, determinisation
// and its limit.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "lts_testing.hpp"
#include "xpmc/fsm_export/equivalence.hpp"

namespace {

using namespace xpmc::fsm_export;
using xpmc::testing::EdgeText;
using xpmc::testing::make_lts;
using xpmc::testing::naive_graph;
using xpmc::testing::naive_has_trace;
using xpmc::testing::naive_holds;
using xpmc::testing::naive_shortest_difference;
using xpmc::testing::naive_strong;
using xpmc::testing::NaiveGraph;

using Trace = std::vector<std::string>;

// The evidence of a comparison, checked against the definitions: the
// formula true in a and false in b, the trace in one side only.
void expect_evidence(const Lts& a, const Lts& b, const Comparison& c) {
  const NaiveGraph g = naive_graph(a, &b);
  ASSERT_TRUE(c.formula);
  EXPECT_TRUE(naive_holds(g, g.initial_a, *c.formula, c.actions)) << to_string(*c.formula, c.actions);
  EXPECT_FALSE(naive_holds(g, g.initial_b, *c.formula, c.actions)) << to_string(*c.formula, c.actions);
  if (c.trace) {
    const std::size_t with = c.trace_side == 0 ? g.initial_a : g.initial_b;
    const std::size_t without = c.trace_side == 0 ? g.initial_b : g.initial_a;
    EXPECT_TRUE(naive_has_trace(g, with, *c.trace));
    EXPECT_FALSE(naive_has_trace(g, without, *c.trace));
    for (const auto& name : *c.trace) EXPECT_NE(name, "tau");
  }
}

TEST(Equivalence, NamesParseBack) {
  for (const Equivalence e : {Equivalence::strong, Equivalence::branching, Equivalence::trace}) {
    EXPECT_EQ(parse_equivalence(to_string(e)), e);
  }
  EXPECT_FALSE(parse_equivalence("weak"));
  EXPECT_FALSE(parse_equivalence(""));
}

// a.(b + c) against a.b + a.c
TEST(Textbook, ChoiceBeforeOrAfterTheFirstStep) {
  const Lts late = make_lts(4, 0, {{0, "a", 1}, {1, "b", 2}, {1, "c", 3}});
  const Lts early = make_lts(5, 0, {{0, "a", 1}, {1, "b", 2}, {0, "a", 3}, {3, "c", 4}});
  const Comparison strong = compare(late, early, Equivalence::strong);
  EXPECT_FALSE(strong.equivalent);
  expect_evidence(late, early, strong);
  EXPECT_FALSE(strong.trace);  // same traces
  EXPECT_FALSE(strong.trace_limit_reached);
  // one step, then both b and c: <a>(<b>true && <c>true) or as small
  EXPECT_EQ(modal_depth(*strong.formula), 2u);
  EXPECT_LE(formula_size(*strong.formula), 6u);
  // the other way round the formula changes sides
  const Comparison back = compare(early, late, Equivalence::strong);
  EXPECT_FALSE(back.equivalent);
  expect_evidence(early, late, back);
  EXPECT_TRUE(compare(late, early, Equivalence::trace).equivalent);
  EXPECT_TRUE(compare(early, late, Equivalence::trace).equivalent);
}

TEST(Textbook, DifferentSecondSteps) {
  const Lts ab = make_lts(3, 0, {{0, "a", 1}, {1, "b", 2}});
  const Lts ac = make_lts(3, 0, {{0, "a", 1}, {1, "c", 2}});
  for (const Equivalence e : {Equivalence::strong, Equivalence::trace}) {
    const Comparison c = compare(ab, ac, e);
    EXPECT_FALSE(c.equivalent);
    ASSERT_TRUE(c.trace);
    EXPECT_EQ(*c.trace, (Trace{"a", "b"}));
    EXPECT_EQ(c.trace_side, 0);
    expect_evidence(ab, ac, c);
  }
  const Comparison trace = compare(ab, ac, Equivalence::trace);
  EXPECT_EQ(to_string(*trace.formula, trace.actions), "<<a>><<b>>true");
  // a trace that only b has: the formula is negated
  const Lts a_only = make_lts(2, 0, {{0, "a", 1}});
  const Comparison shorter = compare(a_only, ab, Equivalence::trace);
  ASSERT_TRUE(shorter.trace);
  EXPECT_EQ(*shorter.trace, (Trace{"a", "b"}));
  EXPECT_EQ(shorter.trace_side, 1);
  EXPECT_EQ(to_string(*shorter.formula, shorter.actions), "!<<a>><<b>>true");
  expect_evidence(a_only, ab, shorter);
}

TEST(Textbook, ARepeatedChoiceIsBisimilar) {
  const Lts twice = make_lts(3, 0, {{0, "a", 1}, {0, "a", 2}});
  const Lts once = make_lts(2, 0, {{0, "a", 1}});
  for (const Equivalence e : {Equivalence::strong, Equivalence::trace}) {
    const Comparison c = compare(twice, once, e);
    EXPECT_TRUE(c.equivalent);
    EXPECT_FALSE(c.formula);
    EXPECT_FALSE(c.trace);
  }
}

// Milner's vending machines: the coin decides the drink, or the customer does.
TEST(Textbook, CoffeeAndTea) {
  const Lts choose = make_lts(4, 0, {{0, "coin", 1}, {1, "coffee", 2}, {1, "tea", 3}});
  const Lts decided = make_lts(5, 0, {{0, "coin", 1}, {1, "coffee", 2}, {0, "coin", 3}, {3, "tea", 4}});
  const Lts hidden = make_lts(7, 0, {{0, "coin", 1}, {1, "tau", 2}, {2, "coffee", 3}, {1, "tau", 4}, {4, "tea", 5}});
  const Lts coffee_only = make_lts(3, 0, {{0, "coin", 1}, {1, "coffee", 2}});
  EXPECT_FALSE(compare(choose, decided, Equivalence::strong).equivalent);
  EXPECT_TRUE(compare(choose, decided, Equivalence::trace).equivalent);
  EXPECT_FALSE(compare(choose, hidden, Equivalence::strong).equivalent);
  EXPECT_TRUE(compare(choose, hidden, Equivalence::trace).equivalent);
  const Comparison c = compare(choose, coffee_only, Equivalence::trace);
  EXPECT_FALSE(c.equivalent);
  EXPECT_EQ(*c.trace, (Trace{"coin", "tea"}));
  EXPECT_EQ(c.trace_side, 0);
  expect_evidence(choose, coffee_only, c);
  for (const auto& [x, y] : {std::pair{&choose, &decided}, std::pair{&decided, &choose}, std::pair{&choose, &hidden},
                             std::pair{&hidden, &choose}, std::pair{&decided, &hidden}}) {
    expect_evidence(*x, *y, compare(*x, *y, Equivalence::strong));
  }
}

TEST(Textbook, SilentStepsCountForStrongOnly) {
  const Lts direct = make_lts(3, 0, {{0, "a", 1}, {1, "b", 2}});
  const Lts silent = make_lts(4, 0, {{0, "a", 1}, {1, "tau", 2}, {2, "b", 3}});
  const Lts diverging = make_lts(3, 0, {{0, "a", 1}, {1, "b", 2}, {1, "tau", 1}});
  for (const Lts* other : {&silent, &diverging}) {
    const Comparison c = compare(direct, *other, Equivalence::strong);
    EXPECT_FALSE(c.equivalent);
    EXPECT_FALSE(c.trace);  // the weak traces are the same
    expect_evidence(direct, *other, c);
    EXPECT_TRUE(compare(direct, *other, Equivalence::trace).equivalent);
  }
}

TEST(Textbook, ActionsOnlyOneSideHas) {
  const Lts a = make_lts(2, 0, {{0, "x", 1}});
  const Lts b = make_lts(2, 0, {{0, "y", 1}});
  const Comparison c = compare(a, b, Equivalence::strong);
  EXPECT_FALSE(c.equivalent);
  expect_evidence(a, b, c);
  ASSERT_TRUE(c.trace);
  EXPECT_EQ(*c.trace, (Trace{"x"}));
  EXPECT_EQ(c.actions.find("x"), a.actions().find("x"));  // a's ids are kept
  EXPECT_NE(c.actions.find("y"), ActionTable::kNone);
  const Comparison back = compare(b, a, Equivalence::trace);
  EXPECT_EQ(*back.trace, (Trace{"y"}));
  EXPECT_EQ(back.trace_side, 0);
  expect_evidence(b, a, back);
}

// A random edge list of `lts`, renumbered by a random permutation.
std::vector<EdgeText> shuffled_edges(const Lts& lts, std::mt19937& rng, std::vector<StateId>& perm) {
  perm.resize(lts.state_count());
  for (StateId s = 0; s < perm.size(); ++s) perm[s] = s;
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<EdgeText> edges;
  for (StateId s = 0; s < lts.state_count(); ++s) {
    lts.for_each_out(s, [&](ActionId a, StateId t) { edges.push_back({perm[s], lts.actions().name(a), perm[t]}); });
  }
  return edges;
}

// A variant of x: a bisimilar copy (each state doubled, each transition
// going to one of the copies), then with probability 1/2 one mutation.
Lts variant(const Lts& x, std::mt19937& rng) {
  const auto n = static_cast<StateId>(x.state_count());
  std::vector<EdgeText> edges;
  for (StateId s = 0; s < n; ++s) {
    x.for_each_out(s, [&](ActionId a, StateId t) {
      for (StateId copy : {s, s + n}) edges.push_back({copy, x.actions().name(a), t + (rng() % 2 ? n : 0)});
    });
  }
  const char* names[] = {"tau", "a", "b", "c"};
  switch (rng() % 8) {
    case 0:
      if (!edges.empty()) edges.erase(edges.begin() + static_cast<std::ptrdiff_t>(rng() % edges.size()));
      break;
    case 1: edges.push_back({static_cast<StateId>(rng() % (2 * n)), names[rng() % 4], static_cast<StateId>(rng() % (2 * n))}); break;
    case 2:
      if (!edges.empty()) edges[rng() % edges.size()].action = names[rng() % 4];
      break;
    case 3:
      if (!edges.empty()) edges[rng() % edges.size()].to = static_cast<StateId>(rng() % (2 * n));
      break;
    default: break;
  }
  const Lts doubled = make_lts(2 * n, x.initial(), edges);
  std::vector<StateId> perm;
  const auto renumbered = shuffled_edges(doubled, rng, perm);
  return make_lts(2 * n, perm[doubled.initial()], renumbered);
}

// Pairs of random LTSs, half of them variants of each other.
std::vector<std::pair<Lts, Lts>> random_pairs(std::uint32_t seed, int count) {
  std::mt19937 rng(seed);
  xpmc::testing::RandomShape shape;
  std::vector<std::pair<Lts, Lts>> pairs;
  for (int i = 0; i < count; ++i) {
    shape.max_states = i % 3 == 0 ? 6 : 15;
    Lts a = xpmc::testing::random_lts(rng, shape);
    Lts b = i % 2 == 0 ? variant(a, rng) : xpmc::testing::random_lts(rng, shape);
    pairs.emplace_back(std::move(a), std::move(b));
  }
  return pairs;
}

std::size_t enumeration_bound(const NaiveGraph& g) {
  const std::size_t actions = xpmc::testing::naive_visible_actions(g).size();
  return actions <= 1 ? 40 : actions == 2 ? 9 : 6;
}

// The trace of a comparison against the enumeration of traces.
void expect_shortest(const NaiveGraph& g, const Comparison& c) {
  const std::size_t bound = enumeration_bound(g);
  const auto naive = naive_shortest_difference(g, g.initial_a, g.initial_b, bound);
  if (naive) {
    ASSERT_TRUE(c.trace) << "the traces differ at length " << *naive;
    EXPECT_EQ(c.trace->size(), *naive);
  } else if (c.trace) {
    EXPECT_GT(c.trace->size(), bound);
  }
}

TEST(Random, StrongAndTraceAgreeWithTheNaiveDefinitions) {
  int strong_equivalent = 0, strong_different = 0, trace_equivalent = 0, trace_different = 0;
  for (const auto& [a, b] : random_pairs(11, 300)) {
    const NaiveGraph g = naive_graph(a, &b);
    const bool bisimilar = naive_strong(g)[g.initial_a][g.initial_b];
    const Comparison strong = compare(a, b, Equivalence::strong);
    ASSERT_EQ(strong.equivalent, bisimilar);
    const Comparison trace = compare(a, b, Equivalence::trace);
    if (bisimilar) {
      ++strong_equivalent;
      EXPECT_FALSE(strong.formula);
      EXPECT_TRUE(trace.equivalent);
    } else {
      ++strong_different;
      expect_evidence(a, b, strong);
      expect_shortest(g, strong);
    }
    EXPECT_EQ(trace.equivalent, !strong.trace && !strong.trace_limit_reached);
    if (trace.equivalent) {
      ++trace_equivalent;
      EXPECT_FALSE(naive_shortest_difference(g, g.initial_a, g.initial_b, enumeration_bound(g)));
    } else {
      ++trace_different;
      expect_evidence(a, b, trace);
      expect_shortest(g, trace);
      EXPECT_EQ(trace.trace, strong.trace);
      EXPECT_EQ(trace.trace_side, strong.trace_side);
    }
  }
  // the sample has both verdicts, and trace-equivalent pairs that are not bisimilar
  EXPECT_GT(strong_equivalent, 30);
  EXPECT_GT(strong_different, 30);
  EXPECT_GT(trace_equivalent - strong_equivalent, 5);
  EXPECT_GT(trace_different, 30);
}

TEST(Random, StrongPartitionIsTheNaiveFixpoint) {
  std::mt19937 rng(5);
  xpmc::testing::RandomShape shape;
  shape.connected = false;
  shape.tau_percent = 30;
  for (int i = 0; i < 200; ++i) {
    shape.density = 0.5 + (i % 5);
    const Lts lts = xpmc::testing::random_lts(rng, shape);
    const auto naive = naive_strong(naive_graph(lts));
    const Partition p = strong_bisimulation(lts);
    ASSERT_EQ(p.block.size(), lts.state_count());
    for (StateId s = 0; s < lts.state_count(); ++s) {
      ASSERT_LT(p.block[s], p.count);
      for (StateId t = 0; t < lts.state_count(); ++t) ASSERT_EQ(p.block[s] == p.block[t], naive[s][t]) << s << " " << t;
    }
  }
}

// Deterministic and without tau.
bool deterministic(const Lts& lts) {
  for (StateId s = 0; s < lts.state_count(); ++s) {
    ActionId last = ActionTable::kNone;
    bool ok = true;
    lts.for_each_out(s, [&](ActionId a, StateId) {
      ok = ok && a != kTau && a != last;
      last = a;
    });
    if (!ok) return false;
  }
  return true;
}

TEST(Minimise, IsIdempotentAndKeepsEveryVerdict) {
  const auto pairs = random_pairs(23, 60);
  for (const Equivalence e : {Equivalence::strong, Equivalence::branching, Equivalence::trace}) {
    for (const auto& [x, y] : pairs) {
      const Lts mx = minimise(x, e), my = minimise(y, e);
      const Lts mmx = minimise(mx, e);
      EXPECT_EQ(mmx.state_count(), mx.state_count()) << to_string(e);
      EXPECT_EQ(mmx.transition_count(), mx.transition_count()) << to_string(e);
      if (e != Equivalence::trace) {
        EXPECT_LE(mx.state_count(), reachable_part(x).state_count());
      }
      EXPECT_TRUE(compare(x, mx, e).equivalent) << to_string(e);
      EXPECT_TRUE(compare(mx, x, e).equivalent) << to_string(e);
      const bool verdict = compare(x, y, e).equivalent;
      EXPECT_EQ(compare(mx, y, e).equivalent, verdict) << to_string(e);
      EXPECT_EQ(compare(x, my, e).equivalent, verdict) << to_string(e);
      EXPECT_EQ(compare(mx, my, e).equivalent, verdict) << to_string(e);
      if (e == Equivalence::trace) {
        EXPECT_TRUE(deterministic(mx));
      }
      if (e == Equivalence::strong) {
        // no two states of the result are bisimilar
        const auto naive = naive_strong(naive_graph(mx));
        for (StateId s = 0; s < mx.state_count(); ++s) {
          for (StateId t = 0; t < mx.state_count(); ++t) EXPECT_EQ(naive[s][t], s == t);
        }
      }
    }
  }
}

TEST(Quotient, SizesOfSmallExamples) {
  // two a-branches that do the same thing
  const Lts branches = make_lts(5, 0, {{0, "a", 1}, {0, "a", 2}, {1, "b", 3}, {2, "b", 4}});
  const Partition p = strong_bisimulation(branches);
  EXPECT_EQ(p.count, 3u);
  const Lts q = quotient(branches, p, Equivalence::strong);
  EXPECT_EQ(q.state_count(), 3u);
  EXPECT_EQ(q.transition_count(), 2u);
  EXPECT_EQ(q.initial(), p.block[0]);

  // an inert tau: strong keeps it, branching drops it
  const Lts inert = make_lts(3, 0, {{0, "tau", 1}, {1, "a", 2}, {0, "a", 2}});
  EXPECT_EQ(strong_bisimulation(inert).count, 3u);
  EXPECT_EQ(minimise(inert, Equivalence::strong).transition_count(), 3u);
  const Lts branching = minimise(inert, Equivalence::branching);
  EXPECT_EQ(branching.state_count(), 2u);
  EXPECT_EQ(branching.transition_count(), 1u);
  const Lts trace = minimise(inert, Equivalence::trace);
  EXPECT_EQ(trace.state_count(), 2u);
  EXPECT_EQ(trace.transition_count(), 1u);

  // a cycle of period 3 folds to one state when every step is alike
  const Lts cycle = make_lts(3, 0, {{0, "a", 1}, {1, "a", 2}, {2, "a", 0}});
  EXPECT_EQ(minimise(cycle, Equivalence::strong).state_count(), 1u);
  EXPECT_EQ(minimise(cycle, Equivalence::strong).transition_count(), 1u);
  // ... but not when one step differs
  const Lts marked = make_lts(3, 0, {{0, "a", 1}, {1, "a", 2}, {2, "b", 0}});
  EXPECT_EQ(minimise(marked, Equivalence::strong).state_count(), 3u);

  // unreachable states are dropped
  const Lts unreachable = make_lts(4, 0, {{0, "a", 1}, {2, "b", 3}});
  EXPECT_EQ(minimise(unreachable, Equivalence::strong).state_count(), 2u);

  EXPECT_THROW(quotient(branches, p, Equivalence::trace), std::invalid_argument);
  Partition wrong = p;
  wrong.block.pop_back();
  EXPECT_THROW(quotient(branches, wrong, Equivalence::strong), std::invalid_argument);
}

TEST(DisjointUnion, PutsBAfterAOverOneActionTable) {
  const Lts a = make_lts(2, 1, {{0, "x", 1}, {1, "tau", 0}});
  const Lts b = make_lts(3, 2, {{0, "y", 1}, {2, "x", 0}});
  const Union u = disjoint_union(a, b);
  EXPECT_EQ(u.lts.state_count(), 5u);
  EXPECT_EQ(u.lts.transition_count(), 4u);
  EXPECT_EQ(u.first_b, 2u);
  EXPECT_EQ(u.initial_a, 1u);
  EXPECT_EQ(u.initial_b, 4u);
  EXPECT_EQ(u.lts.actions().size(), 3u);
  const std::vector<std::tuple<StateId, std::string, StateId>> expected{
      {0, "x", 1}, {1, "tau", 0}, {2, "y", 3}, {4, "x", 2}};
  EXPECT_EQ(xpmc::testing::edge_list(u.lts), expected);
}

// After an a, the (k+1)-th last action decides whether c is possible: the
// minimal deterministic LTS has 2^(k+1) + 1 states.
Lts kth_last(StateId k) {
  std::vector<EdgeText> edges{{0, "a", 0}, {0, "b", 0}, {0, "a", 1}, {k + 1, "c", k + 2}};
  for (StateId i = 1; i <= k; ++i) {
    edges.push_back({i, "a", i + 1});
    edges.push_back({i, "b", i + 1});
  }
  return make_lts(k + 3, 0, edges);
}

TEST(Determinise, GivesADeterministicLtsWithTheSameTraces) {
  std::mt19937 rng(3);
  xpmc::testing::RandomShape shape;
  shape.tau_percent = 30;
  for (int i = 0; i < 60; ++i) {
    const Lts x = xpmc::testing::random_lts(rng, shape);
    const Lts d = determinise(x);
    EXPECT_TRUE(deterministic(d));
    const NaiveGraph g = naive_graph(x, &d);
    EXPECT_FALSE(naive_shortest_difference(g, g.initial_a, g.initial_b, enumeration_bound(g)));
  }
  const Lts m = minimise(kth_last(5), Equivalence::trace);
  EXPECT_EQ(m.state_count(), 65u);
}

TEST(Determinise, StopsAtItsLimitAndSaysWhich) {
  const Lts x = kth_last(12);
  SubsetLimits limits;
  limits.max_states = 1000;
  try {
    (void)determinise(x, limits);
    FAIL() << "no limit reached";
  } catch (const LimitExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("SubsetLimits::max_states"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1000"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)minimise(x, Equivalence::trace, limits), LimitExceeded);
  EXPECT_THROW((void)compare(x, kth_last(11), Equivalence::trace, limits), LimitExceeded);
  limits = {};
  limits.max_bytes = 4096;
  try {
    (void)determinise(x, limits);
    FAIL() << "no limit reached";
  } catch (const LimitExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("SubsetLimits::max_bytes"), std::string::npos) << e.what();
  }
  // a strong comparison still gives its verdict and formula, and says the
  // trace search gave up
  limits = {};
  limits.max_states = 50;
  const Comparison c = compare(x, kth_last(11), Equivalence::strong, limits);
  EXPECT_FALSE(c.equivalent);
  EXPECT_TRUE(c.trace_limit_reached);
  EXPECT_FALSE(c.trace);
  expect_evidence(x, kth_last(11), c);
  // with the default limits the trace is found: 12 actions, then c
  const Comparison full = compare(x, kth_last(11), Equivalence::trace);
  ASSERT_TRUE(full.trace);
  EXPECT_EQ(full.trace->size(), 13u);
  EXPECT_EQ(full.trace->back(), "c");
  expect_evidence(x, kth_last(11), full);
}

// a^k then b, against a^k then c
std::pair<Lts, Lts> long_chains(StateId k) {
  std::vector<EdgeText> x, y;
  for (StateId i = 0; i < k; ++i) {
    x.push_back({i, "a", i + 1});
    y.push_back({i, "a", i + 1});
  }
  x.push_back({k, "b", k + 1});
  y.push_back({k, "c", k + 1});
  return {make_lts(k + 2, 0, x), make_lts(k + 2, 0, y)};
}

TEST(Compare, FormulasAsDeepAsTheDifference) {
  const auto [x, y] = long_chains(300);
  for (const Equivalence e : {Equivalence::strong, Equivalence::trace}) {
    const Comparison c = compare(x, y, e);
    EXPECT_FALSE(c.equivalent);
    ASSERT_TRUE(c.formula);
    EXPECT_EQ(modal_depth(*c.formula), 301u);
    ASSERT_TRUE(c.trace);
    EXPECT_EQ(c.trace->size(), 301u);
    expect_evidence(x, y, c);
  }
}

TEST(Compare, NoFormulaDeeperThanTheBound) {
  const auto [x, y] = long_chains(2100);
  for (const Equivalence e : {Equivalence::strong, Equivalence::trace}) {
    const Comparison c = compare(x, y, e);
    EXPECT_FALSE(c.equivalent);
    EXPECT_FALSE(c.formula);
    ASSERT_TRUE(c.trace);
    EXPECT_EQ(c.trace->size(), 2101u);
    EXPECT_EQ(c.trace->back(), "b");
  }
}

}  // namespace
