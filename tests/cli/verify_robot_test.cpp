// `xpmc verify --robot` and `--scenario` through the library entry point:
// the robot's and the swarm's verdicts and exit codes, located errors in
// scenario and profile files, the JSON report, and every trace written
// replaying through `xpmc simulate --replay` (and a tampered one refused).
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "simulate_command.hpp"
#include "verify_command.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::cli::SimulateOptions;
using xpmc::cli::VerifyOptions;

using xpmc::testing::contains;
using xpmc::testing::Outcome;
using xpmc::testing::replay;
using xpmc::testing::verify;
using xpmc::testing::write;

std::filesystem::path temp_dir(const std::string& name) { return xpmc::testing::temp_dir("robot_" + name); }

// command takes what arrived when idle (checking rules: R or nothing, G or
// nothing, so it never halts), drops R and G together, makes c_R and the
// message M_R from R alone, and hands both on through env: led_rgb shows
// c_R, sender puts M_R and END into out_global_env. A message keeps
// command busy 3 ticks, so at most one message in 4 ticks never piles up.
const char* const kFollower = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {r};
    r = {
        A = {R, G, c_R, c_G, M_R, M_G, END};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {command, sender, led_rgb};
        command = ({e, e};
            < e<I=>R/e->e, e<I=>G/e->e >,
            < R->e, G->e >,
            < R->c_R, e->M_R >,
            < G->c_G, e->M_G >,
            < c_R<->e, M_R<->e >,
            < c_G<->e, M_G<->e >);
        sender = ({e, e};
            < e<->M_R, e->END >,
            < e<->M_G, e->END >,
            < M_R<=O>e, END<=O>e >,
            < M_G<=O>e, END<=O>e >);
        led_rgb = ({e, e};
            < e<->c_R, e->e >,
            < e<->c_G, e->e >,
            < c_R->e, e->e >,
            < c_G->e, e->e >);
    };
}
)";

TEST(VerifyRobot, VerdictsAndEveryTraceReplays) {
  const auto dir = temp_dir("robot");
  const auto model = write(dir, "follower.lulu", kFollower);
  const auto scenario = write(dir, "red.toml",
                              "name = \"only red, one message in 4 ticks\"\n"
                              "messages = [[], [\"R\"]]\n"
                              "rate = { at_most = 1, per = 4 }\n");

  VerifyOptions o;
  o.file = model;
  o.scenario = scenario;
  o.properties = {"no_error; deadlock_free; AG EF quiet; counts_fit(255); reachable led == red; invariant led != green;"
                  "reachable sent(M_R); invariant !recv(G); invariant in_global_env[*] <= 1;"
                  "latency recv(R) ~> led == red; reachable motion == straight"};
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "robot: its control loop under profile kilobot")) << r.out;
  EXPECT_TRUE(contains(r.out, "scenario \"only red, one message in 4 ticks\"")) << r.out;
  EXPECT_TRUE(contains(r.out, "holds         reachable led == red")) << r.out;
  EXPECT_TRUE(contains(r.out, "holds         invariant !recv(G)")) << r.out;
  EXPECT_TRUE(contains(r.out, "holds         invariant in_global_env[*] <= 1")) << r.out;
  EXPECT_TRUE(contains(r.out, "explored 14 states and 20 transitions to depth 9: complete")) << r.out;
  // receiving R: taken in the same tick, R -> c_R, c_R to env, led_rgb takes it
  EXPECT_TRUE(contains(r.out, "holds         latency recv(R) ~> led == red\n    min 0 max 3 steps over 4 P-states")) << r.out;
  // the colony has no motion agent: the motors never leave stop
  EXPECT_TRUE(contains(r.out, "VIOLATED      reachable motion == straight")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    ++traces;
    const auto rr = replay(model, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << "\n" << rr.err;
    EXPECT_TRUE(contains(rr.out, "in its control loop: every tick is allowed")) << rr.out;
  }
  EXPECT_GE(traces, 3u);
}

