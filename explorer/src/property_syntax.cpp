#include "property_syntax.hpp"

#include <algorithm>
#include <cctype>

namespace xpmc::explorer {

namespace detail {

namespace {

using L = Level;
using F = Form;
using A = Assoc;

// In the order of the enum, so that syntax(op) is an index (checked below).
constexpr std::array<OpSyntax, 25> kOps{{
    {Op::integer, "integer", F::leaf, L::atom, A::none, false, {}},
    {Op::truth, "truth", F::leaf, L::atom, A::none, false, {"false", "true"}},
    {Op::name, "name", F::leaf, L::atom, A::none, false, {}},
    {Op::count, "count", F::leaf, L::atom, A::none, false, {}},
    {Op::add, "add", F::binary, L::additive, A::left, false, {"+"}},
    {Op::sub, "sub", F::binary, L::additive, A::left, false, {"-"}},
    {Op::eq, "eq", F::binary, L::comparison, A::none, false, {"=="}},
    {Op::ne, "ne", F::binary, L::comparison, A::none, false, {"!="}},
    {Op::lt, "lt", F::binary, L::comparison, A::none, false, {"<"}},
    {Op::le, "le", F::binary, L::comparison, A::none, false, {"<="}},
    {Op::gt, "gt", F::binary, L::comparison, A::none, false, {">"}},
    {Op::ge, "ge", F::binary, L::comparison, A::none, false, {">="}},
    {Op::not_, "not", F::prefix, L::prefix, A::none, false, {"!", "not"}},
    {Op::and_, "and", F::binary, L::conjunction, A::left, false, {"&&", "&", "and"}},
    {Op::or_, "or", F::binary, L::disjunction, A::left, false, {"||", "|", "or"}},
    {Op::implies, "implies", F::binary, L::implication, A::right, false, {"->"}},
    {Op::iff, "iff", F::binary, L::equivalence, A::left, false, {"<->"}},
    {Op::EX, "EX", F::prefix, L::prefix, A::none, false, {"EX"}},
    {Op::AX, "AX", F::prefix, L::prefix, A::none, false, {"AX"}},
    {Op::EF, "EF", F::prefix, L::prefix, A::none, true, {"EF"}},
    {Op::AF, "AF", F::prefix, L::prefix, A::none, true, {"AF"}},
    {Op::EG, "EG", F::prefix, L::prefix, A::none, true, {"EG"}},
    {Op::AG, "AG", F::prefix, L::prefix, A::none, true, {"AG"}},
    {Op::EU, "EU", F::until, L::prefix, A::none, true, {"E"}},
    {Op::AU, "AU", F::until, L::prefix, A::none, true, {"A"}},
}};

constexpr bool ops_in_enum_order() {
  for (std::size_t i = 0; i < kOps.size(); ++i) {
    if (static_cast<std::size_t>(kOps[i].op) != i) return false;
  }
  return static_cast<std::size_t>(Op::AU) + 1 == kOps.size();
}
static_assert(ops_in_enum_order(), "kOps must list every Op in the order of the enum");

constexpr std::array<KindSyntax, 7> kKinds{{
    {PropertyKind::deadlock_free, "deadlock_free", Shape::plain},
    {PropertyKind::no_error, "no_error", Shape::plain},
    {PropertyKind::counts_fit, "counts_fit", Shape::limit},
    {PropertyKind::reachable, "reachable", Shape::formula},
    {PropertyKind::invariant, "invariant", Shape::formula},
    {PropertyKind::ctl, "ctl", Shape::formula},
    {PropertyKind::latency, "latency", Shape::latency},
}};

constexpr bool kinds_in_enum_order() {
  for (std::size_t i = 0; i < kKinds.size(); ++i) {
    if (static_cast<std::size_t>(kKinds[i].kind) != i) return false;
  }
  return static_cast<std::size_t>(PropertyKind::latency) + 1 == kKinds.size();
}
static_assert(kinds_in_enum_order(), "kKinds must list every PropertyKind in the order of the enum");

// Punctuation that is not an operator of kOps.
constexpr std::array<std::string_view, 8> kPunctuation{"(", ")", "[", "]", ".", ":", ";", kLatencyArrow};

bool is_word_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '*'; }

bool spelled(const OpSyntax& s, std::string_view text) {
  return !text.empty() && std::find(s.spellings.begin(), s.spellings.end(), text) != s.spellings.end();
}

// Length of the UTF-8 sequence starting at text[i] when it is valid, else 1,
// so that an invalid token shows a whole character.
std::uint32_t character_length(std::string_view text, std::size_t i) {
  const auto u = static_cast<unsigned char>(text[i]);
  const std::size_t n = (u >> 5) == 0x6 ? 2 : (u >> 4) == 0xe ? 3 : (u >> 3) == 0x1e ? 4 : 1;
  if (n == 1 || i + n > text.size()) return 1;
  for (std::size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) return 1;
  }
  return static_cast<std::uint32_t>(n);
}

}  // namespace

