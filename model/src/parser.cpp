#include "xpmc/model/parser.hpp"

#include <algorithm>
#include <charconv>
#include <string_view>
#include <type_traits>
#include <unordered_set>

#include <fmt/format.h>

#include "xpmc/model/lexer.hpp"

namespace xpmc::model {

namespace {

// Largest capacity `n` accepted: far beyond any real colony, small enough
// that every later engine can count in 32 bits.
constexpr std::uint64_t kMaxCapacity = 1'000'000;

struct SyntaxError {};

// What a message says a part of the file is ("the objects of agent 'a'"),
// formatted only when a message needs it: most items of a large file need
// none, and formatting each would cost more than parsing it.
class Describe {
 public:
  Describe(std::string_view text) : text_(text) {}
  Describe(const char* text) : text_(text) {}
  Describe(const std::string& text) : text_(text) {}
  // A callable returning the text; it must outlive the Describe.
  template <class F>
    requires std::is_invocable_r_v<std::string, const F&>
  Describe(const F& make) : make_(&make), call_([](const void* f) { return (*static_cast<const F*>(f))(); }) {}
  std::string str() const { return call_ ? call_(make_) : std::string(text_); }

 private:
  std::string_view text_;
  const void* make_ = nullptr;
  std::string (*call_)(const void*) = nullptr;
};

class Parser {
 public:
  Parser(const SourceFile& file, std::vector<Token> tokens, Diagnostics& diagnostics, const StopCheck& stop)
      : file_(file), tokens_(std::move(tokens)), diagnostics_(diagnostics), stop_(stop) {}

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
  const Token& previous() const { return tokens_[pos_ == 0 ? 0 : pos_ - 1]; }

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
  const Token& expect(TokenKind kind, const Describe& what) {
    if (!at(kind)) fail_expected(what.str());
    return advance();
  }

  static SourceRange span(const SourceRange& from, const SourceRange& to) {
    return SourceRange{from.begin, to.begin.offset + to.length - from.begin.offset};
  }
  SourceRange span_from(const SourceRange& from) const { return span(from, previous().range); }
  // The point just after the previous token: where a missing ';' belongs.
  SourceRange after_previous() const {
    const SourceRange& r = previous().range;
    return SourceRange{file_.location(r.begin.offset + r.length), 1};
  }

  Name name_of(const Token& t) const { return Name{std::string(t.text), t.range}; }
  // Index of the first '=' at or after `from` (tokens_.size() when none).
  std::size_t next_assign(std::size_t from) const {
    for (std::size_t i = from; i < tokens_.size(); ++i) {
      if (tokens_[i].kind == TokenKind::assign) return i;
    }
    return tokens_.size();
  }

  std::vector<Name> parse_names(const Describe& what, SourceRange& braces);
  NameList parse_name_list(const Describe& what);
  Multiset parse_multiset(const Describe& what);
  Name parse_single_name(std::string_view key);
  Located<std::uint32_t> parse_capacity();
  SimpleRule parse_simple_rule();
  Rule parse_rule();
  Program parse_program();
  Agent parse_agent(const Name& name);
  void parse_colony_body(Colony& colony);
  void parse_swarm_body(Model& model);
  void end_item(const Describe& what);
  template <class IsItem>
  bool skip_unknown(const Token& first, std::string_view block, std::string code, std::string subject,
                    IsItem is_item);
  [[noreturn]] void lost_definition(std::size_t assign, std::string why, const SourceRange& cause, std::string note);
  template <class T>
  bool check_duplicate(const std::optional<T>& existing, const Token& key);

