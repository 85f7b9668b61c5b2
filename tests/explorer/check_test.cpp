// Property checking: every CTL operator (bounded ones included, EG and AU on
// cycles) on small graphs whose answers are worked out by hand; random
// graphs and formulas against a textbook fixpoint evaluator written here;
// verdicts on partly explored graphs never contradict the full ones; the
// named checks, counts_fit and the latency query with known figures.
#include <random>

#include <gtest/gtest.h>

#include "explorer_testing.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace xt = xpmc::testing;
using ex::Verdict;

ex::Verdict verdict_of(xt::GraphSystem& system, const std::string& property, ex::ExploreOptions options = {}) {
  auto props = xt::parse_props(property);
  auto c = xt::check(system, props, options);
  EXPECT_EQ(c.verdicts.size(), 1u) << property;
  return c.verdicts.empty() ? Verdict::inconclusive : c.verdicts[0].verdict;
}

// Graph 1:  0 -> 1, 2;  1 -> 0;  2 -> 3;  3 -> 3.
// Labels:   0 {p}  1 {p, q}  2 {r}  3 {q}.
xt::GraphSystem graph1() {
  return xt::GraphSystem({{1, 2}, {0}, {3}, {3}}, {{"p"}, {"p", "q"}, {"r"}, {"q"}});
}

TEST(Ctl, EveryOperatorOnAGraphWithACycleAndABranch) {
  struct Case {
    const char* formula;
    Verdict expected;
  };
  const Case cases[] = {
      {"EX LABEL[q]", Verdict::holds},          // 0 -> 1 has q
      {"AX LABEL[q]", Verdict::violated},       // 0 -> 2 has not
      {"AX (LABEL[q] | LABEL[r])", Verdict::holds},
      {"EF LABEL[r]", Verdict::holds},
      {"AF LABEL[r]", Verdict::violated},       // 0 1 0 1 ... never r
      {"AF LABEL[q]", Verdict::holds},          // via 1, or via 2 then 3
      {"EG LABEL[p]", Verdict::holds},          // the cycle 0 1 0 ... stays in p
      {"AG LABEL[p]", Verdict::violated},       // 2 is not p
      {"EG !LABEL[r]", Verdict::holds},
      {"AG EF LABEL[q]", Verdict::holds},
      {"AG AF LABEL[q]", Verdict::holds},       // 3 loops on q; 2 goes to 3; 0 reaches q in 1 or 2
      {"EF EG LABEL[q]", Verdict::holds},       // 3 forever
      {"E [ LABEL[p] U LABEL[r] ]", Verdict::holds},
      {"A [ LABEL[p] U LABEL[q] ]", Verdict::violated},  // 0 -> 2: neither p nor q
      {"A [ LABEL[p] U (LABEL[q] | LABEL[r]) ]", Verdict::holds},
      {"E [ LABEL[r] U LABEL[q] ]", Verdict::violated},  // 0 is neither
      {"EF[<=1] LABEL[r]", Verdict::holds},
      {"EF[<=0] LABEL[r]", Verdict::violated},
      {"AF[<=2] LABEL[q]", Verdict::holds},
      {"AF[<=1] LABEL[q]", Verdict::violated},  // 0 -> 2 has no q after one step
      {"EG[<=2] LABEL[p]", Verdict::holds},     // 0 1 0
      {"EG[<=5] LABEL[p]", Verdict::holds},
      {"EG[<=1] LABEL[r]", Verdict::violated},
      {"AG[<=1] (LABEL[p] | LABEL[r])", Verdict::holds},  // 0, 1, 2
      {"AG[<=2] (LABEL[p] | LABEL[r])", Verdict::violated},  // 3 at two steps
      {"E [ LABEL[p] U[<=1] LABEL[q] ]", Verdict::holds},
      {"E [ LABEL[p] U[<=0] LABEL[q] ]", Verdict::violated},
      {"A [ LABEL[p] U[<=1] (LABEL[q] | LABEL[r]) ]", Verdict::holds},
      {"A [ true U[<=1] LABEL[q] ]", Verdict::violated},
      {"A [ true U[<=2] LABEL[q] ]", Verdict::holds},
      {"!EX LABEL[r] -> false", Verdict::holds},
      {"LABEL[*] == 1 && LABEL[p] + 1 >= 2", Verdict::holds},
      {"LABEL[*] - 1 > 0", Verdict::violated},
      {"AG (LABEL[r] -> AX LABEL[q])", Verdict::holds},
      {"AG (LABEL[q] <-> (LABEL[*] == 2 | (!LABEL[p] & !LABEL[r])))", Verdict::holds},
      {"AG (LABEL[q] <-> (LABEL[*] == 2 | !LABEL[p]))", Verdict::violated},  // 2 is {r}
  };
  for (const auto& c : cases) {
    auto g = graph1();
    EXPECT_EQ(verdict_of(g, c.formula), c.expected) << c.formula;
  }
}

