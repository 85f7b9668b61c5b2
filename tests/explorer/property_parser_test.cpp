// The property language (docs/properties.md): one test per construct, the
// precedence table, words that are keywords only in their place, canonical
// printing and its round trip (also on random formulas), every diagnostic
// with its location and the recovery after it, and robustness on garbage.
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "xpmc/explorer/property.hpp"

namespace {

using xpmc::explorer::Expr;
using xpmc::explorer::Op;
using xpmc::explorer::Property;
using xpmc::explorer::PropertyKind;
using xpmc::model::Diagnostics;
using xpmc::model::Severity;
using xpmc::model::SourceFile;

struct Parsed {
  std::unique_ptr<SourceFile> file;
  Diagnostics diagnostics;
  std::vector<Property> properties;
};

Parsed parse(const std::string& text) {
  Parsed p;
  p.file = std::make_unique<SourceFile>("test.props", text);
  p.properties = xpmc::explorer::parse_properties(*p.file, p.diagnostics);
  return p;
}

std::string dump(const Parsed& p) {
  std::string out = "\n";
  for (const auto& d : p.diagnostics.all()) {
    out += std::to_string(d.range.begin.line) + ":" + std::to_string(d.range.begin.column) + ": " + d.message +
           " [" + d.code + "]\n";
  }
  return out;
}

// The single property of `text`, which must parse without any diagnostic.
Property only(const std::string& text) {
  const Parsed p = parse(text);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << text << dump(p);
  EXPECT_EQ(p.properties.size(), 1u) << text << dump(p);
  return p.properties.empty() ? Property{} : p.properties[0];
}

Expr strip(Expr e) {
  e.range = {};
  for (auto& a : e.args) a = strip(std::move(a));
  return e;
}

// The formula of the single bare (ctl) property `text`, ranges cleared.
Expr formula(const std::string& text) {
  const Property p = only(text);
  EXPECT_EQ(p.kind, PropertyKind::ctl) << text;
  return strip(p.formula);
}

// ------------------------------------------------------------ AST builders

Expr I(std::int64_t v) {
  Expr e;
  e.op = Op::integer;
  e.value = v;
  return e;
}
Expr T(bool v) {
  Expr e;
  e.op = Op::truth;
  e.value = v ? 1 : 0;
  return e;
}
Expr N(const std::string& text) {
  Expr e;
  e.op = Op::name;
  e.text = text;
  return e;
}
Expr C(const std::string& where, const std::string& pattern) {
  Expr e;
  e.op = Op::count;
  e.text = where;
  e.pattern = pattern;
  return e;
}
Expr B(Op op, Expr l, Expr r, std::optional<std::uint64_t> bound = std::nullopt) {
  Expr e;
  e.op = op;
  e.bound = bound;
  e.args.push_back(std::move(l));
  e.args.push_back(std::move(r));
  return e;
}
Expr U(Op op, Expr a, std::optional<std::uint64_t> bound = std::nullopt) {
  Expr e;
  e.op = op;
  e.bound = bound;
  e.args.push_back(std::move(a));
  return e;
}

void expect_formula(const std::string& text, const Expr& expected) {
  const Expr got = formula(text);
  EXPECT_TRUE(got == expected) << text << "\n  got:      " << xpmc::explorer::print(got)
                               << "\n  expected: " << xpmc::explorer::print(expected);
}

// `text` gives exactly one diagnostic, an error of `code` at line:column,
// and no property.
void expect_error(const std::string& text, const std::string& code, std::uint32_t line, std::uint32_t column) {
  const Parsed p = parse(text);
  EXPECT_TRUE(p.properties.empty()) << text;
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << text << dump(p);
  const auto& d = p.diagnostics.all()[0];
  EXPECT_EQ(d.severity, Severity::error) << text;
  EXPECT_EQ(d.code, code) << text << dump(p);
  EXPECT_EQ(d.range.begin.line, line) << text << dump(p);
  EXPECT_EQ(d.range.begin.column, column) << text << dump(p);
}

// Printing `p` and parsing the text again gives `p` back (ranges and the
// source text aside); returns the printed text.
std::string expect_round_trip(const Property& p) {
  const std::string text = xpmc::explorer::print(p);
  const Parsed again = parse(text);
  EXPECT_EQ(again.diagnostics.all().size(), 0u) << text << dump(again);
  if (again.properties.size() != 1u) {
    ADD_FAILURE() << "no single property in " << text << dump(again);
    return text;
  }
  const Property& q = again.properties[0];
  EXPECT_EQ(q.kind, p.kind) << text;
  EXPECT_EQ(q.name, p.name) << text;
  EXPECT_EQ(q.limit, p.limit) << text;
  EXPECT_TRUE(strip(q.formula) == strip(p.formula)) << text << "\n  reprinted: " << xpmc::explorer::print(q.formula);
  EXPECT_TRUE(strip(q.target) == strip(p.target)) << text << "\n  reprinted: " << xpmc::explorer::print(q.target);
  EXPECT_EQ(xpmc::explorer::print(q), text);
  return text;
}

Property ctl(Expr f) {
  Property p;
  p.kind = PropertyKind::ctl;
  p.formula = std::move(f);
  return p;
}

// ---------------------------------------------------------------- statements

TEST(PropertyParserTest, EmptyFileAndCommentsOnly) {
  for (const std::string text : {"", "   \n\t\n", "# nothing here\n  # nor here", "#"}) {
    const Parsed p = parse(text);
    EXPECT_TRUE(p.properties.empty()) << text;
    EXPECT_EQ(p.diagnostics.all().size(), 0u) << text << dump(p);
  }
}

TEST(PropertyParserTest, EveryStatement) {
  const Parsed p = parse(
      "deadlock_free;\n"
      "no_error;\n"
      "counts_fit(255);\n"
      "reachable AG_led[c_R] > 0;\n"
      "invariant !error;\n"
      "latency in_global_env[S_all] ~> AG_motion[m_0];\n"
      "latency a ~> b <= 12;\n"
      "ctl AG EF halted;\n"
      "AX true\n");
  ASSERT_EQ(p.diagnostics.all().size(), 0u) << dump(p);
  ASSERT_EQ(p.properties.size(), 9u);
  const auto& ps = p.properties;
  EXPECT_EQ(ps[0].kind, PropertyKind::deadlock_free);
  EXPECT_EQ(ps[0].text, "deadlock_free");
  EXPECT_FALSE(ps[0].limit);
  EXPECT_EQ(ps[1].kind, PropertyKind::no_error);
  EXPECT_EQ(ps[2].kind, PropertyKind::counts_fit);
  EXPECT_EQ(ps[2].limit, 255u);
  EXPECT_EQ(ps[3].kind, PropertyKind::reachable);
  EXPECT_TRUE(strip(ps[3].formula) == B(Op::gt, C("AG_led", "c_R"), I(0)));
  EXPECT_EQ(ps[4].kind, PropertyKind::invariant);
  EXPECT_TRUE(strip(ps[4].formula) == U(Op::not_, N("error")));
  EXPECT_EQ(ps[5].kind, PropertyKind::latency);
  EXPECT_TRUE(strip(ps[5].formula) == C("in_global_env", "S_all"));
  EXPECT_TRUE(strip(ps[5].target) == C("AG_motion", "m_0"));
  EXPECT_FALSE(ps[5].limit);
  EXPECT_EQ(ps[6].kind, PropertyKind::latency);
  EXPECT_TRUE(strip(ps[6].formula) == N("a"));
  EXPECT_TRUE(strip(ps[6].target) == N("b"));
  EXPECT_EQ(ps[6].limit, 12u);
  EXPECT_EQ(ps[7].kind, PropertyKind::ctl);
  EXPECT_TRUE(strip(ps[7].formula) == U(Op::AG, U(Op::EF, N("halted"))));
  EXPECT_EQ(ps[8].kind, PropertyKind::ctl);  // a bare formula, without the last ';'
  EXPECT_TRUE(strip(ps[8].formula) == U(Op::AX, T(true)));
  for (const auto& prop : ps) EXPECT_TRUE(prop.name.empty());
}

TEST(PropertyParserTest, NamesTextAndRange) {
  const Parsed p = parse(
      "# header\n"
      "red_seen :  reachable   AG_led[c_R]\n"
      "      > 0   ;\n"
      "invariant: invariant x;\n"
      "AG: AG[x] > 0;\n"
      "c : counts_fit ( 7 )");
  ASSERT_EQ(p.diagnostics.all().size(), 0u) << dump(p);
  ASSERT_EQ(p.properties.size(), 4u);
  const Property& a = p.properties[0];
  EXPECT_EQ(a.name, "red_seen");
  EXPECT_EQ(a.kind, PropertyKind::reachable);
  EXPECT_EQ(a.text, "reachable   AG_led[c_R]\n      > 0");  // as written, without name and ';'
  EXPECT_EQ(a.range.begin.line, 2u);
  EXPECT_EQ(a.range.begin.column, 13u);
  EXPECT_EQ(a.range.length, a.text.size());
  EXPECT_EQ(a.formula.range.begin.line, 2u);
  EXPECT_EQ(a.formula.range.begin.column, 25u);
  EXPECT_EQ(a.formula.args[1].range.begin.line, 3u);
  EXPECT_EQ(a.formula.args[1].range.begin.column, 9u);
  // a statement keyword followed by ':' is a property name
  EXPECT_EQ(p.properties[1].name, "invariant");
  EXPECT_EQ(p.properties[1].kind, PropertyKind::invariant);
  EXPECT_EQ(p.properties[2].name, "AG");
  EXPECT_TRUE(strip(p.properties[2].formula) == B(Op::gt, C("AG", "x"), I(0)));
  EXPECT_EQ(p.properties[3].name, "c");
  EXPECT_EQ(p.properties[3].text, "counts_fit ( 7 )");
  EXPECT_EQ(p.properties[3].limit, 7u);
}

TEST(PropertyParserTest, StatementKeywordsAsNamesInFormulas) {
  // at the start of a property, `keyword[` and `keyword.` start a count or name
  expect_formula("reachable[x] > 0", B(Op::gt, C("reachable", "x"), I(0)));
  expect_formula("counts_fit.env[x]", C("counts_fit.env", "x"));
  expect_formula("deadlock_free[a]", C("deadlock_free", "a"));
  // after `ctl`, and anywhere inside a formula, they are plain names
  EXPECT_TRUE(strip(only("ctl reachable == 3").formula) == B(Op::eq, N("reachable"), I(3)));
  EXPECT_TRUE(strip(only("ctl ctl").formula) == N("ctl"));
  expect_formula("a && latency", B(Op::and_, N("a"), N("latency")));
  expect_formula("invariant.x", N("invariant.x"));
}

// ---------------------------------------------------------------- atoms

TEST(PropertyParserTest, Atoms) {
  expect_formula("0", I(0));
  expect_formula("007", I(7));
  expect_formula("9223372036854775807", I(std::numeric_limits<std::int64_t>::max()));
  expect_formula("true", T(true));
  expect_formula("false", T(false));
  expect_formula("halted", N("halted"));
  expect_formula("status == halted", B(Op::eq, N("status"), N("halted")));
  expect_formula("robot[3].led == red", B(Op::eq, N("robot[3].led"), N("red")));
  expect_formula("robot [ 3 ] . led", N("robot[3].led"));  // written without spaces
  expect_formula("a.b.c", N("a.b.c"));
  expect_formula("r[0].x[1]", N("r[0].x[1]"));
  expect_formula("a.b.c[2]", N("a.b.c[2]"));
}

TEST(PropertyParserTest, Counts) {
  expect_formula("AG_led[c_R]", C("AG_led", "c_R"));
  // the robot's inputs of the last tick, also written as calls; per robot in a swarm
  expect_formula("recv(R)", C("recv", "R"));
  expect_formula("sent ( c_* )", C("sent", "c_*"));
  expect_formula("robot[2].recv(R)", C("robot[2].recv", "R"));
  expect_formula("robot[3].command[c_R]", C("robot[3].command", "c_R"));
  expect_formula("env[l_p]", C("env", "l_p"));
  expect_formula("pi2.env[x]", C("pi2.env", "x"));
  expect_formula("global_env[s_*]", C("global_env", "s_*"));
  expect_formula("in_global_env[m]", C("in_global_env", "m"));
  expect_formula("out_global_env[END]", C("out_global_env", "END"));
  expect_formula("ag[*]", C("ag", "*"));
  expect_formula("ag[*_x*]", C("ag", "*_x*"));
  expect_formula("ag[0]", C("ag", "0"));
  expect_formula("ag[1a]", C("ag", "1a"));
  expect_formula("pi2 . env [ x ]", C("pi2.env", "x"));
  expect_formula("robot[3]", C("robot", "3"));  // `[3]` not followed by '.' is a count
  expect_formula("p.q[3]", C("p.q", "3"));
}

// ---------------------------------------------------------------- operators

TEST(PropertyParserTest, BinaryOperatorsAndTheirSpellings) {
  const Expr a = N("a");
  const Expr b = N("b");
  const std::vector<std::pair<std::string, Op>> cases{
      {"a -> b", Op::implies}, {"a <-> b", Op::iff}, {"a || b", Op::or_}, {"a | b", Op::or_},
      {"a or b", Op::or_},     {"a && b", Op::and_}, {"a & b", Op::and_}, {"a and b", Op::and_},
      {"a == b", Op::eq},      {"a != b", Op::ne},   {"a < b", Op::lt},   {"a <= b", Op::le},
      {"a > b", Op::gt},       {"a >= b", Op::ge},   {"a + b", Op::add},  {"a - b", Op::sub},
  };
  for (const auto& [text, op] : cases) expect_formula(text, B(op, a, b));
  // no spaces needed
  expect_formula("a->b", B(Op::implies, a, b));
  expect_formula("a<->b", B(Op::iff, a, b));
  expect_formula("a<=b", B(Op::le, a, b));
  expect_formula("x-1", B(Op::sub, N("x"), I(1)));
}

TEST(PropertyParserTest, PrefixOperatorsAndBounds) {
  const Expr p = N("p");
  expect_formula("!p", U(Op::not_, p));
  expect_formula("not p", U(Op::not_, p));
  expect_formula("EX p", U(Op::EX, p));
  expect_formula("AX p", U(Op::AX, p));
  expect_formula("EF p", U(Op::EF, p));
  expect_formula("AF p", U(Op::AF, p));
  expect_formula("EG p", U(Op::EG, p));
  expect_formula("AG p", U(Op::AG, p));
  expect_formula("EF[<=5] p", U(Op::EF, p, 5));
  expect_formula("AF[<=0] p", U(Op::AF, p, 0));
  expect_formula("EG [ <= 7 ] p", U(Op::EG, p, 7));
  expect_formula("AG[<=9223372036854775807] p", U(Op::AG, p, 9223372036854775807u));
  expect_formula("AG(p)", U(Op::AG, p));
  expect_formula("!!p", U(Op::not_, U(Op::not_, p)));
  expect_formula("AG EF[<=3] AX p", U(Op::AG, U(Op::EF, U(Op::AX, p), 3)));
}

TEST(PropertyParserTest, Until) {
  const Expr p = N("p");
  const Expr q = N("q");
  expect_formula("E [ p U q ]", B(Op::EU, p, q));
  expect_formula("A [ p U q ]", B(Op::AU, p, q));
  expect_formula("E[p U[<=3] q]", B(Op::EU, p, q, 3));
  expect_formula("A [ p U [<= 10] q ]", B(Op::AU, p, q, 10));
  expect_formula("E [ a && b U c -> d ]", B(Op::EU, B(Op::and_, N("a"), N("b")), B(Op::implies, N("c"), N("d"))));
  expect_formula("A [ U U U ]", B(Op::AU, N("U"), N("U")));  // `U` is a name except between the sides
  expect_formula("E [ U[x] U E[y] ]", B(Op::EU, C("U", "x"), C("E", "y")));
  expect_formula("!E [ p U q ]", U(Op::not_, B(Op::EU, p, q)));
}

TEST(PropertyParserTest, RangesOfNodes) {
  const Property prop = only("x:\n  AG (AG_1[x] > 0 ->\n      AF[<=5] (env[y] >= 2))");
  const Expr& ag = prop.formula;
  ASSERT_EQ(ag.op, Op::AG);
  EXPECT_EQ(ag.range.begin.line, 2u);
  EXPECT_EQ(ag.range.begin.column, 3u);
  EXPECT_EQ(ag.range.length, prop.text.size());
  const Expr& implies = ag.args.at(0);
  ASSERT_EQ(implies.op, Op::implies);
  EXPECT_EQ(implies.range.begin.column, 6u);  // the parentheses belong to it
  EXPECT_EQ(implies.range.begin.line, 2u);
  const Expr& gt = implies.args.at(0);
  EXPECT_EQ(gt.range.begin.column, 7u);
  EXPECT_EQ(gt.range.length, std::string("AG_1[x] > 0").size());
  const Expr& count = gt.args.at(0);
  EXPECT_EQ(count.range.length, std::string("AG_1[x]").size());
  const Expr& af = implies.args.at(1);
  ASSERT_EQ(af.op, Op::AF);
  EXPECT_EQ(af.range.begin.line, 3u);
  EXPECT_EQ(af.range.begin.column, 7u);
  EXPECT_EQ(af.range.length, std::string("AF[<=5] (env[y] >= 2)").size());
  const Expr& two = af.args.at(0).args.at(1);
  EXPECT_EQ(two.op, Op::integer);
  EXPECT_EQ(two.range.begin.line, 3u);
  EXPECT_EQ(two.range.begin.column, 26u);
  EXPECT_EQ(two.range.length, 1u);
  EXPECT_EQ(two.range.begin.offset, prop.text.size() + prop.range.begin.offset - 3);

  const Property until = only("E [ p U[<=3] q ]");
  EXPECT_EQ(until.formula.range.length, until.text.size());
  EXPECT_EQ(until.formula.args.at(1).range.begin.column, 14u);
}

// ---------------------------------------------------------------- precedence

TEST(PropertyParserTest, PrecedenceAndAssociativity) {
  const Expr a = N("a");
  const Expr b = N("b");
  const Expr c = N("c");
  expect_formula("a -> b -> c", B(Op::implies, a, B(Op::implies, b, c)));
  expect_formula("a <-> b <-> c", B(Op::iff, B(Op::iff, a, b), c));
  expect_formula("a <-> b -> c", B(Op::implies, B(Op::iff, a, b), c));
  expect_formula("a -> b <-> c", B(Op::implies, a, B(Op::iff, b, c)));
  expect_formula("a || b && c", B(Op::or_, a, B(Op::and_, b, c)));
  expect_formula("a && b || c", B(Op::or_, B(Op::and_, a, b), c));
  expect_formula("a || b || c", B(Op::or_, B(Op::or_, a, b), c));
  expect_formula("a and b and c", B(Op::and_, B(Op::and_, a, b), c));
  expect_formula("a || b <-> c", B(Op::iff, B(Op::or_, a, b), c));
  expect_formula("!a && b", B(Op::and_, U(Op::not_, a), b));
  expect_formula("not a or b", B(Op::or_, U(Op::not_, a), b));
  expect_formula("AG a -> b", B(Op::implies, U(Op::AG, a), b));
  expect_formula("AG (a -> b)", U(Op::AG, B(Op::implies, a, b)));
  expect_formula("EF a && AF b", B(Op::and_, U(Op::EF, a), U(Op::AF, b)));
  expect_formula("!a == b", U(Op::not_, B(Op::eq, a, b)));  // comparisons bind tighter than '!'
  expect_formula("a - b - c", B(Op::sub, B(Op::sub, a, b), c));
  expect_formula("a - b + c", B(Op::add, B(Op::sub, a, b), c));
  expect_formula("a - (b + c)", B(Op::sub, a, B(Op::add, b, c)));
  expect_formula("x[a] + 1 < 3", B(Op::lt, B(Op::add, C("x", "a"), I(1)), I(3)));
  expect_formula("a < b && b < c", B(Op::and_, B(Op::lt, a, b), B(Op::lt, b, c)));
  expect_formula("(a < b) < c", B(Op::lt, B(Op::lt, a, b), c));
  expect_formula("a + 1 == b - 2 -> AG !c", B(Op::implies, B(Op::eq, B(Op::add, a, I(1)), B(Op::sub, b, I(2))),
                                             U(Op::AG, U(Op::not_, c))));
  expect_formula("((a))", a);
}

// ------------------------------------------------------ keywords as names

TEST(PropertyParserTest, AgentsNamedLikeKeywords) {
  expect_formula("AG[x] > 0", B(Op::gt, C("AG", "x"), I(0)));
  expect_formula("AG [ x ] > 0", B(Op::gt, C("AG", "x"), I(0)));
  expect_formula("E[x]", C("E", "x"));
  expect_formula("A[*]", C("A", "*"));
  expect_formula("EX[x]", C("EX", "x"));
  expect_formula("not[x] == 1", B(Op::eq, C("not", "x"), I(1)));
  expect_formula("true[x]", C("true", "x"));
  expect_formula("AG.env[x]", C("AG.env", "x"));
  expect_formula("E.env[x] + E[y]", B(Op::add, C("E.env", "x"), C("E", "y")));
  expect_formula("AG[3].led", N("AG[3].led"));
  expect_formula("E[3].led", N("E[3].led"));
  expect_formula("AG AG[x]", U(Op::AG, C("AG", "x")));
  expect_formula("AG[<=2] AG[x]", U(Op::AG, C("AG", "x"), 2));
  expect_formula("EX EX[x]", U(Op::EX, C("EX", "x")));
  expect_formula("E [ E[x] U A[y] ]", B(Op::EU, C("E", "x"), C("A", "y")));
  // `E`, `A`, `U`, `and`, `or` not in their place are names
  expect_formula("E == A", B(Op::eq, N("E"), N("A")));
  expect_formula("U", N("U"));
  expect_formula("a && and", B(Op::and_, N("a"), N("and")));
  expect_formula("or || a", B(Op::or_, N("or"), N("a")));
}

// ---------------------------------------------------------------- printing

TEST(PropertyParserTest, ToStringFromTheTables) {
  EXPECT_EQ(xpmc::explorer::to_string(Op::EX), "EX");
  EXPECT_EQ(xpmc::explorer::to_string(Op::and_), "and");
  EXPECT_EQ(xpmc::explorer::to_string(Op::not_), "not");
  EXPECT_EQ(xpmc::explorer::to_string(Op::count), "count");
  EXPECT_EQ(xpmc::explorer::to_string(Op::implies), "implies");
  EXPECT_EQ(xpmc::explorer::to_string(Op::AU), "AU");
  EXPECT_EQ(xpmc::explorer::to_string(PropertyKind::deadlock_free), "deadlock_free");
  EXPECT_EQ(xpmc::explorer::to_string(PropertyKind::counts_fit), "counts_fit");
  EXPECT_EQ(xpmc::explorer::to_string(PropertyKind::latency), "latency");
  EXPECT_EQ(xpmc::explorer::to_string(PropertyKind::ctl), "ctl");
}

TEST(PropertyParserTest, CanonicalPrinting) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"AG(AG_1[x]>0->AF[<=5](env[y]>=2))", "AG (AG_1[x] > 0 -> AF[<=5] (env[y] >= 2))"},
      {"E[p U[<=3] q]", "E [ p U[<=3] q ]"},
      {"A [ p U q ]", "A [ p U q ]"},
      {"a and b or not c", "a && b || !c"},
      {"a & (b | c)", "a && (b || c)"},
      {"(a -> b) -> c", "(a -> b) -> c"},
      {"a -> (b -> c)", "a -> b -> c"},
      {"(a <-> b) <-> c", "a <-> b <-> c"},
      {"a <-> (b <-> c)", "a <-> (b <-> c)"},
      {"a - (b - c)", "a - (b - c)"},
      {"(a - b) - c", "a - b - c"},
      {"(a < b) == c", "(a < b) == c"},
      {"!(a)", "!a"},
      {"!(a && b)", "!(a && b)"},
      {"!a == b", "!(a == b)"},
      {"(!a) == b", "(!a) == b"},
      {"AG !EF[<=2] p", "AG !EF[<=2] p"},
      {"(AG p) + 1", "(AG p) + 1"},
      {"robot [ 3 ] . led == red", "robot[3].led == red"},
      {"pi2 . env [ x ]", "pi2.env[x]"},
      {"007", "7"},
      {"AG E[p U q]", "AG E [ p U q ]"},
      {"(E [ p U q ]) < 1", "(E [ p U q ]) < 1"},
  };
  for (const auto& [text, canonical] : cases) {
    const Property p = only(text);
    EXPECT_EQ(xpmc::explorer::print(p.formula), canonical) << text;
    EXPECT_EQ(xpmc::explorer::print(p), canonical) << text;
    expect_round_trip(p);
  }
}

