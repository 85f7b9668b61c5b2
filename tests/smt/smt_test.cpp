// The SMT engine against model::Stepper and the explicit explorer: the
// encoded step relation gives exactly the Stepper's successors, the
// configurations at each depth are the explorer's, and the verdicts agree
// on generated colonies and swarms, on the corpus and on the examples (as
// bare colonies); k-induction proves what exploration cannot; a count that
// reaches 256 is found at the depth the explorer finds it; and a trace that
// does not replay is an internal error.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "workload.hpp"
#include "../explorer/explorer_testing.hpp"
#include "corpus.hpp"
#include "generated_models.hpp"
#include "small_models.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/runnable.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/validate.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace xt = xpmc::testing;
using xpmc::model::CompiledModel;
using xpmc::model::Configuration;
using xpmc::model::Mode;
using xpmc::model::StepStatus;
using xpmc::smt::Theory;
using Words = std::vector<std::uint32_t>;

// A configuration's words, the status included.
std::set<Words> as_set(const std::vector<Configuration>& cs) {
  std::set<Words> out;
  for (const auto& c : cs) out.insert(c.words);
  return out;
}

// The reachable configurations by a plain search over Stepper::enumerate
// (at most `cap`), with each one's successors and its shortest depth.
struct Reference {
  std::vector<Words> states;
  std::vector<std::set<Words>> successors;  // empty for a terminal one
  std::vector<std::uint32_t> depth;
  std::vector<bool> halted;
  bool capped = false;
};

Reference reference(const CompiledModel& m, Mode mode, std::size_t cap) {
  xpmc::model::Stepper stepper(m, mode);
  Reference r;
  std::map<Words, std::size_t> index{{m.initial().words, 0}};
  r.states.push_back(m.initial().words);
  r.depth.push_back(0);
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const Configuration c{r.states[i]};
    const StepStatus st = stepper.enumerate(c);
    r.halted.push_back(st == StepStatus::halted);
    std::set<Words> next;
    if (st == StepStatus::finished) {
      for (const auto& s : stepper.successors()) next.insert(Words(s.words.begin(), s.words.end()));
    }
    for (const auto& w : next) {
      if (index.count(w)) continue;
      if (r.states.size() == cap) {
        r.capped = true;
        continue;
      }
      index.emplace(w, r.states.size());
      r.states.push_back(w);
      r.depth.push_back(r.depth[i] + 1);
    }
    r.successors.push_back(std::move(next));
  }
  return r;
}

using Built = xpmc::model::Runnable;

// As the command line loads a model, wildcards over robots 0 and 1.
std::unique_ptr<Built> build(const std::string& name, const std::string& text) {
  xpmc::model::RunnableOptions options;
  options.expansion = xpmc::model::ExpandOptions{2, 0, {}};
  auto loaded = xpmc::model::load_runnable(std::make_unique<xpmc::model::SourceFile>(name, text), options);
  return std::move(loaded.runnable);
}

// The successors the encoding gives agree with Stepper's at every state of
// the reference (up to `per_model`), and the configurations at the end of
// paths of exactly j steps (terminal ones repeating) agree for j <= depth.
void expect_same_steps(const CompiledModel& m, Mode mode, Theory theory, std::size_t per_model, std::uint32_t depth,
                       const std::string& what) {
  const Reference r = reference(m, mode, 400);
  xpmc::smt::Unrolling u(m, mode, theory);
  for (std::size_t i = 0; i < std::min(per_model, r.states.size()); ++i) {
    const Configuration c{r.states[i]};
    EXPECT_EQ(as_set(u.successors(c, 10000)), r.successors[i]) << what << " from " << m.to_text(c);
    EXPECT_EQ(u.halted(c), r.halted[i]) << what << " at " << m.to_text(c);
  }
  if (r.capped) return;
  // image iteration over the reference graph, a terminal state its own successor
  std::map<Words, std::size_t> index;
  for (std::size_t i = 0; i < r.states.size(); ++i) index.emplace(r.states[i], i);
  std::set<std::size_t> level{0};
  for (std::uint32_t j = 0; j <= depth; ++j) {
    std::set<Words> expected;
    for (auto i : level) expected.insert(r.states[i]);
    const auto got = u.configurations_at(j, 5000);
    ASSERT_TRUE(got) << what << ": more than 5000 configurations at depth " << j;
    EXPECT_EQ(as_set(*got), expected) << what << " at depth " << j;
    std::set<std::size_t> next;
    for (auto i : level) {
      if (r.successors[i].empty()) next.insert(i);
      for (const auto& w : r.successors[i]) next.insert(index.at(w));
    }
    level = std::move(next);
  }
}

// 120 generated models (200 until the firmware tests joined the suite: CI
// keeps under its 30 minutes), in shards that ctest runs side by side.
constexpr int kModels = 120, kShards = 4;
std::vector<std::pair<int, xt::GModel>> shard_models(int shard) {
  xt::Generator generator(0x5eed2024u);
  std::vector<std::pair<int, xt::GModel>> out;
  for (int i = 0; i < kModels; ++i) {
    xt::GModel g = generator.model(i);
    if (i * kShards / kModels == shard) out.emplace_back(i, std::move(g));
  }
  return out;
}

class SmtGenerated : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(Shards, SmtGenerated, ::testing::Range(0, kShards));

TEST_P(SmtGenerated, StepsAgreeWithStepper) {
  const auto start = std::chrono::steady_clock::now();
  for (const auto& [i, g] : shard_models(GetParam())) {
    const std::string text = xt::text_of(g);
    auto b = build("generated.lulu", text);
    ASSERT_TRUE(b) << text;
    for (Mode mode : {Mode::lulu, Mode::formal}) {
      // every model in integers; one in four also in bit-vectors (small counts: the same steps)
      expect_same_steps(*b->compiled, mode, Theory::integer, 8, 3, fmt::format("model {} ({})\n{}", i,
                                                                            xpmc::model::to_string(mode), text));
      if (i % 4 == 0) {
        expect_same_steps(*b->compiled, mode, Theory::bitvector, 6, 2,
                          fmt::format("model {} ({}, bit-vectors)\n{}", i, xpmc::model::to_string(mode), text));
      }
      if (HasFailure()) return;
    }
  }
  std::cout << "shard " << GetParam() << " in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
}

// --- verdicts ---------------------------------------------------------------

struct Verdicts {
  std::vector<ex::PropertyResult> explicit_results;
  ex::ExploreResult explored;
  xpmc::smt::Report smt;
};

Verdicts both(const CompiledModel& m, Mode mode, const xt::ParsedProperties& props, xpmc::smt::Options options,
              std::uint32_t count_bound = 255) {
  Verdicts v;
  ex::ColonySystem system(m, mode);
  ex::ExploreOptions eo;
  eo.count_bound = count_bound;
  eo.max_states = 200000;
  auto checked = xt::check(system, props, eo);
  v.explicit_results = std::move(checked.verdicts);
  v.explored = std::move(checked.result);
  xpmc::model::Diagnostics d;
  auto report = xpmc::smt::check(m, mode, props.properties, options, d);
  EXPECT_TRUE(report) << xpmc::model::render(d, *props.file);
  if (report) v.smt = std::move(*report);
  return v;
}

