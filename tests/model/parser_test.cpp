// The Lulu parser: one test per construct, per leniency (warning code and
// the model Lulu builds) and per kind of syntax error.
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "model_testing.hpp"

namespace {

using namespace xpmc::testing;
using xpmc::model::Environment;
using xpmc::model::ModelKind;
using xpmc::model::RuleKind;
using xpmc::model::Severity;

// A colony with every key (lines 1-7), then `agents` from line 8 on.
std::string colony(const std::string& agents, const std::string& b = "ag", const std::string& n = "1") {
  return "pi = {\n    A = {a, b};\n    e = e;\n    f = f;\n    n = " + n + ";\n    env = {a, f, f};\n    B = {" + b +
         "};\n" + agents + "}\n";
}

const Colony& only_colony(const Parsed& p) {
  EXPECT_TRUE(p.model.has_value()) << dump(p.diagnostics);
  EXPECT_EQ(p.model->colonies.size(), 1u);
  return p.model->colonies.at(0);
}

// `lenient` parses with exactly the warnings `codes_expected`, and to the
// model `canonical` (which parses without any diagnostic) describes.
void expect_lenient(const std::string& lenient, const std::string& canonical,
                    const std::vector<std::string>& codes_expected) {
  const Parsed clean = parse_text(canonical);
  ASSERT_TRUE(clean.model.has_value()) << canonical << dump(clean.diagnostics);
  ASSERT_EQ(clean.diagnostics.all().size(), 0u) << canonical << dump(clean.diagnostics);
  const Parsed p = parse_text(lenient);
  ASSERT_TRUE(p.model.has_value()) << lenient << dump(p.diagnostics);
  EXPECT_EQ(codes(p.diagnostics), codes_expected) << lenient << dump(p.diagnostics);
  for (const auto& d : p.diagnostics.all()) EXPECT_EQ(d.severity, Severity::warning) << d.code;
  EXPECT_TRUE(*p.model == *clean.model) << lenient;
}

// Parsing stops with exactly one error, of code `code`, at line:column.
void expect_syntax_error(const std::string& text, const std::string& code, std::uint32_t line,
                         std::uint32_t column) {
  const Parsed p = parse_text(text);
  EXPECT_FALSE(p.model.has_value()) << text;
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << text << "\n" << dump(p.diagnostics);
  const auto& d = p.diagnostics.all()[0];
  EXPECT_EQ(d.severity, Severity::error) << text;
  EXPECT_EQ(d.code, code) << text << "\n" << d.message;
  EXPECT_EQ(d.range.begin.line, line) << text << "\n" << d.message;
  EXPECT_EQ(d.range.begin.column, column) << text << "\n" << d.message;
}

// ---------------------------------------------------------------- constructs

TEST(ParserTest, SingleColonyWithoutTrailingSemicolon) {
  const Parsed p = parse_text(colony("    ag = ({e}; < e->a >);\n"));
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  EXPECT_EQ(p.model->kind, ModelKind::colony);
  EXPECT_EQ(p.model->name.value, "pi");
  EXPECT_FALSE(p.model->global_env);
  EXPECT_FALSE(p.model->in_global_env);
  EXPECT_FALSE(p.model->out_global_env);
  EXPECT_FALSE(p.model->colony_names);
  const Colony& c = only_colony(p);
  EXPECT_EQ(c.name.value, "pi");
  EXPECT_EQ(agent_names(c), (std::vector<std::string>{"ag"}));
}

TEST(ParserTest, SingleColonyWithTrailingSemicolon) {
  const std::string body = colony("    ag = ({e}; < e->a >);\n");
  const Parsed without = parse_text(body);
  const Parsed with = parse_text(body.substr(0, body.size() - 1) + ";\n");
  ASSERT_TRUE(with.model) << dump(with.diagnostics);
  EXPECT_EQ(with.diagnostics.all().size(), 0u) << dump(with.diagnostics);
  ASSERT_TRUE(without.model);
  EXPECT_TRUE(*with.model == *without.model);
}

TEST(ParserTest, ColonyNamedOtherThanPi) {
  const Parsed p = parse_text("my_colony = { n = 1; B = {}; };");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.model->kind, ModelKind::colony);
  EXPECT_EQ(p.model->name.value, "my_colony");
  EXPECT_EQ(only_colony(p).name.value, "my_colony");
}

