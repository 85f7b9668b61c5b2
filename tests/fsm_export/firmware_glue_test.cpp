// The Kilobot glue (xpmc_kilobot.c) on a simulated kilolib: for every
// Kilobot model the AVR test runs (the examples and the Kilobot corpus),
// the glue, the runtime and the tables are built for the host with a fake
// kilolib (glue/kilolib_fake.c) and driven for 3 000 loops by random
// neighbours: their messages (sets of objects the colony can receive, with
// repeated counters now and then), their distances, silences long enough
// to be forgotten, and the ambient light. After every loop:
// - each answer the glue gave to a request follows its documented rule
//   (d_all: S_all with a neighbour closer than 60 mm, heard within 2 s;
//   l: l_S below 512; the timer; d_next: S_i or B_i of a neighbour i by
//   its distance, B_all with none);
// - the robot's new state is one of kilobot::RobotLoop::expand's
//   successors of the state before: the robot stays inside the model that
//   was verified;
// - the motors and the LED are set as the state's motion and LED say;
// - the message the robot sends carries its uid, the state's sent objects
//   as a bitmask, a counter that changes exactly when the objects do, and
//   its CRC.
// Needs `cc`: without it the test skips, except under CI (CI=true).
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "corpus.hpp"
#include "firmware_testing.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace {

namespace fs = std::filesystem;
namespace fw = xpmc::fsm_export;
namespace kb = xpmc::kilobot;
using namespace xpmc::testing;

constexpr int kLoops = 3000;
constexpr std::uint32_t kForgetTicks = 64;  // the glue's XPMC_FORGET_TICKS
constexpr int kCloseMm = 60;                // XPMC_DISTANCE_THRESHOLD
constexpr int kLightThreshold = 512;        // XPMC_LIGHT_THRESHOLD

struct Neighbour {
  int distance;
  std::uint8_t counter;
  std::uint32_t heard_at;
};

class FirmwareGlue : public ::testing::TestWithParam<fs::path> {};

