#include "xpmc/explorer/check.hpp"

#include <algorithm>
#include <deque>
#include <limits>
#include <unordered_map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "xpmc/model/heap.hpp"
#include "xpmc/model/suggest.hpp"

namespace xpmc::explorer {

std::string_view to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::holds: return "holds";
    case Verdict::violated: return "violated";
    case Verdict::inconclusive: return "inconclusive";
  }
  return "?";
}

namespace {

using Bits = std::vector<bool>;
__extension__ typedef __int128 Int128;
constexpr std::uint64_t kInfinite = std::numeric_limits<std::uint64_t>::max();

// Atoms the checker answers from the graph itself rather than the system.
enum class Builtin : std::uint8_t { none, halted, error, terminal, running, initial };

struct BuiltinName {
  std::string_view name;
  Builtin builtin;
};
constexpr BuiltinName kBuiltins[] = {
    {"halted", Builtin::halted},     {"deadlock", Builtin::halted}, {"error", Builtin::error},
    {"terminal", Builtin::terminal}, {"running", Builtin::running}, {"initial", Builtin::initial},
};
std::optional<Builtin> builtin_named(std::string_view name) {
  for (const auto& b : kBuiltins) {
    if (b.name == name) return b.builtin;
  }
  return std::nullopt;
}

// A bound formula: a typed tree over the parsed one.
struct Node {
  Op op = Op::truth;
  const Expr* expr = nullptr;
  bool integer = false;   // an integer term (else a formula)
  bool temporal = false;  // has a CTL operator inside
  Builtin builtin = Builtin::none;
  std::int64_t value = 0;
  std::optional<std::uint64_t> bound;  // CTL operators: the k of [<=k]
  std::unique_ptr<Term> term;
  std::vector<Node> args;
};

struct Sets {
  Bits lo, hi;  // surely holds / may hold
};

class Binder {
 public:
  Binder(const TransitionSystem& system, model::Diagnostics& diagnostics) : system_(system), d_(diagnostics) {}

  // A node as a formula: an integer term means "> 0".
  std::optional<Node> formula(const Expr& e) {
    auto n = bind(e);
    if (!n) return std::nullopt;
    if (!n->integer) return n;
    Node cmp;
    cmp.op = Op::gt;
    cmp.expr = &e;
    Node zero;
    zero.op = Op::integer;
    zero.integer = true;
    zero.expr = &e;
    cmp.args.push_back(std::move(*n));
    cmp.args.push_back(std::move(zero));
    return cmp;
  }

 private:
  std::optional<Node> integer(const Expr& e) {
    auto n = bind(e);
    if (!n) return std::nullopt;
    if (!n->integer) {
      d_.error("property-type", e.range, fmt::format("'{}' is a formula where a number is expected", print(e)));
      return std::nullopt;
    }
    return n;
  }

  std::optional<Node> bind(const Expr& e) {
    Node n;
    n.op = e.op;
    n.expr = &e;
    n.bound = e.bound;
    switch (e.op) {
      case Op::integer:
        n.integer = true;
        n.value = e.value;
        return n;
      case Op::truth:
        n.value = e.value;
        return n;
      case Op::name:
        if (auto b = builtin_named(e.text)) {
          n.builtin = *b;
          return n;
        }
        [[fallthrough]];
      case Op::count: {
        n.term = system_.resolve(e, d_);
        if (!n.term) return std::nullopt;
        n.integer = true;
        return n;
      }
      case Op::add:
      case Op::sub: {
        auto a = integer(e.args.at(0));
        auto b = integer(e.args.at(1));
        if (!a || !b) return std::nullopt;
        n.integer = true;
        n.args.push_back(std::move(*a));
        n.args.push_back(std::move(*b));
        return n;
      }
      case Op::eq:
      case Op::ne:
        if (is_status_test(e)) return status_test(e);
        [[fallthrough]];
      case Op::lt:
      case Op::le:
      case Op::gt:
      case Op::ge: {
        // `led == red`: a name beside an enumerated observable is one of
        // its symbols
        bool unknown_symbol = false;
        if (auto sides = symbol_sides(e, unknown_symbol)) {
          n.args.push_back(std::move(sides->first));
          n.args.push_back(std::move(sides->second));
          return n;
        }
        if (unknown_symbol) return std::nullopt;
        auto a = integer(e.args.at(0));
        auto b = integer(e.args.at(1));
        if (!a || !b) return std::nullopt;
        n.args.push_back(std::move(*a));
        n.args.push_back(std::move(*b));
        return n;
      }
      default:
        break;
    }
    // connectives and CTL operators
    n.temporal = is_temporal(e.op);
    for (const Expr& arg : e.args) {
      auto a = formula(arg);
      if (!a) return std::nullopt;
      n.temporal |= a->temporal;
      n.args.push_back(std::move(*a));
    }
    return n;
  }

