// The canonical printer (round trip over the corpus, exact text) and the
// content-only equality of models.
#include <string>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "model_testing.hpp"
#include "xpmc/model/printer.hpp"

namespace {

using namespace xpmc::testing;
using xpmc::model::print;

Model parse_ok(const std::string& text) {
  Parsed p = parse_text(text);
  EXPECT_TRUE(p.model.has_value()) << text << dump(p.diagnostics);
  EXPECT_FALSE(p.diagnostics.has_errors()) << text << dump(p.diagnostics);
  return p.model ? *p.model : Model{};
}

TEST(PrinterTest, EveryCorpusFileRoundTrips) {
  XPMC_REQUIRE_CORPUS();
  std::size_t files = 0;
  for (const auto& path : corpus_files()) {
    SCOPED_TRACE(path.filename().string());
    ++files;
    const Loaded first = load_text(read_text(path));
    ASSERT_TRUE(first.result.ok()) << dump(first.result.diagnostics);
    const std::string printed = print(*first.result.model);
    const Loaded second = load_text(printed, LoadOptions{.strict = true});
    ASSERT_TRUE(second.result.model.has_value()) << dump(second.result.diagnostics) << printed;
    for (const auto& d : second.result.diagnostics.all()) {
      EXPECT_FALSE(d.code.starts_with("lenient-")) << d.code << ": " << d.message << "\n" << printed;
    }
    EXPECT_EQ(second.result.diagnostics.error_count(), 0u) << dump(second.result.diagnostics) << printed;
    EXPECT_TRUE(*second.result.model == *first.result.model) << printed;
    EXPECT_EQ(print(*second.result.model), printed);
    // The non-leniency warnings (impossible programs, alphabet) survive printing.
    std::size_t before = 0, after = 0;
    for (const auto& d : first.result.diagnostics.all()) before += d.code.starts_with("lenient-") ? 0 : 1;
    for (const auto& d : second.result.diagnostics.all()) after += d.code.starts_with("lenient-") ? 0 : 1;
    EXPECT_EQ(after, before) << dump(first.result.diagnostics) << "---\n" << dump(second.result.diagnostics);
  }
  EXPECT_EQ(files, 22u);
}

TEST(PrinterTest, ExactTextOfSmallColony) {
  const Model m = parse_ok(
      "pi={A={a,b};e=e;f=f;n=2;env={a,f};B={ag1,ag2};\n"
      "ag1=({e,e};<e->a,e<->b> <a->e/b->e,e->e>,);\n"
      "ag2=({a,b};<a<->e,b->a>));}");
  EXPECT_EQ(print(m),
            "pi = {\n"
            "    A = {a, b};\n"
            "    e = e;\n"
            "    f = f;\n"
            "    n = 2;\n"
            "    env = {a, f};\n"
            "    B = {ag1, ag2};\n"
            "\n"
            "    ag1 = ({e, e};\n"
            "        < e->a, e<->b >,\n"
            "        < a->e / b->e, e->e >);\n"
            "\n"
            "    ag2 = ({a, b};\n"
            "        < a<->e, b->a >);\n"
            "}\n");
}

TEST(PrinterTest, ExactTextOfSmallSwarm) {
  const Model m = parse_ok(
      "pswarm = { global_env = {g}; in_global_env = {}; out_global_env = {o}; C = {p};\n"
      "  p = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "        ag = ({e}; < e<=>g >, < e<I=>x >, < x<=O>e >); };\n"
      "};");
  EXPECT_EQ(print(m),
            "pswarm = {\n"
            "    global_env = {g};\n"
            "    in_global_env = {};\n"
            "    out_global_env = {o};\n"
            "    C = {p};\n"
            "\n"
            "    p = {\n"
            "        A = {x};\n"
            "        e = e;\n"
            "        f = f;\n"
            "        n = 1;\n"
            "        env = {};\n"
            "        B = {ag};\n"
            "\n"
            "        ag = ({e};\n"
            "            < e<=>g >,\n"
            "            < e<I=>x >,\n"
            "            < x<=O>e >);\n"
            "    };\n"
            "}\n");
}

// Absent keys are not printed, except e and f: Lulu takes 'e' and 'f' when
// they are undeclared, and the canonical form says so.
TEST(PrinterTest, AbsentKeysAreNotPrintedButEAndFAreExplicit) {
  const Model m = parse_ok("pi = { n = 1; }");
  EXPECT_EQ(print(m), "pi = {\n    e = e;\n    f = f;\n    n = 1;\n}\n");
  EXPECT_TRUE(m == parse_ok(print(m)));
  EXPECT_FALSE(m == parse_ok("pi = { e = z; n = 1; }"));
  const Model s = parse_ok("pswarm = { C = {}; }");
  EXPECT_EQ(print(s), "pswarm = {\n    C = {};\n}\n");
}

