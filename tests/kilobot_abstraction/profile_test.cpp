// The control-alphabet profile: the built-in Kilobot profile says what
// semantics.md section 7 says, a profile file extends or replaces it, and
// every bad value is a located error.
#include <gtest/gtest.h>

#include "xpmc/kilobot_abstraction/profile.hpp"

namespace {

namespace kb = xpmc::kilobot;

std::optional<kb::Profile> parse(const std::string& text, xpmc::model::Diagnostics& d) {
  const xpmc::model::SourceFile file("test.toml", text);
  return kb::parse_profile(file, d);
}

TEST(Profile, BuiltinIsTheKilobotFirmware) {
  const kb::Profile& p = kb::builtin_profile();
  EXPECT_EQ(p.name, "kilobot");
  const auto* d_all = p.input_for("msg_distance", "d_all");
  ASSERT_NE(d_all, nullptr);
  EXPECT_EQ(d_all->responses, (std::vector<std::string>{"S_all", "B_all"}));
  const auto* d_next = p.input_for("msg_distance", "d_next");
  ASSERT_NE(d_next, nullptr);
  EXPECT_EQ(d_next->responses, (std::vector<std::string>{"S_*", "B_*", "B_all"}));
  ASSERT_NE(p.input_for("light_sensor", "l"), nullptr);
  ASSERT_NE(p.input_for("timer", "t_start"), nullptr);
  EXPECT_EQ(p.input_for("motion", "d_all"), nullptr);
  EXPECT_EQ(p.motion_agent, "motion");
  EXPECT_EQ(p.motion_of("m_0"), kb::Motion::stop);
  EXPECT_EQ(p.motion_of("m_S"), kb::Motion::straight);
  EXPECT_EQ(p.motion_of("m_L"), kb::Motion::left);
  EXPECT_EQ(p.motion_of("m_R"), kb::Motion::right);
  EXPECT_EQ(p.motion_of("c_R"), std::nullopt);
  EXPECT_EQ(p.led_agent, "led_rgb");
  EXPECT_EQ(p.colour_of("c_0"), kb::Colour::off);
  EXPECT_EQ(p.colour_of("c_R"), kb::Colour::red);
  EXPECT_EQ(p.colour_of("c_G"), kb::Colour::green);
  EXPECT_EQ(p.colour_of("c_B"), kb::Colour::blue);
  EXPECT_EQ(p.colour_of("c_W"), kb::Colour::white);
  EXPECT_EQ(p.end_object, "END");
  EXPECT_EQ(p.message_id_limit, 56u);
  EXPECT_EQ(p.count_limit, 255u);
  EXPECT_EQ(p.delivery, kb::Delivery::every_reception);
  // the validator assumes exactly these inputs
  const auto inputs = p.external_inputs();
  ASSERT_EQ(inputs.size(), xpmc::model::kilobot_input_layer().size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_EQ(inputs[i].agent, xpmc::model::kilobot_input_layer()[i].agent);
    EXPECT_EQ(inputs[i].responses, xpmc::model::kilobot_input_layer()[i].responses);
  }
}

TEST(Profile, NamesRoundTrip) {
  for (auto m : {kb::Motion::stop, kb::Motion::straight, kb::Motion::left, kb::Motion::right}) {
    EXPECT_EQ(kb::parse_motion(kb::to_string(m)), m);
  }
  for (auto c : {kb::Colour::off, kb::Colour::red, kb::Colour::green, kb::Colour::blue, kb::Colour::white}) {
    EXPECT_EQ(kb::parse_colour(kb::to_string(c)), c);
  }
  for (auto d : {kb::Delivery::every_reception, kb::Delivery::changed_only}) {
    EXPECT_EQ(kb::parse_delivery(kb::to_string(d)), d);
  }
  EXPECT_EQ(kb::parse_colour("purple"), std::nullopt);
}

TEST(Profile, AFileExtendsTheBuiltinOne) {
  xpmc::model::Diagnostics d;
  const auto p = parse(R"(# a follower with its own LED agent and a compass
delivery = "changed-only"

[[input]]
agent = "compass"
request = "h"
responses = ["h_N", "h_S"]

[[input]]
agent = "light_sensor"
request = "l"
responses = ["l_dark", "l_dim", "l_bright"]

[led]
agent = "AG_led"
)",
                       d);
  ASSERT_TRUE(p) << xpmc::model::render(d, xpmc::model::SourceFile("test.toml", ""));
  EXPECT_EQ(p->delivery, kb::Delivery::changed_only);
  EXPECT_EQ(p->input_for("compass", "h")->responses, (std::vector<std::string>{"h_N", "h_S"}));
  // an (agent, request) the built-in profile has: its responses replaced
  EXPECT_EQ(p->input_for("light_sensor", "l")->responses, (std::vector<std::string>{"l_dark", "l_dim", "l_bright"}));
  EXPECT_NE(p->input_for("msg_distance", "d_all"), nullptr);  // kept
  EXPECT_EQ(p->led_agent, "AG_led");
  EXPECT_EQ(p->colour_of("c_G"), kb::Colour::green);  // objects kept
  EXPECT_EQ(p->motion_agent, "motion");
  EXPECT_EQ(p->inputs.size(), kb::builtin_profile().inputs.size() + 1);
}

