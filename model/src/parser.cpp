#include "xpmc/model/parser.hpp"

#include <algorithm>
#include <charconv>
#include <string_view>

#include <fmt/format.h>

#include "xpmc/model/lexer.hpp"

namespace xpmc::model {

namespace {

// Largest capacity `n` accepted: far beyond any real colony, small enough
// that every later engine can count in 32 bits.
constexpr std::uint64_t kMaxCapacity = 1'000'000;

struct SyntaxError {};

class Parser {
 public:
  Parser(const SourceFile& file, std::vector<Token> tokens, Diagnostics& diagnostics)
      : file_(file), tokens_(std::move(tokens)), diagnostics_(diagnostics) {}

  Model parse_file();

 private:
  const Token& peek(std::size_t ahead = 0) const {
    const std::size_t i = pos_ + ahead;
    return i < tokens_.size() ? tokens_[i] : tokens_.back();
  }
  bool at(TokenKind kind) const { return peek().kind == kind; }
  const Token& advance() {
    const Token& t = peek();
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }

  static std::string describe(const Token& t) {
    switch (t.kind) {
      case TokenKind::identifier: return fmt::format("name '{}'", t.text);
      case TokenKind::number: return fmt::format("number {}", t.text);
      case TokenKind::end_of_file: return "end of file";
      default: return fmt::format("'{}'", t.text);
    }
  }

  [[noreturn]] void fail(std::string code, SourceRange range, std::string message) {
    diagnostics_.error(std::move(code), range, std::move(message));
    throw SyntaxError{};
  }
  [[noreturn]] void fail_expected(std::string_view what) {
    fail("syntax", peek().range, fmt::format("expected {}, found {}", what, describe(peek())));
  }
  const Token& expect(TokenKind kind, std::string_view what) {
    if (!at(kind)) fail_expected(what);
    return advance();
  }

  static SourceRange span(const SourceRange& from, const SourceRange& to) {
    return SourceRange{from.begin, to.begin.offset + to.length - from.begin.offset};
  }
  SourceRange span_from(const SourceRange& from) const {
    const Token& last = tokens_[pos_ == 0 ? 0 : pos_ - 1];
    return span(from, last.range);
  }

  Name name_of(const Token& t) const { return Name{std::string(t.text), t.range}; }

  std::vector<Name> parse_names(std::string_view what, SourceRange& braces);
  NameList parse_name_list(std::string_view what);
  Multiset parse_multiset(std::string_view what);
  Name parse_single_name(std::string_view key);
  Located<std::uint32_t> parse_capacity();
  SimpleRule parse_simple_rule();
  Rule parse_rule();
  Program parse_program();
  Agent parse_agent(const Name& name);
  void parse_colony_body(Colony& colony);
  void parse_swarm_body(Model& model);
  void end_item(std::string_view what);
  void lulu_cut(const Token& first, std::string_view block, std::string code, std::string what,
                std::size_t skip_assign_at);
  template <class T>
  bool check_duplicate(const std::optional<T>& existing, const Token& key);

  const SourceFile& file_;
  std::vector<Token> tokens_;
  Diagnostics& diagnostics_;
  std::size_t pos_ = 0;
  bool cut_ = false;  // Lulu stopped reading at a stray token: no more definitions follow
};

// `{ name, name, ... }`. Lulu collects the names and ignores the commas, so a
// missing, doubled or trailing comma is a leniency.
std::vector<Name> Parser::parse_names(std::string_view what, SourceRange& braces) {
  const Token& open = expect(TokenKind::left_brace, fmt::format("'{{' to start {}", what));
  std::vector<Name> names;
  bool comma_pending = false;  // a comma was read since the last name
  const Token* last_comma = nullptr;
  for (;;) {
    const Token& t = peek();
    if (t.kind == TokenKind::identifier) {
      if (!names.empty() && !comma_pending) {
        diagnostics_.warning("lenient-list-comma", t.range,
                             fmt::format("missing ',' before '{}' in {} (Lulu accepts names without separators)",
                                         t.text, what));
      }
      names.push_back(name_of(advance()));
      comma_pending = false;
    } else if (t.kind == TokenKind::comma) {
      if (names.empty() || comma_pending) {
        diagnostics_.warning("lenient-extra-comma", t.range,
                             fmt::format("extra ',' in {} (Lulu ignores it)", what));
      }
      last_comma = &advance();
      comma_pending = true;
    } else if (t.kind == TokenKind::right_brace) {
      if (comma_pending && !names.empty()) {
        diagnostics_.warning("lenient-trailing-comma", last_comma->range,
                             fmt::format("trailing ',' at the end of {} (Lulu ignores it)", what));
      }
      braces = span(open.range, advance().range);
      return names;
    } else if (t.kind == TokenKind::number) {
      fail("syntax", t.range,
           fmt::format("expected an object name in {}, found number {} (Lulu would silently drop it; "
                       "object names start with a letter or '_')",
                       what, t.text));
    } else {
      fail_expected(fmt::format("a name, ',' or '}}' in {}", what));
    }
  }
}

NameList Parser::parse_name_list(std::string_view what) {
  NameList list;
  list.items = parse_names(what, list.range);
  return list;
}

Multiset Parser::parse_multiset(std::string_view what) {
  Multiset set;
  set.items = parse_names(what, set.range);
  return set;
}

Name Parser::parse_single_name(std::string_view key) {
  return name_of(expect(TokenKind::identifier, fmt::format("an object name after '{} ='", key)));
}

Located<std::uint32_t> Parser::parse_capacity() {
  const Token& t = expect(TokenKind::number, "a number after 'n ='");
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), value);
  if (ec != std::errc{} || ptr != t.text.data() + t.text.size() || value > kMaxCapacity) {
    fail("capacity-range", t.range, fmt::format("capacity n = {} is too large (at most {})", t.text, kMaxCapacity));
  }
  return Located<std::uint32_t>{static_cast<std::uint32_t>(value), t.range};
}

