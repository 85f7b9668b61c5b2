// `xpmc verify --engine smt|both`: verdicts, exit codes, traces that
// `xpmc simulate --replay` accepts, the JSON report, k-induction and the
// bit-vector theory from the command line, and what the engine refuses.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "small_models.hpp"
#include "verify_command.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::cli::VerifyOptions;
using xpmc::testing::contains;
using xpmc::testing::replay;
using xpmc::testing::temp_dir;
using xpmc::testing::verify;
using xpmc::testing::write;

// Two agents race for one x: an error in one step.
const char* const kRace = R"(pi = {
    A = {a, x};
    e = e;
    f = f;
    n = 1;
    env = {x};
    B = {p, q};
    p = ({a}; < a<->x >);
    q = ({a}; < a<->x >);
}
)";


TEST(VerifySmt, FindsTheErrorAndWritesATraceThatReplays) {
  const auto dir = temp_dir("smt_race");
  const auto model = write(dir, "race.lulu", kRace);
  VerifyOptions o;
  o.file = model;
  o.engine = "smt";
  o.properties = {"no_error", "deadlock_free", "invariant env[x] <= 1"};
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "engine smt (bounded model checking to depth 20 with integer counts)")) << r.out;
  EXPECT_TRUE(contains(r.out, "an error configuration is reachable in 1 step")) << r.out;
  EXPECT_TRUE(contains(r.out, "violated: 2 hold, 1 violated, 0 inconclusive")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(model, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitViolated) << rr.out << rr.err;  // the replay ends in the error state
    EXPECT_TRUE(contains(rr.out, "every step applies")) << rr.out << rr.err;
    ++traces;
  }
  EXPECT_EQ(traces, 1u);
}

TEST(VerifySmt, JsonReportCarriesTheEngineAndItsFigures) {
  const auto dir = temp_dir("smt_json");
  VerifyOptions o;
  o.file = write(dir, "race.lulu", kRace);
  o.engine = "smt";
  o.json = true;
  o.depth = 5;
  o.properties = {"no_error", "reachable error"};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["engine"], "smt");
  EXPECT_EQ(doc["runs"][0]["exploration"], nullptr);
  EXPECT_EQ(doc["runs"][0]["smt"]["depth"], 5);
  EXPECT_EQ(doc["properties"][0]["verdict"], "violated");
  EXPECT_EQ(doc["properties"][0]["engine"], "smt");
  EXPECT_EQ(doc["properties"][0]["evidence"][0]["trace"]["result"], "error");
  EXPECT_EQ(doc["properties"][1]["verdict"], "holds");
  EXPECT_EQ(doc["properties"][1]["smt"]["depth"], 1);
}

TEST(VerifySmt, InductionProvesWhatExplorationLeavesOpen) {
  const auto dir = temp_dir("smt_pairs");
  VerifyOptions o;
  o.file = write(dir, "pairs.lulu", xpmc::testing::kPairs);
  o.properties = {"invariant env[x] == env[y]"};
  o.depth = 4;
  o.engine = "explicit";
  auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out << r.err;
  o.engine = "smt";
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "no path of up to 4 steps breaks it")) << r.out;
  o.induction = true;
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "proved by 1-induction")) << r.out;
  // both: the explorer stops at its count bound, the SMT engine decides
  o.engine = "both";
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "smt: holds: proved by 1-induction")) << r.out;
}

TEST(VerifySmt, BothEnginesAgreeOnTheCorpus) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& path : xpmc::testing::corpus_files()) {
    VerifyOptions o;
    o.file = path.string();
    o.engine = "both";
    o.depth = 8;
    o.properties = {"no_error", "deadlock_free", "counts_fit(2)"};
    o.expansion.robots = 2;
    o.expansion.robots_given = true;
    const auto r = verify(o);
    EXPECT_NE(r.code, xpmc::cli::kExitInternal) << path << r.out << r.err;
    EXPECT_NE(r.code, xpmc::cli::kExitBadInput) << path << r.out << r.err;
    EXPECT_FALSE(contains(r.err, "internal error")) << path << r.err;
  }
}

TEST(VerifySmt, BitVectorsFindTheWrapOfAGrowingCount) {
  const auto dir = temp_dir("smt_bv");
  VerifyOptions o;
  o.file = write(dir, "pairs.lulu", xpmc::testing::kPairs);
  o.engine = "smt";
  o.theory = "bv";
  o.depth = 520;
  o.properties = {"counts_fit(255)"};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  // one x every two steps: the 256th arrives in step 512
  EXPECT_TRUE(contains(r.out, "firmware-overflow: the count of x in the env of colony pi reaches 256 in 512 steps"))
      << r.out;
}