TEST(ParserTest, EveryColonyKey) {
  const Parsed p = parse_text(colony("    ag = ({e}; < e->a >);\n", "ag", "1"));
  const Colony& c = only_colony(p);
  ASSERT_TRUE(c.alphabet);
  EXPECT_EQ(values(c.alphabet->items), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(text_of(*p.file, c.alphabet->range), "{a, b}");
  EXPECT_EQ(c.alphabet->range.begin.line, 2u);
  ASSERT_TRUE(c.elementary);
  EXPECT_EQ(c.elementary->value, "e");
  EXPECT_EQ(c.elementary->range.begin.line, 3u);
  EXPECT_EQ(c.elementary->range.begin.column, 9u);
  ASSERT_TRUE(c.final_object);
  EXPECT_EQ(c.final_object->value, "f");
  EXPECT_EQ(c.final_object->range.begin.line, 4u);
  ASSERT_TRUE(c.capacity);
  EXPECT_EQ(c.capacity->value, 1u);
  EXPECT_EQ(c.capacity->range.begin.line, 5u);
  EXPECT_EQ(c.capacity->range.begin.column, 9u);
  ASSERT_TRUE(c.env);
  EXPECT_EQ(c.env->counts(), (std::map<std::string, std::uint32_t>{{"a", 1}, {"f", 2}}));
  EXPECT_EQ(c.env->size(), 3u);
  EXPECT_EQ(text_of(*p.file, c.env->range), "{a, f, f}");
  ASSERT_TRUE(c.agent_names);
  EXPECT_EQ(values(c.agent_names->items), (std::vector<std::string>{"ag"}));
  EXPECT_EQ(c.agent_names->items[0].range.begin.line, 7u);
  EXPECT_EQ(c.agent_names->items[0].range.begin.column, 10u);
  EXPECT_EQ(c.e(), "e");
}

TEST(ParserTest, OtherElementaryAndFinalObjects) {
  const Parsed p = parse_text("pi = { e = z; f = done; n = 1; B = {}; }");
  const Colony& c = only_colony(p);
  EXPECT_EQ(c.e(), "z");
  ASSERT_TRUE(c.final_object);
  EXPECT_EQ(c.final_object->value, "done");
}

TEST(ParserTest, KeysAreOptionalForTheParser) {
  const Parsed p = parse_text("pi = { }");
  const Colony& c = only_colony(p);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  EXPECT_FALSE(c.alphabet);
  EXPECT_FALSE(c.elementary);
  EXPECT_FALSE(c.final_object);
  EXPECT_FALSE(c.capacity);
  EXPECT_FALSE(c.env);
  EXPECT_FALSE(c.agent_names);
  EXPECT_EQ(c.e(), "e");  // undeclared e defaults to "e"
}

TEST(ParserTest, EmptyLists) {
  const Parsed p = parse_text("pi = { A = {}; env = {}; B = {}; }");
  const Colony& c = only_colony(p);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  ASSERT_TRUE(c.alphabet && c.env && c.agent_names);
  EXPECT_TRUE(c.alphabet->items.empty());
  EXPECT_EQ(c.env->size(), 0u);
  EXPECT_TRUE(c.agent_names->items.empty());
}

TEST(ParserTest, SwarmWithGlobalEnvironmentsAndSeveralColonies) {
  const std::string text =
      "pswarm = {\n"
      "    global_env = {g, g, h};\n"
      "    in_global_env = {i};\n"
      "    out_global_env = {o, o};\n"
      "    C = {p1, p2};\n"
      "    p1 = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag}; ag = ({e}; < e->x >); };\n"
      "    p2 = { A = {y}; e = e; f = f; n = 1; env = {y}; B = {u, v};\n"
      "        u = ({e}; < e<=>g >, < e<I=>i >);\n"
      "        v = ({e}; < e<=O>o >);\n"
      "    };\n"
      "}\n";
  const Parsed p = parse_text(text);
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  const Model& m = *p.model;
  EXPECT_EQ(m.kind, ModelKind::swarm);
  EXPECT_EQ(m.name.value, "pswarm");
  ASSERT_TRUE(m.global_env && m.in_global_env && m.out_global_env && m.colony_names);
  EXPECT_EQ(m.global_env->counts(), (std::map<std::string, std::uint32_t>{{"g", 2}, {"h", 1}}));
  EXPECT_EQ(m.in_global_env->counts(), (std::map<std::string, std::uint32_t>{{"i", 1}}));
  EXPECT_EQ(m.out_global_env->counts(), (std::map<std::string, std::uint32_t>{{"o", 2}}));
  EXPECT_EQ(m.global_env->range.begin.line, 2u);
  EXPECT_EQ(values(m.colony_names->items), (std::vector<std::string>{"p1", "p2"}));
  ASSERT_EQ(m.colonies.size(), 2u);
  EXPECT_EQ(m.colonies[0].name.value, "p1");
  EXPECT_EQ(m.colonies[1].name.value, "p2");
  EXPECT_EQ(m.colonies[0].name.range.begin.line, 6u);
  EXPECT_EQ(m.colonies[1].name.range.begin.line, 7u);
  EXPECT_EQ(agent_names(m.colonies[1]), (std::vector<std::string>{"u", "v"}));
  ASSERT_NE(m.find_colony("p2"), nullptr);
  EXPECT_EQ(m.find_colony("p2")->find_agent("v")->programs.at(0).rules.at(0).first.kind, RuleKind::out_exteroceptive);
  EXPECT_EQ(m.find_colony("p3"), nullptr);
  EXPECT_EQ(text_of(*p.file, m.colonies[0].range).substr(0, 6), "p1 = {");
  EXPECT_EQ(text_of(*p.file, m.colonies[0].range).back(), '}');
}

TEST(ParserTest, SwarmWithTrailingSemicolonAndOnlyC) {
  const Parsed p = parse_text("pswarm = { C = {}; };\n");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u);
  EXPECT_EQ(p.model->kind, ModelKind::swarm);
  EXPECT_FALSE(p.model->global_env);
  EXPECT_FALSE(p.model->in_global_env);
  EXPECT_FALSE(p.model->out_global_env);
  EXPECT_TRUE(p.model->colonies.empty());
}