// Graph 2: 0 -> 1, and 1 has no successor (halted); a terminal state
// repeats forever.
TEST(Ctl, TerminalStatesRepeatForever) {
  const std::pair<const char*, Verdict> cases[] = {
      {"deadlock_free", Verdict::violated},
      {"no_error", Verdict::holds},
      {"AF halted", Verdict::holds},
      {"EG !halted", Verdict::violated},
      {"AG (halted -> EX halted)", Verdict::holds},
      {"AG (halted -> AX halted)", Verdict::holds},
      {"EF EG halted", Verdict::holds},
      {"EG LABEL[a]", Verdict::violated},
      {"status == running", Verdict::holds},
      {"AX status == halted", Verdict::holds},
      {"AG EF terminal", Verdict::holds},
      {"invariant !deadlock", Verdict::violated},
      {"reachable halted", Verdict::holds},
      {"reachable error", Verdict::violated},
  };
  for (const auto& [formula, expected] : cases) {
    xt::GraphSystem g({{1}, {}}, {{"a"}, {}});
    EXPECT_EQ(verdict_of(g, formula), expected) << formula;
  }
}

TEST(Ctl, ErrorStatesAreFoundWithAShortestTrace) {
  // 0 -> 1, 2;  2 -> 0;  1 is an error state; 3 -> 1 is unreachable
  xt::GraphSystem g({{1, 2}, {}, {0}, {1}}, {}, {1});
  auto props = xt::parse_props("no_error; EF error; AF error; AG !error; invariant !error");
  auto c = xt::check(g, props);
  ASSERT_EQ(c.verdicts.size(), 5u);
  EXPECT_EQ(c.verdicts[0].verdict, Verdict::violated);
  ASSERT_EQ(c.verdicts[0].evidence.size(), 1u);
  EXPECT_EQ(c.verdicts[0].evidence[0].states.size(), 2u);  // 0 then 1
  EXPECT_EQ(c.verdicts[1].verdict, Verdict::holds);
  EXPECT_EQ(c.verdicts[2].verdict, Verdict::violated);  // 0 2 0 2 ...
  ASSERT_EQ(c.verdicts[2].evidence.size(), 1u);
  EXPECT_TRUE(c.verdicts[2].evidence[0].loop_start.has_value());  // a lasso
  EXPECT_EQ(c.verdicts[3].verdict, Verdict::violated);
  EXPECT_EQ(c.verdicts[4].verdict, Verdict::violated);
  EXPECT_EQ(c.result.statistics.states, 3u);
}

// Latency graph: s0 -> s1 | s2;  s1 -> s3;  s2 -> s4;  s4 -> s3;  s3 -> s0.
xt::GraphSystem chain() {
  return xt::GraphSystem({{1, 2}, {3}, {4}, {0}, {3}}, {{"s0"}, {"s1"}, {"s2"}, {"s3"}, {"s4"}});
}

