// The escapers of model/escape.hpp against hostile inputs (issue 20, items
// 11 and 12): quotes, backslashes, trigraphs, comment ends, newlines, NUL,
// control characters and invalid UTF-8. Each escaper's output is read back
// the way its language reads it (a C literal decoded, a Graphviz label
// unescaped) or held to what its language forbids.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "xpmc/model/escape.hpp"

namespace {

namespace esc = xpmc::model::escape;
using namespace std::string_literals;

// Every trigraph, and three question marks (written apart: this file is
// compiled with -Wtrigraphs).
std::string trigraphs() {
  std::string out;
  for (char c : std::string("=/()'<!>-")) out += std::string("?") + "?" + c;
  return out + "?" "?" "?";
}

// The hostile strings every escaper is tried on.
std::vector<std::string> hostile() {
  return {
      "plain",
      "",
      "a \"quoted\" 'word'",
      "back\\slash\\",
      "we?" "?/q",  // a trigraph that ends a C string under -trigraphs
      trigraphs(),
      "end */ of comment /* and start",
      "*/",
      "line\nbreak\r\nand\ttab",
      "nul\0inside"s,
      "\x1b[31mred\x1b[0m\x07",  // a terminal's colour and bell
      "del\x7f",
      "\xff\xfe invalid",
      "trunc\xe2\x82",               // a sequence cut short
      "\xc0\xaf overlong slash",     // an overlong '/'
      "\xed\xa0\x80 surrogate",      // a UTF-16 surrogate
      "\xf4\x90\x80\x80 too big",    // past U+10FFFF
      "\xc2\x9b csi",                // U+009B, a terminal's one-byte CSI
      "\xe2\x80\xae reversed",       // U+202E RIGHT-TO-LEFT OVERRIDE
      "caf\xc3\xa9 \xe2\x86\x92 ok",  // valid UTF-8 (é, an arrow)
      "<script>alert('x')</script> & co",
      "\\n\\l\\N not escapes",
  };
}

bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = esc::utf8_length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

bool has_control(const std::string& s, std::string_view allowed = "") {
  for (char c : s) {
    const auto b = static_cast<unsigned char>(c);
    if ((b < 0x20 || b == 0x7f) && allowed.find(c) == std::string_view::npos) return true;
  }
  return false;
}

// Reads a sequence of C string literals back as C99 does (adjacent
// literals joined; the escapes c_string writes, and no trigraphs left).
std::optional<std::string> read_c_literals(const std::string& code) {
  std::string out;
  std::size_t i = 0;
  bool any = false;
  while (i < code.size()) {
    if (code[i] == ' ' || code[i] == '\n') {
      ++i;
      continue;
    }
    if (code[i] != '"') return std::nullopt;
    any = true;
    for (++i;; ++i) {
      if (i >= code.size() || code[i] == '\n') return std::nullopt;  // unterminated
      const char c = code[i];
      if (c == '"') {
        ++i;
        break;
      }
      if (c == '?' && i + 1 < code.size() && code[i + 1] == '?') return std::nullopt;  // a trigraph could form
      if (c != '\\') {
        out += c;
        continue;
      }
      const char e = code.at(++i);
      if (e == '"' || e == '\\' || e == '?') {
        out += e;
      } else if (e == 'n') {
        out += '\n';
      } else if (e >= '0' && e <= '7') {
        int v = 0;
        for (int k = 0; k < 3 && i < code.size() && code[i] >= '0' && code[i] <= '7'; ++k, ++i) v = v * 8 + (code[i] - '0');
        --i;
        out += static_cast<char>(v);
      } else {
        return std::nullopt;
      }
    }
  }
  if (!any) return std::nullopt;
  return out;
}

// Reads a Graphviz label back: "\\" is a backslash, "\n" a line break.
std::string read_dot_label(const std::string& label) {
  std::string out;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] == '\\' && i + 1 < label.size()) {
      ++i;
      out += label[i] == 'n' ? '\n' : label[i];
    } else {
      out += label[i];
    }
  }
  return out;
}