// An SMT trace, as the explorer's Trace, is a path of the explorer's
// system: each state a successor of the one before, each label one the
// system reads.
void expect_a_path_of(const ex::TransitionSystem& system, const xpmc::smt::Trace& smt_trace, const std::string& what) {
  const ex::Trace t = xpmc::smt::as_trace(smt_trace);
  ASSERT_EQ(t.states.size(), t.steps() + 1) << what;
  EXPECT_EQ(t.steps(), smt_trace.length()) << what;
  ex::Successors successors;
  for (std::size_t i = 0; i < t.steps(); ++i) {
    EXPECT_NO_THROW((void)system.label_text(t.labels[i])) << what << " step " << i + 1;
    ASSERT_EQ(system.successors(t.states[i], successors), xpmc::model::StepStatus::finished) << what << " step " << i + 1;
    bool found = false;
    for (std::size_t k = 0; k < successors.size() && !found; ++k) {
      const auto next = successors.state(k);
      found = std::equal(next.begin(), next.end(), t.states[i + 1].begin(), t.states[i + 1].end());
    }
    EXPECT_TRUE(found) << what << ": step " << i + 1 << " is no transition of the explorer's system";
  }
  EXPECT_EQ(t.terminal_loop, smt_trace.terminal && !smt_trace.wrapped) << what;
}

// Same verdict wherever both decide; where only one does, the other must
// have had a reason (the explorer a limit, BMC a depth short of the
// counterexample or of the diameter).
void expect_agree(const Verdicts& v, const std::string& what, std::uint32_t depth) {
  ASSERT_EQ(v.explicit_results.size(), v.smt.results.size());
  for (std::size_t i = 0; i < v.smt.results.size(); ++i) {
    const auto& e = v.explicit_results[i];
    const auto& s = v.smt.results[i];
    const std::string label = what + ": " + e.property->text;
    if (e.verdict != ex::Verdict::inconclusive && s.verdict != ex::Verdict::inconclusive) {
      EXPECT_EQ(e.verdict, s.verdict) << label << "\n  explicit: " << e.message << "\n  smt: " << s.message;
    }
    // A shortest counterexample of a state property has the same length.
    const bool state_property = e.property->kind != ex::PropertyKind::ctl && e.property->kind != ex::PropertyKind::latency;
    if (state_property && e.verdict == ex::Verdict::violated && !e.evidence.empty() && s.evidence &&
        e.property->kind != ex::PropertyKind::reachable) {
      EXPECT_EQ(e.evidence.front().states.size() - 1 + (e.evidence.front().overflow ? 1 : 0),
                s.evidence->length())
          << label;
    }
    if (state_property && e.verdict == ex::Verdict::violated && !e.evidence.empty() &&
        e.evidence.front().states.size() - 1 <= depth) {
      EXPECT_EQ(s.verdict, ex::Verdict::violated) << label << ": BMC to depth " << depth << " missed it; " << s.message;
    }
    if (e.property->kind == ex::PropertyKind::reachable && e.verdict == ex::Verdict::holds &&
        e.evidence.front().states.size() - 1 <= depth) {
      EXPECT_EQ(s.verdict, ex::Verdict::holds) << label << ": " << s.message;
    }
  }
}

std::string colony_properties(const xt::GModel& g, const CompiledModel& m) {
  // atoms over the first colony's agents and env, named so in swarms too;
  // an object the model does not have is replaced by e
  const auto& c = g.colonies.front();
  const auto o = [&](const char* name) { return m.find_object(name) ? std::string(name) : std::string("e"); };
  const std::string env = c.name + ".env";
  const std::string a0 = c.agents.front().name;
  const std::string a1 = c.agents.back().name;
  return fmt::format(
      "no_error;\n"
      "deadlock_free;\n"
      "counts_fit(2);\n"
      "invariant {0}[{4}] + {0}[{5}] <= {3};\n"
      "reachable {1}[{6}] > 0;\n"
      "reachable {0}[{5}] == {3} && {1}[{4}] > 0;\n"
      "invariant {2}[{4}] <= 2 || error;\n"
      "AG ({1}[{4}] > 0 -> AF[<=2] {1}[{5}] > 0);\n"
      "latency {0}[{4}] > 0 ~> {1}[{6}] > 0 || terminal <= 3;\n"
      "EF[<=3] {2}[{5}] > 1;\n"
      "latency {0}[{4}] > 0 ~> {1}[{5}] > 0;\n"
      "AG AF {2}[{4}] == 0;\n"
      "AF {1}[{6}] > 0 || halted;\n",
      a0, a1, env, c.n, o("a"), o("b"), o("c"));
}

TEST_P(SmtGenerated, VerdictsAgreeWithTheExplorer) {
  std::size_t decided = 0, violated = 0, total = 0;
  std::size_t lasso_holds = 0, lasso_violated = 0;  // the unbounded responses: latency, AG AF, AF
  for (const auto& [i, g] : shard_models(GetParam())) {
    const std::string text = xt::text_of(g);
    auto b = build("generated.lulu", text);
    ASSERT_TRUE(b) << text;
    const auto props = xt::parse_props(colony_properties(g, *b->compiled));
    for (Mode mode : {Mode::lulu, Mode::formal}) {
      xpmc::smt::Options o;
      o.depth = 7;
      o.theory = i % 5 == 0 ? Theory::bitvector : Theory::integer;
      const Verdicts v = both(*b->compiled, mode, props, o, 64);
      expect_agree(v, fmt::format("model {} ({})\n{}", i, xpmc::model::to_string(mode), text), o.depth);
      for (const auto& r : v.smt.results) {
        ++total;
        decided += r.verdict != ex::Verdict::inconclusive;
        violated += r.verdict == ex::Verdict::violated;
        const bool unbounded = (r.property->kind == ex::PropertyKind::latency && !r.property->limit) ||
                               r.property->text.starts_with("AG AF ") || r.property->text.starts_with("AF ");
        if (unbounded) {
          lasso_holds += r.verdict == ex::Verdict::holds;
          lasso_violated += r.verdict == ex::Verdict::violated;
        }
      }
      if (HasFailure()) return;
    }
  }
  // unbounded responses are decided both ways: by a lasso, and by the
  // diameter and the distinct-segment bound
  EXPECT_GT(lasso_holds, 0u);
  EXPECT_GT(lasso_violated, 0u);
  std::cout << "unbounded responses: " << lasso_holds << " hold, " << lasso_violated << " violated\n";
  // the generated properties must go both ways, and mostly be decided
  EXPECT_GT(violated, total / 10);
  EXPECT_GT(decided, total * 3 / 4);
  std::cout << total << " verdicts: " << decided << " decided, " << violated << " violated\n";
}

std::vector<std::filesystem::path> corpus_and_examples() {
  auto files = xt::corpus_files();
  files.push_back(xt::source_dir() / "examples" / "segregation.lulu");
  files.push_back(xt::source_dir() / "examples" / "light_follower.lulu");
  return files;
}

TEST(SmtBmc, VerdictsAgreeWithTheExplorerOnTheCorpusAndTheExamples) {
  XPMC_REQUIRE_CORPUS();
  const auto props = xt::parse_props("no_error;\ndeadlock_free;\ncounts_fit(255);\ncounts_fit(1);\n");
  std::size_t compared = 0;
  for (const auto& path : corpus_and_examples()) {
    auto b = build(path.filename().string(), xt::read_text(path));
    ASSERT_TRUE(b) << path;
    for (Mode mode : {Mode::lulu, Mode::formal}) {
      xpmc::smt::Options o;
      o.depth = 12;
      const Verdicts v = both(*b->compiled, mode, props, o);
      const std::string what = fmt::format("{} ({})", path.filename().string(), xpmc::model::to_string(mode));
      expect_agree(v, what, o.depth);
      const ex::ColonySystem colony(*b->compiled, mode);
      for (const auto& res : v.smt.results) {
        if (res.evidence) expect_a_path_of(colony, *res.evidence, what);
      }
      // the encoding's steps from the first reachable configurations
      expect_same_steps(*b->compiled, mode, Theory::integer, 6, 0, path.filename().string());
    }
    ++compared;
  }
  EXPECT_GE(compared, 22u);
}

// --- k-induction ------------------------------------------------------------

// An agent that puts an x and a y into env every two steps: env grows
// without bound, so exploration can only stop at its count bound.

