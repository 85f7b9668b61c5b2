// `xpmc diff` and `xpmc verify` on FSMs through the CLI library: the
// report's verdicts, traces, formulas, sizes and latencies in text and
// JSON, the assumption that changes a verdict, the exit codes, located
// errors for bad controllers; the FSM's properties, traces and replays.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "diff_command.hpp"
#include "verify_testing.hpp"

namespace {

using namespace xpmc;
namespace testing_support = xpmc::testing;
using testing_support::contains;

struct DiffOutcome {
  int code;
  std::string out, err;
};

DiffOutcome diff(cli::DiffOptions options) {
  std::ostringstream out, err;
  const int code = cli::run_diff(options, out, err);
  return {code, out.str(), err.str()};
}

const std::string kSegregation = XPMC_SOURCE_DIR "/examples/segregation.lulu";
const std::string kFsmFile = XPMC_SOURCE_DIR "/examples/fsm/segregation.toml";

TEST(DiffCommand, ColonyAgainstTheFsmIsReportedWithEvidence) {
  cli::DiffOptions o;
  o.a = kSegregation;
  o.b = "fsm:segregation";
  o.json = true;
  const auto r = diff(o);
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "xpmc-diff");
  EXPECT_EQ(j.at("a").at("kind"), "colony");
  EXPECT_EQ(j.at("b").at("kind"), "built-in FSM");
  ASSERT_EQ(j.at("parts").size(), 1u);
  const auto& part = j.at("parts")[0];
  EXPECT_EQ(part.at("sizes").at("a").at("robot_states"), 2869);
  EXPECT_TRUE(part.at("sizes").at("b").at("minimised").at("branching").is_object());
  ASSERT_EQ(part.at("verdicts").size(), 3u);
  for (const auto& v : part.at("verdicts")) {
    EXPECT_EQ(v.at("verdict"), "not equivalent");
    EXPECT_EQ(v.at("trace"), nlohmann::json({"in(R)", "in(R)"}));
    EXPECT_EQ(v.at("trace_side"), "A");
    EXPECT_TRUE(v.at("formula").is_string());
    EXPECT_TRUE(v.at("run_a").at("complete"));
    EXPECT_FALSE(v.at("run_b").at("complete"));
  }
  EXPECT_EQ(part.at("latency").size(), 12u);
  EXPECT_EQ(part.at("latency")[0].at("stimulus"), "B every tick");
  EXPECT_EQ(part.at("latency")[0].at("a").at("max"), 6);
  EXPECT_EQ(part.at("latency")[0].at("b").at("max"), 1);
}

TEST(DiffCommand, TextReportNamesTheRelationsAndTheRuns) {
  cli::DiffOptions o;
  o.a = kSegregation;
  o.b = "fsm:segregation";
  o.equivalences = {"branching"};
  o.assume = {"slow"};
  const auto r = diff(o);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.out, "branching bisimulation: NOT equivalent")) << r.out;
  EXPECT_FALSE(contains(r.out, "strong bisimulation"));
  EXPECT_TRUE(contains(r.out, "shortest distinguishing trace (A can, B cannot): in(R) in(R)")) << r.out;
  EXPECT_TRUE(contains(r.out, "it offers instead: out(led=red, motion=stop, sent={R})")) << r.out;
  EXPECT_TRUE(contains(r.out, "distinguishing formula (true for A, false for B; checked on both)")) << r.out;
  EXPECT_TRUE(contains(r.out, "assuming slow: messages arrive only while the controller is quiet:")) << r.out;
  EXPECT_TRUE(contains(r.out, "latency: ticks from the first tick of the stimulus")) << r.out;
}

TEST(DiffCommand, AnAssumptionThatMakesThemEquivalentIsAnnounced) {
  const std::string a = XPMC_SOURCE_DIR "/tests/fsm_export/fsm/immediate.toml";
  const std::string b = XPMC_SOURCE_DIR "/tests/fsm_export/fsm/delayed.toml";
  cli::DiffOptions o;
  o.a = a;
  o.b = b;
  o.equivalences = {"branching"};
  o.assume = {"slow"};
  const auto r = diff(o);
  EXPECT_EQ(r.code, 1) << r.err;  // as given, they differ
  EXPECT_TRUE(contains(r.out, "=> under this assumption A and B become branching equivalent")) << r.out;
  o.assume.clear();
  o.a = o.b;
  EXPECT_EQ(diff(o).code, 0);
}

TEST(DiffCommand, TheExampleFileIsTheBuiltinAndWritesItsLts) {
  const auto dir = testing_support::temp_dir("diff_lts");
  cli::DiffOptions o;
  o.a = kFsmFile;
  o.b = "fsm:segregation";
  o.no_latency = true;
  o.write_lts = (dir / "lts").string();
  const auto r = diff(o);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"a.aut", "b.aut", "a.strong.aut", "a.branching.aut", "a.trace.aut", "b.trace.aut"}) {
    std::ifstream in(dir / "lts" / f);
    std::string first;
    std::getline(in, first);
    EXPECT_TRUE(first.starts_with("des (")) << f << ": " << first;
  }
}

