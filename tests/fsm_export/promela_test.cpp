// The Promela generator on small models: what the text must contain
// (variables with their initial counts and types, one guarded option per
// program or per way its checking rules select, the halted flags of a
// swarm, the reset of every scratch variable), the options, and what it
// refuses. That the text means what xpmc means is spin_agreement_test's job.
#include <regex>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "fsm_export_testing.hpp"
#include "xpmc/fsm_export/promela.hpp"

namespace {

using xpmc::fsm_export::PromelaOptions;
using xpmc::fsm_export::promela_unsupported;
using xpmc::fsm_export::to_promela;

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

std::size_t occurrences(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

std::unique_ptr<xpmc::testing::CompiledFile> compile(const std::string& text) {
  std::string error;
  auto f = xpmc::testing::compile_text("test.lulu", text, error);
  EXPECT_TRUE(f != nullptr) << error;
  return f;
}

const char* const kIncrement =
    "pi = {\n"
    "    A = {l_p};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 2;\n"
    "    env = {f, f, f, l_p};\n"
    "    B = {AG_1};\n"
    "    AG_1 = ({e, e}; < e->f, e<->l_p >, < l_p->e, f<->e >);\n"
    "}\n";

TEST(PromelaExport, TinyColony) {
  const auto f = compile(kIncrement);
  ASSERT_TRUE(f);
  PromelaOptions options;
  options.source_name = "increment.lulu";
  const std::string p = to_promela(*f->compiled, options);
  // the configuration, initialised where it is declared
  EXPECT_TRUE(contains(p, "byte a0_e = 2;  /* pi.AG_1: e */")) << p;
  EXPECT_TRUE(contains(p, "byte a0_f = 0;")) << p;
  EXPECT_TRUE(contains(p, "byte a0_l_p = 0;")) << p;
  // e->f creates f without bound: int; nothing creates l_p: its total is 1
  EXPECT_TRUE(contains(p, "int env0_f = 3;  /* pi.env: f */")) << p;
  EXPECT_TRUE(contains(p, "byte env0_l_p = 1;")) << p;
  EXPECT_FALSE(contains(p, "env0_e")) << "the environment's e is never counted\n" << p;
  EXPECT_TRUE(contains(p, "byte status = RUNNING;")) << p;
  // one option per program, its guard the aggregate check, its source line
  EXPECT_TRUE(contains(p, "/* 1: program 1 (line 8): < e->f, e<->l_p > */\n#define OPT_0_1 (a0_e >= 2 && env0_l_p >= 1)"))
      << p;
  EXPECT_TRUE(contains(p, "#define OPT_0_2 (a0_f >= 1 && a0_l_p >= 1)")) << p;
  EXPECT_TRUE(contains(p, "#define CAN_ACT_0 (OPT_0_1 || OPT_0_2)")) << p;
  EXPECT_TRUE(contains(p, "#define STEP_ENABLED (status == RUNNING && (CAN_ACT_0))")) << p;
  // the choice outside the d_step, the execution inside
  EXPECT_TRUE(contains(p, ":: OPT_0_1 -> choice0 = 1\n")) << p;
  EXPECT_TRUE(contains(p, ":: else -> skip  /* no applicable program: idle */")) << p;
  EXPECT_TRUE(contains(p, "if :: a0_e > 0 && env0_l_p > 0 -> env0_l_p--; a0_e--; a0_l_p++ :: else -> err = 1; goto done0 fi"))
      << p;
  // f goes into the environment, e comes from it without being counted
  EXPECT_TRUE(contains(p, "if :: a0_f > 0 -> env0_f++; a0_f--; a0_e++ :: else -> err = 1; goto done0 fi")) << p;
  EXPECT_EQ(occurrences(p, "active proctype"), 1u);
  EXPECT_TRUE(contains(p, "assert(status != ERROR);")) << p;
  EXPECT_TRUE(contains(p, ":: status == ERROR")) << p;
  EXPECT_FALSE(contains(p, "end:")) << p;
  EXPECT_FALSE(contains(p, "halted0")) << "a lone colony needs no halted flag\n" << p;
  EXPECT_TRUE(contains(p, "'pi' of increment.lulu")) << p;
  EXPECT_EQ(p, to_promela(*f->compiled, options)) << "the same model gives the same text";
}

TEST(PromelaExport, Options) {
  const auto f = compile(kIncrement);
  ASSERT_TRUE(f);
  PromelaOptions options;
  options.assert_no_error = false;
  options.end_label = true;
  options.note = "a note */ with a comment end";
  const std::string p = to_promela(*f->compiled, options);
  EXPECT_FALSE(contains(p, "assert(")) << p;
  EXPECT_TRUE(contains(p, "{\nend:\n  do\n")) << p;
  EXPECT_TRUE(contains(p, "a note * / with a comment end")) << p;
  EXPECT_EQ(occurrences(p, "*/"), occurrences(p, "/*")) << "every comment closes once\n" << p;
}

// Every scratch variable declared is set back to 0 before pan stores the
// state; every saved configuration variable is restored on error.
TEST(PromelaExport, ScratchIsReset) {
  const auto f = compile(kIncrement);
  ASSERT_TRUE(f);
  const std::string p = to_promela(*f->compiled);
  const std::regex scratch(R"((?:byte|short|int|bit) ((?:pre_|choice)\w+) = 0;)");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(p.begin(), p.end(), scratch); it != std::sregex_iterator(); ++it, ++n) {
    const std::string name = (*it)[1].str();
    EXPECT_TRUE(contains(p, "\n         " + name + " = 0")) << name << "\n" << p;
    if (name.rfind("pre_", 0) == 0) {
      const std::string var = name.substr(4);
      EXPECT_TRUE(contains(p, var + " = " + name + ";")) << var << "\n" << p;
      EXPECT_TRUE(contains(p, name + " = " + var + ";")) << var << "\n" << p;
    }
  }
  EXPECT_EQ(n, 6u) << p;  // choice0 and five saved counts
  EXPECT_TRUE(contains(p, "err = 0\n")) << p;
}

TEST(PromelaExport, SwarmHasHaltedFlagsAndGlobalEnvironments) {
  const auto f = compile(
      "pswarm = {\n"
      "    global_env = {g};\n"
      "    in_global_env = {m};\n"
      "    out_global_env = {};\n"
      "    C = {one, two};\n"
      "    one = { A = {g}; e = e; f = f; n = 1; env = {}; B = {p};\n"
      "        p = ({e}; < e<=>g >, < g<=>e >); };\n"
      "    two = { A = {g, m}; e = e; f = f; n = 1; env = {}; B = {q};\n"
      "        q = ({e}; < e<=>g >, < e<I=>m >, < m<=O>e >); };\n"
      "}\n");
  ASSERT_TRUE(f);
  const std::string p = to_promela(*f->compiled);
  EXPECT_TRUE(contains(p, "bit halted0 = 0;  /* colony one */")) << p;
  EXPECT_TRUE(contains(p, "bit halted1 = 0;  /* colony two */")) << p;
  EXPECT_TRUE(contains(p, "byte genv_g = 1;")) << p;
  EXPECT_TRUE(contains(p, "byte inenv_m = 1;")) << p;
  EXPECT_TRUE(contains(p, "byte outenv_m = 0;")) << p;
  EXPECT_TRUE(contains(p, "#define STEP_ENABLED (status == RUNNING && ((halted0 == 0 && CAN_ACT_0) || "
                          "(halted1 == 0 && CAN_ACT_1)))"))
      << p;
  // the second colony chooses after the first ran, unless that one failed
  EXPECT_TRUE(contains(p, ":: halted0 == 0 ->")) << p;
  EXPECT_TRUE(contains(p, ":: err == 0 && halted1 == 0 ->")) << p;
  EXPECT_TRUE(contains(p, ":: else -> halted1 = 1")) << p;
  EXPECT_LT(p.find("done0:"), p.find("OPT_1_1 -> choice1 = 1")) << p;
  // the halted flags are part of the configuration an error restores
  EXPECT_TRUE(contains(p, "halted1 = pre_halted1;")) << p;
  EXPECT_TRUE(contains(p, "#define OPT_1_1 (a1_e >= 1 && genv_g >= 1)")) << p;
  EXPECT_TRUE(contains(p, "#define OPT_1_3 (a1_m >= 1)")) << p;
}

TEST(PromelaExport, CheckingRules) {
  const auto f = compile(
      "pi = {\n"
      "    A = {a, b, c, x, y};\n"
      "    e = e;\n"
      "    f = f;\n"
      "    n = 1;\n"
      "    env = {x};\n"
      "    B = {g};\n"
      "    g = ({a};\n"
      "        < a<->x / a->b >,\n"   // undecided: two options
      "        < c->a / a->b >,\n"    // first rule an evolution: always selected
      "        < a<->e / b<->y >,\n"  // first rule takes e: always selected
      "        < a<->x / b<->x >);\n" // the alternative needs the x whose absence selects it: one option
      "}\n");
  ASSERT_TRUE(f);
  const std::string p = to_promela(*f->compiled);
  EXPECT_TRUE(contains(p, "program 1 (line 9): < a<->x / a->b >, rule 1 as a<->x */\n#define OPT_0_1 (a0_a >= 1 && env0_x >= 1)"))
      << p;
  EXPECT_TRUE(contains(p, "program 1 (line 9): < a<->x / a->b >, rule 1 as a->b */\n#define OPT_0_2 (a0_a >= 1 && env0_x == 0)"))
      << p;
  // Lulu's quirk: c->a stays selected, so the program needs c
  EXPECT_TRUE(contains(p, "#define OPT_0_3 (a0_c >= 1)")) << p;
  EXPECT_TRUE(contains(p, "#define OPT_0_4 (a0_a >= 1)")) << p;
  EXPECT_TRUE(contains(p, "program 4 (line 12): < a<->x / b<->x >, rule 1 as a<->x */\n#define OPT_0_5 (a0_a >= 1 && env0_x >= 1)"))
      << p;
  EXPECT_FALSE(contains(p, "OPT_0_6")) << p;
  // the choice fixes the selection: the alternative runs as chosen
  EXPECT_TRUE(contains(p, ":: choice0 == 2 ->  /* program 1 (line 9): < a<->x / a->b >, rule 1 as a->b */\n"
                          "            if :: a0_a > 0 -> a0_a--; a0_b++ :: else -> err = 1; goto done0 fi"))
      << p;
}

TEST(PromelaExport, CountTypesFollowBounds) {
  std::string env;
  for (int i = 0; i < 300; ++i) env += (i ? ", x" : "x");
  const auto f = compile("pi = {\n    A = {x, y};\n    e = e;\n    f = f;\n    n = 1;\n    env = {" + env +
                         ", y};\n    B = {g};\n    g = ({e}; < e<->x >, < x<->e >, < e<->y >, < y<->e >);\n}\n");
  ASSERT_TRUE(f);
  const std::string p = to_promela(*f->compiled);
  EXPECT_TRUE(contains(p, "short env0_x = 300;")) << p;  // never created: at most 300
  EXPECT_TRUE(contains(p, "byte env0_y = 1;")) << p;
  EXPECT_TRUE(contains(p, "short pre_env0_x = 0;")) << p;
}

TEST(PromelaExport, RefusesTooManyUndecidedCheckingRules) {
  const int n = static_cast<int>(xpmc::fsm_export::kMaxUndecidedCheckingRules) + 1;
  std::string objects, rules;
  for (int i = 0; i < n; ++i) {
    objects += i ? ", e" : "e";
    rules += i ? ", e<->x / e->e" : "e<->x / e->e";
  }
  const auto f = compile("pi = {\n    A = {x};\n    e = e;\n    f = f;\n    n = " + std::to_string(n) +
                         ";\n    env = {x};\n    B = {g};\n    g = ({" + objects + "}; < " + rules + " >);\n}\n");
  ASSERT_TRUE(f);
  const auto why = promela_unsupported(*f->compiled);
  ASSERT_TRUE(why.has_value());
  EXPECT_TRUE(contains(*why, "program 1 of agent 'g' (line 8)")) << *why;
  EXPECT_THROW(to_promela(*f->compiled), std::invalid_argument);
  EXPECT_FALSE(promela_unsupported(*compile(kIncrement)->compiled).has_value());
}

}  // namespace