TEST(SmtInduction, ProvesAnInvariantOfAnUnboundedEnvironment) {
  auto r = xpmc::workload::load_text("pairs.lulu", xt::kPairs);
  const auto props = xt::parse_props("invariant env[x] == env[y];\ninvariant env[x] <= 1000;\n");
  xpmc::smt::Options o;
  o.depth = 6;
  o.induction = true;
  const Verdicts v = both(*r->compiled, Mode::lulu, props, o);
  ASSERT_EQ(v.smt.results.size(), 2u);
  EXPECT_EQ(v.explicit_results[0].verdict, ex::Verdict::inconclusive) << v.explicit_results[0].message;
  EXPECT_FALSE(v.explored.complete());
  EXPECT_EQ(v.smt.results[0].verdict, ex::Verdict::holds) << v.smt.results[0].message;
  EXPECT_EQ(v.smt.results[0].induction_k, 1u);
  // env[x] <= 1000 is true up to any depth BMC reaches, but not inductive
  EXPECT_EQ(v.smt.results[1].verdict, ex::Verdict::inconclusive) << v.smt.results[1].message;
  // without induction the first one is only "no violation to depth 6"
  o.induction = false;
  const Verdicts plain = both(*r->compiled, Mode::lulu, props, o);
  EXPECT_EQ(plain.smt.results[0].verdict, ex::Verdict::inconclusive);
  EXPECT_EQ(plain.smt.results[0].depth, 6u);
}

// AG_1 cycles a0 <-> a1; the cycle b1 -> b2 -> b3 -> b4 -> z -> b1 is out
// of its reach. AG_2 keeps putting w into env, so no configuration repeats
// and BMC never reaches a diameter. "AG_1 never holds z" is k-inductive
// only for k >= 5: four distinct configurations (b1 to b4) can precede z.
constexpr const char* kChain = R"(pi = {
    A = {a0, a1, b1, b2, b3, b4, z, w};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {AG_1, AG_2};
        AG_1 = ({a0}; < a0->a1 >, < a1->a0 >, < b1->b2 >, < b2->b3 >, < b3->b4 >, < b4->z >,
                     < z->b1 >);
        AG_2 = ({e}; < e->w >, < w<->e >);
}
)";

TEST(SmtInduction, NeedsALargerKForAnInvariantThatIsNotInductiveAtFirst) {
  auto r = xpmc::workload::load_text("chain.lulu", kChain);
  const auto props = xt::parse_props("invariant AG_1[z] == 0;\n");
  xpmc::model::Diagnostics d;
  xpmc::smt::Options o;
  o.induction = true;
  o.depth = 3;  // base cases to depth 3: k up to 4, not enough
  auto small = xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, o, d);
  ASSERT_TRUE(small);
  EXPECT_EQ(small->results[0].verdict, ex::Verdict::inconclusive) << small->results[0].message;
  o.depth = 6;
  auto large = xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, o, d);
  ASSERT_TRUE(large);
  EXPECT_EQ(large->results[0].verdict, ex::Verdict::holds) << large->results[0].message;
  EXPECT_EQ(large->results[0].induction_k, 5u) << large->results[0].message;
}

// --- overflow ---------------------------------------------------------------

// Eight agents each put one x into env per step: 256 after 32 steps.
std::string eight_pushers() {
  std::string b, agents;
  for (int i = 1; i <= 8; ++i) {
    b += fmt::format("{}P{}", i == 1 ? "" : ", ", i);
    agents += fmt::format("        P{} = ({{e, x}}; < e->x, x<->e >);\n", i);
  }
  return "pi = {\n    A = {x};\n    e = e;\n    f = f;\n    n = 2;\n    env = {};\n    B = {" + b + "};\n" + agents +
         "}\n";
}

TEST(SmtBmc, FindsTheCountThatReaches256AtTheExplorersDepth) {
  auto r = xpmc::workload::load_text("pushers.lulu", eight_pushers());
  const auto props = xt::parse_props("counts_fit(255);\nno_error;\n");
  ex::ColonySystem system(*r->compiled, Mode::lulu);
  ex::ExploreOptions eo;
  eo.count_bound = 400;
  auto checked = xt::check(system, props, eo);
  const auto finding = ex::find_count_above(checked.result, system, 255);
  ASSERT_TRUE(finding);
  const std::size_t explicit_depth = finding->evidence.states.size() - 1 + (finding->evidence.overflow ? 1 : 0);
  EXPECT_EQ(explicit_depth, 32u);
  for (Theory theory : {Theory::integer, Theory::bitvector}) {
    xpmc::smt::Options o;
    o.depth = 40;
    o.theory = theory;
    xpmc::model::Diagnostics d;
    auto report = xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, o, d);
    ASSERT_TRUE(report);
    ASSERT_EQ(report->findings.size(), 1u) << xpmc::smt::to_string(theory);
    EXPECT_EQ(report->findings[0].kind, "firmware-overflow");
    EXPECT_EQ(report->findings[0].trace.steps.size(), explicit_depth) << report->findings[0].message;
    EXPECT_NE(report->findings[0].message.find("reaches 256"), std::string::npos) << report->findings[0].message;
    EXPECT_EQ(report->results[0].verdict, ex::Verdict::violated);
    EXPECT_EQ(report->results[0].evidence->steps.size(), explicit_depth);
    // the replayed trace carries the model's own count, 256, not the wrapped 0
    const auto& last = report->results[0].evidence->configurations.back();
    EXPECT_EQ(last.words[r->compiled->env_word(0, *r->compiled->find_object("x"))], 256u);
  }
}

// Issue 20, item 1: property arithmetic is exact in both theories, as in the
// explorer, even where the bit-vector counts are 8 bits wide (sums used to
// be 32-bit vectors, and literals past 32 bits were refused).
TEST(Hardening, Item1_PropertyArithmeticIsExactInBothTheories) {
  auto r = xpmc::workload::load_text("pushers.lulu", eight_pushers());
  const std::pair<const char*, ex::Verdict> cases[] = {
      {"invariant 9223372036854775807 + 1 < 0", ex::Verdict::violated},
      {"invariant env[x] + 9223372036854775806 < 0", ex::Verdict::violated},
      {"invariant env[x] + 9223372036854775800 <= 9223372036854775807", ex::Verdict::violated},
      {"reachable env[x] + 9223372036854775807 == 9223372036854775807 + 16", ex::Verdict::holds},
      {"reachable 0 - env[x] - 9223372036854775807 - 1 == 0 - 9223372036854775807 - 17", ex::Verdict::holds},
      {"reachable 0 - (0 - 9223372036854775807 - 1) == 9223372036854775807 + env[x] - 15", ex::Verdict::holds},
      {"0 - (0 - 9223372036854775807 - 1) > 9223372036854775807", ex::Verdict::holds},
      {"9223372036854775807 + 9223372036854775807 - 9223372036854775807 - 9223372036854775807 - 1 >= 0",
       ex::Verdict::violated},
  };
  std::string text;
  for (const auto& [property, expected] : cases) text += std::string(property) + ";\n";
  const auto props = xt::parse_props(text);
  for (Theory theory : {Theory::integer, Theory::bitvector}) {
    xpmc::smt::Options o;
    o.depth = 4;
    o.theory = theory;
    const auto v = both(*r->compiled, Mode::lulu, props, o);
    expect_agree(v, std::string(xpmc::smt::to_string(theory)), o.depth);
    ASSERT_EQ(v.smt.results.size(), std::size(cases));
    for (std::size_t i = 0; i < std::size(cases); ++i) {
      EXPECT_EQ(v.explicit_results[i].verdict, cases[i].second) << cases[i].first;
      EXPECT_EQ(v.smt.results[i].verdict, cases[i].second)
          << xpmc::smt::to_string(theory) << ": " << cases[i].first << ": " << v.smt.results[i].message;
    }
  }
}