TEST(ParserTest, AgentWithSeveralProgramsInOrder) {
  const Parsed p = parse_text(colony("    ag = ({e, a};\n        < e->a, a->b >,\n        < a<->e, e->e >,\n"
                                     "        < e->b, b->e >);\n",
                                     "ag", "2"));
  const Colony& c = only_colony(p);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  ASSERT_EQ(c.agents.size(), 1u);
  const Agent& ag = c.agents[0];
  EXPECT_EQ(ag.name.value, "ag");
  EXPECT_EQ(ag.objects.counts(), (std::map<std::string, std::uint32_t>{{"a", 1}, {"e", 1}}));
  ASSERT_EQ(ag.programs.size(), 3u);
  EXPECT_EQ(ag.programs[0].rules.at(0).first.rhs.value, "a");
  EXPECT_EQ(ag.programs[1].rules.at(0).first.kind, RuleKind::communication);
  EXPECT_EQ(ag.programs[2].rules.at(1).first.lhs.value, "b");
  for (const auto& prog : ag.programs) EXPECT_EQ(prog.rules.size(), 2u);
  EXPECT_EQ(c.find_agent("ag"), &c.agents[0]);
  EXPECT_EQ(c.find_agent("nobody"), nullptr);
}

TEST(ParserTest, DuplicateProgramsAreKept) {
  const Parsed p = parse_text(colony("    ag = ({e}; < e->a >, < e->a >, < e->b >);\n"));
  EXPECT_EQ(program_counts(only_colony(p)), (std::vector<std::size_t>{3}));
}

TEST(ParserTest, EachSimpleRuleKind) {
  const Parsed p = parse_text(
      "pswarm = { C = {p}; p = { n = 5; B = {ag};\n"
      "  ag = ({e, e, e, e, e}; < a->b, c<->d, g<=>h, i<I=>j, k<=O>l >); }; }");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  const auto& rules = p.model->colonies.at(0).agents.at(0).programs.at(0).rules;
  ASSERT_EQ(rules.size(), 5u);
  const std::vector<RuleKind> kinds{RuleKind::evolution, RuleKind::communication, RuleKind::exteroceptive,
                                    RuleKind::in_exteroceptive, RuleKind::out_exteroceptive};
  const std::vector<std::pair<std::string, std::string>> sides{{"a", "b"}, {"c", "d"}, {"g", "h"}, {"i", "j"}, {"k", "l"}};
  const std::vector<Environment> envs{Environment::none, Environment::colony, Environment::global,
                                      Environment::in_global, Environment::out_global};
  for (std::size_t i = 0; i < rules.size(); ++i) {
    EXPECT_FALSE(rules[i].is_checking()) << i;
    EXPECT_EQ(rules[i].first.kind, kinds[i]) << i;
    EXPECT_EQ(rules[i].first.lhs.value, sides[i].first) << i;
    EXPECT_EQ(rules[i].first.rhs.value, sides[i].second) << i;
    EXPECT_EQ(rules[i].first.is_swap(), i != 0) << i;
    EXPECT_EQ(info(rules[i].first.kind).environment, envs[i]) << i;
  }
}

TEST(ParserTest, CheckingRulesWithMixedKinds) {
  const Parsed p = parse_text(
      "pswarm = { C = {p}; p = { n = 3; B = {ag};\n"
      "  ag = ({e, e, e}; < e<->a / e<=>b, a<I=>e/b->c, c<=O>e / e->e >); }; }");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
  const auto& rules = p.model->colonies.at(0).agents.at(0).programs.at(0).rules;
  ASSERT_EQ(rules.size(), 3u);
  for (const auto& r : rules) ASSERT_TRUE(r.is_checking());
  EXPECT_EQ(rules[0].first.kind, RuleKind::communication);
  EXPECT_EQ(rules[0].alternative->kind, RuleKind::exteroceptive);
  EXPECT_EQ(rules[0].first.rhs.value, "a");
  EXPECT_EQ(rules[0].alternative->rhs.value, "b");
  EXPECT_EQ(rules[1].first.kind, RuleKind::in_exteroceptive);
  EXPECT_EQ(rules[1].alternative->kind, RuleKind::evolution);
  EXPECT_EQ(rules[1].first.lhs.value, "a");
  EXPECT_EQ(rules[1].alternative->lhs.value, "b");
  EXPECT_EQ(rules[1].alternative->rhs.value, "c");
  EXPECT_EQ(rules[2].first.kind, RuleKind::out_exteroceptive);
  EXPECT_EQ(rules[2].alternative->kind, RuleKind::evolution);
}

