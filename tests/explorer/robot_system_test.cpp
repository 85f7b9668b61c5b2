// The robot's closed loop under the explorer: its states and edges agree
// with a plain search over RobotLoop::expand, the robot's atoms (led,
// motion, recv[X], sent[X]) resolve and check, and messages that keep
// arriving are found to overflow the firmware's counts.
#include <set>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "explorer_testing.hpp"
#include "xpmc/explorer/robot_system.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace kb = xpmc::kilobot;
namespace xt = xpmc::testing;
using xpmc::model::Mode;

// msg_distance asks the distance sensor (d_all) and asks again whatever the
// answer; motion alternates between stop and straight. Finite: 2 answers x
// 2 motions x what the outputs show.
constexpr const char* kSense = R"(pi = {
    A = {d_all, S_all, B_all, m_0, m_S};
    e = e;
    f = f;
    n = 2;
    env = {};
    B = {msg_distance, motion};
        msg_distance = ({d_all, e}; < S_all->d_all, e->e >, < B_all->d_all, e->e >);
        motion = ({m_0, e}; < m_0->m_S, e->e >, < m_S->m_0, e->e >);
}
)";

// command shows a colour received: R -> c_R -> led_rgb.
constexpr const char* kShow = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {r};
    r = {
        A = {R, G, c_R, c_G, END};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {command, led_rgb};
        command = ({e, e};
            < e<I=>R, e->e >,
            < e<I=>G, e->e >,
            < e->e, e->e >,
            < R->c_R, e->e >,
            < G->c_G, e->e >,
            < c_R<->e, e->END >,
            < c_G<->e, e->END >,
            < END<=O>e, e->e >);
        led_rgb = ({e, e};
            < e<->c_R, e->e >,
            < e<->c_G, e->e >,
            < c_R->e, e->e >,
            < c_G->e, e->e >);
    };
}
)";

std::size_t naive_states(kb::RobotLoop& loop, std::size_t cap) {
  std::set<std::vector<std::uint32_t>> seen{loop.initial()};
  std::vector<std::vector<std::uint32_t>> queue{loop.initial()};
  for (std::size_t i = 0; i < queue.size() && seen.size() <= cap; ++i) {
    const auto state = queue[i];
    loop.expand(state);
    std::vector<std::vector<std::uint32_t>> next;
    for (std::size_t k = 0; k < loop.successor_count(); ++k) next.emplace_back(loop.successor(k).begin(), loop.successor(k).end());
    for (auto& n : next) {
      if (seen.insert(n).second) queue.push_back(std::move(n));
    }
  }
  return seen.size();
}

TEST(RobotSystem, ASensingRobotAgreesWithAPlainSearch) {
  auto r = xpmc::workload::load_text("sense.lulu", kSense);
  ex::RobotSystem system(*r->compiled, kb::builtin_profile(), Mode::lulu);
  auto props = xt::parse_props(
      "no_error; deadlock_free; counts_fit(255);"
      "reachable motion == straight; reachable motion == stop && motion[m_0] > 0;"
      "invariant led == off;"
      "AG (motion == straight -> EF motion == stop);"
      "AG EF msg_distance[d_all] > 0");
  auto c = xt::check(system, props);
  ASSERT_TRUE(c.result.complete());
  kb::RobotLoop loop(*r->compiled, kb::builtin_profile(), Mode::lulu);
  EXPECT_EQ(c.result.statistics.states, naive_states(loop, 100000));
  for (const auto& v : c.verdicts) {
    EXPECT_EQ(v.verdict, ex::Verdict::holds) << v.property->text << ": " << v.message;
  }
}

TEST(RobotSystem, MessagesThatKeepArrivingOverflowTheFirmwareCounts) {
  auto r = xpmc::workload::load_text("show.lulu", kShow);
  ex::RobotSystem system(*r->compiled, kb::builtin_profile(), Mode::lulu);
  auto props = xt::parse_props(
      "no_error; counts_fit(6);"
      "reachable led == red; reachable led == green;"
      "invariant !(led_rgb[c_R] > 0 && led_rgb[c_G] > 0) || led == red || led == green;"
      "reachable recv[R] && recv[G];"
      "reachable sent[*] > 0");
  ASSERT_TRUE(props.properties.size() == 7);
  {
    xpmc::model::Diagnostics d;
    auto checker = ex::PropertyChecker::bind(props.properties, system, d);
    // nothing is ever sent but END: sent[*] matches no object
    ASSERT_FALSE(checker);
    ASSERT_EQ(d.error_count(), 1u);
    EXPECT_EQ(d.all()[0].code, "property-unknown-object");
  }
  props.properties.pop_back();
  ex::ExploreOptions o;
  o.count_bound = 6;  // 255 gives the same verdicts, but takes minutes under the sanitizers
  auto c = xt::check(system, props, o);
  EXPECT_FALSE(c.result.complete());
  ASSERT_FALSE(c.result.overflows.empty());  // in_global_env grows while command idles
  EXPECT_EQ(c.verdicts[0].verdict, ex::Verdict::inconclusive);
  EXPECT_EQ(c.verdicts[1].verdict, ex::Verdict::violated);  // the trace to a count of 7
  ASSERT_EQ(c.verdicts[1].evidence.size(), 1u);
  EXPECT_TRUE(c.verdicts[1].evidence[0].overflow.has_value());
  EXPECT_EQ(c.verdicts[2].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.verdicts[3].verdict, ex::Verdict::holds);
  EXPECT_EQ(c.verdicts[5].verdict, ex::Verdict::holds);
  // the shortest way to a red LED: R arrives, taken, R -> c_R, c_R to env, led takes it: 4 ticks
  ASSERT_EQ(c.verdicts[2].evidence.size(), 1u);
  EXPECT_EQ(c.verdicts[2].evidence[0].states.size(), 5u);
}

TEST(RobotSystem, CorpusKilobotColoniesRunInTheirLoop) {
  XPMC_REQUIRE_CORPUS();
  // Without its loop the dispersion colony halts after 2 steps (nothing
  // answers d_all); in the loop the input module answers, and within the
  // first 20 000 states it moves straight and turns, and neither halts nor
  // errs.
  auto r = xpmc::workload::load_file(xt::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu");
  ex::RobotSystem system(*r->compiled, kb::builtin_profile(), Mode::lulu);
  auto props = xt::parse_props("no_error; deadlock_free; reachable motion == straight; reachable motion == left");
  ex::ExploreOptions o;
  o.max_states = 20000;
  auto c = xt::check(system, props, o);
  ASSERT_EQ(c.verdicts.size(), 4u);
  EXPECT_NE(c.verdicts[0].verdict, ex::Verdict::violated) << c.verdicts[0].message;
  EXPECT_NE(c.verdicts[1].verdict, ex::Verdict::violated) << c.verdicts[1].message;
  EXPECT_EQ(c.verdicts[2].verdict, ex::Verdict::holds) << c.verdicts[2].message;
  EXPECT_EQ(c.verdicts[3].verdict, ex::Verdict::holds) << c.verdicts[3].message;
}

}  // namespace
