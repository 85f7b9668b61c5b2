// A small swarm of robots in their control loops (swarm.hpp): leaders
// broadcasting for ever, followers hearing them and each other over links,
// every way of hearing ("sometimes") or all of them ("always"), a repeated
// message counted once (changed-only delivery) or at every reception,
// movable links, and followers that halt or err. Every count below is
// worked out by hand on colonies small enough to list their states.
#include <algorithm>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "workload.hpp"
#include "small_models.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"

namespace {

namespace kb = xpmc::kilobot;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;
using xpmc::model::SourceFile;
using xpmc::model::StepStatus;
using Words = std::vector<std::uint32_t>;
// the small followers, counted by hand in small_models.hpp's comments
using xpmc::testing::kBeacon;
using xpmc::testing::kFollower;
using xpmc::testing::kHoarder;
using xpmc::testing::kLeaderR;
using xpmc::testing::kMover;
using xpmc::testing::kReceiver;

// Halts in its second tick: a -> b, and b has no program.
constexpr const char* kHalter = R"(pi = {
    A = {a, b};
    e = e;
    f = f;
    n = 2;
    env = {};
    B = {h};
        h = ({a, e}; < a->b, e->e >);
}
)";

// Errs in its first tick: p and q both take the one x of env.
constexpr const char* kRace = R"(pi = {
    A = {x};
    e = e;
    f = f;
    n = 1;
    env = {x};
    B = {p, q};
        p = ({e}; < e<->x >);
        q = ({e}; < e<->x >);
}
)";

kb::Scenario scenario_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("swarm.toml", text);
  auto s = kb::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  return s ? *s : kb::Scenario{};
}

struct Swarm {
  std::vector<std::unique_ptr<xpmc::workload::Runnable>> colonies;
  std::unique_ptr<kb::SwarmLoop> loop;
  Diagnostics diagnostics;
};

// followers[k]: the colony of follower k.
std::unique_ptr<Swarm> make(const std::vector<const char*>& followers, const std::string& scenario,
                            const kb::Profile& profile = kb::builtin_profile()) {
  auto s = std::make_unique<Swarm>();
  std::vector<const xpmc::model::CompiledModel*> models;
  for (const char* text : followers) {
    s->colonies.push_back(xpmc::workload::load_text("follower.lulu", text));
    models.push_back(s->colonies.back()->compiled.get());
  }
  s->loop = std::make_unique<kb::SwarmLoop>(models, profile, Mode::lulu, scenario_of(scenario), s->diagnostics);
  EXPECT_FALSE(s->diagnostics.has_errors()) << s->diagnostics.all().front().message;
  return s;
}

// A plain breadth-first search over SwarmLoop::expand.
struct Edge {
  Words to;
  kb::SwarmRecord record;
};
struct Reach {
  std::vector<Words> states;
  std::vector<std::vector<Edge>> edges;
  std::vector<StepStatus> status;
  std::size_t transitions = 0;
  std::size_t index(const Words& w) const {
    return static_cast<std::size_t>(std::find(states.begin(), states.end(), w) - states.begin());
  }
};
Reach reach(kb::SwarmLoop& loop, std::size_t cap = 10000) {
  Reach r;
  std::map<Words, std::size_t> index{{loop.initial(), 0}};
  r.states.push_back(loop.initial());
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const Words state = r.states[i];
    r.status.push_back(loop.expand(state));
    std::vector<Edge> out;
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      out.push_back({Words(loop.successor(k).begin(), loop.successor(k).end()), loop.successor_record(k)});
    }
    r.transitions += out.size();
    for (const auto& e : out) {
      if (index.emplace(e.to, r.states.size()).second) r.states.push_back(e.to);
    }
    r.edges.push_back(std::move(out));
    if (r.states.size() > cap) {
      ADD_FAILURE() << "more than " << cap << " states";
      break;
    }
  }
  return r;
}

std::vector<std::size_t> successor_counts(const Reach& r) {
  std::vector<std::size_t> n;
  for (const auto& e : r.edges) n.push_back(e.size());
  return n;
}

// The count of `object` held by `agent` of follower k in a swarm state.
std::uint32_t held(const kb::SwarmLoop& swarm, const Words& state, std::size_t k, std::uint32_t agent,
                   const char* object) {
  const auto& m = swarm.loop(k).model();
  const auto s = swarm.robot_state(state, k);
  const auto& a = m.agents()[agent];
  return static_cast<std::uint32_t>(std::count(s.begin() + a.first_slot, s.begin() + a.first_slot + a.capacity,
                                               *m.find_object(object)));
}

