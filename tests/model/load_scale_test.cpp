// Reading large models (issue 20, item 14): parsing and validation are
// near-linear in the number of agents, and a stop check stops them. Speed
// is shown by bench/load_bench.cpp (figures in bench/README.md), not timed
// here. What is tested instead is the work: the readers poll their stop
// check once per unit of work (a token, an item, a program looked at when
// an object arrives), so the number of polls of a colony four times as
// large must be about four times as many. The validator's flow analysis
// used to look at every program waiting for an object whenever the object
// arrived in any agent: sixteen times as many for four times the agents
// (80 000 agents took 46 s).
#include <chrono>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "scale_workload.hpp"
#include "model_testing.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/stop.hpp"
#include "xpmc/model/summary.hpp"

namespace {

using namespace xpmc::testing;

// How often a stop check that never stops is called while validating (or,
// with `whole`, parsing and validating) a colony of `agents` agents.
std::uint64_t stop_calls(std::size_t agents, bool own_objects, bool whole) {
  const std::string text = xpmc::workload::colony_of_agents(agents, own_objects);
  std::uint64_t calls = 0;
  const StopCheck count = [&calls] {
    ++calls;
    return false;
  };
  if (whole) {
    LoadOptions options;
    options.stop = count;
    const Loaded l = load_text(text, options);
    EXPECT_TRUE(l.result.ok()) << dump(l.result.diagnostics);
    return calls;
  }
  const Loaded l = load_text(text);
  EXPECT_TRUE(l.result.ok()) << dump(l.result.diagnostics);
  ValidateOptions options = LoadOptions{}.validate;
  options.stop = count;
  Diagnostics d;
  validate(*l.result.model, d, options);
  EXPECT_EQ(d.all().size(), 0u) << dump(d);
  return calls;
}

TEST(Hardening, Item14_ValidationWorkGrowsLinearlyWithTheAgents) {
  for (const bool own_objects : {false, true}) {
    const std::uint64_t small = stop_calls(1000, own_objects, false);
    const std::uint64_t large = stop_calls(4000, own_objects, false);
    ASSERT_GT(small, 8u) << own_objects;
    // linear: 4 times the work (give or take a call: the check is called
    // every 1024 polls); quadratic: 16 times
    EXPECT_LE(large, 5 * small + 2) << own_objects << ": " << small << " then " << large;
    EXPECT_GE(large + 2, 3 * small) << own_objects << ": " << small << " then " << large;
  }
  // parsing too
  const std::uint64_t small = stop_calls(1000, false, true);
  const std::uint64_t large = stop_calls(4000, false, true);
  EXPECT_LE(large, 5 * small + 2) << small << " then " << large;
}

TEST(Hardening, Item14_ALargeColonyLoadsSummarisesAndCompiles) {
  constexpr std::size_t kAgents = 5000;
  const Loaded l = load_text(xpmc::workload::colony_of_agents(kAgents, true));
  ASSERT_TRUE(l.result.ok()) << dump(l.result.diagnostics);
  EXPECT_EQ(l.result.diagnostics.all().size(), 0u) << dump(l.result.diagnostics);
  ASSERT_EQ(l.result.model->colonies.at(0).agents.size(), kAgents);
  // the steps after loading take the agents in the order B lists them,
  // through a hash rather than a search per agent
  const auto summary = summarize(*l.result.model);
  ASSERT_EQ(summary.colonies.at(0).agents.size(), kAgents);
  EXPECT_EQ(summary.colonies[0].agents.back().name, "a4999");
  EXPECT_FALSE(has_wildcards(*l.result.model));
  Model moved = *l.result.model;
  Diagnostics d;
  auto expanded = expand(std::move(moved), ExpandOptions{}, d);
  ASSERT_TRUE(expanded);
  EXPECT_EQ(*expanded, *l.result.model);
  auto compiled = CompiledModel::compile(*expanded, d);
  ASSERT_TRUE(compiled) << dump(d);
  EXPECT_EQ(compiled->agents().size(), kAgents);
  EXPECT_EQ(compiled->agents().back().name, "a4999");
  EXPECT_EQ(compiled->objects().size(), kAgents + 2);  // e, x, t0 ...
}

TEST(Hardening, Item14_TheFlowAnalysisStillFindsWhatCanNeverRun) {
  // as many objects as agents; one program that only another agent's own
  // object would make possible: the one warning, as before
  std::string text = xpmc::workload::colony_of_agents(3000, true);
  const std::string last = "a2999=({e};<e->x>,<x<->e>,<e<->x>,<e->t2999>);";
  const auto at = text.find(last);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, last.size(), "a2999=({e};<e->x>,<x<->e>,<e<->x>,<e->t2999>,<t0->e>);");
  const Loaded l = load_text(text);
  ASSERT_TRUE(l.result.ok()) << dump(l.result.diagnostics);
  const auto impossible = with_code(l.result.diagnostics, "impossible-program");
  ASSERT_EQ(impossible.size(), 1u) << dump(l.result.diagnostics);
  EXPECT_NE(impossible[0]->message.find("agent 'a2999' can never hold 't0'"), std::string::npos)
      << impossible[0]->message;
  EXPECT_EQ(l.result.diagnostics.all().size(), 1u) << dump(l.result.diagnostics);
}

TEST(Hardening, Item14_AStopCheckStopsParsingAndValidation) {
  const std::string text = xpmc::workload::colony_of_agents(3000);
  // stops at once: in the parser
  {
    LoadOptions options;
    options.stop = [] { return true; };
    const SourceFile file("big.lulu", text);
    EXPECT_THROW(load(file, options), Stopped);
  }
  // stops after some calls: wherever it is then, parsing or validating
  for (const int after : {2, 10, 20}) {
    int calls = 0;
    LoadOptions options;
    options.stop = [&calls, after] { return ++calls > after; };
    const SourceFile file("big.lulu", text);
    EXPECT_THROW(load(file, options), Stopped) << after;
    EXPECT_EQ(calls, after + 1);
  }
  // validation on its own stops too
  const Loaded l = load_text(text);
  ASSERT_TRUE(l.result.ok());
  ValidateOptions options;
  options.stop = [] { return true; };
  Diagnostics d;
  EXPECT_THROW(validate(*l.result.model, d, options), Stopped);
}

TEST(Hardening, Item14_StopAfterGivesNoCheckForNoLimit) {
  EXPECT_FALSE(stop_after(0));
  EXPECT_FALSE(stop_after(-1));
  const auto soon = stop_after(1e-9);
  ASSERT_TRUE(soon);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1);
  while (std::chrono::steady_clock::now() < until) {
  }
  EXPECT_TRUE(soon());
}

}  // namespace
