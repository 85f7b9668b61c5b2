// The exported firmware runtime against the model it was exported from.
// For every example and corpus model (and the hand-written models of
// models/), the runtime's C code, compiled for the host, and model::Stepper
// take 10 000 steps side by side, fed the same random draws (one
// model::Random each, same seed): after every step both configurations are
// identical word by word, the statuses agree, and an error step fails at
// the same agent, program, rule and object. A run that halts, errs or
// overflows a uint8_t count starts again from the initial configuration,
// so every model gets its 10 000 compared steps. A robot's colony also
// takes 10 000 ticks of its control loop beside kilobot::RobotLoop, with
// the same random inputs (messages and the input module's answers): the
// configuration, the LED, the motors, the halted flag and the message
// sent agree after every tick. Needs `cc` on PATH: without it the tests
// skip, except under CI (CI=true), where they fail.
#include <algorithm>
#include <cstdint>
#include <filesystem>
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
using xpmc::model::StepStatus;

constexpr int kSteps = 10000;

std::vector<fs::path> models() {
  std::vector<fs::path> out = corpus_files();
  for (const fs::path& dir : {source_dir() / "examples", tests_dir() / "models"}) {
    std::vector<fs::path> here;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".lulu") here.push_back(e.path());
    }
    std::sort(here.begin(), here.end());
    out.insert(out.end(), here.begin(), here.end());
  }
  return out;
}

std::string test_name(const ::testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.parent_path().filename().string() + "_" + info.param.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}


std::optional<fs::path> compiler() {
  if (auto cc = find_on_path("cc")) return cc;
  return find_on_path("gcc");
}

#define XPMC_REQUIRE_CC(cc)                                                     \
  const auto cc = compiler();                                                   \
  do {                                                                          \
    if (!cc) {                                                                  \
      if (in_ci()) FAIL() << "no C compiler (cc) on PATH";                      \
      GTEST_SKIP() << "no C compiler (cc) on PATH";                             \
    }                                                                           \
  } while (0)

class FirmwareAgreement : public ::testing::TestWithParam<fs::path> {};

// The step: runtime and Stepper from one initial configuration, the same
// draws.
TEST_P(FirmwareAgreement, StepsAgreeWithTheStepper) {
  XPMC_REQUIRE_CC(cc);
  std::string error;
  auto f = compile_text(GetParam().filename().string(), read_text(GetParam()), error);
  if (!f) GTEST_SKIP() << "not a runnable model: " << error;
  const auto& m = *f->compiled;
  if (auto why = fw::firmware_unsupported(m)) GTEST_SKIP() << "not exportable: " << *why;
  const fw::FirmwareLayout layout = fw::firmware_layout(m);
  HostFirmware c(*cc, fw::firmware_tables(m, nullptr, test_stamp("test")), "fw_" + GetParam().stem().string());
  ASSERT_TRUE(c.failure().empty()) << c.failure();

  xpmc::model::Stepper stepper(m, xpmc::model::Mode::lulu);
  xpmc::model::Random model_random(seed_of(GetParam())), c_random(seed_of(GetParam()));
  xpmc::model::Configuration from = m.initial(), to;
  std::vector<xpmc::model::AgentChoice> choice;
  xpmc::model::StepError step_error;
  c.init();
  ASSERT_EQ(c.words(m, layout), from.words) << "the initial configurations differ";
  int restarts = 0, errors = 0, overflows = 0, halts = 0;
  for (int i = 0; i < kSteps; ++i) {
    const StepStatus s = stepper.random_step(from, model_random, to, choice, step_error);
    const std::uint8_t r = c.step(below_from, &c_random);
    const std::string where = fmt::format("step {} from {}", i, m.to_text(from));
    if (r == 3) {  // the runtime's count would pass 255: the model's is 256 there
      const auto* e = c.error();
      ASSERT_EQ(s, StepStatus::finished) << where;
      EXPECT_EQ(to.words[m.env_word(e->env, e->object)], 256u) << where;
      ++overflows;
    } else {
      ASSERT_EQ(r, static_cast<std::uint8_t>(s == StepStatus::finished ? 0 : s == StepStatus::halted ? 1 : 2))
          << where << "\nmodel: " << xpmc::model::to_string(s) << " to " << m.to_text(to);
      ASSERT_EQ(c.words(m, layout), to.words) << where << "\nmodel: " << m.to_text(to)
                                              << "\nruntime: " << m.to_text({c.words(m, layout)});
      if (s == StepStatus::error) {
        const auto* e = c.error();
        EXPECT_EQ(e->agent, step_error.agent) << where;
        EXPECT_EQ(e->program, step_error.program) << where;
        EXPECT_EQ(e->rule, step_error.rule) << where;
        EXPECT_EQ(e->object, step_error.object) << where;
        EXPECT_EQ(e->in_agent != 0, step_error.in_agent) << where;
        if (!step_error.in_agent) {
          EXPECT_EQ(e->env, step_error.env) << where;
        }
        ++errors;
      }
      halts += s == StepStatus::halted;
    }
    if (r != 0) {
      from = m.initial();
      c.init();
      ++restarts;
    } else {
      std::swap(from, to);
    }
  }
  RecordProperty("restarts", restarts);
  RecordProperty("errors", errors);
  RecordProperty("halts", halts);
  RecordProperty("overflows", overflows);
}