std::uint32_t in_env(const kb::SwarmLoop& swarm, const Words& state, std::size_t k, const char* object) {
  const auto& m = swarm.loop(k).model();
  return swarm.robot_state(state, k)[m.env_word(m.in_global_env(), *m.find_object(object))];
}

TEST(Swarm, OneLeaderOneFollowerHearingSometimes) {
  auto s = make({kReceiver}, std::string("links = [[0, 1]]\n") + kLeaderR + kFollower);
  auto& swarm = *s->loop;
  EXPECT_EQ(swarm.robot_count(), 2u);
  EXPECT_EQ(swarm.follower_count(), 1u);
  EXPECT_EQ(swarm.follower_of(0), -1);
  EXPECT_EQ(swarm.follower_of(1), 0);
  EXPECT_EQ(swarm.robot_of(0), 1u);
  EXPECT_EQ(swarm.offset(0), 0u);
  // a fixed link, every reception counts: no link memory
  EXPECT_EQ(swarm.word_count(), swarm.loop(0).word_count());
  EXPECT_EQ(swarm.up_word(0), kb::RobotLoop::kNoWord);
  EXPECT_EQ(swarm.last_word(0), kb::RobotLoop::kNoWord);
  // A and B, each: the leader's R heard (-> B) or not (-> A)
  const Reach r = reach(swarm);
  ASSERT_EQ(r.states.size(), 2u);
  EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{2, 2}));
  for (std::size_t i = 0; i < 2; ++i) {
    for (const auto& e : r.edges[i]) {
      const bool heard = held(swarm, e.to, 0, 0, "R") == 1;
      EXPECT_EQ(e.record.heard, heard ? std::vector<std::uint32_t>{0} : std::vector<std::uint32_t>{});
      ASSERT_EQ(e.record.ticks.size(), 1u);
      EXPECT_EQ(e.record.ticks[0].input.received.size(), heard ? 1u : 0u);
    }
  }
}

TEST(Swarm, OneLeaderOneFollowerHearingAlways) {
  auto s = make({kReceiver}, std::string("hearing = \"always\"\nlinks = [[0, 1]]\n") + kLeaderR + kFollower);
  auto& swarm = *s->loop;
  // A -> B -> B: every tick the R is heard
  const Reach r = reach(swarm);
  ASSERT_EQ(r.states.size(), 2u);
  EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{1, 1}));
  EXPECT_EQ(held(swarm, r.states[0], 0, 0, "R"), 0u);
  EXPECT_EQ(held(swarm, r.states[1], 0, 0, "R"), 1u);
  EXPECT_EQ(r.edges[1][0].to, r.states[1]);
}

TEST(Swarm, OneLeaderTwoFollowers) {
  const std::string tail = std::string(kLeaderR) + kFollower + kFollower;
  {
    // each follower independently A or B: 4 states, each with 2 x 2 successors
    auto s = make({kReceiver, kReceiver}, "links = [[0, 1], [0, 2]]\n" + tail);
    auto& swarm = *s->loop;
    EXPECT_EQ(swarm.follower_count(), 2u);
    EXPECT_EQ(swarm.robot_of(1), 2u);
    EXPECT_EQ(swarm.offset(1), swarm.loop(0).word_count());
    EXPECT_EQ(swarm.word_count(), swarm.loop(0).word_count() + swarm.loop(1).word_count());
    const Reach r = reach(swarm);
    EXPECT_EQ(r.states.size(), 4u);
    EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{4, 4, 4, 4}));
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (const auto& st : r.states) pairs.emplace(held(swarm, st, 0, 0, "R"), held(swarm, st, 1, 0, "R"));
    EXPECT_EQ(pairs.size(), 4u);
  }
  {
    // both hear it every tick: (A, A) -> (B, B) -> (B, B)
    auto s = make({kReceiver, kReceiver}, "hearing = \"always\"\nlinks = [[0, 1], [0, 2]]\n" + tail);
    const Reach r = reach(*s->loop);
    ASSERT_EQ(r.states.size(), 2u);
    EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{1, 1}));
    ASSERT_EQ(r.edges[0][0].record.heard.size(), 2u);  // both links carried the message
  }
  {
    // only robot 1 is linked: robot 2 hears nothing and stays A
    auto s = make({kReceiver, kReceiver}, "links = [[0, 1]]\n" + tail);
    const Reach r = reach(*s->loop);
    EXPECT_EQ(r.states.size(), 2u);
    for (const auto& st : r.states) EXPECT_EQ(held(*s->loop, st, 1, 0, "R"), 0u);
  }
}