namespace {

// Issue 20, item 11: the file name and the note go into the model's header
// comment. SPIN reads the model through the C preprocessor, so a name that
// ends or opens a comment, holds a trigraph, a newline, a backslash, control
// or non-UTF-8 bytes must stay inside the comment, on its line.
TEST(Hardening, Item11_AHostileFileNameStaysInsideTheHeaderComment) {
  const auto f = compile(kIncrement);
  ASSERT_TRUE(f);
  PromelaOptions o;
  o.source_name = "dir/we?" "?/q\"*/ init { assert(false) } /* \nxyzzy\\slash\x1b\xff";
  o.note = "note */ with\nnewline";
  const std::string text = to_promela(*f->compiled, o);
  const std::string head = text.substr(0, text.find("*/") + 2);
  EXPECT_TRUE(contains(head, "dir/we? ?/q\"* / init { assert(false) } / * \\nxyzzy\\slash\\x1b\\xff")) << head;
  EXPECT_TRUE(contains(head, "note * / with\\nnewline")) << head;
  EXPECT_FALSE(contains(text, "?" "?")) << text.substr(0, 400);
  EXPECT_FALSE(contains(text, "\x1b"));
  // what SPIN sees after the preprocessor: none of the name, and a model that SPIN accepts
  const auto spin = xpmc::testing::find_on_path("spin");
  const auto cc = xpmc::testing::find_on_path("cc");
  if (!cc) GTEST_SKIP() << "no cc on PATH";
  xpmc::testing::TempDir dir("promela_item11");
  std::ofstream(dir.path() / "model.pml") << text;
  const std::string cmd = "cd " + xpmc::testing::shell_quote(dir.path().string()) +
                          " && cc -E -P -x c -trigraphs -Wall -Werror model.pml > pre.pml 2> cpp.log";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << xpmc::testing::read_file(dir.path() / "cpp.log");
  const std::string pre = xpmc::testing::read_file(dir.path() / "pre.pml");
  EXPECT_FALSE(contains(pre, "assert(false)")) << pre.substr(0, 400);
  EXPECT_FALSE(contains(pre, "xyzzy")) << pre.substr(0, 400);
  if (spin) {
    EXPECT_EQ(xpmc::testing::spin_generate(*spin, dir.path(), text), "");
  }
}

}  // namespace