TEST(Hardening, Item11_CStringReadsBackExactlyAndFormsNoTrigraph) {
  for (const auto& s : hostile()) {
    const std::string lit = esc::c_string(s);
    EXPECT_FALSE(has_control(lit, "\n")) << lit;
    EXPECT_EQ(lit.find("??"), std::string::npos) << lit;
    const auto back = read_c_literals(lit);
    ASSERT_TRUE(back.has_value()) << lit;
    EXPECT_EQ(*back, s) << lit;
  }
  EXPECT_EQ(esc::c_string("we?" "?/q"), "\"we\\?\\?/q\"");
  EXPECT_EQ(esc::c_string("\x01" "7"), "\"\\0017\"");  // three octal digits: the 7 stays a 7
}

TEST(Hardening, Item11_CCommentCannotEndOrNestOrSpliceTheComment) {
  for (const auto& s : hostile()) {
    const std::string c = esc::c_comment(s);
    EXPECT_EQ(c.find("*/"), std::string::npos) << c;
    EXPECT_EQ(c.find("/*"), std::string::npos) << c;
    EXPECT_EQ(c.find("??"), std::string::npos) << c;
    EXPECT_FALSE(has_control(c)) << c;
    EXPECT_TRUE(valid_utf8(c)) << c;
  }
  EXPECT_EQ(esc::c_comment("a */ b /* c ?" "?/"), "a * / b / * c ? ?/");
  EXPECT_EQ(esc::c_comment("two\nlines\x1b"), "two\\nlines\\x1b");
  EXPECT_EQ(esc::c_comment("caf\xc3\xa9"), "caf\xc3\xa9");
}

TEST(Hardening, Item11_DotLabelShowsItsTextAndNoGraphvizEscape) {
  for (const auto& s : hostile()) {
    const std::string label = esc::dot_label(s);
    EXPECT_FALSE(has_control(label)) << label;
    EXPECT_TRUE(valid_utf8(label)) << label;
    // what Graphviz shows: the text's line breaks, and its other controls in the visible notation
    const std::string shown = read_dot_label(label);
    EXPECT_FALSE(has_control(shown, "\n")) << label;
    EXPECT_EQ(std::count(shown.begin(), shown.end(), '\n'), std::count(s.begin(), s.end(), '\n')) << label;
  }
  EXPECT_EQ(esc::dot_label("a\\N\nb"), "a\\\\N\\nb");
  EXPECT_EQ(read_dot_label(esc::dot_label("a\\N\nb\x1b")), "a\\N\nb\\x1b");
}

