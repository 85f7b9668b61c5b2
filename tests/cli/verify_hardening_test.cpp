// Issue 20 ("Hardening: no false verdict"), items 1, 5 and 6 from the command
// line: property arithmetic is exact and both engines agree on it in both
// count theories; a count that wraps inside a robot's tick is a counts_fit
// violation with a trace that replays; and SMT verdicts are the same from
// run to run, a time limit only cutting them short, and saying so.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "verify_command.hpp"
#include "verify_testing.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

using xpmc::cli::VerifyOptions;
using xpmc::testing::contains;
using xpmc::testing::verify;

const std::string kLightFollower = std::string(XPMC_SOURCE_DIR) + "/examples/light_follower.lulu";

VerifyOptions both(const std::string& property, const std::string& theory) {
  VerifyOptions o;
  o.file = kLightFollower;
  o.engine = "both";
  o.theory = theory;
  o.properties = {property};
  return o;
}

// The issue's reproductions and the 64-bit boundaries: the exact value
// decides, in the explorer and in the SMT engine with integers and with
// bit-vectors, and the engines agree (exit 4 when they do not).
TEST(Hardening, Item1_PropertyArithmeticIsExactInBothEngines) {
  struct Case {
    std::string property;
    int code;
  };
  const std::vector<Case> cases = {
      // the issue: 2^63 is not negative, and neither is command[e] + 2^63 - 2
      {"invariant 9223372036854775807 + 1 < 0", xpmc::cli::kExitViolated},
      {"invariant command[e] + 9223372036854775806 < 0", xpmc::cli::kExitViolated},
      // INT64_MIN, and its negation, 2^63 (the library tests go further)
      {"invariant 0 - 9223372036854775807 - 1 < 0", xpmc::cli::kExitHolds},
      {"invariant 0 - (0 - 9223372036854775807 - 1) == 9223372036854775807 + 1", xpmc::cli::kExitHolds},
  };
  for (const std::string theory : {"int", "bv"}) {
    for (const auto& c : cases) {
      const auto r = verify(both(c.property, theory));
      EXPECT_EQ(r.code, c.code) << theory << ": " << c.property << "\n" << r.out << r.err;
      EXPECT_FALSE(contains(r.err, "internal error")) << theory << ": " << c.property << "\n" << r.err;
      EXPECT_FALSE(contains(r.err, "runtime error")) << theory << ": " << c.property << "\n" << r.err;
    }
  }
}

// A literal past 2^63 - 1 does not fit at all: a located error, exit 2, in
// every engine.
TEST(Hardening, Item1_ALiteralThatDoesNotFitIsALocatedError) {
  for (const std::string engine : {"explicit", "smt", "both"}) {
    for (const std::string literal : {"9223372036854775808", "18446744073709551616", "99999999999999999999999"}) {
      VerifyOptions o = both("invariant command[e] + " + literal + " > 0", "bv");
      o.engine = engine;
      const auto r = verify(o);
      EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << engine << " " << literal << r.out << r.err;
      EXPECT_TRUE(contains(r.err, "<property 1>:1:24: error: integer " + literal +
                                      " is too large (at most 9223372036854775807) [property-integer-range]"))
          << engine << " " << literal << r.err;
    }
  }
}