  const SourceFile& file_;
  std::vector<Token> tokens_;
  Diagnostics& diagnostics_;
  StopPoll stop_;
  std::size_t pos_ = 0;
  bool cut_ = false;  // Lulu stopped reading at a ';' it did not expect: nothing more is defined
};

// `{ name, name, ... }`. Lulu collects the names up to the ';' that follows
// and ignores commas and braces, so a missing, doubled or trailing comma and
// a missing '}' are leniencies.
std::vector<Name> Parser::parse_names(const Describe& what, SourceRange& braces) {
  const Token& open = expect(TokenKind::left_brace, [&] { return fmt::format("'{{' to start {}", what.str()); });
  std::vector<Name> names;
  std::vector<std::pair<SourceRange, std::string>> missing_commas;  // reported once the list is well closed
  bool comma_pending = false;  // a comma was read since the last name
  const Token* last_comma = nullptr;
  for (;;) {
    stop_.poll();
    const Token& t = peek();
    if (t.kind == TokenKind::identifier) {
      if (peek(1).kind == TokenKind::assign) {
        auto& d = diagnostics_.error("syntax", after_previous(), fmt::format("missing '}}' at the end of {}", what.str()));
        d.notes.push_back(DiagnosticNote{open.range, "opened here"});
        throw SyntaxError{};
      }
      if (!names.empty() && !comma_pending) {
        missing_commas.emplace_back(
            t.range, fmt::format("missing ',' before '{}' in {} (Lulu accepts names without separators)", t.text,
                                    what.str()));
      }
      names.push_back(name_of(advance()));
      comma_pending = false;
    } else if (t.kind == TokenKind::comma) {
      if (names.empty() || comma_pending) {
        diagnostics_.warning("lenient-extra-comma", t.range, fmt::format("extra ',' in {} (Lulu ignores it)", what.str()));
      }
      last_comma = &advance();
      comma_pending = true;
    } else if (t.kind == TokenKind::right_brace || t.kind == TokenKind::semicolon) {
      for (auto& [range, message] : missing_commas) diagnostics_.warning("lenient-list-comma", range, std::move(message));
      if (comma_pending && !names.empty()) {
        diagnostics_.warning("lenient-trailing-comma", last_comma->range,
                             fmt::format("trailing ',' at the end of {} (Lulu ignores it)", what.str()));
      }
      if (t.kind == TokenKind::semicolon) {
        // Lulu's list ends at the ';' anyway; the ';' stays for the item.
        auto& d = diagnostics_.warning("lenient-missing-brace", after_previous(),
                                       fmt::format("missing '}}' at the end of {} (Lulu ends the list at the ';')",
                                                   what.str()));
        d.notes.push_back(DiagnosticNote{open.range, "opened here"});
        braces = span_from(open.range);
        return names;
      }
      braces = span(open.range, advance().range);
      return names;
    } else if (t.kind == TokenKind::number) {
      fail("syntax", t.range,
           fmt::format("expected an object name in {}, found number {} (Lulu would silently drop it; "
                       "object names start with a letter or '_')",
                       what.str(), t.text));
    } else {
      fail_expected(fmt::format("a name, ',' or '}}' in {}", what.str()));
    }
  }
}

NameList Parser::parse_name_list(const Describe& what) {
  NameList list;
  list.items = parse_names(what, list.range);
  return list;
}

Multiset Parser::parse_multiset(const Describe& what) {
  Multiset set;
  set.items = parse_names(what, set.range);
  return set;
}

Name Parser::parse_single_name(std::string_view key) {
  return name_of(expect(TokenKind::identifier, [&] { return fmt::format("an object name after '{} ='", key); }));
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
  rule.rhs = name_of(expect(TokenKind::identifier, [&] { return fmt::format("an object name after '{}'", op.text); }));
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
      fail("syntax", peek().range,
           "a checking rule has exactly two rules ('r1 / r2'); Lulu would garble a third into the second");
    }
  }
  rule.range = span(rule.first.range, rule.alternative ? rule.alternative->range : rule.first.range);
  return rule;
}

