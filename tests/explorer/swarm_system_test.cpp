// Swarms and scenario-restricted robots under the explorer: the states and
// transitions explore() finds agree with a plain search over SwarmLoop /
// RobotLoop::expand and with the counts worked out by hand (the hand
// analyses are in tests/kilobot_abstraction/swarm_test.cpp and
// scenario_test.cpp, on the same colonies), and a swarm's atoms:
// robot[i].X, a leader's constants, `quiet` for every follower, and the
// names a swarm cannot resolve.
#include <iterator>
#include <set>

#include <gtest/gtest.h>

#include "explorer_testing.hpp"
#include "small_models.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace kb = xpmc::kilobot;
namespace xt = xpmc::testing;
using xt::naive;
using xt::Naive;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;
using xpmc::model::SourceFile;
using Words = std::vector<std::uint32_t>;
using namespace xpmc::testing;  // the small followers (small_models.hpp)

kb::Scenario scenario_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("swarm.toml", text);
  auto s = kb::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  return s ? *s : kb::Scenario{};
}

struct Swarm {
  std::vector<std::unique_ptr<xpmc::workload::Runnable>> colonies;
  kb::Scenario scenario;
  std::vector<const xpmc::model::CompiledModel*> models;
  std::unique_ptr<ex::SwarmSystem> system;
};

std::unique_ptr<Swarm> make(const std::vector<const char*>& followers, const std::string& scenario) {
  auto s = std::make_unique<Swarm>();
  for (const char* text : followers) {
    s->colonies.push_back(xpmc::workload::load_text("follower.lulu", text));
    s->models.push_back(s->colonies.back()->compiled.get());
  }
  s->scenario = scenario_of(scenario);
  Diagnostics d;
  s->system = std::make_unique<ex::SwarmSystem>(s->models, kb::builtin_profile(), Mode::lulu, s->scenario, d);
  EXPECT_FALSE(d.has_errors()) << d.all().front().message;
  return s;
}

ex::ExploreOptions small_bound() {
  ex::ExploreOptions o;
  o.count_bound = 4;  // nothing here counts past 1; keep the search small if something did
  return o;
}

TEST(SwarmSystem, ExploreAgreesWithAPlainSearchAndTheHandCounts) {
  struct Case {
    const char* what;
    std::vector<const char*> followers;
    std::string scenario;
    std::size_t states, transitions;
  };
  const std::string leader_follower = std::string(kLeaderR) + kFollower;
  const Case cases[] = {
      // each follower A or B: 4 states, 4 successors each
      {"1 leader, 2 followers", {kReceiver, kReceiver}, "links = [[0, 1], [0, 2]]\n" + leader_follower + kFollower, 4,
       16},
      // (A, A) -> (B, B) -> (B, B)
      {"1 leader, 2 followers, always", {kReceiver, kReceiver},
       "hearing = \"always\"\nlinks = [[0, 1], [0, 2]]\n" + leader_follower + kFollower, 2, 2},
      // T0 -> T1 -> T2 <-> T3 (each of T2, T3 to both)
      {"a follower hears a follower", {kBeacon, kReceiver},
       std::string("links = [[0, 1]]\n") + kFollower + kFollower, 4, 6},
      // (A|B) x (stop|straight) x (up|down) but (B, straight, down)
      {"a movable link", {kMover}, "movable_links = [[0, 1]]\n" + leader_follower, 7, 16},
      // T0 -> T0 | T1 -> T2 -> T2
      {"changed-only", {kHoarder}, "delivery = \"changed-only\"\nlinks = [[0, 1]]\n" + leader_follower, 3, 4},
      // the beacon's R (code 1, remembered as 2) counts once: T0 -> T1 -> T2 (sending) -> T3 (R arrived,
      // in_global_env R 1) -> T4 (R 1, nothing arrived) -> T4
      {"a follower's message, changed-only", {kBeacon, kHoarder},
       std::string("hearing = \"always\"\ndelivery = \"changed-only\"\nlinks = [[0, 1]]\n") + kFollower + kFollower, 5,
       5},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    auto s = make(c.followers, c.scenario);
    auto props = xt::parse_props("no_error; deadlock_free; counts_fit(1)");
    auto checked = xt::check(*s->system, props, small_bound());
    ASSERT_TRUE(checked.result.complete());
    EXPECT_EQ(checked.result.statistics.states, c.states);
    EXPECT_EQ(checked.result.statistics.transitions, c.transitions);
    for (const auto& v : checked.verdicts) {
      EXPECT_EQ(v.verdict, ex::Verdict::holds) << v.property->text << ": " << v.message;
    }
    // a loop of its own, so that the system's successors are not disturbed
    Diagnostics d;
    kb::SwarmLoop loop(s->models, kb::builtin_profile(), Mode::lulu, s->scenario, d);
    const Naive n = naive(loop);
    EXPECT_EQ(n.states, c.states);
    EXPECT_EQ(n.transitions, c.transitions);
    // the same states: every state of the plain search is in the graph
    for (const auto& w : n.all) EXPECT_NE(checked.result.graph->find(w), ex::StateStore::kNone);
  }
}