TEST(PropertyParserTest, PrintingProperties) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"deadlock_free", "deadlock_free"},
      {"n : no_error", "n: no_error"},
      {"counts_fit ( 255 )", "counts_fit(255)"},
      {"reachable a>0", "reachable a > 0"},
      {"invariant !error", "invariant !error"},
      {"ok: latency a ~> b", "ok: latency a ~> b"},
      {"latency a ~> b <= 4", "latency a ~> b <= 4"},
      {"latency a <= 2 ~> b < 3 <= 4", "latency a <= 2 ~> b < 3 <= 4"},
      // in a latency's response, a comparison `<=` needs parentheses
      {"latency a ~> (b <= 3)", "latency a ~> (b <= 3)"},
      {"latency a ~> (b <= 3) <= 4", "latency a ~> (b <= 3) <= 4"},
      {"latency a ~> c && (b <= 3)", "latency a ~> c && (b <= 3)"},
      {"latency a ~> E [ p U b <= 3 ]", "latency a ~> E [ p U b <= 3 ]"},
      {"ctl AG p", "AG p"},
      // a bare formula that starts with a statement word keeps `ctl`
      {"ctl reachable", "ctl reachable"},
      {"ctl ctl && x", "ctl ctl && x"},
      {"reachable[x] > 0", "ctl reachable[x] > 0"},
  };
  for (const auto& [text, canonical] : cases) {
    const Property p = only(text);
    EXPECT_EQ(xpmc::explorer::print(p), canonical) << text;
    expect_round_trip(p);
  }
  // the latency target `b` with limit 3, and the target `b <= 3` without
  EXPECT_EQ(only("latency a ~> b <= 3").limit, 3u);
  EXPECT_TRUE(strip(only("latency a ~> b <= 3").target) == N("b"));
  EXPECT_FALSE(only("latency a ~> (b <= 3)").limit);
  EXPECT_TRUE(strip(only("latency a ~> (b <= 3)").target) == B(Op::le, N("b"), I(3)));
}