// The robot's loop: the runtime's tick and RobotLoop::random_tick, the same
// random inputs and draws.
TEST_P(FirmwareAgreement, RobotTicksAgreeWithTheLoop) {
  XPMC_REQUIRE_CC(cc);
  std::string error;
  auto f = compile_text(GetParam().filename().string(), read_text(GetParam()), error);
  if (!f) GTEST_SKIP() << "not a runnable model: " << error;
  const auto& m = *f->compiled;
  if (m.colonies().size() != 1) GTEST_SKIP() << "not one robot's colony";
  std::optional<kb::RobotLoop> loop;
  try {
    loop.emplace(m, kb::builtin_profile(), xpmc::model::Mode::lulu);
  } catch (const std::invalid_argument& e) {
    GTEST_SKIP() << "no robot loop: " << e.what();
  }
  if (loop->receivable().empty() && loop->answerables().empty() && loop->motion_agent() < 0 &&
      loop->led_agent() < 0 && loop->sendable().empty()) {
    GTEST_SKIP() << "no robot inputs or outputs";
  }
  if (auto why = fw::firmware_unsupported(m, &*loop)) GTEST_SKIP() << "not exportable: " << *why;
  const fw::FirmwareLayout layout = fw::firmware_layout(m, &*loop);
  HostFirmware c(*cc, fw::firmware_tables(m, &*loop, test_stamp("test")), "fwr_" + GetParam().stem().string());
  ASSERT_TRUE(c.failure().empty()) << c.failure();

  xpmc::model::Random model_random(seed_of(GetParam()) + 1), c_random(seed_of(GetParam()) + 1);
  std::mt19937_64 inputs(seed_of(GetParam()) + 2);
  std::vector<std::uint32_t> state = loop->initial(), next;
  kb::TickRecord record;
  c.init();
  const std::uint32_t base = loop->controller_words();
  int restarts = 0, messages = 0;
  for (int i = 0; i < kSteps; ++i) {
    // the tick's inputs: a message set the loop allows, an answer to every request held
    for (std::size_t k = 0; k < loop->answerables().size(); ++k) {
      ASSERT_EQ(c.requested(static_cast<std::uint8_t>(k)) != 0, holds_request(m, loop->answerables()[k], state))
          << "tick " << i << ", answerable " << k;
    }
    const RandomTickInput tick_input = random_tick_input(*loop, m, state, inputs);
    const kb::TickInput& input = tick_input.input;
    const StepStatus s = loop->random_tick(state, input, model_random, next, record);
    if (!input.received.empty()) {
      ++messages;
      if (c.receive(tick_input.bits.data()) == 3) {  // a count past 255 in in_global_env, before the colony step
        const auto* e = c.error();
        EXPECT_GE(next[m.env_word(m.in_global_env(), e->object)], 255u) << "tick " << i;
        ++restarts;
        state = loop->initial();
        c.init();
        model_random = c_random = xpmc::model::Random(seed_of(GetParam()) + 1 + restarts);  // the loop drew, the runtime did not
        continue;
      }
    }
    for (const auto& [agent, response] : input.answers) {
      c.answer(static_cast<std::uint8_t>(agent), static_cast<std::uint8_t>(response));
    }
    const std::uint8_t r = c.tick(below_from, &c_random);
    const std::string where = fmt::format("tick {} from {} with {}", i, loop->state_text(state), loop->input_text(input));
    if (r == 3) {
      ++restarts;
      state = loop->initial();
      c.init();
      continue;
    }
    ASSERT_EQ(r, static_cast<std::uint8_t>(s == StepStatus::finished ? 0 : s == StepStatus::halted ? 1 : 2)) << where;
    std::vector<std::uint32_t> words = c.words(m, layout);
    ASSERT_EQ(words, std::vector<std::uint32_t>(next.begin(), next.begin() + base))
        << where << "\nloop: " << loop->state_text(next) << "\nruntime: " << m.to_text({words});
    EXPECT_EQ(c.led(), next[loop->led_word()]) << where;
    EXPECT_EQ(c.motion(), next[loop->motion_word()]) << where;
    EXPECT_EQ(c.stopped(), next[loop->halted_word()]) << where;
    for (std::size_t k = 0; k < loop->sendable().size(); ++k) {
      const auto o = loop->sendable()[k];
      EXPECT_EQ((c.message()[o / 8] >> (o % 8)) & 1u, next[loop->sent_word(k)]) << where << ", sent " << m.objects()[o];
    }
    if (s != StepStatus::finished) {
      ++restarts;
      state = loop->initial();
      c.init();
    } else {
      state = next;
    }
  }
  RecordProperty("restarts", restarts);
  RecordProperty("ticks_with_messages", messages);
}