TEST(SwarmSystem, EveryReceptionGrowsTheEnvironmentToTheCountBound) {
  // kHoarder hearing the leader every tick: in_global_env R is t after t
  // ticks, so with count bound 4 the search stores 5 states (R 0 to 4) and
  // finds the sixth past the bound.
  auto s = make({kHoarder}, std::string("hearing = \"always\"\nlinks = [[0, 1]]\n") + kLeaderR + kFollower);
  auto props = xt::parse_props("counts_fit(3)");
  auto c = xt::check(*s->system, props, small_bound());
  EXPECT_FALSE(c.result.complete());
  EXPECT_FALSE(c.result.internal_error.has_value());  // past the bound, not outside a domain
  ASSERT_FALSE(c.result.overflows.empty());
  EXPECT_EQ(c.result.statistics.states, 5u);
  EXPECT_EQ(c.verdicts[0].verdict, ex::Verdict::violated);  // a count of 4 is stored
}

// Leader 0 (blue LED, sends R) and follower 1 (kRedReceiver): the follower
// starts with its LED off, then red for ever: (A, off) -> (A, red) | (B,
// red), and each of those to both: 3 states.
TEST(SwarmSystem, RobotAtomsResolveAndCheck) {
  auto s = make({kRedReceiver}, std::string("links = [[0, 1]]\n") + kLeaderR + kFollower);
  auto props = xt::parse_props(
      "reachable robot[1].led == red;"
      "reachable robot[1].led == off;"
      "invariant robot[1].led == red;"
      "invariant robot[0].led == blue;"
      "reachable robot[0].led == red;"
      "invariant robot[0].motion == stop && robot[0].sent[R] == 1 && robot[0].quiet;"
      "invariant robot[1].recv[R] == robot[1].r[R];"
      "reachable robot[1].r[R] > 0;"
      "AG (robot[1].led == red -> AG robot[1].led == red)");
  auto c = xt::check(*s->system, props, small_bound());
  ASSERT_TRUE(c.result.complete());
  EXPECT_EQ(c.result.statistics.states, 3u);
  const ex::Verdict want[] = {ex::Verdict::holds,    ex::Verdict::holds, ex::Verdict::violated,
                              ex::Verdict::holds,    ex::Verdict::violated, ex::Verdict::holds,
                              ex::Verdict::holds,    ex::Verdict::holds, ex::Verdict::holds};
  ASSERT_EQ(c.verdicts.size(), std::size(want));
  for (std::size_t i = 0; i < c.verdicts.size(); ++i) {
    EXPECT_EQ(c.verdicts[i].verdict, want[i]) << c.verdicts[i].property->text << ": " << c.verdicts[i].message;
  }
  // the counterexample to robot[1].led == red for ever is the initial state
  ASSERT_EQ(c.verdicts[2].evidence.size(), 1u);
  EXPECT_EQ(c.verdicts[2].evidence[0].states.size(), 1u);
}

