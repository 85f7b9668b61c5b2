// The parser of property files (docs/properties.md): recursive descent over
// the precedence levels of property_syntax.hpp, one error per property, and
// recovery at the next ';'.
#include "xpmc/explorer/property.hpp"

#include <algorithm>
#include <charconv>
#include <limits>

#include <fmt/format.h>

#include "property_syntax.hpp"

namespace xpmc::explorer {

namespace {

using detail::Level;
using detail::OpSyntax;
using detail::Shape;
using detail::Token;
using detail::TokenKind;
using model::DiagnosticNote;
using model::SourceRange;

// Deepest nesting accepted, both of what makes the parser recurse
// (parentheses, prefix operators, until brackets, the right side of '->')
// and of operators in the tree built: far beyond any property a person
// writes, and small enough that the recursion of the parser, and of every
// later pass over an Expr, stays well inside the stack.
constexpr int kMaxDepth = 256;

struct SyntaxError {};

// An expression and the number of operators on its longest path down to a
// leaf, so that nesting too deep is caught on the way, before a chain like
// `a || a || ...` (which costs the parser no recursion) has built a tree no
// recursive pass could walk.
struct Node {
  Expr expr;
  int height = 0;
};

SourceRange span(const SourceRange& from, const SourceRange& to) {
  return SourceRange{from.begin, to.begin.offset + to.length - from.begin.offset};
}

class Parser {
 public:
  Parser(const model::SourceFile& file, std::vector<Token> tokens, model::Diagnostics& diagnostics)
      : file_(file), tokens_(std::move(tokens)), diagnostics_(diagnostics) {}

  std::vector<Property> parse_file();

