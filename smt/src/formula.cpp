#include "formula.hpp"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>


namespace xpmc::smt::detail {

using explorer::Expr;
using explorer::Op;

namespace {

// Property arithmetic is exact (docs/properties.md, "Atoms and terms"), in
// both theories. Every bound on a term's value below is far inside 128 bits:
// a literal is below 2^63, an atom (a count or an observable, at most 32 bits
// wide) below 2^32, and a term has fewer than 2^32 leaves (the lexer reads
// 32-bit offsets), so no term passes 2^95 in magnitude.
__extension__ typedef __int128 Int128;

// The fewest bits of a two's complement vector that holds every value of lo..hi.
unsigned signed_bits(Int128 lo, Int128 hi) {
  unsigned w = 1;
  while (w < 127) {
    const Int128 top = (static_cast<Int128>(1) << (w - 1)) - 1;
    if (lo >= -top - 1 && hi <= top) break;
    ++w;
  }
  return w;
}

class Translator {
 public:
  Translator(const Symbolic& sys, const Sym& s, model::Diagnostics* d) : sys_(sys), s_(s), d_(d) {}

  // A formula: an integer term means "> 0".
  std::optional<z3::expr> formula(const Expr& e) {
    if (e.op == Op::integer || e.op == Op::add || e.op == Op::sub) {
      auto n = num(e);
      if (!n) return std::nullopt;
      return compare(Op::gt, *n, literal(0));
    }
    auto t = bind(e);
    if (!t) return std::nullopt;
    if (t->is_bool()) return t;
    return compare(Op::gt, atom_num(*t), literal(0));
  }

 private:
  void error(const char* code, const Expr& e, std::string message) {
    if (d_) d_->error(code, e.range, std::move(message));
  }

  // An integer term. With integers its value is the Int expression; with
  // bit-vectors a signed vector wide enough for every value in lo..hi, so
  // that no sum or difference wraps.
  struct Num {
    z3::expr e;
    Int128 lo = 0, hi = 0;
  };

  unsigned width(const Num& n) const { return n.e.get_sort().bv_size(); }
  z3::expr widen(const Num& n, unsigned w) const { return w > width(n) ? z3::sext(n.e, w - width(n)) : n.e; }

  Num literal(std::int64_t v) const {
    if (!sys_.counts().bv()) return Num{sys_.ctx().int_val(v), v, v};
    return Num{sys_.ctx().bv_val(v, signed_bits(v, v)), v, v};
  }
  // An atom's value: an Int, or a bit-vector read unsigned (counts and
  // observables are never negative).
  Num atom_num(const z3::expr& t) const {
    if (!sys_.counts().bv()) return Num{t, 0, 0};
    const unsigned w = t.get_sort().bv_size();
    return Num{z3::zext(t, 1), 0, (static_cast<Int128>(1) << w) - 1};
  }
  Num arith(Op op, const Num& a, const Num& b) const {
    if (!sys_.counts().bv()) return Num{op == Op::add ? a.e + b.e : a.e - b.e, 0, 0};
    const Int128 lo = op == Op::add ? a.lo + b.lo : a.lo - b.hi;
    const Int128 hi = op == Op::add ? a.hi + b.hi : a.hi - b.lo;
    const unsigned w = std::max({width(a), width(b), signed_bits(lo, hi)});
    const z3::expr x = widen(a, w), y = widen(b, w);
    return Num{op == Op::add ? x + y : x - y, lo, hi};
  }

  std::optional<Num> num(const Expr& e) {
    switch (e.op) {
      case Op::integer: return literal(e.value);
      case Op::add:
      case Op::sub: {
        auto a = num(e.args.at(0));
        auto b = num(e.args.at(1));
        if (!a || !b) return std::nullopt;
        return arith(e.op, *a, *b);
      }
      default: {
        auto t = bind(e);
        if (!t) return std::nullopt;
        if (t->is_bool()) {
          error("property-type", e, fmt::format("'{}' is a formula where a number is expected", explorer::print(e)));
          return std::nullopt;
        }
        return atom_num(*t);
      }
    }
  }

  std::optional<z3::expr> builtin(const std::string& name) {
    if (name == "halted" || name == "deadlock") return sys_.halted(s_);
    if (name == "error") return sys_.error(s_);
    if (name == "terminal") return sys_.terminal(s_);
    if (name == "running") return !sys_.terminal(s_);
    if (name == "initial") return sys_.initial(s_);
    return std::nullopt;
  }

  // A formula, or an atom's value (an integer term, which num() reads).
  std::optional<z3::expr> bind(const Expr& e) {
    z3::context& ctx = sys_.ctx();
    switch (e.op) {
      case Op::integer:
      case Op::add:
      case Op::sub:
        return formula(e);
      case Op::truth:
        return ctx.bool_val(e.value != 0);
      case Op::name:
        if (auto b = builtin(e.text)) return b;
        [[fallthrough]];
      case Op::count:
        return sys_.atom(e, s_, d_);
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
        auto a = num(e.args.at(0));
        auto b = num(e.args.at(1));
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

  // Exact comparisons: with bit-vectors both sides sign-extended to a width
  // that holds each.
  z3::expr compare(Op op, const Num& a, const Num& b) const {
    z3::expr x = a.e, y = b.e;
    const bool bv = sys_.counts().bv();
    if (bv) {
      const unsigned w = std::max(width(a), width(b));
      x = widen(a, w);
      y = widen(b, w);
    }
    switch (op) {
      case Op::eq: return x == y;
      case Op::ne: return x != y;
      case Op::lt: return bv ? z3::slt(x, y) : x < y;
      case Op::le: return bv ? z3::sle(x, y) : x <= y;
      case Op::gt: return bv ? z3::slt(y, x) : x > y;
      default: return bv ? z3::sle(y, x) : x >= y;
    }
  }

  bool is_builtin(const Expr& x) const {
    static const char* const names[] = {"halted", "deadlock", "error", "terminal", "running", "initial", "status"};
    return x.op == Op::name && std::find(std::begin(names), std::end(names), x.text) != std::end(names);
  }

  // `led == red`: a plain name beside an enumerated observable is one of its symbols.
  std::optional<std::pair<Num, Num>> symbol_sides(const Expr& e) {
    for (int side = 0; side < 2; ++side) {
      const Expr& t = e.args.at(static_cast<std::size_t>(side));
      const Expr& sym = e.args.at(static_cast<std::size_t>(1 - side));
      if (sym.op != Op::name || is_builtin(sym) || (t.op != Op::name && t.op != Op::count) || is_builtin(t)) continue;
      const auto value = sys_.symbol(t, sym.text);
      if (!value) continue;
      auto resolved = sys_.atom(t, s_, nullptr);
      if (!resolved) continue;
      const Num v = literal(*value);
      if (side == 0) return std::make_pair(atom_num(*resolved), v);
      return std::make_pair(v, atom_num(*resolved));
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