TEST(Latency, KnownMinimumAndMaximum) {
  auto g = chain();
  auto props = xt::parse_props(
      "latency LABEL[s0] ~> LABEL[s3];"       // s0 s1 s3 (2) or s0 s2 s4 s3 (3)
      "latency LABEL[s1] ~> LABEL[s0];"       // s1 s3 s0: 2
      "latency LABEL[s0] ~> LABEL[s4];"       // s0 s1 s3 s0 ... avoids s4 forever
      "latency LABEL[s0] ~> LABEL[s3] <= 2;"  // the s2 way takes 3
      "latency LABEL[s0] ~> LABEL[s3] <= 3;"
      "latency LABEL[s3] ~> LABEL[s3];"       // 0 steps
      "latency false ~> LABEL[s3];");         // vacuous
  auto c = xt::check(g, props);
  ASSERT_EQ(c.verdicts.size(), 7u);
  const auto& a = c.verdicts[0];
  EXPECT_EQ(a.verdict, Verdict::holds);
  ASSERT_TRUE(a.latency);
  EXPECT_EQ(a.latency->min, 2u);
  EXPECT_EQ(a.latency->max, 3u);
  EXPECT_EQ(a.latency->p_states, 1u);
  ASSERT_EQ(a.evidence.size(), 2u);
  EXPECT_EQ(a.evidence[0].states, (std::vector<std::uint32_t>{0, 2, 4, 3}));
  EXPECT_EQ(a.evidence[1].states, (std::vector<std::uint32_t>{0, 1, 3}));
  EXPECT_EQ(c.verdicts[1].latency->min, 2u);
  EXPECT_EQ(c.verdicts[1].latency->max, 2u);
  EXPECT_EQ(c.verdicts[2].verdict, Verdict::violated);
  EXPECT_TRUE(c.verdicts[2].latency->unbounded);
  ASSERT_EQ(c.verdicts[2].evidence.size(), 1u);
  EXPECT_TRUE(c.verdicts[2].evidence[0].loop_start.has_value());
  EXPECT_EQ(c.verdicts[3].verdict, Verdict::violated);
  EXPECT_EQ(c.verdicts[3].evidence[0].states.size(), 4u);
  EXPECT_EQ(c.verdicts[4].verdict, Verdict::holds);
  EXPECT_EQ(c.verdicts[5].latency->min, 0u);
  EXPECT_EQ(c.verdicts[5].latency->max, 0u);
  EXPECT_EQ(c.verdicts[6].verdict, Verdict::holds);
  EXPECT_EQ(c.verdicts[6].latency->p_states, 0u);
}

TEST(Latency, ATerminalStateThatIsNotQIsALasso) {
  xt::GraphSystem g({{1, 2}, {}, {}}, {{"p"}, {"q"}, {}});
  auto props = xt::parse_props("latency LABEL[p] ~> LABEL[q]");
  auto c = xt::check(g, props);
  EXPECT_EQ(c.verdicts[0].verdict, Verdict::violated);
  EXPECT_EQ(c.verdicts[0].latency->min, 1u);
}

// ---------------------------------------------------------------------------
// Random graphs and formulas against the textbook definitions.

using States = std::vector<bool>;

