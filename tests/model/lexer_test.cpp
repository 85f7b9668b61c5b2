// The Lulu lexer: token kinds, operator precedence, comments, line endings,
// locations and errors, checked against what Lulu's tokenizer accepts.
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "model_testing.hpp"

namespace {

using namespace xpmc::testing;
using K = xpmc::model::TokenKind;

std::vector<K> kinds(const std::vector<xpmc::model::Token>& tokens) {
  std::vector<K> out;
  for (const auto& t : tokens) out.push_back(t.kind);
  return out;
}

std::vector<std::string> texts(const std::vector<xpmc::model::Token>& tokens) {
  std::vector<std::string> out;
  for (const auto& t : tokens) {
    if (t.kind != K::end_of_file) out.emplace_back(t.text);
  }
  return out;
}

TEST(LexerTest, EveryTokenKind) {
  const auto l = lex_text("name 12 = ; , ( ) { } < > / -> <-> <=> <I=> <=O>");
  EXPECT_EQ(l.diagnostics.all().size(), 0u);
  const std::vector<K> expected{K::identifier,    K::number,           K::assign,           K::semicolon,
                                K::comma,         K::left_paren,       K::right_paren,      K::left_brace,
                                K::right_brace,   K::less,             K::greater,          K::slash,
                                K::evolution,     K::communication,    K::exteroceptive,    K::in_exteroceptive,
                                K::out_exteroceptive, K::end_of_file};
  EXPECT_EQ(kinds(l.tokens), expected);
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"name", "12", "=", ";", ",", "(", ")", "{", "}", "<", ">", "/",
                                                        "->", "<->", "<=>", "<I=>", "<=O>"}));
}

TEST(LexerTest, EmptyInputIsJustEndOfFile) {
  const auto l = lex_text("");
  ASSERT_EQ(l.tokens.size(), 1u);
  EXPECT_EQ(l.tokens[0].kind, K::end_of_file);
  EXPECT_EQ(l.tokens[0].range.begin, loc(0, 1, 1));
  EXPECT_EQ(l.tokens[0].range.length, 0u);
  EXPECT_FALSE(l.diagnostics.has_errors());
}

TEST(LexerTest, EndOfFileTokenIsAtTheEnd) {
  const auto l = lex_text("a\nbc  ");
  ASSERT_EQ(l.tokens.size(), 3u);
  EXPECT_EQ(l.tokens.back().kind, K::end_of_file);
  EXPECT_EQ(l.tokens.back().range.begin, loc(6, 2, 5));
}

TEST(LexerTest, SpellingOfKinds) {
  EXPECT_EQ(xpmc::model::spelling(K::semicolon), ";");
  EXPECT_EQ(xpmc::model::spelling(K::in_exteroceptive), "<I=>");
  EXPECT_EQ(xpmc::model::spelling(K::out_exteroceptive), "<=O>");
  EXPECT_EQ(xpmc::model::spelling(K::identifier), "a name");
  EXPECT_EQ(xpmc::model::spelling(K::number), "a number");
  EXPECT_EQ(xpmc::model::spelling(K::end_of_file), "end of file");
}

// Each operator written tight against its operands, as the corpus does.
TEST(LexerTest, OperatorsBetweenNamesWithoutSpaces) {
  const std::vector<std::pair<std::string, K>> cases{
      {"a<I=>b", K::in_exteroceptive}, {"a<=O>b", K::out_exteroceptive}, {"a<->b", K::communication},
      {"a<=>b", K::exteroceptive},     {"a->b", K::evolution},
  };
  for (const auto& [text, op] : cases) {
    const auto l = lex_text(text);
    EXPECT_FALSE(l.diagnostics.has_errors()) << text;
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, op, K::identifier, K::end_of_file})) << text;
    EXPECT_EQ(texts(l.tokens)[0], "a") << text;
    EXPECT_EQ(texts(l.tokens)[2], "b") << text;
  }
}