INSTANTIATE_TEST_SUITE_P(Models, FirmwareAgreement, ::testing::ValuesIn(models()), test_name);

// What the tables cannot hold is refused with a message that names it.
std::optional<std::string> unsupported(const std::string& text) {
  std::string error;
  auto f = compile_text("limits.lulu", text, error);
  if (!f) return "does not compile: " + error;
  return fw::firmware_unsupported(*f->compiled);
}

TEST(FirmwareLimits, AnAgentWithTooManyContentsIsRefused) {
  // 255 programs chain 256 different pairs of objects: {e, e} -> {e, o0} -> ...
  std::vector<std::string> symbols{"e"};
  for (int i = 0; i < 22; ++i) symbols.push_back(fmt::format("o{}", i));
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < symbols.size(); ++i) {
    for (std::size_t j = i; j < symbols.size(); ++j) pairs.emplace_back(symbols[i], symbols[j]);
  }
  ASSERT_GE(pairs.size(), 256u);
  std::string objects, programs;
  for (std::size_t i = 1; i < symbols.size(); ++i) objects += (i > 1 ? ", " : "") + symbols[i];
  for (std::size_t k = 0; k < 255; ++k) {
    programs += fmt::format("{}< {}->{}, {}->{} >", k ? ",\n        " : "", pairs[k].first, pairs[k + 1].first,
                            pairs[k].second, pairs[k + 1].second);
  }
  const auto why = unsupported(fmt::format("pi = {{\n    A = {{{}}};\n    e = e;\n    f = f;\n    n = 2;\n    env = {{}};\n"
                                           "    B = {{g}};\n    g = ({{e, e}};\n        {});\n}}\n",
                                           objects, programs));
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("agent 'g' can hold more than 254 different multisets"), std::string::npos) << *why;
}

