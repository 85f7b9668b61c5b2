// A check of TOML text before it reaches the TOML parser. Debian 12's toml++
// (3.3.0) fails an assertion, or reaches code it marks unreachable (undefined
// behaviour in a release build), on three kinds of invalid TOML that a
// mistyped file can contain; every TOML file xpmc reads (profiles,
// scenarios, FSMs, report specs) goes through this check first, so that
// those files get a located error instead:
//   - a character outside ASCII where TOML allows only ASCII: outside a
//     string and a comment (`é = 1`, `x = 1 é`);
//   - a table header whose `[` or `[[` is not followed by a key or `]`
//     (`[[[robot]]`, `[ # ...`, `[{x]`);
//   - a `}` where an array expects a value (`a = [}`, `a = [1, }`).
// Each is invalid TOML, so refusing it changes no valid file's meaning.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace xpmc::kilobot {

struct TomlTextProblem {
  std::uint32_t line = 1;    // 1-based
  std::uint32_t column = 1;  // 1-based, in code points (as TOML parsers count)
  std::string message;
};

/// The first such problem of `text`, or nothing.
std::optional<TomlTextProblem> toml_text_problem(std::string_view text);

}  // namespace xpmc::kilobot