// --- replay -----------------------------------------------------------------


TEST(SmtReplay, ATraceThatDoesNotReplayIsAnInternalError) {
  auto r = xpmc::workload::load_text("conflict.lulu", xt::kConflict);
  const auto props = xt::parse_props("no_error;\n");
  xpmc::model::Diagnostics d;
  xpmc::smt::Options o;
  auto report = xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, o, d);
  ASSERT_TRUE(report);
  ASSERT_EQ(report->results[0].verdict, ex::Verdict::violated);
  xpmc::smt::Trace trace = *report->results[0].evidence;
  ASSERT_EQ(trace.steps.size(), 1u);
  EXPECT_EQ(trace.steps[0].status, StepStatus::error);
  EXPECT_NO_THROW(xpmc::smt::replay(*r->compiled, Mode::lulu, Theory::integer, trace));
  // a choice the step does not allow
  auto bad_choice = trace;
  bad_choice.steps[0].choice[1].program = -1;
  EXPECT_THROW(xpmc::smt::replay(*r->compiled, Mode::lulu, Theory::integer, bad_choice), xpmc::smt::InternalError);
  // a configuration the step does not lead to
  auto bad_target = trace;
  bad_target.configurations[1] = r->compiled->initial();
  EXPECT_THROW(xpmc::smt::replay(*r->compiled, Mode::lulu, Theory::integer, bad_target), xpmc::smt::InternalError);
  // an encoding that forgets the environment check finds a "finished" step
  // where the model errs (the second x taken leaves 255 in eight bits, a
  // well-formed count): the engine refuses its trace
  o.break_error_check_for_tests = true;
  o.theory = Theory::bitvector;
  const auto props2 = xt::parse_props("invariant env[x] <= 1;\n");
  EXPECT_THROW(xpmc::smt::check(*r->compiled, Mode::lulu, props2.properties, o, d), xpmc::smt::InternalError);
}

TEST(SmtBmc, ReportsUnresolvedAtomsAndUnsupportedFormulas) {
  auto r = xpmc::workload::load_text("conflict.lulu", xt::kConflict);
  {
    const auto props = xt::parse_props("invariant AG_9[x] == 0;\n");
    xpmc::model::Diagnostics d;
    EXPECT_FALSE(xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, {}, d));
    EXPECT_TRUE(d.has_errors());
  }
  const auto props = xt::parse_props("AG EF env[x] > 0;\nEG env[x] > 0;\n");
  xpmc::model::Diagnostics d;
  auto report = xpmc::smt::check(*r->compiled, Mode::lulu, props.properties, {}, d);
  ASSERT_TRUE(report);
  for (const auto& res : report->results) {
    EXPECT_EQ(res.verdict, ex::Verdict::inconclusive);
    EXPECT_NE(res.message.find("--engine explicit"), std::string::npos) << res.message;
  }
}

}  // namespace

// --- the robot's loop ---------------------------------------------------------

namespace robot {

xpmc::kilobot::Scenario scenario_text(const std::string& text) {
  xpmc::model::Diagnostics d;
  const xpmc::model::SourceFile file("scenario.toml", text);
  auto s = xpmc::kilobot::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  return s ? *s : xpmc::kilobot::Scenario{};
}

struct Case {
  std::string model;     // a path
  std::string scenario;  // a path, "slow" (free inputs in a slow environment), or empty: free inputs
  std::string properties;
  std::uint32_t depth = 5;  // of the BMC
  bool bv = true;           // also with bit-vectors (quantified formulas over them are slow)
};

xpmc::kilobot::Scenario scenario_of(const Case& c) {
  if (c.scenario.empty()) return {};
  if (c.scenario == "slow") return scenario_text("slow = true\n");
  std::string error;
  auto file = xpmc::model::read_source_file(c.scenario, error);
  EXPECT_TRUE(file) << error;
  return file ? scenario_text(std::string(file->text())) : xpmc::kilobot::Scenario{};
}

std::vector<Case> cases() {
  const auto ex = [](const char* name) { return (xt::source_dir() / "examples" / name).string(); };
  const auto sc = [](const char* name) { return (xt::source_dir() / "examples" / "scenarios" / name).string(); };
  const std::string segregation =
      "no_error;\ndeadlock_free;\ncounts_fit(1);\ninvariant led != red;\n"
      "invariant motion == stop && led == red -> env[R] == 1;\nreachable led == white;\n"
      "latency recv[R] ~> led == red <= 3;\ninvariant sent[*] <= 1;\nAG (recv[G] > 0 -> AF[<=2] led != off);\n"
      "latency recv[R] ~> led == red;\n";
  // quiet is a universal formula over the tick: slower for Z3, checked on fewer cases
  const std::string slow = "no_error;\nreachable led == red;\ninvariant led != green;\nreachable quiet && led == red;\n"
                           "invariant quiet && motion == stop && led == red -> env[R] == 1;\n";
  const std::string disperse =
      "no_error;\ndeadlock_free;\nreachable motion == straight;\ninvariant led == off;\nreachable quiet;\n"
      "invariant quiet -> motion == stop;\n";
  return {
      {ex("segregation.lulu"), "", segregation},
      {ex("segregation.lulu"), sc("only_red.toml"), segregation},
      {ex("segregation.lulu"), sc("crowd_limited.toml"), segregation},
      {ex("segregation.lulu"), "slow", slow, 4, false},
      {ex("light_follower.lulu"), "", "no_error;\ndeadlock_free;\ncounts_fit(1);\nreachable motion == left;\n"
                                      "invariant led == off;\n"},
      {(xt::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu").string(), sc("always_near.toml"), disperse},
      {(xt::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu").string(), sc("always_far.toml"), disperse},
      {(xt::corpus_dir() / "lulu_kilobot_c__test_disperse.lulu").string(), "slow", disperse},
  };
}

// An FSM file's text, or a built-in's name after "#fsm\n".
constexpr std::string_view kFsm = "#fsm\n";
std::string fsm_text(std::string_view text) { return std::string(kFsm) + std::string(text); }

xpmc::kilobot::Fsm read_fsm(std::string_view text) {
  const std::string_view body = text.starts_with(kFsm) ? text.substr(kFsm.size()) : text;
  if (auto builtin = xpmc::kilobot::builtin_fsm(body)) return *builtin;
  xpmc::model::Diagnostics d;
  const xpmc::model::SourceFile file("test.toml", std::string(text));
  auto fsm = xpmc::kilobot::parse_fsm(file, d);
  EXPECT_TRUE(fsm) << xpmc::model::render(d, file);
  return fsm ? *fsm : xpmc::kilobot::Fsm{};
}

}  // namespace robot

TEST(SmtRobot, AgreesWithTheExplorerOnTheExamplesAndTheirScenarios) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& c : robot::cases()) {
    auto r = xpmc::workload::load_file(c.model);
    const xpmc::kilobot::Scenario scenario = robot::scenario_of(c);
    const auto& profile = xpmc::kilobot::builtin_profile();
    const xpmc::kilobot::Controller controller{r->compiled.get(), nullptr};
    xpmc::model::Diagnostics d;
    ex::RobotSystem system(controller, profile, Mode::lulu, scenario, d);
    ASSERT_FALSE(d.has_errors());
    const auto props = xt::parse_props(c.properties);
    auto explicit_checked = xt::check(system, props);
    xpmc::kilobot::RobotLoop loop(controller, profile, Mode::lulu, scenario, d);
    ASSERT_FALSE(xpmc::smt::robot_unsupported(loop));
    for (Theory theory : {Theory::integer, Theory::bitvector}) {
      if (theory == Theory::bitvector && !c.bv) continue;
      xpmc::smt::Options o;
      o.depth = c.depth;
      o.theory = theory;
      auto report = xpmc::smt::check_robot(loop, Mode::lulu, props.properties, o, d);
      ASSERT_TRUE(report) << xpmc::model::render(d, *props.file);
      Verdicts v;
      v.explicit_results = explicit_checked.verdicts;
      v.smt = std::move(*report);
      expect_agree(v, fmt::format("{} {} ({})", c.model, c.scenario, xpmc::smt::to_string(theory)), o.depth);
      // every trace was replayed tick by tick through the loop, and is a path of the explorer's system
      for (const auto& res : v.smt.results) {
        if (res.evidence) {
          EXPECT_EQ(res.evidence->ticks.size() + 1, res.evidence->robot_states.size());
          expect_a_path_of(system, *res.evidence, c.model + " " + c.scenario);
        }
      }
    }
  }
}

TEST(SmtRobot, RefusesWhatItDoesNotEncode) {
  const auto& profile = xpmc::kilobot::builtin_profile();
  const auto props = xt::parse_props("no_error;\n");
  xpmc::model::Diagnostics d;
  {  // an FSM whose states do not fit 8 bits: integers only
    std::string text = "initial = \"S0\"\n";
    for (int i = 0; i < 300; ++i) text += fmt::format("[[state]]\nname = \"S{}\"\n", i);
    const auto fsm = robot::read_fsm(text);
    xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{nullptr, &fsm}, profile, Mode::lulu, {}, d);
    EXPECT_FALSE(xpmc::smt::robot_unsupported(loop, Theory::integer));
    const auto why = xpmc::smt::robot_unsupported(loop, Theory::bitvector);
    ASSERT_TRUE(why);
    EXPECT_NE(why->find("8 bits"), std::string::npos) << *why;
    xpmc::smt::Options o;
    o.theory = Theory::bitvector;
    EXPECT_THROW(xpmc::smt::check_robot(loop, Mode::lulu, props.properties, o, d), std::invalid_argument);
  }
  {  // a rate window longer than the encoding's
    auto r = xpmc::workload::load_file(xt::source_dir() / "examples" / "segregation.lulu");
    const auto scenario = robot::scenario_text("rate = { at_most = 1, per = 12 }\n");
    xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{r->compiled.get(), nullptr}, profile, Mode::lulu,
                                  scenario, d);
    ASSERT_FALSE(d.has_errors());
    const auto why = xpmc::smt::robot_unsupported(loop);
    ASSERT_TRUE(why);
    EXPECT_NE(why->find("8 ticks"), std::string::npos) << *why;
  }
}