TEST(DiffCommand, BadInputsExit2WithAReason) {
  auto bad = [](cli::DiffOptions o, const std::string& why) {
    const auto r = diff(o);
    EXPECT_EQ(r.code, 2) << why;
    EXPECT_TRUE(contains(r.err, why)) << r.err;
  };
  cli::DiffOptions o;
  o.a = "fsm:segregation";
  o.b = "fsm:nosuch";
  bad(o, "there is no built-in FSM 'nosuch' (the built-in ones: fsm:segregation, fsm:dispersion)");
  o.b = "/nonexistent/x.toml";
  bad(o, "/nonexistent/x.toml");
  o.b = "fsm:segregation";
  o.observe = "led,colour";
  bad(o, "--observe 'led,colour' is not a comma list of led, motion, sent");
  o.observe = "led";
  o.equivalences = {"weak"};
  bad(o, "unknown equivalence 'weak'");
  o.equivalences.clear();
  o.scenario = XPMC_SOURCE_DIR "/examples/scenarios/two_leaders.toml";
  bad(o, "diff compares one robot's controllers; this scenario is a swarm");
  // a located error in an FSM file
  const auto dir = testing_support::temp_dir("diff_bad");
  o.scenario.clear();
  o.b = testing_support::write(dir, "bad.toml", "initial = \"A\"\n[[state]]\nname = \"B\"\n");
  const auto r = diff(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "bad.toml:1:")) << r.err;
  // a scenario naming an object the FSM cannot receive
  o.b = "fsm:segregation";
  o.scenario = testing_support::write(dir, "s.toml", "messages = [[\"X\"]]\n");
  const auto s = diff(o);
  EXPECT_EQ(s.code, 2);
  EXPECT_TRUE(contains(s.err, "'X' cannot arrive")) << s.err;
}

// Issue 20, item 4: a latency figure that a limit cut is "unknown" in the
// text and in JSON, never "never settles"; diff has --time-limit and
// --max-memory, and what they stop is inconclusive with the limit named.
std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Hardening, Item4_ALatencyCutByTheStateLimitIsUnknownNotNever) {
  cli::DiffOptions o;
  o.a = kSegregation;
  o.b = "fsm:segregation";
  o.max_states = 10;
  o.json = true;
  const auto r = diff(o);
  EXPECT_EQ(r.code, 3) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("result"), "inconclusive");
  const auto& part = j.at("parts")[0];
  for (const auto& v : part.at("verdicts")) {
    EXPECT_EQ(v.at("verdict"), "inconclusive");
    EXPECT_TRUE(contains(v.at("reason").get<std::string>(), "A's loop was not explored to the end: more than 10 "
                                                            "robot states"))
        << v.dump();
  }
  std::size_t unknown = 0;
  for (const auto& row : part.at("latency")) {
    for (const auto& side : {row.at("a"), row.at("b")}) {
      if (side.at("unknown").is_null()) continue;
      ++unknown;
      EXPECT_TRUE(side.at("min").is_null());
      EXPECT_TRUE(side.at("max").is_null());
      EXPECT_FALSE(side.at("may_never_settle").get<bool>());
    }
  }
  EXPECT_GT(unknown, 0u);
  // the text shows the same rows as unknown, and no figure as "never"
  o.json = false;
  const auto t = diff(o);
  EXPECT_EQ(t.code, 3);
  EXPECT_EQ(count_of(t.out, " unknown") - count_of(t.out, "\n    unknown: "), unknown) << t.out;
  EXPECT_FALSE(contains(t.out, "never settles")) << t.out;
  EXPECT_TRUE(contains(t.out, "unknown: more than 10 states under one stimulus")) << t.out;
}