TEST_P(FirmwareGlue, SensesActsAndSendsInsideTheVerifiedModel) {
  const auto cc = find_on_path("cc");
  if (!cc) {
    if (in_ci()) FAIL() << "no C compiler (cc) on PATH";
    GTEST_SKIP() << "no C compiler (cc) on PATH";
  }
  XPMC_REQUIRE_CORPUS();
  std::string error;
  auto f = compile_text(GetParam().filename().string(), read_text(GetParam()), error);
  ASSERT_TRUE(f) << error;
  const auto& m = *f->compiled;
  kb::RobotLoop loop(m, kb::builtin_profile(), xpmc::model::Mode::lulu);
  ASSERT_FALSE(fw::firmware_unsupported(m, &loop).has_value());
  const fw::FirmwareLayout layout = fw::firmware_layout(m, &loop);
  auto tables = fw::firmware_tables(m, &loop, test_stamp(GetParam().filename().string()));
  tables.push_back({"kilolib_fake.c", read_file(fs::path(XPMC_TESTS_DIR) / "glue" / "kilolib_fake.c")});
  HostFirmware c(*cc, tables, "fwglue_" + GetParam().stem().string(), {"xpmc_kilobot.c", "kilolib_fake.c"},
                 "-I. -DXPMC_GLUE_TEST -Dmain=xpmc_glue_main");
  ASSERT_TRUE(c.failure().empty()) << c.failure();
  auto glue_main = c.symbol<int (*)()>("xpmc_glue_main");
  auto setup = c.symbol<void (*)()>("fake_setup");
  auto run_loop = c.symbol<void (*)()>("fake_loop");
  auto set_ticks = c.symbol<void (*)(std::uint32_t)>("fake_set_ticks");
  auto set_uid = c.symbol<void (*)(std::uint16_t)>("fake_set_uid");
  auto set_light = c.symbol<void (*)(std::int16_t)>("fake_set_light");
  auto receive = c.symbol<void (*)(const std::uint8_t*, std::int16_t)>("fake_receive");
  struct Message {
    std::uint8_t data[9];
    std::uint8_t type;
    std::uint16_t crc;
  };
  auto tx = c.symbol<const Message* (*)()>("fake_tx");
  auto crc = c.symbol<std::uint16_t (*)(const Message*)>("message_crc");
  auto left = c.symbol<std::uint8_t (*)()>("fake_left");
  auto right = c.symbol<std::uint8_t (*)()>("fake_right");
  auto colour = c.symbol<std::uint8_t (*)()>("fake_colour");
  auto answers = c.symbol<const std::uint8_t*>("xpmc_glue_answers");
  ASSERT_TRUE(c.failure().empty()) << c.failure();

  const bool changed_only = loop.profile().delivery == kb::Delivery::changed_only;
  auto object = [&m](const char* name) {
    auto o = m.find_object(name);
    return o ? static_cast<std::int32_t>(*o) : -1;
  };
  const std::int32_t s_all = object("S_all"), b_all = object("B_all"), l_s = object("l_S"), l_b = object("l_B");
  const std::int32_t t_on = object("T_ON"), t_i = object("T_I");
  const std::uint8_t colours[5] = {0x00, 0x02, 0x08, 0x20, 0x2a};  // RGB(r, g, b) with 2-bit channels, at 2

  // the robot is id 0 (uid 0); neighbours: uid 1 (robot 1) and uid 9 (no robot id of this expansion)
  std::mt19937_64 rng(seed_of(GetParam()));
  set_uid(0);
  set_ticks(0);
  ASSERT_EQ(glue_main(), 0);
  setup();
  std::map<std::uint8_t, Neighbour> heard;  // what the glue should remember
  std::map<std::uint8_t, std::uint8_t> counters;
  std::vector<std::uint32_t> state = loop.initial();
  std::uint32_t ticks = 0;
  std::uint8_t last_counter = tx()->data[1];
  std::array<std::uint8_t, 7> last_sent{};
  int loops_with_answers = 0, restarts = 0, forgotten = 0, overflows = 0;
  for (int i = 0; i < kLoops; ++i) {
    ticks += std::uniform_int_distribution<std::uint32_t>(1, 24)(rng);
    set_ticks(ticks);
    if (c.stopped() || c.status() != 0) {  // a robot that stopped shows green (halted) or red (error), stays still
      const std::string where = fmt::format("loop {} from {}", i, loop.state_text(state));
      const bool halted = c.stopped();
      run_loop();
      EXPECT_EQ(colour(), colours[halted ? 2 : 1]) << where;
      EXPECT_EQ(left(), 0) << where;
      EXPECT_EQ(right(), 0) << where;
      setup();  // and starts again
      heard.clear();
      state = loop.initial();
      last_counter = tx()->data[1];
      last_sent = {};
      ++restarts;
      continue;
    }
    for (auto it = heard.begin(); it != heard.end();) {
      if (ticks >= it->second.heard_at + kForgetTicks) {
        it = heard.erase(it);
        ++forgotten;
      } else {
        ++it;
      }
    }
    // at most one message a loop, so that the objects arriving are a set, as the verified model has them
    std::vector<xpmc::model::ObjectId> received;
    if (std::uniform_int_distribution<int>(0, 2)(rng) != 0) {
      const std::uint8_t uid = std::uniform_int_distribution<int>(0, 1)(rng) ? 1 : 9;
      const auto& masks = loop.message_masks();
      const std::uint32_t mask = masks[std::uniform_int_distribution<std::size_t>(0, masks.size() - 1)(rng)];
      std::uint8_t data[9] = {uid, 0, 0, 0, 0, 0, 0, 0, 0};
      const bool repeat = counters.count(uid) && std::uniform_int_distribution<int>(0, 3)(rng) == 0;
      data[1] = repeat ? counters[uid] : static_cast<std::uint8_t>(counters[uid] + 1);
      counters[uid] = data[1];
      std::vector<xpmc::model::ObjectId> objects;
      for (std::size_t k = 0; k < loop.receivable().size(); ++k) {
        if ((mask >> k) & 1) {
          const auto o = loop.receivable()[k];
          data[2 + o / 8] |= static_cast<std::uint8_t>(1u << (o % 8));
          objects.push_back(o);
        }
      }
      const int mm = std::uniform_int_distribution<int>(20, 120)(rng);
      receive(data, static_cast<std::int16_t>(mm));
      const auto known = heard.find(uid);
      const bool fresh = !(changed_only && known != heard.end() && known->second.counter == data[1]);
      heard[uid] = {mm, data[1], ticks};
      if (fresh) received = objects;
    }
    const int light = std::uniform_int_distribution<int>(-1, 1023)(rng);
    set_light(static_cast<std::int16_t>(light));

    std::vector<bool> requested;
    for (const auto& ans : loop.answerables()) requested.push_back(holds_request(m, ans, state));
    run_loop();
    const std::string where = fmt::format("loop {} from {}", i, loop.state_text(state));

    // the answers, by their sensor's rule
    kb::TickInput input;
    input.received = received;
    bool any_close = false;
    for (const auto& [uid, n] : heard) any_close = any_close || n.distance < kCloseMm;
    for (std::size_t k = 0; k < loop.answerables().size(); ++k) {
      if (!requested[k]) continue;
      const auto& ans = loop.answerables()[k];
      const std::uint8_t given = answers[k];
      const std::string request = m.objects()[ans.request];
      const bool allowed = std::find(ans.responses.begin(), ans.responses.end(), given) != ans.responses.end();
      EXPECT_TRUE(allowed) << where << ": " << request << " answered " << static_cast<int>(given);
      std::int32_t expected = -1;
      if (request == "d_all") expected = any_close ? s_all : b_all;
      if (request == "l") expected = light >= 0 && light < kLightThreshold ? l_s : l_b;
      if (request == "t_start") expected = t_on;
      if (request == "T_ON") expected = t_i;
      if (request == "d_next") {
        std::vector<std::int32_t> options;
        for (const auto& [uid, n] : heard) {
          if (uid == 1) options.push_back(object(n.distance < kCloseMm ? "S_1" : "B_1"));
        }
        if (options.empty()) options.push_back(b_all);
        EXPECT_NE(std::find(options.begin(), options.end(), given), options.end())
            << where << ": d_next answered " << m.objects()[given];
      } else if (expected >= 0 &&
                 std::find(ans.responses.begin(), ans.responses.end(), static_cast<std::uint32_t>(expected)) !=
                     ans.responses.end()) {
        EXPECT_EQ(given, expected) << where << ": " << request << " answered " << m.objects()[given];
      }
      input.answers.emplace_back(ans.agent, given);
    }
    loops_with_answers += !input.answers.empty();

    // the state after: one the verified loop allows
    std::vector<std::uint32_t> next = c.words(m, layout);
    next.resize(loop.word_count(), 0);
    next[loop.led_word()] = c.led();
    next[loop.motion_word()] = c.motion();
    next[loop.halted_word()] = c.stopped();
    for (std::size_t k = 0; k < loop.receivable().size(); ++k) {
      next[loop.received_word(k)] = std::count(received.begin(), received.end(), loop.receivable()[k]) != 0;
    }
    for (std::size_t k = 0; k < loop.sendable().size(); ++k) {
      const auto o = loop.sendable()[k];
      next[loop.sent_word(k)] = (c.message()[o / 8] >> (o % 8)) & 1u;
    }
    loop.expand(state);
    if (c.status() == 2) {
      // a count past 255: a message's copy onto 255 in in_global_env (which the step may take
      // again, so no successor shows it: counts_fit(254) is what the export checks), or a
      // successor with a count of 256
      bool past = std::any_of(received.begin(), received.end(), [&](xpmc::model::ObjectId o) {
        return state[m.env_word(m.in_global_env(), o)] == 255;
      });
      for (std::size_t k = 0; k < loop.successor_count(); ++k) {
        const auto s = loop.successor(k);
        past = past || std::any_of(s.begin(), s.begin() + loop.controller_words(),
                                   [](std::uint32_t w) { return w > 255; });
      }
      EXPECT_TRUE(past) << where << ": the robot overflowed, the model does not";
      ++overflows;
      continue;  // the robot stopped: the next loop starts it again
    }
    bool among = false;
    for (std::size_t k = 0; k < loop.successor_count() && !among; ++k) {
      const auto s = loop.successor(k);
      among = std::equal(s.begin(), s.end(), next.begin(), next.end());
    }
    ASSERT_TRUE(among) << where << " with " << loop.input_text(input) << "\nthe robot went to "
                       << loop.state_text(next) << ", which the model does not allow";

    // the outputs
    if (c.status() == 0) {
      const std::uint8_t motion = c.motion();
      const std::uint8_t want_left = motion == 1 ? 72 : motion == 2 ? 70 : 0;
      const std::uint8_t want_right = motion == 1 ? 73 : motion == 3 ? 71 : 0;
      EXPECT_EQ(left(), want_left) << where << ", motion " << static_cast<int>(motion);
      EXPECT_EQ(right(), want_right) << where << ", motion " << static_cast<int>(motion);
      EXPECT_EQ(colour(), colours[c.led()]) << where;
    }
    const Message* sent = tx();
    std::array<std::uint8_t, 7> now{};
    std::copy(sent->data + 2, sent->data + 9, now.begin());
    EXPECT_TRUE(std::equal(now.begin(), now.end(), c.message())) << where;
    EXPECT_EQ(sent->data[0], 0) << where;
    EXPECT_EQ(sent->data[1] != last_counter, now != last_sent) << where << ": the counter changes with the message";
    EXPECT_EQ(sent->crc, crc(sent)) << where;
    last_counter = sent->data[1];
    last_sent = now;
    state = next;
  }
  RecordProperty("loops_with_answers", loops_with_answers);
  RecordProperty("restarts", restarts);
  RecordProperty("forgotten", forgotten);
  RecordProperty("overflows", overflows);
  if (!loop.answerables().empty()) {
    EXPECT_GT(loops_with_answers, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, FirmwareGlue, ::testing::ValuesIn(kilobot_models()), stem_test_name);

}  // namespace