// --- the encoded tick against the loops' own ------------------------------------

namespace loops {

namespace kb = xpmc::kilobot;

// Bit-vector counts wrap: compare the low 8 bits of every word there.
std::set<Words> normalised(std::vector<Words> states, bool bv) {
  std::set<Words> out;
  for (auto& w : states) {
    if (bv) {
      for (auto& x : w) x &= 0xffu;
    }
    out.insert(std::move(w));
  }
  return out;
}

// At the first `states` states of a plain search over the loop, the
// encoded tick has the loop's successors, and it is terminal where the loop
// has no tick.
bool loop_quiet(xpmc::kilobot::RobotLoop& loop, const Words& s) { return loop.quiet(s); }
bool loop_quiet(xpmc::kilobot::SwarmLoop& swarm, const Words& s) {
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
    const auto part = swarm.robot_state(s, k);
    if (!swarm.loop(k).quiet({part.begin(), part.end()})) return false;
  }
  return true;
}

template <typename Loop>
void expect_same_ticks(Loop& loop, Mode mode, std::size_t states, const std::string& what) {
  const xt::Naive n = xt::naive(loop, states);
  for (Theory theory : {Theory::integer, Theory::bitvector}) {
    const bool bv = theory == Theory::bitvector;
    xpmc::smt::LoopUnrolling u(loop, mode, theory);
    // bit-vectors at the first half of the states: the same tick with
    // wrapping counts, where the integer check covers the mechanisms
    const std::size_t checked = bv ? (states + 1) / 2 : states;
    for (std::size_t i = 0; i < std::min(checked, n.all.size()); ++i) {
      const Words& s = n.all[i];
      if (bv && std::any_of(s.begin(), s.end(), [](std::uint32_t w) { return w > 255; })) continue;
      const auto status = loop.expand(s);
      std::vector<Words> want;
      for (std::size_t k = 0; k < loop.successor_count(); ++k) {
        want.emplace_back(loop.successor(k).begin(), loop.successor(k).end());
      }
      auto got = u.successors(s, 20000);
      ASSERT_TRUE(got) << what << ": more than 20000 successors";
      EXPECT_EQ(normalised(*got, bv), normalised(want, bv))
          << what << " (" << xpmc::smt::to_string(theory) << ") from\n" << loop.state_text(s);
      EXPECT_EQ(u.terminal(s), status != StepStatus::finished) << what << " at\n" << loop.state_text(s);
      if (i < 6) {  // quiet is a universal formula: slower, checked at fewer states
        const bool quiet = loop_quiet(loop, s);
        EXPECT_EQ(u.quiet(s), std::optional<bool>(quiet)) << what << " at\n" << loop.state_text(s);
      }
    }
  }
}

kb::Scenario scenario_of(const std::string& text) { return robot::scenario_text(text); }

kb::Scenario scenario_file(const std::string& name) {
  std::string error;
  auto file = xpmc::model::read_source_file((xt::source_dir() / "examples" / "scenarios" / name).string(), error);
  EXPECT_TRUE(file) << error;
  return file ? scenario_of(file->text()) : kb::Scenario{};
}

using robot::fsm_text;
using robot::kFsm;
using robot::read_fsm;

struct SwarmCase {
  std::string what;
  std::vector<std::string> followers;  // Lulu texts, or FSMs (fsm_text), one per follower
  kb::Scenario scenario;
  std::string properties;
  std::size_t tick_states;  // states at which the ticks are compared
  std::uint32_t depth;      // BMC depth of the verdict check
};

const std::string kLeaderR = xt::kLeaderR, kFollower = xt::kFollower;
constexpr const char* kLeaderG = "[[robot]]\nrole = \"leader\"\nsends = [\"G\"]\nled = \"green\"\n";