// Robot 0 is the beacon, robot 1 a receiver hearing it. The receiver
// hears the message of the state before the tick, and the beacon sends
// nothing until its second tick is over:
//   T0 (S0, A) -> T1 (S1, A) -> T2 (S2, A) -> T3 (S2, B)
// hearing always: T3 -> T3; sometimes: T2 and T3 each -> T2 | T3.
TEST(Swarm, AFollowerHearsAnotherFollower) {
  const std::string robots = std::string(kFollower) + kFollower;
  for (const bool always : {true, false}) {
    SCOPED_TRACE(always ? "always" : "sometimes");
    auto s = make({kBeacon, kReceiver},
                  std::string(always ? "hearing = \"always\"\n" : "") + "links = [[0, 1]]\n" + robots);
    auto& swarm = *s->loop;
    const auto& beacon = swarm.loop(0);
    ASSERT_EQ(beacon.sendable().size(), 1u);
    const Reach r = reach(swarm);
    ASSERT_EQ(r.states.size(), 4u);
    EXPECT_EQ(successor_counts(r), always ? (std::vector<std::size_t>{1, 1, 1, 1})
                                          : (std::vector<std::size_t>{1, 1, 2, 2}));
    for (std::size_t i = 0; i < r.states.size(); ++i) {
      const bool sending = swarm.robot_state(r.states[i], 0)[beacon.sent_word(0)] != 0;
      EXPECT_EQ(sending, i >= 2) << swarm.state_text(r.states[i]);
      for (const auto& e : r.edges[i]) {
        // R is heard only from a state in which the beacon sends it
        if (!e.record.heard.empty()) {
          EXPECT_TRUE(sending);
        }
        EXPECT_EQ(held(swarm, e.to, 1, 0, "R"), e.record.heard.empty() ? 0u : 1u);
      }
    }
    EXPECT_EQ(held(swarm, r.states[3], 1, 0, "R"), 1u);
    EXPECT_NE(swarm.state_text(r.states[3]).find("robot 1: "), std::string::npos) << swarm.state_text(r.states[3]);
  }
}

// Two leaders sending R to one hoarder: two messages carrying R add two.
// Hearing sometimes, each tick brings 0, 1 (over either link: the same
// state) or 2 more R: 3 successors per state.
TEST(Swarm, EveryMessageHeardAddsItsObjects) {
  const std::string robots = std::string(kLeaderR) + kLeaderR + kFollower;
  {
    auto s = make({kHoarder}, "hearing = \"always\"\nlinks = [[0, 2], [1, 2]]\n" + robots);
    auto& swarm = *s->loop;
    ASSERT_EQ(swarm.expand(swarm.initial()), StepStatus::finished);
    ASSERT_EQ(swarm.successor_count(), 1u);
    const Words next(swarm.successor(0).begin(), swarm.successor(0).end());
    EXPECT_EQ(in_env(swarm, next, 0, "R"), 2u);
    EXPECT_EQ(swarm.successor_record(0).heard, (std::vector<std::uint32_t>{0, 1}));
    const auto& loop = swarm.loop(0);
    EXPECT_EQ(swarm.robot_state(next, 0)[loop.received_word(0)], 1u);  // R arrived (a flag, not a count)
  }
  {
    auto s = make({kHoarder}, "links = [[0, 2], [1, 2]]\n" + robots);
    auto& swarm = *s->loop;
    ASSERT_EQ(swarm.expand(swarm.initial()), StepStatus::finished);
    std::set<std::uint32_t> counts;
    for (std::size_t i = 0; i < swarm.successor_count(); ++i) {
      counts.insert(in_env(swarm, Words(swarm.successor(i).begin(), swarm.successor(i).end()), 0, "R"));
    }
    EXPECT_EQ(swarm.successor_count(), 3u);
    EXPECT_EQ(counts, (std::set<std::uint32_t>{0, 1, 2}));
  }
}