 private:
  // ------------------------------------------------------------ tokens
  const Token& peek(std::size_t ahead = 0) const {
    const std::size_t i = pos_ + ahead;
    return i < tokens_.size() ? tokens_[i] : tokens_.back();
  }
  bool at(std::string_view symbol) const { return peek().is(symbol); }
  // The end of the property: its ';' or the end of the file.
  bool at_end() const { return at(";") || peek().kind == TokenKind::end; }
  const Token& advance() {
    const Token& t = peek();
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  const Token& previous() const { return tokens_[pos_ == 0 ? 0 : pos_ - 1]; }

  static std::string describe(const Token& t);

  // ------------------------------------------------------------ errors
  [[noreturn]] void fail(std::string_view code, SourceRange range, std::string message,
                         const Token* opener = nullptr, std::string_view note = {}) {
    auto& d = diagnostics_.error(std::string(code), range, std::move(message));
    if (opener != nullptr) d.notes.push_back(DiagnosticNote{opener->range, std::string(note)});
    throw SyntaxError{};
  }
  // "expected <what>, found <the next token>": a character outside the
  // language is reported as such rather than as a misplaced token.
  [[noreturn]] void fail_expected(std::string_view what, std::string_view code = "property-syntax") {
    const Token& t = peek();
    if (t.kind == TokenKind::invalid) code = "property-character";
    fail(code, t.range, fmt::format("expected {}, found {}", what, describe(t)));
  }
  // A bracket opened by `opener` is not closed where `what` was expected:
  // `property-unclosed` when the property ends first.
  [[noreturn]] void fail_unclosed(const Token& opener, std::string_view what) {
    const Token& t = peek();
    const std::string_view code = t.kind == TokenKind::invalid ? "property-character"
                                  : at_end()                  ? "property-unclosed"
                                                              : "property-syntax";
    fail(code, t.range, fmt::format("expected {}, found {}", what, describe(t)), &opener,
         fmt::format("'{}' opened here", opener.text));
  }
  void expect_closer(const Token& opener, std::string_view closer, std::string_view what) {
    if (!at(closer)) fail_unclosed(opener, what);
    advance();
  }

  // Counts one level of nesting for the lifetime of the guard.
  class Nest {
   public:
    Nest(Parser& parser, const Token& at) : parser_(parser) {
      if (parser_.depth_ >= kMaxDepth) parser_.too_deep(at);
      ++parser_.depth_;
    }
    ~Nest() { --parser_.depth_; }
    Nest(const Nest&) = delete;
    Nest& operator=(const Nest&) = delete;

   private:
    Parser& parser_;
  };
  [[noreturn]] void too_deep(const Token& at) {
    fail("property-nesting", at.range,
         fmt::format("formula nested too deeply: more than {} levels of parentheses and operators", kMaxDepth));
  }

  // ------------------------------------------------------------ grammar
  std::int64_t integer_value(const Token& t);
  Property parse_property();
  void parse_statement(Property& property, const detail::KindSyntax& statement);
  Node parse_formula() { return parse_level(Level::implication); }
  Node parse_level(Level level);
  Node parse_implication();
  Node parse_left_assoc(Level level);
  Node parse_comparison();
  Node parse_unary();
  Node parse_until(const OpSyntax& until);
  std::optional<std::uint64_t> parse_bound(const OpSyntax& op, const Token& op_token);
  Node parse_atom();
  Node parse_path();
  Node join(const OpSyntax& op, const Token& op_token, Node lhs, Node rhs);
  bool starts_path(std::size_t ahead) const;
  void check_unknown_statement();

  const model::SourceFile& file_;
  std::vector<Token> tokens_;
  model::Diagnostics& diagnostics_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  // In the target of `latency P ~> Q <= N`, a `<=` outside any bracket is the
  // limit, not a comparison.
  bool le_ends_formula_ = false;
};

std::string Parser::describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::identifier:
      return detail::is_keyword(t.text) ? fmt::format("'{}'", t.text) : fmt::format("name '{}'", t.text);
    case TokenKind::integer: return fmt::format("integer {}", t.text);
    case TokenKind::pattern:
      return fmt::format("'{}' (an object pattern, which only a count's brackets take; names start with a letter "
                         "or '_')",
                         t.text);
    case TokenKind::symbol:
      return t.text == ";" ? std::string("';' (the end of the property)") : fmt::format("'{}'", t.text);
    case TokenKind::invalid: {
      const auto u = static_cast<unsigned char>(t.text[0]);
      if (t.text == "=") return "the character '=' (comparison is written '==')";
      if (t.text == "~") return "the character '~' (the latency arrow is '~>')";
      if (t.text.size() > 1 || (u >= 0x21 && u < 0x7f)) return fmt::format("the character '{}'", t.text);
      return fmt::format("the byte 0x{:02x}", u);
    }
    case TokenKind::end: return "the end of the file";
  }
  return "?";
}

// Integers are non-negative and fit in 63 bits, bounds and limits included.
// (Sums of them are exact in every engine: see check.cpp and smt's
// formula.cpp.)
std::int64_t Parser::integer_value(const Token& t) {
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), value);
  if (ec != std::errc{} || ptr != t.text.data() + t.text.size()) {
    fail("property-integer-range", t.range,
         fmt::format("integer {} is too large (at most {})", t.text, std::numeric_limits<std::int64_t>::max()));
  }
  return value;
}

Node Parser::join(const OpSyntax& op, const Token& op_token, Node lhs, Node rhs) {
  Node node;
  node.height = 1 + std::max(lhs.height, rhs.height);
  if (node.height > kMaxDepth) too_deep(op_token);
  node.expr.op = op.op;
  node.expr.range = span(lhs.expr.range, rhs.expr.range);
  // push_back, not an initializer list: that would copy both subtrees, and
  // a long chain would cost quadratic time.
  node.expr.args.reserve(2);
  node.expr.args.push_back(std::move(lhs.expr));
  node.expr.args.push_back(std::move(rhs.expr));
  return node;
}

Node Parser::parse_level(Level level) {
  switch (level) {
    case Level::implication: return parse_implication();
    case Level::prefix: return parse_unary();
    case Level::comparison: return parse_comparison();
    case Level::atom: return parse_atom();
    default: return parse_left_assoc(level);
  }
}

Node Parser::parse_implication() {
  Node lhs = parse_level(Level::equivalence);
  const OpSyntax* op = detail::find_binary(Level::implication, peek().text);
  if (op == nullptr || peek().kind != TokenKind::symbol) return lhs;
  const Token& op_token = advance();
  const Nest nest(*this, op_token);
  Node rhs = parse_implication();
  return join(*op, op_token, std::move(lhs), std::move(rhs));
}