TEST(Profile, AFileCanReplaceTheBuiltinOne) {
  xpmc::model::Diagnostics d;
  const auto p = parse(R"(extends = "none"
end = "SEND"
message_id_limit = 32
[motion]
agent = "wheels"
objects = { go = "straight", halt = "stop" }
)",
                       d);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->inputs.empty());
  EXPECT_TRUE(p->led_agent.empty());
  EXPECT_EQ(p->motion_agent, "wheels");
  EXPECT_EQ(p->motion_of("go"), kb::Motion::straight);
  EXPECT_EQ(p->motion_of("halt"), kb::Motion::stop);
  EXPECT_EQ(p->motion_of("m_0"), std::nullopt);
  EXPECT_EQ(p->end_object, "SEND");
  EXPECT_EQ(p->message_id_limit, 32u);
}

struct BadCase {
  const char* text;
  std::uint32_t line, column;
  const char* says;
};

TEST(Profile, BadValuesAreLocatedErrors) {
  const BadCase cases[] = {
      {"delivery = \"sometimes\"\n", 1, 12, "'delivery' is one of every-reception, changed-only"},
      {"extends = \"robot\"\n", 1, 11, "'extends' is \"kilobot\" or \"none\""},
      {"\n\nmessage_id_limit = 300\n", 3, 20, "from 1 to 256"},
      {"colour = 3\n", 1, 10, "unknown key 'colour'"},
      {"[[input]]\nagent = \"a\"\nrequest = \"r\"\n", 1, 1, "has no 'responses'"},
      {"[[input]]\nagent = \"a\"\nrequest = \"r\"\nresponses = []\n", 4, 13, "non-empty array of strings"},
      {"[led]\nobjects = { c_R = \"crimson\" }\n", 2, 19, "the meaning of 'c_R' is one of off, red"},
      {"[led]\nagent = 5\n", 2, 9, "non-empty string"},
      {"end = \n", 1, 7, ""},  // a TOML syntax error, located by toml++
      {"input = 3\n", 1, 9, "array of tables"},
  };
  for (const auto& c : cases) {
    xpmc::model::Diagnostics d;
    const xpmc::model::SourceFile file("test.toml", c.text);
    EXPECT_FALSE(kb::parse_profile(file, d)) << c.text;
    ASSERT_GE(d.error_count(), 1u) << c.text;
    const auto& e = d.all().front();
    EXPECT_EQ(e.range.begin.line, c.line) << c.text << xpmc::model::render(d, file);
    EXPECT_EQ(e.range.begin.column, c.column) << c.text << xpmc::model::render(d, file);
    EXPECT_NE(e.message.find(c.says), std::string::npos) << e.message;
  }
}

}  // namespace
