// One escaper per language xpmc writes: every string that comes from an
// input (a file name, a scenario's name, a property's text, a model's
// names) and goes into generated C, Promela, DOT, HTML or SVG, into JSON
// or onto a terminal passes through the escaper of that language, so that
// it reads back as the same text and can never end the string or comment
// it stands in, nor change what the output means (tests/model/escape_test.cpp
// tries them with quotes, backslashes, trigraphs, comment ends, newlines,
// NUL, control characters and invalid UTF-8).
//
// Where a character cannot stand as itself, the text shows it in one
// visible notation: `\t`, `\n` and `\r`; `\x1b` for a byte (the other C0
// controls, DEL, a byte that is not valid UTF-8); `\u202e` for a code
// point (C1 controls, the bidirectional marks, overrides and isolates, the
// line and paragraph separators). A backslash stands as itself.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace xpmc::model::escape {

/// The length of the valid UTF-8 sequence at text[i] (1 to 4), or 0 when
/// the bytes there are not one: a stray continuation byte, a truncated
/// sequence, an overlong form, a surrogate, a code point past U+10FFFF.
std::size_t utf8_length(std::string_view text, std::size_t i);

/// The text as valid UTF-8, every byte that does not start a valid
/// sequence replaced by U+FFFD (JSON strings: nlohmann::json refuses to
/// write invalid UTF-8).
std::string utf8(std::string_view text);

/// A C string literal, quotes included, whose bytes read back exactly as
/// `text` under -std=c89/c99/c11 with or without -trigraphs: `"`, `\` and
/// `?` (no trigraph can form) escaped, a newline as `\n` (the literal goes
/// on on the next line), every other byte outside printable ASCII as a
/// three-digit octal escape.
std::string c_string(std::string_view text);

/// Text for one line of a C or Promela `/* */` comment (SPIN runs Promela
/// through the C preprocessor): no `*/` to end it, no `/*` (-Wcomment), no
/// `??` to form a trigraph, no line break; control characters and invalid
/// bytes in the visible notation.
std::string c_comment(std::string_view text);

/// A Graphviz label (an escString, given to libcgraph with agsafeset): a
/// newline is a line break, a backslash shows as itself (Graphviz reads
/// `\n`, `\l`, `\N`, ... in labels), control characters and invalid bytes
/// in the visible notation.
std::string dot_label(std::string_view text);

/// HTML and XML (SVG) text or attribute value, in double or single
/// quotes: `& < > " '` as entities, tab and newline kept, every other
/// control character and invalid byte in the visible notation (XML 1.0
/// allows none of them, not even as a character reference).
std::string html(std::string_view text);

/// One name, path or message for a terminal: printable text and valid
/// UTF-8 as they are; tab, newline and carriage return as `\t`, `\n`,
/// `\r`; every other control character, invalid byte, bidirectional
/// control and line separator in the visible notation.
std::string terminal(std::string_view text);

/// The terminal escaper over a whole output, written piece by piece (the
/// xpmc binary's stdout in text mode and its stderr): tab, newline and
/// carriage return are its layout and stay; everything else as terminal().
/// A UTF-8 sequence split between two pieces is kept until it completes.
class TerminalFilter {
 public:
  /// Appends the escaped `piece` to `out`.
  void feed(std::string_view piece, std::string& out);
  /// Appends what an unfinished sequence left (as invalid bytes).
  void finish(std::string& out);

 private:
  std::string pending_;  // the start of a UTF-8 sequence, at most 3 bytes
};

}  // namespace xpmc::model::escape