TEST(PropertyParserTest, RoundTripOfEveryTestedFormula) {
  for (const std::string text : {
           "a -> b -> c", "a || b && c", "!a && b", "AG a -> b", "a - b - c", "x[a] + 1 < 3", "AG[x] > 0",
           "E[x]", "EX[x]", "robot[3].led == red", "E [ U[x] U E[y] ]", "A [ U U U ]", "a && and", "or || a",
           "E == A", "not[x] == 1", "AG.env[x]", "AG[3].led", "r[0].x[1]", "a.b.c[2]", "p.q[3]", "true && false",
           "AG (AG_1[x] > 0 -> AF[<=5] (env[y] >= 2))", "ag[*_x*] + global_env[s_*] >= 2",
           "A [ p U[<=0] E [ q U r ] ]", "!E [ p U q ]", "EG[<=7] !(a <-> b)",
       }) {
    expect_round_trip(only(text));
  }
}

// Random formulas over every operator, names that are keywords elsewhere,
// agents named like operators, and extreme integers and bounds.
class RandomFormula {
 public:
  explicit RandomFormula(std::uint32_t seed) : rng_(seed) {}

  Expr formula(int depth) {
    if (depth == 0 || pick(4) == 0) return leaf();
    static const std::vector<Op> binary{Op::add, Op::sub, Op::eq,  Op::ne,      Op::lt, Op::le,
                                        Op::gt,  Op::ge,  Op::and_, Op::or_, Op::implies, Op::iff};
    static const std::vector<Op> prefix{Op::not_, Op::EX, Op::AX, Op::EF, Op::AF, Op::EG, Op::AG};
    switch (pick(3)) {
      case 0: return B(binary[pick(binary.size())], formula(depth - 1), formula(depth - 1));
      case 1: {
        const Op op = prefix[pick(prefix.size())];
        const bool bounded = op != Op::not_ && op != Op::EX && op != Op::AX;
        return U(op, formula(depth - 1), bounded ? bound() : std::nullopt);
      }
      default: return B(pick(2) == 0 ? Op::EU : Op::AU, formula(depth - 1), formula(depth - 1), bound());
    }
  }