TEST(VerifyRobot, TamperedTraceIsRefused) {
  const auto dir = temp_dir("tamper");
  const auto model = write(dir, "follower.lulu", kFollower);
  VerifyOptions o;
  o.file = model;
  o.robot = true;
  o.count_bound = 3;  // free inputs pile up in in_global_env
  o.properties = {"reachable led == green"};
  o.trace_dir = (dir / "traces").string();
  ASSERT_EQ(verify(o).code, xpmc::cli::kExitHolds);  // a witness holds whatever lies past the bound
  auto path = std::filesystem::directory_iterator(o.trace_dir)->path();
  nlohmann::json t;
  std::ifstream(path) >> t;
  ASSERT_EQ(t["format"], "xpmc-robot-trace");
  ASSERT_GE(t["steps"].size(), 2u);
  // the trace now says another colour arrived in the first tick: allowed
  // (free inputs), but it does not lead to the recorded state
  const bool was_g = t["steps"][0]["received"] == nlohmann::json::array({"G"});
  t["steps"][0]["received"] = nlohmann::json::array({was_g ? "R" : "G"});
  std::ofstream(path) << t.dump(2);
  const auto rr = replay(model, path.string());
  EXPECT_EQ(rr.code, xpmc::cli::kExitBadInput) << rr.out;
  EXPECT_TRUE(contains(rr.err, "tick 1")) << rr.err;
}

TEST(VerifyRobot, JsonReportNamesTheRobotAndItsTraces) {
  const auto dir = temp_dir("json");
  const auto model = write(dir, "follower.lulu", kFollower);
  VerifyOptions o;
  o.file = model;
  o.scenario = write(dir, "r4.toml", "messages = [[], [\"R\"], [\"G\"]]\nrate = { at_most = 1, per = 4 }\n");
  o.json = true;
  o.properties = {"latency recv(R) ~> led == red; reachable led == green"};
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["runs"][0]["robot"]["profile"], "kilobot");
  EXPECT_EQ(doc["runs"][0]["robot"]["scenario"], o.scenario);
  EXPECT_EQ(doc["runs"][0]["robot"]["delivery"], "every-reception");
  EXPECT_EQ(doc["runs"][0]["robot"]["swarm"], false);
  ASSERT_EQ(doc["properties"].size(), 2u);
  const auto& p = doc["properties"][0];
  EXPECT_EQ(p["verdict"], "holds") << p.dump(2);
  // 0: a red robot hears R again; 3: a green one hears R (taken, c_R made,
  // c_R to env, taken by led_rgb), and no G can come within 4 ticks
  EXPECT_EQ(p["latency"]["min"], 0);
  EXPECT_EQ(p["latency"]["max"], 3);
  const auto& w = doc["properties"][1];
  ASSERT_EQ(w["evidence"].size(), 1u);
  const auto& t = w["evidence"][0]["trace"];
  EXPECT_EQ(t["format"], "xpmc-robot-trace");
  ASSERT_EQ(t["steps"].size(), 4u);
  EXPECT_EQ(t["steps"][0]["received"], nlohmann::json::array({"G"}));
  EXPECT_EQ(t["steps"].back()["led"], "green");
}

TEST(VerifyRobot, SwarmVerdictsAndTraces) {
  const auto dir = temp_dir("swarm");
  const auto model = write(dir, "follower.lulu", kFollower);
  const auto scenario = write(dir, "swarm.toml",
                              "name = \"two leaders, two followers\"\n"
                              "hearing = \"always\"\n"
                              "links = [[0, 2], [1, 3], [2, 3]]\n"
                              "[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\nled = \"red\"\n"
                              "[[robot]]\nrole = \"leader\"\nsends = [\"G\"]\nled = \"green\"\n"
                              "[[robot]]\nrole = \"follower\"\n"
                              "[[robot]]\nrole = \"follower\"\n");
  VerifyOptions o;
  o.file = model;
  o.scenario = scenario;
  o.count_bound = 4;
  o.properties = {"reachable robot[2].led == red; invariant robot[2].led != green;"
                  "reachable robot[3].led == green && robot[2].led == red; invariant robot[0].led == red"};
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);
  EXPECT_TRUE(contains(r.out, "swarm: 4 robots (2 followers running the colony), 3 links, messages heard in every "
                              "tick"))
      << r.out;
  EXPECT_TRUE(contains(r.out, "holds         reachable robot[2].led == red")) << r.out;
  EXPECT_TRUE(contains(r.out, "holds         reachable robot[3].led == green && robot[2].led == red")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    ++traces;
    const auto rr = replay(model, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << "\n" << rr.err;
    EXPECT_TRUE(contains(rr.out, "of the swarm of")) << rr.out;
  }
  EXPECT_GE(traces, 2u);

  VerifyOptions bad = o;
  bad.trace_dir.clear();
  bad.properties = {"reachable led == red"};
  const auto b = verify(bad);
  EXPECT_EQ(b.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(b.err, "in a swarm, name the robot")) << b.err;
}