  // When one side of a comparison resolves to an observable that knows the
  // other side, a plain name, as one of its symbols: both sides bound. A
  // name that is none of its symbols nor an atom of the system is an error
  // with the nearest symbol (`unknown` set).
  std::optional<std::pair<Node, Node>> symbol_sides(const Expr& e, bool& unknown) {
    for (int side = 0; side < 2; ++side) {
      const Expr& term = e.args.at(static_cast<std::size_t>(side));
      const Expr& sym = e.args.at(static_cast<std::size_t>(1 - side));
      if (sym.op != Op::name || builtin_named(sym.text) || (term.op != Op::name && term.op != Op::count)) continue;
      if (term.op == Op::name && builtin_named(term.text)) continue;
      model::Diagnostics quiet;
      auto resolved = system_.resolve(term, quiet);
      if (!resolved) continue;
      const auto value = resolved->symbol(sym.text);
      if (!value) {
        const std::vector<std::string> known = resolved->symbols();
        model::Diagnostics as_atom;
        if (!known.empty() && !system_.resolve(sym, as_atom)) {
          d_.error("property-unknown-value", sym.range,
                   fmt::format("'{}' is not a value of {}{} (its values: {})", sym.text, print(term),
                               model::did_you_mean(sym.text, known), fmt::join(known, ", ")));
          unknown = true;
          return std::nullopt;
        }
        continue;
      }
      for (const auto& x : quiet.all()) {  // what resolving the observable warns about (a missing agent)
        if (x.severity == model::Severity::warning) d_.warning(x.code, x.range, x.message);
      }
      Node t;
      t.op = term.op;
      t.expr = &term;
      t.integer = true;
      t.term = std::move(resolved);
      Node c;
      c.op = Op::integer;
      c.expr = &sym;
      c.integer = true;
      c.value = *value;
      if (side == 0) return std::make_pair(std::move(t), std::move(c));
      return std::make_pair(std::move(c), std::move(t));
    }
    return std::nullopt;
  }

  // `status == halted` and friends: the status of a state is running,
  // halted or error.
  static bool is_status_test(const Expr& e) {
    auto is_status = [](const Expr& x) { return x.op == Op::name && x.text == "status"; };
    return is_status(e.args.at(0)) || is_status(e.args.at(1));
  }
  std::optional<Node> status_test(const Expr& e) {
    const Expr& a = e.args.at(0);
    const Expr& b = e.args.at(1);
    const Expr* value = nullptr;
    if (a.op == Op::name && a.text == "status") value = &b;
    if (b.op == Op::name && b.text == "status") value = &a;
    if (!value) return std::nullopt;
    Node n;
    n.expr = &e;
    n.op = Op::name;
    if (value->op == Op::name && (value->text == "running" || value->text == "halted" || value->text == "error")) {
      n.builtin = *builtin_named(value->text);
    } else {
      d_.error("property-status", value->range,
               fmt::format("the status is running, halted or error, not '{}'", print(*value)));
      return std::nullopt;
    }
    if (e.op == Op::eq) return n;
    Node negation;
    negation.op = Op::not_;
    negation.expr = &e;
    negation.args.push_back(std::move(n));
    return negation;
  }

  const TransitionSystem& system_;
  model::Diagnostics& d_;
};

struct BoundProperty {
  const Property* property;
  std::optional<Node> formula;  // reachable, invariant, ctl, latency P
  std::optional<Node> target;   // latency Q
  bool wrapped = false;         // reachable/invariant of a CTL formula, bound as EF/AG of it
};

bool needs_graph(const BoundProperty& p) {
  switch (p.property->kind) {
    case PropertyKind::latency:
    case PropertyKind::ctl: return true;
    case PropertyKind::reachable:
    case PropertyKind::invariant: return p.formula->temporal;
    default: return false;
  }
}

// The state formula "not b": the named checks are invariants of it.
Node never(Builtin b) {
  Node atom;
  atom.op = Op::name;
  atom.builtin = b;
  Node n;
  n.op = Op::not_;
  n.args.push_back(std::move(atom));
  return n;
}

std::string plural(std::uint64_t n, std::string_view word) {
  return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s");
}

}  // namespace

struct PropertyChecker::Impl {
  const TransitionSystem* system = nullptr;
  std::vector<BoundProperty> properties;
};

PropertyChecker::PropertyChecker() : impl_(std::make_unique<Impl>()) {}
PropertyChecker::~PropertyChecker() = default;

std::unique_ptr<PropertyChecker> PropertyChecker::bind(const std::vector<Property>& properties,
                                                       const TransitionSystem& system,
                                                       model::Diagnostics& diagnostics) {
  std::unique_ptr<PropertyChecker> checker(new PropertyChecker());
  checker->impl_->system = &system;
  Binder binder(system, diagnostics);
  const auto errors = diagnostics.error_count();
  for (const Property& p : properties) {
    BoundProperty b{&p, std::nullopt, std::nullopt};
    switch (p.kind) {
      case PropertyKind::reachable:
      case PropertyKind::invariant:
      case PropertyKind::ctl:
        b.formula = binder.formula(p.formula);
        if (b.formula && b.formula->temporal && p.kind != PropertyKind::ctl) {
          Node wrap;
          wrap.op = p.kind == PropertyKind::invariant ? Op::AG : Op::EF;
          wrap.expr = &p.formula;
          wrap.temporal = true;
          wrap.args.push_back(std::move(*b.formula));
          b.formula = std::move(wrap);
          b.wrapped = true;
        }
        break;
      case PropertyKind::latency:
        b.formula = binder.formula(p.formula);
        b.target = binder.formula(p.target);
        break;
      default:
        break;
    }
    checker->impl_->properties.push_back(std::move(b));
  }
  if (diagnostics.error_count() != errors) return nullptr;
  return checker;
}

bool PropertyChecker::needs_edges() const noexcept {
  return std::any_of(impl_->properties.begin(), impl_->properties.end(), needs_graph);
}

namespace {
std::size_t node_count(const Node& n) {
  std::size_t c = 1;
  for (const Node& a : n.args) c += node_count(a);
  return c;
}
}  // namespace