// One level of left-associative operators (`<->`, or, and, `+ -`), looping
// rather than recursing so that a long chain costs no stack.
Node Parser::parse_left_assoc(Level level) {
  const auto next = static_cast<Level>(static_cast<int>(level) + 1);
  Node lhs = parse_level(next);
  for (;;) {
    const Token& t = peek();
    if (t.kind != TokenKind::symbol && t.kind != TokenKind::identifier) return lhs;
    const OpSyntax* op = detail::find_binary(level, t.text);
    if (op == nullptr) return lhs;
    const Token& op_token = advance();
    Node rhs = parse_level(next);
    lhs = join(*op, op_token, std::move(lhs), std::move(rhs));
  }
}

// Comparisons do not chain: `a < b < c` is an error rather than a
// comparison of a truth value with c.
Node Parser::parse_comparison() {
  auto comparison_here = [&]() -> const OpSyntax* {
    const Token& t = peek();
    if (t.kind != TokenKind::symbol) return nullptr;
    const OpSyntax* op = detail::find_binary(Level::comparison, t.text);
    if (op != nullptr && op->op == Op::le && le_ends_formula_) return nullptr;
    return op;
  };
  Node lhs = parse_level(Level::additive);
  const OpSyntax* op = comparison_here();
  if (op == nullptr) return lhs;
  const Token& op_token = advance();
  Node rhs = parse_level(Level::additive);
  if (comparison_here() != nullptr) {
    fail("property-chained-comparison", peek().range,
         fmt::format("comparisons do not chain: '{}' follows the comparison '{}' (write 'a < b && b < c', or "
                     "parenthesise)",
                     peek().text, op_token.text),
         &op_token, "the first comparison is here");
  }
  return join(*op, op_token, std::move(lhs), std::move(rhs));
}

// Whether the identifier at `ahead` starts a name or count path rather than
// acting as the keyword it spells: it does when followed by '.', or by '['
// that does not open a step bound `[<=`.
bool Parser::starts_path(std::size_t ahead) const {
  const Token& next = peek(ahead + 1);
  return next.is(".") || (next.is("[") && !peek(ahead + 2).is("<="));
}

Node Parser::parse_unary() {
  const Token& t = peek();
  if (t.kind == TokenKind::symbol || t.kind == TokenKind::identifier) {
    const OpSyntax* op = detail::find_prefix(t.text);
    const bool word = t.kind == TokenKind::identifier;
    if (op != nullptr && !(word && starts_path(0))) {
      const Token& op_token = advance();
      const Nest nest(*this, op_token);
      const std::optional<std::uint64_t> bound = parse_bound(*op, op_token);
      Node operand = parse_unary();
      Node node;
      node.height = 1 + operand.height;
      if (node.height > kMaxDepth) too_deep(op_token);
      node.expr.op = op->op;
      node.expr.bound = bound;
      node.expr.range = span(op_token.range, operand.expr.range);
      node.expr.args.push_back(std::move(operand.expr));
      return node;
    }
    // `E [ ... ]` is an until unless the brackets hold just one word: then
    // it is a count (or index) of an agent named E.
    const OpSyntax* until = word ? detail::find_until(t.text) : nullptr;
    if (until != nullptr && peek(1).is("[")) {
      const Token& inside = peek(2);
      const bool one_word = (inside.kind == TokenKind::identifier || inside.kind == TokenKind::integer ||
                             inside.kind == TokenKind::pattern) &&
                            peek(3).is("]");
      if (!one_word) return parse_until(*until);
    }
  }
  return parse_comparison();
}

// `[<=k]` right after a temporal operator or `U`, when there is one.
std::optional<std::uint64_t> Parser::parse_bound(const OpSyntax& op, const Token& op_token) {
  if (!at("[") || !peek(1).is("<=")) return std::nullopt;
  if (!op.bounded) {
    fail("property-bound", span(peek().range, peek(1).range),
         fmt::format("'{}' takes no step bound: only EF, AF, EG, AG and the until's U take '[<=k]'", op_token.text));
  }
  const Token& open = advance();
  advance();  // <=
  if (peek().kind != TokenKind::integer) {
    fail_expected(fmt::format("the step bound (a non-negative integer) after '{}[<='", op_token.text),
                  "property-bound");
  }
  const auto value = static_cast<std::uint64_t>(integer_value(advance()));
  expect_closer(open, "]", fmt::format("']' to close the step bound of '{}'", op_token.text));
  return value;
}

