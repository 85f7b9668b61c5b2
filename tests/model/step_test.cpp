// One step of a colony or P swarm (semantics.md sections 4-6): traces of the
// deterministic corpus models computed by hand, every rule kind, the Lulu
// quirks set against mode formal, and the weighted random choice. Every
// expectation below was worked out from semantics.md, not from the code.
#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "model_testing.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/step.hpp"

namespace {

using namespace xpmc::model;
namespace xt = xpmc::testing;

// ---------------------------------------------------------------------------
// Building a runnable model from text, and reading configurations by name.

struct Built {
  xt::Loaded loaded;
  std::unique_ptr<Model> expanded;
  std::unique_ptr<CompiledModel> compiled;
  const CompiledModel& m() const { return *compiled; }
};

std::unique_ptr<Built> build(std::string text, const ExpandOptions& options = {}) {
  auto b = std::make_unique<Built>();
  b->loaded = xt::load_text(std::move(text));
  if (!b->loaded.result.ok()) {
    ADD_FAILURE() << "does not load:\n" << xt::dump(b->loaded.result.diagnostics);
    return nullptr;
  }
  Diagnostics d;
  auto expanded = expand(*b->loaded.result.model, options, d);
  if (!expanded) {
    ADD_FAILURE() << "does not expand:\n" << xt::dump(d);
    return nullptr;
  }
  b->expanded = std::make_unique<Model>(std::move(*expanded));
  auto compiled = CompiledModel::compile(*b->expanded, d);
  if (!compiled) {
    ADD_FAILURE() << "does not compile:\n" << xt::dump(d);
    return nullptr;
  }
  b->compiled = std::make_unique<CompiledModel>(std::move(*compiled));
  return b;
}

std::unique_ptr<Built> build_corpus(const std::string& stem) {
  return build(xt::read_text(xt::corpus_dir() / (stem + ".lulu")));
}

std::string counts_text(const std::map<std::string, std::uint32_t>& counts) {
  std::string out;
  for (const auto& [name, n] : counts) {
    if (!out.empty()) out += ' ';
    out += name;
    if (n != 1) out += "*" + std::to_string(n);
  }
  return out;
}

// A configuration as names and counts, sorted by name, independent of the
// object ids: `col.agent{objects} col.env{objects}` per colony in the order
// of C, then for a swarm `global{} in{} out{}`, then `col(halted)` for each
// halted flag and ` !error` for an error state. Everything stored is shown,
// so an `e` counted in an environment would show as well.
std::string state(const CompiledModel& m, const Configuration& c) {
  std::string out;
  auto sep = [&] {
    if (!out.empty()) out += ' ';
  };
  auto env_counts = [&](EnvId env) {
    std::map<std::string, std::uint32_t> counts;
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (const auto n = c.words[m.env_word(env, o)]; n != 0) counts[m.objects()[o]] = n;
    }
    return counts_text(counts);
  };
  for (const auto& col : m.colonies()) {
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
      const auto& agent = m.agents()[a];
      std::map<std::string, std::uint32_t> counts;
      for (std::uint32_t s = 0; s < agent.capacity; ++s) ++counts[m.objects().at(c.words[agent.first_slot + s])];
      sep();
      out += col.name + "." + agent.name + "{" + counts_text(counts) + "}";
    }
    sep();
    out += col.name + ".env{" + env_counts(col.env) + "}";
  }
  if (m.kind() == ModelKind::swarm) {
    out += " global{" + env_counts(m.global_env()) + "} in{" + env_counts(m.in_global_env()) + "} out{" +
           env_counts(m.out_global_env()) + "}";
  }
  for (std::uint32_t ci = 0; ci < m.colonies().size(); ++ci) {
    if (c.words[m.halted_word(ci)] != 0) out += " " + m.colonies()[ci].name + "(halted)";
  }
  if (c.words[m.status_word()] == static_cast<std::uint32_t>(RunStatus::error)) out += " !error";
  return out;
}

// One entry per agent: `-` when idle, else the 1-based program number and a
// `/r` for every rule r (1-based) that ran its checking rule's alternative.
std::string choices(std::span<const AgentChoice> choice) {
  std::string out;
  for (const auto& c : choice) {
    if (!out.empty()) out += ' ';
    if (c.program < 0) {
      out += '-';
      continue;
    }
    out += std::to_string(c.program + 1);
    for (unsigned r = 0; r < 64; ++r) {
      if ((c.alternatives >> r) & 1) out += "/" + std::to_string(r + 1);
    }
  }
  return out;
}

std::uint32_t agent_index(const CompiledModel& m, const std::string& name) {
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    if (m.agents()[a].name == name) return a;
  }
  ADD_FAILURE() << "no agent " << name;
  return 0;
}

ObjectId object(const CompiledModel& m, const std::string& name) {
  const auto o = m.find_object(name);
  if (!o) ADD_FAILURE() << "no object " << name;
  return o.value_or(0);
}

// The successors of `from` as state text -> probability.
std::map<std::string, double> distribution(Stepper& stepper, const Configuration& from) {
  std::map<std::string, double> out;
  if (stepper.enumerate(from) != StepStatus::finished) return out;
  for (const auto& s : stepper.successors()) {
    const std::string key = state(stepper.model(), s.configuration());
    EXPECT_EQ(out.count(key), 0u) << "successor listed twice: " << key;
    EXPECT_EQ(s.status == StepStatus::error, key.ends_with("!error")) << key;
    out[key] += s.probability;
  }
  return out;
}