std::vector<SwarmCase> swarm_cases() {
  const auto text = [](const char* name) {
    std::string error;
    auto f = xpmc::model::read_source_file((xt::source_dir() / "examples" / name).string(), error);
    EXPECT_TRUE(f) << error;
    return f ? std::string(f->text()) : std::string();
  };
  const std::string seg = text("segregation.lulu");
  const std::string small = "no_error;\ndeadlock_free;\ncounts_fit(1);\nreachable robot[1].r[R] > 0;\n"
                            "invariant robot[1].recv[R] <= 1;\nreachable quiet;\ninvariant robot[0].quiet;\n"
                            "reachable robot[2].quiet && robot[2].r[R] > 0;\n";
  const std::string pair = "no_error;\ndeadlock_free;\ncounts_fit(1);\nreachable robot[1].command[R] == 0;\n"
                           "reachable robot[2].recv[R] > 0;\ninvariant robot[2].r[R] == 0 || robot[1].sent[R] == 1;\n";
  const std::string segregation =
      "no_error;\ndeadlock_free;\ncounts_fit(1);\nreachable robot[{f}].led == red;\ninvariant robot[{f}].led != green;\n"
      "invariant robot[0].led == red && robot[0].sent[R] == 1 && robot[0].motion == stop;\n"
      "latency robot[{f}].recv[R] ~> robot[{f}].led == red <= 3;\n"
      "AG (robot[{f}].recv[R] > 0 -> AF[<=2] robot[{f}].led != off);\nreachable robot[{g}].sent[R] > 0;\n"
      "invariant robot[{f}].quiet && robot[{f}].motion == stop && robot[{f}].led == red -> robot[{f}].env[R] == 1;\n"
      "reachable robot[{g}].quiet && robot[{g}].led == red;\n";
  const auto seg_props = [&](int f, int g) {
    return fmt::format(fmt::runtime(segregation), fmt::arg("f", f), fmt::arg("g", g));
  };
  const auto fsm_props = [](int f, int g) {
    return fmt::format(
        "deadlock_free;\nreachable robot[{f}].state == RED_STOP;\ninvariant robot[{f}].led != green;\n"
        "reachable robot[{g}].state == WHITE_MOVE_RAND;\ninvariant robot[{g}].state == INIT -> robot[{g}].sent[*] == 0;\n"
        "latency robot[{f}].recv[R] ~> robot[{f}].led == red <= 2;\nreachable robot[{g}].quiet && robot[{g}].led == red;\n"
        "AG (robot[{g}].recv[G] > 0 -> AF[<=2] robot[{g}].led != off);\n",
        fmt::arg("f", f), fmt::arg("g", g));
  };
  return {
      {"1 leader, 2 followers", {xt::kReceiver, xt::kReceiver},
       scenario_of("links = [[0, 1], [0, 2]]\n" + kLeaderR + kFollower + kFollower), small, 10, 4},
      {"1 leader, 2 followers, always", {xt::kReceiver, xt::kReceiver},
       scenario_of("hearing = \"always\"\nlinks = [[0, 1], [0, 2]]\n" + kLeaderR + kFollower + kFollower), small, 10,
       4},
      {"a follower hears a follower", {xt::kBeacon, xt::kReceiver},
       scenario_of("links = [[0, 1]]\n" + kFollower + kFollower),
       "no_error;\ndeadlock_free;\nreachable robot[1].r[R] > 0;\ninvariant robot[1].r[R] == 0 || robot[0].sent[R] == 1;\n",
       10, 4},
      {"a movable link", {xt::kMover},
       scenario_of("movable_links = [[0, 1]]\n" + kLeaderR + kFollower),
       "no_error;\ndeadlock_free;\nreachable robot[1].r[R] > 0 && robot[1].motion == straight;\n"
       "invariant robot[1].motion == stop || robot[1].motion == straight;\n",
       10, 5},
      {"1 leader, 2 followers, slow", {xt::kMover, xt::kReceiver},
       scenario_of("slow = true\nlinks = [[0, 1], [0, 2]]\n" + kLeaderR + kFollower + kFollower), small, 10, 4},
      {"changed-only", {xt::kHoarder},
       scenario_of("delivery = \"changed-only\"\nlinks = [[0, 1]]\n" + kLeaderR + kFollower),
       "no_error;\ncounts_fit(1);\nreachable robot[1].r[R] > 0;\ninvariant robot[1].r[R] <= 1;\n", 10, 4},
      {"a follower's message, changed-only", {xt::kBeacon, xt::kHoarder},
       scenario_of("hearing = \"always\"\ndelivery = \"changed-only\"\nlinks = [[0, 1]]\n" + kFollower + kFollower),
       "no_error;\ncounts_fit(1);\nreachable robot[1].r[R] > 0;\ninvariant robot[1].r[R] <= 1;\n", 10, 6},
      {"segregation: two leaders", {seg, seg}, scenario_file("two_leaders.toml"), seg_props(3, 4), 6, 4},
      {"segregation: a crowd", {seg}, scenario_file("crowd.toml"),
       "no_error;\ncounts_fit(2);\nreachable robot[2].led == red;\ninvariant robot[2].led != green;\n", 12, 5},
      // leader 0 -> follower 1 -> follower 2 (a movable link), and a green
      // leader 3 that follower 2 hears too
      {"segregation: a chain", {seg, seg},
       scenario_of("links = [[0, 1], [3, 2]]\nmovable_links = [[1, 2]]\n" + kLeaderR + kFollower + kFollower +
                   kLeaderG),
       seg_props(1, 1), 6, 4},
      {"segregation: a chain, changed-only", {seg, seg},
       scenario_of("delivery = \"changed-only\"\nhearing = \"always\"\nlinks = [[0, 1], [1, 2]]\n" + kLeaderR +
                   kFollower + kFollower),
       seg_props(2, 1), 6, 4},
      // FSMs: the paper's between two leaders; a colony passing red on to
      // an FSM that also hears green; the features FSM passing its
      // broadcast on to the unlatched one under changed-only delivery
      {"the segregation FSM: two leaders", {fsm_text("segregation"), fsm_text("segregation")},
       scenario_file("two_leaders.toml"), fsm_props(3, 4), 15, 5},
      {"a colony and an FSM", {seg, fsm_text("segregation")},
       scenario_of("links = [[0, 1], [3, 2]]\nmovable_links = [[1, 2]]\n" + kLeaderR + kFollower + kFollower +
                   kLeaderG),
       "no_error;\ndeadlock_free;\nreachable robot[2].state == RED_STOP;\nreachable robot[2].state == WHITE_MOVE_RAND;\n"
       "invariant robot[2].led != blue;\ninvariant robot[1].led != green;\n"
       "reachable robot[1].led == red && robot[2].event == RECV_RED;\nreachable robot[2].quiet && robot[2].led == green;\n"
       "reachable robot[2].state == GREEN_STOP && robot[2].event == RECV_GREEN;\ninvariant robot[2].state == INIT;\n",
       10, 4},
      {"the features FSM to the unlatched one, changed-only", {fsm_text(xt::kFeaturesFsm), fsm_text(xt::kUnlatchedFsm)},
       scenario_of("delivery = \"changed-only\"\nhearing = \"always\"\nlinks = [[0, 1], [1, 2]]\n" + kLeaderR +
                   kFollower + kFollower),
       "deadlock_free;\nreachable robot[2].state == RED;\ninvariant robot[2].event == none;\n"
       "reachable robot[1].state == C && robot[2].state == IDLE;\ninvariant robot[1].state == A -> robot[1].sent[*] == 0;\n"
       "reachable quiet;\n",
       15, 5},
  };
}

struct BuiltSwarm {
  std::vector<std::unique_ptr<xpmc::workload::Runnable>> colonies;
  std::vector<std::unique_ptr<kb::Fsm>> fsms;
  std::vector<kb::Controller> controllers;
};

BuiltSwarm build_swarm(const SwarmCase& c) {
  BuiltSwarm b;
  for (const auto& text : c.followers) {
    if (text.starts_with(kFsm)) {
      b.fsms.push_back(std::make_unique<kb::Fsm>(read_fsm(text)));
      b.controllers.push_back({nullptr, b.fsms.back().get()});
      continue;
    }
    b.colonies.push_back(xpmc::workload::load_text("follower.lulu", text));
    b.controllers.push_back({b.colonies.back()->compiled.get(), nullptr});
  }
  return b;
}

}  // namespace loops

TEST(SmtLoop, RobotTicksAgreeWithTheLoop) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& c : robot::cases()) {
    auto r = xpmc::workload::load_file(c.model);
    const xpmc::kilobot::Scenario scenario = robot::scenario_of(c);
    xpmc::model::Diagnostics d;
    xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{r->compiled.get(), nullptr},
                                  xpmc::kilobot::builtin_profile(), Mode::lulu, scenario, d);
    ASSERT_FALSE(d.has_errors());
    loops::expect_same_ticks(loop, Mode::lulu, 15, c.model + " " + c.scenario);
  }
}

// One test per swarm case, so that ctest spreads the slow ones over the cores.
constexpr int kSwarmCases = 14;

TEST(SmtLoop, EverySwarmCaseHasItsTickTest) { EXPECT_EQ(loops::swarm_cases().size(), std::size_t{kSwarmCases}); }