  Property property() {
    static const std::vector<PropertyKind> kinds{PropertyKind::deadlock_free, PropertyKind::no_error,
                                                 PropertyKind::counts_fit,    PropertyKind::reachable,
                                                 PropertyKind::invariant,     PropertyKind::ctl,
                                                 PropertyKind::latency};
    static const std::vector<std::string> names{"", "", "p1", "AG", "invariant", "E"};
    Property p;
    p.kind = kinds[pick(kinds.size())];
    p.name = names[pick(names.size())];
    switch (p.kind) {
      case PropertyKind::counts_fit: p.limit = integer(); break;
      case PropertyKind::latency:
        p.formula = formula(4);
        p.target = formula(4);
        if (pick(2) == 0) p.limit = integer();
        break;
      case PropertyKind::reachable:
      case PropertyKind::invariant:
      case PropertyKind::ctl: p.formula = formula(5); break;
      default: break;
    }
    return p;
  }

 private:
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  std::uint64_t integer() {
    switch (pick(3)) {
      case 0: return pick(10);
      case 1: return pick(1000000);
      default:
        return std::uniform_int_distribution<std::uint64_t>(0, std::numeric_limits<std::int64_t>::max())(rng_);
    }
  }
  std::optional<std::uint64_t> bound() {
    if (pick(2) == 0) return std::nullopt;
    return integer();
  }
  Expr leaf() {
    // Names a prefix operator or `true`/`false` spells cannot stand alone
    // (they are the operator there), so they appear only in longer paths.
    static const std::vector<std::string> names{
        "halted", "error", "status", "led",   "robot[3].led", "pi2.x",     "a.b.c",         "r[0].x[1]",
        "U",      "and",   "or",     "E",     "A",            "ctl",       "reachable",     "deadlock_free",
        "latency", "x_1",  "AG.y",   "E.x",   "not.x",        "AG[2].led", "counts_fit.x", "invariant"};
    static const std::vector<std::string> wheres{
        "AG_led", "env", "pi2.env", "global_env", "in_global_env", "out_global_env", "AG",
        "E",      "A",   "EX",      "not",        "true",          "U",              "and",
        "reachable", "AG.env", "E.x", "ctl"};
    static const std::vector<std::string> patterns{"c_R", "c_*", "*", "0", "END", "x1", "007", "AG", "1a"};
    switch (pick(4)) {
      case 0: return I(static_cast<std::int64_t>(integer()));
      case 1: return T(pick(2) == 0);
      case 2: return N(names[pick(names.size())]);
      default: return C(wheres[pick(wheres.size())], patterns[pick(patterns.size())]);
    }
  }