// kHoarder keeps what arrives. Hearing the leader every tick:
//   every-reception: in_global_env R is t after t ticks (one successor each);
//   changed-only: the leader's message counts the first time only:
//     T0 (R 0, never heard) -> T1 (R 1, arrived, heard) -> T2 (R 1) -> T2.
TEST(Swarm, ChangedOnlyDeliveryCountsARepeatedMessageOnce) {
  const std::string robots = std::string(kLeaderR) + kFollower;
  {
    auto s = make({kHoarder}, "hearing = \"always\"\nlinks = [[0, 1]]\n" + robots);
    auto& swarm = *s->loop;
    Words state = swarm.initial();
    for (std::uint32_t t = 1; t <= 6; ++t) {
      ASSERT_EQ(swarm.expand(state), StepStatus::finished);
      ASSERT_EQ(swarm.successor_count(), 1u);
      state.assign(swarm.successor(0).begin(), swarm.successor(0).end());
      EXPECT_EQ(in_env(swarm, state, 0, "R"), t);
      EXPECT_EQ(swarm.successor_record(0).heard, std::vector<std::uint32_t>{0});
    }
  }
  for (const bool always : {true, false}) {
    SCOPED_TRACE(always ? "always" : "sometimes");
    auto s = make({kHoarder}, std::string(always ? "hearing = \"always\"\n" : "") +
                                  "delivery = \"changed-only\"\nlinks = [[0, 1]]\n" + robots);
    auto& swarm = *s->loop;
    ASSERT_NE(swarm.last_word(0), kb::RobotLoop::kNoWord);
    EXPECT_EQ(swarm.last_word_max(0), 2u);
    const Reach r = reach(swarm);
    // sometimes: T0 may also stay T0 (not heard), and T1 goes to T2 either
    // way (heard again, it does not count)
    EXPECT_EQ(r.states.size(), 3u);
    EXPECT_EQ(successor_counts(r), always ? (std::vector<std::size_t>{1, 1, 1})
                                          : (std::vector<std::size_t>{2, 1, 1}));
    std::uint32_t most = 0;
    for (const auto& st : r.states) most = std::max(most, in_env(swarm, st, 0, "R"));
    EXPECT_EQ(most, 1u);
  }
  {
    // the profile's delivery applies when the scenario gives none
    Diagnostics d;
    const SourceFile file("p.toml", "delivery = \"changed-only\"\n");
    const auto profile = kb::parse_profile(file, d);
    ASSERT_TRUE(profile);
    auto s = make({kHoarder}, "hearing = \"always\"\nlinks = [[0, 1]]\n" + robots, *profile);
    EXPECT_EQ(reach(*s->loop).states.size(), 3u);
    // and the scenario's replaces it
    auto t = make({kHoarder}, "hearing = \"always\"\ndelivery = \"every-reception\"\nlinks = [[0, 1]]\n" + robots,
                  *profile);
    EXPECT_EQ(t->loop->last_word(0), kb::RobotLoop::kNoWord);
  }
}

// A movable link from the leader to a mover. States (r: A/B, the motors
// after the last tick: stop/straight, the link: up/down):
//   (x, stop, up)       -> (A|B, straight, up)            2 (nobody moves: no change)
//   (x, straight, up)   -> (A|B, stop, up|down)           4
//   (x, stop, down)     -> (A, straight, down)            1 (nothing heard)
//   (x, straight, down) -> (A, stop, down|up)             2
// Reachable from (A, stop, up): all but (B, straight, down), which needs R
// heard over a link that is down: 7 states, 2+2+4+4+1+1+2 = 16 transitions,
// 5 of which change the link (2 from each (x, straight, up) and 1 from
// (A, straight, down)).
TEST(Swarm, MovableLinksChangeOnlyWhenAnEndMoves) {
  auto s = make({kMover}, std::string("movable_links = [[0, 1]]\n") + kLeaderR + kFollower);
  auto& swarm = *s->loop;
  const auto& mover = swarm.loop(0);
  ASSERT_GE(mover.motion_agent(), 0);
  const auto up = swarm.up_word(0);
  ASSERT_NE(up, kb::RobotLoop::kNoWord);
  EXPECT_EQ(swarm.initial()[up], 1u);  // every link is up at the start
  const Reach r = reach(swarm);
  EXPECT_EQ(r.states.size(), 7u);
  EXPECT_EQ(r.transitions, 16u);
  auto motion = [&](const Words& w) {
    return static_cast<kb::Motion>(swarm.robot_state(w, 0)[mover.motion_word()]);
  };
  std::size_t down = 0, changes = 0;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const auto& st = r.states[i];
    const std::string text = swarm.state_text(st);
    if (st[up] == 0) {
      ++down;
      EXPECT_NE(text.find("links down: [0, 1]"), std::string::npos) << text;
    } else {
      EXPECT_EQ(text.find("links down"), std::string::npos) << text;
    }
    for (const auto& e : r.edges[i]) {
      if (e.to[up] != st[up]) {
        ++changes;
        EXPECT_NE(motion(st), kb::Motion::stop) << "the link changed while nobody moved: " << text;
      }
      if (st[up] == 0) {
        EXPECT_TRUE(e.record.heard.empty()) << "heard over a link that is down: " << text;
      }
    }
  }
  EXPECT_EQ(down, 3u);     // (A, stop), (B, stop), (A, straight), each with the link down
  EXPECT_EQ(changes, 5u);

  // a follower that never moves: the movable link never drops
  auto still = make({kReceiver}, std::string("movable_links = [[0, 1]]\n") + kLeaderR + kFollower);
  const Reach rs = reach(*still->loop);
  EXPECT_EQ(rs.states.size(), 2u);
  for (const auto& st : rs.states) EXPECT_EQ(st[still->loop->up_word(0)], 1u);
}

