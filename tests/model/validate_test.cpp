// Each check of validate.hpp on a minimal input: code, severity and line.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model_testing.hpp"

namespace {

using namespace xpmc::testing;
using xpmc::model::ExternalInput;
using xpmc::model::Severity;
using xpmc::model::ValidateOptions;

// Exactly one diagnostic of `code`, with that severity, on that line.
void expect_one(const Parsed& p, const std::string& code, Severity severity, std::uint32_t line) {
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  const auto found = with_code(p.diagnostics, code);
  ASSERT_EQ(found.size(), 1u) << code << "\n" << dump(p.diagnostics);
  EXPECT_EQ(found[0]->severity, severity) << code;
  EXPECT_EQ(found[0]->range.begin.line, line) << code << ": " << found[0]->message;
}

// A valid colony: no diagnostics at all.
const std::string kValid =
    "pi = {\n"                      // 1
    "    A = {a};\n"                // 2
    "    e = e;\n"                  // 3
    "    f = f;\n"                  // 4
    "    n = 1;\n"                  // 5
    "    env = {a};\n"              // 6
    "    B = {ag};\n"               // 7
    "    ag = ({e}; < e<->a >, < a->f >);\n"  // 8
    "}\n";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ValidateTest, ValidColonyHasNoDiagnostics) {
  const Parsed p = validate_text(kValid);
  ASSERT_TRUE(p.model);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
}

// Lulu defaults e and f to 'e' and 'f': a warning, and the defaults apply
// (the alphabet check still exempts them).
TEST(ValidateTest, MissingElementary) {
  const Parsed p = validate_text(replace(kValid, "    e = e;\n", "\n"));
  expect_one(p, "lenient-default-key", Severity::warning, 1);
  EXPECT_NE(p.diagnostics.all()[0].message.find("'e = e;'"), std::string::npos);
  EXPECT_EQ(p.diagnostics.all().size(), 1u) << dump(p.diagnostics);
}

TEST(ValidateTest, MissingFinal) {
  const Parsed p = validate_text(replace(kValid, "    f = f;\n", "\n"));
  expect_one(p, "lenient-default-key", Severity::warning, 1);
  EXPECT_NE(p.diagnostics.all()[0].message.find("'f = f;'"), std::string::npos);
  EXPECT_EQ(p.diagnostics.all().size(), 1u) << dump(p.diagnostics);
}

TEST(ValidateTest, MissingCapacity) {
  const Parsed p = validate_text(replace(kValid, "    n = 1;\n", "\n"));
  expect_one(p, "missing-key", Severity::error, 1);
  EXPECT_NE(p.diagnostics.all()[0].message.find("'n'"), std::string::npos);
}

TEST(ValidateTest, MissingAgentList) {
  // Without B the agent is not listed either; only missing-key is reported.
  const Parsed p = validate_text(replace(kValid, "    B = {ag};\n", "\n"));
  expect_one(p, "missing-key", Severity::error, 1);
  EXPECT_EQ(p.diagnostics.error_count(), 1u) << dump(p.diagnostics);
}

TEST(ValidateTest, MissingAlphabetIsAWarning) {
  const Parsed p = validate_text(replace(kValid, "    A = {a};\n", "\n"));
  expect_one(p, "missing-key", Severity::warning, 1);
  EXPECT_EQ(count_code(p.diagnostics, "object-not-in-alphabet"), 0u);
  EXPECT_EQ(p.diagnostics.error_count(), 0u);
}

