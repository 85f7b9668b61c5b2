// One robot's control loop, tick by tick, on small colonies whose ticks are
// worked out by hand: messages arriving into in_global_env, the input
// module's answers, END sending out_global_env, the output module, and the
// robot stopping for good after a halted or failed colony step.
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "workload.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace {

namespace kb = xpmc::kilobot;
using xpmc::model::Mode;
using xpmc::model::StepStatus;

// command takes a received R or G and shows it: R -> c_R, hands c_R to the
// led agent through env; it may also idle. It sends its colour with END.
constexpr const char* kShow = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {r};
    r = {
        A = {R, G, c_R, c_G, m_0, m_S, END};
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
            < e<->c_G, e->e >);
    };
}
)";

struct Fixture {
  std::unique_ptr<xpmc::workload::Runnable> runnable;
  std::unique_ptr<kb::RobotLoop> loop;
};

Fixture make(const char* text, const kb::Profile& profile = kb::builtin_profile()) {
  Fixture f;
  f.runnable = xpmc::workload::load_text("robot.lulu", text);
  f.loop = std::make_unique<kb::RobotLoop>(*f.runnable->compiled, profile, Mode::lulu);
  return f;
}

std::uint32_t object(const kb::RobotLoop& loop, const char* name) { return *loop.model().find_object(name); }

TEST(RobotLoop, FindsWhatTravelsAndTheOutputAgents) {
  auto f = make(kShow);
  const auto& loop = *f.loop;
  EXPECT_EQ(loop.receivable(), (std::vector<std::uint32_t>{object(loop, "R"), object(loop, "G")}));  // id order
  EXPECT_EQ(loop.sendable(), std::vector<std::uint32_t>{});  // only END goes out, and END is not content
  EXPECT_EQ(loop.led_agent(), 1);
  EXPECT_EQ(loop.motion_agent(), -1);
  EXPECT_EQ(loop.word_count(), loop.model().word_count() + 3 + 2);
  const auto init = loop.initial();
  EXPECT_EQ(init[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::off));
  EXPECT_EQ(init[loop.motion_word()], static_cast<std::uint32_t>(kb::Motion::stop));
}

TEST(RobotLoop, EachMessageInputIsAnEdge) {
  auto f = make(kShow);
  auto& loop = *f.loop;
  const auto& m = loop.model();
  const auto init = loop.initial();
  ASSERT_EQ(loop.expand(init), StepStatus::finished);
  // inputs: nothing, G, R, G and R. Without a message command can only
  // idle (1 successor, the initial state itself); with one colour it idles
  // or takes it (2 each); with both it idles, takes R or takes G (3):
  // 1 + 2 + 2 + 3 = 8, all different (what arrived is part of the state).
  EXPECT_EQ(loop.successor_count(), 8u);
  std::set<std::vector<std::uint32_t>> seen;
  for (std::size_t i = 0; i < loop.successor_count(); ++i) {
    const auto s = loop.successor(i);
    seen.insert({s.begin(), s.end()});
    const auto& input = loop.successor_record(i).input;
    // what arrived is recorded, and it is in in_global_env unless command took it
    for (std::size_t k = 0; k < loop.receivable().size(); ++k) {
      const bool arrived = std::count(input.received.begin(), input.received.end(), loop.receivable()[k]) != 0;
      EXPECT_EQ(s[loop.received_word(k)], arrived ? 1u : 0u);
    }
  }
  EXPECT_EQ(seen.size(), 8u);
  EXPECT_TRUE(seen.count(init));
  // a state where command took R: in_global_env is empty again
  bool took = false;
  for (const auto& s : seen) {
    const auto& agent = m.agents()[0];
    if (std::count(s.begin() + agent.first_slot, s.begin() + agent.first_slot + 2, object(loop, "R"))) {
      took = true;
      EXPECT_EQ(s[m.env_word(m.in_global_env(), object(loop, "R"))], 0u);
    }
  }
  EXPECT_TRUE(took);
}

