// `xpmc simulate` through its library entry point: the text and JSON
// traces, replaying a trace (and refusing a tampered one), exit codes, and
// wildcard models; plus `xpmc check --expand`.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "check_command.hpp"
#include "corpus.hpp"
#include "exit_codes.hpp"
#include "simulate_command.hpp"

namespace {

using xpmc::cli::CheckOptions;
using xpmc::cli::SimulateOptions;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome simulate(SimulateOptions options) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_simulate(options, out, err);
  return {code, out.str(), err.str()};
}

Outcome check(CheckOptions options) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_check(options, out, err);
  return {code, out.str(), err.str()};
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("xpmc_simulate_test_" + name);
  std::ofstream(path) << text;
  return path;
}

std::string corpus(const std::string& stem) { return (xpmc::testing::corpus_dir() / (stem + ".lulu")).string(); }

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

// Two agents both taking the only x: the second one (in B order) errs at
// step 1 whatever the seed.
const char* const kRace =
    "pi = {\n"
    "    A = {a, x};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {x};\n"
    "    B = {p, q};\n"
    "    p = ({a}; < a<->x >);\n"
    "    q = ({a}; < a<->x >);\n"
    "}\n";

TEST(SimulateCommand, TextTraceOfTheIncrementColony) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim__input_ag_increment");
  const Outcome r = simulate({.file = file, .replay = {}});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_EQ(r.out,
            "simulating " + file + ": mode lulu, seed 0, at most 100 steps\n"
            "initial: pi{AG_1: e e | env: f*3 l_p}\n"
            "step 1: finished\n"
            "  AG_1 runs program 1 (line 8): < e->f, e<->l_p >\n"
            "    pi.AG_1: e e -> f l_p\n"
            "    pi.env: l_p 1 -> 0\n"
            "step 2: finished\n"
            "  AG_1 runs program 2 (line 8): < l_p->e, f<->e >\n"
            "    pi.AG_1: f l_p -> e e\n"
            "    pi.env: f 3 -> 4\n"
            "halted after 2 steps: no agent can act\n");
}

TEST(SimulateCommand, StepLimitAndAlternatives) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim_c__pcol_decrement_fail");
  const Outcome r = simulate({.file = file, .steps = 2, .mode = "formal", .replay = {}});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "simulating " + file + ": mode formal, seed 0, at most 2 steps\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "step 2: finished\n"
                              "  AG_1 runs program 2 (line 10): < l_m->l_p, e<->f / e<->e >  [alternative of rule 2]\n"
                              "    pi.AG_1: e l_m -> e l_p\n"))
      << r.out;
  EXPECT_FALSE(contains(r.out, "step 3")) << r.out;
  EXPECT_TRUE(r.out.ends_with("stopped at the step limit (2 steps)\n")) << r.out;
}

TEST(SimulateCommand, JsonTrace) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim__input_ag_increment");
  const Outcome r = simulate({.file = file, .seed = 42, .json = true, .replay = {}});
  ASSERT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "xpmc-trace");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["file"], file);
  EXPECT_EQ(j["mode"], "lulu");
  EXPECT_EQ(j["seed"], 42);
  EXPECT_EQ(j["step_limit"], 100);
  EXPECT_EQ(j["expansion"]["robots"], 1);
  EXPECT_EQ(j["expansion"]["id"], 0);
  EXPECT_EQ(j["expansion"]["wildcards"], "every-id");
  EXPECT_EQ(j["expansion"]["used"], false);
  EXPECT_EQ(j["initial"], "pi{AG_1: e e | env: f*3 l_p}");
  EXPECT_EQ(j["result"], "halted");
  EXPECT_EQ(j["final"], "pi{AG_1: e e | env: f*4}");
  EXPECT_FALSE(j.contains("error"));
  ASSERT_EQ(j["steps"].size(), 2u);
  const auto& s1 = j["steps"][0];
  EXPECT_EQ(s1["step"], 1);
  EXPECT_EQ(s1["status"], "finished");
  EXPECT_EQ(s1["configuration"], "pi{AG_1: f l_p | env: f*3}");
  ASSERT_EQ(s1["choices"].size(), 1u);
  EXPECT_EQ(s1["choices"][0]["colony"], "pi");
  EXPECT_EQ(s1["choices"][0]["agent"], "AG_1");
  EXPECT_EQ(s1["choices"][0]["program"], 1);
  EXPECT_EQ(s1["choices"][0]["line"], 8);
  EXPECT_EQ(s1["choices"][0]["text"], "< e->f, e<->l_p >");
  EXPECT_EQ(s1["choices"][0]["alternatives"], nlohmann::json::array());
  EXPECT_EQ(j["steps"][1]["choices"][0]["program"], 2);
  EXPECT_EQ(j["steps"][1]["configuration"], "pi{AG_1: e e | env: f*4}");
  EXPECT_EQ(r.err, "");
}