  std::mt19937 rng_;
};

TEST(PropertyParserTest, RandomFormulasRoundTrip) {
  RandomFormula random(20240611);
  for (int i = 0; i < 2000; ++i) {
    const Expr e = random.formula(6);
    const std::string text = xpmc::explorer::print(ctl(e));
    SCOPED_TRACE(text);
    const Parsed p = parse(text);
    ASSERT_EQ(p.diagnostics.all().size(), 0u) << dump(p);
    ASSERT_EQ(p.properties.size(), 1u);
    ASSERT_EQ(p.properties[0].kind, PropertyKind::ctl);
    EXPECT_TRUE(strip(p.properties[0].formula) == e) << xpmc::explorer::print(p.properties[0].formula);
    EXPECT_EQ(xpmc::explorer::print(p.properties[0]), text);
  }
}

TEST(PropertyParserTest, RandomPropertiesRoundTripAsOneFile) {
  RandomFormula random(7);
  std::vector<Property> written;
  std::string file;
  for (int i = 0; i < 500; ++i) {
    written.push_back(random.property());
    file += xpmc::explorer::print(written.back()) + (i % 2 == 0 ? ";\n" : " ; # comment\n");
  }
  const Parsed p = parse(file);
  ASSERT_EQ(p.diagnostics.all().size(), 0u) << dump(p);
  ASSERT_EQ(p.properties.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    const Property& got = p.properties[i];
    const std::string text = xpmc::explorer::print(written[i]);
    EXPECT_EQ(got.kind, written[i].kind) << text;
    EXPECT_EQ(got.name, written[i].name) << text;
    EXPECT_EQ(got.limit, written[i].limit) << text;
    EXPECT_TRUE(strip(got.formula) == written[i].formula) << text;
    EXPECT_TRUE(strip(got.target) == written[i].target) << text;
    EXPECT_EQ(xpmc::explorer::print(got), text);
    // the text of a property is its source without the name and the ';'
    EXPECT_EQ(got.text, written[i].name.empty() ? text : text.substr(written[i].name.size() + 2));
  }
}