// `E [ F U G ]`, `A [ F U[<=k] G ]`.
Node Parser::parse_until(const OpSyntax& until) {
  const Token& quantifier = advance();
  const Token& open = advance();  // [
  const Nest nest(*this, open);
  const bool saved = le_ends_formula_;
  le_ends_formula_ = false;
  Node lhs = parse_formula();
  if (!peek().is_word(detail::kUntilWord)) {
    fail_unclosed(open, fmt::format("'U' after the left side of the until '{} [ ... U ... ]'", quantifier.text));
  }
  const Token& u = advance();
  const std::optional<std::uint64_t> bound = parse_bound(until, u);
  Node rhs = parse_formula();
  if (!at("]")) fail_unclosed(open, fmt::format("an operator or ']' to close the until '{} [ ... ]'", quantifier.text));
  const Token& close = advance();
  le_ends_formula_ = saved;
  Node node;
  node.height = 1 + std::max(lhs.height, rhs.height);
  if (node.height > kMaxDepth) too_deep(quantifier);
  node.expr.op = until.op;
  node.expr.bound = bound;
  node.expr.range = span(quantifier.range, close.range);
  node.expr.args.reserve(2);
  node.expr.args.push_back(std::move(lhs.expr));
  node.expr.args.push_back(std::move(rhs.expr));
  return node;
}

Node Parser::parse_atom() {
  const Token& t = peek();
  Node node;
  switch (t.kind) {
    case TokenKind::integer:
      node.expr.op = Op::integer;
      node.expr.value = integer_value(t);
      node.expr.range = advance().range;
      return node;
    case TokenKind::identifier: {
      const auto& truth = detail::syntax(Op::truth).spellings;
      const auto it = std::find(truth.begin(), truth.end(), t.text);
      if (it != truth.end() && !starts_path(0)) {
        node.expr.op = Op::truth;
        node.expr.value = it - truth.begin();
        node.expr.range = advance().range;
        return node;
      }
      return parse_path();
    }
    case TokenKind::symbol:
      if (t.text == "(") {
        const Token& open = advance();
        const Nest nest(*this, open);
        const bool saved = le_ends_formula_;
        le_ends_formula_ = false;
        node = parse_formula();
        if (!at(")")) fail_unclosed(open, "an operator or ')' to close the parenthesis");
        le_ends_formula_ = saved;
        // The parentheses belong to the range, so that an operator's range,
        // spanning its operands', covers them too.
        node.expr.range = span(open.range, advance().range);
        return node;
      }
      break;
    default: break;
  }
  const Token& before = previous();
  if (pos_ == 0 || before.is(";") || before.is(":")) fail_expected("a formula");
  fail_expected(fmt::format("a formula after '{}'", before.text));
}