void expect_distribution(const std::map<std::string, double>& actual, const std::map<std::string, double>& expected) {
  std::string a, e;
  for (const auto& [k, p] : actual) a += "  " + std::to_string(p) + "  " + k + "\n";
  for (const auto& [k, p] : expected) e += "  " + std::to_string(p) + "  " + k + "\n";
  ASSERT_EQ(actual.size(), expected.size()) << "actual:\n" << a << "expected:\n" << e;
  for (const auto& [k, p] : expected) {
    const auto it = actual.find(k);
    ASSERT_NE(it, actual.end()) << "missing successor " << k << "\nactual:\n" << a;
    EXPECT_NEAR(it->second, p, 1e-12) << k;
  }
}

// ---------------------------------------------------------------------------
// Deterministic traces.

struct TraceStep {
  std::string choice;  // as choices() writes it
  std::string state;   // as state() writes it
};

// From the initial configuration, each step must have exactly one successor
// (probability 1) with the given choice and configuration, random_step must
// agree with it, and after the last step the configuration must be halted.
void expect_trace(const CompiledModel& m, Mode mode, const std::string& initial, const std::vector<TraceStep>& steps) {
  Stepper stepper(m, mode);
  Configuration current = m.initial();
  ASSERT_EQ(state(m, current), initial);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i + 1) + " in mode " + std::string(to_string(mode)));
    ASSERT_EQ(stepper.enumerate(current), StepStatus::finished);
    ASSERT_EQ(stepper.successors().size(), 1u);
    const Successor& s = stepper.successors()[0];
    EXPECT_EQ(s.status, StepStatus::finished);
    EXPECT_DOUBLE_EQ(s.probability, 1.0);
    EXPECT_EQ(choices(s.choice), steps[i].choice);
    EXPECT_EQ(state(m, s.configuration()), steps[i].state);
    const Configuration expected = s.configuration();

    Random random(1000 + i);
    Configuration to;
    std::vector<AgentChoice> choice;
    StepError error;
    EXPECT_EQ(stepper.random_step(current, random, to, choice, error), StepStatus::finished);
    EXPECT_EQ(choices(choice), steps[i].choice);
    EXPECT_EQ(to, expected);
    current = expected;
  }
  SCOPED_TRACE("after the last step");
  EXPECT_EQ(stepper.enumerate(current), StepStatus::halted);
  EXPECT_TRUE(stepper.successors().empty());
  Random random(1);
  Configuration to;
  std::vector<AgentChoice> choice;
  StepError error;
  EXPECT_EQ(stepper.random_step(current, random, to, choice, error), StepStatus::halted);
  EXPECT_EQ(to, current);
  for (const auto& c : choice) EXPECT_EQ(c.program, -1);
}

// < e->f, e<->l_p >, < l_p->e, f<->e > on env {f, f, f, l_p}: program 1 takes
// l_p (e is never counted into env), program 2 gives an f back, then l_p is
// gone and nothing applies.
TEST(StepCorpusTrace, Increment) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim__input_ag_increment");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "pi.AG_1{f l_p} pi.env{f*3}"},
      {"2", "pi.AG_1{e*2} pi.env{f*4}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) expect_trace(b->m(), mode, "pi.AG_1{e*2} pi.env{f*3 l_p}", steps);
}

// Program 2's checking rule e<->f / e<->e runs e<->f while f is in env.
TEST(StepCorpusTrace, Decrement) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim__input_ag_decrement");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "pi.AG_1{e l_m} pi.env{f*3}"},
      {"2", "pi.AG_1{f l_p} pi.env{f*2}"},
      {"3", "pi.AG_1{e*2} pi.env{f*2 l_p}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) expect_trace(b->m(), mode, "pi.AG_1{e*2} pi.env{f*3 l_m}", steps);
}

// No f in env: program 2 takes the alternative e<->e of its second rule, so
// the agent goes on with l_p -> l_z and gives l_z to env; then it halts.
TEST(StepCorpusTrace, DecrementFail) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim_c__pcol_decrement_fail");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "pi.AG_1{e l_m} pi.env{}"},
      {"2/2", "pi.AG_1{e l_p} pi.env{}"},
      {"4", "pi.AG_1{e l_z} pi.env{}"},
      {"5", "pi.AG_1{e*2} pi.env{l_z}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) expect_trace(b->m(), mode, "pi.AG_1{e*2} pi.env{l_m}", steps);
}

// The two colonies run side by side; pi_plus has nothing to do at step 3, so
// in mode lulu it is marked halted (and skipped from then on) while pi_minus
// runs its last program; at step 4 both are done.
TEST(StepCorpusTrace, Pswarm) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim__input_pswarm");
  ASSERT_TRUE(b);
  const std::string g = " global{} in{} out{}";
  const std::string initial = "pi_plus.AG_1{e*2} pi_plus.env{f*3 l_p} pi_minus.AG_1{e*2} pi_minus.env{f*3 l_m}" + g;
  const std::string s1 = "pi_plus.AG_1{f l_p} pi_plus.env{f*3} pi_minus.AG_1{e l_m} pi_minus.env{f*3}" + g;
  const std::string s2 = "pi_plus.AG_1{e*2} pi_plus.env{f*4} pi_minus.AG_1{f l_p} pi_minus.env{f*2}" + g;
  const std::string s3 = "pi_plus.AG_1{e*2} pi_plus.env{f*4} pi_minus.AG_1{e*2} pi_minus.env{f*2 l_p}" + g;
  expect_trace(b->m(), Mode::lulu, initial, {{"1 1", s1}, {"2 2", s2}, {"- 3", s3 + " pi_plus(halted)"}});
  expect_trace(b->m(), Mode::formal, initial, {{"1 1", s1}, {"2 2", s2}, {"- 3", s3}});
}

