// How the property language is written: one table per enum of property.hpp
// (spellings, precedence, associativity) from which the lexer, the parser
// and the printer all read, and the tokens the lexer makes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "xpmc/explorer/property.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::explorer::detail {

// Binding strength, loosest first (docs/properties.md, "Precedence").
enum class Level : std::uint8_t {
  implication = 1,  // ->            right associative
  equivalence,      // <->           left
  disjunction,      // || | or       left
  conjunction,      // && & and      left
  prefix,           // ! not EX AX EF AF EG AG, E [..U..], A [..U..]
  comparison,       // == != < <= > >=   not associative
  additive,         // + -           left
  atom,             // literals, counts, names, ( F )
};

enum class Form : std::uint8_t {
  leaf,    // integer, truth, name, count
  binary,  // args[0] OP args[1]
  prefix,  // OP args[0], with `[<=k]` when `bounded`
  until,   // Q [ args[0] U args[1] ], with `U[<=k]` when bounded
};

enum class Assoc : std::uint8_t { left, right, none };

struct OpSyntax {
  Op op;
  std::string_view name;  // to_string(op)
  Form form;
  Level level;
  Assoc assoc;
  bool bounded;  // accepts the step bound `[<=k]`
  // How it is written; the first spelling is the canonical one the printer
  // uses. Truth: {"false", "true"}, indexed by the value.
  std::array<std::string_view, 3> spellings;
};

const OpSyntax& syntax(Op op) noexcept;
std::span<const OpSyntax> op_table() noexcept;
/// The binary operator of `level` spelled `text`, or nullptr.
const OpSyntax* find_binary(Level level, std::string_view text) noexcept;
/// The prefix operator (`!`, `not`, `EX`...) spelled `text`, or nullptr.
const OpSyntax* find_prefix(std::string_view text) noexcept;
/// The until quantifier (`E`, `A`) spelled `text`, or nullptr.
const OpSyntax* find_until(std::string_view text) noexcept;

// The word between the two sides of an until.
inline constexpr std::string_view kUntilWord = "U";

// What follows a statement keyword.
enum class Shape : std::uint8_t {
  plain,    // nothing: `deadlock_free`
  limit,    // `( N )`: counts_fit
  formula,  // a formula: reachable, invariant, ctl
  latency,  // `P ~> Q [<= N]`
};

struct KindSyntax {
  PropertyKind kind;
  std::string_view keyword;  // to_string(kind), and how the statement starts
  Shape shape;
};

const KindSyntax& syntax(PropertyKind kind) noexcept;
std::span<const KindSyntax> kind_table() noexcept;
/// The statement spelled `word`, or nullptr.
const KindSyntax* find_statement(std::string_view word) noexcept;

/// True for every word the language gives a meaning somewhere (operators,
/// `true`, `false`, `U`, statement keywords); such words are still names
/// wherever that meaning cannot apply.
bool is_keyword(std::string_view word) noexcept;

inline constexpr std::string_view kLatencyArrow = "~>";

// ---------------------------------------------------------------- tokens

enum class TokenKind : std::uint8_t {
  identifier,  // [A-Za-z_][A-Za-z0-9_]*
  integer,     // [0-9]+
  pattern,     // any other run of [A-Za-z0-9_*]: `c_*`, `*`, `1a` (only valid inside a count's brackets)
  symbol,      // an operator or punctuation, longest match first
  invalid,     // one character outside the language (a whole UTF-8 sequence when valid)
  end,         // end of file
};

struct Token {
  TokenKind kind = TokenKind::end;
  std::string_view text;  // a view into the SourceFile's text
  model::SourceRange range;

  bool is(std::string_view symbol) const noexcept { return kind == TokenKind::symbol && text == symbol; }
  bool is_word(std::string_view word) const noexcept { return kind == TokenKind::identifier && text == word; }
};

/// Every symbol the lexer knows (the operators of op_table() and the
/// punctuation), longest first.
const std::vector<std::string_view>& symbols();

/// Splits `file` into tokens, skipping whitespace and `#` comments. Never
/// fails: a character outside the language becomes an `invalid` token,
/// which the parser reports where it meets it. Ends with an `end` token.
std::vector<Token> lex_properties(const model::SourceFile& file);

}  // namespace xpmc::explorer::detail
