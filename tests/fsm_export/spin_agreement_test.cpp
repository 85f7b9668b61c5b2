// The SPIN agreement test: for every model of the Lulu corpus, the example,
// the hand-written models in models/ and a fixed set of generated ones, the
// Promela export run through SPIN's pan stores exactly as many states as a
// naive breadth-first search with model::Stepper (mode lulu) and xpmc's
// explorer reach configurations, error-marked and halted ones included,
// with pan built both plainly and with -DCOLLAPSE; and pan's verdicts agree
// with the search's and with xpmc's checker: an assertion violation exactly
// when an error configuration is reachable (no_error), an invalid end state
// exactly when a halted one is (deadlock_free); and, so that equal counts
// cannot hide a relabelling, the configurations a -DPRINTF pan prints are
// exactly the search's. A model whose search passes the cap is skipped,
// named as such; the coverage test says which were and that most of the
// corpus was compared. Needs `spin` and `cc` on PATH: without them the test
// skips, except under CI (CI=true), where it fails.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "fsm_export_testing.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/fsm_export/promela.hpp"

namespace {

namespace fs = std::filesystem;
using namespace xpmc::testing;

constexpr std::size_t kCap = 100000;          // corpus, example, models/
constexpr std::size_t kGeneratedCap = 20000;  // the generated models, to keep the run short
constexpr int kGenerated = 30;

// ---------------------------------------------------------------------------
// Generated models: small random colonies and P swarms (a fixed seed), with
// checking rules, every rule kind, programs listed twice and agents that
// share programs, so that they race for objects.

class ModelGenerator {
 public:
  explicit ModelGenerator(std::uint32_t seed) : rng_(seed) {}

  // Every other model is conservative: no rule makes an object out of e,
  // so no count exceeds its initial total and the state space is
  // finite; those get larger colonies.
  std::string model(int index) {
    conservative_ = index % 2 == 1;
    const bool swarm = coin(2);
    const int colonies = swarm && coin(2) ? 2 : 1;
    std::string out;
    std::vector<std::string> names;
    for (int c = 0; c < colonies; ++c) names.push_back("k" + std::to_string(index) + "c" + std::to_string(c));
    std::vector<std::string> colony_text;
    for (int c = 0; c < colonies; ++c) colony_text.push_back(colony(names[c], swarm));
    if (!swarm) return "pi = " + colony_text[0] + "\n";
    out = "pswarm = {\n    global_env = " + multiset(0, conservative_ ? 3 : 2) + ";\n    in_global_env = " + multiset(0, 2) +
          ";\n    out_global_env = " + multiset(0, 1) + ";\n    C = {" + list(names) + "};\n";
    for (int c = 0; c < colonies; ++c) out += "    " + names[c] + " = " + colony_text[c] + ";\n";
    return out + "}\n";
  }

 private:
  int below(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  bool coin(int n) { return below(n) == 0; }  // true once in n
  std::string object() {
    static const char* const pool[] = {"e", "e", "e", "a", "a", "b", "c"};
    return pool[below(7)];
  }
  static std::string list(const std::vector<std::string>& items) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
    return out;
  }
  std::string multiset(int lo, int hi) {
    std::vector<std::string> items(static_cast<std::size_t>(lo + below(hi - lo + 1)));
    for (auto& o : items) o = object();
    return "{" + list(items) + "}";
  }
  struct Simple {
    int kind = 0;  // 0 ->, 1 <->, 2 <=>, 3 <I=>, 4 <=O>
    std::string lhs, rhs;
  };
  static std::string text(const Simple& s) {
    static const char* const ops[] = {"->", "<->", "<=>", "<I=>", "<=O>"};
    return s.lhs + ops[s.kind] + s.rhs;
  }
  int kind(bool swarm) { return swarm && coin(4) ? 2 + below(3) : below(2); }
  // In a conservative model an evolution e->x becomes the swap e<->x.
  Simple fix(Simple s) const {
    if (conservative_ && s.kind == 0 && s.lhs == "e" && s.rhs != "e") s.kind = 1;
    return s;
  }