std::size_t PropertyChecker::working_set(std::uint64_t states, std::uint64_t transitions) const noexcept {
  // What check() allocates besides the graph, from its structures: two
  // bit sets per formula node (the evaluator keeps every one for the whole
  // check), the predecessor relation (a CSR of the edges), and the largest
  // of the per-state arrays one property needs at a time (a fixpoint's
  // successor counts and queue: 12 bytes a state; a latency's runs,
  // distances, counts and queues: 40).
  std::size_t nodes = 2;  // the named checks' formulas
  bool graph = false, latency = false;
  for (const BoundProperty& bp : impl_->properties) {
    if (bp.formula) nodes += node_count(*bp.formula);
    if (bp.target) nodes += node_count(*bp.target);
    graph = graph || needs_graph(bp);
    latency = latency || bp.property->kind == PropertyKind::latency;
  }
  const double n = static_cast<double>(states), e = static_cast<double>(transitions);
  double bytes = static_cast<double>(nodes) * n / 4;
  if (graph) bytes += 4 * e + 8 * n + (latency ? 40 : 12) * n;
  bytes *= 1.125;  // the containers' slack
  return bytes >= static_cast<double>(std::numeric_limits<std::size_t>::max())
             ? std::numeric_limits<std::size_t>::max()
             : static_cast<std::size_t>(bytes);
}

namespace {

// Evaluation of bound formulas over one explored graph.
class Evaluator {
 public:
  Evaluator(const ExploreResult& result, const TransitionSystem& system)
      : result_(result), g_(*result.graph), system_(system), n_(g_.size()) {}

  const Sets& sets(const Node& node) {
    auto it = cache_.find(&node);
    if (it != cache_.end()) return it->second;
    Sets s = compute(node);
    return cache_.emplace(&node, std::move(s)).first->second;
  }

  // Evidence ------------------------------------------------------------

  // A path from `s` showing that `node` surely holds there (positive) or
  // surely fails (negative); {s} alone when no single path can show it.
  Evidence witness(const Node& node, bool positive, std::uint32_t s) {
    Evidence e;
    e.states = {s};
    switch (node.op) {
      case Op::not_:
        return witness(node.args[0], !positive, s);
      case Op::or_:
      case Op::and_: {
        // A disjunct that surely holds (or, negated, a conjunct that surely fails).
        if ((node.op == Op::or_) == positive) {
          for (const Node& a : node.args) {
            if (surely(a, positive, s)) return witness(a, positive, s);
          }
        }
        e.what = "the formula's value in this state";
        return e;
      }
      case Op::implies:
        if (!positive) {  // a holds, b fails
          if (surely(node.args[1], false, s)) {
            Evidence w = witness(node.args[1], false, s);
            if (w.states.size() > 1) return w;
          }
        }
        e.what = "the formula's value in this state";
        return e;
      default:
        break;
    }
    const bool existential = node.op == Op::EX || node.op == Op::EF || node.op == Op::EG || node.op == Op::EU;
    const bool universal = node.op == Op::AX || node.op == Op::AF || node.op == Op::AG || node.op == Op::AU;
    if (!(existential && positive) && !(universal && !positive)) {
      e.what = positive && universal ? "it holds on every path from this state" : "the formula's value in this state";
      return e;
    }
    // Surely holding: `node` (existential) or the dual of `node` (universal, failing).
    switch (node.op) {
      case Op::EX:
      case Op::AX: {
        const Sets& c = sets(node.args[0]);
        auto good = [&](std::uint32_t t) { return positive ? bool(c.lo[t]) : !c.hi[t]; };
        if (g_.terminal(s) && good(s)) {
          e.what = "a terminal state, which repeats";
          e.loop_start = 0;
          return e;
        }
        for (std::uint32_t t : g_.successors(s)) {
          if (good(t)) {
            e.states.push_back(t);
            e.what = positive ? "a successor where the operand holds" : "a successor where the operand fails";
            return e;
          }
        }
        return e;
      }
      case Op::EF:
      case Op::AG:
      case Op::EU: {
        const Sets& target = sets(node.op == Op::EU ? node.args[1] : node.args[0]);
        const Sets* through = node.op == Op::EU ? &sets(node.args[0]) : nullptr;
        auto is_target = [&](std::uint32_t t) { return positive ? bool(target.lo[t]) : !target.hi[t]; };
        auto may_pass = [&](std::uint32_t t) { return !through || through->lo[t]; };
        e = shortest_path(s, is_target, may_pass, node.bound);
        e.what = node.op == Op::AG ? "a shortest path to a state where the operand fails"
                                   : "a shortest path to a state where the operand holds";
        return e;
      }
      case Op::AU: {
        // Fails as E[!q U (!p && !q)] or as EG !q.
        const Sets& p = sets(node.args[0]);
        const Sets& q = sets(node.args[1]);
        e = shortest_path(
            s, [&](std::uint32_t t) { return !p.hi[t] && !q.hi[t]; }, [&](std::uint32_t t) { return !q.hi[t]; },
            node.bound);
        if (e.states.size() > 1 || (!p.hi[s] && !q.hi[s])) {
          e.what = "a shortest path on which the left operand fails before the right one holds";
          return e;
        }
        Bits avoid(n_);
        for (std::uint32_t t = 0; t < n_; ++t) avoid[t] = !q.hi[t];
        return avoiding_path(s, avoid, node.bound, "a path on which the right operand never holds");
      }
      case Op::EG:
      case Op::AF: {
        const Sets& c = sets(node.args[0]);
        Bits keep(n_);
        for (std::uint32_t t = 0; t < n_; ++t) keep[t] = positive ? bool(c.lo[t]) : !c.hi[t];
        return avoiding_path(s, keep, node.bound,
                             positive ? "a path on which the operand always holds"
                                      : "a path on which the operand never holds");
      }
      default:
        return e;
    }
  }

