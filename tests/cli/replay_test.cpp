// Issue 20, item 2: `xpmc simulate --replay` re-derives every field of a
// trace and refuses any mismatch with exit 2, naming the step (or tick)
// and the field. Each test takes a genuine trace from a real `verify` or
// `simulate` run, mutates it as the issue's reproductions do, and checks
// the refusal; the genuine traces of a few runs (colony, P swarm, robot,
// swarm, FSM, lasso, halted, error, count bound) still replay.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "simulate_command.hpp"
#include "verify_testing.hpp"

namespace {

using nlohmann::json;
using xpmc::cli::SimulateOptions;
using xpmc::cli::VerifyOptions;
using xpmc::testing::contains;
using xpmc::testing::Outcome;

std::filesystem::path dir_of(const std::string& name) { return xpmc::testing::temp_dir("replay_" + name); }

std::string example(const std::string& name) { return (xpmc::testing::source_dir() / "examples" / name).string(); }
std::string corpus(const std::string& stem) { return (xpmc::testing::corpus_dir() / (stem + ".lulu")).string(); }

// The traces `verify` writes for `o` (into DIR/traces), by file name.
std::map<std::string, json> verify_traces(VerifyOptions o, const std::filesystem::path& dir) {
  o.trace_dir = (dir / "traces").string();
  const Outcome r = xpmc::testing::verify(o);
  EXPECT_TRUE(r.code == xpmc::cli::kExitHolds || r.code == xpmc::cli::kExitViolated) << r.out << r.err;
  std::map<std::string, json> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir, ec)) {
    std::ifstream in(entry.path());
    out[entry.path().filename().string()] = json::parse(in);
  }
  return out;
}

// Replays `trace` (written to DIR/NAME) against `model`.
Outcome replay(const std::string& model, const json& trace, const std::filesystem::path& dir,
               const std::string& name = "mutated.json") {
  const std::string path = xpmc::testing::write(dir, name, trace.dump(2));
  return xpmc::testing::replay(model, path);
}

// The replay refuses `trace` with exit 2 and a message holding `says`.
void expect_refused(const std::string& model, const json& trace, const std::filesystem::path& dir,
                    const std::string& says) {
  const Outcome r = replay(model, trace, dir);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << "expected: " << says << "\n" << r.out << r.err;
  EXPECT_TRUE(contains(r.err, says)) << "expected: " << says << "\ngot: " << r.err;
}

// A colony whose only agent makes c_G once and then has nothing to do: in
// a robot, the LED turns green in tick 1 and the colony halts in tick 2.
const char* const kHalting = R"(pswarm = {
    C = {r};
    r = {
        A = {a, c_G};
        e = e;
        f = f;
        n = 1;
        env = {};
        B = {led_rgb};
        led_rgb = ({a};
            < a->c_G >);
    };
}
)";

// A robot that broadcasts M from tick 3 on: it makes M and END, then puts
// both into out_global_env, for ever.
const char* const kSender = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {r};
    r = {
        A = {M, END};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {sender};
        sender = ({e, e};
            < e->M, e->END >,
            < M<=O>e, END<=O>e >);
    };
}
)";

// Two followers running kSender; robot 1 hears robot 0.
const char* const kPair =
    "name = \"two followers, 1 hears 0\"\n"
    "links = [[0, 1]]\n"
    "[[robot]]\nrole = \"follower\"\n"
    "[[robot]]\nrole = \"follower\"\n";

// Two agents both taking the only x: the second one errs at step 1.
const char* const kRace =
    "pi = {\n    A = {a, x};\n    e = e;\n    f = f;\n    n = 1;\n    env = {x};\n    B = {p, q};\n"
    "    p = ({a}; < a<->x >);\n    q = ({a}; < a<->x >);\n}\n";

// The deadlock of lulu_pcol_sim__input_wait_signal: 81 steps to a halted configuration.
json wait_signal_deadlock(const std::filesystem::path& dir) {
  VerifyOptions o;
  o.file = corpus("lulu_pcol_sim__input_wait_signal");
  o.properties = {"deadlock_free"};
  auto traces = verify_traces(o, dir);
  EXPECT_EQ(traces.size(), 1u);
  return traces.empty() ? json() : traces.begin()->second;
}