class SmtSwarmTicks : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(Cases, SmtSwarmTicks, ::testing::Range(0, kSwarmCases));

TEST_P(SmtSwarmTicks, AgreeWithTheSwarmLoop) {
  const auto cases = loops::swarm_cases();
  ASSERT_LT(static_cast<std::size_t>(GetParam()), cases.size());
  {
    const auto& c = cases[static_cast<std::size_t>(GetParam())];
    SCOPED_TRACE(c.what);
    auto b = loops::build_swarm(c);
    xpmc::model::Diagnostics d;
    xpmc::kilobot::SwarmLoop swarm(b.controllers, xpmc::kilobot::builtin_profile(), Mode::lulu, c.scenario, d);
    ASSERT_FALSE(d.has_errors()) << d.all().front().message;
    ASSERT_FALSE(xpmc::smt::swarm_unsupported(swarm, Theory::bitvector));
    loops::expect_same_ticks(swarm, Mode::lulu, c.tick_states, c.what);
  }
}

TEST(SmtSwarm, AgreesWithTheExplorer) {
  for (const auto& c : loops::swarm_cases()) {
    SCOPED_TRACE(c.what);
    auto b = loops::build_swarm(c);
    xpmc::model::Diagnostics d;
    ex::SwarmSystem system(b.controllers, xpmc::kilobot::builtin_profile(), Mode::lulu, c.scenario, d);
    ASSERT_FALSE(d.has_errors());
    const auto props = xt::parse_props(c.properties);
    ex::ExploreOptions eo;
    eo.max_states = 200000;
    auto explicit_checked = xt::check(system, props, eo);
    xpmc::kilobot::SwarmLoop swarm(b.controllers, xpmc::kilobot::builtin_profile(), Mode::lulu, c.scenario, d);
    // quantified formulas (quiet) over bit-vectors are slow: those with integers only
    std::vector<ex::Property> without_quiet;
    std::vector<ex::PropertyResult> explicit_without_quiet;
    for (std::size_t i = 0; i < props.properties.size(); ++i) {
      if (props.properties[i].text.find("quiet") != std::string::npos) continue;
      without_quiet.push_back(props.properties[i]);
      explicit_without_quiet.push_back(explicit_checked.verdicts[i]);
    }
    for (std::size_t i = 0; i < without_quiet.size(); ++i) explicit_without_quiet[i].property = &without_quiet[i];
    for (Theory theory : {Theory::integer, Theory::bitvector}) {
      const bool bv = theory == Theory::bitvector;
      xpmc::smt::Options o;
      o.depth = c.depth;
      o.theory = theory;
      auto report = xpmc::smt::check_swarm(swarm, Mode::lulu, bv ? without_quiet : props.properties, o, d);
      ASSERT_TRUE(report) << xpmc::model::render(d, *props.file);
      Verdicts v;
      v.explicit_results = bv ? explicit_without_quiet : explicit_checked.verdicts;
      v.smt = std::move(*report);
      expect_agree(v, fmt::format("{} ({})", c.what, xpmc::smt::to_string(theory)), o.depth);
      std::size_t decided = 0;
      for (const auto& res : v.smt.results) {
        decided += res.verdict != ex::Verdict::inconclusive ? 1 : 0;
        if (res.evidence) {  // replayed tick by tick through the swarm, and a path of the explorer's system
          EXPECT_EQ(res.evidence->swarm_ticks.size() + 1, res.evidence->robot_states.size());
          expect_a_path_of(system, *res.evidence, c.what);
        }
      }
      EXPECT_GT(decided, 0u) << c.what;
    }
  }
}

TEST(SmtSwarm, FindsTheOverflowOfTwoLeadersHeardEveryTick) {
  // kHoarder keeps every R: hearing two leaders in every tick, in_global_env
  // holds 2t after t ticks, and 256 first after tick 128.
  auto hoarder = xpmc::workload::load_text("hoarder.lulu", xt::kHoarder);
  const auto scenario = loops::scenario_of("hearing = \"always\"\nlinks = [[0, 2], [1, 2]]\n" + loops::kLeaderR +
                                           loops::kLeaderR + loops::kFollower);
  const std::vector<const CompiledModel*> models{hoarder->compiled.get()};
  xpmc::model::Diagnostics d;
  ex::SwarmSystem system(models, xpmc::kilobot::builtin_profile(), Mode::lulu, scenario, d);
  const auto props = xt::parse_props("counts_fit(255);\n");
  ex::ExploreOptions eo;
  eo.count_bound = 300;
  auto explicit_checked = xt::check(system, props, eo);
  ASSERT_EQ(explicit_checked.verdicts[0].verdict, ex::Verdict::violated);
  const auto explicit_length = explicit_checked.verdicts[0].evidence.front().states.size() - 1;
  EXPECT_EQ(explicit_length, 128u);
  xpmc::kilobot::SwarmLoop swarm(models, xpmc::kilobot::builtin_profile(), Mode::lulu, scenario, d);
  for (Theory theory : {Theory::integer, Theory::bitvector}) {
    xpmc::smt::Options o;
    o.depth = 130;
    o.theory = theory;
    auto report = xpmc::smt::check_swarm(swarm, Mode::lulu, props.properties, o, d);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->results[0].verdict, ex::Verdict::violated) << report->results[0].message;
    ASSERT_TRUE(report->results[0].evidence);
    EXPECT_EQ(report->results[0].evidence->length(), explicit_length);
    ASSERT_EQ(report->findings.size(), 1u);
    EXPECT_EQ(report->findings[0].trace.length(), explicit_length);
    EXPECT_NE(report->findings[0].message.find("robot 2: the count of R in in_global_env reaches 256"),
              std::string::npos)
        << report->findings[0].message;
  }
}

TEST(SmtSwarm, RefusesWhatItDoesNotEncode) {
  auto r = xpmc::workload::load_text("receiver.lulu", xt::kReceiver);
  const std::vector<const CompiledModel*> models{r->compiled.get()};
  auto scenario =
      loops::scenario_of("rate = { at_most = 1, per = 10 }\nlinks = [[0, 1]]\n" + loops::kLeaderR + loops::kFollower);
  xpmc::model::Diagnostics d;
  xpmc::kilobot::SwarmLoop swarm(models, xpmc::kilobot::builtin_profile(), Mode::lulu, scenario, d);
  const auto why = xpmc::smt::swarm_unsupported(swarm, Theory::integer);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("8 ticks"), std::string::npos) << *why;
  EXPECT_NE(why->find("robot 1"), std::string::npos) << *why;
  const auto props = xt::parse_props("no_error;\n");
  EXPECT_THROW(xpmc::smt::check_swarm(swarm, Mode::lulu, props.properties, {}, d), std::invalid_argument);
}

// --- FSMs in the robot's loop ---------------------------------------------------