// Robot 0 halts in its second tick, robot 1 moves on (no links):
//   T0 (a, m_0/stop) -> T1 (b, m_S/straight) -> T2 (halted, m_0/stop)
//   -> T3 (halted, m_S/straight) -> T2
TEST(Swarm, AHaltedFollowerStaysAsItIsWhileTheOtherTicks) {
  auto s = make({kHalter, kMover}, std::string(kFollower) + kFollower);
  auto& swarm = *s->loop;
  const auto& halter = swarm.loop(0);
  const Reach r = reach(swarm);
  ASSERT_EQ(r.states.size(), 4u);
  EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{1, 1, 1, 1}));
  std::size_t halted = 0;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    EXPECT_EQ(r.status[i], StepStatus::finished);
    const auto before = swarm.robot_state(r.states[i], 0);
    if (before[halter.halted_word()] == 0) continue;
    ++halted;
    EXPECT_EQ(before[halter.led_word()], static_cast<std::uint32_t>(kb::Colour::green));
    for (const auto& e : r.edges[i]) {
      const auto after = swarm.robot_state(e.to, 0);
      EXPECT_TRUE(std::equal(before.begin(), before.end(), after.begin(), after.end()))
          << swarm.state_text(r.states[i]) << "\n->\n" << swarm.state_text(e.to);
      EXPECT_EQ(e.record.ticks[0].status, StepStatus::halted);
      // the other one keeps ticking
      EXPECT_NE(swarm.robot_state(e.to, 1)[swarm.loop(1).motion_word()],
                swarm.robot_state(r.states[i], 1)[swarm.loop(1).motion_word()]);
    }
  }
  EXPECT_EQ(halted, 2u);  // T2, T3

  // when every follower is halted the swarm is
  auto both = make({kHalter, kHalter}, std::string(kFollower) + kFollower);
  const Reach b = reach(*both->loop);
  ASSERT_EQ(b.states.size(), 3u);  // (a, a) -> (b, b) -> (halted, halted)
  EXPECT_EQ(b.status.back(), StepStatus::halted);
  EXPECT_TRUE(b.edges.back().empty());
  EXPECT_FALSE(both->loop->error_state(b.states.back()));
}

TEST(Swarm, AnErringFollowerMakesTheSwarmAnErrorState) {
  auto s = make({kMover, kRace}, std::string(kFollower) + kFollower);
  auto& swarm = *s->loop;
  const Reach r = reach(swarm);
  // the first tick: robot 1's colony errs, robot 0 moves
  ASSERT_EQ(r.states.size(), 2u);
  EXPECT_FALSE(swarm.error_state(r.states[0]));
  EXPECT_TRUE(swarm.error_state(r.states[1]));
  EXPECT_TRUE(swarm.loop(1).error_state(swarm.robot_state(r.states[1], 1)));
  EXPECT_FALSE(swarm.loop(0).error_state(swarm.robot_state(r.states[1], 0)));
  ASSERT_EQ(r.edges[0].size(), 1u);
  EXPECT_EQ(r.edges[0][0].record.ticks[1].status, StepStatus::error);
  EXPECT_EQ(r.status[1], StepStatus::error);
  EXPECT_TRUE(r.edges[1].empty());
}

