// Issue 20, item 3: every name a profile or a scenario writes resolves
// against the controller in the loop, or is a located diagnostic with the
// nearest name the controller has ("did you mean"). An agent a profile
// names and the colony lacks is an error, reported in the profile's own
// file; an object it never mentions a warning (docs/kilobot.md).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "workload.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"

namespace {

namespace kb = xpmc::kilobot;
using xpmc::model::Diagnostic;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;
using xpmc::model::Severity;
using xpmc::model::SourceFile;

std::string example(const char* name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

kb::Profile profile_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("p.toml", text);
  auto p = kb::parse_profile(file, d);
  EXPECT_TRUE(p) << xpmc::model::render(d, file);
  EXPECT_EQ(d.all().size(), 0u) << xpmc::model::render(d, file);
  return p ? *p : kb::Profile{};
}

kb::Scenario scenario_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("s.toml", text);
  auto s = kb::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  return s ? *s : kb::Scenario{};
}

// The loop's diagnostics for the segregation colony under `profile`.
Diagnostics loop_diagnostics(const kb::Profile& profile, const kb::Scenario& scenario = {}) {
  static const auto segregation = xpmc::workload::load_file(example("segregation.lulu"));
  Diagnostics d;
  kb::RobotLoop loop(*segregation->compiled, profile, Mode::lulu, scenario, d);
  return d;
}

std::string all_of(const Diagnostics& d) {
  std::string out;
  for (const auto& x : d.all()) out += "[" + x.code + "] " + x.message + "\n";
  return out;
}

TEST(Hardening, Item3_AProfileMotionAgentTheColonyLacksIsAnError) {
  // the issue's reproduction: with it, `invariant motion == stop` held
  const kb::Profile p = profile_of("[motion]\nagent = \"motoin\"\n");
  const Diagnostics d = loop_diagnostics(p);
  ASSERT_EQ(d.error_count(), 1u) << all_of(d);
  const Diagnostic& e = d.all()[0];
  EXPECT_EQ(e.code, "profile-unknown-agent");
  EXPECT_EQ(e.range.begin.line, 2u);
  EXPECT_EQ(e.range.begin.column, 9u);
  EXPECT_NE(e.message.find("no agent 'motoin'"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("did you mean 'motion'?"), std::string::npos) << e.message;
  // reported in the profile's file, whatever file the caller renders against
  ASSERT_TRUE(e.file);
  const SourceFile other("segregation.lulu", "pi = {};\n");
  const std::string shown = xpmc::model::render(e, other);
  EXPECT_EQ(shown.rfind("p.toml:2:9: error: the colony has no agent 'motoin'", 0), 0u) << shown;
  EXPECT_NE(shown.find("agent = \"motoin\""), std::string::npos) << shown;
}

TEST(Hardening, Item3_AProfileLedAgentTheColonyLacksIsAnError) {
  const Diagnostics d = loop_diagnostics(profile_of("\n[led]\nagent = \"led_rbg\"\n"));
  ASSERT_EQ(d.error_count(), 1u) << all_of(d);
  EXPECT_EQ(d.all()[0].code, "profile-unknown-agent");
  EXPECT_EQ(d.all()[0].range.begin.line, 3u);
  EXPECT_NE(d.all()[0].message.find("did you mean 'led_rgb'?"), std::string::npos) << d.all()[0].message;
  // an input agent too; far from every agent of the colony: no suggestion
  const Diagnostics i = loop_diagnostics(
      profile_of("[[input]]\nagent = \"compass\"\nrequest = \"h\"\nresponses = [\"h_N\", \"h_S\"]\n"));
  ASSERT_EQ(i.error_count(), 1u) << all_of(i);
  EXPECT_EQ(i.all()[0].code, "profile-unknown-agent");
  EXPECT_EQ(i.all()[0].message.find("did you mean"), std::string::npos) << i.all()[0].message;
}

TEST(Hardening, Item3_ProfileObjectsTheColonyNeverMentionsAreWarnings) {
  // a request, a response, an output object, END: each entry can never
  // apply; a profile may serve several colonies, so these are warnings
  const kb::Profile p = profile_of(R"(end = "ENDD"
[[input]]
agent = "command"
request = "d_al"
responses = ["R", "Q_*"]
[motion]
objects = { m_0 = "stop", m_s = "straight" }
[led]
objects = { c_R = "red", yellow = "green" }
)");
  const Diagnostics d = loop_diagnostics(p);
  EXPECT_EQ(d.error_count(), 0u) << all_of(d);
  std::vector<std::string> got;
  for (const auto& x : d.all()) {
    EXPECT_EQ(x.severity, Severity::warning) << x.message;
    EXPECT_EQ(x.code, "profile-unknown-object") << x.message;
    EXPECT_TRUE(x.file) << x.message;
    got.push_back(std::to_string(x.range.begin.line) + ": " + x.message);
  }
  EXPECT_EQ(got, (std::vector<std::string>{
                     "1: the colony has no object 'ENDD' (end), so the colony's message is never sent: did you "
                     "mean 'END'?",
                     "4: the colony has no object 'd_al' (the request of agent 'command'), so this input never "
                     "answers",
                     "5: the colony has no object 'Q_*' (a response for agent 'command'), so it is never given",
                     "7: the colony has no object 'm_s' ([motion] objects), so the motion agent never holds it: did "
                     "you mean 'm_S'?",
                     "9: the colony has no object 'yellow' ([led] objects), so the LED agent never holds it",
                 }));
}

TEST(Hardening, Item3_TheBuiltinProfileNamesAgentsAColonyMayLack) {
  // a colony without a LED agent is fine with the built-in profile (its LED
  // stays off); only names a profile file writes must resolve
  const auto colony = xpmc::workload::load_text("no_led.lulu", R"(pi = {
    A = {m_0, m_S};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {motion};
    motion = ({m_0}; < m_0->m_S >, < m_S->m_0 >);
}
)");
  Diagnostics d;
  kb::RobotLoop loop(*colony->compiled, kb::builtin_profile(), Mode::lulu, {}, d);
  EXPECT_EQ(d.all().size(), 0u) << all_of(d);
  EXPECT_LT(loop.led_agent(), 0);
  EXPECT_GE(loop.motion_agent(), 0);
}