TEST(FirmwareLimits, AProgramWithTooManySelectorsIsRefused) {
  // seven checking rules whose first rule swaps with a counted object
  std::string rules;
  for (int i = 0; i < 7; ++i) rules += fmt::format("{}e<->x{} / e->e", i ? ", " : "", i);
  std::string objects = "x0";
  for (int i = 1; i < 7; ++i) objects += fmt::format(", x{}", i);
  const auto why = unsupported(fmt::format("pi = {{\n    A = {{{0}}};\n    e = e;\n    f = f;\n    n = 7;\n"
                                           "    env = {{{0}}};\n    B = {{g}};\n"
                                           "    g = ({{e, e, e, e, e, e, e}};\n        < {1} >);\n}}\n",
                                           objects, rules));
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("agent 'g' has a program with 7 checking rules"), std::string::npos) << *why;
  // six are fine
  std::string six;
  for (int i = 0; i < 6; ++i) six += fmt::format("{}e<->x{} / e->e", i ? ", " : "", i);
  EXPECT_FALSE(unsupported(fmt::format("pi = {{\n    A = {{{0}}};\n    e = e;\n    f = f;\n    n = 6;\n"
                                       "    env = {{{0}}};\n    B = {{g}};\n"
                                       "    g = ({{e, e, e, e, e, e}};\n        < {1} >);\n}}\n",
                                       objects, six))
                   .has_value());
}

// Issue 20, item 11: the stamp quotes the model's path in a C string and in
// comments. A path with a trigraph (question marks and a slash end the string under -trigraphs),
// quotes, a comment's end and start, a newline, backslashes, control and
// non-UTF-8 bytes compiles with -std=c99 -trigraphs -Wall -Werror, and the
// stamp text on the robot reads back the exact path.
TEST(Hardening, Item11_AHostilePathInTheStampCompilesAndReadsBack) {
  XPMC_REQUIRE_CC(cc);
  std::string error;
  auto f = compile_text("light_follower.lulu", read_text(source_dir() / "examples" / "light_follower.lulu"), error);
  ASSERT_TRUE(f) << error;
  const std::string path = "dir/we?" "?/q\"*/ /* \nback\\slash\\\x1b\xff ?" "?= ?" "?' end\\";
  fw::FirmwareStamp stamp = test_stamp(path);
  stamp.properties.push_back({"p?" "?/\"*/\n", "holds", "robot, scenario ?" "?/x\"*/"});
  HostFirmware c(*cc, fw::firmware_tables(*f->compiled, nullptr, stamp), "fw_item11", {},
                 "-trigraphs -Wtrigraphs -Wcomment");
  ASSERT_TRUE(c.failure().empty()) << c.failure();
  const char* text = c.symbol<const char*>("xpmc_stamp_text");
  ASSERT_NE(text, nullptr) << c.failure();
  const std::string stamp_text(text);
  EXPECT_NE(stamp_text.find("\nmodel: " + path + " ("), std::string::npos) << stamp_text;
  EXPECT_NE(stamp_text.find("\n  p?" "?/\"*/\n: holds (robot, scenario ?" "?/x\"*/)\n"), std::string::npos) << stamp_text;
  // the comments: one line each, nothing that ends or nests them
  const std::string h = read_text(c.dir() / "xpmc_model.h");
  const std::string head = h.substr(0, h.find("#ifndef"));
  EXPECT_EQ(head.find("*/"), head.rfind("*/")) << head;  // the comment's own end, once
  EXPECT_EQ(head.find("??"), std::string::npos) << head;
  EXPECT_NE(head.find(" * model: dir/we? ?/q\"* / / * \\nback\\slash\\\\x1b\\xff ? ?= ? ?' end\\ ("),
            std::string::npos)
      << head;
}

// Which models the agreement covers: every example and corpus model steps;
// the Kilobot ones tick.
TEST(FirmwareCoverage, EveryExampleAndCorpusModelIsExportable) {
  XPMC_REQUIRE_CORPUS();
  int exported = 0;
  for (const auto& p : models()) {
    std::string error;
    auto f = compile_text(p.filename().string(), read_text(p), error);
    if (!f) continue;
    EXPECT_FALSE(fw::firmware_unsupported(*f->compiled).has_value()) << p;
    ++exported;
  }
  EXPECT_GE(exported, 25);
}

}  // namespace