// ---------------------------------------------------------------- errors

TEST(PropertyParserTest, ErrorsWithCodeAndLocation) {
  const std::vector<std::tuple<std::string, std::string, std::uint32_t, std::uint32_t>> cases{
      {"a &&", "property-syntax", 1, 5},
      {"a && ;", "property-syntax", 1, 6},
      {"reachable", "property-syntax", 1, 10},
      {"reachable ;", "property-syntax", 1, 11},
      {"invariant\n  a &&\n", "property-syntax", 3, 1},
      {"a b", "property-unknown-statement", 1, 1},
      {"reachble x > 0", "property-unknown-statement", 1, 1},
      {"count_fit(3)", "property-unknown-statement", 1, 1},
      {"x > 0 y", "property-syntax", 1, 7},
      {"(a))", "property-syntax", 1, 4},
      {"deadlock_free x", "property-syntax", 1, 15},
      {"deadlock_free && x", "property-syntax", 1, 15},
      {"counts_fit(3) x", "property-syntax", 1, 15},
      {"latency a b", "property-syntax", 1, 11},
      {"latency a", "property-syntax", 1, 10},
      {"latency a ~>", "property-syntax", 1, 13},
      {"latency", "property-syntax", 1, 8},
      {"c_* > 0", "property-syntax", 1, 1},
      {"1a", "property-syntax", 1, 1},
      {"x[]", "property-syntax", 1, 3},
      {"x[<=3]", "property-syntax", 1, 3},
      {"x[a b]", "property-syntax", 1, 5},
      {"a.b.c[x]", "property-syntax", 1, 7},
      {"robot[3].a.b[x]", "property-syntax", 1, 14},
      {"robot[3].recv(R", "property-unclosed", 1, 16},
      {"x[a].b", "property-syntax", 1, 5},
      {"a.", "property-syntax", 1, 3},
      {"a.3", "property-syntax", 1, 3},
      {"E [ p q ]", "property-syntax", 1, 7},
      {"E [ p U ]", "property-syntax", 1, 9},
      {"E [ ]", "property-syntax", 1, 5},
      {"AG", "property-syntax", 1, 3},
      {":", "property-syntax", 1, 1},
      {"a && : b", "property-syntax", 1, 6},
      {"a: b: c", "property-syntax", 1, 5},
      {"AG (a b)", "property-syntax", 1, 7},
      {"AG (a", "property-unclosed", 1, 6},
      {"AG (a;", "property-unclosed", 1, 6},
      {"x[c_R", "property-unclosed", 1, 6},
      {"AG[x", "property-unclosed", 1, 5},
      {"E [ p U q", "property-unclosed", 1, 10},
      {"E [ p", "property-unclosed", 1, 6},
      {"AF[<=3", "property-unclosed", 1, 7},
      {"AF[<=3 p", "property-syntax", 1, 8},
      {"counts_fit(3", "property-unclosed", 1, 13},
      {"EX[<=3] p", "property-bound", 1, 3},
      {"AX [<=3] p", "property-bound", 1, 4},
      {"! [<=3] p", "property-bound", 1, 3},
      {"AF[<=x] p", "property-bound", 1, 6},
      {"AF[<=] p", "property-bound", 1, 6},
      {"E [ p U[<=q] r ]", "property-bound", 1, 11},
      {"99999999999999999999 > 0", "property-integer-range", 1, 1},
      {"x > 9223372036854775808", "property-integer-range", 1, 5},
      {"EF[<=99999999999999999999] p", "property-integer-range", 1, 6},
      {"counts_fit(18446744073709551616)", "property-integer-range", 1, 12},
      {"a < b < c", "property-chained-comparison", 1, 7},
      {"a == b != c", "property-chained-comparison", 1, 8},
      {"x[a] + 1 <= 2 > 0", "property-chained-comparison", 1, 15},
      {"counts_fit", "property-missing-limit", 1, 11},
      {"counts_fit;", "property-missing-limit", 1, 11},
      {"counts_fit()", "property-missing-limit", 1, 12},
      {"counts_fit(x)", "property-missing-limit", 1, 12},
      {"counts_fit 3", "property-missing-limit", 1, 12},
      {"latency a ~> b <=", "property-missing-limit", 1, 18},
      {"latency a ~> b <= c", "property-missing-limit", 1, 19},
      {";", "property-empty", 1, 1},
      {"p:", "property-empty", 1, 3},
      {"p: ;", "property-empty", 1, 4},
      {"a = b", "property-character", 1, 3},
      {"a $ b", "property-character", 1, 3},
      {"a \xe2\x88\xa7 b", "property-character", 1, 3},
      {"a \xff", "property-character", 1, 3},
      {"latency a ~ b", "property-character", 1, 11},
      {"a &&\n  @", "property-character", 2, 3},
  };
  for (const auto& [text, code, line, column] : cases) expect_error(text, code, line, column);
}