  // A path from `s` inside `keep`: of k+1 states for a bound k, else a
  // lasso (a cycle of `keep` states, or a terminal `keep` state).
  Evidence avoiding_path(std::uint32_t s, const Bits& keep, std::optional<std::uint64_t> bound, std::string what) {
    Evidence e;
    e.what = std::move(what);
    if (bound) {
      const auto len = longest_runs(keep, *bound + 1, false);
      e.states = {s};
      std::uint32_t at = s;
      for (std::uint64_t i = 0; i < *bound; ++i) {
        if (g_.terminal(at)) {
          e.loop_start = e.states.size() - 1;
          return e;
        }
        std::uint32_t best = StateStore::kNone;
        for (std::uint32_t t : g_.successors(at)) {
          if (keep[t] && (best == StateStore::kNone || len[t] > len[best])) best = t;
        }
        if (best == StateStore::kNone) return e;
        e.states.push_back(best);
        at = best;
      }
      return e;
    }
    const Bits stay = greatest(keep, false);
    std::unordered_map<std::uint32_t, std::size_t> seen;
    std::uint32_t at = s;
    for (;;) {
      seen.emplace(at, e.states.size());
      e.states.push_back(at);
      if (g_.terminal(at)) {
        e.loop_start = e.states.size() - 1;
        return e;
      }
      std::uint32_t next = StateStore::kNone;
      for (std::uint32_t t : g_.successors(at)) {
        if (stay[t]) {
          next = t;
          if (seen.count(t)) break;
        }
      }
      if (next == StateStore::kNone) return e;
      if (auto it = seen.find(next); it != seen.end()) {
        e.loop_start = it->second;
        return e;
      }
      at = next;
    }
  }

  template <typename Target, typename Pass>
  Evidence shortest_path(std::uint32_t s, Target is_target, Pass may_pass, std::optional<std::uint64_t> bound) {
    Evidence e;
    std::unordered_map<std::uint32_t, std::uint32_t> parent;
    std::deque<std::pair<std::uint32_t, std::uint64_t>> queue{{s, 0}};
    parent.emplace(s, StateStore::kNone);
    while (!queue.empty()) {
      auto [at, d] = queue.front();
      queue.pop_front();
      if (is_target(at)) {
        for (std::uint32_t x = at; x != StateStore::kNone; x = parent.at(x)) e.states.push_back(x);
        std::reverse(e.states.begin(), e.states.end());
        return e;
      }
      if (!may_pass(at) || (bound && d >= *bound)) continue;
      for (std::uint32_t t : g_.successors(at)) {
        if (parent.emplace(t, at).second) queue.emplace_back(t, d + 1);
      }
    }
    e.states = {s};
    return e;
  }

  bool surely(const Node& node, bool positive, std::uint32_t s) {
    const Sets& v = sets(node);
    return positive ? bool(v.lo[s]) : !v.hi[s];
  }

  // Fixpoints ------------------------------------------------------------

  // EX: some successor in `phi` (a terminal state is its own successor); an
  // open state may have one when `open_may`.
  Bits next(const Bits& phi, bool open_may) const {
    Bits out(n_);
    for (std::uint32_t s = 0; s < n_; ++s) {
      bool v = (g_.terminal(s) && phi[s]) || (open_may && g_.open(s));
      for (std::uint32_t t : g_.successors(s)) {
        if (v) break;
        v = phi[t];
      }
      out[s] = v;
    }
    return out;
  }

  // E[phi U psi] within `bound` steps: a backward breadth-first search from
  // psi through phi; an open phi-state may reach psi in one step when
  // `open_may`.
  Bits until(const Bits& phi, const Bits& psi, std::optional<std::uint64_t> bound, bool open_may) const {
    Bits in = psi;
    std::vector<std::uint32_t> level;
    for (std::uint32_t s = 0; s < n_; ++s) {
      if (psi[s]) level.push_back(s);
    }
    std::vector<std::uint32_t> next_level;
    for (std::uint64_t d = 1; !bound || d <= *bound; ++d) {
      next_level.clear();
      if (d == 1 && open_may) {
        for (std::uint32_t s = 0; s < n_; ++s) {
          if (!in[s] && phi[s] && g_.open(s)) {
            in[s] = true;
            next_level.push_back(s);
          }
        }
      }
      for (std::uint32_t t : level) {
        for (std::uint32_t s : g_.predecessors(t)) {
          if (!in[s] && phi[s]) {
            in[s] = true;
            next_level.push_back(s);
          }
        }
      }
      if (next_level.empty()) break;
      level.swap(next_level);
    }
    return in;
  }

  // EG phi: the greatest set of phi-states each with a successor in it (a
  // terminal state is its own; an open state may have one when `open_may`).
  Bits greatest(const Bits& phi, bool open_may) const {
    Bits in = phi;
    std::vector<std::uint32_t> count(n_, 0), dead;
    for (std::uint32_t s = 0; s < n_; ++s) {
      if (!phi[s]) continue;
      std::uint32_t c = (g_.terminal(s) ? 1 : 0) + (open_may && g_.open(s) ? 1 : 0);
      for (std::uint32_t t : g_.successors(s)) c += phi[t] ? 1 : 0;
      count[s] = c;
      if (c == 0) dead.push_back(s);
    }
    for (std::uint32_t s : dead) in[s] = false;
    while (!dead.empty()) {
      const std::uint32_t t = dead.back();
      dead.pop_back();
      for (std::uint32_t s : g_.predecessors(t)) {
        if (in[s] && --count[s] == 0) {
          in[s] = false;
          dead.push_back(s);
        }
      }
    }
    return in;
  }