SimpleRule Parser::parse_simple_rule() {
  SimpleRule rule;
  const Token& lhs = expect(TokenKind::identifier, "an object name to start a rule");
  rule.lhs = name_of(lhs);
  const Token& op = peek();
  bool found = false;
  for (const auto& k : kRuleKinds) {
    if (op.text == k.op && op.kind != TokenKind::identifier) {
      rule.kind = k.kind;
      found = true;
      break;
    }
  }
  if (!found) {
    fail("syntax", op.range,
         fmt::format("expected a rule operator ('->', '<->', '<=>', '<I=>' or '<=O>') after '{}', found {}",
                     lhs.text, describe(op)));
  }
  advance();
  rule.rhs = name_of(expect(TokenKind::identifier, fmt::format("an object name after '{}'", op.text)));
  rule.range = span(lhs.range, rule.rhs.range);
  return rule;
}

Rule Parser::parse_rule() {
  Rule rule;
  rule.first = parse_simple_rule();
  if (at(TokenKind::slash)) {
    advance();
    rule.alternative = parse_simple_rule();
    if (at(TokenKind::slash)) {
      fail("syntax", peek().range, "a checking rule has exactly two rules ('r1 / r2'); Lulu cannot read a third");
    }
  }
  rule.range = span(rule.first.range, rule.alternative ? rule.alternative->range : rule.first.range);
  return rule;
}

Program Parser::parse_program() {
  Program program;
  const Token& open = expect(TokenKind::less, "'<' to start a program");
  if (at(TokenKind::greater)) fail("empty-program", span(open.range, peek().range), "empty program: a program needs at least one rule");
  for (;;) {
    program.rules.push_back(parse_rule());
    if (at(TokenKind::comma)) {
      advance();
      continue;
    }
    if (at(TokenKind::greater)) break;
    fail_expected("',' or '>' after a rule");
  }
  program.range = span(open.range, advance().range);
  return program;
}

// `name = ({objects}; <program>, <program>, ...);`
Agent Parser::parse_agent(const Name& name) {
  Agent agent;
  agent.name = name;
  const std::string what = fmt::format("the objects of agent '{}'", name.value);
  expect(TokenKind::left_paren, fmt::format("'(' to start agent '{}'", name.value));
  agent.objects = parse_multiset(what);
  expect(TokenKind::semicolon, fmt::format("';' after {}", what));
  bool comma_pending = false;
  const Token* last_comma = nullptr;
  for (;;) {
    const Token& t = peek();
    if (t.kind == TokenKind::less) {
      if (!agent.programs.empty() && !comma_pending) {
        diagnostics_.warning("lenient-program-comma", t.range,
                             fmt::format("missing ',' before this program of agent '{}' (Lulu accepts programs "
                                         "without separators)",
                                         name.value));
      }
      agent.programs.push_back(parse_program());
      comma_pending = false;
    } else if (t.kind == TokenKind::comma) {
      if (agent.programs.empty() || comma_pending) {
        diagnostics_.warning("lenient-extra-comma", t.range,
                             fmt::format("extra ',' between the programs of agent '{}' (Lulu ignores it)", name.value));
      }
      last_comma = &advance();
      comma_pending = true;
    } else if (t.kind == TokenKind::right_paren) {
      if (comma_pending && !agent.programs.empty()) {
        diagnostics_.warning("lenient-trailing-comma", last_comma->range,
                             fmt::format("trailing ',' after the last program of agent '{}' (Lulu ignores it)",
                                         name.value));
      }
      advance();
      break;
    } else {
      fail_expected(fmt::format("'<' (a program), ',' or ')' in agent '{}'", name.value));
    }
  }
  while (at(TokenKind::right_paren)) {
    diagnostics_.warning("lenient-stray-paren", peek().range,
                         fmt::format("stray ')' after agent '{}' (Lulu ignores it)", name.value));
    advance();
  }
  agent.range = span_from(name.range);
  return agent;
}