TEST(ParserTest, WildcardsAreKeptAsWritten) {
  const Parsed p = parse_text(
      "pswarm = { global_env = {S_%id, B_*}; C = {p}; p = { A = {S_*, s_%id, B_W_ALL, _W_ID}; n = 2; B = {ag};\n"
      "  ag = ({S_%id, e}; < S_*<->e, e->B_W_ALL >, < s_from_%id<=O>e, _W_ID->ID_*_%id >); }; }");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  const Model& m = *p.model;
  EXPECT_EQ(values(m.global_env->items), (std::vector<std::string>{"S_%id", "B_*"}));
  const Colony& c = m.colonies.at(0);
  EXPECT_EQ(values(c.alphabet->items), (std::vector<std::string>{"S_*", "s_%id", "B_W_ALL", "_W_ID"}));
  EXPECT_EQ(c.agents.at(0).objects.counts(), (std::map<std::string, std::uint32_t>{{"S_%id", 1}, {"e", 1}}));
  const auto& p0 = c.agents.at(0).programs.at(0).rules;
  const auto& p1 = c.agents.at(0).programs.at(1).rules;
  EXPECT_EQ(p0.at(0).first.lhs.value, "S_*");
  EXPECT_EQ(p0.at(1).first.rhs.value, "B_W_ALL");
  EXPECT_EQ(p1.at(0).first.lhs.value, "s_from_%id");
  EXPECT_EQ(p1.at(1).first.lhs.value, "_W_ID");
  EXPECT_EQ(p1.at(1).first.rhs.value, "ID_*_%id");
  EXPECT_EQ(c.agents.at(0).programs.size(), 2u);  // no expansion at parse time
}

TEST(ParserTest, SourceRangesOfAgentsProgramsAndRules) {
  const std::string text =
      "pi = {\n"
      "    n = 2; B = {ag};\n"
      "    ag = ({e, a};\n"
      "        < e->a, a<->e >,\n"
      "        < a->b / e<->b,  b->e >);\n"
      "}\n";
  const Parsed p = parse_text(text);
  const Colony& c = only_colony(p);
  const Agent& ag = c.agents.at(0);
  const SourceFile& f = *p.file;
  EXPECT_EQ(text_of(f, ag.name.range), "ag");
  EXPECT_EQ(ag.name.range.begin.line, 3u);
  EXPECT_EQ(ag.name.range.begin.column, 5u);
  EXPECT_EQ(text_of(f, ag.range),
            "ag = ({e, a};\n        < e->a, a<->e >,\n        < a->b / e<->b,  b->e >)");
  EXPECT_EQ(text_of(f, ag.objects.range), "{e, a}");
  ASSERT_EQ(ag.programs.size(), 2u);
  EXPECT_EQ(text_of(f, ag.programs[0].range), "< e->a, a<->e >");
  EXPECT_EQ(ag.programs[0].range.begin.line, 4u);
  EXPECT_EQ(ag.programs[0].range.begin.column, 9u);
  EXPECT_EQ(text_of(f, ag.programs[1].range), "< a->b / e<->b,  b->e >");
  const auto& r0 = ag.programs[0].rules;
  EXPECT_EQ(text_of(f, r0[0].range), "e->a");
  EXPECT_EQ(text_of(f, r0[0].first.range), "e->a");
  EXPECT_EQ(text_of(f, r0[1].range), "a<->e");
  EXPECT_EQ(r0[1].range.begin.column, 17u);
  EXPECT_EQ(text_of(f, r0[1].first.lhs.range), "a");
  EXPECT_EQ(text_of(f, r0[1].first.rhs.range), "e");
  EXPECT_EQ(r0[1].first.rhs.range.begin.column, 21u);
  const auto& r1 = ag.programs[1].rules;
  EXPECT_EQ(text_of(f, r1[0].range), "a->b / e<->b");
  EXPECT_EQ(text_of(f, r1[0].first.range), "a->b");
  EXPECT_EQ(text_of(f, r1[0].alternative->range), "e<->b");
  EXPECT_EQ(r1[0].alternative->range.begin.line, 5u);
  EXPECT_EQ(r1[0].alternative->range.begin.column, 18u);
  EXPECT_EQ(text_of(f, r1[1].range), "b->e");
  EXPECT_EQ(text_of(f, c.range), text.substr(0, text.size() - 1));  // the whole colony, '}' included
  EXPECT_EQ(text_of(f, p.model->name.range), "pi");
}