TEST(Hardening, Item2_CutDeadlockTraceIsRefused) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("cut");
  const std::string model = corpus("lulu_pcol_sim__input_wait_signal");
  const json trace = wait_signal_deadlock(dir);
  ASSERT_EQ(trace["steps"].size(), 81u);
  ASSERT_EQ(trace["result"], "halted");
  ASSERT_EQ(trace["loop_start"], 81);
  ASSERT_EQ(trace["evidence"], "a shortest path to a halted state (no agent can act)");
  EXPECT_EQ(replay(model, trace, dir, "genuine.json").code, xpmc::cli::kExitHolds);

  // cut to 40 of its 81 steps, and to none: still claiming 'halted'
  json cut = trace;
  cut["steps"].erase(cut["steps"].begin() + 40, cut["steps"].end());
  expect_refused(model, cut, dir,
                 "step 40: result: the trace claims 'halted' but agent 'AG_command' can still apply program 1");
  json none = trace;
  none["steps"] = json::array();
  expect_refused(model, none, dir,
                 "step 0: result: the trace claims 'halted' but agent 'AG_command' can still apply program 1");
  // ... made consistent but for the evidence: a path (no loop) ending after step 40
  cut["result"] = "path";
  cut.erase("loop_start");
  cut["final"] = cut["steps"].back()["configuration"];
  expect_refused(
      model, cut, dir,
      "step 40: evidence: 'a shortest path to a halted state (no agent can act)', but agent 'AG_command' can "
      "still apply program 1");
  // the whole path, called a path: its evidence says it ends in a halted state, which repeats
  json path = trace;
  path["result"] = "path";
  path.erase("loop_start");
  expect_refused(model, path, dir,
                 "step 81: evidence: 'a shortest path to a halted state (no agent can act)', but the "
                 "trace does not end in a terminal configuration that repeats (loop_start 81)");
  // halted without loop_start, and a halted state called a lasso
  json halted = trace;
  halted.erase("loop_start");
  expect_refused(model, halted, dir, "loop_start: missing: a halted trace ends in a terminal configuration");
  json lasso = trace;
  lasso["result"] = "lasso";
  expect_refused(model, lasso, dir, "step 81: result: the trace claims 'lasso' but its last configuration is terminal");
}