Program Parser::parse_program() {
  Program program;
  const Token& open = expect(TokenKind::less, "'<' to start a program");
  if (at(TokenKind::greater)) {
    fail("empty-program", span(open.range, peek().range), "empty program: a program needs at least one rule");
  }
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
  const auto what = [&] { return fmt::format("the objects of agent '{}'", name.value); };
  const Token& open = expect(TokenKind::left_paren, [&] { return fmt::format("'(' to start agent '{}'", name.value); });
  agent.objects = parse_multiset(what);
  if (!at(TokenKind::semicolon)) {
    fail("syntax", after_previous(), fmt::format("expected ';' after {}, found {}", what(), describe(peek())));
  }
  advance();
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
    } else if (t.kind == TokenKind::right_paren || t.kind == TokenKind::semicolon) {
      if (comma_pending && !agent.programs.empty()) {
        diagnostics_.warning("lenient-trailing-comma", last_comma->range,
                             fmt::format("trailing ',' after the last program of agent '{}' (Lulu ignores it)",
                                         name.value));
      }
      if (t.kind == TokenKind::semicolon) {
        // Lulu's agent ends at the ';'; the ';' stays to end the item.
        auto& d = diagnostics_.warning(
            "lenient-missing-paren", after_previous(),
            fmt::format("missing ')' at the end of agent '{}' (Lulu ends the agent at the ';')", name.value));
        d.notes.push_back(DiagnosticNote{open.range, "opened here"});
      } else {
        advance();
      }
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

// Every item ends with ';'. Lulu reads an item up to its ';', so an item
// whose ';' is missing before the block's '}' runs on into what follows:
// harmless when nothing after it defines anything, an error otherwise.
void Parser::end_item(const Describe& what) {
  if (at(TokenKind::semicolon)) {
    advance();
    return;
  }
  if (at(TokenKind::right_brace)) {
    const SourceRange where = after_previous();
    const std::size_t assign = next_assign(pos_);
    if (assign != tokens_.size()) {
      lost_definition(assign,
                      fmt::format("the ';' after {} is missing, so Lulu reads on into what follows", what.str()),
                      where, "the ';' is missing here");
    }
    diagnostics_.warning("lenient-missing-semicolon", where,
                         fmt::format("missing ';' after {} (Lulu reads on to the next ';', which defines nothing "
                                     "more here)",
                                     what.str()));
    return;
  }
  fail("syntax", after_previous(), fmt::format("expected ';' after {}, found {}", what.str(), describe(peek())));
}

void Parser::lost_definition(std::size_t assign, std::string why, const SourceRange& cause, std::string note) {
  const Token& lost = assign > 0 && tokens_[assign - 1].kind == TokenKind::identifier ? tokens_[assign - 1]
                                                                                     : tokens_[assign];
  auto& d = diagnostics_.error("lulu-stops-reading", lost.range,
                               fmt::format("Lulu would not read this definition of '{}' where it stands: {}",
                                           lost.text, why));
  d.notes.push_back(DiagnosticNote{cause, std::move(note)});
  throw SyntaxError{};
}

// Lulu reads a block as `key = value;` items it knows, ignores every other
// token (braces included), and ends the block at the first ';' that no item
// consumed. So the tokens from `first` on are skipped up to the next item
// Lulu knows or this block's own closing '}' (parsing goes on there: returns
// false), or up to a ';' (Lulu ends the block there: returns true). After
// such a ';' the enclosing blocks no longer line up with the text, so a
// later definition (an '=') is an error rather than a guess.
template <class IsItem>
bool Parser::skip_unknown(const Token& first, std::string_view block, std::string code, std::string subject,
                          IsItem is_item) {
  const std::size_t start = static_cast<std::size_t>(&first - tokens_.data());
  int depth = 0;
  for (std::size_t i = pos_;; ++i) {
    const Token& t = tokens_[i];
    if (t.kind == TokenKind::left_brace) ++depth;
    const bool closes_block = t.kind == TokenKind::right_brace && depth == 0;
    if (t.kind == TokenKind::right_brace && depth > 0) --depth;
    const bool item = i > start && t.kind == TokenKind::identifier && tokens_[i + 1].kind == TokenKind::assign &&
                      is_item(i);
    if (item || closes_block) {
      diagnostics_.warning(std::move(code), span(first.range, tokens_[i - 1].range),
                           fmt::format("{} in {}: Lulu ignores it", subject, block));
      pos_ = i;
      return false;
    }
    if (t.kind != TokenKind::semicolon && t.kind != TokenKind::end_of_file) continue;
    const std::size_t assign = next_assign(i);
    if (assign != tokens_.size()) {
      lost_definition(assign,
                      fmt::format("it ends {} at the ';' after the {} on line {}", block, subject,
                                  first.range.begin.line),
                      first.range, fmt::format("the {} is here", subject));
    }
    const Token& last = t.kind == TokenKind::end_of_file ? tokens_[i - 1] : t;
    diagnostics_.warning(std::move(code), span(first.range, last.range),
                         fmt::format("{} in {}: Lulu skips it and ends {} at the next ';'", subject, block, block));
    pos_ = tokens_.size() - 1;
    cut_ = true;
    return true;
  }
}

template <class T>
bool Parser::check_duplicate(const std::optional<T>& existing, const Token& key) {
  if (!existing) return false;
  auto& d = diagnostics_.error("duplicate-key", key.range, fmt::format("'{}' is defined twice", key.text));
  d.notes.push_back(DiagnosticNote{existing->range, "first defined here"});
  return true;
}

constexpr std::string_view kColonyKeys[] = {"A", "e", "f", "n", "env", "B"};
constexpr std::string_view kSwarmKeys[] = {"global_env", "in_global_env", "out_global_env", "C"};

template <std::size_t N>
bool is_key(const std::string_view (&keys)[N], std::string_view word) {
  return std::find(std::begin(keys), std::end(keys), word) != std::end(keys);
}

void Parser::parse_colony_body(Colony& colony) {
  const std::string block = fmt::format("colony '{}'", colony.name.value);
  const Token& open = expect(TokenKind::left_brace, fmt::format("'{{' to start {}", block));
  std::unordered_set<std::string_view> listed;  // the names B lists, once it is read
  // What Lulu reads as an item of a colony: its keys, and the agents B names
  // (or anything written as an agent, which validation then checks against B).
  auto is_item = [&](std::size_t i) {
    const std::string_view word = tokens_[i].text;
    return is_key(kColonyKeys, word) || listed.contains(word) || tokens_[i + 2].kind == TokenKind::left_paren;
  };
  for (;;) {
    stop_.poll();
    const Token& t = peek();
    if (t.kind == TokenKind::right_brace) {
      colony.range = span(colony.name.range, advance().range);
      return;
    }
    if (t.kind == TokenKind::end_of_file) {
      auto& d = diagnostics_.warning("lenient-missing-brace", after_previous(),
                                     fmt::format("missing '}}' at the end of {} (Lulu ends it at the end of the file)",
                                                 block));
      d.notes.push_back(DiagnosticNote{open.range, "opened here"});
      colony.range = span_from(colony.name.range);
      cut_ = true;
      return;
    }
    if (t.kind == TokenKind::identifier && is_key(kColonyKeys, t.text) && peek(1).kind != TokenKind::assign) {
      fail("syntax", peek(1).range, fmt::format("expected '=' after '{}', found {}", t.text, describe(peek(1))));
    }
    if (t.kind != TokenKind::identifier || peek(1).kind != TokenKind::assign) {
      if (skip_unknown(t, block, "lenient-stray-tokens", fmt::format("stray {}", describe(t)), is_item)) {
        colony.range = span_from(colony.name.range);
        return;
      }
      continue;
    }
    const Token& key = advance();
    advance();  // '='
    const std::string_view k = key.text;
    if (is_key(kColonyKeys, k) && at(TokenKind::left_paren)) {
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
      if (!dup) {
        colony.agent_names = std::move(list);
        for (const auto& n : colony.agent_names->items) listed.insert(n.value);
      }
    } else if (at(TokenKind::left_paren) || listed.contains(k)) {
      colony.agents.push_back(parse_agent(name_of(key)));
      end_item([&] { return fmt::format("agent '{}'", k); });
      continue;
    } else {
      if (skip_unknown(key, block, "lenient-unknown-key", fmt::format("unknown key '{}'", k), is_item)) {
        colony.range = span_from(colony.name.range);
        return;
      }
      continue;
    }
    end_item(fmt::format("the value of '{}'", k));
  }
}

void Parser::parse_swarm_body(Model& model) {
  const std::string block = "the P swarm";
  const Token& open = expect(TokenKind::left_brace, "'{' to start the P swarm");
  std::unordered_set<std::string_view> listed;  // the names C lists, once it is read
  auto is_item = [&](std::size_t i) {
    const std::string_view word = tokens_[i].text;
    return is_key(kSwarmKeys, word) || listed.contains(word) || tokens_[i + 2].kind == TokenKind::left_brace;
  };
  for (;;) {
    stop_.poll();
    const Token& t = peek();
    if (t.kind == TokenKind::right_brace) {
      advance();
      return;
    }
    if (t.kind == TokenKind::end_of_file) {
      auto& d = diagnostics_.warning("lenient-missing-brace", after_previous(),
                                     "missing '}' at the end of the P swarm (Lulu ends it at the end of the file)");
      d.notes.push_back(DiagnosticNote{open.range, "opened here"});
      cut_ = true;
      return;
    }
    if (t.kind == TokenKind::identifier && is_key(kSwarmKeys, t.text) && peek(1).kind != TokenKind::assign) {
      fail("syntax", peek(1).range, fmt::format("expected '=' after '{}', found {}", t.text, describe(peek(1))));
    }
    if (t.kind != TokenKind::identifier || peek(1).kind != TokenKind::assign) {
      if (skip_unknown(t, block, "lenient-stray-tokens", fmt::format("stray {}", describe(t)), is_item)) {
        return;
      }
      continue;
    }
    const Token& key = advance();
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
      if (!dup) {
        model.colony_names = std::move(list);
        for (const auto& n : model.colony_names->items) listed.insert(n.value);
      }
    } else if (at(TokenKind::left_brace) || listed.contains(k)) {
      Colony colony;
      colony.name = name_of(key);
      parse_colony_body(colony);
      model.colonies.push_back(std::move(colony));
      if (cut_) return;
      end_item(fmt::format("colony '{}'", k));
      continue;
    } else {
      if (skip_unknown(key, block, "lenient-unknown-key", fmt::format("unknown key '{}'", k), is_item)) {
        return;
      }
      continue;
    }
    end_item(fmt::format("the value of '{}'", k));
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
    // Lulu ignores tokens after the model unless they define another model,
    // which then replaces the first.
    const Token& first = peek();
    const std::size_t assign = next_assign(pos_);
    if (assign != tokens_.size()) {
      fail("syntax", first.range,
           fmt::format("unexpected {} after the end of the model (a Lulu file holds one model; Lulu would keep "
                       "only the last)",
                       describe(first)));
    }
    diagnostics_.warning("lenient-trailing-tokens", span(first.range, tokens_[tokens_.size() - 2].range),
                         "tokens after the end of the model: Lulu ignores them");
  }
  return model;
}

}  // namespace

std::optional<Model> parse(const SourceFile& file, Diagnostics& diagnostics, const StopCheck& stop) {
  const std::size_t errors_before = diagnostics.error_count();
  std::vector<Token> tokens = lex(file, diagnostics, stop);
  if (diagnostics.error_count() != errors_before) return std::nullopt;
  StopPoll(stop).now();
  Parser parser(file, std::move(tokens), diagnostics, stop);
  try {
    return parser.parse_file();
  } catch (const SyntaxError&) {
    return std::nullopt;
  }
}

}  // namespace xpmc::model