// The rate limit and the slow environment apply to each follower's
// hearing. Hearing the leader every tick, a receiver with
// { at_most = 1, per = 2 } hears it every other tick: (A, window 0) ->
// (B, window 1) -> (A, window 0). With slow = true the same: A is quiet and
// hears, B is not (it drops its R) and does not.
TEST(Swarm, EachFollowerKeepsItsRateLimitAndSlowEnvironment) {
  for (const char* limit : {"rate = { at_most = 1, per = 2 }\n", "slow = true\n"}) {
    SCOPED_TRACE(limit);
    auto s = make({kReceiver}, std::string(limit) + "hearing = \"always\"\nlinks = [[0, 1]]\n" + kLeaderR + kFollower);
    auto& swarm = *s->loop;
    const Reach r = reach(swarm);
    ASSERT_EQ(r.states.size(), 2u);
    EXPECT_EQ(successor_counts(r), (std::vector<std::size_t>{1, 1}));
    EXPECT_EQ(r.edges[0][0].to, r.states[1]);
    EXPECT_EQ(r.edges[1][0].to, r.states[0]);
    EXPECT_EQ(held(swarm, r.states[1], 0, 0, "R"), 1u);
    EXPECT_FALSE(swarm.loop(0).may_hear(swarm.robot_state(r.states[1], 0)));
    EXPECT_TRUE(swarm.loop(0).may_hear(swarm.robot_state(r.states[0], 0)));
    EXPECT_TRUE(r.edges[1][0].record.heard.empty());
  }
}

TEST(Swarm, ProblemsOfTheSwarmAreReported) {
  auto r = xpmc::workload::load_text("follower.lulu", kReceiver);
  const std::vector<const xpmc::model::CompiledModel*> one{r->compiled.get()};
  {
    // two followers, one colony
    Diagnostics d;
    kb::SwarmLoop swarm(one, kb::builtin_profile(), Mode::lulu, scenario_of(std::string(kFollower) + kFollower), d);
    ASSERT_EQ(d.error_count(), 1u);
    EXPECT_EQ(d.all()[0].code, "swarm-models");
  }
  {
    // the leader sends G, which the follower's colony does not know: at the leader's [[robot]]
    Diagnostics d;
    kb::SwarmLoop swarm(one, kb::builtin_profile(), Mode::lulu,
                        scenario_of("links = [[0, 1]]\n[[robot]]\nrole = \"leader\"\nsends = [\"G\"]\n" +
                                    std::string(kFollower)),
                        d);
    ASSERT_EQ(d.error_count(), 1u);
    EXPECT_EQ(d.all()[0].code, "swarm-message");
    EXPECT_EQ(d.all()[0].range.begin.line, 2u);
    EXPECT_NE(d.all()[0].message.find("leader 0 sends 'G'"), std::string::npos) << d.all()[0].message;
  }
}

}  // namespace

namespace {

// A follower may send an object another follower's colony does not know:
// the receiver ignores it, as its firmware would, and a warning says so
// (it was dropped silently).
TEST(Swarm, AMessageTheReceiverDoesNotKnowIsIgnoredWithAWarning) {
  std::string beacon_g = kBeacon;
  for (std::size_t at = beacon_g.find('R'); at != std::string::npos; at = beacon_g.find('R', at + 1)) {
    beacon_g[at] = 'G';
  }
  auto s = make({beacon_g.c_str(), kReceiver}, std::string("links = [[0, 1]]\n") + kFollower + kFollower);
  ASSERT_TRUE(s->loop);
  ASSERT_EQ(s->diagnostics.warning_count(), 1u);
  const auto& w = s->diagnostics.all().front();
  EXPECT_EQ(w.code, "swarm-message-ignored");
  EXPECT_NE(w.message.find("robot 0 may send 'G', which the colony of robot 1 does not know"), std::string::npos)
      << w.message;
  // and robot 1 never receives anything
  const auto r = reach(*s->loop);
  for (const auto& out : r.edges) {
    for (const auto& e : out) EXPECT_TRUE(e.record.ticks.at(1).input.received.empty());
  }
}

}  // namespace
