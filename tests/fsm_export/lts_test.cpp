// LTSs: the action table, the builder (sorting, duplicates), the reachable
// part, and the Aldebaran format both ways, with located errors.
#include <random>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "lts_testing.hpp"
#include "xpmc/fsm_export/lts.hpp"

namespace {

using namespace xpmc::fsm_export;
using xpmc::model::Diagnostics;
using xpmc::model::SourceFile;
using xpmc::testing::edge_list;
using xpmc::testing::make_lts;

TEST(ActionTable, TauIsActionZeroAndNamesAreInterned) {
  ActionTable t;
  EXPECT_EQ(t.size(), 1u);
  EXPECT_EQ(t.name(kTau), "tau");
  EXPECT_EQ(t.intern("tau"), kTau);
  const ActionId a = t.intern("a"), b = t.intern("in(light=1)");
  EXPECT_NE(a, b);
  EXPECT_EQ(t.intern("a"), a);
  EXPECT_EQ(t.find("in(light=1)"), b);
  EXPECT_EQ(t.find("missing"), ActionTable::kNone);
  EXPECT_EQ(t.size(), 3u);
}

TEST(LtsBuilder, SortsAndKeepsDuplicatesOnce) {
  LtsBuilder builder;
  builder.reserve_states(3);
  builder.set_initial(1);
  builder.add_transition(2, "b", 0);
  builder.add_transition(0, "a", 1);
  builder.add_transition(0, "tau", 2);
  builder.add_transition(2, "b", 0);
  builder.add_transition(0, "a", 1);
  builder.add_transition(0, "a", 0);
  const Lts lts = builder.build();
  EXPECT_EQ(lts.state_count(), 3u);
  EXPECT_EQ(lts.transition_count(), 4u);
  EXPECT_EQ(lts.initial(), 1u);
  // out-edges of a state come by action id (tau first), then target
  std::vector<std::pair<std::string, StateId>> out;
  lts.for_each_out(0, [&](ActionId a, StateId t) { out.emplace_back(lts.actions().name(a), t); });
  const std::vector<std::pair<std::string, StateId>> expected{{"tau", 2}, {"a", 0}, {"a", 1}};
  EXPECT_EQ(out, expected);
  // the builder is left empty
  EXPECT_EQ(builder.state_count(), 0u);
  EXPECT_EQ(builder.actions().size(), 1u);
}

TEST(LtsBuilder, CreatesStatesAsTransitionsNeedThem) {
  LtsBuilder builder;
  builder.add_transition(0, "a", 7);
  EXPECT_EQ(builder.state_count(), 8u);
  const Lts lts = builder.build();
  EXPECT_EQ(lts.state_count(), 8u);
  // an empty builder still gives the initial state
  EXPECT_EQ(LtsBuilder().build().state_count(), 1u);
}

TEST(LtsBuilder, RejectsAnActionNotInTheTable) {
  LtsBuilder builder;
  EXPECT_THROW(builder.add_transition(0, ActionId{5}, 1), std::out_of_range);
}

TEST(ReachablePart, RenumbersBreadthFirstAndDropsTheRest) {
  // 3 -a-> 1 -b-> 4 -c-> 1; 0 and 2 unreachable from 3
  const Lts lts = make_lts(5, 3, {{3, "a", 1}, {1, "b", 4}, {4, "c", 1}, {0, "a", 3}, {2, "b", 2}});
  const Lts r = reachable_part(lts);
  EXPECT_EQ(r.state_count(), 3u);
  EXPECT_EQ(r.transition_count(), 3u);
  EXPECT_EQ(r.initial(), 0u);
  const std::vector<std::tuple<StateId, std::string, StateId>> expected{{0, "a", 1}, {1, "b", 2}, {2, "c", 1}};
  EXPECT_EQ(edge_list(r), expected);
}

TEST(WriteAut, WritesTheHeaderAndOneLinePerTransition) {
  const Lts lts = make_lts(3, 1, {{1, "a", 2}, {2, "tau", 0}, {0, "in(light=1)", 1}});
  std::ostringstream out;
  write_aut(out, lts);
  EXPECT_EQ(out.str(),
            "des (1,3,3)\n"
            "(0,\"in(light=1)\",1)\n"
            "(1,\"a\",2)\n"
            "(2,\"tau\",0)\n");
}

TEST(WriteAut, RefusesANameWithALineBreak) {
  const Lts lts = make_lts(1, 0, {{0, "a\nb", 0}});
  std::ostringstream out;
  EXPECT_THROW(write_aut(out, lts), std::invalid_argument);
}

std::optional<Lts> read(const std::string& text, Diagnostics& d, const SourceFile** file = nullptr) {
  static std::unique_ptr<SourceFile> keep;
  keep = std::make_unique<SourceFile>("test.aut", text);
  if (file) *file = keep.get();
  return read_aut(*keep, d);
}

TEST(ReadAut, RoundTripsRandomLtss) {
  std::mt19937 rng(7);
  for (int i = 0; i < 40; ++i) {
    LtsBuilder builder;
    const auto n = std::uniform_int_distribution<StateId>(1, 40)(rng);
    builder.reserve_states(n);
    builder.set_initial(std::uniform_int_distribution<StateId>(0, n - 1)(rng));
    const char* names[] = {"tau", "a", "in(light=1)", "out \"x\", y", "b_2"};
    for (StateId k = 0; k < 2 * n; ++k) {
      builder.add_transition(std::uniform_int_distribution<StateId>(0, n - 1)(rng), names[rng() % 5],
                             std::uniform_int_distribution<StateId>(0, n - 1)(rng));
    }
    const Lts lts = builder.build();
    std::ostringstream out;
    write_aut(out, lts);
    Diagnostics d;
    const auto back = read(out.str(), d);
    ASSERT_TRUE(back) << xpmc::model::render(d, SourceFile("test.aut", out.str()));
    EXPECT_EQ(back->state_count(), lts.state_count());
    EXPECT_EQ(back->initial(), lts.initial());
    EXPECT_EQ(edge_list(*back), edge_list(lts));
  }
}

TEST(ReadAut, AcceptsUnquotedLabelsSpacesBlankLinesAndCrlf) {
  Diagnostics d;
  const auto lts = read("\n  des ( 0 , 3 , 2 )\r\n( 0 , a , 1 )\r\n\n(1,tau,0)\n(1, \"x,y\" , 1)", d);
  ASSERT_TRUE(lts);
  EXPECT_FALSE(d.has_errors());
  const std::vector<std::tuple<StateId, std::string, StateId>> expected{{0, "a", 1}, {1, "tau", 0}, {1, "x,y", 1}};
  EXPECT_EQ(edge_list(*lts), expected);
  // "tau" is the silent action
  bool silent = false;
  lts->for_each_out(1, [&](ActionId a, StateId t) { silent = silent || (a == kTau && t == 0); });
  EXPECT_TRUE(silent);
}

struct BadAut {
  const char* text;
  std::uint32_t line, column;
  const char* message_part;
};

class ReadAutErrors : public ::testing::TestWithParam<BadAut> {};

TEST_P(ReadAutErrors, AreLocated) {
  const BadAut& bad = GetParam();
  Diagnostics d;
  const SourceFile* file = nullptr;
  const auto lts = read(bad.text, d, &file);
  EXPECT_FALSE(lts);
  ASSERT_TRUE(d.has_errors());
  const auto& first = d.all().front();
  EXPECT_EQ(first.code, "aut-syntax");
  EXPECT_EQ(first.range.begin.line, bad.line) << first.message;
  EXPECT_EQ(first.range.begin.column, bad.column) << first.message;
  EXPECT_NE(first.message.find(bad.message_part), std::string::npos) << first.message;
  // renders like a compiler's diagnostic
  const std::string text = xpmc::model::render(d, *file);
  EXPECT_NE(text.find(fmt::format("test.aut:{}:{}: error:", bad.line, bad.column)), std::string::npos) << text;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ReadAutErrors,
    ::testing::Values(BadAut{"", 1, 1, "expected the header"}, BadAut{"digraph {}\n", 1, 1, "expected the header"},
                      BadAut{"des (0, 1)\n(0,a,0)\n", 1, 10, "expected ','"},
                      BadAut{"des (x, 1, 1)\n", 1, 6, "the initial state"},
                      BadAut{"des (3, 0, 2)\n", 1, 1, "initial state 3"},
                      BadAut{"des (0, 0, 0)\n", 1, 1, "at least one state"},
                      BadAut{"des (0, 1, 1) extra\n(0,a,0)\n", 1, 15, "after the header"},
                      BadAut{"des (0, 2, 2)\n(0,a,1)\n(0,b,5)\n", 3, 6, "target state 5"},
                      BadAut{"des (0, 1, 2)\n(9,a,1)\n", 2, 2, "source state 9"},
                      BadAut{"des (0, 1, 2)\n(0,\"a,1)\n", 2, 4, "quoted label"},
                      BadAut{"des (0, 1, 2)\n(0,,1)\n", 2, 4, "expected a label"},
                      BadAut{"des (0, 1, 2)\n(0 a 1)\n", 2, 4, "expected ','"},
                      BadAut{"des (0, 1, 2)\n0,a,1\n", 2, 1, "expected '('"},
                      BadAut{"des (0, 1, 2)\n(0,a,1) x\n", 2, 9, "after the transition"},
                      BadAut{"des (0, 1, 2)\n(0,a,b,1)\n", 2, 5, "cannot hold a comma"},
                      BadAut{"des (0, 1, 2)\n(0,a,1\n", 2, 7, "expected ')'"},
                      BadAut{"des (0, 3, 2)\n(0,a,1)\n", 1, 1, "declares 3 transitions but the file has 1"},
                      BadAut{"des (0, 99999999999999999999, 2)\n", 1, 9, "too large"}));

TEST(ReadAut, ReportsEveryBadLineUpToALimit) {
  std::string text = "des (0, 30, 1)\n";
  for (int i = 0; i < 30; ++i) text += "(0,a,7)\n";
  Diagnostics d;
  EXPECT_FALSE(read(text, d));
  EXPECT_EQ(d.error_count(), 20u);
  EXPECT_EQ(d.all()[1].range.begin.line, 3u);
}

}  // namespace