// Issue 20, item 19: the crowd run found one path three times (the count
// past the bound, the firmware overflow and counts_fit): it is printed once
// and referred to after, while every trace file is still written whole.
TEST(Hardening, Item19_EachCounterexampleIsPrintedOnce) {
  const auto dir = temp_dir("crowd_once");
  VerifyOptions o;
  o.file = XPMC_SOURCE_DIR "/examples/segregation.lulu";
  o.scenario = XPMC_SOURCE_DIR "/examples/scenarios/crowd.toml";
  o.properties = {"crowd_overflows: counts_fit(255)"};
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.err;
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = r.out.find(what); at != std::string::npos; at = r.out.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("      tick 384:"), 1u) << r.out;
  EXPECT_EQ(count("the path of 384 ticks printed above for bound-exceeded"), 2u) << r.out;
  EXPECT_TRUE(contains(r.out, "firmware-overflow: robot 2")) << r.out;
  EXPECT_TRUE(contains(r.out, "VIOLATED      crowd_overflows: counts_fit(255)")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    ++traces;
    const auto rr = replay(o.file, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << "\n" << rr.err;
  }
  EXPECT_EQ(traces, 3u);
}

TEST(VerifyRobot, BadScenarioAndProfileFilesAreLocatedErrors) {
  const auto dir = temp_dir("bad");
  const auto model = write(dir, "follower.lulu", kFollower);
  struct Case {
    std::string scenario, where, code;
  };
  const Case cases[] = {
      {"messages = [[\"R\"]]\nspeed = 3\n", "bad.toml:2:9", "scenario-value"},
      {"messages = [[\"R\"], [\"X\"]]\n", "bad.toml:1:12", "scenario-object"},
      {"rate = { at_most = 5, per = 2 }\n", "bad.toml:1:8", "scenario-value"},
      {"messages = [[\"R\"\n", "bad.toml:1:", "scenario-syntax"},
      {"links = [[0, 1]]\n[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\n[[robot]]\nrole = \"follower\"\n"
       "[[robot]]\nrole = \"boss\"\n",
       "bad.toml:8:8", "scenario-value"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.scenario);
    VerifyOptions o;
    o.file = model;
    o.scenario = write(dir, "bad.toml", c.scenario);
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out;
    EXPECT_TRUE(contains(r.err, c.where)) << r.err;
    EXPECT_TRUE(contains(r.err, c.code)) << r.err;
  }
  // An object that travels needs an id below the profile's message limit.
  VerifyOptions o;
  o.file = model;
  o.profile = write(dir, "tight.toml", "message_id_limit = 2\n");
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out;
  EXPECT_TRUE(contains(r.err, "message-id-limit")) << r.err;
  EXPECT_TRUE(contains(r.err, "'G' arrives in messages")) << r.err;
  // a missing scenario file
  o.profile.clear();
  o.scenario = (dir / "missing.toml").string();
  EXPECT_EQ(verify(o).code, xpmc::cli::kExitBadInput);
}

// A property file's sections: %robot, %scenario PATH (relative to the file)
// and %colony each start a run of their own; an unknown directive is a
// located error.
TEST(VerifyRobot, DirectivesSplitAPropertyFileIntoRuns) {
  const auto dir = temp_dir("directives");
  const auto model = write(dir, "follower.lulu", kFollower);
  write(dir, "red.toml", "messages = [[], [\"R\"]]\nrate = { at_most = 1, per = 4 }\n");
  VerifyOptions o;
  o.file = model;
  o.json = true;
  o.property_files = {write(dir, "all.props",
                            "# the colony alone: it halts at once (nothing answers its check)\n"
                            "alone: deadlock_free;\n"
                            "%robot\n"
                            "loop_green: reachable led == green;\n"
                            "  %scenario red.toml\n"
                            "red_never_green: invariant led != green;\n"
                            "red_states: counts_fit(1);\n"
                            "%colony\n"
                            "alone_again: no_error;\n")};
  o.count_bound = 3;
  const auto r = verify(o);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["runs"].size(), 3u) << r.out;
  EXPECT_TRUE(doc["runs"][0]["robot"].is_null());  // the colony alone, twice: one run
  EXPECT_TRUE(doc["runs"][1]["robot"]["scenario"].is_null());
  EXPECT_EQ(doc["runs"][2]["robot"]["scenario"], (dir / "red.toml").string());
  EXPECT_EQ(doc["runs"][2]["exploration"]["states"], 14);
  ASSERT_EQ(doc["properties"].size(), 5u);
  std::map<std::string, std::pair<std::string, int>> got;
  for (const auto& p : doc["properties"]) got[p["name"]] = {p["verdict"], p["run"]};
  EXPECT_EQ(got["alone"], std::make_pair(std::string("holds"), 0));
  EXPECT_EQ(got["alone_again"], std::make_pair(std::string("holds"), 0));
  EXPECT_EQ(got["loop_green"], std::make_pair(std::string("holds"), 1));
  EXPECT_EQ(got["red_never_green"], std::make_pair(std::string("holds"), 2));
  EXPECT_EQ(got["red_states"], std::make_pair(std::string("holds"), 2));
  // properties keep their lines: the source of red_states is line 7
  for (const auto& p : doc["properties"]) {
    if (p["name"] == "red_states") {
      EXPECT_TRUE(contains(p["source"].get<std::string>(), "all.props:7:1")) << p["source"];
    }
  }

  o.property_files = {write(dir, "bad.props", "no_error;\n  %scenery red.toml\n")};
  o.json = false;
  const auto b = verify(o);
  EXPECT_EQ(b.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(b.err, "bad.props:2:3: error: unknown directive '%scenery red.toml'")) << b.err;
}

