// Wildcard expansion (semantics.md section 3): `*`, `%id`, `_W_ALL` and
// `_W_ID` in A, multisets and programs, the two flavours, bad options, and
// the corpus wild_pcol file. Expected models are written out by hand as
// Lulu text and compared as models (content, not positions).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "model_testing.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/printer.hpp"

namespace {

using namespace xpmc::model;
namespace xt = xpmc::testing;

// Parses `text` (without validation: expansion may leave an agent with more
// than n objects, which is for later checks to report).
struct Parsed {
  xt::Parsed p;
  const Model& model() const { return *p.model; }
};

std::unique_ptr<Parsed> parse(const std::string& text) {
  auto p = std::make_unique<Parsed>();
  p->p = xt::parse_text(text);
  if (!p->p.model || p->p.diagnostics.has_errors()) {
    ADD_FAILURE() << "does not parse:\n" << text << "\n" << xt::dump(p->p.diagnostics);
    return nullptr;
  }
  return p;
}

std::optional<Model> expand_text(const Parsed& p, std::uint32_t robots, std::uint32_t own,
                                 WildcardFlavour flavour = WildcardFlavour::every_id) {
  Diagnostics d;
  auto out = expand(p.model(), ExpandOptions{robots, own, flavour}, d);
  EXPECT_TRUE(out.has_value()) << xt::dump(d);
  EXPECT_EQ(d.all().size(), 0u) << xt::dump(d);
  return out;
}

void expect_expands_to(const std::string& source, std::uint32_t robots, std::uint32_t own, WildcardFlavour flavour,
                       const std::string& expected_text) {
  auto src = parse(source);
  auto expected = parse(expected_text);
  ASSERT_TRUE(src && expected);
  const auto out = expand_text(*src, robots, own, flavour);
  ASSERT_TRUE(out);
  EXPECT_EQ(*out, expected->model()) << "got:\n" << print(*out) << "expected:\n" << print(expected->model());
  // Programs keep their order (Model equality compares programs in order,
  // multisets by counts, A in order); check the printed programs too.
  EXPECT_EQ(print(*out), print(expected->model()));
}

TEST(ExpandTest, WildcardIds) {
  EXPECT_EQ(wildcard_ids({3, 1, WildcardFlavour::every_id}), (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(wildcard_ids({3, 1, WildcardFlavour::every_other}), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(wildcard_ids({3, 0, WildcardFlavour::every_other}), (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(wildcard_ids({1, 0, WildcardFlavour::every_id}), (std::vector<std::uint32_t>{0}));
  EXPECT_TRUE(wildcard_ids({1, 0, WildcardFlavour::every_other}).empty());
}

TEST(ExpandTest, FlavourNames) {
  EXPECT_EQ(parse_wildcard_flavour("every-id"), WildcardFlavour::every_id);
  EXPECT_EQ(parse_wildcard_flavour("python"), WildcardFlavour::every_id);
  EXPECT_EQ(parse_wildcard_flavour("every-other-id"), WildcardFlavour::every_other);
  EXPECT_EQ(parse_wildcard_flavour("c"), WildcardFlavour::every_other);
  EXPECT_EQ(parse_wildcard_flavour("all"), std::nullopt);
  EXPECT_EQ(parse_wildcard_flavour(""), std::nullopt);
  EXPECT_EQ(to_string(WildcardFlavour::every_id), "every-id");
  EXPECT_EQ(to_string(WildcardFlavour::every_other), "every-other-id");
  for (auto f : {WildcardFlavour::every_id, WildcardFlavour::every_other}) EXPECT_EQ(parse_wildcard_flavour(to_string(f)), f);
}

// `*` in A, in every multiset (same count per copy) and in programs (one
// copy per id where the program stood, every `*` of a copy the same id).
TEST(ExpandTest, StarEverywhere) {
  expect_expands_to(
      "pswarm = { global_env = {B_*, g}; in_global_env = {M_*, M_*}; out_global_env = {O_*}; C = {pi};\n"
      "  pi = { A = {a, B_*, ID_*}; e = e; f = f; n = 2; env = {X_*, a, X_*}; B = {ag};\n"
      "    ag = ({e, e}; < e->a, e->e >, < e->ID_*, ID_*<->X_* >, < a->e, e->e >); }; }",
      3, 1, WildcardFlavour::every_id,
      "pswarm = { global_env = {B_0, B_1, B_2, g}; in_global_env = {M_0, M_1, M_2, M_0, M_1, M_2};\n"
      "  out_global_env = {O_0, O_1, O_2}; C = {pi};\n"
      "  pi = { A = {a, B_0, B_1, B_2, ID_0, ID_1, ID_2}; e = e; f = f; n = 2;\n"
      "    env = {X_0, X_1, X_2, a, X_0, X_1, X_2}; B = {ag};\n"
      "    ag = ({e, e}; < e->a, e->e >,\n"
      "      < e->ID_0, ID_0<->X_0 >, < e->ID_1, ID_1<->X_1 >, < e->ID_2, ID_2<->X_2 >,\n"
      "      < a->e, e->e >); }; }");
}

TEST(ExpandTest, StarInCheckingRulesAndAgentObjects) {
  expect_expands_to(
      "pswarm = { global_env = {}; C = {pi};\n"
      "  pi = { A = {S_*}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "    ag = ({S_*}; < S_*<=>e / e<->S_* >); }; }",
      2, 0, WildcardFlavour::every_id,
      "pswarm = { global_env = {}; C = {pi};\n"
      "  pi = { A = {S_0, S_1}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "    ag = ({S_0, S_1}; < S_0<=>e / e<->S_0 >, < S_1<=>e / e<->S_1 >); }; }");
}

// `%id` is the own id everywhere and never copies a program; beside `*`
// in one program, each copy keeps the own id.
TEST(ExpandTest, OwnId) {
  expect_expands_to(
      "pswarm = { global_env = {S_%id}; C = {pi};\n"
      "  pi = { A = {S_%id, B_*}; e = e; f = f; n = 2; env = {S_%id}; B = {ag};\n"
      "    ag = ({S_%id, e}; < S_%id->e, e<->S_%id >, < e->ID_%id, ID_%id<=>B_* >); }; }",
      3, 2, WildcardFlavour::every_id,
      "pswarm = { global_env = {S_2}; C = {pi};\n"
      "  pi = { A = {S_2, B_0, B_1, B_2}; e = e; f = f; n = 2; env = {S_2}; B = {ag};\n"
      "    ag = ({S_2, e}; < S_2->e, e<->S_2 >,\n"
      "      < e->ID_2, ID_2<=>B_0 >, < e->ID_2, ID_2<=>B_1 >, < e->ID_2, ID_2<=>B_2 >); }; }");
}

// lulu_c's spellings: `_W_ALL` stands for `_*` and `_W_ID` for `_%id`.
TEST(ExpandTest, CToolChainForms) {
  expect_expands_to(
      "pswarm = { global_env = {B_W_ALL}; C = {pi};\n"
      "  pi = { A = {B_W_ALL, S_W_ID}; e = e; f = f; n = 1; env = {S_W_ID}; B = {ag};\n"
      "    ag = ({S_W_ID}; < S_W_ID<=>B_W_ALL >); }; }",
      3, 1, WildcardFlavour::every_other,
      "pswarm = { global_env = {B_0, B_2}; C = {pi};\n"
      "  pi = { A = {B_0, B_2, S_1}; e = e; f = f; n = 1; env = {S_1}; B = {ag};\n"
      "    ag = ({S_1}; < S_1<=>B_0 >, < S_1<=>B_2 >); }; }");
  expect_expands_to(
      "pswarm = { global_env = {B_W_ALL}; C = {pi};\n"
      "  pi = { A = {B_W_ALL}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "    ag = ({S_W_ID}; < S_W_ID<=>B_W_ALL >); }; }",
      2, 0, WildcardFlavour::every_id,
      "pswarm = { global_env = {B_0, B_1}; C = {pi};\n"
      "  pi = { A = {B_0, B_1}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "    ag = ({S_0}; < S_0<=>B_0 >, < S_0<=>B_1 >); }; }");
}