// The same swarm with a global environment nobody touches.
TEST(StepCorpusTrace, PswarmWithGlobalEnv) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim__input_pswarm_with_global_env");
  ASSERT_TRUE(b);
  const std::string g = " global{c f*2} in{} out{}";
  const std::string initial = "pi_plus.AG_1{e*2} pi_plus.env{f*3 l_p} pi_minus.AG_1{e*2} pi_minus.env{f*3 l_m}" + g;
  const std::string s1 = "pi_plus.AG_1{f l_p} pi_plus.env{f*3} pi_minus.AG_1{e l_m} pi_minus.env{f*3}" + g;
  const std::string s2 = "pi_plus.AG_1{e*2} pi_plus.env{f*4} pi_minus.AG_1{f l_p} pi_minus.env{f*2}" + g;
  const std::string s3 = "pi_plus.AG_1{e*2} pi_plus.env{f*4} pi_minus.AG_1{e*2} pi_minus.env{f*2 l_p}" + g;
  expect_trace(b->m(), Mode::lulu, initial, {{"1 1", s1}, {"2 2", s2}, {"- 3", s3 + " pi_plus(halted)"}});
  expect_trace(b->m(), Mode::formal, initial, {{"1 1", s1}, {"2 2", s2}, {"- 3", s3}});
}

// <I=> exchanges with in_global_env only; the colony env keeps its l_p.
TEST(StepCorpusTrace, InGlobalEnvXpPlus) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim_c__input_pswarm_in_global_env_xp_plus");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "xp_plus.AG_1{f l_p} xp_plus.env{f*3 l_p} global{} in{f} out{}"},
      {"2", "xp_plus.AG_1{e*2} xp_plus.env{f*3 l_p} global{} in{f*2} out{}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    expect_trace(b->m(), mode, "xp_plus.AG_1{e*2} xp_plus.env{f*3 l_p} global{} in{f l_p} out{}", steps);
  }
}

// <=O> exchanges with out_global_env only.
TEST(StepCorpusTrace, OutGlobalEnvXpPlus) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim_c__input_pswarm_out_global_env_xp_plus");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "xp_plus.AG_1{f l_p} xp_plus.env{f*3 l_p} global{} in{} out{f}"},
      {"2", "xp_plus.AG_1{e*2} xp_plus.env{f*3 l_p} global{} in{} out{f*2}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    expect_trace(b->m(), mode, "xp_plus.AG_1{e*2} xp_plus.env{f*3 l_p} global{} in{} out{f l_p}", steps);
  }
}

// No f in in_global_env: program 2 takes its alternative e<->e (colony env),
// then l_p -> l_z by evolution, and l_z goes to in_global_env.
TEST(StepCorpusTrace, PswarmInDecrementFail) {
  XPMC_REQUIRE_CORPUS();
  auto b = build_corpus("lulu_pcol_sim_c__pswarm_in_decrement_fail");
  ASSERT_TRUE(b);
  const std::vector<TraceStep> steps{
      {"1", "xp_minus.AG_1{e l_m} xp_minus.env{} global{} in{} out{}"},
      {"2/2", "xp_minus.AG_1{e l_p} xp_minus.env{} global{} in{} out{}"},
      {"4", "xp_minus.AG_1{e l_z} xp_minus.env{} global{} in{} out{}"},
      {"5", "xp_minus.AG_1{e*2} xp_minus.env{} global{} in{l_z} out{}"},
  };
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    expect_trace(b->m(), mode, "xp_minus.AG_1{e*2} xp_minus.env{} global{} in{l_m} out{}", steps);
  }
}

// ---------------------------------------------------------------------------
// Rule kinds, one step each.

// The single successor of the initial configuration (mode lulu and formal
// agree for a single agent), as state text; "halted" when there is none.
std::string one_step(const CompiledModel& m, Mode mode, const Configuration& from) {
  Stepper stepper(m, mode);
  const StepStatus status = stepper.enumerate(from);
  if (status == StepStatus::halted) return "halted";
  if (status != StepStatus::finished) return std::string(to_string(status));
  EXPECT_EQ(stepper.successors().size(), 1u);
  EXPECT_DOUBLE_EQ(stepper.successors()[0].probability, 1.0);
  return state(m, stepper.successors()[0].configuration());
}

void expect_one_step(const std::string& text, const std::string& initial, const std::string& next) {
  auto b = build(text);
  ASSERT_TRUE(b);
  ASSERT_EQ(state(b->m(), b->m().initial()), initial);
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    EXPECT_EQ(one_step(b->m(), mode, b->m().initial()), next) << "mode " << to_string(mode);
  }
}

TEST(StepRules, EvolutionChangesOnlyTheAgent) {
  // Rules of a program run in order: a->b frees the slot e->a then fills.
  expect_one_step("pi = { A = {a, b}; e = e; f = f; n = 2; env = {a}; B = {x};\n"
                  "  x = ({a, e}; < a->b, e->a >); }",
                  "pi.x{a e} pi.env{a}", "pi.x{a b} pi.env{a}");
  // An evolution of e into e changes nothing but is a step.
  expect_one_step("pi = { A = {a}; e = e; f = f; n = 1; env = {}; B = {x}; x = ({e}; < e->e >); }", "pi.x{e} pi.env{}",
                  "pi.x{e} pi.env{}");
}

