// Tokens of the Lulu language, split as the Lulu simulators split them.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/stop.hpp"

namespace xpmc::model {

enum class TokenKind : std::uint8_t {
  identifier,         // [A-Za-z_*%][A-Za-z0-9_*%]*   (wildcards * and %id included)
  number,             // [0-9]+
  assign,             // =
  semicolon,          // ;
  comma,              // ,
  left_paren,         // (
  right_paren,        // )
  left_brace,         // {
  right_brace,        // }
  less,               // <   (opens a program)
  greater,            // >   (closes a program)
  slash,              // /   (separates the two rules of a checking rule)
  evolution,          // ->
  communication,      // <->
  exteroceptive,      // <=>
  in_exteroceptive,   // <I=>
  out_exteroceptive,  // <=O>
  end_of_file,
};

/// How a token kind is written, for messages ("expected ';'").
std::string_view spelling(TokenKind kind) noexcept;

struct Token {
  TokenKind kind = TokenKind::end_of_file;
  std::string_view text;  // a view into the SourceFile's text
  SourceRange range;
};

/// Splits `file` into tokens; `#` starts a comment that runs to the end of
/// the line. Characters outside the language are reported into
/// `diagnostics` (as errors) and lexing stops there. The result always ends
/// with an end_of_file token. `stop` is polled as the scan goes (throwing
/// Stopped, stop.hpp): `--time-limit` covers lexing a large file too.
std::vector<Token> lex(const SourceFile& file, Diagnostics& diagnostics, const StopCheck& stop = {});

}  // namespace xpmc::model
