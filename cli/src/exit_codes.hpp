// Exit codes every xpmc command shares (docs/cli.md).
#pragma once

namespace xpmc::cli {

inline constexpr int kExitHolds = 0;         // every property holds / the input is fine
inline constexpr int kExitViolated = 1;      // a property is violated (a counterexample is printed)
inline constexpr int kExitBadInput = 2;      // bad input or usage (a diagnostic is printed)
inline constexpr int kExitInconclusive = 3;  // a state, depth, time or memory limit was reached first
inline constexpr int kExitInternal = 4;      // a bug: the engines disagree, or a found trace does not replay

}  // namespace xpmc::cli