TEST(Hardening, Item2_LoopStartIsChecked) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("loop");
  // a colony's lasso: AF error never comes, the run cycles
  const std::string generic = corpus("lulu_pcol_sim__input_generic");
  VerifyOptions o;
  o.file = generic;
  o.properties = {"AF error"};
  auto traces = verify_traces(o, dir / "colony");
  ASSERT_EQ(traces.size(), 1u);
  const json colony = traces.begin()->second;
  ASSERT_EQ(colony["result"], "lasso");
  ASSERT_EQ(colony["loop_start"], 1);
  ASSERT_EQ(colony["steps"].size(), 2u);
  EXPECT_EQ(replay(generic, colony, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  for (const json& bad : {json(-1), json(99999), json(1.0), json("1")}) {
    json t = colony;
    t["loop_start"] = bad;
    expect_refused(generic, t, dir,
                   "loop_start: " + bad.dump() +
                       " is not a position in the trace: it has 2 steps, so loop_start is 0 (the "
                       "initial configuration) to 2");
  }
  json wrong = colony;
  wrong["loop_start"] = 0;
  expect_refused(generic, wrong, dir, "step 2: loop_start: the loop does not close: the configuration after step 0 is");
  wrong["loop_start"] = 2;
  expect_refused(generic, wrong, dir, "step 2: loop_start: 2 says the last configuration is terminal and repeats, but");
  json no_loop = colony;
  no_loop.erase("loop_start");
  expect_refused(generic, no_loop, dir, "loop_start: missing: a lasso says where its loop starts");
  json path = colony;
  path["result"] = "path";
  expect_refused(generic, path, dir, "loop_start: a path has no loop");

  // the SMT engine's lasso has no loop_start: its last configuration repeats an earlier one
  o.engine = "smt";
  o.depth = 8;
  o.properties = {"AF halted"};
  traces = verify_traces(o, dir / "smt");
  ASSERT_EQ(traces.size(), 1u);
  const json smt = traces.begin()->second;
  ASSERT_EQ(smt["evidence"],
            "a path on which the response never comes (a lasso: its last configuration repeats an earlier one, or is "
            "terminal)");
  ASSERT_FALSE(smt.contains("loop_start"));
  ASSERT_EQ(smt["steps"].size(), 2u);
  EXPECT_EQ(replay(generic, smt, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  json cut = smt;
  cut["steps"].erase(cut["steps"].end() - 1);
  cut["final"] = cut["steps"].back()["configuration"];
  expect_refused(generic, cut, dir,
                 "step 1: evidence: 'a path on which the response never comes (a lasso: its last configuration repeats "
                 "an earlier one, or is terminal)', but the trace has no loop_start, and its last configuration repeats "
                 "no earlier one and is not terminal");

  // a robot's lasso: the light follower that never turns green in the dark
  const std::string follower = example("light_follower.lulu");
  o = {};
  o.file = follower;
  o.robot = true;
  o.properties = {"AF led == green"};
  traces = verify_traces(o, dir / "robot");
  ASSERT_EQ(traces.size(), 1u);
  const json robot = traces.begin()->second;
  ASSERT_EQ(robot["result"], "lasso");
  ASSERT_EQ(robot["loop_start"], 5);
  ASSERT_EQ(robot["steps"].size(), 10u);
  EXPECT_EQ(replay(follower, robot, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  for (const json& bad : {json(-1), json(99999)}) {
    json t = robot;
    t["loop_start"] = bad;
    expect_refused(follower, t, dir, "loop_start: " + bad.dump() + " is not a position in the trace: it has 10 ticks");
  }
  json empty = robot;
  empty["profile"] = "";  // not the built-in profile by another name
  expect_refused(follower, empty, dir, "profile: empty: it is \"kilobot\" (the built-in profile) or a profile file");
  empty = robot;
  empty["scenario"] = "";
  expect_refused(follower, empty, dir, "scenario: empty: it is a scenario file, or null for free inputs");
  wrong = robot;
  wrong["loop_start"] = 4;
  expect_refused(follower, wrong, dir, "tick 10: loop_start: the loop does not close: the state after tick 4 is");
}

TEST(Hardening, Item2_FinalAndEvidenceAreCompared) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("final");
  const std::string model = corpus("lulu_pcol_sim__input_wait_signal");
  const json trace = wait_signal_deadlock(dir);
  json t = trace;
  t["final"] = trace["steps"][79]["configuration"];
  expect_refused(model, t, dir,
                 "step 81: final: the trace says\n  " + trace["steps"][79]["configuration"].get<std::string>());
  t = trace;
  t["evidence"] = "a shortest path to an error state (a rule found its object missing)";
  expect_refused(model, t, dir,
                 "step 81: evidence: 'a shortest path to an error state (a rule found its object missing)', "
                 "but the last configuration is no error state");
  t["evidence"] = "the initial configuration";
  expect_refused(model, t, dir, "step 81: evidence: 'the initial configuration', but the trace has 81 steps");
  t["evidence"] = "";
  expect_refused(model, t, dir, "evidence: empty");

  // a count: the firmware's overflow in the crowd, found with a count bound of 4
  const std::string segregation = example("segregation.lulu");
  VerifyOptions o;
  o.file = segregation;
  o.scenario = example("scenarios/crowd.toml");
  o.count_bound = 4;
  o.properties = {"reachable robot[2].led == red"};
  auto traces = verify_traces(o, dir / "crowd");
  ASSERT_EQ(traces.count("01-bound_exceeded.json"), 1u);
  const json bound = traces["01-bound_exceeded.json"];
  ASSERT_EQ(bound["evidence"],
            "a shortest path to a state where robot 2: the count of R in in_global_env passes the count bound 4");
  EXPECT_EQ(replay(segregation, bound, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  // cut by one tick: the count has not passed the bound yet
  t = bound;
  t["steps"].erase(t["steps"].end() - 1);
  t["final"] = t["steps"].back()["state"];
  expect_refused(segregation, t, dir,
                 ": evidence: 'a shortest path to a state where robot 2: the count of R in "
                 "in_global_env passes the count bound 4', but robot 2: the count of R in "
                 "in_global_env is 4 in the last state, within the bound");
  t = bound;
  t["evidence"] = "a shortest path to a state where robot 2: the count of R in in_global_env is 9";
  expect_refused(segregation, t, dir, "robot 2: the count of R in in_global_env is 5 in the last state");
  t["evidence"] = "a shortest path to a state where robot 2: the count of Q in in_global_env is 5";
  expect_refused(segregation, t, dir, "nothing the model counts is 'robot 2: the count of Q in in_global_env'");

  // a robot: its final state and a claim it does not show
  const std::string follower = example("light_follower.lulu");
  o = {};
  o.file = follower;
  o.robot = true;
  o.properties = {"AF led == green"};
  traces = verify_traces(o, dir / "robot");
  ASSERT_EQ(traces.size(), 1u);
  const json robot = traces.begin()->second;
  t = robot;
  t["final"] = robot["steps"][3]["state"];
  expect_refused(follower, t, dir, "tick 10: final: the trace says");
  t = robot;
  t["evidence"] = "a terminal state, which repeats";
  expect_refused(follower, t, dir,
                 "tick 10: evidence: 'a terminal state, which repeats', but the trace does not end in a "
                 "terminal state that repeats (loop_start 10)");
}

TEST(Hardening, Item2_RobotTickLedMotionSentAreCompared) {
  const auto dir = dir_of("robot");
  const std::string follower = example("light_follower.lulu");
  VerifyOptions o;
  o.file = follower;
  o.robot = true;
  o.properties = {"AF led == green"};
  auto traces = verify_traces(o, dir / "follower");
  ASSERT_EQ(traces.size(), 1u);
  const json robot = traces.begin()->second;
  ASSERT_EQ(robot["steps"][4]["led"], "red");
  ASSERT_EQ(robot["steps"][4]["motion"], "left");
  json t = robot;
  t["steps"][4]["led"] = "green";
  expect_refused(follower, t, dir,
                 "tick 5: led: the trace says 'green', but the ticks that lead to the recorded state have 'red'");
  t = robot;
  t["steps"][4]["motion"] = "right";
  expect_refused(follower, t, dir,
                 "tick 5: motion: the trace says 'right', but the ticks that lead to the recorded state have 'left'");
  t["steps"][4]["motion"] = "sideways";
  expect_refused(follower, t, dir, "tick 5: motion: 'sideways' is no motion");
  // the light sensor's answer, and the configuration
  ASSERT_EQ(robot["steps"][1]["answers"], json::parse(R"([{"agent": "light_sensor", "response": "l_S"}])"));
  t = robot;
  t["steps"][1]["answers"][0]["response"] = "l_B";
  expect_refused(follower, t, dir,
                 "tick 2: answers: the trace says [{\"agent\":\"light_sensor\",\"response\":\"l_B\"}], but the "
                 "ticks that lead to the recorded state have [{\"agent\":\"light_sensor\",\"response\":\"l_S\"}]");
  t = robot;
  t["steps"][2]["configuration"] = robot["steps"][1]["configuration"];
  expect_refused(follower, t, dir, "tick 3: configuration: the trace says");
  // a tick's choices: a program as a float, a duplicated agent
  t = robot;
  t["steps"][2]["choices"][0]["program"] = 3.5;
  expect_refused(follower, t, dir, "tick 3: choices[0].program: 3.5 is not a program number (an integer)");
  t = robot;
  t["steps"][4]["choices"].push_back(robot["steps"][4]["choices"][0]);
  expect_refused(follower, t, dir,
                 "tick 5: choices[3].agent: agent 'command' of colony 'pi_light' is chosen twice (also in "
                 "choices[0])");

  // sent: a robot that broadcasts M from tick 3 on
  const std::string sender = xpmc::testing::write(dir, "sender.lulu", kSender);
  o = {};
  o.file = sender;
  o.robot = true;
  o.properties = {"reachable sent[M]"};
  traces = verify_traces(o, dir / "sender");
  ASSERT_EQ(traces.size(), 1u);
  const json sends = traces.begin()->second;
  ASSERT_EQ(sends["steps"].size(), 3u);
  ASSERT_EQ(sends["steps"][2]["sent"], json::array({"M"}));
  EXPECT_EQ(replay(sender, sends, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  t = sends;
  t["steps"][2]["sent"] = json::array();
  expect_refused(sender, t, dir,
                 "tick 3: sent: the trace says [], but the ticks that lead to the recorded state have [\"M\"]");
  t = sends;
  t["steps"][1]["sent"] = json::array({"M"});
  expect_refused(sender, t, dir,
                 "tick 2: sent: the trace says [\"M\"], but the ticks that lead to the recorded state have []");
  t["steps"][1]["sent"] = json::array({"X"});
  expect_refused(sender, t, dir, "tick 2: sent[0]: 'X' is no object of the colony");
  t = sends;
  t["steps"][0]["received"] = json::array({"M"});
  expect_refused(sender, t, dir, "tick 1: received: the trace says [\"M\"], but the ticks that");

  // a robot that halts in tick 2: cut to 1 tick, still 'halted'
  const std::string halting = xpmc::testing::write(dir, "halting.lulu", kHalting);
  o = {};
  o.file = halting;
  o.robot = true;
  o.properties = {"deadlock_free"};
  traces = verify_traces(o, dir / "halting");
  ASSERT_EQ(traces.size(), 1u);
  const json halted = traces.begin()->second;
  ASSERT_EQ(halted["result"], "halted");
  ASSERT_EQ(halted["steps"].size(), 2u);
  EXPECT_EQ(replay(halting, halted, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  t = halted;
  t["steps"].erase(t["steps"].end() - 1);
  t["final"] = t["steps"].back()["state"];
  t["loop_start"] = 1;
  expect_refused(halting, t, dir, "tick 1: result: the trace claims 'halted' but the robot has not halted");
  t = halted;
  t["steps"][1]["status"] = "finished";
  expect_refused(
      halting, t, dir,
      "tick 2: status: the trace says 'finished', but the ticks that lead to the recorded state have 'halted'");
  t = halted;
  t["result"] = "path";
  t.erase("loop_start");
  expect_refused(halting, t, dir, "tick 2: result: the trace claims 'path' but the robot halted");
  // ... and a tick after the halt
  t = halted;
  t["steps"].push_back(halted["steps"][1]);
  t["steps"][2]["tick"] = 3;
  expect_refused(halting, t, dir, "tick 3: tick: no tick follows the state before it (the robot halted)");
}

TEST(Hardening, Item2_SwarmHeardIsCheckedAgainstTheTopology) {
  const auto dir = dir_of("swarm");
  // the crowd: one follower (robot 2) hears two red leaders in every tick
  const std::string segregation = example("segregation.lulu");
  VerifyOptions o;
  o.file = segregation;
  o.scenario = example("scenarios/crowd.toml");
  o.count_bound = 4;
  o.properties = {"reachable robot[2].led == red"};
  auto traces = verify_traces(o, dir / "crowd");
  ASSERT_EQ(traces.count("02-reachable_robot_2__led____red.json"), 1u);
  const json crowd = traces["02-reachable_robot_2__led____red.json"];
  ASSERT_EQ(crowd["steps"][0]["heard"], json::parse("[[0, 2], [1, 2]]"));
  ASSERT_EQ(crowd["steps"][0]["robots"][0]["received"], json::array({"R", "R"}));
  EXPECT_EQ(replay(segregation, crowd, dir, "genuine.json").code, xpmc::cli::kExitHolds);

  json t = crowd;
  t["steps"][0]["heard"].push_back({0, 1});
  expect_refused(segregation, t, dir,
                 "tick 1: heard[2]: [0, 1] is no link of the scenario (its links: [0, 2], [1, 2])");
  t = crowd;
  t["steps"][0]["heard"].push_back({2, 2});
  expect_refused(segregation, t, dir, "tick 1: heard[2]: [2, 2] is a self-link: a robot does not hear itself");
  t = crowd;
  t["steps"][0]["heard"].push_back({0, 2});
  expect_refused(segregation, t, dir, "tick 1: heard[2]: link [0, 2] is heard twice");
  t = crowd;
  t["steps"][0]["heard"][0] = {0, 99};
  expect_refused(segregation, t, dir, "tick 1: heard[0]: the scenario has no robot 99 (it has robots 0 to 2)");
  // hearing = "always": a link that carries a message cannot go unheard
  t = crowd;
  t["steps"][0]["heard"] = json::parse("[[0, 2]]");
  expect_refused(segregation, t, dir,
                 "tick 1: heard: the trace says [[0,2]], but the ticks that lead to the recorded state "
                 "have [[0,2],[1,2]] (hearing = \"always\"");
  t = crowd;
  t["steps"][1]["robots"][0]["robot"] = 99;
  expect_refused(segregation, t, dir, "tick 2: robots[0].robot: the scenario has no robot 99 (it has robots 0 to 2)");
  t["steps"][1]["robots"][0]["robot"] = 0;
  expect_refused(segregation, t, dir, "tick 2: robots[0].robot: robot 0 is a leader: it has no tick");
  t = crowd;
  t["steps"][1]["robots"][0]["received"] = json::array({"R", "R", "R"});
  expect_refused(segregation, t, dir,
                 "tick 2: robot 2: received: the trace says [\"R\",\"R\",\"R\"], but the ticks that lead "
                 "to the recorded state have [\"R\",\"R\"]");
  t = crowd;
  t["steps"][3]["robots"][0]["led"] = "blue";
  expect_refused(segregation, t, dir, "tick 4: robot 2: led: the trace says 'blue'");
  t = crowd;
  t["steps"][1]["robots"].push_back(crowd["steps"][1]["robots"][0]);
  expect_refused(segregation, t, dir, "tick 2: robots: 2 entries is not one tick per follower (robots 2)");

  // followers that send: robot 1 hears robot 0, which broadcasts M from tick 3 on
  const std::string sender = xpmc::testing::write(dir, "sender.lulu", kSender);
  o = {};
  o.file = sender;
  o.scenario = xpmc::testing::write(dir, "pair.toml", kPair);
  o.count_bound = 3;
  o.properties = {"reachable robot[1].in_global_env[M] == 2"};
  traces = verify_traces(o, dir / "pair");
  ASSERT_EQ(traces.count("02-reachable_robot_1__in_global_env_M_____2.json"), 1u);
  const json pair = traces["02-reachable_robot_1__in_global_env_M_____2.json"];
  ASSERT_EQ(pair["steps"][2]["heard"], json::array());
  ASSERT_EQ(pair["steps"][3]["heard"], json::parse("[[0, 1]]"));
  ASSERT_EQ(pair["steps"][3]["robots"][1]["received"], json::array({"M"}));
  EXPECT_EQ(replay(sender, pair, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  // robot 0 sends nothing before tick 3: its link carries no message then
  t = pair;
  t["steps"][2]["heard"] = json::parse("[[0, 1]]");
  expect_refused(sender, t, dir,
                 "tick 3: heard: the trace says [[0,1]], but the ticks that lead to the recorded state have []");
  t = pair;
  t["steps"][2]["robots"][1]["received"] = json::array({"M"});
  expect_refused(sender, t, dir, "tick 3: robot 1: received: the trace says [\"M\"]");
  // what robot 1 receives is what robot 0 sent: one M
  t = pair;
  t["steps"][3]["robots"][1]["received"] = json::array({"M", "M"});
  expect_refused(sender, t, dir,
                 "tick 4: robot 1: received: the trace says [\"M\",\"M\"], but the ticks that lead to the "
                 "recorded state have [\"M\"]");
  t = pair;
  t["steps"][3]["robots"][0]["sent"] = json::array();
  expect_refused(sender, t, dir,
                 "tick 4: robot 0: sent: the trace says [], but the ticks that lead to the recorded state "
                 "have [\"M\"]");
  t = pair;
  t["steps"][3]["heard"] = json::parse("[[1, 0]]");
  expect_refused(sender, t, dir, "tick 4: heard[0]: [1, 0] is no link of the scenario (its links: [0, 1])");
}

TEST(Hardening, Item2_ChoicesMustBeIntegersInRangeAndUnique) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("choices");
  const std::string model = corpus("lulu_pcol_sim__input_wait_signal");
  const json trace = wait_signal_deadlock(dir);
  ASSERT_EQ(trace["steps"][3]["choices"].size(), 2u);
  json t = trace;
  t["steps"][3]["choices"].push_back(trace["steps"][3]["choices"][0]);
  expect_refused(model, t, dir,
                 "step 4: choices[2].agent: agent 'AG_command' of colony 'xp_minus_straight' is chosen twice "
                 "(also in choices[0])");
  for (const json& bad : {json(1.5), json(4.0), json("4"), json(true)}) {
    t = trace;
    t["steps"][3]["choices"][0]["program"] = bad;
    expect_refused(model, t, dir,
                   "step 4: choices[0].program: " + bad.dump() + " is not a program number (an integer)");
  }
  t = trace;
  t["steps"][3]["choices"][0]["program"] = 99;
  expect_refused(model, t, dir, "step 4: choices[0].program: agent 'AG_command' has no program 99");
  t = trace;
  t["steps"][3]["choices"][0]["line"] = 1;
  expect_refused(model, t, dir, "step 4: choices[0].line: program 4 of agent 'AG_command' is at line");
  t = trace;
  t["steps"][3]["choices"][0]["agent"] = "nobody";
  expect_refused(model, t, dir, "step 4: choices[0].agent: no agent 'nobody' in colony 'xp_minus_straight'");
  t = trace;
  t["steps"][3]["choices"][0]["alternatives"] = {1, 1};
  expect_refused(model, t, dir, "step 4: choices[0].alternatives[1]: rule 1 is listed twice");
  t["steps"][3]["choices"][0]["alternatives"] = {1};
  expect_refused(model, t, dir,
                 "step 4: choices[0].alternatives[0]: rule 1 of program 4 of agent 'AG_command' is no checking "
                 "rule: it has no alternative");
  t = trace;
  t["steps"][3]["choices"][0]["alternatives"] = {1.5};
  expect_refused(model, t, dir, "step 4: choices[0].alternatives[0]: 1.5 is not a rule number (an integer)");
  // the steps are numbered in order
  t = trace;
  t["steps"][3]["step"] = 5;
  expect_refused(model, t, dir, "step 4: step: the trace numbers it 5");
}

TEST(Hardening, Item2_UnknownFieldsAreRefused) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("fields");
  const std::string model = corpus("lulu_pcol_sim__input_wait_signal");
  const json trace = wait_signal_deadlock(dir);
  json t = trace;
  t["comment"] = "hand-made";
  expect_refused(model, t, dir, "comment: not a field of this part of the trace");
  t = trace;
  t["steps"][2]["note"] = 1;
  expect_refused(model, t, dir, "step 3: note: not a field of this part of the trace");
  t = trace;
  t["steps"][2]["choices"][0]["why"] = "x";
  expect_refused(model, t, dir, "step 3: choices[0].why: not a field of this part of the trace");
  t = trace;
  t["expansion"]["extra"] = 1;
  expect_refused(model, t, dir, "expansion.extra: not a field of this part of the trace");
  t = trace;
  t["expansion"]["used"] = true;
  expect_refused(model, t, dir, "expansion.used: the trace says true, replay derives false");
  t = trace;
  t["version"] = 2;
  expect_refused(model, t, dir, "version: this xpmc replays version 1 of xpmc-trace, not 2");
  t = trace;
  t["seed"] = 1;  // a run of simulate has no evidence, a piece of evidence no seed
  expect_refused(model, t, dir, "seed: not a field of this part of the trace");
}

TEST(Hardening, Item2_SimulatedRunIsTheSeedsRun) {
  const auto dir = dir_of("simulate");
  const std::string race = xpmc::testing::write(dir, "race.lulu", kRace);
  auto run = [&](std::uint64_t seed, const std::string& mode) {
    SimulateOptions o;
    o.file = race;
    o.seed = seed;
    o.mode = mode;
    o.json = true;
    std::ostringstream out, err;
    xpmc::cli::run_simulate(o, out, err);
    return json::parse(out.str());
  };
  // mode formal: one of p and q takes x, as the seed draws: seed 0 p, seed 3 q
  const json p = run(0, "formal"), q = run(3, "formal");
  ASSERT_EQ(p["steps"][0]["choices"][0]["agent"], "p");
  ASSERT_EQ(q["steps"][0]["choices"][0]["agent"], "q");
  EXPECT_EQ(replay(race, p, dir, "genuine.json").code, xpmc::cli::kExitHolds);
  json t = p;
  t["seed"] = 3;
  expect_refused(race, t, dir,
                 "step 1: choices: seed 3 draws another step here: q runs program 1, where the trace has p "
                 "runs program 1");
  t = p;
  t["result"] = "step-limit";
  expect_refused(race, t, dir, "step 1: result: the trace claims 'step-limit' but has 1 of its 100 steps");
  t = p;
  t["step_limit"] = 1;
  expect_refused(race, t, dir, "step 1: result: the run stops at its step_limit (1 step) before it sees the halt");
  t = p;
  t["steps"] = json::array();
  t["final"] = t["initial"];
  expect_refused(race, t, dir, "step 0: result: the trace claims 'halted' but agent 'p' can still apply program 1");
  // mode lulu: both take x, the second errs
  const json error = run(0, "lulu");
  ASSERT_EQ(error["result"], "error");
  EXPECT_EQ(replay(race, error, dir, "genuine.json").code, xpmc::cli::kExitViolated);
  t = error;
  t["error"]["rule"] = 2;
  expect_refused(race, t, dir, "step 1: error.rule: the trace says 2, replay derives 1");
  t = error;
  t["steps"][0]["error"]["object"] = "a";
  expect_refused(race, t, dir, "step 1: error.object: the trace says \"a\", replay derives \"x\"");
  t = error;
  t["result"] = "halted";
  t.erase("error");
  expect_refused(race, t, dir, "step 1: result: the trace claims 'halted' but step 1 ends in an error state");
}

// Every trace of these runs replays: a colony, a P swarm and a colony in
// mode formal, robots (path, lasso, halted, inputs), swarms (hearing every
// tick or not, a count bound), an FSM alone and in a swarm, an error.
TEST(Hardening, Item2_GenuineTracesStillReplay) {
  XPMC_REQUIRE_CORPUS();
  const auto dir = dir_of("genuine");
  struct Run {
    std::string name;
    VerifyOptions options;
    int exit;  // of each replay: 1 for a trace that ends in an error state
  };
  const std::string sender = xpmc::testing::write(dir, "sender.lulu", kSender);
  const std::string pair = xpmc::testing::write(dir, "pair.toml", kPair);
  auto options = [](std::string file, std::string properties) {
    VerifyOptions o;
    o.file = std::move(file);
    o.properties = {std::move(properties)};
    return o;
  };
  std::vector<Run> runs;
  runs.push_back({"colony", options(corpus("lulu_pcol_sim__input_wait_signal"), "deadlock_free; AF halted"), 0});
  runs.push_back({"pswarm", options(corpus("lulu_pcol_sim__input_pswarm"), "deadlock_free; EF halted"), 0});
  runs.push_back({"formal", options(corpus("lulu_pcol_sim__input_generic"), "AF error; EG !error"), 0});
  runs.back().options.mode = "formal";
  runs.push_back({"smt", options(corpus("lulu_pcol_sim__input_generic"), "AF halted; EF error; deadlock_free"), 0});
  runs.back().options.engine = "smt";
  runs.back().options.depth = 8;
  runs.push_back({"race", options(xpmc::testing::write(dir, "race.lulu", kRace), "no_error"), 1});
  runs.push_back({"robot", options(example("light_follower.lulu"), "AF led == green; reachable led == red"), 0});
  runs.back().options.robot = true;
  runs.push_back({"halting", options(xpmc::testing::write(dir, "halting.lulu", kHalting), "deadlock_free"), 0});
  runs.back().options.robot = true;
  runs.push_back({"sender", options(sender, "reachable sent[M]"), 0});
  runs.back().options.robot = true;
  runs.push_back({"pair", options(sender, "reachable robot[1].in_global_env[M] == 2"), 0});
  runs.back().options.count_bound = 3;
  runs.back().options.scenario = pair;
  runs.push_back({"crowd", options(example("segregation.lulu"), "reachable robot[2].led == red"), 0});
  runs.back().options.count_bound = 4;
  runs.back().options.scenario = example("scenarios/crowd.toml");
  runs.push_back({"fsm", options("fsm:segregation", "AF led == green; reachable led == red"), 0});
  runs.back().options.robot = true;
  runs.push_back({"fsm-swarm", options("fsm:segregation", "reachable robot[2].led == red"), 0});
  runs.back().options.scenario = example("scenarios/crowd.toml");
  std::size_t replayed = 0;
  for (const auto& run : runs) {
    const auto traces = verify_traces(run.options, dir / run.name);
    EXPECT_FALSE(traces.empty()) << run.name;
    for (const auto& [name, trace] : traces) {
      const Outcome r = replay(run.options.file, trace, dir / run.name, name);
      EXPECT_EQ(r.code, run.exit) << run.name << " " << name << "\n" << r.err;
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 15u);

  // runs of simulate --json, in both modes
  for (const char* stem : {"lulu_pcol_sim__input_wait_signal", "lulu_pcol_sim__input_pswarm"}) {
    for (const char* mode : {"lulu", "formal"}) {
      SimulateOptions o;
      o.file = corpus(stem);
      o.mode = mode;
      o.seed = 7;
      o.steps = 30;
      o.json = true;
      std::ostringstream out, err;
      xpmc::cli::run_simulate(o, out, err);
      const Outcome r = replay(o.file, json::parse(out.str()), dir, std::string("simulated_") + mode + ".json");
      EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << stem << " " << mode << "\n" << r.err;
    }
  }
}

}  // namespace