TEST(SimulateCommand, JsonRecordsAlternatives) {
  XPMC_REQUIRE_CORPUS();
  const Outcome r = simulate({.file = corpus("lulu_pcol_sim_c__pcol_decrement_fail"), .json = true, .replay = {}});
  ASSERT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["steps"].size(), 4u);
  EXPECT_EQ(j["steps"][1]["choices"][0]["program"], 2);
  EXPECT_EQ(j["steps"][1]["choices"][0]["alternatives"], nlohmann::json::array({2}));
  EXPECT_EQ(j["final"], "pi{AG_1: e e | env: l_z}");
}

std::string trace_of(const std::string& file, SimulateOptions options = {.file = {}, .replay = {}}) {
  options.file = file;
  options.json = true;
  const Outcome r = simulate(options);
  EXPECT_NE(r.code, xpmc::cli::kExitBadInput) << r.err;
  return r.out;
}

TEST(SimulateCommand, TraceReplays) {
  XPMC_REQUIRE_CORPUS();
  for (const char* stem : {"lulu_pcol_sim__input_ag_increment", "lulu_pcol_sim__input_pswarm",
                           "lulu_pcol_sim_c__pswarm_in_decrement_fail"}) {
    const std::string file = corpus(stem);
    for (const char* mode : {"lulu", "formal"}) {
      const auto path = write_temp(std::string("replay_") + stem + "_" + mode + ".json", trace_of(file, {.file = file, .mode = mode, .replay = {}}));
      const Outcome r = simulate({.file = file, .replay = path.string()});
      EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << stem << " " << mode << "\n" << r.err;
      EXPECT_TRUE(contains(r.out, "every step applies and gives the recorded configuration")) << r.out;
    }
  }
  const auto path = write_temp("replay_increment.json", trace_of(corpus("lulu_pcol_sim__input_ag_increment")));
  const Outcome r = simulate({.file = corpus("lulu_pcol_sim__input_ag_increment"), .replay = path.string()});
  EXPECT_TRUE(contains(r.out, "replayed 2 steps of")) << r.out;
}