TEST(Hardening, Item11_HtmlHasNoMarkupNorAnythingXmlForbids) {
  for (const auto& s : hostile()) {
    const std::string h = esc::html(s);
    EXPECT_FALSE(has_control(h, "\t\n")) << h;
    EXPECT_TRUE(valid_utf8(h)) << h;
    for (char c : {'<', '>', '"', '\''}) EXPECT_EQ(h.find(c), std::string::npos) << h;
    for (std::size_t at = h.find('&'); at != std::string::npos; at = h.find('&', at + 1)) {
      const std::string_view rest = std::string_view(h).substr(at);
      EXPECT_TRUE(rest.starts_with("&amp;") || rest.starts_with("&lt;") || rest.starts_with("&gt;") ||
                  rest.starts_with("&quot;") || rest.starts_with("&#39;"))
          << h;
    }
  }
  EXPECT_EQ(esc::html("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
  EXPECT_EQ(esc::html("nul\0\x1b\xff"s), "nul\\x00\\x1b\\xff");
}

TEST(Hardening, Item11_Utf8ReplacesOnlyInvalidBytes) {
  for (const auto& s : hostile()) {
    const std::string u = esc::utf8(s);
    EXPECT_TRUE(valid_utf8(u)) << u;
    if (valid_utf8(s)) {
      EXPECT_EQ(u, s);
    }
  }
  EXPECT_EQ(esc::utf8("a\xff" "b"), "a\xef\xbf\xbd" "b");
  EXPECT_EQ(esc::utf8("\xc0\xaf"), "\xef\xbf\xbd\xef\xbf\xbd");
}

TEST(Hardening, Item12_TerminalShowsEveryControlCharacter) {
  for (const auto& s : hostile()) {
    const std::string t = esc::terminal(s);
    EXPECT_FALSE(has_control(t)) << t;
    EXPECT_TRUE(valid_utf8(t)) << t;
    EXPECT_EQ(t.find("\xc2\x9b"), std::string::npos) << t;
    EXPECT_EQ(t.find("\xe2\x80\xae"), std::string::npos) << t;
  }
  EXPECT_EQ(esc::terminal("red\x1b[31mX\x07"), "red\\x1b[31mX\\x07");
  EXPECT_EQ(esc::terminal("a\nb\tc\rd"), "a\\nb\\tc\\rd");
  EXPECT_EQ(esc::terminal("\xc2\x9b \xe2\x80\xae \xff"), "\\u009b \\u202e \\xff");
  EXPECT_EQ(esc::terminal("caf\xc3\xa9 \xe2\x86\x92"), "caf\xc3\xa9 \xe2\x86\x92");
}

TEST(Hardening, Item12_TerminalFilterKeepsTheLayoutAndJoinsSplitSequences) {
  const std::string text = "holds \xe2\x86\x92 caf\xc3\xa9\n\tname \x1b[2J\r\n\xf0\x9f\x98\x80 \xff end\n";
  std::string whole;
  esc::TerminalFilter one;
  one.feed(text, whole);
  one.finish(whole);
  EXPECT_EQ(whole, "holds \xe2\x86\x92 caf\xc3\xa9\n\tname \\x1b[2J\r\n\xf0\x9f\x98\x80 \\xff end\n");
  // fed a byte at a time, the output is the same
  for (std::size_t cut = 1; cut <= 4; ++cut) {
    std::string pieces;
    esc::TerminalFilter f;
    for (std::size_t i = 0; i < text.size(); i += cut) f.feed(std::string_view(text).substr(i, cut), pieces);
    f.finish(pieces);
    EXPECT_EQ(pieces, whole) << cut;
  }
  std::string cut_short;
  esc::TerminalFilter f;
  f.feed("x\xe2\x86", cut_short);
  f.finish(cut_short);
  EXPECT_EQ(cut_short, "x\\xe2\\x86");
}

TEST(Hardening, Item11_Utf8LengthRefusesWhatIsNotUtf8) {
  EXPECT_EQ(esc::utf8_length("a", 0), 1u);
  EXPECT_EQ(esc::utf8_length("\xc3\xa9", 0), 2u);
  EXPECT_EQ(esc::utf8_length("\xe2\x86\x92", 0), 3u);
  EXPECT_EQ(esc::utf8_length("\xf0\x9f\x98\x80", 0), 4u);
  for (const char* bad : {"\x80", "\xc0\x80", "\xc1\xbf", "\xe0\x80\x80", "\xed\xa0\x80", "\xf0\x80\x80\x80",
                          "\xf4\x90\x80\x80", "\xf5\x80\x80\x80", "\xe2\x86", "\xc3"}) {
    EXPECT_EQ(esc::utf8_length(bad, 0), 0u) << bad;
  }
}

TEST(Hardening, Item11_EveryEscaperOnRandomBytes) {
  std::mt19937_64 rng(20);
  for (int round = 0; round < 2000; ++round) {
    std::string s(rng() % 24, '\0');
    for (char& c : s) c = static_cast<char>(rng() % 4 == 0 ? "\"\\?*/\n"[rng() % 6] : rng() % 256);
    const auto back = read_c_literals(esc::c_string(s));
    ASSERT_TRUE(back && *back == s) << esc::c_string(s);
    const std::string c = esc::c_comment(s);
    ASSERT_TRUE(c.find("*/") == std::string::npos && c.find("/*") == std::string::npos &&
                c.find("??") == std::string::npos && !has_control(c) && valid_utf8(c))
        << c;
    ASSERT_TRUE(!has_control(esc::dot_label(s)) && valid_utf8(esc::dot_label(s)));
    ASSERT_TRUE(!has_control(esc::html(s), "\t\n") && valid_utf8(esc::html(s)));
    ASSERT_TRUE(!has_control(esc::terminal(s)) && valid_utf8(esc::terminal(s)));
    ASSERT_TRUE(valid_utf8(esc::utf8(s)));
  }
}

}  // namespace
