// Canonical text of formulas and properties: the parser's grammar read
// backwards, with parentheses exactly where precedence needs them (and
// around the operand of a prefix operator unless it is an atom or another
// prefix operator, which reads better: `AG (a -> b)`, `AF[<=5] (x >= 2)`).
#include <cctype>
#include <string>

#include <fmt/format.h>

#include "property_syntax.hpp"
#include "xpmc/explorer/property.hpp"

namespace xpmc::explorer {

namespace {

using detail::Assoc;
using detail::Form;
using detail::Level;

class Printer {
 public:
  std::string take() { return std::move(out_); }

  // Prints `e` where the grammar expects level `min` or tighter.
  // `le_ends_formula`: the target of a latency, where a `<=` outside
  // brackets would be read as the limit.
  void expr(const Expr& e, Level min, bool le_ends_formula) {
    const detail::OpSyntax& s = detail::syntax(e.op);
    const bool paren = s.level < min || (le_ends_formula && e.op == Op::le);
    if (paren) {
      out_ += '(';
      min = Level::implication;
      le_ends_formula = false;
    }
    switch (s.form) {
      case Form::leaf: leaf(e); break;
      case Form::binary: binary(e, s, le_ends_formula); break;
      case Form::prefix: prefix(e, s, le_ends_formula); break;
      case Form::until: until(e, s); break;
    }
    if (paren) out_ += ')';
  }

 private:
  // An Expr built by hand may lack arguments; print a marker rather than
  // read past the vector.
  void arg(const Expr& e, std::size_t i, Level min, bool le_ends_formula) {
    if (i < e.args.size()) {
      expr(e.args[i], min, le_ends_formula);
    } else {
      out_ += "<missing>";
    }
  }

  void leaf(const Expr& e) {
    switch (e.op) {
      case Op::integer: out_ += fmt::format("{}", e.value); break;
      case Op::truth: out_ += detail::syntax(Op::truth).spellings[e.value != 0 ? 1 : 0]; break;
      case Op::name: out_ += e.text; break;
      default:  // count
        out_ += e.text;
        out_ += '[';
        out_ += e.pattern;
        out_ += ']';
        break;
    }
  }

  void binary(const Expr& e, const detail::OpSyntax& s, bool le_ends_formula) {
    const auto tighter = static_cast<Level>(static_cast<int>(s.level) + 1);
    const Level left = s.assoc == Assoc::left ? s.level : tighter;
    const Level right = s.assoc == Assoc::right ? s.level : tighter;
    arg(e, 0, left, le_ends_formula);
    out_ += ' ';
    out_ += s.spellings[0];
    out_ += ' ';
    arg(e, 1, right, le_ends_formula);
  }

  void bound(const Expr& e) {
    if (e.bound) out_ += fmt::format("[<={}]", *e.bound);
  }

  void prefix(const Expr& e, const detail::OpSyntax& s, bool le_ends_formula) {
    const std::string_view spelling = s.spellings[0];
    out_ += spelling;
    bound(e);
    const bool word = spelling.front() != '!';
    if (word) out_ += ' ';
    if (e.args.empty()) {
      out_ += "<missing>";
      return;
    }
    const Level operand = detail::syntax(e.args[0].op).level;
    arg(e, 0, operand == Level::prefix ? Level::prefix : Level::atom, le_ends_formula);
  }

  void until(const Expr& e, const detail::OpSyntax& s) {
    out_ += s.spellings[0];
    out_ += " [ ";
    arg(e, 0, Level::implication, false);
    out_ += ' ';
    out_ += detail::kUntilWord;
    bound(e);
    out_ += ' ';
    arg(e, 1, Level::implication, false);
    out_ += " ]";
  }

  std::string out_;
};

// The first word of `text`, if it starts with one.
std::string_view leading_word(std::string_view text) {
  std::size_t n = 0;
  while (n < text.size() && (std::isalnum(static_cast<unsigned char>(text[n])) || text[n] == '_')) ++n;
  return text.substr(0, n);
}

}  // namespace

std::string print(const Expr& expr) {
  Printer printer;
  printer.expr(expr, Level::implication, false);
  return printer.take();
}

std::string print(const Property& property) {
  std::string out;
  if (!property.name.empty()) out += property.name + ": ";
  const detail::KindSyntax& k = detail::syntax(property.kind);
  switch (k.shape) {
    case detail::Shape::plain: out += k.keyword; break;
    case detail::Shape::limit:
      out += k.keyword;
      if (property.limit) out += fmt::format("({})", *property.limit);
      break;
    case detail::Shape::formula: {
      const std::string formula = print(property.formula);
      // A bare formula is a ctl property; it needs the keyword only when it
      // starts with a word the parser would take for a statement.
      if (property.kind != PropertyKind::ctl || detail::find_statement(leading_word(formula)) != nullptr) {
        out += k.keyword;
        out += ' ';
      }
      out += formula;
      break;
    }
    case detail::Shape::latency: {
      Printer target;
      target.expr(property.target, Level::implication, true);
      out += fmt::format("{} {} {} {}", k.keyword, print(property.formula), detail::kLatencyArrow, target.take());
      if (property.limit) out += fmt::format(" <= {}", *property.limit);
      break;
    }
  }
  return out;
}

}  // namespace xpmc::explorer