TEST(SimulateCommand, TamperedTraceFailsNamingTheStep) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim__input_ag_increment");
  const auto trace = nlohmann::json::parse(trace_of(file));

  // Step 2 claims program 1 (its line and text too), which does not apply then.
  auto wrong_program = trace;
  wrong_program["steps"][1]["choices"][0] = trace["steps"][0]["choices"][0];
  auto path = write_temp("tampered_program.json", wrong_program.dump());
  Outcome r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "step 2: choices: the step no longer applies")) << r.err;
  EXPECT_TRUE(contains(r.err, "program 1 of agent 'AG_1' is not applicable")) << r.err;
  // ... or only the number: the text is program 2's
  wrong_program["steps"][1]["choices"][0] = trace["steps"][1]["choices"][0];
  wrong_program["steps"][1]["choices"][0]["program"] = 1;
  path = write_temp("tampered_program_number.json", wrong_program.dump());
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "step 2: choices[0].text: program 1 of agent 'AG_1' is '< e->f, e<->l_p >'")) << r.err;

  // Step 1 records another configuration than the step gives.
  auto wrong_configuration = trace;
  wrong_configuration["steps"][0]["configuration"] = "pi{AG_1: f l_p | env: f*2}";
  path = write_temp("tampered_configuration.json", wrong_configuration.dump());
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err,
                       "step 1: configuration: the trace says\n  pi{AG_1: f l_p | env: f*2}\nbut the step gives\n  "
                       "pi{AG_1: f l_p | env: f*3}"))
      << r.err;

  // An agent idle although it could act.
  auto idle = trace;
  idle["steps"][0]["choices"] = nlohmann::json::array();
  path = write_temp("tampered_idle.json", idle.dump());
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "step 1: choices: the step no longer applies: agent 'AG_1' idles")) << r.err;

  // Another initial configuration, and a file that is no trace.
  auto initial = trace;
  initial["initial"] = "pi{AG_1: e e | env: f*3}";
  path = write_temp("tampered_initial.json", initial.dump());
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "initial: the trace says \"pi{AG_1: e e | env: f*3}\", replay derives")) << r.err;
  path = write_temp("not_a_trace.json", "{\"steps\": []}");
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  path = write_temp("not_json.json", "step 1: finished");
  r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);

  // The trace replayed against another model.
  path = write_temp("increment_trace.json", trace.dump());
  r = simulate({.file = corpus("lulu_pcol_sim__input_ag_decrement"), .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
}

TEST(SimulateCommand, ErringModelExits1AndSaysWhere) {
  const auto model = write_temp("race.lulu", kRace);
  const Outcome text = simulate({.file = model.string(), .replay = {}});
  EXPECT_EQ(text.code, xpmc::cli::kExitViolated) << text.err;
  EXPECT_TRUE(contains(text.out, "step 1: error\n  p runs program 1 (line 8): < a<->x >\n  q runs program 1 (line 9): < a<->x >\n"))
      << text.out;
  EXPECT_TRUE(text.out.ends_with(
      "error at step 1: agent 'q', program 1 (line 9), rule 1 'a<->x': 'x' is missing from env\n"))
      << text.out;

  const Outcome json = simulate({.file = model.string(), .json = true, .replay = {}});
  EXPECT_EQ(json.code, xpmc::cli::kExitViolated);
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["result"], "error");
  EXPECT_EQ(j["error"]["colony"], "pi");
  EXPECT_EQ(j["error"]["agent"], "q");
  EXPECT_EQ(j["error"]["program"], 1);
  EXPECT_EQ(j["error"]["rule"], 1);
  EXPECT_EQ(j["error"]["object"], "x");
  EXPECT_EQ(j["error"]["missing_from"], "env");
  ASSERT_EQ(j["steps"].size(), 1u);
  EXPECT_EQ(j["steps"][0]["status"], "error");
  EXPECT_EQ(j["steps"][0]["configuration"], "pi{p: a | q: a | env: x} !error");
  EXPECT_EQ(j["final"], "pi{p: a | q: a | env: x} !error");

  // Its trace replays, and the replay reports the error state with exit 1.
  const auto trace = write_temp("race_trace.json", json.out);
  const Outcome replay = simulate({.file = model.string(), .replay = trace.string()});
  EXPECT_EQ(replay.code, xpmc::cli::kExitViolated) << replay.err;
  EXPECT_TRUE(contains(replay.out, "replayed 1 step of")) << replay.out;

  // In mode formal the race cannot happen: one of the two takes x, and the
  // other then has nothing to do.
  const Outcome formal = simulate({.file = model.string(), .mode = "formal", .replay = {}});
  EXPECT_EQ(formal.code, xpmc::cli::kExitHolds) << formal.out;
  EXPECT_TRUE(contains(formal.out, "halted after")) << formal.out;
}