TEST(PropertyParserTest, MessagesNameWhatWasExpectedAndFound) {
  const Parsed p = parse("AG (a &&\n     b");
  ASSERT_EQ(p.diagnostics.all().size(), 1u);
  const auto& d = p.diagnostics.all()[0];
  EXPECT_EQ(d.code, "property-unclosed");
  EXPECT_NE(d.message.find("expected an operator or ')'"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("found the end of the file"), std::string::npos) << d.message;
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(d.notes[0].range.begin.line, 1u);
  EXPECT_EQ(d.notes[0].range.begin.column, 4u);
  EXPECT_EQ(d.notes[0].message, "'(' opened here");

  const Parsed q = parse("x[c_R > 0");
  ASSERT_EQ(q.diagnostics.all().size(), 1u);
  EXPECT_NE(q.diagnostics.all()[0].message.find("']' to close the count 'x[c_R'"), std::string::npos)
      << q.diagnostics.all()[0].message;
  EXPECT_NE(q.diagnostics.all()[0].message.find("found '>'"), std::string::npos);
  ASSERT_EQ(q.diagnostics.all()[0].notes.size(), 1u);
  EXPECT_EQ(q.diagnostics.all()[0].notes[0].range.begin.column, 2u);

  const Parsed r = parse("a < b <= c");
  ASSERT_EQ(r.diagnostics.all().size(), 1u);
  ASSERT_EQ(r.diagnostics.all()[0].notes.size(), 1u);
  EXPECT_EQ(r.diagnostics.all()[0].notes[0].range.begin.column, 3u);

  const Parsed s = parse("reachble x");
  ASSERT_EQ(s.diagnostics.all().size(), 1u);
  EXPECT_NE(s.diagnostics.all()[0].message.find("unknown statement 'reachble'"), std::string::npos);
  EXPECT_NE(s.diagnostics.all()[0].message.find("reachable"), std::string::npos);
}

TEST(PropertyParserTest, RecoveryAtTheNextSemicolon) {
  const Parsed p = parse(
      "bad1: a && ;\n"
      "good: reachable x > 0;\n"
      "AG (a ; b) # the ')' belongs to the next property, which is therefore bad too\n");
  ASSERT_EQ(p.diagnostics.all().size(), 3u) << dump(p);
  EXPECT_EQ(p.diagnostics.all()[0].code, "property-syntax");
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.line, 1u);
  EXPECT_EQ(p.diagnostics.all()[1].code, "property-unclosed");
  EXPECT_EQ(p.diagnostics.all()[1].range.begin.line, 3u);
  EXPECT_EQ(p.diagnostics.all()[2].range.begin.column, 10u);
  ASSERT_EQ(p.properties.size(), 1u);
  EXPECT_EQ(p.properties[0].name, "good");

  const Parsed q = parse("a < b < c;\nreachable ok;\nEX[<=1] p;\n");
  ASSERT_EQ(q.diagnostics.all().size(), 2u) << dump(q);
  EXPECT_EQ(q.diagnostics.all()[0].code, "property-chained-comparison");
  EXPECT_EQ(q.diagnostics.all()[1].code, "property-bound");
  EXPECT_EQ(q.diagnostics.all()[1].range.begin.line, 3u);
  ASSERT_EQ(q.properties.size(), 1u);
  EXPECT_EQ(q.properties[0].kind, PropertyKind::reachable);

  // a stray ';' is an empty property, reported, and nothing else is lost
  const Parsed r = parse("a;;b;");
  ASSERT_EQ(r.diagnostics.all().size(), 1u) << dump(r);
  EXPECT_EQ(r.diagnostics.all()[0].code, "property-empty");
  EXPECT_EQ(r.diagnostics.all()[0].range.begin.column, 3u);
  EXPECT_EQ(r.properties.size(), 2u);
}