struct Reference {
  const std::vector<std::vector<std::uint32_t>>& succ;
  const std::vector<std::set<std::string>>& labels;
  std::size_t n() const { return succ.size(); }
  // a terminal state is its own successor
  std::vector<std::uint32_t> next(std::uint32_t s) const {
    return succ[s].empty() ? std::vector<std::uint32_t>{s} : succ[s];
  }
  States pre_e(const States& z) const {
    States out(n());
    for (std::uint32_t s = 0; s < n(); ++s)
      for (auto t : next(s)) out[s] = out[s] || z[t];
    return out;
  }
  States pre_a(const States& z) const {
    States out(n(), true);
    for (std::uint32_t s = 0; s < n(); ++s)
      for (auto t : next(s)) out[s] = out[s] && z[t];
    return out;
  }
  static States op(const States& a, const States& b, bool conj) {
    States out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = conj ? (a[i] && b[i]) : (a[i] || b[i]);
    return out;
  }
  static States neg(const States& a) {
    States out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = !a[i];
    return out;
  }
  // lfp Z = q | (p & pre(Z)), or k rounds of it
  States until(const States& p, const States& q, std::optional<std::uint64_t> k, bool universal) const {
    States z = q;
    for (std::uint64_t i = 0; !k || i < *k; ++i) {
      States next = op(q, op(p, universal ? pre_a(z) : pre_e(z), true), false);
      if (next == z) break;
      z = next;
    }
    return z;
  }
  // gfp Z = p & pre(Z), or k rounds of it from p
  States globally(const States& p, std::optional<std::uint64_t> k, bool universal) const {
    States z = p;
    for (std::uint64_t i = 0; !k || i < *k; ++i) {
      States next = op(p, universal ? pre_a(z) : pre_e(z), true);
      if (next == z) break;
      z = next;
    }
    return z;
  }
  States eval(const ex::Expr& e) const {
    const States all(n(), true);
    switch (e.op) {
      case ex::Op::truth: return States(n(), e.value != 0);
      case ex::Op::count: {
        States out(n());
        for (std::uint32_t s = 0; s < n(); ++s) out[s] = labels[s].count(e.pattern) != 0;
        return out;
      }
      case ex::Op::not_: return neg(eval(e.args[0]));
      case ex::Op::and_: return op(eval(e.args[0]), eval(e.args[1]), true);
      case ex::Op::or_: return op(eval(e.args[0]), eval(e.args[1]), false);
      case ex::Op::implies: return op(neg(eval(e.args[0])), eval(e.args[1]), false);
      case ex::Op::EX: return pre_e(eval(e.args[0]));
      case ex::Op::AX: return pre_a(eval(e.args[0]));
      case ex::Op::EF: return until(all, eval(e.args[0]), e.bound, false);
      case ex::Op::AF: return until(all, eval(e.args[0]), e.bound, true);
      case ex::Op::EG: return globally(eval(e.args[0]), e.bound, false);
      case ex::Op::AG: return globally(eval(e.args[0]), e.bound, true);
      case ex::Op::EU: return until(eval(e.args[0]), eval(e.args[1]), e.bound, false);
      case ex::Op::AU: return until(eval(e.args[0]), eval(e.args[1]), e.bound, true);
      default: ADD_FAILURE() << "unexpected op"; return all;
    }
  }
};

ex::Expr random_formula(std::mt19937_64& rng, int depth) {
  ex::Expr e;
  if (depth == 0 || rng() % 4 == 0) {
    if (rng() % 8 == 0) {
      e.op = ex::Op::truth;
      e.value = static_cast<std::int64_t>(rng() % 2);
      return e;
    }
    e.op = ex::Op::count;
    e.text = "LABEL";
    e.pattern = std::string(1, static_cast<char>('p' + rng() % 3));
    return e;
  }
  static const ex::Op unary[] = {ex::Op::not_, ex::Op::EX, ex::Op::AX, ex::Op::EF,
                                 ex::Op::AF,   ex::Op::EG, ex::Op::AG};
  static const ex::Op binary[] = {ex::Op::and_, ex::Op::or_, ex::Op::implies, ex::Op::EU, ex::Op::AU};
  if (rng() % 2 == 0) {
    e.op = unary[rng() % std::size(unary)];
    e.args.push_back(random_formula(rng, depth - 1));
  } else {
    e.op = binary[rng() % std::size(binary)];
    e.args.push_back(random_formula(rng, depth - 1));
    e.args.push_back(random_formula(rng, depth - 1));
  }
  const bool boundable = e.op != ex::Op::not_ && e.op != ex::Op::EX && e.op != ex::Op::AX && e.op != ex::Op::and_ &&
                         e.op != ex::Op::or_ && e.op != ex::Op::implies;
  if (boundable && rng() % 3 == 0) e.bound = rng() % 5;
  return e;
}

struct RandomGraph {
  std::vector<std::vector<std::uint32_t>> succ;
  std::vector<std::set<std::string>> labels;
};

RandomGraph random_graph(std::mt19937_64& rng) {
  RandomGraph g;
  const std::uint32_t n = 1 + static_cast<std::uint32_t>(rng() % 12);
  g.succ.resize(n);
  g.labels.resize(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    const auto k = rng() % 4;  // 0: halted
    for (std::uint64_t i = 0; i < k; ++i) {
      const auto t = static_cast<std::uint32_t>(rng() % n);
      if (std::find(g.succ[s].begin(), g.succ[s].end(), t) == g.succ[s].end()) g.succ[s].push_back(t);
    }
    for (char c : {'p', 'q', 'r'}) {
      if (rng() % 2) g.labels[s].insert(std::string(1, c));
    }
  }
  return g;
}