TEST(ParserTest, DuplicateKeyIsAnErrorButTheModelIsKept) {
  const Parsed p = parse_text("pi = {\n  n = 1;\n  A = {a};\n  n = 2;\n  A = {b};\n}");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(codes(p.diagnostics), (std::vector<std::string>{"duplicate-key", "duplicate-key"}));
  const auto& d = p.diagnostics.all()[0];
  EXPECT_EQ(d.severity, Severity::error);
  EXPECT_EQ(d.range.begin.line, 4u);
  EXPECT_EQ(d.range.begin.column, 3u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(d.notes[0].range.begin.line, 2u);
  EXPECT_EQ(p.diagnostics.all()[1].range.begin.line, 5u);
  const Colony& c = p.model->colonies.at(0);
  EXPECT_EQ(c.capacity->value, 1u);  // the first definition is kept
  EXPECT_EQ(values(c.alphabet->items), (std::vector<std::string>{"a"}));
}

TEST(ParserTest, LargestCapacityIsAccepted) {
  const Parsed p = parse_text("pi = { n = 1000000; }");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.model->colonies.at(0).capacity->value, 1000000u);
}

// ---------------------------------------------------------------- leniencies

TEST(ParserTest, MissingCommaBetweenPrograms) {
  expect_lenient(colony("    ag = ({e}; < e->a > < a->e >);\n"), colony("    ag = ({e}; < e->a >, < a->e >);\n"),
                 {"lenient-program-comma"});
  const Parsed p = parse_text(colony("    ag = ({e}; < e->a >\n        < a->e >);\n"));
  const auto& d = p.diagnostics.all().at(0);
  EXPECT_EQ(d.range.begin.line, 9u);
  EXPECT_EQ(d.range.begin.column, 9u);
  EXPECT_EQ(text_of(*p.file, d.range), "<");
  EXPECT_EQ(program_counts(only_colony(p)), (std::vector<std::size_t>{2}));
}

TEST(ParserTest, MissingCommaInAList) {
  expect_lenient("pi = { A = {a b, c}; n = 1; B = {}; }", "pi = { A = {a, b, c}; n = 1; B = {}; }",
                 {"lenient-list-comma"});
  expect_lenient(colony("    ag = ({e a}; < e->a >);\n", "ag", "2"),
                 colony("    ag = ({e, a}; < e->a >);\n", "ag", "2"), {"lenient-list-comma"});
  const Parsed p = parse_text("pi = {\n  B = {x y};\n}");
  ASSERT_EQ(p.diagnostics.all().size(), 1u);
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.line, 2u);
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.column, 10u);
}

TEST(ParserTest, ExtraCommas) {
  expect_lenient("pi = { A = {a,, b}; }", "pi = { A = {a, b}; }", {"lenient-extra-comma"});
  expect_lenient("pi = { A = {, a}; }", "pi = { A = {a}; }", {"lenient-extra-comma"});
  expect_lenient("pi = { env = {a, , ,b}; }", "pi = { env = {a, b}; }", {"lenient-extra-comma", "lenient-extra-comma"});
  expect_lenient(colony("    ag = ({e}; < e->a >,, < a->e >);\n"), colony("    ag = ({e}; < e->a >, < a->e >);\n"),
                 {"lenient-extra-comma"});
  expect_lenient(colony("    ag = ({e};, < e->a >);\n"), colony("    ag = ({e}; < e->a >);\n"), {"lenient-extra-comma"});
  const Parsed p = parse_text("pi = { A = {a,, b}; }");
  EXPECT_EQ(p.diagnostics.all().at(0).range.begin.column, 15u);  // the second ','
}

TEST(ParserTest, TrailingCommas) {
  expect_lenient("pi = { A = {a, b,}; }", "pi = { A = {a, b}; }", {"lenient-trailing-comma"});
  expect_lenient(colony("    ag = ({e}; < e->a >, < a->e >,\n    );\n"),
                 colony("    ag = ({e}; < e->a >, < a->e >);\n"), {"lenient-trailing-comma"});
  const Parsed p = parse_text("pi = { A = {a, b,}; }");
  EXPECT_EQ(p.diagnostics.all().at(0).range.begin.column, 17u);  // the last ','
  EXPECT_EQ(text_of(*p.file, p.diagnostics.all().at(0).range), ",");
}

TEST(ParserTest, StrayParenAfterAgent) {
  expect_lenient(colony("    ag = ({e}; < e->a >));\n"), colony("    ag = ({e}; < e->a >);\n"), {"lenient-stray-paren"});
  expect_lenient(colony("    ag = ({e}; < e->a >)));\n"), colony("    ag = ({e}; < e->a >);\n"),
                 {"lenient-stray-paren", "lenient-stray-paren"});
  const Parsed p = parse_text(colony("    ag = ({e}; < e->a >));\n"));
  EXPECT_EQ(p.diagnostics.all().at(0).range.begin.line, 8u);
  EXPECT_EQ(p.diagnostics.all().at(0).range.begin.column, 25u);
}