TEST(RobotLoop, OutputModuleSetsTheLedAndEndSends) {
  auto f = make(kShow);
  auto& loop = *f.loop;
  const auto& m = loop.model();
  // Walk: R arrives and is taken; R -> c_R; c_R to env with END made; the
  // led agent takes c_R (LED red) while END goes to out_global_env; next
  // tick END is there: out_global_env is sent (it holds nothing else) and
  // emptied.
  auto state = loop.initial();
  auto step = [&](auto pick) {
    ASSERT_EQ(loop.expand(state), StepStatus::finished);
    for (std::size_t i = 0; i < loop.successor_count(); ++i) {
      const auto s = loop.successor(i);
      std::vector<std::uint32_t> w(s.begin(), s.end());
      if (pick(w, loop.successor_record(i).input)) {
        state = w;
        return;
      }
    }
    FAIL() << "no such successor of " << loop.state_text(state);
  };
  const auto R = object(loop, "R"), c_R = object(loop, "c_R"), END = object(loop, "END");
  const auto& command = m.agents()[0];
  const auto& led = m.agents()[1];
  auto holds = [&](const std::vector<std::uint32_t>& w, const auto& agent, std::uint32_t o) {
    return std::count(w.begin() + agent.first_slot, w.begin() + agent.first_slot + agent.capacity, o) != 0;
  };
  auto quiet = [](const kb::TickInput& in) { return in.received.empty(); };
  step([&](const auto& w, const auto& in) { return in.received == std::vector<std::uint32_t>{R} && holds(w, command, R); });
  step([&](const auto& w, const auto& in) { return quiet(in) && holds(w, command, c_R); });
  step([&](const auto& w, const auto& in) { return quiet(in) && holds(w, command, END); });
  EXPECT_EQ(state[m.env_word(m.colonies()[0].env, c_R)], 1u);
  EXPECT_EQ(state[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::off));
  step([&](const auto& w, const auto& in) { return quiet(in) && holds(w, led, c_R); });
  EXPECT_EQ(state[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::red));
  EXPECT_EQ(state[m.env_word(m.out_global_env(), END)], 1u);  // END went out in that step
  // next tick: END is in out_global_env, so it is emptied (the message sent)
  step([&](const auto& w, const auto& in) { return quiet(in) && w[m.env_word(m.out_global_env(), END)] == 0; });
  EXPECT_EQ(state[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::red));  // kept
}

// msg_distance holds d_all; the input module answers S_all or B_all; the
// agent then turns the answer into a motion: S_all -> m_S, B_all -> m_0.
constexpr const char* kSense = R"(pi = {
    A = {d_all, S_all, B_all, m_0, m_S};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {msg_distance, motion};
        msg_distance = ({d_all}; < S_all<->e >, < B_all<->e >, < e->d_all >);
        motion = ({e}; < e<->S_all >, < e<->B_all >, < S_all->m_S >, < B_all->m_0 >, < m_S->e >, < m_0->e >);
}
)";

TEST(RobotLoop, TheInputModuleAnswersEachRequest) {
  auto f = make(kSense);
  auto& loop = *f.loop;
  const auto& m = loop.model();
  ASSERT_EQ(loop.expand(loop.initial()), StepStatus::finished);
  // two answers; msg_distance then hands its answer to env: 2 successors
  ASSERT_EQ(loop.successor_count(), 2u);
  std::set<std::uint32_t> in_env;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto s = loop.successor(i);
    ASSERT_EQ(loop.successor_record(i).input.answers.size(), 1u);
    for (const char* o : {"S_all", "B_all"}) {
      if (s[m.env_word(0, object(loop, o))] == 1) in_env.insert(object(loop, o));
    }
  }
  EXPECT_EQ(in_env, (std::set<std::uint32_t>{object(loop, "S_all"), object(loop, "B_all")}));
  // the injections name what the module brings
  std::set<std::uint32_t> injected;
  for (const auto& i : loop.injections()) {
    EXPECT_EQ(i.agent, 0u);
    injected.insert(i.object);
  }
  EXPECT_EQ(injected, (std::set<std::uint32_t>{object(loop, "S_all"), object(loop, "B_all")}));
}

// A colony that halts after one step, and one that errs.
TEST(RobotLoop, HaltedAndErrorStopTheRobot) {
  auto f = make(R"(pi = {
    A = {a, b, c_W};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {led_rgb};
        led_rgb = ({a}; < a->c_W >);
})");
  auto& loop = *f.loop;
  ASSERT_EQ(loop.expand(loop.initial()), StepStatus::finished);
  ASSERT_EQ(loop.successor_count(), 1u);
  std::vector<std::uint32_t> s(loop.successor(0).begin(), loop.successor(0).end());
  EXPECT_EQ(s[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::white));
  ASSERT_EQ(loop.expand(s), StepStatus::finished);  // c_W has no program: this tick halts
  ASSERT_EQ(loop.successor_count(), 1u);
  std::vector<std::uint32_t> h(loop.successor(0).begin(), loop.successor(0).end());
  EXPECT_EQ(h[loop.halted_word()], 1u);
  EXPECT_EQ(h[loop.led_word()], static_cast<std::uint32_t>(kb::Colour::green));
  EXPECT_EQ(loop.expand(h), StepStatus::halted);
  EXPECT_EQ(loop.successor_count(), 0u);

  auto g = make(R"(pi = {
    A = {x};
    e = e;
    f = f;
    n = 1;
    env = {x};
    B = {p, q};
        p = ({e}; < e<->x >);
        q = ({e}; < e<->x >);
})");
  auto& race = *g.loop;
  ASSERT_EQ(race.expand(race.initial()), StepStatus::finished);
  ASSERT_EQ(race.successor_count(), 1u);
  std::vector<std::uint32_t> err(race.successor(0).begin(), race.successor(0).end());
  EXPECT_TRUE(race.error_state(err));
  EXPECT_EQ(err[race.led_word()], static_cast<std::uint32_t>(kb::Colour::red));
  EXPECT_EQ(race.expand(err), StepStatus::error);
}

}  // namespace