TEST(SimulateCommand, WildcardModelNeedsRobots) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim_c__wild_pcol");
  const Outcome r = simulate({.file = file, .replay = {}});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(contains(r.err, "uses wildcards: give the robot ids with --robots N")) << r.err;

  SimulateOptions options{.file = file, .steps = 3, .replay = {}};
  options.expansion = {.robots = 3, .id = 1, .wildcards = "every-other-id", .robots_given = true};
  const Outcome ok = simulate(options);
  EXPECT_EQ(ok.code, xpmc::cli::kExitHolds) << ok.err;
  EXPECT_TRUE(contains(ok.out, ", wildcards every-other-id over robots 0..2 (own id 1)\n")) << ok.out;
  options.json = true;
  const auto j = nlohmann::json::parse(simulate(options).out);
  EXPECT_EQ(j["expansion"]["robots"], 3);
  EXPECT_EQ(j["expansion"]["id"], 1);
  EXPECT_EQ(j["expansion"]["wildcards"], "every-other-id");
  EXPECT_EQ(j["expansion"]["used"], true);
  // The trace carries its expansion: the replay needs no --robots.
  const auto trace = write_temp("wild_trace.json", j.dump());
  const Outcome replay = simulate({.file = file, .replay = trace.string()});
  EXPECT_EQ(replay.code, xpmc::cli::kExitHolds) << replay.err;

  options.json = false;
  options.expansion.id = 3;
  const Outcome bad_id = simulate(options);
  EXPECT_EQ(bad_id.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(bad_id.err, "robot id 3 is not one of the 3 robot ids 0..2")) << bad_id.err;
}

TEST(SimulateCommand, SwarmTextSaysWhenAColonyHalts) {
  XPMC_REQUIRE_CORPUS();
  const Outcome r = simulate({.file = corpus("lulu_pcol_sim__input_pswarm"), .replay = {}});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "step 3: finished\n"
                              "  AG_1 runs program 3 (line 25): < f->e, l_p<->e >\n"
                              "    pi_minus.AG_1: f l_p -> e e\n"
                              "    pi_minus.env: l_p 0 -> 1\n"
                              "    colony pi_plus halted (Lulu skips it from now on)\n"))
      << r.out;
  EXPECT_TRUE(r.out.ends_with("halted after 3 steps: no agent can act\n")) << r.out;
}

// A wildcard in an agent's objects that makes it hold more than n objects
// once expanded is reported, not run.
TEST(SimulateCommand, ExpansionThatBreaksTheModelIsBadInput) {
  const auto model = write_temp("wild_capacity.lulu",
                                "pswarm = { global_env = {}; C = {pi};\n"
                                "  pi = { A = {S_*}; e = e; f = f; n = 1; env = {}; B = {x};\n"
                                "    x = ({S_*}; < S_*->e >); }; }\n");
  SimulateOptions options{.file = model.string(), .replay = {}};
  options.expansion = {.robots = 1, .id = 0, .robots_given = true};
  EXPECT_EQ(simulate(options).code, xpmc::cli::kExitHolds);
  options.expansion.robots = 2;
  const Outcome r = simulate(options);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "not valid once its wildcards are expanded")) << r.err;
}