TEST(ParserTest, StrayTokensAtEndOfColony) {
  // Lulu ends the colony at the ';' after the stray program and defines
  // nothing after it: here nothing else follows, so only a warning.
  const std::string lenient =
      "pi = {\n  n = 1; B = {ag};\n  ag = ({e}; < e->a >);\n      < a->e >);\n}\n";
  expect_lenient(lenient, "pi = {\n  n = 1; B = {ag};\n  ag = ({e}; < e->a >);\n}\n", {"lenient-stray-tokens"});
  const Parsed p = parse_text(lenient);
  const auto& d = p.diagnostics.all().at(0);
  EXPECT_EQ(d.range.begin.line, 4u);
  EXPECT_EQ(d.range.begin.column, 7u);
  EXPECT_EQ(text_of(*p.file, d.range), "< a->e >);");
  EXPECT_EQ(program_counts(only_colony(p)), (std::vector<std::size_t>{1}));
}

TEST(ParserTest, StrayTokensInSwarm) {
  expect_lenient("pswarm = { C = {p}; p = { n = 1; B = {}; }; junk }", "pswarm = { C = {p}; p = { n = 1; B = {}; }; }",
                 {"lenient-stray-tokens"});
}

// Same shape as the colony of the corpus file, inside a swarm.
TEST(ParserTest, StrayTokensAtEndOfColonyInSwarm) {
  const std::string lenient =
      "pswarm = {\n  C = {p};\n  p = {\n    n = 1; B = {ag};\n    ag = ({e}; < e->a >);\n"
      "        < a->e >);\n  };\n}\n";
  expect_lenient(lenient, "pswarm = {\n  C = {p};\n  p = {\n    n = 1; B = {ag};\n    ag = ({e}; < e->a >);\n  };\n}\n",
                 {"lenient-stray-tokens"});
}

// BUG (reported): after stray tokens end a colony, Colony::range is left
// default-constructed (offset 0, line 1, column 1, length 0) instead of
// starting at the colony's name.
TEST(ParserTest, ColonyRangeAfterStrayTokens) {
  const Parsed p = parse_text(
      "pswarm = {\n  C = {p};\n  p = {\n    n = 1; B = {ag};\n    ag = ({e}; < e->a >);\n"
      "        < a->e >);\n  };\n}\n");
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  const Colony& c = p.model->colonies.at(0);
  EXPECT_EQ(c.range.begin, c.name.range.begin);
  EXPECT_GT(c.range.length, 0u);
}

TEST(ParserTest, StrayTokensInCorpusFileDisperseWithNext) {
  XPMC_REQUIRE_CORPUS();
  const auto path = corpus_dir() / "lulu_kilobot_c__test_disperse_with_next.lulu";
  const Parsed p = parse_text(read_text(path));
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(codes(p.diagnostics),
            (std::vector<std::string>{"lenient-list-comma", "lenient-trailing-comma", "lenient-stray-tokens"}))
      << dump(p.diagnostics);
  const auto stray = with_code(p.diagnostics, "lenient-stray-tokens");
  ASSERT_EQ(stray.size(), 1u);
  EXPECT_EQ(stray[0]->range.begin.line, 75u);
  EXPECT_EQ(stray[0]->range.begin.column, 25u);
  EXPECT_EQ(text_of(*p.file, stray[0]->range), "< e->e, e->e,  B_all<->e >);");
  const Colony& c = p.model->colonies.at(0);
  EXPECT_EQ(agent_names(c), (std::vector<std::string>{"command", "motion", "led_rgb", "msg_distance"}));
  const Agent* msg = c.find_agent("msg_distance");
  ASSERT_NE(msg, nullptr);
  ASSERT_EQ(msg->programs.size(), 3u);  // Lulu drops the fourth, stray, program
  EXPECT_EQ(msg->programs[0].rules.at(2).first.rhs.value, "d_next");
  EXPECT_EQ(msg->programs[1].rules.at(2).first.lhs.value, "S_*");
  EXPECT_EQ(msg->programs[2].rules.at(2).first.lhs.value, "B_*");
  for (const auto& prog : msg->programs) {
    for (const auto& r : prog.rules) EXPECT_NE(r.first.lhs.value, "B_all");
  }
  // the missing comma in A: 'B_* B_all' gives both names
  EXPECT_EQ(c.alphabet->items.size(), 13u);
  EXPECT_EQ(c.alphabet->items.back().value, "B_all");
}