// The second example: the corpus's dispersion controller with
// examples/dispersion.props, every verdict and the size of each run.
TEST(VerifyRobot, TheDispersionControllerOfTheCorpus) {
  XPMC_REQUIRE_CORPUS();
  VerifyOptions o;
  o.file = (xpmc::testing::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu").string();
  o.property_files = {std::string(XPMC_SOURCE_DIR) + "/examples/dispersion.props"};
  o.json = true;
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["runs"].size(), 3u);
  // free answers; always S_all (it moves at random for ever); always
  // B_all (it stops with a white LED and stays so)
  const std::pair<int, int> sizes[] = {{61, 76}, {37, 45}, {11, 11}};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(doc["runs"][i]["exploration"]["states"], sizes[i].first) << i;
    EXPECT_EQ(doc["runs"][i]["exploration"]["transitions"], sizes[i].second) << i;
    EXPECT_EQ(doc["runs"][i]["exploration"]["complete"], true) << i;
  }
  ASSERT_EQ(doc["properties"].size(), 21u);
  for (const auto& p : doc["properties"]) {
    EXPECT_EQ(p["verdict"], "holds") << p["name"] << ": " << p["message"];
    EXPECT_FALSE(contains(p["message"].get<std::string>(), "vacuously")) << p["name"];
    if (p["name"] == "near_moves" || p["name"] == "far_stops") {
      // the answer is in env after its tick; the command takes it, publishes
      // the motion object, the motion agent takes it: 3 ticks at most
      EXPECT_EQ(p["latency"]["min"], 0) << p["name"];
      EXPECT_EQ(p["latency"]["max"], 3) << p["name"];
    }
  }
}

// The corpus's other dispersion controller, which asks about one neighbour
// at a time: it halts when no neighbour is close (msg_distance cannot pass
// B_all on), and examples/dispersion_next.props says which properties fail
// for that reason.
TEST(VerifyRobot, TheDispersionControllerWithNextHaltsWhenNoNeighbourIsClose) {
  XPMC_REQUIRE_CORPUS();
  VerifyOptions o;
  o.file = (xpmc::testing::corpus_dir() / "lulu_kilobot_c__test_disperse_with_next.lulu").string();
  o.property_files = {std::string(XPMC_SOURCE_DIR) + "/examples/dispersion_next.props"};
  o.expansion.robots = 3;
  o.expansion.id = 0;
  o.expansion.robots_given = true;
  o.json = true;
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["runs"].size(), 1u);
  EXPECT_EQ(doc["runs"][0]["exploration"]["states"], 100);
  EXPECT_EQ(doc["runs"][0]["exploration"]["transitions"], 147);
  const std::set<std::string> violated{"no_halt", "green_straight", "keeps_asking", "reach_stop_white"};
  ASSERT_EQ(doc["properties"].size(), 14u);
  for (const auto& p : doc["properties"]) {
    const std::string name = p["name"];
    EXPECT_EQ(p["verdict"], violated.count(name) ? "violated" : "holds") << name << ": " << p["message"];
    if (name == "no_halt") {
      const auto& t = p["evidence"].at(0)["trace"];
      ASSERT_EQ(t["steps"].size(), 3u);  // d_next out, taken, answered B_all: nothing can act
      EXPECT_EQ(t["steps"][2]["answers"][0]["response"], "B_all");
      EXPECT_EQ(t["steps"][2]["status"], "halted");
      EXPECT_EQ(t["result"], "halted");
    }
    if (name == "near_moves") {
      EXPECT_EQ(p["latency"]["min"], 0);
      EXPECT_EQ(p["latency"]["max"], 3);
    }
  }
}

}  // namespace