TEST(ValidateTest, CapacityZero) {
  const Parsed p = validate_text(replace(replace(kValid, "n = 1", "n = 0"), "< e<->a >, < a->f >", ""));
  expect_one(p, "capacity-range", Severity::error, 5);
  EXPECT_EQ(count_code(p.diagnostics, "capacity-mismatch"), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, AgentObjectCountDiffersFromCapacity) {
  const Parsed p = validate_text(replace(kValid, "ag = ({e};", "ag = ({e, e};"));
  expect_one(p, "capacity-mismatch", Severity::error, 8);
  const auto& d = *with_code(p.diagnostics, "capacity-mismatch")[0];
  EXPECT_EQ(text_of(*p.file, d.range), "{e, e}");
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(d.notes[0].range.begin.line, 5u);  // where n is declared
}

TEST(ValidateTest, ProgramRuleCountDiffersFromCapacity) {
  const Parsed p = validate_text(replace(kValid, "< a->f >", "\n        < a->f, e->e >"));
  expect_one(p, "capacity-mismatch", Severity::error, 9);
  EXPECT_EQ(text_of(*p.file, with_code(p.diagnostics, "capacity-mismatch")[0]->range), "< a->f, e->e >");
}

TEST(ValidateTest, AgentListedButNotDefined) {
  const Parsed p = validate_text(replace(kValid, "B = {ag};", "B = {ag,\n    ghost};"));
  expect_one(p, "undefined-name", Severity::error, 8);
}

TEST(ValidateTest, AgentDefinedButNotListed) {
  const Parsed p =
      validate_text(replace(kValid, "    ag = ({e}; < e<->a >, < a->f >);\n",
                            "    ag = ({e}; < e<->a >, < a->f >);\n    other = ({e}; < e->e >);\n"));
  expect_one(p, "not-listed", Severity::error, 9);
}

TEST(ValidateTest, AgentDefinedBeforeList) {
  const Parsed p = validate_text(
      "pi = {\n    A = {a};\n    e = e;\n    f = f;\n    n = 1;\n    env = {a};\n"
      "    ag = ({e}; < e<->a >, < a->f >);\n"  // 7
      "    B = {ag};\n}\n");
  expect_one(p, "defined-before-list", Severity::error, 7);
  EXPECT_EQ(p.diagnostics.error_count(), 1u) << dump(p.diagnostics);
}

TEST(ValidateTest, AgentDefinedTwice) {
  const Parsed p = validate_text(replace(kValid, "}\n", "    ag = ({e}; < e->e >);\n}\n"));
  expect_one(p, "duplicate-name", Severity::error, 9);
  ASSERT_EQ(with_code(p.diagnostics, "duplicate-name")[0]->notes.size(), 1u);
  EXPECT_EQ(with_code(p.diagnostics, "duplicate-name")[0]->notes[0].range.begin.line, 8u);
}

TEST(ValidateTest, AgentListedTwice) {
  const Parsed p = validate_text(replace(kValid, "B = {ag};", "B = {ag,\n ag};"));
  expect_one(p, "duplicate-name", Severity::error, 8);
  EXPECT_EQ(count_code(p.diagnostics, "undefined-name"), 0u) << dump(p.diagnostics);
}

const std::string kSwarm =
    "pswarm = {\n"              // 1
    "  global_env = {g};\n"     // 2
    "  C = {p};\n"              // 3
    "  p = { A = {a, g}; e = e; f = f; n = 1; env = {a}; B = {ag};\n"  // 4
    "        ag = ({e}; < e<->a >, < a<=>g >); };\n"                   // 5
    "}\n";

TEST(ValidateTest, ValidSwarmHasNoDiagnostics) {
  const Parsed p = validate_text(kSwarm);
  ASSERT_TRUE(p.model) << dump(p.diagnostics);
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, MissingColonyList) {
  const Parsed p = validate_text(replace(kSwarm, "  C = {p};\n", "\n"));
  expect_one(p, "missing-key", Severity::error, 1);
}

TEST(ValidateTest, ColonyListedButNotDefined) {
  const Parsed p = validate_text(replace(kSwarm, "C = {p};", "C = {p, q};"));
  expect_one(p, "undefined-name", Severity::error, 3);
}

TEST(ValidateTest, ColonyDefinedButNotListed) {
  const Parsed p = validate_text(replace(kSwarm, "}\n", "  q = { e = e; f = f; n = 1; B = {}; };\n}\n"));
  expect_one(p, "not-listed", Severity::error, 6);
}

TEST(ValidateTest, ColonyDefinedBeforeList) {
  const Parsed p = validate_text(
      "pswarm = {\n  p = { A = {a}; e = e; f = f; n = 1; env = {a}; B = {ag}; ag = ({e}; < e<->a >); };\n"
      "  C = {p};\n}\n");
  expect_one(p, "defined-before-list", Severity::error, 2);
}

TEST(ValidateTest, ColonyDefinedTwice) {
  const Parsed p = validate_text(replace(kSwarm, "}\n", "  p = { e = e; f = f; n = 1; B = {}; };\n}\n"));
  expect_one(p, "duplicate-name", Severity::error, 6);
}

TEST(ValidateTest, ColonyListedTwice) {
  const Parsed p = validate_text(replace(kSwarm, "C = {p};", "C = {p, p};"));
  expect_one(p, "duplicate-name", Severity::error, 3);
}

TEST(ValidateTest, ExteroceptiveRulesNeedASwarm) {
  for (const std::string op : {"<=>", "<I=>", "<=O>"}) {
    const Parsed p = validate_text(replace(kValid, "< a->f >", "\n    < a" + op + "f >"));
    expect_one(p, "needs-swarm", Severity::error, 9);
  }
  const Parsed checking = validate_text(replace(kValid, "< a->f >", "< a->f /\n  e<=>a >"));
  expect_one(checking, "needs-swarm", Severity::error, 9);
  const Parsed comm = validate_text(kValid);  // '<->' is fine in a colony
  EXPECT_EQ(count_code(comm.diagnostics, "needs-swarm"), 0u);
}

TEST(ValidateTest, AgentWithoutPrograms) {
  const Parsed p = validate_text(replace(kValid, "}\n", "    idle = ({e};);\n}\n"));
  // 'idle' is also not listed in B
  expect_one(p, "no-programs", Severity::warning, 9);
  const Parsed listed = validate_text(replace(replace(kValid, "B = {ag};", "B = {ag, idle};"), "}\n",
                                              "    idle = ({e};);\n}\n"));
  expect_one(listed, "no-programs", Severity::warning, 9);
  EXPECT_EQ(listed.diagnostics.error_count(), 0u) << dump(listed.diagnostics);
}

// ----------------------------------------------------------- alphabet check

TEST(ValidateTest, ObjectNotInAlphabet) {
  const Parsed p = validate_text(replace(kValid, "< a->f >", "< a->f >,\n    < a->zz >, < zz->a >"));
  expect_one(p, "object-not-in-alphabet", Severity::warning, 9);  // reported once, at its first use
  EXPECT_EQ(text_of(*p.file, with_code(p.diagnostics, "object-not-in-alphabet")[0]->range), "zz");
  EXPECT_EQ(p.diagnostics.error_count(), 0u);
}

TEST(ValidateTest, ObjectNotInAlphabetInEnvAndAgentObjects) {
  const Parsed env = validate_text(replace(kValid, "env = {a};", "env = {a, q};"));
  expect_one(env, "object-not-in-alphabet", Severity::warning, 6);
  const Parsed objects = validate_text(replace(replace(kValid, "n = 1", "n = 2"), "ag = ({e}; < e<->a >, < a->f >)",
                                               "ag = ({e, r}; < e<->a, r->r >)"));
  expect_one(objects, "object-not-in-alphabet", Severity::warning, 8);
}

TEST(ValidateTest, AlphabetWildcardCoversInstances) {
  const std::string text = replace(replace(kValid, "A = {a};", "A = {a, B_*, S_%id};"), "< a->f >",
                                   "< a->B_0 >, < B_0->S_12 >, < S_12->B_all >");
  const Parsed p = validate_text(text);
  const auto found = with_code(p.diagnostics, "object-not-in-alphabet");
  ASSERT_EQ(found.size(), 1u) << dump(p.diagnostics);  // B_0 and S_12 are covered, B_all is not
  EXPECT_EQ(text_of(*p.file, found[0]->range), "B_all");
}

TEST(ValidateTest, WildcardUseCoveredByExactAlphabetEntry) {
  const Parsed p = validate_text(replace(replace(kValid, "A = {a};", "A = {a, B_0};"), "< a->f >",
                                         "< a->B_* >, < B_*->a >"));
  EXPECT_EQ(count_code(p.diagnostics, "object-not-in-alphabet"), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, ElementaryAndFinalAreExemptFromAlphabet) {
  // A holds neither e nor f, yet both are used everywhere.
  const Parsed p = validate_text(replace(kValid, "env = {a};", "env = {a, f, e};"));
  EXPECT_EQ(count_code(p.diagnostics, "object-not-in-alphabet"), 0u) << dump(p.diagnostics);
  // the declared objects are exempt, whatever they are called
  const Parsed renamed = validate_text(
      "pi = { A = {a}; e = z; f = done; n = 1; env = {a}; B = {ag}; ag = ({z}; < z<->a >, < a->done >); }");
  EXPECT_EQ(count_code(renamed.diagnostics, "object-not-in-alphabet"), 0u) << dump(renamed.diagnostics);
  EXPECT_EQ(renamed.diagnostics.all().size(), 0u) << dump(renamed.diagnostics);
}

TEST(ValidateTest, GlobalEnvironmentObjectNotInAnyAlphabet) {
  const Parsed p = validate_text(replace(kSwarm, "global_env = {g};", "global_env = {g, e, h};"));
  expect_one(p, "object-not-in-alphabet", Severity::warning, 2);
  EXPECT_EQ(text_of(*p.file, with_code(p.diagnostics, "object-not-in-alphabet")[0]->range), "h");
}

// --------------------------------------------------------- impossible program

TEST(ValidateTest, ImpossibleProgramForObjectNobodyProduces) {
  const Parsed p = validate_text(replace(replace(kValid, "A = {a};", "A = {a, b};"), "< a->f >",
                                         "< a->f >,\n    < b->a >"));
  expect_one(p, "impossible-program", Severity::warning, 9);
  const auto& d = *with_code(p.diagnostics, "impossible-program")[0];
  EXPECT_EQ(text_of(*p.file, d.range), "b->a");
  EXPECT_NE(d.message.find("'b'"), std::string::npos) << d.message;
}

TEST(ValidateTest, ImpossibleProgramForObjectMissingFromEnvironment) {
  const Parsed p = validate_text(replace(replace(kValid, "A = {a};", "A = {a, b};"), "< a->f >",
                                         "< a->f >,\n    < e<->b >"));
  expect_one(p, "impossible-program", Severity::warning, 9);
  EXPECT_NE(with_code(p.diagnostics, "impossible-program")[0]->message.find("env"), std::string::npos);
}

TEST(ValidateTest, ImpossibleProgramReportsTheFirstImpossibleRuleOnce) {
  const Parsed p = validate_text(replace(replace(replace(kValid, "A = {a};", "A = {a, b, c};"), "n = 1", "n = 2"),
                                         "ag = ({e}; < e<->a >, < a->f >)",
                                         "ag = ({e, e}; < e<->a, e->e >,\n    < e->e, b->a >, < c->a, b->c >)"));
  const auto found = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(found.size(), 2u) << dump(p.diagnostics);
  EXPECT_EQ(text_of(*p.file, found[0]->range), "b->a");
  EXPECT_EQ(text_of(*p.file, found[1]->range), "c->a");
}

TEST(ValidateTest, ObjectsFlowBetweenAgentsThroughTheEnvironment) {
  // 'producer' makes x and puts it into env; 'consumer' takes it and uses it.
  const Parsed p = validate_text(
      "pi = { A = {x, y}; e = e; f = f; n = 1; env = {}; B = {producer, consumer};\n"
      "  producer = ({e}; < e->x >, < x<->e >);\n"
      "  consumer = ({e}; < e<->x >, < x->y >, < y->e >); }");
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, ObjectOnlyAProgramThatCannotRunWouldBringIsImpossible) {
  // x would come from a program that itself needs the never-present z.
  const Parsed p = validate_text(
      "pi = { A = {x, z}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "  ag = ({e}; < z->x >,\n"
      "  < x->e >); }");
  const auto found = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(found.size(), 2u) << dump(p.diagnostics);
  EXPECT_EQ(found[0]->range.begin.line, 2u);
  EXPECT_EQ(found[1]->range.begin.line, 3u);
}

const std::string kInput =
    "pi = { A = {d, S, B}; e = e; f = f; n = 1; env = {}; B = {sensor};\n"
    "  sensor = ({d}; < d->d >,\n"
    "    < S->d >,\n"
    "    < B->d >); }";

TEST(ValidateTest, ImpossibleProgramWithoutExternalInput) {
  const Parsed p = validate_text(kInput);
  const auto found = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(found.size(), 2u) << dump(p.diagnostics);
  EXPECT_EQ(found[0]->range.begin.line, 3u);
  EXPECT_EQ(found[1]->range.begin.line, 4u);
}

TEST(ValidateTest, ExternalInputCanBringTheObject) {
  ValidateOptions options;
  options.external_inputs.push_back(ExternalInput{"sensor", "d", {"S", "B"}});
  const Parsed p = validate_text(kInput, options);
  EXPECT_EQ(count_code(p.diagnostics, "impossible-program"), 0u) << dump(p.diagnostics);
  // only for the agent it names
  ValidateOptions other;
  other.external_inputs.push_back(ExternalInput{"someone_else", "d", {"S", "B"}});
  EXPECT_EQ(count_code(validate_text(kInput, other).diagnostics, "impossible-program"), 2u);
  // only once the agent can hold the request
  ValidateOptions never;
  never.external_inputs.push_back(ExternalInput{"sensor", "q", {"S", "B"}});
  EXPECT_EQ(count_code(validate_text(kInput, never).diagnostics, "impossible-program"), 2u);
  // only the responses it lists
  ValidateOptions partial;
  partial.external_inputs.push_back(ExternalInput{"sensor", "d", {"S"}});
  const Parsed half = validate_text(kInput, partial);
  ASSERT_EQ(count_code(half.diagnostics, "impossible-program"), 1u) << dump(half.diagnostics);
  EXPECT_EQ(with_code(half.diagnostics, "impossible-program")[0]->range.begin.line, 4u);
}

TEST(ValidateTest, ExternalInputResponseWithWildcard) {
  ValidateOptions options;
  options.external_inputs.push_back(ExternalInput{"sensor", "d", {"S_*"}});
  const Parsed p = validate_text(
      "pi = { A = {d, S_*}; e = e; f = f; n = 1; env = {}; B = {sensor};\n"
      "  sensor = ({d}; < d->d >, < S_3->d >); }",
      options);
  EXPECT_EQ(count_code(p.diagnostics, "impossible-program"), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, LoadUsesTheKilobotInputLayerByDefault) {
  const std::string text =
      "pi = { A = {d_all, S_all, B_all}; e = e; f = f; n = 1; env = {}; B = {msg_distance};\n"
      "  msg_distance = ({d_all}; < d_all->d_all >, < S_all->d_all >, < B_all->d_all >); }";
  const Loaded loaded = load_text(text);
  EXPECT_TRUE(loaded.result.ok());
  EXPECT_EQ(count_code(loaded.result.diagnostics, "impossible-program"), 0u) << dump(loaded.result.diagnostics);
  EXPECT_EQ(count_code(validate_text(text).diagnostics, "impossible-program"), 2u);
  const auto& layer = xpmc::model::kilobot_input_layer();
  ASSERT_FALSE(layer.empty());
  EXPECT_EQ(layer[0].agent, "msg_distance");
}

TEST(ValidateTest, InGlobalEnvCanBringAnything) {
  // Nothing declares x, but messages from other robots may bring it.
  const Parsed p = validate_text(
      "pswarm = { C = {p}; p = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "  ag = ({e}; < e<I=>x >, < x->e >); }; }");
  EXPECT_EQ(count_code(p.diagnostics, "impossible-program"), 0u) << dump(p.diagnostics);
}

TEST(ValidateTest, GlobalEnvDoesNotBringWhatNobodyPutsThere) {
  const Parsed p = validate_text(
      "pswarm = { global_env = {}; C = {p}; p = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag};\n"
      "  ag = ({e}; < e<=>x >,\n"
      "  < x->e >); }; }");
  const auto found = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(found.size(), 2u) << dump(p.diagnostics);
  EXPECT_EQ(found[0]->range.begin.line, 2u);
  EXPECT_EQ(found[1]->range.begin.line, 3u);
  // global_env is shared: another colony may put x there
  const Parsed shared = validate_text(
      "pswarm = { global_env = {}; C = {p, q};\n"
      "  p = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag}; ag = ({e}; < e<=>x >, < x->e >); };\n"
      "  q = { A = {x}; e = e; f = f; n = 1; env = {}; B = {ag}; ag = ({e}; < e->x >, < x<=>e >); }; }");
  EXPECT_EQ(count_code(shared.diagnostics, "impossible-program"), 0u) << dump(shared.diagnostics);
}

TEST(ValidateTest, CheckingRuleWhoseAlternativeCanFire) {
  const Parsed p = validate_text(replace(replace(kValid, "A = {a};", "A = {a, b};"), "< a->f >",
                                         "< a->f >, < b->a / e->e >"));
  EXPECT_EQ(count_code(p.diagnostics, "impossible-program"), 0u) << dump(p.diagnostics);
  // the alternative fires on its own: a swap with an absent object is no help
  const Parsed swap = validate_text(replace(replace(kValid, "A = {a};", "A = {a, b};"), "< a->f >",
                                            "< a->f >, < e<->b / e<->a >"));
  EXPECT_EQ(count_code(swap.diagnostics, "impossible-program"), 0u) << dump(swap.diagnostics);
}

TEST(ValidateTest, CheckingRuleWithNeitherSideAbleToFire) {
  const Parsed p = validate_text(replace(replace(kValid, "A = {a};", "A = {a, b, c};"), "< a->f >",
                                         "< a->f >,\n    < b->a / c->a >"));
  expect_one(p, "impossible-program", Severity::warning, 9);
  const auto& d = *with_code(p.diagnostics, "impossible-program")[0];
  EXPECT_EQ(text_of(*p.file, d.range), "b->a / c->a");
  EXPECT_NE(d.message.find("'b'"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("'c'"), std::string::npos) << d.message;
}

TEST(ValidateTest, ElementaryObjectIsAlwaysInTheEnvironment) {
  const Parsed p = validate_text(
      "pi = { A = {}; e = e; f = f; n = 1; env = {}; B = {ag}; ag = ({e}; < e<->e >); }");
  EXPECT_EQ(p.diagnostics.all().size(), 0u) << dump(p.diagnostics);
}

// Issue 20, item 14: the flow analysis wakes only the programs that wait
// for a name where it arrives, and wildcards by their shape. What it finds
// stays what it was.
TEST(ValidateTest, Item14_WildcardsStillFlowByShapeBetweenAgents) {
  // `giver` puts S_%id (a wildcard) into env; `taker` waits there for S_3
  // (exact) and, after it, `other` for B_* (a wildcard) that nobody puts
  const Parsed p = validate_text(
      "pi = { A = {t, S_*, B_*}; e = e; f = f; n = 1; env = {}; B = {giver, taker, other};\n"
      "  giver = ({e}; < e->S_%id >, < S_%id<->e >);\n"
      "  taker = ({e}; < e<->S_3 >, < S_3->t >);\n"
      "  other = ({e}; < e<->B_* >); }");
  const auto impossible = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(impossible.size(), 1u) << dump(p.diagnostics);
  EXPECT_EQ(impossible[0]->range.begin.line, 4u);
  EXPECT_NE(impossible[0]->message.find("'B_*' can never be in env"), std::string::npos) << impossible[0]->message;
}

TEST(ValidateTest, Item14_AnObjectArrivingInOneAgentDoesNotWakeAnother) {
  // both agents wait for x in themselves; only `a` ever holds it
  const Parsed p = validate_text(
      "pi = { A = {x}; e = e; f = f; n = 1; env = {}; B = {a, b};\n"
      "  a = ({e}; < e->x >, < x->e >);\n"
      "  b = ({e}; < e->e >, < x->e >); }");
  const auto impossible = with_code(p.diagnostics, "impossible-program");
  ASSERT_EQ(impossible.size(), 1u) << dump(p.diagnostics);
  EXPECT_EQ(impossible[0]->range.begin.line, 3u);
  EXPECT_NE(impossible[0]->message.find("agent 'b' can never hold 'x'"), std::string::npos) << impossible[0]->message;
}

}  // namespace
