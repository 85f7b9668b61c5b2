// Issue 20 ("Hardening: no false verdict"), items 5 and 6 in the SMT engine:
// a count that wraps inside a robot's tick is the counts_fit violation, with
// a trace that replays; and verdicts are the same from run to run whatever
// the machine's load, deterministic budgets (Z3 resource units, fixed seeds)
// deciding what is attempted and wall-clock limits only cutting it short.
#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "workload.hpp"
#include "../explorer/explorer_testing.hpp"
#include "corpus.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace xt = xpmc::testing;
using xpmc::model::Mode;
using xpmc::model::StepStatus;
using xpmc::smt::Theory;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

xpmc::smt::Report run_smt(const xpmc::model::CompiledModel& m, const xt::ParsedProperties& props,
                          const xpmc::smt::Options& o) {
  xpmc::model::Diagnostics d;
  auto report = xpmc::smt::check(m, Mode::lulu, props.properties, o, d);
  EXPECT_TRUE(report) << xpmc::model::render(d, *props.file);
  return report ? std::move(*report) : xpmc::smt::Report{};
}

// Keeps both cores busy while it lives: the load under which the old
// engine, which gave the diameter probe a share of the wall-clock time the
// queries took, changed its verdicts.
class Load {
 public:
  Load() {
    for (int i = 0; i < 2; ++i) {
      threads_.emplace_back([this] {
        volatile std::uint64_t x = 0;
        while (!stop_.load(std::memory_order_relaxed)) x = x + 1;
      });
    }
  }
  ~Load() {
    stop_.store(true);
    for (auto& t : threads_) t.join();
  }
  Load(const Load&) = delete;
  Load& operator=(const Load&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

// The issue's reproduction: `no_error` was "holds" (diameter 4) in some runs
// and inconclusive in others. Now each run, loaded or not, gives the same
// verdicts, messages, diameter and resource units.
TEST(Hardening, Item6_SmtVerdictsAreTheSameOnEveryRun) {
  XPMC_REQUIRE_CORPUS();
  for (const char* name : {"lulu_pcol_sim_c__pcol_decrement_fail.lulu", "lulu_pcol_sim_c__pswarm_in_decrement_fail.lulu"}) {
    auto r = xpmc::workload::load_file(xt::corpus_dir() / name);
    ASSERT_TRUE(r) << name;
    const auto props = xt::parse_props("no_error;\ncounts_fit(255);\n");
    xpmc::smt::Options o;
    o.depth = 6;
    const xpmc::smt::Report first = run_smt(*r->compiled, props, o);
    ASSERT_EQ(first.results.size(), 2u) << name;
    EXPECT_EQ(first.results[0].verdict, ex::Verdict::holds) << name << ": " << first.results[0].message;
    EXPECT_EQ(first.results[0].diameter, 4u) << name;
    EXPECT_GT(first.rlimit_units, 0u);
    for (int run = 0; run < 2; ++run) {
      std::optional<Load> load;
      if (run % 2 == 0) load.emplace();
      const xpmc::smt::Report again = run_smt(*r->compiled, props, o);
      ASSERT_EQ(again.results.size(), first.results.size());
      for (std::size_t i = 0; i < first.results.size(); ++i) {
        EXPECT_EQ(again.results[i].verdict, first.results[i].verdict) << name << " run " << run;
        EXPECT_EQ(again.results[i].message, first.results[i].message) << name << " run " << run;
        EXPECT_EQ(again.results[i].diameter, first.results[i].diameter) << name << " run " << run;
        EXPECT_EQ(again.results[i].rlimit_units, first.results[i].rlimit_units) << name << " run " << run;
      }
      EXPECT_EQ(again.rlimit_units, first.rlimit_units) << name << " run " << run;
      EXPECT_EQ(again.solver_calls, first.solver_calls) << name << " run " << run;
    }
  }
}

// Deterministic budgets decide what is attempted: a tiny one cuts the same
// property at the same depth on every run, and says which budget it was.
TEST(Hardening, Item6_ResourceBudgetsCutAtTheSamePlaceEveryTime) {
  XPMC_REQUIRE_CORPUS();
  auto r = xpmc::workload::load_file(xt::corpus_dir() / "lulu_pcol_sim_c__pcol_decrement_fail.lulu");
  ASSERT_TRUE(r);
  const auto props = xt::parse_props("no_error;\ncounts_fit(255);\n");
  xpmc::smt::Options o;
  o.depth = 6;
  o.rlimit = 600;  // a few checks' worth
  const xpmc::smt::Report first = run_smt(*r->compiled, props, o);
  ASSERT_EQ(first.results.size(), 2u);
  EXPECT_EQ(first.results[0].verdict, ex::Verdict::inconclusive) << first.results[0].message;
  EXPECT_TRUE(has(first.results[0].message, "the resource limit of 600 Z3 units per property (--rlimit) ran out"))
      << first.results[0].message;
  EXPECT_FALSE(first.results[0].cut_by_clock);
  {
    Load load;
    const xpmc::smt::Report again = run_smt(*r->compiled, props, o);
    ASSERT_EQ(again.results.size(), 2u);
    EXPECT_EQ(again.results[0].message, first.results[0].message);
    EXPECT_EQ(again.results[1].message, first.results[1].message);
    EXPECT_EQ(again.rlimit_units, first.rlimit_units);
  }
  // the diameter probe's own budget: without a diameter, BMC alone cannot
  // say "holds", and the message says why
  o.rlimit = 0;
  o.probe_rlimit = 1;
  const xpmc::smt::Report no_probe = run_smt(*r->compiled, props, o);
  ASSERT_EQ(no_probe.results.size(), 2u);
  EXPECT_EQ(no_probe.results[0].verdict, ex::Verdict::inconclusive) << no_probe.results[0].message;
  EXPECT_TRUE(has(no_probe.results[0].message, "(--probe-rlimit) ran out at depth 1, so the diameter is not known"))
      << no_probe.results[0].message;
  EXPECT_LE(no_probe.probe_rlimit_units, 1000u);
}

// A wall-clock limit may only turn a verdict inconclusive, and says so.
TEST(Hardening, Item6_ATimeLimitCutSaysItWasTheTimeLimit) {
  XPMC_REQUIRE_CORPUS();
  auto r = xpmc::workload::load_file(xt::corpus_dir() / "lulu_pcol_sim_c__pcol_decrement_fail.lulu");
  ASSERT_TRUE(r);
  const auto props = xt::parse_props("no_error;\ncounts_fit(255);\n");
  for (const bool per_property : {true, false}) {
    xpmc::smt::Options o;
    o.depth = 6;
    (per_property ? o.query_time_limit : o.time_limit) = 1e-9;
    const xpmc::smt::Report report = run_smt(*r->compiled, props, o);
    ASSERT_EQ(report.results.size(), 2u);
    // (counts_fit(255) needs no check before a count could pass 255, so a
    // limit per property's solver time does not cut it)
    for (std::size_t i = 0; i < (per_property ? 1 : 2); ++i) {
      const auto& res = report.results[i];
      EXPECT_EQ(res.verdict, ex::Verdict::inconclusive) << res.message;
      EXPECT_TRUE(res.cut_by_clock) << res.message;
      EXPECT_TRUE(has(res.message, per_property ? "the time limit of 1e-09 s per property (--query-time-limit) ran out"
                                                : "the time limit of 1e-09 s (--time-limit) ran out"))
          << res.message;
    }
  }
}

// --- item 5: a count that wraps inside a step --------------------------------

// examples/segregation.lulu with `count` copies of R waiting in in_global_env.
std::string segregation_with_r(int count) {
  std::string text = xt::read_text(xt::source_dir() / "examples" / "segregation.lulu");
  std::string rs;
  for (int i = 0; i < count; ++i) rs += i == 0 ? "R" : ", R";
  const std::string empty = "in_global_env = {};";
  const auto at = text.find(empty);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos) text.replace(at, empty.size(), "in_global_env = {" + rs + "};");
  return text;
}

std::uint32_t r_waiting(const xpmc::model::CompiledModel& m, std::span<const std::uint32_t> words) {
  return words[m.env_word(m.in_global_env(), *m.find_object("R"))];
}

// Walks a robot's trace through a loop of its own: every state a successor
// of the one before, the recorded tick's input and all.
void expect_replays(xpmc::kilobot::RobotLoop& loop, const xpmc::smt::Trace& t) {
  ASSERT_FALSE(t.robot_states.empty());
  EXPECT_EQ(t.robot_states.front(), loop.initial());
  ASSERT_EQ(t.ticks.size() + 1, t.robot_states.size());
  for (std::size_t i = 0; i + 1 < t.robot_states.size(); ++i) {
    ASSERT_EQ(loop.expand(t.robot_states[i]), StepStatus::finished) << "tick " << i + 1;
    bool found = false;
    for (std::size_t k = 0; k < loop.successor_count() && !found; ++k) {
      const auto s = loop.successor(k);
      found = std::equal(s.begin(), s.end(), t.robot_states[i + 1].begin(), t.robot_states[i + 1].end()) &&
              loop.successor_record(k).input.received == t.ticks[i].input.received;
    }
    EXPECT_TRUE(found) << "tick " << i + 1 << " is no successor of the state before";
  }
}

// The issue's reproduction: the segregation robot with 255 R waiting, free
// inputs. The R that arrives in tick 1 makes 256, which wraps the firmware's
// uint8_t, and the colony's step takes the count back to 254 before the tick
// ends. That is the counts_fit violation; its trace replays through the
// loop, and the wrap is real (255 + the R that arrived).
TEST(Hardening, Item5_ACountThatWrapsInsideATickIsTheViolation) {
  auto r = xpmc::workload::load_text("segregation_255.lulu", segregation_with_r(255));
  ASSERT_TRUE(r);
  xpmc::model::Diagnostics d;
  xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{r->compiled.get(), nullptr},
                                xpmc::kilobot::builtin_profile(), Mode::lulu, {}, d);
  ASSERT_FALSE(d.has_errors());
  const auto props = xt::parse_props("counts_fit(255);\n");
  xpmc::smt::Options o;
  o.theory = Theory::bitvector;
  o.depth = 3;
  auto report = xpmc::smt::check_robot(loop, Mode::lulu, props.properties, o, d);  // was an InternalError
  ASSERT_TRUE(report);
  const auto& res = report->results.at(0);
  EXPECT_EQ(res.verdict, ex::Verdict::violated) << res.message;
  EXPECT_TRUE(has(res.message, "the count of R in in_global_env reaches 256 as the tick's messages arrive, inside "
                               "tick 1: the firmware's uint8_t count wraps"))
      << res.message;
  ASSERT_TRUE(res.evidence);
  const xpmc::smt::Trace& t = *res.evidence;
  EXPECT_TRUE(t.wrap_inside_step);
  EXPECT_TRUE(t.wrapped);
  ASSERT_EQ(t.length(), 1u);
  expect_replays(loop, t);
  const auto& m = *r->compiled;
  const auto arrived = std::count(t.ticks[0].input.received.begin(), t.ticks[0].input.received.end(), *m.find_object("R"));
  EXPECT_GT(r_waiting(m, t.robot_states[0]) + arrived, 255u);
  EXPECT_LE(r_waiting(m, t.robot_states[1]), 255u);  // no state shows it: the explorer cannot see the wrap
  ASSERT_EQ(report->findings.size(), 1u);
  EXPECT_TRUE(has(report->findings[0].message, "inside tick 1")) << report->findings[0].message;
}

