// summarize(): the one-screen description `xpmc check` prints.
#include <string>

#include <gtest/gtest.h>

#include "model_testing.hpp"
#include "xpmc/model/summary.hpp"
#include "xpmc/model/wildcard.hpp"

namespace {

using namespace xpmc::testing;
using xpmc::model::summarize;

TEST(SummaryTest, SwarmInListOrder) {
  const Parsed p = parse_text(
      "pswarm = { global_env = {g, e, g}; in_global_env = {i}; out_global_env = {}; C = {q, p};\n"
      "  p = { A = {a, b, c}; e = e; f = f; n = 1; env = {a, e, a}; B = {y, x};\n"
      "        x = ({e}; < e->a >, < a<->e / e->e >);\n"
      "        y = ({a}; < a<=>g >); };\n"
      "  q = { A = {S_*}; e = e; f = f; n = 2; env = {}; B = {z};\n"
      "        z = ({e, S_%id}; < e<I=>i, S_%id<=O>e >); };\n"
      "}");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  const auto s = summarize(*p.model);
  EXPECT_EQ(s.kind, ModelKind::swarm);
  EXPECT_EQ(s.name, "pswarm");
  EXPECT_EQ(s.global_env_objects, 2u);  // e excluded
  EXPECT_EQ(s.in_global_env_objects, 1u);
  EXPECT_EQ(s.out_global_env_objects, 0u);
  EXPECT_EQ(s.wildcards, kWildcardStar | kWildcardId);
  ASSERT_EQ(s.colonies.size(), 2u);
  EXPECT_EQ(s.colonies[0].name, "q");  // the order of C, not of definition
  EXPECT_EQ(s.colonies[1].name, "p");
  const auto& cp = s.colonies[1];
  EXPECT_EQ(cp.capacity, 1u);
  EXPECT_EQ(cp.alphabet_size, 3u);
  EXPECT_EQ(cp.env_objects, 2u);
  EXPECT_EQ(cp.programs, 3u);
  EXPECT_EQ(cp.rules_by_kind[static_cast<std::size_t>(RuleKind::evolution)], 2u);
  EXPECT_EQ(cp.rules_by_kind[static_cast<std::size_t>(RuleKind::communication)], 1u);
  EXPECT_EQ(cp.rules_by_kind[static_cast<std::size_t>(RuleKind::exteroceptive)], 1u);
  ASSERT_EQ(cp.agents.size(), 2u);
  EXPECT_EQ(cp.agents[0].name, "y");  // the order of B
  EXPECT_EQ(cp.agents[1].name, "x");
  EXPECT_EQ(cp.agents[1].programs, 2u);
  EXPECT_EQ(cp.agents[1].checking_rules, 1u);
  EXPECT_EQ(cp.agents[1].objects, 1u);
  EXPECT_EQ(cp.agents[1].initial, "{e}");
  const auto& cq = s.colonies[0];
  EXPECT_EQ(cq.capacity, 2u);
  EXPECT_EQ(cq.agents.at(0).initial, "{e, S_%id}");
  EXPECT_EQ(cq.rules_by_kind[static_cast<std::size_t>(RuleKind::in_exteroceptive)], 1u);
  EXPECT_EQ(cq.rules_by_kind[static_cast<std::size_t>(RuleKind::out_exteroceptive)], 1u);
}

TEST(SummaryTest, UnlistedDefinitionsFollowListedOnes) {
  const Parsed p = parse_text("pi = { n = 1; B = {b}; a = ({e}; < e->e >); b = ({e}; < e->e >); }");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  const auto s = summarize(*p.model);
  EXPECT_EQ(s.kind, ModelKind::colony);
  ASSERT_EQ(s.colonies.size(), 1u);
  ASSERT_EQ(s.colonies[0].agents.size(), 2u);
  EXPECT_EQ(s.colonies[0].agents[0].name, "b");
  EXPECT_EQ(s.colonies[0].agents[1].name, "a");
  EXPECT_EQ(s.wildcards, kWildcardNone);
}

}  // namespace