TEST(PrinterTest, RulesAndPrograms) {
  const Model m = parse_ok(
      "pswarm = { C = {p}; p = { B = {ag}; ag = ({e}; < a->b, c<->d / e<=>f, g<I=>h, i<=O>j / k->l >); }; }");
  const auto& prog = m.colonies.at(0).agents.at(0).programs.at(0);
  EXPECT_EQ(print(prog.rules.at(0).first), "a->b");
  EXPECT_EQ(print(prog.rules.at(1)), "c<->d / e<=>f");
  EXPECT_EQ(print(*prog.rules.at(1).alternative), "e<=>f");
  EXPECT_EQ(print(prog.rules.at(2)), "g<I=>h");
  EXPECT_EQ(print(prog.rules.at(3)), "i<=O>j / k->l");
  EXPECT_EQ(print(prog), "< a->b, c<->d / e<=>f, g<I=>h, i<=O>j / k->l >");
}

TEST(PrinterTest, LeniencyFreeOutputForLenientInput) {
  const Loaded first = load_text(
      "pi = { A = {a b,}; e = e; f = f; n = 1; env = {,a}; B = {ag};\n"
      "  ag = ({e}; < e->a > < a->e >,, < e<->a >,)); foo = x; }");
  ASSERT_TRUE(first.result.model) << dump(first.result.diagnostics);
  EXPECT_GE(first.result.diagnostics.warning_count(), 6u) << dump(first.result.diagnostics);
  const std::string printed = print(*first.result.model);
  const Loaded second = load_text(printed, LoadOptions{.strict = true});
  ASSERT_TRUE(second.result.model) << printed;
  EXPECT_EQ(second.result.diagnostics.all().size(), 0u) << dump(second.result.diagnostics) << printed;
  EXPECT_TRUE(*second.result.model == *first.result.model);
}

// ------------------------------------------------------------ model equality

const std::string kBase =
    "pi = { A = {a, b}; e = e; f = f; n = 1; env = {a, a, b}; B = {p, q};\n"
    "  p = ({e}; < e->a >, < a<->e >);\n"
    "  q = ({a}; < a->b / e->e >); }";

TEST(PrinterTest, ModelEqualityIgnoresSourcePositions) {
  const Model a = parse_ok(kBase);
  const Model b = parse_ok(
      "\n\n   pi = {\n A = {a,b};\n e = e;\n f = f;\n n = 1;\n env = {b, a, a};   # reordered multiset\n"
      " B = {p,q};\n  p = ({e};\n <e->a>,\n <a<->e>);\n\n  q = ({a}; <a->b/e->e>);\n};\n");
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(parse_ok(print(a)) == a);
  ASSERT_NE(a.colonies[0].agents[0].range, b.colonies[0].agents[0].range);  // positions did differ
}

TEST(PrinterTest, ModelEqualityNoticesChanges) {
  const Model base = parse_ok(kBase);
  auto differs = [&](const std::string& from, const std::string& to) {
    std::string text = kBase;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const Model changed = parse_ok(text);
    EXPECT_FALSE(changed == base) << "unnoticed: '" << from << "' -> '" << to << "'";
    EXPECT_FALSE(base == changed) << "unnoticed: '" << from << "' -> '" << to << "'";
  };
  differs("env = {a, a, b}", "env = {a, b}");            // a count
  differs("env = {a, a, b}", "env = {a, b, b}");         // a count
  differs("q = ({a}", "q = ({b}");                       // an object
  differs("n = 1", "n = 2");                             // capacity
  differs("< e->a >, < a<->e >", "< e<->a >, < a<->e >");  // rule kind
  differs("< a->b / e->e >", "< a->b / e<->e >");        // kind of the alternative
  differs("< a->b / e->e >", "< a->b >");                // checking vs simple
  differs("< e->a >, < a<->e >", "< a<->e >, < e->a >");  // program order
  differs("< e->a >, < a<->e >", "< e->a >, < a<->e >, < a<->e >");  // program count
  differs("< e->a >", "< e->b >");                       // right-hand side
  differs("A = {a, b}", "A = {b, a}");                   // list order
  differs("B = {p, q}", "B = {q, p}");                   // agent list order
  differs("e = e", "e = z");
  differs("f = f", "f = g");
  differs("pi = {", "pj = {");                           // model name
  // agent (definition) order
  std::string swapped = kBase;
  const std::string p_def = "  p = ({e}; < e->a >, < a<->e >);\n";
  swapped.erase(swapped.find(p_def), p_def.size());
  swapped.replace(swapped.find(" }"), 2, "\n" + p_def + " }");
  const Model reordered = parse_ok(swapped);
  ASSERT_EQ(reordered.colonies.at(0).agents.at(0).name.value, "q");
  EXPECT_FALSE(reordered == base);
}

TEST(PrinterTest, ModelEqualityNoticesKindAndGlobalEnvironments) {
  const Model colony = parse_ok("pi = { n = 1; }");
  const Model swarm = parse_ok("pswarm = { C = {pi}; pi = { n = 1; }; }");
  EXPECT_FALSE(colony == swarm);
  EXPECT_FALSE(parse_ok("pswarm = { global_env = {a}; }") == parse_ok("pswarm = { global_env = {a, a}; }"));
  EXPECT_FALSE(parse_ok("pswarm = { global_env = {a}; }") == parse_ok("pswarm = { in_global_env = {a}; }"));
  EXPECT_FALSE(parse_ok("pswarm = { out_global_env = {}; }") == parse_ok("pswarm = { }"));
  EXPECT_TRUE(parse_ok("pswarm = { out_global_env = {x, y}; }") == parse_ok("pswarm = {out_global_env={y,x};}"));
}

}  // namespace