void Parser::end_item(std::string_view what) {
  expect(TokenKind::semicolon, fmt::format("';' after {}", what));
}

// Lulu reads a block as `key = value;` items and ends the block at the
// first ';' that is not part of an item it knows. Tokens it does not know
// are skipped, and every enclosing block then also ends at its next ';'. So
// from `first` on, Lulu defines nothing more: if the rest of the file holds
// a definition (an '='), Lulu would silently drop it and that is an error;
// otherwise the skipped tokens are reported and the parse ends there, with
// the model exactly as Lulu has it.
void Parser::lulu_cut(const Token& first, std::string_view block, std::string code, std::string what,
                      std::size_t skip_assign_at) {
  std::size_t end = pos_;
  while (tokens_[end].kind != TokenKind::semicolon && tokens_[end].kind != TokenKind::end_of_file) ++end;
  const SourceRange skipped = span(first.range, tokens_[end].kind == TokenKind::semicolon
                                                    ? tokens_[end].range
                                                    : tokens_[end == pos_ ? end : end - 1].range);
  for (std::size_t i = pos_; i < tokens_.size(); ++i) {
    if (tokens_[i].kind != TokenKind::assign || i == skip_assign_at) continue;
    const Token& lost = i > 0 && tokens_[i - 1].kind == TokenKind::identifier ? tokens_[i - 1] : tokens_[i];
    auto& d = diagnostics_.error(
        "lulu-stops-reading", lost.range,
        fmt::format("this definition would be ignored: Lulu stops reading {} at {} on line {} and defines "
                    "nothing after it",
                    block, what, first.range.begin.line));
    d.notes.push_back(DiagnosticNote{first.range, fmt::format("{} starts here", what)});
    throw SyntaxError{};
  }
  diagnostics_.warning(std::move(code), skipped,
                       fmt::format("{}: Lulu skips everything up to the next ';' and ends {} there", what, block));
  pos_ = tokens_.size() - 1;
  cut_ = true;
}

template <class T>
bool Parser::check_duplicate(const std::optional<T>& existing, const Token& key) {
  if (!existing) return false;
  auto& d = diagnostics_.error("duplicate-key", key.range, fmt::format("'{}' is defined twice", key.text));
  d.notes.push_back(DiagnosticNote{existing->range, "first defined here"});
  return true;
}

constexpr std::string_view kColonyKeys[] = {"A", "e", "f", "n", "env", "B"};

void Parser::parse_colony_body(Colony& colony) {
  const std::string block = fmt::format("colony '{}'", colony.name.value);
  const Token& open = expect(TokenKind::left_brace, fmt::format("'{{' to start {}", block));
  for (;;) {
    const Token& t = peek();
    if (t.kind == TokenKind::right_brace) {
      colony.range = span(colony.name.range, advance().range);
      return;
    }
    if (t.kind == TokenKind::end_of_file) {
      auto& d = diagnostics_.error("syntax", t.range, fmt::format("missing '}}' at the end of {}", block));
      d.notes.push_back(DiagnosticNote{open.range, "opened here"});
      throw SyntaxError{};
    }
    if (t.kind != TokenKind::identifier || peek(1).kind != TokenKind::assign) {
      lulu_cut(t, block, "lenient-stray-tokens", fmt::format("stray {} in {}", describe(t), block), tokens_.size());
      return;
    }
    const Token& key = advance();
    const std::size_t assign_at = pos_;
    advance();  // '='
    const std::string_view k = key.text;
    const bool reserved = std::find(std::begin(kColonyKeys), std::end(kColonyKeys), k) != std::end(kColonyKeys);
    if (reserved && at(TokenKind::left_paren)) {
      fail("reserved-agent-name", key.range,
           fmt::format("'{}' is a colony key and cannot name an agent (Lulu would read this as the key)", k));
    }
    if (k == "A") {
      const bool dup = check_duplicate(colony.alphabet, key);
      auto list = parse_name_list(fmt::format("the alphabet A of {}", block));
      if (!dup) colony.alphabet = std::move(list);
    } else if (k == "e" || k == "f") {
      auto& slot = k == "e" ? colony.elementary : colony.final_object;
      const bool dup = check_duplicate(slot, key);
      auto name = parse_single_name(k);
      if (!dup) slot = std::move(name);
    } else if (k == "n") {
      const bool dup = check_duplicate(colony.capacity, key);
      auto n = parse_capacity();
      if (!dup) colony.capacity = n;
    } else if (k == "env") {
      const bool dup = check_duplicate(colony.env, key);
      auto env = parse_multiset(fmt::format("the environment of {}", block));
      if (!dup) colony.env = std::move(env);
    } else if (k == "B") {
      const bool dup = check_duplicate(colony.agent_names, key);
      auto list = parse_name_list(fmt::format("the agent list B of {}", block));
      if (!dup) colony.agent_names = std::move(list);
    } else if (at(TokenKind::left_paren)) {
      colony.agents.push_back(parse_agent(name_of(key)));
      end_item(fmt::format("agent '{}'", k));
      continue;
    } else {
      lulu_cut(key, block, "lenient-unknown-key", fmt::format("unknown key '{}' in {}", k, block), assign_at);
      return;
    }
    end_item(fmt::format("'{}'", k));
  }
}