// ---------------------------------------------------------------- robustness

// Whatever parses prints to text that parses again to the same property,
// and every diagnostic is located inside the file.
void check_garbage(const std::string& text) {
  const Parsed p = parse(text);
  for (const auto& d : p.diagnostics.all()) {
    ASSERT_EQ(d.code.rfind("property-", 0), 0u) << d.code;
    ASSERT_LE(d.range.begin.offset + d.range.length, text.size()) << d.code;
    ASSERT_FALSE(d.message.empty());
  }
  for (const auto& prop : p.properties) {
    ASSERT_EQ(text.substr(prop.range.begin.offset, prop.range.length), prop.text);
    expect_round_trip(prop);
  }
}

TEST(PropertyParserTest, RandomBytesNeverCrash) {
  std::mt19937 rng(1);
  const std::string alphabet = "()[]<=>!&|-+~.:;# \n\tEAUXFG01239abcz_*\xff\xe2";
  for (int i = 0; i < 10000; ++i) {
    std::string text(std::uniform_int_distribution<std::size_t>(0, 80)(rng), ' ');
    const bool raw = i % 4 == 0;
    for (char& c : text) {
      c = raw ? static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng))
              : alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
    }
    SCOPED_TRACE(text);
    check_garbage(text);
    if (HasFatalFailure()) return;
  }
}

TEST(PropertyParserTest, RandomTokenSoupNeverCrashes) {
  static const std::vector<std::string> tokens{
      "(",  ")",  "[",   "]",   "[<=3]", "<=",  "<",   ">",  ">=",  "==",  "!=",  "!",   "not", "&&",  "&",
      "and", "||", "|",  "or",  "->",    "<->", "+",   "-",  "~>",  ";",   ":",   ".",   "E",   "A",   "U",
      "EX", "AX", "EF", "AF",  "EG",    "AG",  "true", "false", "a", "b",   "x",   "0",   "7",   "c_*", "*",
      "deadlock_free", "no_error", "counts_fit", "reachable", "invariant", "latency", "ctl", "robot", "env",
      "99999999999999999999", "#", "\n", "=", "$"};
  std::mt19937 rng(2);
  for (int i = 0; i < 10000; ++i) {
    std::string text;
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 40)(rng);
    for (std::size_t k = 0; k < n; ++k) {
      text += tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(rng)];
      if (rng() % 3 != 0) text += ' ';
    }
    SCOPED_TRACE(text);
    check_garbage(text);
    if (HasFatalFailure()) return;
  }
}

TEST(PropertyParserTest, DeepNestingIsALocatedError) {
  expect_error(std::string(100000, '('), "property-nesting", 1, 257);
  expect_error(std::string(100000, '(') + "a" + std::string(100000, ')'), "property-nesting", 1, 257);
  expect_error(std::string(100000, '!') + "a", "property-nesting", 1, 257);
  std::string ag;
  std::string chain = "a";
  std::string implication = "a";
  std::string until;
  for (int i = 0; i < 100000; ++i) {
    ag += "AG ";
    chain += " || a";
    implication += "->a";
    until += "E [ ";
  }
  expect_error(ag + "p", "property-nesting", 1, 3 * 256 + 1);
  expect_error(chain, "property-nesting", 1, 256 * 5 + 3);     // the 257th '||'
  expect_error(implication, "property-nesting", 1, 256 * 3 + 2);  // the 257th '->'
  expect_error(until, "property-nesting", 1, 256 * 4 + 3);     // the 257th '['
  // up to the limit is fine, and the next property still parses
  const Parsed p = parse(std::string(256, '(') + "a" + std::string(256, ')') + ";\n" + std::string(300, '!') +
                     "a;\nb");
  ASSERT_EQ(p.diagnostics.all().size(), 1u) << dump(p);
  EXPECT_EQ(p.diagnostics.all()[0].range.begin.line, 2u);
  EXPECT_EQ(p.properties.size(), 2u);
}

TEST(PropertyParserTest, LongInputsInLinearTime) {
  const auto start = std::chrono::steady_clock::now();
  std::string many;
  for (int i = 0; i < 20000; ++i) many += "p" + std::to_string(i) + ": AG (AG_1[x] > 0 -> AF[<=5] (env[y] >= 2));\n";
  const Parsed p = parse(many);
  EXPECT_EQ(p.diagnostics.all().size(), 0u);
  EXPECT_EQ(p.properties.size(), 20000u);

  std::string path = "a";
  for (int i = 0; i < 100000; ++i) path += ".a";
  EXPECT_EQ(formula(path).text.size(), path.size());

  std::string errors;
  for (int i = 0; i < 20000; ++i) errors += "a && ; ";
  EXPECT_EQ(parse(errors).diagnostics.all().size(), 20000u);

  std::string wide = "a[x]";  // a balanced tree of 4096 leaves
  for (int i = 0; i < 12; ++i) wide = "(" + wide + " && " + wide + ")";
  const Property w = only(wide);
  EXPECT_EQ(xpmc::explorer::print(w).rfind("a[x] && a[x] && (a[x] && a[x])", 0), 0u);  // left operands lose theirs
  expect_round_trip(w);
  // generous: quadratic behaviour on these inputs would take minutes
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60));
}

}  // namespace
