// Configurations of a compiled model: the layout of the words, to_text (the
// stable text that traces record and replays compare), and the canonical
// binary encoding.
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model_testing.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/step.hpp"

namespace {

using namespace xpmc::model;
namespace xt = xpmc::testing;

struct Built {
  xt::Loaded loaded;
  std::unique_ptr<CompiledModel> compiled;
  const CompiledModel& m() const { return *compiled; }
};

std::unique_ptr<Built> build(std::string text) {
  auto b = std::make_unique<Built>();
  b->loaded = xt::load_text(std::move(text));
  if (!b->loaded.result.ok()) {
    ADD_FAILURE() << xt::dump(b->loaded.result.diagnostics);
    return nullptr;
  }
  Diagnostics d;
  auto compiled = CompiledModel::compile(*b->loaded.result.model, d);
  if (!compiled) {
    ADD_FAILURE() << xt::dump(d);
    return nullptr;
  }
  b->compiled = std::make_unique<CompiledModel>(std::move(*compiled));
  return b;
}

// Colonies defined in another order than C, agents in another order than B;
// e listed in environments (never counted there).
const char* const kSwarm =
    "pswarm = {\n"
    "  global_env = {g, e, g};\n"
    "  in_global_env = {m};\n"
    "  out_global_env = {};\n"
    "  C = {q, p};\n"
    "  p = { A = {a}; e = e; f = f; n = 1; env = {a, e}; B = {x}; x = ({a}; < a->e >); };\n"
    "  q = { A = {b, g, m}; e = e; f = f; n = 2; env = {b, b}; B = {z, y};\n"
    "        y = ({b, e}; < b<->e, e->b >);\n"
    "        z = ({e, e}; < e<=>g, e<I=>m >); };\n"
    "}\n";

TEST(ConfigurationTest, Layout) {
  auto b = build(kSwarm);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  EXPECT_EQ(m.kind(), ModelKind::swarm);
  // Colonies in the order of C, agents in the order of B.
  ASSERT_EQ(m.colonies().size(), 2u);
  EXPECT_EQ(m.colonies()[0].name, "q");
  EXPECT_EQ(m.colonies()[1].name, "p");
  ASSERT_EQ(m.agents().size(), 3u);
  EXPECT_EQ(m.agents()[0].name, "z");
  EXPECT_EQ(m.agents()[1].name, "y");
  EXPECT_EQ(m.agents()[2].name, "x");
  EXPECT_EQ(m.colonies()[0].first_agent, 0u);
  EXPECT_EQ(m.colonies()[0].agent_count, 2u);
  EXPECT_EQ(m.colonies()[1].first_agent, 2u);
  EXPECT_EQ(m.colonies()[1].agent_count, 1u);
  EXPECT_EQ(m.agents()[2].colony, 1u);
  // Agents' slots first, n per agent, in agent order.
  EXPECT_EQ(m.agents()[0].first_slot, 0u);
  EXPECT_EQ(m.agents()[0].capacity, 2u);
  EXPECT_EQ(m.agents()[1].first_slot, 2u);
  EXPECT_EQ(m.agents()[2].first_slot, 4u);
  EXPECT_EQ(m.agents()[2].capacity, 1u);
  // 5 objects (e, g, m, b, a), 2 colony envs + global, IN, OUT.
  EXPECT_EQ(m.objects().size(), 5u);
  EXPECT_EQ(m.environment_count(), 5u);
  EXPECT_EQ(m.colonies()[0].env, 0u);
  EXPECT_EQ(m.colonies()[1].env, 1u);
  EXPECT_EQ(m.global_env(), 2u);
  EXPECT_EQ(m.in_global_env(), 3u);
  EXPECT_EQ(m.out_global_env(), 4u);
  EXPECT_EQ(m.environment_name(0), "env");
  EXPECT_EQ(m.environment_name(2), "global_env");
  EXPECT_EQ(m.environment_name(3), "in_global_env");
  EXPECT_EQ(m.environment_name(4), "out_global_env");
  // 5 slots + 5 envs x 5 objects + 2 halted flags + the status.
  EXPECT_EQ(m.word_count(), 5u + 25u + 2u + 1u);
  EXPECT_EQ(m.initial().words.size(), m.word_count());
  EXPECT_EQ(m.status_word(), m.word_count() - 1);
  EXPECT_EQ(m.halted_word(1), m.word_count() - 2);
  EXPECT_EQ(m.halted_word(0), m.word_count() - 3);
  // Every (environment, object) has its own word, between slots and flags.
  std::set<std::uint32_t> words;
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      const auto w = m.env_word(env, o);
      EXPECT_GE(w, 5u);
      EXPECT_LT(w, m.halted_word(0));
      words.insert(w);
    }
  }
  EXPECT_EQ(words.size(), 25u);
  // The initial counts; e nowhere in an environment.
  const Configuration& c = m.initial();
  const ObjectId e = *m.find_object("e"), g = *m.find_object("g"), mm = *m.find_object("m"), bb = *m.find_object("b"),
                 a = *m.find_object("a");
  EXPECT_FALSE(m.find_object("f").has_value());  // never used
  for (EnvId env = 0; env < m.environment_count(); ++env) EXPECT_EQ(c.words[m.env_word(env, e)], 0u);
  EXPECT_EQ(m.elementary_of(0), e);
  EXPECT_EQ(m.elementary_of(m.global_env()), e);
  EXPECT_EQ(c.words[m.env_word(0, bb)], 2u);
  EXPECT_EQ(c.words[m.env_word(1, a)], 1u);
  EXPECT_EQ(c.words[m.env_word(m.global_env(), g)], 2u);
  EXPECT_EQ(c.words[m.env_word(m.in_global_env(), mm)], 1u);
  std::uint32_t total = 0;
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) total += c.words[m.env_word(env, o)];
  }
  EXPECT_EQ(total, 6u);
  // Agents' objects sorted: z {e, e}, y {b, e}, x {a}.
  EXPECT_EQ(c.words[0], e);
  EXPECT_EQ(c.words[1], e);
  EXPECT_EQ(std::min(c.words[2], c.words[3]), std::min(e, bb));
  EXPECT_EQ(std::max(c.words[2], c.words[3]), std::max(e, bb));
  EXPECT_LE(c.words[2], c.words[3]);
  EXPECT_EQ(c.words[4], a);
  EXPECT_EQ(c.words[m.halted_word(0)], 0u);
  EXPECT_EQ(c.words[m.halted_word(1)], 0u);
  EXPECT_EQ(c.words[m.status_word()], static_cast<std::uint32_t>(RunStatus::running));
}