TEST(SwarmSystem, NamesASwarmCannotResolveAreLocatedErrors) {
  auto s = make({kRedReceiver}, std::string("links = [[0, 1]]\n") + kLeaderR + kFollower);
  struct Case {
    const char* text;
    std::uint32_t column;
    const char* says;
  };
  const Case cases[] = {
      {"reachable led == red", 11, "in a swarm, name the robot: robot[i].led (robots 0 to 1)"},
      {"reachable robot[9].led == red", 11, "there is no robot 9: the swarm has robots 0 to 1"},
      {"reachable robot[2].motion == stop", 11, "there is no robot 2"},
      {"invariant robot[0].r[R] == 0", 11, "robot 0 is a leader: it has only led, motion, quiet and sent[X]"},
      {"invariant robot[1].nothing[R] == 0", 11, ""},  // the follower's own resolution: no such agent
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const SourceFile file("test.props", c.text);
    Diagnostics pd;
    const auto properties = ex::parse_properties(file, pd);
    ASSERT_FALSE(pd.has_errors()) << xpmc::model::render(pd, file);
    Diagnostics d;
    EXPECT_FALSE(ex::PropertyChecker::bind(properties, *s->system, d));
    // (where the left side does not resolve, the checker also tries `red`
    // as a name: a second error, after the first)
    ASSERT_GE(d.error_count(), 1u) << xpmc::model::render(d, file);
    const auto& e = d.all()[0];
    if (*c.says) {
      EXPECT_EQ(e.code, "property-unknown-name");
      EXPECT_NE(e.message.find(c.says), std::string::npos) << e.message;
    }
    EXPECT_EQ(e.range.begin.line, 1u);
    EXPECT_EQ(e.range.begin.column, c.column) << xpmc::model::render(d, file);
  }
}

// 1 leader, 2 receivers, hearing sometimes: a receiver is quiet in A (a
// tick without messages leaves r at {e, e}) and not in B (it drops its R).
// `quiet` holds where both are: in (A, A) only, one of the 4 states.
TEST(SwarmSystem, QuietIsEveryFollowerQuiet) {
  auto s = make({kReceiver, kReceiver}, std::string("links = [[0, 1], [0, 2]]\n") + kLeaderR + kFollower + kFollower);
  auto props = xt::parse_props(
      "invariant quiet -> robot[1].quiet && robot[2].quiet;"
      "invariant robot[1].quiet && robot[2].quiet -> quiet;"
      "reachable quiet;"
      "reachable !quiet && robot[1].quiet;"
      "reachable !quiet && robot[2].quiet;"
      "invariant robot[0].quiet;"
      "invariant quiet -> robot[1].r[R] == 0 && robot[2].r[R] == 0;"
      "invariant robot[1].r[R] == 0 && robot[2].r[R] == 0 -> quiet");
  auto c = xt::check(*s->system, props, small_bound());
  ASSERT_TRUE(c.result.complete());
  EXPECT_EQ(c.result.statistics.states, 4u);
  for (const auto& v : c.verdicts) {
    EXPECT_EQ(v.verdict, ex::Verdict::holds) << v.property->text << ": " << v.message;
  }
  // the atom itself, against each follower's loop, on every state
  ex::Expr quiet;
  quiet.op = ex::Op::name;
  quiet.text = "quiet";
  Diagnostics d;
  const auto term = s->system->resolve(quiet, d);
  ASSERT_TRUE(term);
  Diagnostics ld;
  kb::SwarmLoop loop(s->models, kb::builtin_profile(), Mode::lulu, s->scenario, ld);
  const Naive n = naive(loop);
  std::size_t quiet_states = 0;
  for (const auto& w : n.all) {
    const bool both = loop.loop(0).quiet(loop.robot_state(w, 0)) && loop.loop(1).quiet(loop.robot_state(w, 1));
    EXPECT_EQ(term->value(w), both ? 1 : 0) << loop.state_text(w);
    quiet_states += both ? 1 : 0;
  }
  EXPECT_EQ(quiet_states, 1u);
}

// ---------------------------------------------------------------------------
// One robot under a scenario (tests/kilobot_abstraction/scenario_test.cpp
// works these counts out by hand).