TEST(StepRules, CommunicationSwapsWithTheColonyEnv) {
  // e listed in env is not counted there; a goes out, b comes in.
  expect_one_step("pi = { A = {a, b}; e = e; f = f; n = 2; env = {b, e, e}; B = {x};\n"
                  "  x = ({a, e}; < a<->b, e<->e >); }",
                  "pi.x{a e} pi.env{b}", "pi.x{b e} pi.env{a}");
  // Taking b for an e: b leaves env, the e given does not enter it.
  expect_one_step("pi = { A = {b}; e = e; f = f; n = 2; env = {b}; B = {x};\n"
                  "  x = ({e, e}; < e<->b, e<->e >); }",
                  "pi.x{e*2} pi.env{b}", "pi.x{b e} pi.env{}");
  // Taking e from an env without any: always possible, env gains a and b only.
  expect_one_step("pi = { A = {a, b}; e = e; f = f; n = 2; env = {}; B = {x};\n"
                  "  x = ({a, b}; < a<->e, b<->e >); }",
                  "pi.x{a b} pi.env{}", "pi.x{e*2} pi.env{a b}");
}

TEST(StepRules, CommunicationNeedsItsObjectInTheColonyEnv) {
  // b is in the global environment, not in the colony's: not applicable.
  expect_one_step("pswarm = { global_env = {b}; C = {pi};\n"
                  "  pi = { A = {a, b}; e = e; f = f; n = 1; env = {}; B = {x}; x = ({a}; < a<->b >); }; }",
                  "pi.x{a} pi.env{} global{b} in{} out{}", "halted");
}

TEST(StepRules, ExteroceptiveSwapsWithGlobalEnv) {
  expect_one_step("pswarm = { global_env = {g}; in_global_env = {g}; out_global_env = {g}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<=>g >); }; }",
                  "pi.x{a} pi.env{g} global{g} in{g} out{g}", "pi.x{g} pi.env{g} global{a} in{g} out{g}");
  // g only in the colony env: an exteroceptive rule does not see it.
  expect_one_step("pswarm = { global_env = {}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<=>g >); }; }",
                  "pi.x{a} pi.env{g} global{} in{} out{}", "halted");
}

TEST(StepRules, InExteroceptiveSwapsWithInGlobalEnv) {
  expect_one_step("pswarm = { global_env = {g}; in_global_env = {g}; out_global_env = {g}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<I=>g >); }; }",
                  "pi.x{a} pi.env{g} global{g} in{g} out{g}", "pi.x{g} pi.env{g} global{g} in{a} out{g}");
  expect_one_step("pswarm = { global_env = {g}; in_global_env = {}; out_global_env = {g}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<I=>g >); }; }",
                  "pi.x{a} pi.env{g} global{g} in{} out{g}", "halted");
}

TEST(StepRules, OutExteroceptiveSwapsWithOutGlobalEnv) {
  expect_one_step("pswarm = { global_env = {g}; in_global_env = {g}; out_global_env = {g}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<=O>g >); }; }",
                  "pi.x{a} pi.env{g} global{g} in{g} out{g}", "pi.x{g} pi.env{g} global{g} in{g} out{a}");
  expect_one_step("pswarm = { global_env = {g}; in_global_env = {g}; out_global_env = {}; C = {pi};\n"
                  "  pi = { A = {a, g}; e = e; f = f; n = 1; env = {g}; B = {x}; x = ({a}; < a<=O>g >); }; }",
                  "pi.x{a} pi.env{g} global{g} in{g} out{}", "halted");
}

// e is never counted in the global environments either: giving e adds
// nothing, taking e takes nothing, and it can be taken again and again.
TEST(StepRules, ElementaryObjectInEveryEnvironment) {
  auto b = build(
      "pswarm = { global_env = {e, e}; in_global_env = {e}; out_global_env = {}; C = {pi};\n"
      "  pi = { A = {a, b, c, d}; e = e; f = f; n = 4; env = {e}; B = {x};\n"
      "    x = ({a, b, c, d}; < a<=>e, b<I=>e, c<=O>e, d<->e >, < e<=>a, e<I=>b, e<=O>c, e<->d >); }; }");
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  const ObjectId e = object(m, "e");
  for (EnvId env = 0; env < m.environment_count(); ++env) EXPECT_EQ(m.initial().words[m.env_word(env, e)], 0u);
  EXPECT_EQ(state(m, m.initial()), "pi.x{a b c d} pi.env{} global{} in{} out{}");
  Stepper stepper(m, Mode::lulu);
  ASSERT_EQ(stepper.enumerate(m.initial()), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  const Configuration s1 = stepper.successors()[0].configuration();
  EXPECT_EQ(state(m, s1), "pi.x{e*4} pi.env{d} global{a} in{b} out{c}");
  ASSERT_EQ(stepper.enumerate(s1), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  const Configuration s2 = stepper.successors()[0].configuration();
  EXPECT_EQ(state(m, s2), "pi.x{a b c d} pi.env{} global{} in{} out{}");
  EXPECT_EQ(s2, m.initial());
}

// A colony may declare another object as its e: that one is then never
// counted in the colony env, always there to take, and the name "e" is
// nothing special.
TEST(StepRules, DeclaredElementaryObject) {
  auto b = build("pi = { A = {a, z}; e = z; f = f; n = 2; env = {z, a, z}; B = {x};\n"
                 "  x = ({a, z}; < z<->a, a->a >, < a<->z, a<->z >); }");
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  EXPECT_EQ(m.colonies()[0].e, object(m, "z"));
  EXPECT_EQ(m.elementary_of(m.colonies()[0].env), object(m, "z"));
  // Step 1: z<->a takes the a and gives nothing back; program 2 needs a twice.
  // Step 2: both a go to env, two z come from it, which stays without z.
  // Then program 1 lacks its a, program 2 its two a.
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    expect_trace(m, mode, "pi.x{a z} pi.env{a}", {{"1", "pi.x{a*2} pi.env{}"}, {"2", "pi.x{z*2} pi.env{a*2}"}});
  }
}

// Two agents taking e from the same env in one step never collide.
TEST(StepRules, TakingElementaryNeverRunsOut) {
  auto b = build("pi = { A = {a}; e = e; f = f; n = 1; env = {}; B = {x, y};\n"
                 "  x = ({a}; < a<->e >); y = ({a}; < a<->e >); }");
  ASSERT_TRUE(b);
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    Stepper stepper(b->m(), mode);
    expect_distribution(distribution(stepper, b->m().initial()), {{"pi.x{e} pi.y{e} pi.env{a*2}", 1.0}});
  }
}