TEST(Ctl, RandomGraphsAgreeWithTheTextbookFixpoints) {
  std::mt19937_64 rng(2026);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    RandomGraph rg = random_graph(rng);
    // The reference is over every node; the checker sees the reachable ones
    // only, so compare at node 0 (the initial state), whose answer depends
    // on reachable nodes alone.
    Reference ref{rg.succ, rg.labels};
    std::vector<ex::Property> props;
    std::vector<bool> expected;
    for (int f = 0; f < 10; ++f) {
      ex::Property p;
      p.kind = ex::PropertyKind::ctl;
      p.formula = random_formula(rng, 3);
      expected.push_back(ref.eval(p.formula)[0]);
      props.push_back(std::move(p));
    }
    xt::GraphSystem g(rg.succ, rg.labels);
    xpmc::model::Diagnostics d;
    auto checker = ex::PropertyChecker::bind(props, g, d);
    ASSERT_TRUE(checker);
    const auto full = ex::explore(g, {});
    const auto verdicts = checker->check(full);
    for (std::size_t i = 0; i < props.size(); ++i) {
      ASSERT_EQ(verdicts[i].verdict, expected[i] ? Verdict::holds : Verdict::violated)
          << ex::print(props[i].formula) << " on trial " << trial;
      ++compared;
    }
    // Partly explored: a decided verdict must be the true one.
    for (std::uint64_t limit = 1; limit < rg.succ.size(); ++limit) {
      ex::ExploreOptions o;
      o.max_states = limit;
      const auto part = ex::explore(g, o);
      const auto pv = checker->check(part);
      for (std::size_t i = 0; i < props.size(); ++i) {
        if (pv[i].verdict == Verdict::inconclusive) continue;
        ASSERT_EQ(pv[i].verdict, verdicts[i].verdict)
            << ex::print(props[i].formula) << " with max-states " << limit << " on trial " << trial;
      }
      ex::ExploreOptions od;
      od.max_depth = static_cast<std::uint32_t>(limit);
      const auto deep = checker->check(ex::explore(g, od));
      for (std::size_t i = 0; i < props.size(); ++i) {
        if (deep[i].verdict == Verdict::inconclusive) continue;
        ASSERT_EQ(deep[i].verdict, verdicts[i].verdict)
            << ex::print(props[i].formula) << " with max-depth " << limit << " on trial " << trial;
      }
    }
  }
  EXPECT_EQ(compared, 4000);
}

TEST(Ctl, EvidencePathsFollowTheGraph) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 300; ++trial) {
    RandomGraph rg = random_graph(rng);
    std::vector<ex::Property> props;
    for (int f = 0; f < 6; ++f) {
      ex::Property p;
      p.kind = ex::PropertyKind::ctl;
      p.formula = random_formula(rng, 2);
      props.push_back(std::move(p));
    }
    xt::GraphSystem g(rg.succ, rg.labels);
    xpmc::model::Diagnostics d;
    auto checker = ex::PropertyChecker::bind(props, g, d);
    const auto result = ex::explore(g, {});
    for (const auto& v : checker->check(result)) {
      for (const auto& e : v.evidence) {
        ASSERT_FALSE(e.states.empty());
        EXPECT_EQ(e.states[0], result.graph->initial()[0]);
        for (std::size_t i = 0; i + 1 < e.states.size(); ++i) {
          const auto succ = result.graph->successors(e.states[i]);
          EXPECT_NE(std::find(succ.begin(), succ.end(), e.states[i + 1]), succ.end());
        }
        if (e.loop_start) {
          ASSERT_LT(*e.loop_start, e.states.size());
          const auto last = e.states.back();
          const auto succ = result.graph->successors(last);
          EXPECT_TRUE(result.graph->terminal(last) ||
                      std::find(succ.begin(), succ.end(), e.states[*e.loop_start]) != succ.end());
        }
      }
    }
  }
}

