#include "formula.hpp"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>


namespace xpmc::smt::detail {

using explorer::Expr;
using explorer::Op;

namespace {

class Translator {
 public:
  Translator(const Symbolic& sys, const Sym& s, model::Diagnostics* d) : sys_(sys), s_(s), d_(d) {}

  // A formula: an integer term means "> 0".
  std::optional<z3::expr> formula(const Expr& e) {
    auto t = bind(e);
    if (!t) return std::nullopt;
    if (t->is_bool()) return t;
    return sys_.counts().term_lt(sys_.counts().term_lit(0), *t);
  }

 private:
  void error(const char* code, const Expr& e, std::string message) {
    if (d_) d_->error(code, e.range, std::move(message));
  }

  std::optional<z3::expr> term(const Expr& e) {
    auto t = bind(e);
    if (!t) return std::nullopt;
    if (t->is_bool()) {
      error("property-type", e, fmt::format("'{}' is a formula where a number is expected", explorer::print(e)));
      return std::nullopt;
    }
    return t;
  }

  std::optional<z3::expr> builtin(const std::string& name) {
    if (name == "halted" || name == "deadlock") return sys_.halted(s_);
    if (name == "error") return sys_.error(s_);
    if (name == "terminal") return sys_.terminal(s_);
    if (name == "running") return !sys_.terminal(s_);
    if (name == "initial") return sys_.initial(s_);
    return std::nullopt;
  }

  std::optional<z3::expr> bind(const Expr& e) {
    const Counts& c = sys_.counts();
    z3::context& ctx = sys_.ctx();
    switch (e.op) {
      case Op::integer:
        if (c.bv() && (e.value > 0x7fffffffLL || e.value < -0x80000000LL)) {
          error("property-value", e,
                fmt::format("{} is out of the bit-vector engine's term range (32-bit signed)", e.value));
          return std::nullopt;
        }
        return c.term_lit(e.value);
      case Op::truth:
        return ctx.bool_val(e.value != 0);
      case Op::name:
        if (auto b = builtin(e.text)) return b;
        [[fallthrough]];
      case Op::count:
        return sys_.atom(e, s_, d_);
      case Op::add:
      case Op::sub: {
        auto a = term(e.args.at(0));
        auto b = term(e.args.at(1));
        if (!a || !b) return std::nullopt;
        return e.op == Op::add ? *a + *b : *a - *b;
      }
      case Op::eq:
      case Op::ne: {
        if (auto st = status_test(e)) return e.op == Op::eq ? *st : !*st;
        if (failed_) return std::nullopt;
        [[fallthrough]];
      }
      case Op::lt:
      case Op::le:
      case Op::gt:
      case Op::ge: {
        if (auto sides = symbol_sides(e)) return compare(e.op, sides->first, sides->second);
        auto a = term(e.args.at(0));
        auto b = term(e.args.at(1));
        if (!a || !b) return std::nullopt;
        return compare(e.op, *a, *b);
      }
      case Op::not_: {
        auto a = formula(e.args.at(0));
        if (!a) return std::nullopt;
        return !*a;
      }
      case Op::and_:
      case Op::or_:
      case Op::implies:
      case Op::iff: {
        auto a = formula(e.args.at(0));
        auto b = formula(e.args.at(1));
        if (!a || !b) return std::nullopt;
        switch (e.op) {
          case Op::and_: return *a && *b;
          case Op::or_: return *a || *b;
          case Op::implies: return z3::implies(*a, *b);
          default: return *a == *b;
        }
      }
      default:
        error("property-internal", e, "a temporal operator inside a state formula");
        return std::nullopt;
    }
  }

  z3::expr compare(Op op, const z3::expr& a, const z3::expr& b) const {
    const Counts& c = sys_.counts();
    switch (op) {
      case Op::eq: return a == b;
      case Op::ne: return a != b;
      case Op::lt: return c.term_lt(a, b);
      case Op::le: return c.term_le(a, b);
      case Op::gt: return c.term_lt(b, a);
      default: return c.term_le(b, a);
    }
  }

  bool is_builtin(const Expr& x) const {
    static const char* const names[] = {"halted", "deadlock", "error", "terminal", "running", "initial", "status"};
    return x.op == Op::name && std::find(std::begin(names), std::end(names), x.text) != std::end(names);
  }