// The longest operator wins; a prefix that is no operator falls back to '<'.
TEST(LexerTest, OperatorPrecedenceLongestFirst) {
  {
    const auto l = lex_text("<e->e>");
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::less, K::identifier, K::evolution, K::identifier, K::greater,
                                               K::end_of_file}));
  }
  {
    const auto l = lex_text("<<->>");  // '<' then '<->' then '>'
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::less, K::communication, K::greater, K::end_of_file}));
  }
  {
    const auto l = lex_text("<I=");  // not '<I=>': '<', name I, '='
    EXPECT_FALSE(l.diagnostics.has_errors());
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::less, K::identifier, K::assign, K::end_of_file}));
    EXPECT_EQ(texts(l.tokens)[1], "I");
  }
  {
    const auto l = lex_text("<=O");  // not '<=O>': '<', '=', name O
    EXPECT_FALSE(l.diagnostics.has_errors());
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::less, K::assign, K::identifier, K::end_of_file}));
  }
  {
    const auto l = lex_text("<=");  // not '<=>'
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::less, K::assign, K::end_of_file}));
  }
  {
    const auto l = lex_text("<=>>");  // '<=>' then '>'
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::exteroceptive, K::greater, K::end_of_file}));
  }
  {
    const auto l = lex_text("a<I=>b<=O>c");
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::in_exteroceptive, K::identifier, K::out_exteroceptive,
                                               K::identifier, K::end_of_file}));
  }
  {
    const auto l = lex_text("e<->f/e<->e");
    EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::communication, K::identifier, K::slash,
                                               K::identifier, K::communication, K::identifier, K::end_of_file}));
  }
}

// '<-' not followed by '>' is '<' then an unexpected '-' (Lulu: '-' mismatch).
TEST(LexerTest, LessMinusIsAnError) {
  const auto l = lex_text("a<-b");
  ASSERT_EQ(l.diagnostics.all().size(), 1u);
  const auto& d = l.diagnostics.all()[0];
  EXPECT_EQ(d.code, "lex-character");
  EXPECT_EQ(d.severity, xpmc::model::Severity::error);
  EXPECT_EQ(d.range.begin, loc(2, 1, 3));
  EXPECT_EQ(d.range.length, 1u);
  EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::less, K::end_of_file}));
}

TEST(LexerTest, CommentRunsToEndOfLine) {
  const auto l = lex_text("a # b = c ;\nd");
  EXPECT_FALSE(l.diagnostics.has_errors());
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"a", "d"}));
  EXPECT_EQ(l.tokens[1].range.begin, loc(12, 2, 1));
}

TEST(LexerTest, CommentAtStartOfLineAndAtEndOfFile) {
  const auto l = lex_text("# first\nx = y; # no newline at the end");
  EXPECT_FALSE(l.diagnostics.has_errors());
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"x", "=", "y", ";"}));
  EXPECT_EQ(l.tokens.back().kind, K::end_of_file);
}

TEST(LexerTest, HashInsideALineStartsAComment) {
  const auto l = lex_text("< e->f, e<->l_p >, # check for addition request\n< l_p->e >");
  EXPECT_FALSE(l.diagnostics.has_errors());
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"<", "e", "->", "f", ",", "e", "<->", "l_p", ">", ",", "<",
                                                        "l_p", "->", "e", ">"}));
}

// The line of lulu_pcol_sim__input_ag_increment_with_comment.lulu: junk that
// would be lex errors outside a comment, and '#' again inside the comment.
TEST(LexerTest, JunkCharactersInsideComment) {
  const std::string text =
      "    # C = {pi_minus} faskf;askflkas #$%$#^$&$&$#^$&$%&%^%^*^%*%^<><>}{\n"
      "    C = {pi_plus};\n";
  const auto l = lex_text(text);
  EXPECT_EQ(l.diagnostics.all().size(), 0u) << dump(l.diagnostics);
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"C", "=", "{", "pi_plus", "}", ";"}));
  EXPECT_EQ(l.tokens[0].range.begin.line, 2u);
  EXPECT_EQ(l.tokens[0].range.begin.column, 5u);
}

TEST(LexerTest, NonAsciiAndControlBytesInsideCommentAreIgnored) {
  const auto l = lex_text("a # caf\xc3\xa9 \x01 \x7f @ $\nb");
  EXPECT_FALSE(l.diagnostics.has_errors()) << dump(l.diagnostics);
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"a", "b"}));
}