// The flavour decides whether the own id is among what `*` takes.
TEST(ExpandTest, EveryIdAgainstEveryOtherId) {
  const std::string source =
      "pi = { A = {m_*}; e = e; f = f; n = 1; env = {m_*}; B = {ag};\n"
      "  ag = ({e}; < e<->m_* >, < e->e >); }";
  expect_expands_to(source, 3, 0, WildcardFlavour::every_id,
                    "pi = { A = {m_0, m_1, m_2}; e = e; f = f; n = 1; env = {m_0, m_1, m_2}; B = {ag};\n"
                    "  ag = ({e}; < e<->m_0 >, < e<->m_1 >, < e<->m_2 >, < e->e >); }");
  expect_expands_to(source, 3, 0, WildcardFlavour::every_other,
                    "pi = { A = {m_1, m_2}; e = e; f = f; n = 1; env = {m_1, m_2}; B = {ag};\n"
                    "  ag = ({e}; < e<->m_1 >, < e<->m_2 >, < e->e >); }");
  // One robot and every other id: `*` takes nothing, so its names and its
  // programs are gone.
  expect_expands_to(source, 1, 0, WildcardFlavour::every_other,
                    "pi = { A = {}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
                    "  ag = ({e}; < e->e >); }");
}

TEST(ExpandTest, ModelWithoutWildcardsIsUnchanged) {
  XPMC_REQUIRE_CORPUS();
  auto p = parse(xt::read_text(xt::corpus_dir() / "lulu_pcol_sim__input_pswarm_with_global_env.lulu"));
  ASSERT_TRUE(p);
  const auto out = expand_text(*p, 4, 3, WildcardFlavour::every_other);
  ASSERT_TRUE(out);
  EXPECT_EQ(*out, p->model());
}