// Item 5 from the command line: the issue's copy of the segregation robot
// with 255 R waiting. The SMT engine with bit-vectors reports the wrap inside
// tick 1 as the counts_fit violation (it was "internal error: tick 1 ... no
// successor", exit 4), and its trace replays. And a colony whose count passes
// 255 in the middle of a step: --engine both takes the wrap the explorer
// cannot see as the verdict, not as a disagreement.
TEST(Hardening, Item5_AWrapInsideAStepIsTheViolationAndItsTraceReplays) {
  const auto dir = xpmc::testing::temp_dir("hardening_item5");
  std::string model = xpmc::testing::read_text(std::string(XPMC_SOURCE_DIR) + "/examples/segregation.lulu");
  std::string rs;
  for (int i = 0; i < 255; ++i) rs += i == 0 ? "R" : ", R";
  const std::string empty = "in_global_env = {};";
  ASSERT_NE(model.find(empty), std::string::npos);
  model.replace(model.find(empty), empty.size(), "in_global_env = {" + rs + "};");
  VerifyOptions o;
  o.file = xpmc::testing::write(dir, "segregation_255.lulu", model);
  o.robot = true;
  o.engine = "smt";
  o.theory = "bv";
  o.depth = 3;
  o.properties = {"counts_fit(255)"};
  o.trace_dir = (dir / "robot").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_FALSE(contains(r.err, "internal error")) << r.err;
  EXPECT_TRUE(contains(r.out, "the count of R in in_global_env reaches 256 as the tick's messages arrive, inside tick 1"))
      << r.out;
  EXPECT_FALSE(contains(r.out, "a terminal state: it stays so forever")) << r.out;  // the loop goes on past a wrap
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = xpmc::testing::replay(o.file, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << rr.out << rr.err;
    EXPECT_TRUE(contains(rr.out, "every tick is allowed and gives the recorded state")) << rr.out << rr.err;
    ++traces;
  }
  EXPECT_EQ(traces, 2u);  // the firmware-overflow finding and the property's counterexample

  std::string xs;
  for (int i = 0; i < 255; ++i) xs += i == 0 ? "x" : ", x";
  VerifyOptions c;
  c.file = xpmc::testing::write(dir, "peak.lulu",
                                "pi = {\n    A = {x};\n    e = e;\n    f = f;\n    n = 1;\n    env = {" + xs +
                                    "};\n    B = {put, take};\n        put = ({x}; < x<->e >);\n"
                                    "        take = ({e}; < e<->x >);\n}\n");
  c.engine = "both";
  c.theory = "bv";
  c.properties = {"counts_fit(255)"};
  c.trace_dir = (dir / "colony").string();
  const auto b = verify(c);
  EXPECT_EQ(b.code, xpmc::cli::kExitViolated) << b.out << b.err;
  EXPECT_FALSE(contains(b.err, "disagree")) << b.err;
  EXPECT_TRUE(contains(b.out, "reaches 256 in the middle of step 1")) << b.out;
  EXPECT_TRUE(contains(b.out, "(explicit: every count of the 2 states fits in 255; its states are those between steps"))
      << b.out;
  for (const auto& entry : std::filesystem::directory_iterator(c.trace_dir)) {
    const auto rr = xpmc::testing::replay(c.file, entry.path().string());
    EXPECT_NE(rr.code, xpmc::cli::kExitBadInput) << entry.path() << rr.out << rr.err;
    EXPECT_TRUE(contains(rr.out, "every step applies")) << rr.out << rr.err;
  }
  // with integers nothing wraps: both engines say it holds
  c.theory = "int";
  c.trace_dir.clear();
  EXPECT_EQ(verify(c).code, xpmc::cli::kExitHolds);
}

// The verdict lines of a run's report (its timings left out).
std::string verdict_lines(const std::string& out) {
  std::string lines;
  std::size_t at = 0;
  while (at < out.size()) {
    std::size_t end = out.find('\n', at);
    if (end == std::string::npos) end = out.size();
    const std::string line = out.substr(at, end - at);
    if (!line.starts_with("smt: encoded") && !line.starts_with("verify ")) lines += line + "\n";
    at = end + 1;
  }
  return lines;
}

// The issue's reproduction from the command line: the same report every
// time, with the diameter found; and --time-limit, which the SMT engine now
// obeys too, cuts it short and says so.
TEST(Hardening, Item6_SmtVerdictsAreReproducibleAndATimeLimitSaysSo) {
  const std::string corpus = XPMC_CORPUS_DIR;
  const std::string model = corpus + "/lulu_pcol_sim_c__pcol_decrement_fail.lulu";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "Lulu corpus not found at " << corpus;
  VerifyOptions o;
  o.file = model;
  o.engine = "smt";
  o.depth = 6;
  o.properties = {"no_error", "counts_fit(255)"};
  const auto first = verify(o);
  EXPECT_EQ(first.code, xpmc::cli::kExitHolds) << first.out << first.err;
  EXPECT_TRUE(contains(first.out, "every reachable configuration lies within 4 steps")) << first.out;
  EXPECT_TRUE(contains(first.out, "Z3 resource units")) << first.out;
  const auto again = verify(o);
  EXPECT_EQ(again.code, first.code);
  EXPECT_EQ(verdict_lines(again.out), verdict_lines(first.out));
  o.time_limit = 1e-9;
  const auto cut = verify(o);
  EXPECT_EQ(cut.code, xpmc::cli::kExitInconclusive) << cut.out << cut.err;
  // --time-limit counts loading too (item 14): so tiny a limit may stop the run there, and says so
  EXPECT_TRUE(contains(cut.out, "the time limit of 1e-09 s (--time-limit) ran out") ||
              contains(cut.err, "time limit reached while loading"))
      << cut.out << cut.err;
  // a deterministic budget cuts at the same place every time
  o.time_limit = 0;
  o.rlimit = 600;
  const auto budget = verify(o);
  EXPECT_EQ(budget.code, xpmc::cli::kExitInconclusive) << budget.out << budget.err;
  EXPECT_TRUE(contains(budget.out, "the resource limit of 600 Z3 units per property (--rlimit) ran out")) << budget.out;
  EXPECT_TRUE(contains(budget.out, "600 Z3 units per property")) << budget.out;  // in the settings line
  EXPECT_EQ(verdict_lines(verify(o).out), verdict_lines(budget.out));
  // the command line's default for the probe is the engine's
  EXPECT_EQ(VerifyOptions{}.probe_rlimit, xpmc::smt::kDefaultProbeRlimit);
}

}  // namespace