  // The longest run of phi-states starting in each state, capped at `cap`:
  // kInfinite-capped on EG phi, otherwise a longest path in what is left,
  // which has no cycle.
  std::vector<std::uint64_t> longest_runs(const Bits& phi, std::uint64_t cap, bool open_may) const {
    const Bits forever = greatest(phi, open_may);
    std::vector<std::uint64_t> len(n_, 0);
    std::vector<std::uint32_t> count(n_, 0), ready;
    for (std::uint32_t s = 0; s < n_; ++s) {
      if (forever[s]) {
        len[s] = cap;
      } else if (phi[s]) {
        len[s] = 1;
        std::uint32_t c = 0;
        for (std::uint32_t t : g_.successors(s)) c += (phi[t] && !forever[t]) ? 1 : 0;
        count[s] = c;
        if (c == 0) ready.push_back(s);
      }
    }
    while (!ready.empty()) {
      const std::uint32_t t = ready.back();
      ready.pop_back();
      for (std::uint32_t s : g_.predecessors(t)) {
        if (!phi[s] || forever[s]) continue;
        len[s] = std::max(len[s], std::min(cap, len[t] + 1));
        if (--count[s] == 0) ready.push_back(s);
      }
    }
    return len;
  }

  Bits bounded_globally(const Bits& phi, std::uint64_t k, bool open_may) const {
    const auto len = longest_runs(phi, k + 1, open_may);
    Bits out(n_);
    for (std::uint32_t s = 0; s < n_; ++s) out[s] = len[s] >= k + 1;
    return out;
  }

  Bits globally(const Bits& phi, std::optional<std::uint64_t> bound, bool open_may) const {
    return bound ? bounded_globally(phi, *bound, open_may) : greatest(phi, open_may);
  }

  std::uint32_t size() const noexcept { return n_; }
  const ExploredGraph& graph() const noexcept { return g_; }

 private:
  static Bits negate(const Bits& b) {
    Bits out(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) out[i] = !b[i];
    return out;
  }
  static Bits both(const Bits& a, const Bits& b) {
    Bits out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] && b[i];
    return out;
  }
  static Bits either(const Bits& a, const Bits& b) {
    Bits out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] || b[i];
    return out;
  }

  // Property arithmetic is exact (docs/properties.md, "Atoms and terms"):
  // in 128 bits, which no term can leave. A literal and an atom are 64-bit
  // values, and a term has fewer than 2^32 of them (the lexer reads 32-bit
  // offsets), so every sum and difference stays below 2^96 in magnitude.
  Int128 integer(const Node& node, std::span<const std::uint32_t> words) const {
    switch (node.op) {
      case Op::integer: return node.value;
      case Op::add: return integer(node.args[0], words) + integer(node.args[1], words);
      case Op::sub: return integer(node.args[0], words) - integer(node.args[1], words);
      default: return node.term->value(words);
    }
  }

  Sets compute(const Node& node) {
    Sets out;
    const Bits all(n_, true);
    switch (node.op) {
      case Op::truth:
        out.lo.assign(n_, node.value != 0);
        out.hi = out.lo;
        return out;
      case Op::name: {
        out.lo.resize(n_);
        out.hi.resize(n_);
        for (std::uint32_t s = 0; s < n_; ++s) {
          const StateKind k = g_.kind(s);
          bool lo = false, hi = false;
          switch (node.builtin) {
            case Builtin::halted: lo = k == StateKind::halted; hi = lo || k == StateKind::frontier; break;
            case Builtin::error: lo = hi = k == StateKind::error; break;
            case Builtin::terminal: lo = g_.terminal(s); hi = lo || k == StateKind::frontier; break;
            case Builtin::running: hi = !g_.terminal(s); lo = hi && k != StateKind::frontier; break;
            case Builtin::initial:
              lo = hi = std::find(g_.initial().begin(), g_.initial().end(), s) != g_.initial().end();
              break;
            case Builtin::none: break;
          }
          out.lo[s] = lo;
          out.hi[s] = hi;
        }
        return out;
      }
      case Op::eq: case Op::ne: case Op::lt: case Op::le: case Op::gt: case Op::ge: {
        out.lo.resize(n_);
        std::vector<std::uint32_t> words(g_.codec().word_count());
        for (std::uint32_t s = 0; s < n_; ++s) {
          g_.unpack(s, words);
          const auto a = integer(node.args[0], words), b = integer(node.args[1], words);
          bool v = false;
          switch (node.op) {
            case Op::eq: v = a == b; break;
            case Op::ne: v = a != b; break;
            case Op::lt: v = a < b; break;
            case Op::le: v = a <= b; break;
            case Op::gt: v = a > b; break;
            default: v = a >= b; break;
          }
          out.lo[s] = v;
        }
        out.hi = out.lo;
        return out;
      }
      case Op::not_: {
        const Sets& a = sets(node.args[0]);
        return {negate(a.hi), negate(a.lo)};
      }
      case Op::and_: {
        const Sets& a = sets(node.args[0]);
        const Sets& b = sets(node.args[1]);
        return {both(a.lo, b.lo), both(a.hi, b.hi)};
      }
      case Op::or_: {
        const Sets& a = sets(node.args[0]);
        const Sets& b = sets(node.args[1]);
        return {either(a.lo, b.lo), either(a.hi, b.hi)};
      }
      case Op::implies: {
        const Sets& a = sets(node.args[0]);
        const Sets& b = sets(node.args[1]);
        return {either(negate(a.hi), b.lo), either(negate(a.lo), b.hi)};
      }
      case Op::iff: {
        const Sets& a = sets(node.args[0]);
        const Sets& b = sets(node.args[1]);
        Sets r;
        r.lo.resize(n_);
        r.hi.resize(n_);
        for (std::uint32_t s = 0; s < n_; ++s) {
          // surely equal: both surely true or both surely false
          r.lo[s] = (a.lo[s] && b.lo[s]) || (!a.hi[s] && !b.hi[s]);
          // maybe equal: not surely different
          r.hi[s] = !((a.lo[s] && !b.hi[s]) || (!a.hi[s] && b.lo[s]));
        }
        return r;
      }
      case Op::EX: {
        const Sets& a = sets(node.args[0]);
        return {next(a.lo, false), next(a.hi, true)};
      }
      case Op::AX: {
        const Sets& a = sets(node.args[0]);
        return {negate(next(negate(a.lo), true)), negate(next(negate(a.hi), false))};
      }
      case Op::EF: {
        const Sets& a = sets(node.args[0]);
        return {until(all, a.lo, node.bound, false), until(all, a.hi, node.bound, true)};
      }
      case Op::AG: {
        const Sets& a = sets(node.args[0]);
        return {negate(until(all, negate(a.lo), node.bound, true)),
                negate(until(all, negate(a.hi), node.bound, false))};
      }
      case Op::EU: {
        const Sets& a = sets(node.args[0]);
        const Sets& b = sets(node.args[1]);
        return {until(a.lo, b.lo, node.bound, false), until(a.hi, b.hi, node.bound, true)};
      }
      case Op::EG: {
        const Sets& a = sets(node.args[0]);
        return {globally(a.lo, node.bound, false), globally(a.hi, node.bound, true)};
      }
      case Op::AF: {
        const Sets& a = sets(node.args[0]);
        return {negate(globally(negate(a.lo), node.bound, true)),
                negate(globally(negate(a.hi), node.bound, false))};
      }
      case Op::AU: {
        // A[p U q] = !(E[!q U (!p && !q)] || EG !q), each side in its own variant
        const Sets& p = sets(node.args[0]);
        const Sets& q = sets(node.args[1]);
        const Bits nq_may = negate(q.lo);  // may fail q
        const Bits np_may = negate(p.lo);
        const Bits nq_sure = negate(q.hi);
        const Bits np_sure = negate(p.hi);
        const Bits fails_may = either(until(nq_may, both(np_may, nq_may), node.bound, true),
                                      globally(nq_may, node.bound, true));
        const Bits fails_sure = either(until(nq_sure, both(np_sure, nq_sure), node.bound, false),
                                       globally(nq_sure, node.bound, false));
        return {negate(fails_may), negate(fails_sure)};
      }
      default:
        break;
    }
    // An integer term used as a formula is wrapped by the binder; nothing
    // else reaches here.
    out.lo.assign(n_, false);
    out.hi.assign(n_, true);
    return out;
  }

  const ExploreResult& result_;
  const ExploredGraph& g_;
  const TransitionSystem& system_;
  std::uint32_t n_;
  std::unordered_map<const Node*, Sets> cache_;

 public:
  /// Drops the sets computed so far (after the memory limit stopped one).
  void forget() noexcept { cache_.clear(); }
};