TEST(ExpandTest, OwnIdOutsideTheRobotsIsAnError) {
  auto p = parse("pi = { A = {a_*}; e = e; f = f; n = 1; env = {}; B = {ag}; ag = ({e}; < e->a_%id >); }");
  ASSERT_TRUE(p);
  for (const auto& [robots, own] : std::vector<std::pair<std::uint32_t, std::uint32_t>>{{3, 3}, {1, 5}, {0, 0}}) {
    Diagnostics d;
    EXPECT_FALSE(expand(p->model(), ExpandOptions{robots, own, WildcardFlavour::every_id}, d).has_value())
        << robots << " " << own;
    ASSERT_EQ(d.error_count(), 1u) << xt::dump(d);
    EXPECT_EQ(d.all()[0].code, "expand-options");
  }
  Diagnostics d;
  EXPECT_TRUE(expand(p->model(), ExpandOptions{3, 2, WildcardFlavour::every_id}, d).has_value());
  EXPECT_EQ(d.error_count(), 0u);
}

// Copies keep the position of what they were made from.
TEST(ExpandTest, CopiesKeepSourcePositions) {
  auto p = parse("pi = { A = {a}; e = e; f = f; n = 1; env = {}; B = {ag};\n  ag = ({e}; < e->a_* >, < e->e >); }");
  ASSERT_TRUE(p);
  const auto out = expand_text(*p, 3, 0);
  ASSERT_TRUE(out);
  const auto& src = p->model().colonies[0].agents[0].programs;
  const auto& programs = out->colonies[0].agents[0].programs;
  ASSERT_EQ(programs.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(programs[static_cast<std::size_t>(i)].range.begin.offset, src[0].range.begin.offset);
    EXPECT_EQ(programs[static_cast<std::size_t>(i)].rules[0].first.rhs.range.begin.offset,
              src[0].rules[0].first.rhs.range.begin.offset);
  }
  EXPECT_EQ(programs[3].range.begin.offset, src[1].range.begin.offset);
}