// With 250 R and two red leaders heard in every tick (crowd.toml), the count
// grows by two and falls by up to two per tick: it reaches 256 inside tick 7
// (254 + 2) and in a state between ticks only after tick 9, where the
// explorer finds it. Both engines say violated; the SMT trace is the shorter
// one, and both replay.
TEST(Hardening, Item5_ACrowdWrapsInsideATickBeforeTheExplorerSeesIt) {
  auto r = xpmc::workload::load_text("segregation_250.lulu", segregation_with_r(250));
  ASSERT_TRUE(r);
  const std::string crowd_path = (xt::source_dir() / "examples" / "scenarios" / "crowd.toml").string();
  const xpmc::model::SourceFile crowd_file(crowd_path, xt::read_text(crowd_path));
  xpmc::model::Diagnostics d;
  const auto scenario = xpmc::kilobot::parse_scenario(crowd_file, d);
  ASSERT_TRUE(scenario) << xpmc::model::render(d, crowd_file);
  const std::vector<const xpmc::model::CompiledModel*> models{r->compiled.get()};
  const auto props = xt::parse_props("counts_fit(255);\n");

  ex::SwarmSystem system(models, xpmc::kilobot::builtin_profile(), Mode::lulu, *scenario, d);
  ex::ExploreOptions eo;
  eo.count_bound = 300;
  eo.max_states = 100000;
  auto explicit_checked = xt::check(system, props, eo);
  ASSERT_EQ(explicit_checked.verdicts.at(0).verdict, ex::Verdict::violated) << explicit_checked.verdicts[0].message;
  const auto explicit_length = explicit_checked.verdicts[0].evidence.front().states.size() - 1;
  EXPECT_EQ(explicit_length, 9u);

  xpmc::kilobot::SwarmLoop swarm(models, xpmc::kilobot::builtin_profile(), Mode::lulu, *scenario, d);
  xpmc::smt::Options o;
  o.theory = Theory::bitvector;
  o.depth = 10;
  auto report = xpmc::smt::check_swarm(swarm, Mode::lulu, props.properties, o, d);  // was an InternalError
  ASSERT_TRUE(report);
  const auto& res = report->results.at(0);
  EXPECT_EQ(res.verdict, ex::Verdict::violated) << res.message;
  ASSERT_TRUE(res.evidence);
  const xpmc::smt::Trace& t = *res.evidence;
  EXPECT_TRUE(t.wrap_inside_step);
  EXPECT_EQ(t.length(), 7u);
  EXPECT_LT(t.length(), explicit_length);
  EXPECT_TRUE(has(res.message, "robot 2: the count of R in in_global_env reaches 256 as the tick's messages arrive, "
                               "inside tick 7"))
      << res.message;
  // the wrap is real: what waited before tick 7, and the two R heard in it
  const auto& m = *r->compiled;
  const auto before = std::span<const std::uint32_t>(t.robot_states[6]).subspan(swarm.offset(0));
  const auto& heard = t.swarm_ticks.at(6).ticks.at(0).input.received;
  EXPECT_EQ(r_waiting(m, before) + std::count(heard.begin(), heard.end(), *m.find_object("R")), 256u);
  // and every tick of it is one of the swarm's own
  EXPECT_EQ(t.robot_states.front(), swarm.initial());
  for (std::size_t i = 0; i + 1 < t.robot_states.size(); ++i) {
    ASSERT_EQ(swarm.expand(t.robot_states[i]), StepStatus::finished);
    bool found = false;
    for (std::size_t k = 0; k < swarm.successor_count() && !found; ++k) {
      const auto s = swarm.successor(k);
      found = std::equal(s.begin(), s.end(), t.robot_states[i + 1].begin(), t.robot_states[i + 1].end());
    }
    EXPECT_TRUE(found) << "tick " << i + 1;
  }
}