namespace fsm {

struct Case {
  std::string what;
  std::string fsm;       // a built-in's name or an FSM file's text
  std::string scenario;  // a scenario's text
  std::string properties;
  std::uint32_t depth = 5;
  bool bv = true;  // also with bit-vectors (quiet over them is slow)
};

std::vector<Case> cases() {
  const std::string seg =
      "deadlock_free;\ninvariant led == white <-> motion != stop;\n"
      "invariant state == RED_STOP -> led == red && motion == stop && sent[R] == 1;\n"
      "reachable state == WHITE_MOVE_RAND && sent[G] == 1;\nreachable event == RECV_BLUE && state == BLUE_STOP;\n"
      "invariant event != none || state == INIT;\nlatency recv[R] ~> led == red <= 2;\nlatency recv[R] ~> led == red;\n"
      "AG (recv[G] > 0 -> AF[<=2] led != off);\nAG AF led == red;\ninvariant led != green;\n";
  const std::string seg_quiet = "reachable quiet && led == green;\ninvariant quiet -> motion == stop;\n";
  const std::string disp = "deadlock_free;\nreachable state == RED_LEFT && motion == left;\n"
                           "invariant state == WHITE_STOP -> led == white;\ninvariant event != none;\n"
                           "latency motion != stop ~> motion == stop;\nAG AF state == WHITE_STOP;\n"
                           "invariant led == off -> state == INIT;\n";
  const std::string features =
      "deadlock_free;\nreachable state == D && led == blue;\nreachable state == B && motion == left;\n"
      "reachable state == C && motion == right && sent[*] == 0;\ninvariant state == A -> led == off;\n"
      "invariant event != none;\nreachable event == CLOSE && state == A;\nlatency recv[R] ~> state != A;\n"
      "AG AF state == A;\nreachable state == B && motion == stop;\n";
  const std::string unlatched =
      "deadlock_free;\ninvariant event == none;\nreachable state == BLUE && motion == right;\n"
      "reachable state == IDLE && sent[B] == 1;\ninvariant state == RED -> motion == straight;\n"
      "latency recv[B] ~> state == BLUE;\nreachable state == IDLE && led == blue;\n";
  return {
      {"segregation, free", "segregation", "", seg + seg_quiet},
      {"segregation, only red", "segregation", "messages = [[], [\"R\"]]\n", seg + seg_quiet},
      {"segregation, slow", "segregation", "slow = true\n", seg_quiet + "reachable led == white;\n", 4, false},
      {"segregation, a repeated sequence", "segregation",
       "then = \"repeat\"\n[[tick]]\nmessages = [\"R\", \"G\"]\n[[tick]]\nmessages = []\n[[tick]]\nmessages = [\"B\"]\n", seg},
      {"segregation, a rate limit", "segregation",
       "messages = [[], [\"G\"], [\"B\"], [\"R\", \"B\"]]\nrate = { at_most = 1, per = 3 }\n", seg},
      {"dispersion, free", "dispersion", "", disp + "reachable quiet;\n"},
      {"dispersion, always near", "dispersion", "[answers]\nd_all = [\"S_all\"]\n", disp},
      {"dispersion, slow", "dispersion", "slow = true\n", disp + "reachable quiet && motion == stop;\n", 4, false},
      {"features, free", xt::kFeaturesFsm, "", features + "reachable quiet && state == C;\n"},
      {"features, a sequence then silence", xt::kFeaturesFsm,
       "then = \"silent\"\n[[tick]]\nmessages = [\"R\"]\nanswers = { l = \"l_B\", d_all = \"B_all\" }\n"
       "[[tick]]\nmessages = [\"G\", \"R\"]\n",
       features},
      {"features, slow", xt::kFeaturesFsm, "slow = true\n", "reachable state == D;\nreachable quiet && state == B;\n", 4,
       false},
      {"unlatched, free", xt::kUnlatchedFsm, "", unlatched + "reachable quiet && state == RED;\n"},
      {"unlatched, a rate limit", xt::kUnlatchedFsm, "rate = { at_most = 2, per = 4 }\n", unlatched},
  };
}

}  // namespace fsm

TEST(SmtLoop, FsmTicksAgreeWithTheLoop) {
  for (const auto& c : fsm::cases()) {
    SCOPED_TRACE(c.what);
    const auto machine = robot::read_fsm(c.fsm);
    const auto scenario = robot::scenario_text(c.scenario);
    xpmc::model::Diagnostics d;
    xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{nullptr, &machine}, xpmc::kilobot::builtin_profile(),
                                  Mode::lulu, scenario, d);
    ASSERT_FALSE(d.has_errors()) << d.all().front().message;
    ASSERT_FALSE(xpmc::smt::robot_unsupported(loop, Theory::bitvector));
    loops::expect_same_ticks(loop, Mode::lulu, 40, c.what);
  }
}

TEST(SmtFsm, AgreesWithTheExplorer) {
  std::size_t all_violated = 0, all_held = 0;
  for (const auto& c : fsm::cases()) {
    SCOPED_TRACE(c.what);
    const auto machine = robot::read_fsm(c.fsm);
    const auto scenario = robot::scenario_text(c.scenario);
    const xpmc::kilobot::Controller controller{nullptr, &machine};
    const auto& profile = xpmc::kilobot::builtin_profile();
    xpmc::model::Diagnostics d;
    ex::RobotSystem system(controller, profile, Mode::lulu, scenario, d);
    ASSERT_FALSE(d.has_errors());
    const auto props = xt::parse_props(c.properties);
    auto explicit_checked = xt::check(system, props);
    xpmc::kilobot::RobotLoop loop(controller, profile, Mode::lulu, scenario, d);
    for (Theory theory : {Theory::integer, Theory::bitvector}) {
      if (theory == Theory::bitvector && !c.bv) continue;
      xpmc::smt::Options o;
      o.depth = c.depth;
      o.theory = theory;
      o.induction = true;  // the invariants that hold, proved
      auto report = xpmc::smt::check_robot(loop, Mode::lulu, props.properties, o, d);
      ASSERT_TRUE(report) << xpmc::model::render(d, *props.file);
      Verdicts v;
      v.explicit_results = explicit_checked.verdicts;
      v.smt = std::move(*report);
      expect_agree(v, fmt::format("{} ({})", c.what, xpmc::smt::to_string(theory)), o.depth);
      std::size_t decided = 0, violated = 0;
      for (const auto& res : v.smt.results) {
        decided += res.verdict != ex::Verdict::inconclusive ? 1 : 0;
        violated += res.verdict == ex::Verdict::violated ? 1 : 0;
        if (res.evidence) {  // replayed tick by tick through the loop, and a path of the explorer's system
          EXPECT_EQ(res.evidence->ticks.size() + 1, res.evidence->robot_states.size());
          expect_a_path_of(system, *res.evidence, c.what);
        }
      }
      EXPECT_GT(decided, 0u);
      all_violated += violated;
      all_held += decided - violated;
    }
  }
  // both verdicts come out, decided by the SMT engine itself
  EXPECT_GT(all_violated, 10u);
  EXPECT_GT(all_held, 10u);
}

TEST(SmtFsm, NamesItsStatesAndEventsAndRefusesOtherAtoms) {
  const auto machine = *xpmc::kilobot::builtin_fsm("segregation");
  xpmc::model::Diagnostics d;
  xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{nullptr, &machine}, xpmc::kilobot::builtin_profile(),
                                Mode::lulu, {}, d);
  // an unknown name beside `state` is no symbol: an error, as in the explorer
  for (const char* text : {"invariant env[R] == 0;\n", "invariant r[R] == 0;\n"}) {
    const auto props = xt::parse_props(text);
    xpmc::model::Diagnostics pd;
    EXPECT_FALSE(xpmc::smt::check_robot(loop, Mode::lulu, props.properties, {}, pd)) << text;
    ASSERT_TRUE(pd.has_errors()) << text;
    EXPECT_NE(pd.all().front().message.find("an FSM robot knows state and event"), std::string::npos)
        << pd.all().front().message;
  }
  const auto props = xt::parse_props("reachable state == GREEN_STOP && event == RECV_GREEN;\n"
                                     "invariant state == INIT -> event == none;\n");
  xpmc::smt::Options o;
  o.depth = 3;
  o.induction = true;
  auto report = xpmc::smt::check_robot(loop, Mode::lulu, props.properties, o, d);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->results[0].verdict, ex::Verdict::holds) << report->results[0].message;
  ASSERT_TRUE(report->results[0].evidence);
  EXPECT_EQ(report->results[0].evidence->length(), 1u);
  EXPECT_EQ(report->results[1].verdict, ex::Verdict::holds) << report->results[1].message;
}
