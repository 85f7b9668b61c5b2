// FSMs under the explorer (semantics.md section 8 in the loop of section
// 7): the states explore() finds agree with a plain search over
// RobotLoop/SwarmLoop::expand, for the built-in segregation FSM alone, under
// scenarios, as the followers of a swarm, and in a swarm mixed with the
// segregation colony, where the two kinds of controller hear each other
// by object name; the FSM's atoms (state, event) and the checks on it.
#include <gtest/gtest.h>

#include "corpus.hpp"
#include "explorer_testing.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace kb = xpmc::kilobot;
namespace xt = xpmc::testing;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;
using xpmc::model::SourceFile;

kb::Scenario scenario_file(const std::string& name) {
  const std::string text = xt::read_text(xt::source_dir() / "examples" / "scenarios" / name);
  Diagnostics d;
  const SourceFile file(name, text);
  auto s = kb::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  return s ? *s : kb::Scenario{};
}

const kb::Fsm& segregation_fsm() {
  static const kb::Fsm fsm = *kb::builtin_fsm("segregation");
  return fsm;
}

TEST(FsmSystem, ExploreAgreesWithAPlainSearch) {
  for (const std::string scenario : {"", "only_red.toml", "always_near.toml"}) {
    const kb::Scenario s = scenario.empty() ? kb::Scenario{} : scenario_file(scenario);
    Diagnostics d;
    ex::RobotSystem system(kb::Controller{nullptr, &segregation_fsm()}, kb::builtin_profile(), Mode::lulu, s, d);
    if (scenario == "always_near.toml") {
      // a sensor the segregation FSM does not read: the scenario says so
      EXPECT_TRUE(d.has_errors());
      continue;
    }
    ASSERT_FALSE(d.has_errors()) << scenario;
    const auto r = ex::explore(system, {});
    kb::RobotLoop loop(kb::Controller{nullptr, &segregation_fsm()}, kb::builtin_profile(), Mode::lulu, s, d);
    const auto n = xt::naive(loop);
    EXPECT_EQ(r.statistics.states, n.states) << scenario;
    EXPECT_EQ(r.statistics.transitions, n.transitions) << scenario;
  }
}

TEST(FsmSystem, StatesAndEventsAsAtoms) {
  Diagnostics d;
  ex::RobotSystem system(kb::Controller{nullptr, &segregation_fsm()}, kb::builtin_profile(), Mode::lulu, {}, d);
  const auto props = xt::parse_props(
      "a: invariant state == RED_STOP -> led == red && motion == stop && sent[R] == 1;\n"
      "b: invariant state == INIT <-> event == none;\n"
      "c: invariant state == WHITE_MOVE_RAND -> led == white && motion != stop;\n"
      "d: reachable state == WHITE_MOVE_RAND && sent[G] == 1;\n"
      "e: invariant state == WHITE_MOVE_RAND -> AX state != WHITE_MOVE_RAND;\n"
      "f: reachable event == RECV_BLUE && state == GREEN_STOP;\n"
      "g: deadlock_free;\n");
  const auto c = xt::check(system, props);
  ASSERT_EQ(c.verdicts.size(), 7u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(c.verdicts[i].verdict, ex::Verdict::holds) << i;
  // an FSM in GREEN_STOP with the event RECV_BLUE would have gone to
  // WHITE_MOVE_RAND in that very tick: never there
  EXPECT_EQ(c.verdicts[5].verdict, ex::Verdict::violated);
  EXPECT_EQ(c.verdicts[6].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.result.statistics.states, 88u);
}

TEST(FsmSystem, ASwarmOfFsmsAndAMixedSwarm) {
  const auto runnable = xpmc::workload::load_file(xt::source_dir() / "examples" / "segregation.lulu");
  const kb::Scenario s = scenario_file("two_leaders.toml");
  const kb::Controller colony{runnable->compiled.get(), nullptr}, fsm{nullptr, &segregation_fsm()};
  for (const auto& controllers : {std::vector<kb::Controller>{fsm, fsm}, std::vector<kb::Controller>{colony, fsm},
                                  std::vector<kb::Controller>{fsm, colony}}) {
    Diagnostics d;
    ex::SwarmSystem system(controllers, kb::builtin_profile(), Mode::lulu, s, d);
    ASSERT_FALSE(d.has_errors());
    const auto r = ex::explore(system, {});
    kb::SwarmLoop loop(controllers, kb::builtin_profile(), Mode::lulu, s, d);
    const auto n = xt::naive(loop, 1u << 20);
    EXPECT_EQ(r.statistics.states, n.states);
    EXPECT_EQ(r.statistics.transitions, n.transitions);
  }
  // Robot 3 hears only the red leader; robot 4 hears red and green, and
  // (as the FSM) stops on whichever message was last, never moving
  // for long; as the colony, it moves.
  Diagnostics d;
  ex::SwarmSystem mixed({colony, fsm}, kb::builtin_profile(), Mode::lulu, s, d);
  const auto props = xt::parse_props(
      "lonely: invariant robot[3].led == off || robot[3].led == red;\n"
      "fsm_green: reachable robot[4].state == GREEN_STOP;\n"
      "fsm_white: reachable robot[4].state == WHITE_MOVE_RAND;\n"
      "colony_moves: reachable robot[3].motion != stop;\n");
  const auto c = xt::check(mixed, props);
  ASSERT_EQ(c.verdicts.size(), 4u);
  EXPECT_EQ(c.verdicts[0].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.verdicts[1].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.verdicts[2].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.verdicts[3].verdict, ex::Verdict::violated);
}

}  // namespace