// Step 3 of applicability: the selected left sides with multiplicity must
// fit the agent, the right sides per environment must fit that environment.
TEST(StepRules, AggregateRequirements) {
  expect_one_step("pi = { A = {a, b, x}; e = e; f = f; n = 2; env = {x}; B = {ag};\n"
                  "  ag = ({a, b}; < a<->x, b<->x >); }",
                  "pi.ag{a b} pi.env{x}", "halted");
  expect_one_step("pi = { A = {a, b, x}; e = e; f = f; n = 2; env = {x, x}; B = {ag};\n"
                  "  ag = ({a, b}; < a<->x, b<->x >); }",
                  "pi.ag{a b} pi.env{x*2}", "pi.ag{x*2} pi.env{a b}");
  expect_one_step("pi = { A = {a, b, c, d}; e = e; f = f; n = 2; env = {}; B = {ag};\n"
                  "  ag = ({a, d}; < a->b, a->c >); }",
                  "pi.ag{a d} pi.env{}", "halted");
  expect_one_step("pi = { A = {a, b, c}; e = e; f = f; n = 2; env = {}; B = {ag};\n"
                  "  ag = ({a, a}; < a->b, a->c >); }",
                  "pi.ag{a*2} pi.env{}", "pi.ag{b c} pi.env{}");
}

// ---------------------------------------------------------------------------
// Checking rules, and the Lulu quirk (semantics.md 4, quirk a).

std::string checking_model(const std::string& agent_objects, const std::string& env, const std::string& rule) {
  return "pi = { A = {a, b, c, d, x, y, z}; e = e; f = f; n = 1; env = {" + env + "}; B = {ag};\n  ag = ({" +
         agent_objects + "}; < " + rule + " >); }";
}

std::string step_in(const std::string& text, Mode mode) {
  auto b = build(text);
  if (!b) return "build failed";
  return one_step(b->m(), mode, b->m().initial());
}

TEST(StepChecking, QuirkEvolutionFirstRuleWithItsObjectMissing) {
  // lhs1 a is not in the agent, lhs2 b is; r1 is not a swap: lulu selects r1
  // and the program fails the aggregate check; formal runs r2.
  const auto text = checking_model("b", "", "a->c / b->d");
  EXPECT_EQ(step_in(text, Mode::lulu), "halted");
  EXPECT_EQ(step_in(text, Mode::formal), "pi.ag{d} pi.env{}");
}

TEST(StepChecking, QuirkSwapFirstRuleWithItsObjectPresentInEnv) {
  // r1 is a swap whose rhs x is present, but lhs1 a is missing: lulu keeps r1.
  const auto text = checking_model("b", "x", "a<->x / b->d");
  EXPECT_EQ(step_in(text, Mode::lulu), "halted");
  EXPECT_EQ(step_in(text, Mode::formal), "pi.ag{d} pi.env{x}");
}

TEST(StepChecking, SwapFirstRuleWithItsObjectAbsentSelectsTheAlternative) {
  // r1's rhs y is absent: both modes run r2 (in lulu even though lhs1 is present).
  for (const auto& agent : {"a", "b"}) {
    SCOPED_TRACE(agent);
    const auto text = checking_model(agent, "x", std::string("a<->y / ") + agent + "->d");
    EXPECT_EQ(step_in(text, Mode::lulu), "pi.ag{d} pi.env{x}");
    EXPECT_EQ(step_in(text, Mode::formal), "pi.ag{d} pi.env{x}");
  }
  // The selected alternative is recorded in the choice.
  auto b = build(checking_model("a", "x", "a<->y / a<->x"));
  ASSERT_TRUE(b);
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    Stepper stepper(b->m(), mode);
    ASSERT_EQ(stepper.enumerate(b->m().initial()), StepStatus::finished);
    ASSERT_EQ(stepper.successors().size(), 1u);
    EXPECT_EQ(choices(stepper.successors()[0].choice), "1/1");
    EXPECT_EQ(state(b->m(), stepper.successors()[0].configuration()), "pi.ag{x} pi.env{a}");
  }
}

TEST(StepChecking, FirstRuleAppliesInBothModes) {
  const auto text = checking_model("a", "x", "a<->x / a->d");
  EXPECT_EQ(step_in(text, Mode::lulu), "pi.ag{x} pi.env{a}");
  EXPECT_EQ(step_in(text, Mode::formal), "pi.ag{x} pi.env{a}");
}

TEST(StepChecking, NotApplicable) {
  // Neither left side in the agent.
  for (Mode mode : {Mode::lulu, Mode::formal}) EXPECT_EQ(step_in(checking_model("b", "", "a->c / c->d"), mode), "halted");
  // Both swaps without their right side.
  for (Mode mode : {Mode::lulu, Mode::formal}) EXPECT_EQ(step_in(checking_model("b", "", "b<->y / b<->z"), mode), "halted");
  // r1 a swap without its rhs, r2 selected but its lhs is missing.
  for (Mode mode : {Mode::lulu, Mode::formal}) EXPECT_EQ(step_in(checking_model("a", "", "a<->y / c->d"), mode), "halted");
}