// A bare colony: `put` puts an x into an env holding 255, `take` takes one,
// in that order, in the same step: 256 for a moment, 255 after. The
// explorer sees 255 in both states; the bit-vector engine sees the wrap,
// and smt::replay accepts its trace only because the count does pass 255.
TEST(Hardening, Item5_ACountThatPasses255InTheMiddleOfAStep) {
  std::string xs;
  for (int i = 0; i < 255; ++i) xs += i == 0 ? "x" : ", x";
  auto r = xpmc::workload::load_text("peak.lulu", "pi = {\n    A = {x};\n    e = e;\n    f = f;\n    n = 1;\n"
                                                  "    env = {" + xs + "};\n    B = {put, take};\n"
                                                  "        put = ({x}; < x<->e >);\n"
                                                  "        take = ({e}; < e<->x >);\n}\n");
  ASSERT_TRUE(r);
  const auto props = xt::parse_props("counts_fit(255);\n");
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  auto explicit_checked = xt::check(system, props, {});
  EXPECT_EQ(explicit_checked.verdicts.at(0).verdict, ex::Verdict::holds);
  xpmc::smt::Options o;
  o.theory = Theory::bitvector;
  const auto report = run_smt(*r->compiled, props, o);
  ASSERT_EQ(report.results.size(), 1u);
  const auto& res = report.results[0];
  EXPECT_EQ(res.verdict, ex::Verdict::violated) << res.message;
  EXPECT_TRUE(has(res.message, "the count of x in the env of colony pi reaches 256 in the middle of step 1"))
      << res.message;
  ASSERT_TRUE(res.evidence);
  xpmc::smt::Trace t = *res.evidence;
  EXPECT_TRUE(t.wrap_inside_step);
  EXPECT_NO_THROW(xpmc::smt::replay(*r->compiled, Mode::lulu, Theory::bitvector, t));
  // a claimed wrap is checked: the error of two agents racing for one x
  // wraps nothing, and a trace that says it does is an internal error
  auto conflict = xpmc::workload::load_text("conflict.lulu", xt::kConflict);
  const auto no_error = xt::parse_props("no_error;\n");
  const auto raced = run_smt(*conflict->compiled, no_error, o);
  ASSERT_TRUE(raced.results.at(0).evidence);
  xpmc::smt::Trace claimed = *raced.results[0].evidence;
  EXPECT_FALSE(claimed.wrapped);
  EXPECT_NO_THROW(xpmc::smt::replay(*conflict->compiled, Mode::lulu, Theory::bitvector, claimed));
  claimed.wrapped = true;
  EXPECT_THROW(xpmc::smt::replay(*conflict->compiled, Mode::lulu, Theory::bitvector, claimed),
               xpmc::smt::InternalError);
  // with integers nothing wraps, and the engines agree that it holds
  o.theory = Theory::integer;
  const auto exact = run_smt(*r->compiled, props, o);
  EXPECT_EQ(exact.results.at(0).verdict, ex::Verdict::holds) << exact.results[0].message;
}

}  // namespace
