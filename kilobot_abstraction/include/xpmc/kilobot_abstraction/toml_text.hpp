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
//   - a `}` where an array expects a value (`a = [}`, `a = [1, }`);
//   - in a string, a code point of U+00A1..U+0499 (accented Latin letters
//     among them), U+2C5E..U+2FFF, U+3001..U+3057 or U+FB26..U+FEFE:
//     toml++'s whitespace table has holes there, and it asks that table
//     about a string's characters after a backslash and when an error makes
//     it look ahead for the end of a token.
// The first three are invalid TOML. The last is valid TOML, refused all the
// same with the \uXXXX escape to write instead (the message says so): a
// "\u00E9" in a "..." string reads as the same text. Comments may hold any
// character.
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