// The alternative is selected on the snapshot; when the selected rule then
// fails at execution, the step errs: it is never re-selected.
TEST(StepChecking, AlternativeIsNotReselectedAtExecution) {
  auto b = build("pi = { A = {a, d, x}; e = e; f = f; n = 1; env = {x}; B = {p, q};\n"
                 "  p = ({a}; < a<->x >); q = ({a}; < a<->x / a->d >); }");
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  ASSERT_EQ(stepper.enumerate(m.initial()), StepStatus::finished);
  ASSERT_EQ(stepper.successors().size(), 1u);
  const Successor& s = stepper.successors()[0];
  EXPECT_EQ(s.status, StepStatus::error);
  EXPECT_DOUBLE_EQ(s.probability, 1.0);
  EXPECT_EQ(choices(s.choice), "1 1");
  EXPECT_EQ(state(m, s.configuration()), "pi.p{a} pi.q{a} pi.env{x} !error");
  EXPECT_EQ(s.error.agent, agent_index(m, "q"));
  EXPECT_EQ(s.error.program, 0u);
  EXPECT_EQ(s.error.rule, 0u);
  EXPECT_EQ(s.error.object, object(m, "x"));
  EXPECT_EQ(s.error.env, m.colonies()[0].env);
  EXPECT_FALSE(s.error.in_agent);
}

// ---------------------------------------------------------------------------
// Two agents racing for one environment object (quirk b), duplicate
// programs, merged successors, agent order of B.

// B = {Y, X} while X is defined first: Y runs first (order of B). Y has
// < a<->x > twice and < a->a >; X has < a<->x > and < a->a >.
const char* const kRace =
    "pi = { A = {a, x}; e = e; f = f; n = 1; env = {x}; B = {Y, X};\n"
    "  X = ({a}; < a<->x >, < a->a >);\n"
    "  Y = ({a}; < a<->x >, < a<->x >, < a->a >); }";

TEST(StepRace, LuluGivesAnErrorSuccessor) {
  auto b = build(kRace);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  ASSERT_EQ(m.agents()[0].name, "Y");
  ASSERT_EQ(m.agents()[1].name, "X");
  Stepper stepper(m, Mode::lulu);
  // Y takes x with 2/3, X tries with 1/2: both with 1/3, and X (after Y in B)
  // finds x gone. Y's two copies of < a<->x > give one successor each time.
  expect_distribution(distribution(stepper, m.initial()), {
                                                               {"pi.Y{a} pi.X{a} pi.env{x} !error", 1.0 / 3},
                                                               {"pi.Y{x} pi.X{a} pi.env{a}", 1.0 / 3},
                                                               {"pi.Y{a} pi.X{x} pi.env{a}", 1.0 / 6},
                                                               {"pi.Y{a} pi.X{a} pi.env{x}", 1.0 / 6},
                                                           });
  ASSERT_EQ(stepper.enumerate(m.initial()), StepStatus::finished);
  bool seen = false;
  for (const auto& s : stepper.successors()) {
    if (s.status != StepStatus::error) continue;
    seen = true;
    // The pre-step configuration, marked error.
    Configuration expected = m.initial();
    expected.words[m.status_word()] = static_cast<std::uint32_t>(RunStatus::error);
    EXPECT_EQ(s.configuration(), expected);
    EXPECT_EQ(s.error.agent, agent_index(m, "X"));
    EXPECT_EQ(s.error.program, 0u);
    EXPECT_EQ(s.error.rule, 0u);
    EXPECT_EQ(s.error.object, object(m, "x"));
    EXPECT_EQ(s.error.env, m.colonies()[0].env);
    EXPECT_FALSE(s.error.in_agent);
    // A choice that leads there: Y takes x (program 1 or 2), X program 1.
    ASSERT_EQ(s.choice.size(), 2u);
    EXPECT_TRUE(s.choice[0].program == 0 || s.choice[0].program == 1) << choices(s.choice);
    EXPECT_EQ(s.choice[1].program, 0) << choices(s.choice);
  }
  EXPECT_TRUE(seen);
}

TEST(StepRace, RandomStepReachesTheErrorWithItsProbability) {
  auto b = build(kRace);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  Random random(2024);
  Configuration to;
  std::vector<AgentChoice> choice;
  StepError error;
  int errors = 0;
  const int n = 30000;
  for (int i = 0; i < n; ++i) {
    if (stepper.random_step(m.initial(), random, to, choice, error) != StepStatus::error) continue;
    ++errors;
    EXPECT_EQ(state(m, to), "pi.Y{a} pi.X{a} pi.env{x} !error");
    EXPECT_EQ(error.agent, agent_index(m, "X"));
    EXPECT_EQ(error.object, object(m, "x"));
    EXPECT_EQ(choice[1].program, 0);
    if (::testing::Test::HasFailure()) break;
  }
  // 1/3 of 30000; the standard deviation is about 82.
  EXPECT_NEAR(errors, n / 3, 500);
}

TEST(StepRace, FormalGivesOnlyMaximalChoices) {
  auto b = build(kRace);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::formal);
  // Maximal sets that fit env {x}: (Y1, X2), (Y2, X2), (Y3, X1), (Y3, X2):
  // a quarter each; the first two give the same configuration. No set leaves
  // an agent idle (each could still run < a->a >), and none errs.
  expect_distribution(distribution(stepper, m.initial()), {
                                                               {"pi.Y{x} pi.X{a} pi.env{a}", 0.5},
                                                               {"pi.Y{a} pi.X{x} pi.env{a}", 0.25},
                                                               {"pi.Y{a} pi.X{a} pi.env{x}", 0.25},
                                                           });
  Random random(5);
  Configuration to;
  std::vector<AgentChoice> choice;
  StepError error;
  for (int i = 0; i < 2000; ++i) {
    ASSERT_EQ(stepper.random_step(m.initial(), random, to, choice, error), StepStatus::finished);
    ASSERT_NE(choice[0].program, -1);
    ASSERT_NE(choice[1].program, -1);
    // X takes x only when Y runs < a->a >.
    ASSERT_FALSE(choice[0].program != 2 && choice[1].program == 0) << choices(choice);
  }
}

