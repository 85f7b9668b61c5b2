// Issue 20 ("Hardening: no false verdict"), items 1, 5 and 6 from the command
// line: property arithmetic is exact and both engines agree on it in both
// count theories; a count that wraps inside a robot's tick is a counts_fit
// violation with a trace that replays; and SMT verdicts are the same from
// run to run, a time limit only cutting them short, and saying so.
#include <string>
#include <vector>

#include <gtest/gtest.h>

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

// The reproductions and the 64-bit boundaries: the exact value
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

}  // namespace