// r takes R, g takes G, each dropping what it held: the robot state is the
// set that arrived in the last tick.
constexpr const char* kTwo = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, G};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r, g};
        r = ({e, e}; < e<I=>R / e->e, e->e >, < e<I=>R / e->e, R->e >);
        g = ({e, e}; < e<I=>G / e->e, e->e >, < e<I=>G / e->e, G->e >);
    };
}
)";

// d_all is answered S_all or B_all, noted as s or b, then asked again.
constexpr const char* kSense = R"(pi = {
    A = {d_all, S_all, B_all, s, b};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {msg_distance};
        msg_distance = ({d_all}; < S_all->s >, < B_all->b >, < s->d_all >, < b->d_all >);
}
)";

TEST(ScenarioRobotSystem, ExploreAgreesWithAPlainSearchAndTheHandCounts) {
  struct Case {
    const char* colony;
    const char* scenario;
    std::size_t states, transitions;
  };
  const Case cases[] = {
      {kTwo, "", 4, 16},                                             // free
      {kTwo, "messages = [[], [\"R\"]]\n", 2, 4},                     // G never arrives
      {kTwo, "rate = { at_most = 1, per = 3 }\n", 5, 8},              // a message tick, then two without
      {kTwo, "then = \"free\"\n[[tick]]\nmessages = [\"R\"]\n[[tick]]\nmessages = [\"G\"]\n[[tick]]\n", 7, 19},
      {kTwo, "then = \"repeat\"\n[[tick]]\nmessages = [\"R\"]\n[[tick]]\nmessages = [\"G\"]\n[[tick]]\n", 3, 3},
      {kTwo, "then = \"silent\"\n[[tick]]\nmessages = [\"R\"]\n[[tick]]\nmessages = [\"G\"]\n[[tick]]\n", 4, 4},
      {kTwo, "slow = true\n", 4, 7},                                  // messages only into the quiet state
      {kSense, "", 3, 4},
      {kSense, "[answers]\nd_all = [\"S_all\"]\n", 2, 2},
      {kSense, "slow = true\n", 5, 6},                                // the first answer for ever
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.scenario);
    auto r = xpmc::workload::load_text("robot.lulu", c.colony);
    const kb::Scenario scenario = scenario_of(c.scenario);
    Diagnostics d;
    ex::RobotSystem system(*r->compiled, kb::builtin_profile(), Mode::lulu, scenario, d);
    ASSERT_FALSE(d.has_errors()) << d.all().front().message;
    auto props = xt::parse_props("no_error; deadlock_free; counts_fit(1)");
    auto checked = xt::check(system, props, small_bound());
    ASSERT_TRUE(checked.result.complete());
    EXPECT_EQ(checked.result.statistics.states, c.states);
    EXPECT_EQ(checked.result.statistics.transitions, c.transitions);
    for (const auto& v : checked.verdicts) {
      EXPECT_EQ(v.verdict, ex::Verdict::holds) << v.property->text << ": " << v.message;
    }
    Diagnostics ld;
    kb::RobotLoop loop(*r->compiled, kb::builtin_profile(), Mode::lulu, scenario, ld);
    const Naive n = naive(loop);
    EXPECT_EQ(n.states, c.states);
    EXPECT_EQ(n.transitions, c.transitions);
    for (const auto& w : n.all) EXPECT_NE(checked.result.graph->find(w), ex::StateStore::kNone);
  }
}

TEST(ScenarioRobotSystem, ScenarioProblemsGoToTheDiagnostics) {
  auto r = xpmc::workload::load_text("robot.lulu", kTwo);
  const kb::Scenario scenario = scenario_of("\nmessages = [[\"B\"]]\n");
  Diagnostics d;
  ex::RobotSystem system(*r->compiled, kb::builtin_profile(), Mode::lulu, scenario, d);
  ASSERT_EQ(d.error_count(), 1u);  // reported once, not again by the system's second loop
  EXPECT_EQ(d.all()[0].code, "scenario-object");
  EXPECT_EQ(d.all()[0].range.begin.line, 2u);
}

}  // namespace