const char* const kWildPcolEveryId =
    "pswarm = {\n"
    "    global_env = {S_1, B_0, B_1, B_2};\n"
    "    C = {pi};\n"
    "    pi = {\n"
    "        A = {D, S, B, l_m, B_0, B_1, B_2, B_1, S_1, ID_1, ID_0, ID_1, ID_2, X_0, X_1, X_2};\n"
    "        e = e; f = f; n = 2;\n"
    "        env = {B_1, l_m, X_0, X_1, X_2};\n"
    "        B = {command, motion, xtest};\n"
    "        command = ({S_1, e}; < S_1->B_1, e->e >);\n"
    "        motion = ({e, e}; < e->ID_1, e<->B_1 >, < ID_1->e, B_1->e >);\n"
    "        xtest = ({e, e}; < e->f, e<->X_0 >, < e->f, e<->X_1 >, < e->f, e<->X_2 >, < e->f, f->e >,\n"
    "                 < ID_0->e, X_0<=>e >, < ID_1->e, X_1<=>e >, < ID_2->e, X_2<=>e >);\n"
    "    };\n"
    "}\n";

const char* const kWildPcolEveryOther =
    "pswarm = {\n"
    "    global_env = {S_1, B_0, B_2};\n"
    "    C = {pi};\n"
    "    pi = {\n"
    "        A = {D, S, B, l_m, B_0, B_2, B_1, S_1, ID_1, ID_0, ID_2, X_0, X_2};\n"
    "        e = e; f = f; n = 2;\n"
    "        env = {B_1, l_m, X_0, X_2};\n"
    "        B = {command, motion, xtest};\n"
    "        command = ({S_1, e}; < S_1->B_1, e->e >);\n"
    "        motion = ({e, e}; < e->ID_1, e<->B_1 >, < ID_1->e, B_1->e >);\n"
    "        xtest = ({e, e}; < e->f, e<->X_0 >, < e->f, e<->X_2 >, < e->f, f->e >,\n"
    "                 < ID_0->e, X_0<=>e >, < ID_2->e, X_2<=>e >);\n"
    "    };\n"
    "}\n";

TEST(ExpandTest, CorpusWildPcolForThreeRobotsId1) {
  XPMC_REQUIRE_CORPUS();
  const std::string source = xt::read_text(xt::corpus_dir() / "lulu_pcol_sim_c__wild_pcol.lulu");
  expect_expands_to(source, 3, 1, WildcardFlavour::every_id, kWildPcolEveryId);
  expect_expands_to(source, 3, 1, WildcardFlavour::every_other, kWildPcolEveryOther);

  // The expanded model is valid and compiles: 1 + 2 + 7 programs.
  auto p = parse(source);
  ASSERT_TRUE(p);
  const auto out = expand_text(*p, 3, 1);
  ASSERT_TRUE(out);
  Diagnostics d;
  validate(*out, d);
  EXPECT_FALSE(d.has_errors()) << xt::dump(d);
  auto compiled = CompiledModel::compile(*out, d);
  ASSERT_TRUE(compiled) << xt::dump(d);
  ASSERT_EQ(compiled->agents().size(), 3u);
  EXPECT_EQ(compiled->agents()[0].program_count, 1u);
  EXPECT_EQ(compiled->agents()[1].program_count, 2u);
  EXPECT_EQ(compiled->agents()[2].program_count, 7u);
  // A compiled model has no wildcard left; an unexpanded one is refused.
  for (const auto& o : compiled->objects()) EXPECT_EQ(o.find_first_of("*%"), std::string::npos) << o;
  Diagnostics d2;
  EXPECT_FALSE(CompiledModel::compile(p->model(), d2).has_value());
  EXPECT_GE(xt::count_code(d2, "unexpanded-wildcard"), 1u) << xt::dump(d2);
}

}  // namespace
