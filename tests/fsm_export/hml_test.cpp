// Hennessy-Milner formulas: the simplifying constructors, size and depth,
// printing, evaluation (against a naive evaluator that follows the
// definitions state by state, on random LTSs and random formulas) and
// renaming between action tables.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "lts_testing.hpp"
#include "xpmc/fsm_export/hml.hpp"

namespace {

using namespace xpmc::fsm_export;
using xpmc::testing::make_lts;
using xpmc::testing::naive_graph;
using xpmc::testing::naive_holds;
using Op = Formula::Op;

const Formula T = Formula::truth();
const Formula F = Formula::falsity();

TEST(Formula, ConstructorsSimplify) {
  const Formula p = Formula::diamond(1, T), q = Formula::box(2, F);
  EXPECT_EQ(Formula::negate(Formula::negate(p)), p);
  EXPECT_EQ(Formula::negate(T), F);
  EXPECT_EQ(Formula::negate(F), T);
  EXPECT_EQ(Formula::all({}), T);
  EXPECT_EQ(Formula::any({}), F);
  EXPECT_EQ(Formula::all({p}), p);
  EXPECT_EQ(Formula::all({p, T, p}), p);
  EXPECT_EQ(Formula::all({p, F, q}), F);
  EXPECT_EQ(Formula::any({p, T}), T);
  EXPECT_EQ(Formula::any({F, q}), q);
  const Formula pq = Formula::all({p, q});
  ASSERT_EQ(pq.op, Op::conjunction);
  EXPECT_EQ(pq.args.size(), 2u);
  // nested conjunctions are flattened
  const Formula flat = Formula::all({pq, Formula::diamond(3, T), q});
  EXPECT_EQ(flat.op, Op::conjunction);
  EXPECT_EQ(flat.args.size(), 3u);
}

TEST(Formula, SizeAndDepth) {
  // <a>(<b>true && [c]<<d>>false)
  const Formula f = Formula::diamond(1, Formula::all({Formula::diamond(2, T), Formula::box(3, Formula::weak_diamond(4, F))}));
  EXPECT_EQ(formula_size(f), 7u);
  EXPECT_EQ(modal_depth(f), 3u);
  EXPECT_EQ(modal_depth(T), 0u);
  EXPECT_EQ(formula_size(T), 1u);
  const Formula u = Formula::until(Formula::diamond(1, T), kTau, Formula::negate(Formula::diamond(2, T)));
  EXPECT_EQ(formula_size(u), 6u);
  EXPECT_EQ(modal_depth(u), 2u);
}

ActionTable table() {
  ActionTable t;
  t.intern("a");
  t.intern("b");
  t.intern("c");
  t.intern("in(light=1)");
  t.intern("say \"hi\"");
  return t;
}

TEST(Formula, PrintsReadably) {
  const ActionTable t = table();
  const ActionId a = t.find("a"), b = t.find("b"), c = t.find("c");
  EXPECT_EQ(to_string(T, t), "true");
  EXPECT_EQ(to_string(Formula::diamond(a, Formula::all({Formula::diamond(b, T), Formula::diamond(c, T)})), t),
            "<a>(<b>true && <c>true)");
  EXPECT_EQ(to_string(Formula::negate(Formula::diamond(a, T)), t), "!<a>true");
  EXPECT_EQ(to_string(Formula::box(a, F), t), "[a]false");
  EXPECT_EQ(to_string(Formula::weak_diamond(a, Formula::weak_diamond(b, T)), t), "<<a>><<b>>true");
  EXPECT_EQ(to_string(Formula::weak_diamond(kTau, T), t), "<<tau>>true");
  EXPECT_EQ(to_string(Formula::until(T, kTau, Formula::diamond(b, T)), t), "true <tau> <b>true");
  EXPECT_EQ(to_string(Formula::until(Formula::all({Formula::diamond(a, T), Formula::diamond(b, T)}), c, T), t),
            "(<a>true && <b>true) <c> true");
  EXPECT_EQ(to_string(Formula::all({Formula::any({Formula::diamond(a, T), Formula::diamond(b, T)}), Formula::diamond(c, T)}), t),
            "(<a>true || <b>true) && <c>true");
  EXPECT_EQ(to_string(Formula::any({Formula::all({Formula::diamond(a, T), Formula::diamond(b, T)}), Formula::diamond(c, T)}), t),
            "(<a>true && <b>true) || <c>true");
  EXPECT_EQ(to_string(Formula::negate(Formula::all({Formula::diamond(a, T), Formula::diamond(b, T)})), t),
            "!(<a>true && <b>true)");
  EXPECT_EQ(to_string(Formula::diamond(t.find("in(light=1)"), T), t), "<\"in(light=1)\">true");
  EXPECT_EQ(to_string(Formula::box(t.find("say \"hi\""), T), t), "[\"say \\\"hi\\\"\"]true");
}

// s0 -a-> s1 -tau-> s2 -b-> s3, s0 -tau-> s4 -c-> s4, s2 -tau-> s5 (deadlock)
Lts sample() {
  return make_lts(6, 0, {{0, "a", 1}, {1, "tau", 2}, {2, "b", 3}, {0, "tau", 4}, {4, "c", 4}, {2, "tau", 5}});
}

std::vector<bool> bits(std::initializer_list<int> v) { return std::vector<bool>(v.begin(), v.end()); }

TEST(SatisfyingStates, FollowsEachOperator) {
  const Lts lts = sample();
  const ActionTable& t = lts.actions();
  const ActionId a = t.find("a"), b = t.find("b"), c = t.find("c");
  EXPECT_EQ(satisfying_states(lts, T), bits({1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(satisfying_states(lts, Formula::diamond(b, T)), bits({0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(satisfying_states(lts, Formula::box(b, F)), bits({1, 1, 0, 1, 1, 1}));
  EXPECT_EQ(satisfying_states(lts, Formula::weak_diamond(b, T)), bits({0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(satisfying_states(lts, Formula::weak_diamond(c, T)), bits({1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(satisfying_states(lts, Formula::weak_diamond(a, Formula::weak_diamond(b, T))), bits({1, 0, 0, 0, 0, 0}));
  // tau*: every state reaching the deadlock s5 by tau steps
  const Formula dead = Formula::negate(Formula::any({Formula::diamond(kTau, T), Formula::diamond(a, T),
                                                      Formula::diamond(b, T), Formula::diamond(c, T)}));
  EXPECT_EQ(satisfying_states(lts, dead), bits({0, 0, 0, 1, 0, 1}));
  EXPECT_EQ(satisfying_states(lts, Formula::weak_diamond(kTau, dead)), bits({0, 1, 1, 1, 0, 1}));
  // until: through states without c, tau steps then b
  const Formula no_c = Formula::negate(Formula::diamond(c, T));
  EXPECT_EQ(satisfying_states(lts, Formula::until(no_c, b, T)), bits({0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(satisfying_states(lts, Formula::until(Formula::negate(Formula::diamond(kTau, T)), b, T)), bits({0, 0, 0, 0, 0, 0}));
  // tau until: g where f led, or a tau step into g
  EXPECT_EQ(satisfying_states(lts, Formula::until(T, kTau, Formula::diamond(b, T))), bits({0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(satisfying_states(lts, Formula::until(Formula::diamond(a, T), kTau, Formula::diamond(c, T))),
            bits({1, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(holds(lts, 0, Formula::diamond(a, Formula::diamond(kTau, Formula::diamond(b, T)))));
  EXPECT_FALSE(holds(lts, 0, Formula::diamond(a, Formula::diamond(b, T))));
  EXPECT_THROW(holds(lts, 6, T), std::out_of_range);
}

Formula random_formula(std::mt19937& rng, int depth, ActionId actions) {
  const int kind = std::uniform_int_distribution<int>(0, depth == 0 ? 1 : 9)(rng);
  const ActionId a = std::uniform_int_distribution<ActionId>(0, actions - 1)(rng);
  if (kind == 0) return T;
  if (kind == 1) return F;
  Formula x = random_formula(rng, depth - 1, actions);
  switch (kind) {
    case 2: return Formula::negate(std::move(x));
    case 5: return Formula::diamond(a, std::move(x));
    case 6: return Formula::box(a, std::move(x));
    case 7: return Formula::weak_diamond(a, std::move(x));
    default: break;
  }
  Formula y = random_formula(rng, depth - 1, actions);
  switch (kind) {
    case 3: return Formula::all({std::move(x), std::move(y)});
    case 4: return Formula::any({std::move(x), std::move(y)});
    default: return Formula::until(std::move(x), a, std::move(y));
  }
}

// satisfying_states (all states at once) and holds (one state, on the fly)
// against the definitions.
TEST(SatisfyingStates, AgreesWithTheDefinitionsOnRandomLtss) {
  std::mt19937 rng(2024);
  xpmc::testing::RandomShape shape;
  shape.max_states = 12;
  shape.tau_percent = 35;
  shape.density = 2.0;
  int checked = 0;
  for (int i = 0; i < 150; ++i) {
    const Lts lts = xpmc::testing::random_lts(rng, shape);
    const auto g = naive_graph(lts);
    const auto actions = static_cast<ActionId>(lts.actions().size());
    for (int k = 0; k < 4; ++k) {
      const Formula f = random_formula(rng, 4, actions);
      const std::vector<bool> sat = satisfying_states(lts, f);
      ASSERT_EQ(sat.size(), lts.state_count());
      for (StateId s = 0; s < lts.state_count(); ++s) {
        const bool expected = naive_holds(g, s, f, lts.actions());
        ASSERT_EQ(sat[s], expected) << to_string(f, lts.actions()) << " in state " << s;
        ASSERT_EQ(holds(lts, s, f), expected) << to_string(f, lts.actions()) << " in state " << s;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(SatisfyingStates, RejectsMalformedFormulas) {
  const Lts lts = sample();
  Formula bad{Op::diamond, 1, {}};
  EXPECT_THROW(satisfying_states(lts, bad), std::invalid_argument);
  EXPECT_THROW(holds(lts, 0, bad), std::invalid_argument);
}

TEST(Holds, DecidesNearTheStartOfALongChain) {
  // a chain a tau a tau ... of 200000 states (holds only looks at the
  // first few, satisfying_states would go through all of them per operator)
  LtsBuilder builder;
  const ActionId a = builder.actions().intern("a");
  for (StateId s = 0; s + 1 < 200'000; ++s) builder.add_transition(s, s % 2 ? kTau : a, s + 1);
  const Lts chain = builder.build();
  EXPECT_TRUE(holds(chain, 0, Formula::diamond(a, Formula::diamond(kTau, T))));
  EXPECT_FALSE(holds(chain, 0, Formula::diamond(a, Formula::diamond(a, T))));
  EXPECT_TRUE(holds(chain, 0, Formula::weak_diamond(a, Formula::weak_diamond(a, T))));
  EXPECT_TRUE(holds(chain, 1, Formula::until(T, a, T)));
}

TEST(Translate, RenamesByNameAndSettlesMissingActions) {
  ActionTable from = table();
  ActionTable to;
  const ActionId b_to = to.intern("b");
  const ActionId a = from.find("a"), b = from.find("b");
  EXPECT_EQ(translate(Formula::diamond(b, T), from, to), Formula::diamond(b_to, T));
  EXPECT_EQ(translate(Formula::diamond(kTau, T), from, to), Formula::diamond(kTau, T));
  EXPECT_EQ(translate(Formula::diamond(a, T), from, to), F);
  EXPECT_EQ(translate(Formula::weak_diamond(a, T), from, to), F);
  EXPECT_EQ(translate(Formula::until(T, a, T), from, to), F);
  EXPECT_EQ(translate(Formula::box(a, F), from, to), T);
  EXPECT_EQ(translate(Formula::negate(Formula::diamond(a, T)), from, to), T);
  EXPECT_EQ(translate(Formula::all({Formula::diamond(b, T), Formula::box(a, F)}), from, to), Formula::diamond(b_to, T));
  // the meaning is kept: a formula and its translation hold in the same states
  const Lts lts = make_lts(2, 0, {{0, "b", 1}});
  const Formula f = Formula::all({Formula::diamond(b, Formula::box(a, F)), Formula::negate(Formula::diamond(a, T))});
  EXPECT_TRUE(holds(lts, 0, translate(f, from, lts.actions())));
}

}  // namespace