TEST(ParserTest, UnknownKeyAsLastItemOfColony) {
  expect_lenient(colony("    ag = ({e}; < e->a >);\n    foo = {x, y};\n"), colony("    ag = ({e}; < e->a >);\n"),
                 {"lenient-unknown-key"});
  expect_lenient("pi = { n = 1; bar = x; }", "pi = { n = 1; }", {"lenient-unknown-key"});
  const Parsed p = parse_text("pi = {\n  n = 1;\n  foo = 3;\n}");
  const auto& d = p.diagnostics.all().at(0);
  EXPECT_EQ(d.code, "lenient-unknown-key");
  EXPECT_EQ(d.range.begin.line, 3u);
  EXPECT_EQ(d.range.begin.column, 3u);
  EXPECT_EQ(text_of(*p.file, d.range), "foo = 3;");
}

TEST(ParserTest, UnknownKeyAsLastItemOfSwarm) {
  expect_lenient("pswarm = { C = {p}; p = { n = 1; }; foo = x; }", "pswarm = { C = {p}; p = { n = 1; }; }",
                 {"lenient-unknown-key"});
}

TEST(ParserTest, StrictLoadTurnsLeniencyIntoError) {
  const auto text = colony("    ag = ({e}; < e->a > < a->e >);\n");
  const Loaded lenient = load_text(text);
  EXPECT_EQ(count_code(lenient.result.diagnostics, "lenient-program-comma"), 1u);
  EXPECT_EQ(with_code(lenient.result.diagnostics, "lenient-program-comma")[0]->severity, Severity::warning);
  const Loaded strict = load_text(text, LoadOptions{.strict = true});
  ASSERT_EQ(count_code(strict.result.diagnostics, "lenient-program-comma"), 1u);
  EXPECT_EQ(with_code(strict.result.diagnostics, "lenient-program-comma")[0]->severity, Severity::error);
  EXPECT_FALSE(strict.result.ok());
  EXPECT_TRUE(strict.result.model.has_value());
}

// ------------------------------------------------------- lulu-stops-reading

TEST(ParserTest, StrayTokenFollowedByDefinitionsIsAnError) {
  const std::string text = "pi = {\n  n = 1;\n  oops;\n  B = {ag};\n  ag = ({e}; < e->e >);\n}";
  const Parsed p = parse_text(text);
  EXPECT_FALSE(p.model.has_value());
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << dump(p.diagnostics);
  const auto& d = p.diagnostics.all()[0];
  EXPECT_EQ(d.code, "lulu-stops-reading");
  EXPECT_EQ(d.severity, Severity::error);
  EXPECT_EQ(d.range.begin.line, 4u);  // 'B', the first definition Lulu would lose
  EXPECT_EQ(d.range.begin.column, 3u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(d.notes[0].range.begin.line, 3u);  // where Lulu stops: 'oops'
  EXPECT_EQ(d.notes[0].range.begin.column, 3u);
}

TEST(ParserTest, UnknownKeyFollowedByDefinitionsIsAnError) {
  const Parsed p = parse_text("pi = {\n  foo = {x};\n  n = 1;\n}");
  EXPECT_FALSE(p.model.has_value());
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all()[0].code, "lulu-stops-reading");
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.line, 3u);
}

TEST(ParserTest, StrayTokensInFirstColonyLoseTheSecond) {
  const Parsed p = parse_text(
      "pswarm = {\n  C = {p, q};\n  p = { n = 1; B = {}; < e->e >; };\n  q = { n = 1; B = {}; };\n}");
  EXPECT_FALSE(p.model.has_value());
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all()[0].code, "lulu-stops-reading");
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.line, 4u);
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.column, 3u);
}

// BUG (reported): Lulu accepts a block whose last item has no ';' before
// the closing '}' (its reader simply runs into the '}' and the end of the
// file) and builds the same model as with the ';'; xpmc stops with a syntax
// error ("expected ';' after agent 'ag', found '}'").
TEST(ParserTest, MissingSemicolonAfterLastItem) {
  const std::string agents = "pi = { n = 1; B = {ag}; ag = ({e}; < e->a >)";
  const std::vector<std::pair<std::string, std::string>> cases{
      {agents + " }", agents + "; }"},
      {"pi = { B = {}; n = 1 }", "pi = { B = {}; n = 1; }"},
      {"pi = { n = 1; A = {a} }", "pi = { n = 1; A = {a}; }"},
      {"pswarm = { C = {p}; p = { n = 1; } }", "pswarm = { C = {p}; p = { n = 1; }; }"},
  };
  for (const auto& [lenient, canonical] : cases) {
    const Parsed clean = parse_text(canonical);
    ASSERT_TRUE(clean.model) << canonical;
    const Parsed p = parse_text(lenient);
    ASSERT_TRUE(p.model.has_value()) << lenient << "\n" << dump(p.diagnostics);
    EXPECT_FALSE(p.diagnostics.has_errors()) << lenient << "\n" << dump(p.diagnostics);
    EXPECT_TRUE(*p.model == *clean.model) << lenient;
  }
}