  // An agent's programs follow a random walk from its initial objects, so
  // that each program can apply after the one before it; a program is
  // often followed by its inverse, which walks back (and keeps many state
  // spaces finite). Checking rules get a random alternative.
  std::vector<std::string> walk(std::vector<std::string> current, bool swarm) {
    std::vector<std::string> programs;
    const int steps = 1 + below(3);
    for (int step = 0; step < steps; ++step) {
      std::vector<Simple> firsts;
      std::vector<std::optional<Simple>> alternatives;
      for (auto& held : current) {
        const Simple s = fix(Simple{kind(swarm), held, object()});
        held = s.rhs;
        firsts.push_back(s);
        alternatives.push_back(coin(3) ? std::optional<Simple>(fix(Simple{kind(swarm), coin(2) ? s.lhs : object(), object()}))
                                       : std::nullopt);
      }
      auto program = [&](bool inverse) {
        std::vector<std::string> rules;
        for (std::size_t r = 0; r < firsts.size(); ++r) {
          Simple f = firsts[r];
          if (inverse) std::swap(f.lhs, f.rhs);
          std::string rule = text(fix(f));
          if (alternatives[r]) rule += " / " + text(*alternatives[r]);
          rules.push_back(rule);
        }
        return "< " + list(rules) + " >";
      };
      programs.push_back(program(false));
      if (coin(2)) programs.push_back(program(true));
    }
    return programs;
  }

  std::string colony(const std::string& name, bool swarm) {
    const int n = 1 + below(conservative_ ? 3 : 2);
    const int agents = 1 + below(3);
    std::vector<std::string> agent_names;
    for (int a = 0; a < agents; ++a) agent_names.push_back(name + "g" + std::to_string(a));
    std::string out = "{\n        A = {a, b, c};\n        e = e;\n        f = f;\n        n = " + std::to_string(n) +
                      ";\n        env = " + multiset(conservative_ ? 1 : 0, conservative_ ? 5 : 3) + ";\n        B = {" + list(agent_names) + "};\n";
    std::vector<std::string> earlier;  // programs of earlier agents, to race with
    for (int a = 0; a < agents; ++a) {
      std::vector<std::string> held;
      for (int i = 0; i < n; ++i) held.push_back(object());
      std::vector<std::string> programs = walk(held, swarm);
      for (int more = below(3); more > 0; --more) {  // more walks from the start: choices
        const auto other = walk(held, swarm);
        programs.insert(programs.end(), other.begin(), other.end());
      }
      if (coin(5)) programs.push_back(programs[static_cast<std::size_t>(below(static_cast<int>(programs.size())))]);
      if (!earlier.empty() && coin(2)) {
        programs.push_back(earlier[static_cast<std::size_t>(below(static_cast<int>(earlier.size())))]);
      }
      earlier.insert(earlier.end(), programs.begin(), programs.end());
      out += "        " + agent_names[a] + " = ({" + list(held) + "}; " + list(programs) + ");\n";
    }
    return out + "    }";
  }

  std::mt19937 rng_;
  bool conservative_ = false;
};

// ---------------------------------------------------------------------------

enum class Origin { corpus, example, own, generated };

struct Case {
  std::string name;  // the test's name
  Origin origin = Origin::own;
  fs::path file;     // empty for a generated model
  std::string text;  // a generated model's text
  std::size_t cap = kCap;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string test_name(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return s;
}

std::vector<fs::path> own_models() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(tests_dir() / "models", ec)) {
    if (entry.path().extension() == ".lulu") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const auto& f : corpus_files()) cases.push_back({"corpus_" + test_name(f.stem().string()), Origin::corpus, f, {}, kCap});
  const fs::path example = source_dir() / "examples" / "light_follower.lulu";
  cases.push_back({"example_light_follower", Origin::example, example, {}, kCap});
  for (const auto& f : own_models()) cases.push_back({"models_" + test_name(f.stem().string()), Origin::own, f, {}, kCap});
  ModelGenerator generator(20240611);
  for (int i = 0; i < kGenerated; ++i) {
    cases.push_back({"generated_" + std::to_string(i), Origin::generated, {}, generator.model(i), kGeneratedCap});
  }
  return cases;
}

std::string text_of(const Case& c) { return c.file.empty() ? c.text : read_text(c.file); }

std::unique_ptr<CompiledFile> compile_case(const Case& c) {
  std::string error;
  auto f = compile_text(c.file.empty() ? c.name + ".lulu" : c.file.string(), text_of(c), error);
  EXPECT_TRUE(f != nullptr) << c.name << " does not load:\n" << error << "\n" << text_of(c);
  return f;
}

struct Tools {
  fs::path spin, cc;
};

