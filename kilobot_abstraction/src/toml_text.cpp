#include "xpmc/kilobot_abstraction/toml_text.hpp"

#include <vector>

#include <fmt/format.h>

namespace xpmc::kilobot {

namespace {

bool bare_key_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

class Scanner {
 public:
  explicit Scanner(std::string_view text) : t_(text) {}

  std::optional<TomlTextProblem> run() {
    if (t_.substr(0, 3) == "\xEF\xBB\xBF") advance(3);  // a byte-order mark
    while (i_ < t_.size() && !problem_) step();
    return problem_;
  }

 private:
  void step() {
    const char c = t_[i_];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) return fail("a character outside ASCII outside a string or a comment (TOML allows it only there)");
    if (c == '#') return skip_comment();
    if (c == '"' || c == '\'') {
      expect_value_ = false;
      after_open_ = false;
      return skip_string(c);
    }
    if (c == '\n') {
      if (stack_.empty()) expect_value_ = false;
      return advance(1);
    }
    if (c == ' ' || c == '\t' || c == '\r') return advance(1);
    if (after_open_ && c == '}') return fail("'}' where the array expects a value or ']'");
    after_open_ = false;
    if (c == '[') {
      if (stack_.empty() && !expect_value_) return header();
      stack_.push_back('[');
      expect_value_ = false;
      after_open_ = true;
      return advance(1);
    }
    if (c == '{') {
      stack_.push_back('{');
      expect_value_ = false;
      return advance(1);
    }
    if (c == ']' || c == '}') {
      if (!stack_.empty() && stack_.back() == (c == ']' ? '[' : '{')) stack_.pop_back();
      return advance(1);
    }
    if (c == ',') {
      if (!stack_.empty() && stack_.back() == '[') after_open_ = true;
      return advance(1);
    }
    if (c == '=') {
      expect_value_ = true;
      return advance(1);
    }
    expect_value_ = false;  // a scalar value, or a key
    advance(1);
  }

  // `[` or `[[` at the start of a line: a key (bare or quoted) or `]` must follow.
  void header() {
    advance(1);
    if (i_ < t_.size() && t_[i_] == '[') advance(1);
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t')) advance(1);
    if (i_ >= t_.size()) return;  // the parser reports the end of the file
    const char c = t_[i_];
    if (bare_key_char(c) || c == '"' || c == '\'' || c == ']') return;
    fail(fmt::format("a table header needs a key after its '['{}",
                     static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f
                         ? fmt::format(", not '{}'", c)
                         : std::string()));
  }

  void skip_comment() {
    while (i_ < t_.size() && t_[i_] != '\n') advance(1);
  }

  void skip_string(char quote) {
    const bool triple = t_.substr(i_, 3) == std::string(3, quote);
    advance(triple ? 3 : 1);
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (quote == '"' && c == '\\') {  // an escape: the quote or backslash after it is no end
        advance(1);
        if (i_ < t_.size() && (t_[i_] == '"' || t_[i_] == '\\')) advance(1);
        continue;  // any other character is looked at as itself
      }
      if (!triple && c == '\n') return;  // an unterminated string: the parser says so
      // toml++ asks its broken whitespace table about a string's characters
      // too: after a backslash, and when an error makes it look ahead for
      // the end of a token, which can run into a string
      if (risky_code_point()) {
        return fail(fmt::format("U+{:04X} in a string: the TOML parser (toml++ 3.3) cannot read it safely; write it "
                                "as \\u{:04X} in a \"...\" string",
                                code_point(), code_point()));
      }
      if (c == quote && (!triple || t_.substr(i_, 3) == std::string(3, quote))) {
        advance(triple ? 3 : 1);
        // up to two more quotes close a multi-line string (`""""` ends with one)
        while (triple && i_ < t_.size() && t_[i_] == quote) advance(1);
        return;
      }
      advance(1);
    }
  }

  // The code point that starts at i_ (UTF-8; 0xFFFD for a broken sequence).
  std::uint32_t code_point() const {
    const auto b = [&](std::size_t k) { return i_ + k < t_.size() ? static_cast<unsigned char>(t_[i_ + k]) : 0u; };
    const unsigned u = b(0);
    if (u < 0x80) return u;
    if ((u & 0xE0) == 0xC0 && (b(1) & 0xC0) == 0x80) return ((u & 0x1Fu) << 6) | (b(1) & 0x3Fu);
    if ((u & 0xF0) == 0xE0 && (b(1) & 0xC0) == 0x80 && (b(2) & 0xC0) == 0x80) {
      return ((u & 0x0Fu) << 12) | ((b(1) & 0x3Fu) << 6) | (b(2) & 0x3Fu);
    }
    return 0xFFFD;
  }
  // toml++ 3.3.0's is_non_ascii_horizontal_whitespace reaches unreachable
  // code for these code points (its table has holes there).
  bool risky_code_point() const {
    if (static_cast<unsigned char>(t_[i_]) < 0x80) return false;
    const std::uint32_t c = code_point();
    return (c >= 0xA1 && c <= 0x499) || (c >= 0x2C5E && c <= 0x2FFF) || (c >= 0x3001 && c <= 0x3057) ||
           (c >= 0xFB26 && c <= 0xFEFE);
  }

  void advance(std::size_t n) {
    for (std::size_t k = 0; k < n && i_ < t_.size(); ++k, ++i_) {
      const auto u = static_cast<unsigned char>(t_[i_]);
      if (t_[i_] == '\n') {
        ++line_;
        column_ = 1;
      } else if ((u & 0xC0) != 0x80) {  // a code point starts here
        ++column_;
      }
    }
  }

  void fail(std::string message) {
    problem_ = TomlTextProblem{line_, column_, std::move(message)};
  }

  std::string_view t_;
  std::size_t i_ = 0;
  std::uint32_t line_ = 1, column_ = 1;
  std::vector<char> stack_;  // the arrays and inline tables of the value being read
  bool expect_value_ = false;  // after '=': a value comes
  bool after_open_ = false;    // after an array's '[' or ',': a value or ']' comes
  std::optional<TomlTextProblem> problem_;
};

}  // namespace

std::optional<TomlTextProblem> toml_text_problem(std::string_view text) { return Scanner(text).run(); }

}  // namespace xpmc::kilobot