// Once a bug (cli/src/simulate_command.cpp, replay): a recorded alternative was read
// as `1 << (number - 1)` without a range check, so "alternatives": [0] or
// [65..] shifts a uint64_t by 2^32-1 or by 64 and more: undefined behaviour
// (UBSan aborts the run). On x86 the shift count wraps, so [66] on a
// two-rule program replays as [2] and the tampered trace is accepted with
// exit 0. Likewise "program": -2147483648 overflows `program - 1`. A replay
// must refuse such a trace (exit 2, naming the step).
TEST(SimulateCommand, MalformedChoiceNumbersAreRefused) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim_c__pcol_decrement_fail");
  const auto trace = nlohmann::json::parse(trace_of(file));
  ASSERT_EQ(trace["steps"][1]["choices"][0]["alternatives"], nlohmann::json::array({2}));
  for (const auto& alternatives : {nlohmann::json::array({66}), nlohmann::json::array({0}), nlohmann::json::array({3})}) {
    auto tampered = trace;
    tampered["steps"][1]["choices"][0]["alternatives"] = alternatives;
    const auto path = write_temp("tampered_alternatives.json", tampered.dump());
    const Outcome r = simulate({.file = file, .replay = path.string()});
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << alternatives.dump() << "\n" << r.out;
    EXPECT_TRUE(contains(r.err, "step 2")) << r.err;
  }
  auto tampered = trace;
  tampered["steps"][0]["choices"][0]["program"] = -2147483648LL;
  const auto path = write_temp("tampered_program_min.json", tampered.dump());
  const Outcome r = simulate({.file = file, .replay = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << r.out;
  EXPECT_TRUE(contains(r.err, "step 1")) << r.err;
}

TEST(SimulateCommand, BadInput) {
  EXPECT_EQ(simulate({.file = "/nonexistent/model.lulu", .replay = {}}).code, xpmc::cli::kExitBadInput);
  const auto model = write_temp("race_for_mode.lulu", kRace);
  const Outcome r = simulate({.file = model.string(), .mode = "quantum", .replay = {}});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "unknown mode 'quantum'")) << r.err;
}

const char* const kWildPcolExpanded = R"(# expanded by xpmc: robot ids 0..2, own id 1, '*' takes every-id
pswarm = {
    global_env = {S_1, B_0, B_1, B_2};
    C = {pi};

    pi = {
        A = {D, S, B, l_m, B_0, B_1, B_2, B_1, S_1, ID_1, ID_0, ID_1, ID_2, X_0, X_1, X_2};
        e = e;
        f = f;
        n = 2;
        env = {B_1, l_m, X_0, X_1, X_2};
        B = {command, motion, xtest};

        command = ({S_1, e};
            < S_1->B_1, e->e >);

        motion = ({e, e};
            < e->ID_1, e<->B_1 >,
            < ID_1->e, B_1->e >);

        xtest = ({e, e};
            < e->f, e<->X_0 >,
            < e->f, e<->X_1 >,
            < e->f, e<->X_2 >,
            < e->f, f->e >,
            < ID_0->e, X_0<=>e >,
            < ID_1->e, X_1<=>e >,
            < ID_2->e, X_2<=>e >);
    };
}
)";

TEST(CheckExpand, WildPcolForThreeRobots) {
  XPMC_REQUIRE_CORPUS();
  const std::string file = corpus("lulu_pcol_sim_c__wild_pcol");
  CheckOptions options{.file = file, .expand = true};
  options.expansion = {.robots = 3, .id = 1, .robots_given = true};
  const Outcome r = check(options);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_EQ(r.out, kWildPcolExpanded);

  // The expanded text is a valid model without wildcards.
  const auto path = write_temp("wild_expanded.lulu", r.out);
  const Outcome again = check({.file = path.string(), .json = true});
  EXPECT_EQ(again.code, xpmc::cli::kExitHolds) << again.out;
  EXPECT_EQ(nlohmann::json::parse(again.out)["model"]["wildcards"], nlohmann::json::array());

  options.expansion.wildcards = "every-other-id";
  const Outcome other = check(options);
  EXPECT_EQ(other.code, xpmc::cli::kExitHolds) << other.err;
  EXPECT_TRUE(other.out.starts_with("# expanded by xpmc: robot ids 0..2, own id 1, '*' takes every-other-id\n"))
      << other.out;
  EXPECT_TRUE(contains(other.out, "env = {B_1, l_m, X_0, X_2};")) << other.out;
  EXPECT_FALSE(contains(other.out, "X_1<=>e")) << other.out;

  // Without --robots, --expand is refused.
  const Outcome missing = check({.file = file, .expand = true});
  EXPECT_EQ(missing.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(missing.err, "--robots")) << missing.err;
}

}  // namespace
