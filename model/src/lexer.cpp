#include "xpmc/model/lexer.hpp"

#include <array>
#include <cctype>

#include <fmt/format.h>

namespace xpmc::model {

namespace {

struct Spelled {
  TokenKind kind;
  std::string_view text;
};

// Operators, longest first: this is the order in which Lulu's tokenizer
// tries them, so "<I=>" is one token and "<-x" is '<' followed by an error.
constexpr std::array<Spelled, 16> kPunctuation{{
    {TokenKind::in_exteroceptive, "<I=>"},
    {TokenKind::out_exteroceptive, "<=O>"},
    {TokenKind::communication, "<->"},
    {TokenKind::exteroceptive, "<=>"},
    {TokenKind::evolution, "->"},
    {TokenKind::less, "<"},
    {TokenKind::greater, ">"},
    {TokenKind::assign, "="},
    {TokenKind::semicolon, ";"},
    {TokenKind::comma, ","},
    {TokenKind::left_paren, "("},
    {TokenKind::right_paren, ")"},
    {TokenKind::left_brace, "{"},
    {TokenKind::right_brace, "}"},
    {TokenKind::slash, "/"},
    {TokenKind::end_of_file, "end of file"},
}};

bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '*' || c == '%';
}

// The character at text[i] for a message: itself when printable ASCII or a
// valid UTF-8 sequence, else its byte value.
std::string printable(std::string_view text, std::size_t i) {
  const auto u = static_cast<unsigned char>(text[i]);
  if (u >= 0x21 && u < 0x7f) return fmt::format("'{}'", text[i]);
  const std::size_t n = (u >> 5) == 0x6 ? 2 : (u >> 4) == 0xe ? 3 : (u >> 3) == 0x1e ? 4 : 0;
  bool valid = n != 0 && i + n <= text.size();
  for (std::size_t k = 1; valid && k < n; ++k) valid = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
  if (valid) return fmt::format("'{}'", text.substr(i, n));
  return fmt::format("byte 0x{:02x}", u);
}

}  // namespace

std::string_view spelling(TokenKind kind) noexcept {
  switch (kind) {
    case TokenKind::identifier: return "a name";
    case TokenKind::number: return "a number";
    default: break;
  }
  for (const auto& p : kPunctuation) {
    if (p.kind == kind) return p.text;
  }
  return "?";
}

std::vector<Token> lex(const SourceFile& file, Diagnostics& diagnostics, const StopCheck& stop) {
  StopPoll poll(stop, 4096);
  std::vector<Token> tokens;
  const std::string_view text(file.text());
  const auto size = static_cast<std::uint32_t>(text.size());
  tokens.reserve(size / 2 + 1);  // at most one token per byte; about one per 1.5 to 5 bytes
  // the line and where it starts, kept as the scan goes (tokens never span lines)
  std::uint32_t line = 1, line_start = 0;
  auto range = [&](std::uint32_t begin, std::uint32_t end) {
    return SourceRange{SourceLocation{begin, line, begin - line_start + 1}, end - begin};
  };
  std::uint32_t i = 0;
  while (i < size) {
    const char c = text[i];
    if (c == '\n') {
      ++i;
      ++line;
      line_start = i;
      poll.poll();  // once a line (and once a token, below): blank lines and comments count too
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '#') {
      while (i < size && text[i] != '\n') ++i;
      continue;
    }
    if (is_word_char(c)) {
      std::uint32_t end = i;
      while (end < size && is_word_char(text[end])) ++end;
      const std::string_view word = text.substr(i, end - i);
      std::uint32_t digits = 0;
      while (digits < word.size() && std::isdigit(static_cast<unsigned char>(word[digits]))) ++digits;
      if (digits == word.size()) {
        poll.poll();
        tokens.push_back(Token{TokenKind::number, word, range(i, end)});
        i = end;
        continue;
      }
      if (digits != 0) {
        diagnostics.error("lex-digit-name", range(i, end),
                          fmt::format("a name cannot start with a digit: Lulu would read '{}' as the number {} "
                                      "followed by the name '{}'",
                                      word, word.substr(0, digits), word.substr(digits)));
        break;
      }
      bool bad_percent = false;
      for (std::uint32_t k = 0; k < word.size(); ++k) {
        if (word[k] == '%' && word.substr(k, 3) != "%id") {
          diagnostics.error("lex-percent", range(i + k, i + k + 1),
                            fmt::format("'%' is only allowed as the wildcard '%id' (in '{}')", word));
          bad_percent = true;
          break;
        }
      }
      if (bad_percent) break;
      poll.poll();
      tokens.push_back(Token{TokenKind::identifier, word, range(i, end)});
      i = end;
      continue;
    }
    const Spelled* match = nullptr;
    for (const auto& p : kPunctuation) {
      if (p.kind != TokenKind::end_of_file && p.text[0] == c && text.substr(i, p.text.size()) == p.text) {
        match = &p;
        break;
      }
    }
    if (match == nullptr) {
      diagnostics.error("lex-character", range(i, i + 1),
                        fmt::format("unexpected character {} (Lulu accepts only names, numbers, "
                                    "'= ; , ( ) {{ }} < > / -> <-> <=> <I=> <=O>' and '#' comments)",
                                    printable(text, i)));
      break;
    }
    const auto len = static_cast<std::uint32_t>(match->text.size());
    poll.poll();
    tokens.push_back(Token{match->kind, text.substr(i, len), range(i, i + len)});
    i += len;
  }
  tokens.push_back(Token{TokenKind::end_of_file, {}, range(i, i)});
  return tokens;
}

}  // namespace xpmc::model