// Two colonies racing for a global object never err in mode lulu: the
// second colony chooses on the global environment as the first left it.
TEST(StepRace, SecondColonySeesTheGlobalEnvironmentAsChanged) {
  auto b = build(
      "pswarm = { global_env = {g}; C = {p, q};\n"
      "  p = { A = {a, g}; e = e; f = f; n = 1; env = {}; B = {P}; P = ({a}; < a<=>g >, < a->a >); };\n"
      "  q = { A = {a, g}; e = e; f = f; n = 1; env = {}; B = {Q}; Q = ({a}; < a<=>g >, < a->a >); }; }");
  ASSERT_TRUE(b);
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    SCOPED_TRACE(to_string(mode));
    Stepper stepper(b->m(), mode);
    expect_distribution(distribution(stepper, b->m().initial()),
                        {
                            {"p.P{g} p.env{} q.Q{a} q.env{} global{a} in{} out{}", 0.5},
                            {"p.P{a} p.env{} q.Q{g} q.env{} global{a} in{} out{}", 0.25},
                            {"p.P{a} p.env{} q.Q{a} q.env{} global{g} in{} out{}", 0.25},
                        });
  }
}

TEST(StepTerminal, HaltedConfigurationHasNoSuccessor) {
  auto b = build(checking_model("b", "", "a->c / c->d"));
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    Stepper stepper(m, mode);
    EXPECT_EQ(stepper.enumerate(m.initial()), StepStatus::halted);
    EXPECT_TRUE(stepper.successors().empty());
    Configuration to;
    StepStatus status{};
    StepError error;
    std::string why;
    const std::vector<AgentChoice> idle(1);
    EXPECT_FALSE(stepper.apply(m.initial(), idle, to, status, error, why));
    EXPECT_NE(why.find("halted"), std::string::npos) << why;
  }
}

TEST(StepTerminal, ErrorConfigurationIsTerminal) {
  auto b = build(kRace);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Configuration failed = m.initial();
  failed.words[m.status_word()] = static_cast<std::uint32_t>(RunStatus::error);
  for (Mode mode : {Mode::lulu, Mode::formal}) {
    Stepper stepper(m, mode);
    EXPECT_EQ(stepper.enumerate(failed), StepStatus::error);
    EXPECT_TRUE(stepper.successors().empty());
    Random random(3);
    Configuration to;
    std::vector<AgentChoice> choice;
    StepError error;
    EXPECT_EQ(stepper.random_step(failed, random, to, choice, error), StepStatus::error);
    EXPECT_EQ(to, failed);
    StepStatus status{};
    std::string why;
    std::vector<AgentChoice> some(2);
    some[0].program = 2;
    some[1].program = 1;
    EXPECT_FALSE(stepper.apply(failed, some, to, status, error, why));
    EXPECT_FALSE(why.empty());
  }
}

TEST(StepApply, RejectsChoicesTheStepCouldNotMake) {
  auto b = build(kRace);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Configuration to;
  StepStatus status{};
  StepError error;
  std::string why;
  auto choice = [](std::int32_t y, std::int32_t x) {
    std::vector<AgentChoice> c(2);
    c[0].program = y;
    c[1].program = x;
    return c;
  };
  Stepper lulu(m, Mode::lulu);
  // An agent idle although it could act (lulu).
  EXPECT_FALSE(lulu.apply(m.initial(), choice(2, -1), to, status, error, why));
  EXPECT_NE(why.find("'X'"), std::string::npos) << why;
  // A recorded alternative the rule does not have selected.
  auto alt = choice(2, 1);
  alt[1].alternatives = 1;
  EXPECT_FALSE(lulu.apply(m.initial(), alt, to, status, error, why));
  // A wrong number of agents.
  EXPECT_FALSE(lulu.apply(m.initial(), std::vector<AgentChoice>(1), to, status, error, why));
  // The race itself is a choice lulu could make: it errs.
  ASSERT_TRUE(lulu.apply(m.initial(), choice(1, 0), to, status, error, why)) << why;
  EXPECT_EQ(status, StepStatus::error);
  EXPECT_EQ(state(m, to), "pi.Y{a} pi.X{a} pi.env{x} !error");
  EXPECT_EQ(error.agent, 1u);
  ASSERT_TRUE(lulu.apply(m.initial(), choice(2, 0), to, status, error, why)) << why;
  EXPECT_EQ(status, StepStatus::finished);
  EXPECT_EQ(state(m, to), "pi.Y{a} pi.X{x} pi.env{a}");

  Stepper formal(m, Mode::formal);
  // Not a set that fits, and not maximal.
  EXPECT_FALSE(formal.apply(m.initial(), choice(0, 0), to, status, error, why));
  EXPECT_FALSE(formal.apply(m.initial(), choice(0, -1), to, status, error, why));
  ASSERT_TRUE(formal.apply(m.initial(), choice(0, 1), to, status, error, why)) << why;
  EXPECT_EQ(status, StepStatus::finished);
  EXPECT_EQ(state(m, to), "pi.Y{x} pi.X{a} pi.env{a}");
}

// ---------------------------------------------------------------------------
// A colony that halted is skipped in later steps in lulu (quirk c).

