// Issue 20 ("Hardening: no false verdict"), items 5 and 6 in the SMT engine:
// a count that wraps inside a robot's tick is the counts_fit violation, with
// a trace that replays; and verdicts are the same from run to run whatever
// the machine's load, deterministic budgets (Z3 resource units, fixed seeds)
// deciding what is attempted and wall-clock limits only cutting it short.
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../../bench/workload.hpp"
#include "../explorer/explorer_testing.hpp"
#include "corpus.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace xt = xpmc::testing;
using xpmc::model::Mode;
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

// The reproduction: `no_error` was "holds" (diameter 4) in some runs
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
    for (int run = 0; run < 3; ++run) {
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

}  // namespace