TEST(Ctl, UnknownAtomsAreLocatedErrors) {
  xt::GraphSystem g({{0}}, {{"p"}});
  auto props = xt::parse_props("AG nosuch; status == sleeping; EF (LABEL[p] + (1 < 2)) > 0");
  xpmc::model::Diagnostics d;
  EXPECT_FALSE(ex::PropertyChecker::bind(props.properties, g, d));
  ASSERT_EQ(d.error_count(), 3u) << xpmc::model::render(d, *props.file);
  EXPECT_EQ(d.all()[0].code, "property-unknown-name");
  EXPECT_EQ(d.all()[0].range.begin.column, 4u);
  EXPECT_EQ(d.all()[1].code, "property-status");
  EXPECT_EQ(d.all()[2].code, "property-type");
}

// Issue 20, item 1: property arithmetic is exact. In 64 bits, 2^63 - 1 + 1
// wrapped to -2^63 and made these invariants "hold"; their exact values
// decide them now, on states whose counts are 1 (state 0) and 2 (state 1).
TEST(Hardening, Item1_PropertyArithmeticDoesNotOverflow) {
  const std::pair<const char*, Verdict> cases[] = {
      {"invariant 9223372036854775807 + 1 < 0", Verdict::violated},
      {"invariant LABEL[*] + 9223372036854775806 < 0", Verdict::violated},
      {"invariant LABEL[*] + 9223372036854775806 <= 9223372036854775807", Verdict::violated},  // state 1: 2^63
      {"reachable LABEL[*] + 9223372036854775806 == 9223372036854775807", Verdict::holds},    // state 0
      {"invariant 0 - 9223372036854775807 - 1 < 0", Verdict::holds},                          // INT64_MIN
      {"invariant 0 - 9223372036854775807 - LABEL[*] < 0 - 9223372036854775807", Verdict::holds},
      {"invariant 0 - (0 - 9223372036854775807 - 1) > 9223372036854775807", Verdict::holds},  // -INT64_MIN
      {"invariant 9223372036854775807 + 9223372036854775807 - 9223372036854775807 == 9223372036854775807",
       Verdict::holds},
      {"invariant 9223372036854775807 + 9223372036854775807 + LABEL[*] > 9223372036854775807 + 9223372036854775807",
       Verdict::holds},
      {"9223372036854775807 + 9223372036854775807 + 9223372036854775807", Verdict::holds},  // a term means > 0
  };
  for (const auto& [property, expected] : cases) {
    xt::GraphSystem g({{1}, {0}}, {{"a"}, {"a", "b"}});
    EXPECT_EQ(verdict_of(g, property), expected) << property;
  }
}

// ---------------------------------------------------------------------------
// counts_fit and the count bound, on the growing colony (explorer_testing.hpp).

TEST(CountsFit, BoundExceededIsAViolationAboveTheLimitAndInconclusiveBelow) {
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem system(*r->compiled, xpmc::model::Mode::lulu);
  auto props = xt::parse_props("counts_fit(255); counts_fit(3); counts_fit(2000); no_error; invariant env[x] <= 3; "
                               "reachable env[x] == 3; reachable env[x] == 5000");
  ex::ExploreOptions o;
  o.count_bound = 255;
  auto c = xt::check(system, props, o);
  ASSERT_EQ(c.verdicts.size(), 7u);
  EXPECT_EQ(c.verdicts[0].verdict, Verdict::violated);  // the successor past 255 holds 256
  ASSERT_EQ(c.verdicts[0].evidence.size(), 1u);
  EXPECT_TRUE(c.verdicts[0].evidence[0].overflow.has_value());
  EXPECT_EQ(c.verdicts[0].evidence[0].states.size(), 512u);  // depth 512: 512 stored states then the overflow
  EXPECT_EQ(c.verdicts[1].verdict, Verdict::violated);  // a stored state holds 4
  EXPECT_FALSE(c.verdicts[1].evidence[0].overflow.has_value());
  EXPECT_EQ(c.verdicts[1].evidence[0].states.size(), 9u);  // (e,0) (x,0) ... (e,4): 8 steps
  EXPECT_EQ(c.verdicts[2].verdict, Verdict::inconclusive);
  EXPECT_EQ(c.verdicts[3].verdict, Verdict::inconclusive);  // no error among what was explored
  EXPECT_EQ(c.verdicts[4].verdict, Verdict::violated);
  EXPECT_EQ(c.verdicts[5].verdict, Verdict::holds);
  EXPECT_EQ(c.verdicts[6].verdict, Verdict::inconclusive);
}

}  // namespace