// spin and cc from PATH; nothing (the test then skips, or fails under CI)
// when either is missing.
std::optional<Tools> find_tools(std::string& missing) {
  const auto spin = find_on_path("spin");
  const auto cc = find_on_path("cc");
  if (!spin) missing += "spin ";
  if (!cc) missing += "cc ";
  if (!spin || !cc) return std::nullopt;
  return Tools{*spin, *cc};
}

#define XPMC_REQUIRE_SPIN(tools)                                                                         \
  std::string missing_tools_;                                                                            \
  const auto tools = find_tools(missing_tools_);                                                         \
  if (!tools) {                                                                                          \
    if (in_ci()) FAIL() << "not on PATH under CI: " << missing_tools_ << "(scripts/debian-packages.txt)"; \
    GTEST_SKIP() << "not on PATH: " << missing_tools_ << "(install spin to run the SPIN cross-check)";   \
  }

class SpinAgreement : public ::testing::TestWithParam<Case> {};

TEST_P(SpinAgreement, StatesAndVerdicts) {
  const Case& c = GetParam();
  XPMC_REQUIRE_SPIN(tools);
  const auto f = compile_case(c);
  ASSERT_TRUE(f != nullptr);
  const Reference ref = explore(*f->compiled, c.cap);
  if (ref.over_cap) {
    std::cout << "[spin] " << c.name << ": skipped, state space not finite or too large (over " << c.cap
              << " states)\n";
    GTEST_SKIP() << "state space not finite or too large (over " << c.cap << " states)";
  }
  // xpmc's own explorer and checker: the states it stores and its verdicts
  // for no_error and deadlock_free, which pan must reproduce below.
  namespace ex = xpmc::explorer;
  ex::ColonySystem system(*f->compiled, xpmc::model::Mode::lulu);
  ex::ExploreOptions explore_options;
  explore_options.count_bound = 1u << 20;
  const ex::ExploreResult explored = ex::explore(system, explore_options);
  ASSERT_TRUE(explored.complete());
  EXPECT_EQ(explored.statistics.states, ref.states) << "the explorer and the naive search disagree";
  const xpmc::model::SourceFile props_file("spin.props", "no_error; deadlock_free");
  xpmc::model::Diagnostics props_diagnostics;
  const auto props = ex::parse_properties(props_file, props_diagnostics);
  const auto checker = ex::PropertyChecker::bind(props, system, props_diagnostics);
  ASSERT_TRUE(checker);
  const auto verdicts = checker->check(explored);
  ASSERT_EQ(verdicts.size(), 2u);
  const bool xpmc_error = verdicts[0].verdict == ex::Verdict::violated;
  const bool xpmc_halted = verdicts[1].verdict == ex::Verdict::violated;
  EXPECT_EQ(xpmc_error, ref.any_error);
  EXPECT_EQ(xpmc_halted, ref.any_halted);

  xpmc::fsm_export::PromelaOptions options;
  options.source_name = c.file.empty() ? c.name : c.file.filename().string();
  const std::string promela = xpmc::fsm_export::to_promela(*f->compiled, options);

  TempDir dir(c.name);
  const std::string generated = spin_generate(tools->spin, dir.path(), promela);
  if (!generated.empty()) dir.keep();
  ASSERT_TRUE(generated.empty()) << generated << "\nkept in " << dir.path();
  std::string line = "[spin] " + c.name + ": reference " + std::to_string(ref.states) + " states";
  for (const std::string extra : {"", " -DCOLLAPSE"}) {
    SCOPED_TRACE("pan built with -O2 -DSAFETY" + extra);
    const PanRun run = run_pan(tools->cc, dir.path(), "-O2 -DSAFETY" + extra, ref.states);
    if (!run.failure.empty()) dir.keep();
    ASSERT_TRUE(run.failure.empty()) << run.failure << "\nkept in " << dir.path();
    EXPECT_EQ(run.stored, ref.states) << run.output;
    EXPECT_EQ(run.stored, explored.statistics.states) << "xpmc verify and pan disagree\n" << run.output;
    EXPECT_EQ(run.assertion_violated, ref.any_error) << "no_error: pan disagrees\n" << run.output;
    EXPECT_EQ(run.invalid_end_state, ref.any_halted) << "deadlock_free: pan disagrees\n" << run.output;
    EXPECT_EQ(run.assertion_violated, xpmc_error) << "no_error: pan and xpmc disagree\n" << run.output;
    EXPECT_EQ(run.invalid_end_state, xpmc_halted) << "deadlock_free: pan and xpmc disagree\n" << run.output;
    line += ", pan" + extra + " " + std::to_string(run.stored);
  }

  // Equal counts could still hide a relabelling: the same export with
  // print_states, under a -DPRINTF pan, prints the configuration every
  // step reaches; with the initial one they must be exactly the
  // reference's configurations (and pan stores as many states).
  options.print_states = true;
  const fs::path printing = dir.path() / "print";
  fs::create_directories(printing);
  const std::string generated_print =
      spin_generate(tools->spin, printing, xpmc::fsm_export::to_promela(*f->compiled, options));
  ASSERT_TRUE(generated_print.empty()) << generated_print;
  // -O0: this pan only has to run once, so compiling fast matters more
  const PanRun printed = run_pan(tools->cc, printing, "-O0 -DSAFETY -DPRINTF", ref.states);
  if (!printed.failure.empty()) dir.keep();
  ASSERT_TRUE(printed.failure.empty()) << printed.failure << "\nkept in " << dir.path();
  const auto variables = xpmc::fsm_export::promela_variables(*f->compiled);
  auto state_line = [&](const xpmc::model::Configuration& config) {
    std::string out = "xpmc-state";
    for (const auto& v : variables) out += " " + std::to_string(v.value(*f->compiled, config));
    return out;
  };
  std::set<std::string> expected;
  for (const auto& words : ref.configurations) expected.insert(state_line(xpmc::model::Configuration{words}));
  EXPECT_EQ(expected.size(), ref.states) << "two configurations give the same values: the variables miss a word";
  std::set<std::string> reached = printed.printed;
  reached.insert(state_line(f->compiled->initial()));
  EXPECT_EQ(printed.stored, ref.states);
  std::vector<std::string> missing, extra;
  std::set_difference(expected.begin(), expected.end(), reached.begin(), reached.end(), std::back_inserter(missing));
  std::set_difference(reached.begin(), reached.end(), expected.begin(), expected.end(), std::back_inserter(extra));
  std::string names = "variables:";
  for (const auto& v : variables) names += " " + v.name;
  EXPECT_TRUE(missing.empty()) << missing.size() << " reference configurations pan never reached, e.g.\n"
                               << missing.front() << "\n" << names;
  EXPECT_TRUE(extra.empty()) << extra.size() << " configurations pan reached that the reference does not, e.g.\n"
                             << extra.front() << "\n" << names;
  line += ", printed configurations " + std::string(missing.empty() && extra.empty() ? "equal" : "differ");
  line += std::string(", no_error ") + (ref.any_error ? "fails" : "holds") + ", deadlock_free " +
          (ref.any_halted ? "fails" : "holds");
  std::cout << line << "\n";
  if (HasFailure()) {
    dir.keep();
    std::cout << "  (the Promela model and pan's output are kept in " << dir.path().string() << ")\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Models, SpinAgreement, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

// Which models the agreement test compares and which it skips, without
// running SPIN: most of the corpus must be compared, every hand-written
// model but the unbounded_* ones (which must be skipped), and at least half
// of the generated ones.
TEST(SpinAgreementCoverage, WhichModelsAreCompared) {
  XPMC_REQUIRE_CORPUS();
  std::size_t corpus = 0, corpus_compared = 0, generated_compared = 0;
  std::vector<std::string> skipped;
  for (const Case& c : all_cases()) {
    const auto f = compile_case(c);
    if (!f) continue;
    const Reference ref = explore(*f->compiled, c.cap);
    const bool unbounded_by_design = c.origin == Origin::own && c.file.stem().string().rfind("unbounded", 0) == 0;
    if (c.origin == Origin::own || c.origin == Origin::example) {
      EXPECT_EQ(ref.over_cap, unbounded_by_design) << c.name;
    }
    if (ref.over_cap) skipped.push_back(c.name);
    if (c.origin == Origin::corpus) {
      ++corpus;
      corpus_compared += !ref.over_cap;
    }
    if (c.origin == Origin::generated) generated_compared += !ref.over_cap;
  }
  std::cout << "[spin] compared " << corpus_compared << " of " << corpus << " corpus models and "
            << generated_compared << " of " << kGenerated << " generated ones; skipped as not finite or too large:";
  for (const auto& s : skipped) std::cout << " " << s;
  std::cout << (skipped.empty() ? " none\n" : "\n");
  EXPECT_GE(corpus_compared * 5, corpus * 4) << "fewer than 80% of the corpus models are compared";
  EXPECT_GE(generated_compared * 2, static_cast<std::size_t>(kGenerated));
}

}  // namespace