// `IDENT ('.' IDENT | '[' INTEGER ']')*` is a name; `WHERE[PATTERN]`, WHERE
// one or two identifiers, is a count. `X[3]` followed by '.' is a step of a
// name path (`robot[3].led`); otherwise `X[...]` is a count.
Node Parser::parse_path() {
  const Token& first = advance();
  Node node;
  std::string text(first.text);
  int parts = 1;
  bool indexed = false;
  const Token* last = &first;
  for (;;) {
    if (at(".")) {
      advance();
      if (peek().kind != TokenKind::identifier) fail_expected(fmt::format("a name after '{}.'", text));
      last = &advance();
      text += '.';
      text += last->text;
      ++parts;
      continue;
    }
    // `recv(X)` and `sent(X)` are the robot's counts `recv[X]`, `sent[X]`
    // (also per robot: `robot[2].recv(R)`)
    const std::string_view leaf = last->text;
    if (at("(") && (leaf == "recv" || leaf == "sent") && (parts == 1 || (indexed && parts == 2))) {
      const Token& open = advance();
      const Token& inside = peek();
      if (inside.kind != TokenKind::identifier && inside.kind != TokenKind::integer &&
          inside.kind != TokenKind::pattern) {
        fail_expected(fmt::format("an object pattern ([A-Za-z0-9_*]+) in '{}(...)'", text));
      }
      node.expr.pattern = inside.text;
      advance();
      if (!at(")")) fail_unclosed(open, fmt::format("')' to close '{}({}'", text, inside.text));
      node.expr.op = Op::count;
      node.expr.text = std::move(text);
      node.expr.range = span(first.range, advance().range);
      return node;
    }
    if (!at("[")) break;
    const Token& inside = peek(1);
    const bool closed = peek(2).is("]");
    // a count: WHERE[...] or COLONY.AGENT[...], or per robot ROBOT[i].WHERE[...]
    const bool plain_where = !indexed && parts <= 2;
    const bool where_shaped = plain_where || (indexed && parts == 2 && inside.kind != TokenKind::integer);
    const bool index = inside.kind == TokenKind::integer && closed && (!plain_where || peek(3).is("."));
    if (index) {
      advance();
      advance();
      last = &advance();
      text += '[';
      text += inside.text;
      text += ']';
      indexed = true;
      continue;
    }
    if (!where_shaped) {
      advance();
      fail_expected(fmt::format("an integer index after '{}[' (a count 'WHERE[PATTERN]' names one agent or "
                                "environment, or COLONY.AGENT, before its '[')",
                                text));
    }
    const Token& open = advance();
    if (inside.kind != TokenKind::identifier && inside.kind != TokenKind::integer &&
        inside.kind != TokenKind::pattern) {
      fail_expected(fmt::format("an object pattern ([A-Za-z0-9_*]+) in the count '{}[...]'", text));
    }
    node.expr.pattern = inside.text;
    advance();
    if (!at("]")) fail_unclosed(open, fmt::format("']' to close the count '{}[{}'", text, inside.text));
    node.expr.op = Op::count;
    node.expr.text = std::move(text);
    node.expr.range = span(first.range, advance().range);
    return node;
  }
  node.expr.op = Op::name;
  node.expr.text = std::move(text);
  node.expr.range = span(first.range, last->range);
  return node;
}

// A property that starts with a word the language does not know, followed
// by what could start a formula, is most likely a misspelt statement
// (`reachble x > 0`): say so rather than "expected an operator".
void Parser::check_unknown_statement() {
  const Token& word = peek();
  if (word.kind != TokenKind::identifier || detail::is_keyword(word.text)) return;
  const Token& next = peek(1);
  if ((word.text == "recv" || word.text == "sent") && next.is("(")) return;  // recv(X), sent(X)
  const bool formula_follows = (next.kind == TokenKind::identifier && !detail::is_keyword(next.text)) ||
                               next.kind == TokenKind::integer || next.is("(") ||
                               (next.kind == TokenKind::identifier && detail::find_prefix(next.text) != nullptr);
  if (!formula_follows) return;
  std::string statements;
  for (const auto& k : detail::kind_table()) {
    statements += statements.empty() ? "" : ", ";
    statements += k.keyword;
    switch (k.shape) {
      case Shape::plain: break;
      case Shape::limit: statements += "(N)"; break;
      case Shape::formula: statements += " F"; break;
      case Shape::latency: statements += fmt::format(" P {} Q [<= N]", detail::kLatencyArrow); break;
    }
  }
  fail("property-unknown-statement", word.range,
       fmt::format("unknown statement '{}': a property is one of {}, or a formula", word.text, statements));
}

void Parser::parse_statement(Property& property, const detail::KindSyntax& statement) {
  const Token& keyword = advance();
  property.kind = statement.kind;
  switch (statement.shape) {
    case Shape::plain:
      if (!at_end()) fail_expected(fmt::format("';' after '{}', which takes no formula", keyword.text));
      return;
    case Shape::limit: {
      if (!at("(")) {
        fail_expected(fmt::format("'(' and the limit after '{}' (as in '{}(255)')", keyword.text, keyword.text),
                      "property-missing-limit");
      }
      const Token& open = advance();
      if (peek().kind != TokenKind::integer) {
        fail_expected(fmt::format("the limit (a non-negative integer) in '{}(...)'", keyword.text),
                      "property-missing-limit");
      }
      property.limit = static_cast<std::uint64_t>(integer_value(advance()));
      expect_closer(open, ")", fmt::format("')' to close '{}('", keyword.text));
      return;
    }
    case Shape::formula:
      if (at_end()) fail_expected(fmt::format("a formula after '{}'", keyword.text));
      property.formula = parse_formula().expr;
      return;
    case Shape::latency: {
      if (at_end()) fail_expected("the trigger formula after 'latency'");
      property.formula = parse_formula().expr;
      if (!at(detail::kLatencyArrow)) {
        fail_expected(fmt::format("an operator or '{}' between the trigger and the response of 'latency'",
                                  detail::kLatencyArrow));
      }
      advance();
      if (at_end()) fail_expected(fmt::format("the response formula after '{}'", detail::kLatencyArrow));
      le_ends_formula_ = true;
      property.target = parse_formula().expr;
      le_ends_formula_ = false;
      if (at("<=")) {
        advance();
        if (peek().kind != TokenKind::integer) {
          fail_expected("the step limit (a non-negative integer) after the response's '<='",
                        "property-missing-limit");
        }
        property.limit = static_cast<std::uint64_t>(integer_value(advance()));
      }
      return;
    }
  }
}