void Parser::parse_swarm_body(Model& model) {
  const std::string block = "the P swarm";
  const Token& open = expect(TokenKind::left_brace, "'{' to start the P swarm");
  for (;;) {
    const Token& t = peek();
    if (t.kind == TokenKind::right_brace) {
      advance();
      return;
    }
    if (t.kind == TokenKind::end_of_file) {
      auto& d = diagnostics_.error("syntax", t.range, "missing '}' at the end of the P swarm");
      d.notes.push_back(DiagnosticNote{open.range, "opened here"});
      throw SyntaxError{};
    }
    if (t.kind != TokenKind::identifier || peek(1).kind != TokenKind::assign) {
      lulu_cut(t, block, "lenient-stray-tokens", fmt::format("stray {} in the P swarm", describe(t)), tokens_.size());
      return;
    }
    const Token& key = advance();
    const std::size_t assign_at = pos_;
    advance();  // '='
    const std::string_view k = key.text;
    if (k == "global_env" || k == "in_global_env" || k == "out_global_env") {
      auto& slot = k == "global_env" ? model.global_env : k == "in_global_env" ? model.in_global_env : model.out_global_env;
      const bool dup = check_duplicate(slot, key);
      auto env = parse_multiset(fmt::format("'{}'", k));
      if (!dup) slot = std::move(env);
    } else if (k == "C") {
      const bool dup = check_duplicate(model.colony_names, key);
      auto list = parse_name_list("the colony list C");
      if (!dup) model.colony_names = std::move(list);
    } else if (at(TokenKind::left_brace)) {
      Colony colony;
      colony.name = name_of(key);
      parse_colony_body(colony);
      model.colonies.push_back(std::move(colony));
      if (cut_) return;
      end_item(fmt::format("colony '{}'", k));
      continue;
    } else {
      lulu_cut(key, block, "lenient-unknown-key", fmt::format("unknown key '{}' in the P swarm", k), assign_at);
      return;
    }
    end_item(fmt::format("'{}'", k));
  }
}

Model Parser::parse_file() {
  Model model;
  const Token& name = expect(TokenKind::identifier, "'pswarm = {' or '<name> = {' to start the model");
  model.name = name_of(name);
  expect(TokenKind::assign, fmt::format("'=' after '{}'", name.text));
  if (name.text == "pswarm") {
    model.kind = ModelKind::swarm;
    parse_swarm_body(model);
  } else {
    model.kind = ModelKind::colony;
    Colony colony;
    colony.name = model.name;
    parse_colony_body(colony);
    model.colonies.push_back(std::move(colony));
  }
  if (cut_) return model;
  if (at(TokenKind::semicolon)) advance();
  if (!at(TokenKind::end_of_file)) {
    fail("syntax", peek().range,
         fmt::format("unexpected {} after the end of the model (Lulu reads one model per file)", describe(peek())));
  }
  return model;
}

}  // namespace

std::optional<Model> parse(const SourceFile& file, Diagnostics& diagnostics) {
  const std::size_t errors_before = diagnostics.error_count();
  std::vector<Token> tokens = lex(file, diagnostics);
  if (diagnostics.error_count() != errors_before) return std::nullopt;
  Parser parser(file, std::move(tokens), diagnostics);
  try {
    return parser.parse_file();
  } catch (const SyntaxError&) {
    return std::nullopt;
  }
}

}  // namespace xpmc::model