TEST(VerifySmt, ChecksTheRobotsLoopWithAColonyOrAnFsm) {
  const auto dir = temp_dir("smt_robot");
  VerifyOptions o;
  o.file = (xpmc::testing::source_dir() / "examples" / "segregation.lulu").string();
  o.engine = "smt";
  o.robot = true;
  o.depth = 5;
  o.properties = {"no_error", "reachable led == red",
                  "stopped_red_naive: invariant motion == stop && led == red -> env[R] == 1"};
  o.trace_dir = (dir / "traces").string();
  auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "smt: encoded the robot's loop")) << r.out;
  EXPECT_TRUE(contains(r.out, "a configuration where it fails is reachable in 5 steps")) << r.out;
  // the robot traces replay tick by tick
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(o.file, entry.path().string());
    EXPECT_NE(rr.code, xpmc::cli::kExitBadInput) << entry.path() << rr.out << rr.err;
    ++traces;
  }
  EXPECT_EQ(traces, 2u);  // the witness of reachable, the counterexample of the invariant
  // an FSM: its traces replay through the FSM's own loop
  o = VerifyOptions{};
  o.file = "fsm:segregation";
  o.engine = "smt";
  o.depth = 4;
  o.properties = {"deadlock_free", "reachable state == WHITE_MOVE_RAND", "never_white: invariant led != white"};
  o.trace_dir = (dir / "fsm_traces").string();
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "smt: encoded the robot's loop")) << r.out;
  EXPECT_TRUE(contains(r.out, "a configuration where it fails is reachable in 2 steps")) << r.out;
  traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(o.file, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << rr.out << rr.err;
    ++traces;
  }
  EXPECT_EQ(traces, 2u);  // the witness of reachable, the counterexample of never_white
  // both engines on it, the SMT engine deciding
  o.engine = "both";
  o.trace_dir.clear();
  o.induction = true;
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_FALSE(contains(r.out, "smt: not run here")) << r.out;
  EXPECT_TRUE(contains(r.out, "smt: holds: proved by")) << r.out;
}

TEST(VerifySmt, ChecksASwarmOfRobotsAndItsTracesReplay) {
  const auto dir = temp_dir("smt_swarm");
  const auto examples = xpmc::testing::source_dir() / "examples";
  VerifyOptions o;
  o.file = (examples / "segregation.lulu").string();
  o.scenario = (examples / "scenarios" / "two_leaders.toml").string();
  o.engine = "smt";
  o.depth = 5;
  o.properties = {"no_error", "never_green: invariant robot[4].led != green", "reachable robot[3].led == red",
                  "invariant robot[3].led != green"};
  o.trace_dir = (dir / "traces").string();
  auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "smt: encoded the swarm's loops")) << r.out;
  EXPECT_TRUE(contains(r.out, "swarm: 5 robots (2 followers)")) << r.out;
  EXPECT_TRUE(contains(r.out, "a configuration where it fails is reachable in 4 steps")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(o.file, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << rr.out << rr.err;
    ++traces;
  }
  EXPECT_EQ(traces, 2u);  // the counterexample to never_green, the witness of the reachable
  // both engines: the same verdicts
  o.engine = "both";
  o.trace_dir.clear();
  o.depth = 3;
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_FALSE(contains(r.out, "smt: not run here")) << r.out;
}

TEST(VerifySmt, BothEnginesAgreeOnEveryExampleFile) {
  XPMC_REQUIRE_CORPUS();
  const auto examples = xpmc::testing::source_dir() / "examples";
  // segregation.props up to its 4-follower swarm (614 656 states, minutes
  // for the explorer under the sanitizers)
  std::string text = xpmc::testing::read_text(examples / "segregation.props");
  text = text.substr(0, text.find("%scenario scenarios/segregated.toml"));
  for (std::size_t at = 0; (at = text.find("%scenario scenarios/", at)) != std::string::npos;) {
    text.replace(at, 20, "%scenario " + (examples / "scenarios").string() + "/");
    at += 10;
  }
  const auto dir = temp_dir("smt_examples");
  const std::pair<std::string, std::string> files[] = {
      {(examples / "segregation.lulu").string(), write(dir, "segregation.props", text)},
      {(examples / "light_follower.lulu").string(), (examples / "light_follower.props").string()},
      {(xpmc::testing::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu").string(),
       (examples / "dispersion.props").string()},
      {"fsm:segregation", (examples / "segregation_fsm.props").string()},
      {(examples / "fsm" / "dispersion.toml").string(),
       write(dir, "fsm_dispersion.props",
             "deadlock_free;\ninvariant state == WHITE_STOP -> led == white && motion == stop;\n"
             "reachable state == BLUE_RIGHT;\nlatency motion != stop ~> motion == stop <= 2;\n")},
  };
  for (const auto& [model, props] : files) {
    VerifyOptions o;
    o.file = model;
    o.property_files = {props};
    o.engine = "both";
    o.depth = 3;
    const auto r = verify(o);
    EXPECT_NE(r.code, xpmc::cli::kExitInternal) << model << r.out << r.err;
    EXPECT_NE(r.code, xpmc::cli::kExitBadInput) << model << r.out << r.err;
    EXPECT_FALSE(contains(r.err, "internal error")) << model << r.err;
    if (model.starts_with("fsm:") || model.ends_with(".toml")) {  // FSMs are encoded too, in every scenario
      EXPECT_FALSE(contains(r.out, "smt: not run here")) << model << r.out;
    }
  }
}

TEST(VerifySmt, UnsupportedFormulasAreInconclusiveAndSaySo) {
  const auto dir = temp_dir("smt_ctl");
  VerifyOptions o;
  o.file = write(dir, "race.lulu", kRace);
  o.engine = "smt";
  o.properties = {"AG EF env[x] > 0"};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "needs --engine explicit")) << r.out;
}

}  // namespace