TEST(LexerTest, CrLfLineEndings) {
  const auto l = lex_text("pi = {\r\n  n = 2; # c\r\n}\r\n");
  EXPECT_FALSE(l.diagnostics.has_errors()) << dump(l.diagnostics);
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"pi", "=", "{", "n", "=", "2", ";", "}"}));
  // Line 2 starts at offset 8 ("pi = {\r\n" is 8 bytes); the '\r' is not a column of the next line.
  EXPECT_EQ(l.tokens[3].range.begin, loc(10, 2, 3));
  EXPECT_EQ(l.tokens[7].range.begin, loc(22, 3, 1));
  for (const auto& t : l.tokens) EXPECT_EQ(t.text.find('\r'), std::string_view::npos);
}

TEST(LexerTest, LocationsOfTokens) {
  const std::string text = "pi = {\n\tA = {a_1, b};\n  n = 12;\n}";
  const auto l = lex_text(text);
  ASSERT_FALSE(l.diagnostics.has_errors());
  struct Expect {
    std::string text;
    std::uint32_t offset, line, column, length;
  };
  const std::vector<Expect> expected{
      {"pi", 0, 1, 1, 2},  {"=", 3, 1, 4, 1},  {"{", 5, 1, 6, 1},    {"A", 8, 2, 2, 1},  {"=", 10, 2, 4, 1},
      {"{", 12, 2, 6, 1},  {"a_1", 13, 2, 7, 3}, {",", 16, 2, 10, 1}, {"b", 18, 2, 12, 1}, {"}", 19, 2, 13, 1},
      {";", 20, 2, 14, 1}, {"n", 24, 3, 3, 1},  {"=", 26, 3, 5, 1},   {"12", 28, 3, 7, 2}, {";", 30, 3, 9, 1},
      {"}", 32, 4, 1, 1},
  };
  ASSERT_EQ(l.tokens.size(), expected.size() + 1);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& t = l.tokens[i];
    EXPECT_EQ(t.text, expected[i].text) << i;
    EXPECT_EQ(t.range.begin, loc(expected[i].offset, expected[i].line, expected[i].column)) << t.text;
    EXPECT_EQ(t.range.length, expected[i].length) << t.text;
    EXPECT_EQ(text_of(*l.file, t.range), t.text);
  }
  EXPECT_EQ(l.tokens.back().range.begin, loc(33, 4, 2));
}

TEST(LexerTest, MultiCharacterOperatorLocations) {
  const auto l = lex_text("x  <I=>y\n z<=O> w");
  ASSERT_EQ(l.tokens.size(), 7u);
  EXPECT_EQ(l.tokens[1].range.begin, loc(3, 1, 4));
  EXPECT_EQ(l.tokens[1].range.length, 4u);
  EXPECT_EQ(l.tokens[4].range.begin, loc(11, 2, 3));
  EXPECT_EQ(l.tokens[4].range.length, 4u);
  EXPECT_EQ(l.tokens[5].range.begin, loc(16, 2, 8));
}

TEST(LexerTest, WildcardWordsAreNames) {
  const auto l = lex_text("S_* * s_from_%id %id B_W_ALL _W_ALL _W_ID ID_*_%id a*b");
  EXPECT_FALSE(l.diagnostics.has_errors()) << dump(l.diagnostics);
  for (std::size_t i = 0; i + 1 < l.tokens.size(); ++i) EXPECT_EQ(l.tokens[i].kind, K::identifier) << l.tokens[i].text;
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"S_*", "*", "s_from_%id", "%id", "B_W_ALL", "_W_ALL", "_W_ID",
                                                        "ID_*_%id", "a*b"}));
}

// A wildcard name ends at an operator with no space: 'S_*<->e'.
TEST(LexerTest, WildcardNameBeforeOperator) {
  const auto l = lex_text("S_*<->e, s_from_%id<=O>e");
  EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::communication, K::identifier, K::comma, K::identifier,
                                             K::out_exteroceptive, K::identifier, K::end_of_file}));
  EXPECT_EQ(l.tokens[0].text, "S_*");
  EXPECT_EQ(l.tokens[4].text, "s_from_%id");
}