std::string incompleteness(const ExploreResult& r) {
  if (r.internal_error) return "the search met a state outside its domain (an internal error)";
  std::string why;
  if (r.limit != Limit::none) {
    why = fmt::format("the search stopped at {} after {}", to_string(r.limit), plural(r.statistics.states, "state"));
  }
  if (!r.overflows.empty()) {
    if (!why.empty()) why += ", and ";
    why += "a count passed the count bound (bound exceeded)";
  }
  return why;
}

Evidence from_initial(const ExploredGraph& g, Evidence e) {
  // The evidence starts at a state of the graph; put the search tree's path
  // to it in front.
  if (e.states.empty()) return e;
  auto prefix = g.path_to(e.states.front());
  if (prefix.size() > 1) {
    const std::size_t shift = prefix.size() - 1;
    prefix.pop_back();
    e.states.insert(e.states.begin(), prefix.begin(), prefix.end());
    if (e.loop_start) *e.loop_start += shift;
  }
  return e;
}

}  // namespace

std::optional<CountFinding> find_count_above(const ExploreResult& result, const TransitionSystem& system,
                                             std::uint32_t limit) {
  const ExploredGraph& g = *result.graph;
  const auto domains = system.domains();
  std::vector<std::uint32_t> counts;
  for (std::uint32_t w = 0; w < domains.size(); ++w) {
    if (domains[w].count) counts.push_back(w);
  }
  std::vector<std::uint32_t> words(g.codec().word_count());
  std::optional<CountFinding> found;
  for (std::uint32_t s = 0; s < g.size() && !found; ++s) {
    g.unpack(s, words);
    for (std::uint32_t w : counts) {
      if (words[w] > limit) {
        found = CountFinding{w, words[w], {}};
        found->evidence.states = g.path_to(s);
        break;
      }
    }
  }
  // An overflow past the bound may be shallower than any stored state above the limit.
  for (const Overflow& o : result.overflows) {
    if (o.words[o.word] <= limit) continue;
    const std::uint32_t depth = o.depth;
    if (found && found->evidence.states.size() - 1 <= depth) continue;
    CountFinding f{o.word, o.words[o.word], {}};
    if (o.parent != StateStore::kNone) f.evidence.states = g.path_to(o.parent);
    f.evidence.overflow = o;
    found = std::move(f);
  }
  if (found) {
    found->evidence.what = fmt::format("a shortest path to a state where {} is {}", system.word_text(found->word),
                                       found->value);
  }
  return found;
}