TEST(Hardening, Item4_DiffStopsAtItsTimeAndMemoryLimits) {
  for (const bool memory : {false, true}) {
    cli::DiffOptions o;
    o.a = kSegregation;
    o.b = "fsm:segregation";
    o.json = true;
    if (memory) {
      o.max_memory = "1K";
    } else {
      o.time_limit = 1e-9;
    }
    const std::string limit = memory ? "the memory limit (1024 bytes) was reached" : "the time limit (1e-09 s) was reached";
    const auto r = diff(o);
    EXPECT_EQ(r.code, 3) << r.err;
    if (!memory) {  // the limit covers loading too, and a nanosecond ends it there
      EXPECT_TRUE(contains(r.err, "time limit reached while loading")) << r.err;
      continue;
    }
    const auto part = nlohmann::json::parse(r.out).at("parts")[0];
    for (const auto& v : part.at("verdicts")) {
      EXPECT_EQ(v.at("verdict"), "inconclusive");
      EXPECT_TRUE(contains(v.at("reason").get<std::string>(), limit)) << v.dump();
    }
    EXPECT_FALSE(part.at("sizes").at("a").at("complete").get<bool>());
    ASSERT_FALSE(part.at("latency").empty());
    for (const auto& row : part.at("latency")) {
      for (const auto& side : {row.at("a"), row.at("b")}) {
        ASSERT_TRUE(side.at("unknown").is_string()) << row.dump();
        EXPECT_TRUE(side.at("min").is_null());
      }
    }
  }
  cli::DiffOptions bad;
  bad.a = kSegregation;
  bad.b = "fsm:segregation";
  bad.max_memory = "lots";
  const auto r = diff(bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--max-memory 'lots' is not a size")) << r.err;
}

// ---------------------------------------------------------------------------
// `xpmc verify` on an FSM: the example property file, robot and swarm runs.

TEST(VerifyFsm, TheExamplePropertiesOfTheSegregationFsm) {
  cli::VerifyOptions o;
  o.file = "fsm:segregation";
  o.property_files = {XPMC_SOURCE_DIR "/examples/segregation_fsm.props"};
  o.no_progress = true;
  o.json = true;
  const auto r = testing_support::verify(o);
  EXPECT_EQ(r.code, 1) << r.err;  // one violation on purpose
  const auto j = nlohmann::json::parse(r.out);
  std::map<std::string, std::string> verdicts;
  for (const auto& p : j.at("properties")) verdicts[p.at("name")] = p.at("verdict");
  EXPECT_EQ(verdicts.size(), 22u);
  for (const auto& [name, v] : verdicts) {
    EXPECT_EQ(v, name == "recv_red_starves" ? "violated" : "holds") << name;
  }
  ASSERT_EQ(j.at("runs").size(), 4u);
  EXPECT_EQ(j.at("runs")[0].at("exploration").at("states"), 88);
}

TEST(VerifyFsm, TracesOfAnFsmReplayAndTamperingIsRefused) {
  const auto dir = testing_support::temp_dir("verify_fsm_traces");
  cli::VerifyOptions o;
  o.file = kFsmFile;
  o.properties = {"starves: latency recv[R] ~> led == red;"};
  o.robot = true;
  o.no_progress = true;
  o.trace_dir = (dir / "traces").string();
  const auto r = testing_support::verify(o);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.out, "the FSM: the last message carried G; on RECV_GREEN the transition at line")) << r.out;
  std::filesystem::path trace;
  for (const auto& e : std::filesystem::directory_iterator(dir / "traces")) trace = e.path();
  ASSERT_FALSE(trace.empty());
  const auto ok = testing_support::replay(kFsmFile, trace.string());
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(contains(ok.out, "every tick is allowed and gives the recorded state")) << ok.out;
  // the same trace with another state recorded
  std::ifstream in(trace);
  auto j = nlohmann::json::parse(in);
  std::string state = j.at("steps")[0].at("state");
  state.replace(state.find("GREEN_STOP"), 10, "BLUE_STOP");
  j["steps"][0]["state"] = state;
  const auto tampered = testing_support::write(dir, "tampered.json", j.dump());
  EXPECT_EQ(testing_support::replay(kFsmFile, tampered).code, 2);
  // an FSM's trace is not a colony's
  EXPECT_EQ(testing_support::replay(kSegregation, trace.string()).code, 2);
}

TEST(VerifyFsm, ColonyAtomsAndColonySectionsAreRefused) {
  cli::VerifyOptions o;
  o.file = "fsm:segregation";
  o.properties = {"invariant command[R] <= 1;"};
  o.no_progress = true;
  auto r = testing_support::verify(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "an FSM robot knows state and event")) << r.err;
  const auto dir = testing_support::temp_dir("verify_fsm_colony");
  o.properties.clear();
  o.property_files = {testing_support::write(dir, "c.props", "%colony\nno_error;\n")};
  r = testing_support::verify(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "is an FSM: it runs only in a robot's loop")) << r.err;
  o.property_files.clear();
  o.properties = {"invariant state == NOSUCH -> led == red;"};
  r = testing_support::verify(o);
  EXPECT_EQ(r.code, 2) << r.out;
}

TEST(VerifyFsm, TheFsmAsTheFollowersOfASwarm) {
  // The FSM as followers of the two-leaders swarm: the same run `xpmc
  // verify` makes for the colony, on the FSM.
  cli::VerifyOptions o;
  o.file = "fsm:segregation";
  o.scenario = XPMC_SOURCE_DIR "/examples/scenarios/two_leaders.toml";
  o.properties = {"invariant robot[4].led != blue;", "reachable robot[4].led == white;"};
  o.no_progress = true;
  const auto r = testing_support::verify(o);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "followers running the FSM")) << r.out;
}

}  // namespace