TEST(LexerTest, NumbersVersusNames) {
  const auto l = lex_text("2 007 a12 _1 l_2 x0y 42");
  EXPECT_FALSE(l.diagnostics.has_errors()) << dump(l.diagnostics);
  EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::number, K::number, K::identifier, K::identifier, K::identifier,
                                             K::identifier, K::number, K::end_of_file}));
  EXPECT_EQ(texts(l.tokens), (std::vector<std::string>{"2", "007", "a12", "_1", "l_2", "x0y", "42"}));
}

TEST(LexerTest, NumberThenSemicolon) {
  const auto l = lex_text("n=3;");
  EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::assign, K::number, K::semicolon, K::end_of_file}));
}

// Errors: one diagnostic, exact location, and lexing stops there.
struct LexError {
  std::string text;
  std::string code;
  std::uint32_t offset, line, column, length;
};

void expect_lex_error(const LexError& e) {
  const auto l = lex_text(e.text);
  ASSERT_EQ(l.diagnostics.all().size(), 1u) << e.text << "\n" << dump(l.diagnostics);
  const auto& d = l.diagnostics.all()[0];
  EXPECT_EQ(d.severity, xpmc::model::Severity::error) << e.text;
  EXPECT_EQ(d.code, e.code) << e.text;
  EXPECT_EQ(d.range.begin, loc(e.offset, e.line, e.column)) << e.text;
  EXPECT_EQ(d.range.length, e.length) << e.text;
  ASSERT_FALSE(l.tokens.empty());
  EXPECT_EQ(l.tokens.back().kind, K::end_of_file);
  // nothing after the error is lexed
  for (const auto& t : l.tokens) EXPECT_LT(t.range.begin.offset, e.offset + (t.kind == K::end_of_file ? 1 : 0)) << e.text;
}

TEST(LexerTest, DigitLeadingNameIsAnError) {
  expect_lex_error({"n = 3abc;", "lex-digit-name", 4, 1, 5, 4});
  expect_lex_error({"a\n  12_x", "lex-digit-name", 4, 2, 3, 4});
  expect_lex_error({"3*", "lex-digit-name", 0, 1, 1, 2});
  const auto l = lex_text("n = 3abc;");
  EXPECT_NE(l.diagnostics.all()[0].message.find("'abc'"), std::string::npos) << l.diagnostics.all()[0].message;
  EXPECT_EQ(kinds(l.tokens), (std::vector<K>{K::identifier, K::assign, K::end_of_file}));
}

TEST(LexerTest, BadPercentIsAnError) {
  expect_lex_error({"a%b", "lex-percent", 1, 1, 2, 1});
  expect_lex_error({"x\ns_%i", "lex-percent", 4, 2, 3, 1});
  expect_lex_error({"%", "lex-percent", 0, 1, 1, 1});
  expect_lex_error({"ok %%id", "lex-percent", 3, 1, 4, 1});
  expect_lex_error({"s_%id%x", "lex-percent", 5, 1, 6, 1});
}

TEST(LexerTest, UnexpectedCharacterIsAnError) {
  expect_lex_error({"a $ b", "lex-character", 2, 1, 3, 1});
  expect_lex_error({"x = {a};\n  @", "lex-character", 11, 2, 3, 1});
  expect_lex_error({"a.b", "lex-character", 1, 1, 2, 1});
  expect_lex_error({"a - b", "lex-character", 2, 1, 3, 1});
  expect_lex_error({"[a]", "lex-character", 0, 1, 1, 1});
  expect_lex_error({"a\fb", "lex-character", 1, 1, 2, 1});  // Lulu skips only spaces and tabs
  const auto l = lex_text("a $ b");
  EXPECT_NE(l.diagnostics.all()[0].message.find("'$'"), std::string::npos) << l.diagnostics.all()[0].message;
}

TEST(LexerTest, NonAsciiByteIsAnError) {
  expect_lex_error({"a \xc3\xa9", "lex-character", 2, 1, 3, 1});
  expect_lex_error({"ok\n caf\xc3\xa9", "lex-character", 7, 2, 5, 1});
  expect_lex_error({std::string("a\0b", 3), "lex-character", 1, 1, 2, 1});
  expect_lex_error({"\x7f", "lex-character", 0, 1, 1, 1});
  // A valid UTF-8 character is named as itself, an invalid byte by its value.
  const auto l = lex_text("a \xc3\xa9");
  EXPECT_NE(l.diagnostics.all()[0].message.find("character '\xc3\xa9'"), std::string::npos)
      << l.diagnostics.all()[0].message;
  const auto bad = lex_text("a \xc3(");
  EXPECT_NE(bad.diagnostics.all()[0].message.find("byte 0xc3"), std::string::npos) << bad.diagnostics.all()[0].message;
}