// p needs g from global_env, which q puts there at step 2.
const char* const kLateGlobal =
    "pswarm = { global_env = {}; C = {p, q};\n"
    "  p = { A = {a, g}; e = e; f = f; n = 1; env = {}; B = {P}; P = ({a}; < a<=>g >); };\n"
    "  q = { A = {b, g}; e = e; f = f; n = 1; env = {}; B = {Q}; Q = ({b}; < b->g >, < g<=>e >); }; }";

TEST(StepSwarmHalting, LuluSkipsAHaltedColonyForGood) {
  auto b = build(kLateGlobal);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  expect_trace(m, Mode::lulu, "p.P{a} p.env{} q.Q{b} q.env{} global{} in{} out{}",
               {
                   {"- 1", "p.P{a} p.env{} q.Q{g} q.env{} global{} in{} out{} p(halted)"},
                   {"- 2", "p.P{a} p.env{} q.Q{e} q.env{} global{g} in{} out{} p(halted)"},
               });
  // P's program would apply on that last configuration; lulu does not look.
  Stepper stepper(m, Mode::lulu);
  Configuration c = m.initial();
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(stepper.enumerate(c), StepStatus::finished);
    c = stepper.successors()[0].configuration();
  }
  EXPECT_EQ(stepper.applicable(agent_index(m, "P"), c).size(), 1u);
}

TEST(StepSwarmHalting, FormalRunsTheColonyAgain) {
  auto b = build(kLateGlobal);
  ASSERT_TRUE(b);
  expect_trace(b->m(), Mode::formal, "p.P{a} p.env{} q.Q{b} q.env{} global{} in{} out{}",
               {
                   {"- 1", "p.P{a} p.env{} q.Q{g} q.env{} global{} in{} out{}"},
                   {"- 2", "p.P{a} p.env{} q.Q{e} q.env{} global{g} in{} out{}"},
                   {"1 -", "p.P{g} p.env{} q.Q{e} q.env{} global{a} in{} out{}"},
               });
}

// ---------------------------------------------------------------------------
// Weighted random choice: a program listed twice weighs double.

const char* const kWeighted =
    "pi = { A = {a, fwd, lft, rgt}; e = e; f = f; n = 1; env = {}; B = {robot};\n"
    "  robot = ({a}; < a->fwd >, < a->lft >, < a->fwd >, < a->rgt >); }";

TEST(StepWeighted, EnumerateWeighsDuplicatesDouble) {
  auto b = build(kWeighted);
  ASSERT_TRUE(b);
  Stepper stepper(b->m(), Mode::lulu);
  expect_distribution(distribution(stepper, b->m().initial()), {
                                                                   {"pi.robot{fwd} pi.env{}", 0.5},
                                                                   {"pi.robot{lft} pi.env{}", 0.25},
                                                                   {"pi.robot{rgt} pi.env{}", 0.25},
                                                               });
}

TEST(StepWeighted, RandomStepIs50_25_25) {
  auto b = build(kWeighted);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  Random random(20240601);
  Configuration to;
  std::vector<AgentChoice> choice;
  StepError error;
  std::map<std::string, int> seen;
  std::array<int, 4> programs{};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(stepper.random_step(m.initial(), random, to, choice, error), StepStatus::finished);
    ++seen[state(m, to)];
    ++programs.at(static_cast<std::size_t>(choice[0].program));
  }
  ASSERT_EQ(seen.size(), 3u);
  const double expected[] = {0.5 * n, 0.25 * n, 0.25 * n};
  const int observed[] = {seen["pi.robot{fwd} pi.env{}"], seen["pi.robot{lft} pi.env{}"], seen["pi.robot{rgt} pi.env{}"]};
  double chi2 = 0;
  for (int k = 0; k < 3; ++k) chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
  EXPECT_LT(chi2, 13.8) << observed[0] << " " << observed[1] << " " << observed[2];
  // Each listed program is drawn about a quarter of the time, the choice
  // naming the copy drawn.
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(programs[static_cast<std::size_t>(p)], n / 4, 1000) << p;
  EXPECT_EQ(programs[0] + programs[2], observed[0]);
}

TEST(StepWeighted, SameSeedSameSequence) {
  auto b = build(kWeighted);
  ASSERT_TRUE(b);
  const CompiledModel& m = b->m();
  Stepper stepper(m, Mode::lulu);
  auto run = [&](std::uint64_t seed) {
    Random random(seed);
    Configuration to;
    std::vector<AgentChoice> choice;
    StepError error;
    std::string out;
    for (int i = 0; i < 500; ++i) {
      stepper.random_step(m.initial(), random, to, choice, error);
      out += static_cast<char>('1' + choice[0].program);
    }
    return out;
  };
  const std::string first = run(77);
  EXPECT_EQ(run(77), first);
  EXPECT_NE(run(78), first);
  // A second Stepper on the same model draws the same sequence.
  Stepper other(m, Mode::lulu);
  Random r1(9), r2(9);
  for (int i = 0; i < 100; ++i) {
    Configuration t1, t2;
    std::vector<AgentChoice> c1, c2;
    StepError e1, e2;
    stepper.random_step(m.initial(), r1, t1, c1, e1);
    other.random_step(m.initial(), r2, t2, c2, e2);
    ASSERT_EQ(c1, c2) << i;
  }
}

TEST(StepRandom, BelowIsInRangeAndCoversIt) {
  Random random(1);
  std::array<int, 7> counts{};
  for (int i = 0; i < 7000; ++i) {
    const auto v = random.below(7);
    ASSERT_LT(v, 7u);
    ++counts[v];
  }
  for (int c : counts) EXPECT_GT(c, 800);
  EXPECT_EQ(random.below(1), 0u);
}

}  // namespace