  // `led == red`: a plain name beside an enumerated observable is one of its symbols.
  std::optional<std::pair<z3::expr, z3::expr>> symbol_sides(const Expr& e) {
    for (int side = 0; side < 2; ++side) {
      const Expr& t = e.args.at(static_cast<std::size_t>(side));
      const Expr& sym = e.args.at(static_cast<std::size_t>(1 - side));
      if (sym.op != Op::name || is_builtin(sym) || (t.op != Op::name && t.op != Op::count) || is_builtin(t)) continue;
      const auto value = sys_.symbol(t, sym.text);
      if (!value) continue;
      auto resolved = sys_.atom(t, s_, nullptr);
      if (!resolved) continue;
      const z3::expr v = sys_.counts().term_lit(*value);
      if (side == 0) return std::make_pair(*resolved, v);
      return std::make_pair(v, *resolved);
    }
    return std::nullopt;
  }

  // `status == halted` and friends; nothing when neither side is `status`.
  std::optional<z3::expr> status_test(const Expr& e) {
    const Expr& a = e.args.at(0);
    const Expr& b = e.args.at(1);
    const Expr* value = nullptr;
    if (a.op == Op::name && a.text == "status") value = &b;
    if (b.op == Op::name && b.text == "status") value = &a;
    if (!value) return std::nullopt;
    if (value->op == Op::name && (value->text == "running" || value->text == "halted" || value->text == "error")) {
      return builtin(value->text);
    }
    error("property-status", *value,
          fmt::format("the status is running, halted or error, not '{}'", explorer::print(*value)));
    failed_ = true;
    return std::nullopt;
  }

  const Symbolic& sys_;
  const Sym& s_;
  model::Diagnostics* d_;
  bool failed_ = false;
};

}  // namespace

bool is_state_formula(const Expr& e) {
  if (explorer::is_temporal(e.op)) return false;
  for (const auto& a : e.args) {
    if (!is_state_formula(a)) return false;
  }
  return true;
}

std::optional<z3::expr> state_formula(const Symbolic& sys, const Expr& e, const Sym& s,
                                      model::Diagnostics* diagnostics) {
  return Translator(sys, s, diagnostics).formula(e);
}


std::optional<Query> query_of(const explorer::Property& p, std::string* why) {
  using K = explorer::PropertyKind;
  Query q;
  const auto refuse = [&](std::string text) -> std::optional<Query> {
    if (why) *why = std::move(text);
    return std::nullopt;
  };
  switch (p.kind) {
    case K::deadlock_free: q.builtin = Query::Builtin::not_halted; return q;
    case K::no_error: q.builtin = Query::Builtin::not_error; return q;
    case K::counts_fit:
      q.builtin = Query::Builtin::counts_fit;
      q.limit = p.limit.value_or(255);
      return q;
    case K::invariant:
    case K::reachable:
      if (!is_state_formula(p.formula)) break;
      q.kind = p.kind == K::invariant ? Query::Kind::invariant : Query::Kind::reach;
      q.good = &p.formula;
      return q;
    case K::latency:
      if (!is_state_formula(p.formula) || !is_state_formula(p.target)) break;
      q.kind = Query::Kind::response;
      q.trigger = &p.formula;
      q.good = &p.target;
      q.bound = p.limit;
      return q;
    case K::ctl: {
      const Expr& f = p.formula;
      if (is_state_formula(f)) {
        q.kind = Query::Kind::initial;
        q.good = &f;
        return q;
      }
      const auto bounded_af = [](const Expr& x) { return x.op == Op::AF && is_state_formula(x.args.at(0)); };
      if ((f.op == Op::AG || f.op == Op::EF) && is_state_formula(f.args.at(0))) {
        q.kind = f.op == Op::AG ? Query::Kind::invariant : Query::Kind::reach;
        q.good = &f.args.at(0);
        q.bound = f.bound;
        return q;
      }
      if (bounded_af(f)) {
        q.kind = Query::Kind::response;
        q.good = &f.args.at(0);
        q.bound = f.bound;
        q.from_initial = true;
        return q;
      }
      if (f.op == Op::AG && !f.bound) {
        const Expr& g = f.args.at(0);
        if (bounded_af(g)) {
          q.kind = Query::Kind::response;
          q.good = &g.args.at(0);
          q.bound = g.bound;
          return q;
        }
        if (g.op == Op::implies && is_state_formula(g.args.at(0)) && bounded_af(g.args.at(1))) {
          q.kind = Query::Kind::response;
          q.trigger = &g.args.at(0);
          q.good = &g.args.at(1).args.at(0);
          q.bound = g.args.at(1).bound;
          return q;
        }
      }
      break;
    }
  }
  return refuse("the SMT engine checks state formulas, AG and EF of them, AF, AG AF and AG(p -> AF q) (each "
                "bounded or not) and latencies; this formula needs --engine explicit");
}

}  // namespace xpmc::smt::detail