TEST(LexerTest, ErrorsAreAppendedToExistingDiagnostics) {
  const xpmc::model::SourceFile file("f.lulu", "a $");
  xpmc::model::Diagnostics diagnostics;
  diagnostics.warning("earlier", {}, "from before");
  const auto tokens = xpmc::model::lex(file, diagnostics);
  ASSERT_EQ(diagnostics.all().size(), 2u);
  EXPECT_EQ(diagnostics.all()[0].code, "earlier");
  EXPECT_EQ(diagnostics.all()[1].code, "lex-character");
  EXPECT_EQ(tokens.size(), 2u);
}

TEST(LexerTest, RenderedErrorKeepsTabsUnderTheCaret) {
  const auto l = lex_text("pi = {\n\tx = $;\n}");
  ASSERT_EQ(l.diagnostics.all().size(), 1u);
  const std::string out = xpmc::model::render(l.diagnostics.all()[0], *l.file);
  EXPECT_TRUE(out.starts_with("test.lulu:2:6: error: unexpected character '$'")) << out;
  EXPECT_TRUE(out.ends_with(" [lex-character]\n  \tx = $;\n  \t    ^\n")) << out;
  EXPECT_EQ(xpmc::model::render(l.diagnostics, *l.file), out);
}

TEST(LexerTest, SourceFileLinesAndLocations) {
  const xpmc::model::SourceFile file("f.lulu", "ab\r\ncd\n\nlast");
  EXPECT_EQ(file.name(), "f.lulu");
  EXPECT_EQ(file.line_count(), 4u);
  EXPECT_EQ(file.line_text(1), "ab");  // without "\r\n"
  EXPECT_EQ(file.line_text(2), "cd");
  EXPECT_EQ(file.line_text(3), "");
  EXPECT_EQ(file.line_text(4), "last");
  EXPECT_EQ(file.line_text(0), "");
  EXPECT_EQ(file.line_text(5), "");
  EXPECT_EQ(file.location(0), loc(0, 1, 1));
  EXPECT_EQ(file.location(2), loc(2, 1, 3));  // the '\r'
  EXPECT_EQ(file.location(4), loc(4, 2, 1));
  EXPECT_EQ(file.location(8), loc(8, 4, 1));
  EXPECT_EQ(file.location(12), loc(12, 4, 5));    // the end
  EXPECT_EQ(file.location(1000), loc(12, 4, 5));  // past the end maps to the end
}

}  // namespace

namespace {

// --time-limit covers lexing (issue 20, item 14): the scan polls its stop
// check, per token and per line, and gives up with Stopped when it says so;
// a file shorter than one poll period is lexed whole.
TEST(LexerTest, TheScanPollsItsStopCheck) {
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "a ";
  const xpmc::model::SourceFile big("big.lulu", text);
  std::size_t calls = 0;
  const xpmc::model::StopCheck stop_now = [&calls] { return ++calls > 0; };
  xpmc::model::Diagnostics d;
  EXPECT_THROW((void)xpmc::model::lex(big, d, stop_now), xpmc::model::Stopped);
  EXPECT_EQ(calls, 1u);
  std::string blank(20000, '\n');
  const xpmc::model::SourceFile lines("lines.lulu", blank);
  EXPECT_THROW((void)xpmc::model::lex(lines, d, stop_now), xpmc::model::Stopped);
  const xpmc::model::SourceFile small("small.lulu", "pi = { A = {a}; e = e; f = f; n = 1; env = {}; B = {}; }");
  EXPECT_EQ(xpmc::model::lex(small, d, stop_now).back().kind, K::end_of_file);
  const xpmc::model::StopCheck never = [] { return false; };
  EXPECT_EQ(xpmc::model::lex(big, d, never).size(), 20001u);
}

}  // namespace