std::vector<PropertyResult> PropertyChecker::check(const ExploreResult& result) const {
  const ExploredGraph& g = *result.graph;
  const TransitionSystem& system = *impl_->system;
  Evaluator ev(result, system);
  const bool complete = result.complete();
  const std::string unfinished = incompleteness(result);
  const std::uint64_t states = g.size();
  // Paths along the search tree are shortest with BFS only.
  const std::string_view shortest = result.order == SearchOrder::bfs ? "shortest " : "";
  // alive for the whole check: the evaluator caches sets by node address
  const Node not_halted = never(Builtin::halted), not_error = never(Builtin::error);
  std::vector<PropertyResult> out;

  // One property; its working sets (the evaluator's, the latency search's)
  // are what the --max-memory limit may refuse.
  auto check_one = [&](const BoundProperty& bp) {
    const Property& p = *bp.property;
    PropertyResult r;
    r.property = &p;
    auto inconclusive = [&](std::string found) {
      r.verdict = Verdict::inconclusive;
      r.message = fmt::format("{}; but {}", found, unfinished);
    };
    // A state property: every state checked, the first bad one (with BFS,
    // a shallowest) shown through the search tree.
    auto state_invariant = [&](const Sets& v, std::string_view what_bad, std::string_view holds) {
      for (std::uint32_t s = 0; s < g.size(); ++s) {
        if (!v.hi[s]) {
          r.verdict = Verdict::violated;
          r.message = fmt::format("{} is reachable in {}", what_bad, plural(g.depth(s), "step"));
          Evidence e;
          e.what = fmt::format("a {}path to {}", shortest, what_bad);
          e.states = g.path_to(s);
          if (g.terminal(s)) e.loop_start = e.states.size() - 1;
          r.evidence.push_back(std::move(e));
          return;
        }
      }
      bool all = true;
      for (std::uint32_t s = 0; s < g.size() && all; ++s) all = v.lo[s];
      if (complete && all) {
        r.verdict = Verdict::holds;
        r.message = fmt::format("{} ({})", holds, plural(states, "state"));
      } else {
        inconclusive(fmt::format("no violation in the {} explored", plural(states, "state")));
      }
    };

    if (needs_graph(bp) && !g.has_edges()) {
      r.verdict = Verdict::inconclusive;
      r.message = "the transition relation was not kept (no memory for it), and this property needs it";
      return r;
    }
    switch (p.kind) {
      case PropertyKind::deadlock_free:
        state_invariant(ev.sets(not_halted), "a halted state (no agent can act)",
                        "no reachable state is halted");
        break;
      case PropertyKind::no_error:
        state_invariant(ev.sets(not_error), "an error state (a rule found its object missing)",
                        "no reachable state is an error state");
        break;
      case PropertyKind::counts_fit: {
        const auto limit = static_cast<std::uint32_t>(std::min<std::uint64_t>(*p.limit, 0xffffffffu));
        if (auto f = find_count_above(result, system, limit)) {
          r.verdict = Verdict::violated;
          r.message = fmt::format("{} reaches {} (above {})", system.word_text(f->word), f->value, limit);
          r.evidence.push_back(std::move(f->evidence));
        } else if (complete) {
          r.verdict = Verdict::holds;
          r.message = fmt::format("every count of the {} fits in {}", plural(states, "state"), limit);
        } else {
          inconclusive(fmt::format("no count above {} in the {} explored", limit, plural(states, "state")));
        }
        break;
      }
      case PropertyKind::invariant:
      case PropertyKind::reachable:
      case PropertyKind::ctl: {
        const Node& f = *bp.formula;
        if (p.kind != PropertyKind::ctl && !bp.wrapped) {
          const Sets& v = ev.sets(f);
          if (p.kind == PropertyKind::invariant) {
            state_invariant(v, "a state where it fails", "it holds in every reachable state");
            break;
          }
          // reachable: the first state where it surely holds
          for (std::uint32_t s = 0; s < g.size(); ++s) {
            if (v.lo[s]) {
              r.verdict = Verdict::holds;
              r.message = fmt::format("a state where it holds is reachable in {}", plural(g.depth(s), "step"));
              Evidence e;
              e.what = fmt::format("a {}path to a state where it holds", shortest);
              e.states = g.path_to(s);
              r.evidence.push_back(std::move(e));
              break;
            }
          }
          if (r.verdict == Verdict::holds) break;
          bool none = true;
          for (std::uint32_t s = 0; s < g.size() && none; ++s) none = !v.hi[s];
          if (complete && none) {
            r.verdict = Verdict::violated;
            r.message = fmt::format("no reachable state satisfies it ({})", plural(states, "state"));
          } else {
            inconclusive(fmt::format("no state where it holds among the {} explored", plural(states, "state")));
          }
          break;
        }
        // A CTL formula (invariant P = AG P and reachable P = EF P when P has
        // CTL operators inside: the binder wrapped them).
        const Node* top = &f;
        const Sets& v = ev.sets(*top);
        std::uint32_t bad = StateStore::kNone;
        bool all_lo = true;
        for (std::uint32_t s : g.initial()) {
          all_lo = all_lo && v.lo[s];
          if (!v.hi[s] && bad == StateStore::kNone) bad = s;
        }
        if (bad != StateStore::kNone) {
          r.verdict = Verdict::violated;
          r.message = "it fails in the initial state";
          Evidence w = ev.witness(*top, false, bad);
          // Only a path shows something; a universal failure has no single one.
          if (w.states.size() > 1 || w.loop_start) r.evidence.push_back(from_initial(g, std::move(w)));
        } else if (all_lo) {
          r.verdict = Verdict::holds;
          r.message = fmt::format("it holds in the initial state ({})", plural(states, "state"));
          Evidence w = ev.witness(*top, true, g.initial().front());
          if (w.states.size() > 1 || w.loop_start) r.evidence.push_back(from_initial(g, std::move(w)));
        } else {
          inconclusive("its value in the initial state is open");
        }
        break;
      }
      case PropertyKind::latency:
        r = PropertyResult{};
        r.property = &p;
        {
          const Sets& P = ev.sets(*bp.formula);
          const Sets& Q = ev.sets(*bp.target);
          const std::uint32_t n = g.size();
          Bits not_q(n);
          for (std::uint32_t s = 0; s < n; ++s) not_q[s] = !Q.hi[s];
          LatencyFigures fig;
          std::vector<std::uint32_t> ps;
          for (std::uint32_t s = 0; s < n; ++s) {
            if (P.lo[s]) ps.push_back(s);
          }
          fig.p_states = ps.size();
          // avoidable forever: a P-state on a path of not-Q states that never ends
          const Bits forever = ev.greatest(not_q, false);
          std::uint32_t lasso_from = StateStore::kNone;
          for (std::uint32_t s : ps) {
            if (forever[s]) {
              lasso_from = s;
              break;
            }
          }
          // the longest not-Q run from each state (the steps to the next Q-state)
          const auto len = ev.longest_runs(not_q, kInfinite, false);
          // shortest distance to a Q-state
          std::vector<std::uint64_t> dist(n, kInfinite);
          {
            std::deque<std::uint32_t> queue;
            for (std::uint32_t s = 0; s < n; ++s) {
              if (Q.lo[s]) {
                dist[s] = 0;
                queue.push_back(s);
              }
            }
            while (!queue.empty()) {
              const std::uint32_t t = queue.front();
              queue.pop_front();
              for (std::uint32_t s : g.predecessors(t)) {
                if (dist[s] == kInfinite) {
                  dist[s] = dist[t] + 1;
                  queue.push_back(s);
                }
              }
            }
          }
          std::uint32_t arg_max = StateStore::kNone, arg_min = StateStore::kNone;
          for (std::uint32_t s : ps) {
            if (lasso_from == StateStore::kNone && (arg_max == StateStore::kNone || len[s] > len[arg_max])) arg_max = s;
            if (dist[s] != kInfinite && (arg_min == StateStore::kNone || dist[s] < dist[arg_min])) arg_min = s;
          }
          if (arg_max != StateStore::kNone) fig.max = len[arg_max];
          if (arg_min != StateStore::kNone) fig.min = dist[arg_min];
          fig.unbounded = lasso_from != StateStore::kNone;
          auto longest_evidence = [&]() {
            Evidence e;
            e.what = fmt::format("a shortest path to a P-state with the longest latency ({}), then that path to "
                                 "the next Q-state",
                                 plural(*fig.max, "step"));
            e.states = g.path_to(arg_max);
            for (std::uint32_t at = arg_max; not_q[at];) {
              std::uint32_t best = StateStore::kNone;
              for (std::uint32_t t : g.successors(at)) {
                if (best == StateStore::kNone || (not_q[t] ? len[t] : 0) > (not_q[best] ? len[best] : 0)) best = t;
              }
              if (best == StateStore::kNone) break;
              e.states.push_back(best);
              at = best;
            }
            return e;
          };
          auto shortest_evidence = [&]() {
            Evidence e;
            e.what = fmt::format("a shortest path to a P-state with the shortest latency ({}), then that path to "
                                 "a Q-state",
                                 plural(*fig.min, "step"));
            e.states = g.path_to(arg_min);
            for (std::uint32_t at = arg_min; dist[at] != 0;) {
              for (std::uint32_t t : g.successors(at)) {
                if (dist[t] + 1 == dist[at]) {
                  at = t;
                  break;
                }
              }
              e.states.push_back(at);
            }
            return e;
          };
          const auto range_text = [&]() {
            return fmt::format("min {} max {} steps over {}", fig.min ? std::to_string(*fig.min) : "-",
                               fig.max ? std::to_string(*fig.max) : "-", plural(fig.p_states, "P-state"));
          };
          if (fig.unbounded) {
            r.verdict = Verdict::violated;
            r.message = fmt::format("Q can be avoided forever from a reachable P-state{}",
                                    fig.min ? fmt::format(" (the shortest latency is {})", plural(*fig.min, "step"))
                                            : std::string());
            Bits keep = not_q;
            Evidence lasso = ev.avoiding_path(lasso_from, keep, std::nullopt,
                                              "a path from a P-state on which Q never holds (a lasso)");
            r.evidence.push_back(from_initial(g, std::move(lasso)));
          } else if (p.limit && fig.max && *fig.max > *p.limit) {
            r.verdict = Verdict::violated;
            r.message = fmt::format("a P-state needs {} to reach Q, above the bound {} ({})",
                                    plural(*fig.max, "step"), *p.limit, range_text());
            r.evidence.push_back(longest_evidence());
          } else if (!complete) {
            inconclusive(fmt::format("in the explored part: {}", range_text()));
          } else if (ps.empty()) {
            r.verdict = Verdict::holds;
            r.message = "vacuously: no reachable state satisfies P";
          } else {
            r.verdict = Verdict::holds;
            r.message = range_text();
            if (fig.max) r.evidence.push_back(longest_evidence());
            if (fig.min) r.evidence.push_back(shortest_evidence());
          }
          r.latency = fig;
        }
        break;
    }
    return r;
  };
  for (const BoundProperty& bp : impl_->properties) {
    try {
      out.push_back(check_one(bp));
    } catch (const std::bad_alloc&) {
      ev.forget();
      PropertyResult r;
      r.property = bp.property;
      r.verdict = Verdict::inconclusive;
      r.message = fmt::format("{} before its check on the {} ended",
                              model::heap::reached() ? "the --max-memory limit was reached" : "memory ran out",
                              plural(states, "state"));
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace xpmc::explorer