TEST(Hardening, Item3_ScenarioNamesSuggestTheNearestOne) {
  const Diagnostics m = loop_diagnostics(kb::builtin_profile(), scenario_of("messages = [[\"r\"], [\"GG\"]]\n"));
  ASSERT_EQ(m.error_count(), 2u) << all_of(m);
  EXPECT_NE(m.all()[0].message.find("'r' cannot arrive: did you mean 'R'?"), std::string::npos)
      << m.all()[0].message;
  EXPECT_NE(m.all()[1].message.find("'GG' cannot arrive: did you mean 'G'?"), std::string::npos)
      << m.all()[1].message;
  // a request no input agent asks and an answer the input module never gives
  const auto light = xpmc::workload::load_file(example("light_follower.lulu"));
  Diagnostics a;
  kb::RobotLoop loop(*light->compiled, kb::builtin_profile(), Mode::lulu,
                     scenario_of("[answers]\nll = [\"l_S\"]\nl = [\"l_s\"]\n"), a);
  ASSERT_EQ(a.error_count(), 2u) << all_of(a);
  EXPECT_NE(a.all()[0].message.find("does not answer 'l' with 'l_s': did you mean 'l_S'?"), std::string::npos)
      << a.all()[0].message;
  EXPECT_NE(a.all()[1].message.find("no input agent of the colony asks 'll': did you mean 'l'?"), std::string::npos)
      << a.all()[1].message;
}

TEST(Hardening, Item3_ALeaderSendingAnObjectTheFollowerLacksSuggestsOne) {
  const auto segregation = xpmc::workload::load_file(example("segregation.lulu"));
  const kb::Scenario s = scenario_of(
      "links = [[0, 1]]\n[[robot]]\nrole = \"leader\"\nsends = [\"r\"]\n[[robot]]\nrole = \"follower\"\n");
  Diagnostics d;
  kb::SwarmLoop swarm({segregation->compiled.get()}, kb::builtin_profile(), Mode::lulu, s, d);
  ASSERT_EQ(d.error_count(), 1u) << all_of(d);
  EXPECT_EQ(d.all()[0].code, "swarm-message");
  EXPECT_NE(d.all()[0].message.find("does not know: did you mean 'R'?"), std::string::npos) << d.all()[0].message;
}

}  // namespace