const OpSyntax& syntax(Op op) noexcept {
  const auto i = static_cast<std::size_t>(op);
  return kOps[i < kOps.size() ? i : 0];
}

std::span<const OpSyntax> op_table() noexcept { return kOps; }

const OpSyntax* find_binary(Level level, std::string_view text) noexcept {
  for (const auto& s : kOps) {
    if (s.form == Form::binary && s.level == level && spelled(s, text)) return &s;
  }
  return nullptr;
}

const OpSyntax* find_prefix(std::string_view text) noexcept {
  for (const auto& s : kOps) {
    if (s.form == Form::prefix && spelled(s, text)) return &s;
  }
  return nullptr;
}

const OpSyntax* find_until(std::string_view text) noexcept {
  for (const auto& s : kOps) {
    if (s.form == Form::until && spelled(s, text)) return &s;
  }
  return nullptr;
}

const KindSyntax& syntax(PropertyKind kind) noexcept {
  const auto i = static_cast<std::size_t>(kind);
  return kKinds[i < kKinds.size() ? i : 0];
}

std::span<const KindSyntax> kind_table() noexcept { return kKinds; }

const KindSyntax* find_statement(std::string_view word) noexcept {
  for (const auto& k : kKinds) {
    if (k.keyword == word) return &k;
  }
  return nullptr;
}

bool is_keyword(std::string_view word) noexcept {
  if (word.empty() || !is_word_start(word[0])) return false;
  if (word == kUntilWord || find_statement(word) != nullptr) return true;
  for (const auto& s : kOps) {
    if (spelled(s, word)) return true;
  }
  return false;
}

const std::vector<std::string_view>& symbols() {
  static const std::vector<std::string_view> all = [] {
    std::vector<std::string_view> list(kPunctuation.begin(), kPunctuation.end());
    for (const auto& s : kOps) {
      for (std::string_view spelling : s.spellings) {
        if (!spelling.empty() && !is_word_start(spelling[0])) list.push_back(spelling);
      }
    }
    // Longest first, so that `<->` wins over `<=`... and `<`, `!=` over `!`.
    std::stable_sort(list.begin(), list.end(), [](std::string_view a, std::string_view b) { return a.size() > b.size(); });
    return list;
  }();
  return all;
}

std::vector<Token> lex_properties(const model::SourceFile& file) {
  std::vector<Token> tokens;
  const std::string_view text(file.text());
  const auto size = static_cast<std::uint32_t>(text.size());
  const auto& known = symbols();
  // Tokens never span a line, so the location of each is counted on the
  // way, in one pass (file.location() would cost a search per token).
  std::uint32_t line = 1;
  std::uint32_t line_start = 0;
  auto add = [&](TokenKind kind, std::uint32_t begin, std::uint32_t length) {
    tokens.push_back(Token{kind, text.substr(begin, length),
                           model::SourceRange{model::SourceLocation{begin, line, begin - line_start + 1}, length}});
  };
  std::uint32_t i = 0;
  while (i < size) {
    const char c = text[i];
    if (c == '\n') {
      ++i;
      ++line;
      line_start = i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    if (c == '#') {
      while (i < size && text[i] != '\n') ++i;
      continue;
    }
    if (is_word_char(c)) {
      std::uint32_t end = i;
      bool digits_only = true;
      bool star = false;
      while (end < size && is_word_char(text[end])) {
        digits_only = digits_only && std::isdigit(static_cast<unsigned char>(text[end]));
        star = star || text[end] == '*';
        ++end;
      }
      const TokenKind kind = digits_only                  ? TokenKind::integer
                             : is_word_start(c) && !star ? TokenKind::identifier
                                                         : TokenKind::pattern;
      add(kind, i, end - i);
      i = end;
      continue;
    }
    const std::string_view rest = text.substr(i);
    auto match = std::find_if(known.begin(), known.end(), [&](std::string_view s) { return rest.starts_with(s); });
    if (match != known.end()) {
      const auto length = static_cast<std::uint32_t>(match->size());
      add(TokenKind::symbol, i, length);
      i += length;
      continue;
    }
    const std::uint32_t length = character_length(text, i);
    add(TokenKind::invalid, i, length);
    i += length;
  }
  add(TokenKind::end, size, 0);
  return tokens;
}

}  // namespace detail

std::string_view to_string(Op op) noexcept { return detail::syntax(op).name; }

std::string_view to_string(PropertyKind kind) noexcept { return detail::syntax(kind).keyword; }

}  // namespace xpmc::explorer