// A single colony still has the three global environments (empty) and one
// halted flag.
TEST(ConfigurationTest, LayoutOfAColony) {
  auto b = build("pi = { A = {a}; e = e; f = f; n = 2; env = {a}; B = {x}; x = ({a, e}; < a->e, e->a >); }");
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  EXPECT_EQ(m.kind(), ModelKind::colony);
  EXPECT_EQ(m.environment_count(), 4u);
  EXPECT_EQ(m.objects().size(), 2u);
  EXPECT_EQ(m.word_count(), 2u + 4u * 2u + 1u + 1u);
  EXPECT_EQ(m.to_text(m.initial()), "pi{x: e a | env: a}");
}

// The object order of to_text is the order objects are first met: e, then
// colonies in the order of C, each agent (order of B) with its objects and
// rules, then the environments. Traces record this text and replays
// compare it, so it must not change.
TEST(ConfigurationTest, TextOfASwarm) {
  auto b = build(kSwarm);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  EXPECT_EQ(m.objects(), (std::vector<std::string>{"e", "g", "m", "b", "a"}));
  EXPECT_EQ(m.to_text(m.initial()),
            "q{z: e e | y: e b | env: b*2} p{x: a | env: a} global_env{g*2} in_global_env{m} out_global_env{}");

  // One step: z takes g and m for two e, y gives b to env and makes a new b,
  // x turns a into e.
  Stepper stepper(m, Mode::lulu);
  ASSERT_EQ(stepper.enumerate(m.initial()), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  const Configuration s1 = stepper.successors()[0].configuration();
  EXPECT_EQ(m.to_text(s1),
            "q{z: g m | y: e b | env: b*3} p{x: e | env: a} global_env{g} in_global_env{} out_global_env{}");
  // Then only y can act: p is marked halted.
  ASSERT_EQ(stepper.enumerate(s1), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  const Configuration s2 = stepper.successors()[0].configuration();
  EXPECT_EQ(m.to_text(s2),
            "q{z: g m | y: e b | env: b*4} p{x: e | env: a}(halted) global_env{g} in_global_env{} out_global_env{}");
  Configuration failed = s2;
  failed.words[m.status_word()] = static_cast<std::uint32_t>(RunStatus::error);
  EXPECT_EQ(m.to_text(failed), m.to_text(s2) + " !error");
}

std::string bytes(std::initializer_list<int> list) {
  std::string out;
  for (int b : list) out.push_back(static_cast<char>(b));
  return out;
}

TEST(ConfigurationTest, EncodingIsLeb128OfEveryWord) {
  Configuration c;
  c.words = {0, 1, 127, 128, 300, 16384, 0xffffffffu};
  std::string out = "garbage";
  encode(c, out);
  EXPECT_EQ(out, bytes({0x00, 0x01, 0x7f, 0x80, 0x01, 0xac, 0x02, 0x80, 0x80, 0x01, 0xff, 0xff, 0xff, 0xff, 0x0f}));
  Configuration back;
  ASSERT_TRUE(decode(out, 7, back));
  EXPECT_EQ(back, c);
  Configuration empty;
  encode(empty, out);
  EXPECT_EQ(out, "");
  EXPECT_TRUE(decode("", 0, back));
  EXPECT_TRUE(back.words.empty());
}

TEST(ConfigurationTest, DecodeRejectsMalformedBytes) {
  Configuration out;
  // Too few words, a truncated varint, trailing bytes.
  EXPECT_FALSE(decode("", 1, out));
  EXPECT_FALSE(decode(bytes({0x01, 0x02}), 3, out));
  EXPECT_FALSE(decode(bytes({0x01, 0x80}), 2, out));
  EXPECT_FALSE(decode(bytes({0x80}), 1, out));
  EXPECT_FALSE(decode(bytes({0x01, 0x02, 0x03}), 2, out));
  // More than 32 bits: a fifth byte above 0x0f, or a sixth byte.
  EXPECT_FALSE(decode(bytes({0xff, 0xff, 0xff, 0xff, 0x1f}), 1, out));
  EXPECT_FALSE(decode(bytes({0x80, 0x80, 0x80, 0x80, 0x80, 0x01}), 1, out));
  EXPECT_TRUE(decode(bytes({0xff, 0xff, 0xff, 0xff, 0x0f}), 1, out));
  EXPECT_EQ(out.words, (std::vector<std::uint32_t>{0xffffffffu}));
}

TEST(ConfigurationTest, RoundTripOfReachedConfigurations) {
  auto b = build(kSwarm);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  Configuration c = m.initial();
  std::set<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    std::string bytes;
    encode(c, bytes);
    Configuration back;
    ASSERT_TRUE(decode(bytes, m.word_count(), back));
    EXPECT_EQ(back, c);
    EXPECT_FALSE(decode(bytes, m.word_count() + 1, back));
    EXPECT_FALSE(decode(bytes + '\0', m.word_count(), back));
    EXPECT_TRUE(seen.insert(bytes).second) << "two different configurations encode alike";
    if (stepper.enumerate(c) != StepStatus::finished) break;
    c = stepper.successors()[0].configuration();
  }
  EXPECT_EQ(seen.size(), 4u);  // y puts one more b into env at every step
}

// Two ways to the same configuration give equal words and equal bytes.
TEST(ConfigurationTest, EqualConfigurationsEncodeEqual) {
  auto b = build("pi = { A = {a, b, c}; e = e; f = f; n = 2; env = {}; B = {x};\n"
                 "  x = ({a, b}; < a->c, b->b >, < b->c, a->b >, < a->b, b->c >); }");
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  std::vector<std::string> encodings(3);
  for (std::int32_t p = 0; p < 3; ++p) {
    std::vector<AgentChoice> choice(1);
    choice[0].program = p;
    Configuration to;
    StepStatus status{};
    StepError error;
    std::string why;
    ASSERT_TRUE(stepper.apply(m.initial(), choice, to, status, error, why)) << why;
    encode(to, encodings[static_cast<std::size_t>(p)]);
  }
  // Every program gives {b, c}, each by another path through the slots.
  EXPECT_EQ(encodings[0], encodings[1]);
  EXPECT_EQ(encodings[0], encodings[2]);
  // enumerate merges them into one successor.
  ASSERT_EQ(stepper.enumerate(m.initial()), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  EXPECT_DOUBLE_EQ(stepper.successors()[0].probability, 1.0);
  std::string merged;
  encode(stepper.successors()[0].configuration(), merged);
  EXPECT_EQ(merged, encodings[0]);
  EXPECT_EQ(m.to_text(stepper.successors()[0].configuration()), "pi{x: b c | env: }");
}

}  // namespace