// BUG (reported): stray tokens (or an unknown key) as the last item of a
// swarm's colony, with no ';' before the colony's '}': Lulu's colony then
// ends at the ';' after '}', which is where it ends anyway, and Lulu goes on
// reading the next colony normally (checked with the reference sim.py).
// xpmc reports lulu-stops-reading ("defines nothing after it") on 'q'.
TEST(ParserTest, StrayTokensBeforeColonyBraceDoNotLoseTheNextColony) {
  const std::string body = "A = {a}; e = e; f = f; n = 1; env = {a}; B = {ag}; ag = ({e}; < e->a >);";
  const std::string canonical = "pswarm = { C = {p, q}; p = { " + body + " }; q = { " + body + " }; }";
  for (const std::string last : {"junk", "foo = x"}) {
    const std::string lenient = "pswarm = { C = {p, q}; p = { " + body + " " + last + " }; q = { " + body + " }; }";
    const Parsed clean = parse_text(canonical);
    ASSERT_TRUE(clean.model);
    const Parsed p = parse_text(lenient);
    ASSERT_TRUE(p.model.has_value()) << lenient << "\n" << dump(p.diagnostics);
    EXPECT_FALSE(p.diagnostics.has_errors()) << dump(p.diagnostics);
    EXPECT_EQ(p.diagnostics.warning_count(), 1u) << dump(p.diagnostics);
    EXPECT_TRUE(*p.model == *clean.model) << lenient;
  }
}

// ------------------------------------------------------------ syntax errors

TEST(ParserTest, SyntaxErrorsStopWithOneError) {
  expect_syntax_error("", "syntax", 1, 1);
  expect_syntax_error("pi { }", "syntax", 1, 4);
  expect_syntax_error("pi = { n = x; }", "syntax", 1, 12);
  expect_syntax_error("pi = { A = {a, 3}; }", "syntax", 1, 16);
  expect_syntax_error("pi = { e = {e}; }", "syntax", 1, 12);
  expect_syntax_error("pi = { n = 1 B = {}; }", "syntax", 1, 13);  // missing ';', reported just after the 1
  expect_syntax_error("pi = { ag = ({e} < e->e >); }", "syntax", 1, 17);
  expect_syntax_error("pi = { ag = ({e}; < e->e ); }", "syntax", 1, 26);
  expect_syntax_error("pi = { ag = ({e}; < e e >); }", "syntax", 1, 23);
  expect_syntax_error("pi = { ag = ({e}; < e-> >); }", "syntax", 1, 25);
  expect_syntax_error("pi = { ag = ({e}; < a->b / c->d / e->f >); }", "syntax", 1, 33);
  expect_syntax_error("pswarm = { C = {p, q}; p = { n = 1; } q = { n = 1; }; }", "syntax", 1, 38);
  expect_syntax_error("pi = { } x = { };", "syntax", 1, 10);  // a second model
}

// Lulu reads these as if the punctuation were there: each is a leniency
// warning, and the model equals the one written out in full.
TEST(ParserTest, MissingClosersAreLeniencies) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases{
      {"pi = {\n  A = {a};\n", "pi = {\n  A = {a};\n}", "lenient-missing-brace"},
      {"pi = { A = {a; }", "pi = { A = {a}; }", "lenient-missing-brace"},
      {"pi = { B = {g}; g = ({e}; < e->e >; }", "pi = { B = {g}; g = ({e}; < e->e >); }", "lenient-missing-paren"},
      {"pi = { } x", "pi = { }", "lenient-trailing-tokens"},
      {"pi = { };;", "pi = { };", "lenient-trailing-tokens"},
      {"pswarm = { C = {p}; ", "pswarm = { C = {p}; }", "lenient-missing-brace"},
  };
  for (const auto& [lenient, full, code] : cases) {
    const Parsed clean = parse_text(full);
    ASSERT_TRUE(clean.model) << full << dump(clean.diagnostics);
    EXPECT_EQ(clean.diagnostics.all().size(), 0u) << full << dump(clean.diagnostics);
    const Parsed p = parse_text(lenient);
    ASSERT_TRUE(p.model) << lenient << dump(p.diagnostics);
    EXPECT_EQ(codes(p.diagnostics), std::vector<std::string>{code}) << lenient << dump(p.diagnostics);
    EXPECT_TRUE(*p.model == *clean.model) << lenient;
  }
}

TEST(ParserTest, OtherFatalErrors) {
  expect_syntax_error("pi = {\n  ag = ({e}; < >);\n}", "empty-program", 2, 14);
  expect_syntax_error("pi = { n = 1000001; }", "capacity-range", 1, 12);
  expect_syntax_error("pi = { n = 99999999999999999999999; }", "capacity-range", 1, 12);
  expect_syntax_error("pi = { A = ({e}; < e->e >); }", "reserved-agent-name", 1, 8);
  expect_syntax_error("pi = { B = ({e}; < e->e >); }", "reserved-agent-name", 1, 8);
  expect_syntax_error("pi = { $ }", "lex-character", 1, 8);
  expect_syntax_error("pi = { n = 2x; }", "lex-digit-name", 1, 12);
}

}  // namespace