Property Parser::parse_property() {
  depth_ = 0;
  le_ends_formula_ = false;
  Property property;
  if (peek().kind == TokenKind::identifier && peek(1).is(":")) {
    const Token& name = advance();
    advance();
    property.name = name.text;
    if (at_end()) {
      fail("property-empty", peek().range,
           fmt::format("property '{}' is empty: expected a statement or a formula after '{}:', found {}", name.text,
                       name.text, describe(peek())));
    }
  }
  const Token& first = peek();
  const detail::KindSyntax* statement =
      first.kind == TokenKind::identifier ? detail::find_statement(first.text) : nullptr;
  // A statement keyword followed by '[' or '.' is the start of a count or
  // name of that name, as everywhere else.
  if (statement != nullptr && !starts_path(0)) {
    parse_statement(property, *statement);
  } else {
    check_unknown_statement();
    property.kind = PropertyKind::ctl;
    property.formula = parse_formula().expr;
  }
  property.range = span(first.range, previous().range);
  property.text = file_.text().substr(property.range.begin.offset, property.range.length);
  if (!at_end()) {
    if (statement != nullptr && statement->shape == Shape::limit) {
      fail_expected(fmt::format("';' after '{}'", property.text));
    }
    fail_expected("an operator or ';' to end the property");
  }
  return property;
}

std::vector<Property> Parser::parse_file() {
  std::vector<Property> properties;
  while (peek().kind != TokenKind::end) {
    if (at(";")) {
      diagnostics_.error("property-empty", peek().range, "empty property: nothing before this ';'");
      advance();
      continue;
    }
    try {
      properties.push_back(parse_property());
    } catch (const SyntaxError&) {
      // One error per property: skip the rest of it.
      while (!at_end()) advance();
    }
    if (at(";")) advance();
  }
  return properties;
}

}  // namespace

std::vector<Property> parse_properties(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  Parser parser(file, detail::lex_properties(file), diagnostics);
  return parser.parse_file();
}

bool pattern_matches(std::string_view pattern, std::string_view name) {
  std::size_t p = 0, n = 0, star = std::string_view::npos, resume = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = n;
    } else if (p < pattern.size() && pattern[p] == name[n]) {
      ++p;
      ++n;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      n = ++resume;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::vector<Directive> take_directives(std::string& text) {
  std::vector<Directive> out;
  std::size_t begin = 0;
  std::uint32_t line = 1;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string_view l(text.data() + begin, end - begin);
    const auto first = l.find_first_not_of(" \t");
    if (first != std::string_view::npos && l[first] == '%') {
      std::string_view rest = l.substr(first + 1);
      while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t' || rest.back() == '\r')) rest.remove_suffix(1);
      const auto gap = rest.find_first_of(" \t");
      Directive d{line, static_cast<std::uint32_t>(first + 1), std::string(rest.substr(0, gap)), {}};
      if (gap != std::string_view::npos) {
        std::string_view arg = rest.substr(gap);
        arg.remove_prefix(std::min(arg.find_first_not_of(" \t"), arg.size()));
        d.argument = std::string(arg);
      }
      out.push_back(std::move(d));
      for (std::size_t i = begin; i < end; ++i) text[i] = ' ';
    }
    begin = end + 1;
    ++line;
  }
  return out;
}

bool is_temporal(Op op) noexcept {
  switch (op) {
    case Op::EX: case Op::AX: case Op::EF: case Op::AF: case Op::EG: case Op::AG: case Op::EU: case Op::AU:
      return true;
    default:
      return false;
  }
}

}  // namespace xpmc::explorer
