// Issue 20 through `xpmc verify`: every name in a profile and a property
// file resolves, or is a located error with a "did you mean" (item 3), and
// --time-limit covers loading the model or the FSM (item 14).
#include <string>

#include <gtest/gtest.h>

#include "scale_workload.hpp"
#include "exit_codes.hpp"
#include "verify_command.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::cli::VerifyOptions;
using xpmc::testing::contains;
using xpmc::testing::verify;
using xpmc::testing::write;

std::string example(const char* name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }
std::filesystem::path temp_dir(const std::string& name) { return xpmc::testing::temp_dir("readers_" + name); }

TEST(Hardening, Item3_AProfileNamingAnAgentTheColonyLacksIsRefused) {
  // the issue's reproduction: `invariant motion == stop` held over 2 087 states
  const auto dir = temp_dir("profile");
  VerifyOptions o;
  o.file = example("segregation.lulu");
  o.profile = write(dir, "p.toml", "[motion]\nagent = \"motoin\"\n");
  o.properties = {"invariant motion == stop"};
  auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "p.toml:2:9: error: the colony has no agent 'motoin' ([motion] agent), so the robot "
                              "would never move: did you mean 'motion'? [profile-unknown-agent]"))
      << r.err;
  // the same for the LED agent
  o.profile = write(dir, "q.toml", "[led]\nagent = \"led\"\n");
  o.properties = {"invariant led != red"};
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "q.toml:2:9: error: the colony has no agent 'led' ([led] agent)")) << r.err;
  // a profile naming the colony's agents is fine
  o.profile = write(dir, "ok.toml", "[motion]\nagent = \"motion\"\n");
  o.properties = {"reachable motion == straight"};
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
}

TEST(Hardening, Item3_PropertyNamesSuggestTheNearestOne) {
  struct Case {
    std::string file, property, says;
  };
  const Case cases[] = {
      {example("segregation.lulu"), "invariant motion == stpo",
       "<property 1>:1:21: error: 'stpo' is not a value of motion: did you mean 'stop'?"},
      {example("segregation.lulu"), "invariant motoin == stop", "unknown name 'motoin': did you mean 'motion'?"},
      {example("segregation.lulu"), "invariant motin[m_S] == 0", "no agent 'motin': did you mean 'motion'?"},
      {example("segregation.lulu"), "invariant motion[m_s] == 0", "matches 'm_s': did you mean 'm_S'?"},
      {example("segregation.lulu"), "invariant recv[r] == 0", "matches 'r': did you mean 'R'?"},
      {"fsm:segregation", "invariant state != RED_STPO", "'RED_STPO' is not a value of state: did you mean 'RED_STOP'?"},
  };
  for (const auto& c : cases) {
    VerifyOptions o;
    o.file = c.file;
    o.robot = true;
    o.properties = {c.property};
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << c.property << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, c.says)) << c.property << "\n" << r.err;
  }
}

TEST(Hardening, Item3_MotionOfAColonyWithoutTheMotionAgentIsAWarning) {
  const auto dir = temp_dir("no_motion");
  VerifyOptions o;
  o.file = write(dir, "still.lulu", R"(pi = {
    A = {c_0, c_R};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {led_rgb, moton};
    led_rgb = ({c_0}; < c_0->c_R >, < c_R->c_0 >);
    moton = ({e}; < e->e >);
}
)");
  o.robot = true;
  o.properties = {"invariant motion == stop"};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "<property 1>:1:11: warning: the colony has no agent 'motion', which the profile "
                              "'kilobot' says drives the motors, so motion is always stop: did you mean 'moton'? "
                              "[property-no-agent]"))
      << r.err;
}

TEST(Hardening, Item3_AScenarioDirectiveNamingNoFileIsALocatedError) {
  const auto dir = temp_dir("directive");
  VerifyOptions o;
  o.file = example("segregation.lulu");
  o.property_files = {write(dir, "s.props", "no_error;\n%scenario scenarios/nosuch.toml\nno_error;\n")};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "s.props:2:1: error: %scenario names no file 'scenarios/nosuch.toml'")) << r.err;
}

TEST(Hardening, Item14_TheTimeLimitCoversLoadingAModel) {
  // loading 20 000 agents takes far longer than a millisecond (before the
  // fix a model was loaded whatever --time-limit said)
  const auto dir = temp_dir("time_model");
  VerifyOptions o;
  o.file = write(dir, "big.lulu", xpmc::workload::colony_of_agents(20000));
  o.properties = {"no_error"};
  o.time_limit = 0.001;
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "time limit reached while loading")) << r.err;
}

TEST(Hardening, Item14_TheTimeLimitCoversLoadingAnFsm) {
  const auto dir = temp_dir("time_fsm");
  VerifyOptions o;
  o.file = write(dir, "ring.toml", xpmc::workload::fsm_ring(2000));
  o.properties = {"deadlock_free"};
  o.time_limit = 0.001;
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "time limit reached while loading")) << r.err;
}

}  // namespace
