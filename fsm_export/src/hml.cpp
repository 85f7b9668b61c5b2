// Hennessy-Milner formulas: construction, printing, evaluation on an LTS
// and renaming between action tables.
#include "xpmc/fsm_export/hml.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include <fmt/format.h>

namespace xpmc::fsm_export {

using Op = Formula::Op;

Formula Formula::negate(Formula f) {
  switch (f.op) {
    case Op::truth: return falsity();
    case Op::falsity: return truth();
    case Op::negation: return std::move(f.args.front());
    default: return {Op::negation, kTau, {std::move(f)}};
  }
}

namespace {

// Conjunction (join = conjunction, unit = truth, zero = falsity) or the dual.
Formula junction(std::vector<Formula> fs, Op join, Op unit, Op zero) {
  std::vector<Formula> kept;
  kept.reserve(fs.size());
  auto add = [&](Formula&& f) {
    if (f.op == unit) return true;
    if (f.op == zero) return false;
    if (std::find(kept.begin(), kept.end(), f) == kept.end()) kept.push_back(std::move(f));
    return true;
  };
  for (auto& f : fs) {
    if (f.op == join) {
      for (auto& g : f.args) {
        if (!add(std::move(g))) return {zero, kTau, {}};
      }
    } else if (!add(std::move(f))) {
      return {zero, kTau, {}};
    }
  }
  if (kept.empty()) return {unit, kTau, {}};
  if (kept.size() == 1) return std::move(kept.front());
  return {join, kTau, std::move(kept)};
}

}  // namespace

Formula Formula::all(std::vector<Formula> fs) { return junction(std::move(fs), Op::conjunction, Op::truth, Op::falsity); }
Formula Formula::any(std::vector<Formula> fs) { return junction(std::move(fs), Op::disjunction, Op::falsity, Op::truth); }

std::size_t formula_size(const Formula& f) {
  std::size_t size = 1;
  for (const auto& g : f.args) size += formula_size(g);
  return size;
}

namespace {

bool is_modal(Op op) { return op == Op::diamond || op == Op::box || op == Op::weak_diamond || op == Op::until; }

}  // namespace

std::size_t modal_depth(const Formula& f) {
  std::size_t depth = 0;
  for (const auto& g : f.args) depth = std::max(depth, modal_depth(g));
  return depth + (is_modal(f.op) ? 1 : 0);
}

// ---- printing -------------------------------------------------------------

namespace {

bool plain_identifier(std::string_view name) {
  if (name.empty()) return false;
  const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(name.front())) return false;
  return std::all_of(name.begin(), name.end(), [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

std::string action_text(ActionId a, const ActionTable& actions) {
  if (a >= actions.size()) return fmt::format("#{}", a);  // not in the table: show the id
  const std::string& name = actions.name(a);
  if (plain_identifier(name)) return name;
  std::string quoted = "\"";
  for (const char c : name) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

bool is_binary(Op op) { return op == Op::conjunction || op == Op::disjunction || op == Op::until; }

void print(std::string& out, const Formula& f, const ActionTable& actions);

// A binary operand in parentheses; `also` names one more operator that
// keeps its own parentheses off (a conjunction inside a conjunction).
void print_operand(std::string& out, const Formula& f, const ActionTable& actions, Op also) {
  const bool parens = is_binary(f.op) && f.op != also;
  if (parens) out += '(';
  print(out, f, actions);
  if (parens) out += ')';
}

void print(std::string& out, const Formula& f, const ActionTable& actions) {
  switch (f.op) {
    case Op::truth: out += "true"; return;
    case Op::falsity: out += "false"; return;
    case Op::negation:
      out += '!';
      print_operand(out, f.args.at(0), actions, Op::truth);
      return;
    case Op::conjunction:
    case Op::disjunction: {
      if (f.args.empty()) {
        out += f.op == Op::conjunction ? "true" : "false";
        return;
      }
      const char* sep = f.op == Op::conjunction ? " && " : " || ";
      for (std::size_t i = 0; i < f.args.size(); ++i) {
        if (i != 0) out += sep;
        print_operand(out, f.args[i], actions, f.op);
      }
      return;
    }
    case Op::diamond:
    case Op::box:
    case Op::weak_diamond: {
      const std::string a = action_text(f.action, actions);
      out += f.op == Op::diamond ? fmt::format("<{}>", a) : f.op == Op::box ? fmt::format("[{}]", a) : fmt::format("<<{}>>", a);
      print_operand(out, f.args.at(0), actions, Op::truth);
      return;
    }
    case Op::until:
      print_operand(out, f.args.at(0), actions, Op::truth);
      out += fmt::format(" <{}> ", action_text(f.action, actions));
      print_operand(out, f.args.at(1), actions, Op::truth);
      return;
  }
}

}  // namespace

std::string to_string(const Formula& f, const ActionTable& actions) {
  std::string out;
  print(out, f, actions);
  return out;
}

// ---- evaluation -----------------------------------------------------------

namespace {

using Bits = std::vector<std::uint8_t>;

class Evaluator {
 public:
  explicit Evaluator(const Lts& lts) : lts_(lts), n_(static_cast<StateId>(lts.state_count())) {}

  Bits eval(const Formula& f) {
    switch (f.op) {
      case Op::truth: return Bits(n_, 1);
      case Op::falsity: return Bits(n_, 0);
      case Op::negation: {
        Bits x = eval(arg(f, 0, 1));
        for (auto& b : x) b = !b;
        return x;
      }
      case Op::conjunction:
      case Op::disjunction: {
        const bool conj = f.op == Op::conjunction;
        Bits x(n_, conj ? 1 : 0);
        for (const auto& g : f.args) {
          const Bits y = eval(g);
          for (StateId s = 0; s < n_; ++s) x[s] = conj ? (x[s] && y[s]) : (x[s] || y[s]);
        }
        return x;
      }
      case Op::diamond: return pre(f.action, eval(arg(f, 0, 1)));
      case Op::box: {
        const Bits target = eval(arg(f, 0, 1));
        Bits x(n_, 1);
        for (StateId s = 0; s < n_; ++s) {
          lts_.for_each_out(s, [&](ActionId a, StateId t) {
            if (a == f.action && !target[t]) x[s] = 0;
          });
        }
        return x;
      }
      case Op::weak_diamond: {
        Bits x = tau_backward(eval(arg(f, 0, 1)), nullptr);
        if (f.action != kTau) x = tau_backward(pre(f.action, x), nullptr);
        return x;
      }
      case Op::until: {
        const Bits before = eval(arg(f, 0, 2));
        const Bits after = eval(f.args[1]);
        Bits x = pre(f.action, after);
        for (StateId s = 0; s < n_; ++s) x[s] = before[s] && (x[s] || (f.action == kTau && after[s]));
        return tau_backward(std::move(x), &before);
      }
    }
    throw std::logic_error("satisfying_states: unknown operator");
  }

 private:
  static const Formula& arg(const Formula& f, std::size_t i, std::size_t arity) {
    if (f.args.size() != arity) {
      throw std::invalid_argument(fmt::format("satisfying_states: an operator with {} operands instead of {}",
                                              f.args.size(), arity));
    }
    return f.args[i];
  }

  // The states with an a-transition into `target`.
  Bits pre(ActionId action, const Bits& target) const {
    Bits x(n_, 0);
    for (StateId s = 0; s < n_; ++s) {
      lts_.for_each_out(s, [&](ActionId a, StateId t) {
        if (a == action && target[t]) x[s] = 1;
      });
    }
    return x;
  }

  // The states that reach `from` by tau-steps (zero or more), passing only
  // through states of `within` when it is given (the states of `from`
  // already belong to it).
  Bits tau_backward(Bits from, const Bits* within) {
    build_tau_predecessors();
    std::vector<StateId> stack;
    for (StateId s = 0; s < n_; ++s) {
      if (from[s]) stack.push_back(s);
    }
    while (!stack.empty()) {
      const StateId t = stack.back();
      stack.pop_back();
      for (std::uint32_t i = tau_start_[t]; i < tau_start_[t + 1]; ++i) {
        const StateId p = tau_pred_[i];
        if (!from[p] && (within == nullptr || (*within)[p])) {
          from[p] = 1;
          stack.push_back(p);
        }
      }
    }
    return from;
  }

  void build_tau_predecessors() {
    if (!tau_start_.empty()) return;
    tau_start_.assign(static_cast<std::size_t>(n_) + 1, 0);
    for (StateId s = 0; s < n_; ++s) {
      lts_.for_each_out(s, [&](ActionId a, StateId t) {
        if (a == kTau) ++tau_start_[t + 1];
      });
    }
    for (StateId s = 0; s < n_; ++s) tau_start_[s + 1] += tau_start_[s];
    tau_pred_.resize(tau_start_[n_]);
    std::vector<std::uint32_t> fill(tau_start_.begin(), tau_start_.end() - 1);
    for (StateId s = 0; s < n_; ++s) {
      lts_.for_each_out(s, [&](ActionId a, StateId t) {
        if (a == kTau) tau_pred_[fill[t]++] = s;
      });
    }
  }

  const Lts& lts_;
  StateId n_;
  std::vector<std::uint32_t> tau_start_;
  std::vector<StateId> tau_pred_;
};

}  // namespace

std::vector<bool> satisfying_states(const Lts& lts, const Formula& f) {
  const Bits x = Evaluator(lts).eval(f);
  return std::vector<bool>(x.begin(), x.end());
}

namespace {

// Evaluation at one state, on the fly: only the states the formula leads
// to are visited, each (subformula, state) at most once. Checking a formula
// at an initial state of a large LTS costs what the formula looks at, not
// |f| * (n + m) as satisfying_states does. Searches (weak steps, until) are
// loops; recursion follows the formula's nesting only.
class LocalEvaluator {
 public:
  explicit LocalEvaluator(const Lts& lts) : lts_(lts) {}

  bool eval(const Formula& f, StateId s) {
    switch (f.op) {
      case Op::truth: return true;
      case Op::falsity: return false;
      case Op::conjunction:
        for (const auto& g : f.args) {
          if (!eval(g, s)) return false;
        }
        return true;
      case Op::disjunction:
        for (const auto& g : f.args) {
          if (eval(g, s)) return true;
        }
        return false;
      default: break;
    }
    const auto key = std::make_pair(&f, s);
    if (const auto it = memo_.find(key); it != memo_.end()) return it->second;
    const bool value = modal(f, s);
    memo_.emplace(key, value);
    return value;
  }

 private:
  struct KeyHash {
    std::size_t operator()(const std::pair<const Formula*, StateId>& k) const noexcept {
      return std::hash<const void*>()(k.first) * 0x9e3779b97f4a7c15ull ^ k.second;
    }
  };

  static const Formula& arg(const Formula& f, std::size_t i, std::size_t arity) {
    if (f.args.size() != arity) {
      throw std::invalid_argument(
          fmt::format("holds: an operator with {} operands instead of {}", f.args.size(), arity));
    }
    return f.args[i];
  }

  // The states reached from `from` by tau-steps (from included), through
  // states where `through` holds when it is given; stops early when `stop`
  // returns true for a state, and then returns true.
  template <class Stop>
  bool tau_search(StateId from, const Formula* through, Stop&& stop) {
    if (through != nullptr && !eval(*through, from)) return false;
    std::vector<StateId> stack{from};
    std::unordered_set<StateId> seen{from};
    while (!stack.empty()) {
      const StateId x = stack.back();
      stack.pop_back();
      if (stop(x)) return true;
      lts_.for_each_out(x, [&](ActionId a, StateId t) {
        if (a != kTau || seen.count(t) != 0) return;
        if (through != nullptr && !eval(*through, t)) return;
        seen.insert(t);
        stack.push_back(t);
      });
    }
    return false;
  }

  bool modal(const Formula& f, StateId s) {
    switch (f.op) {
      case Op::negation: return !eval(arg(f, 0, 1), s);
      case Op::diamond:
      case Op::box: {
        const Formula& g = arg(f, 0, 1);
        const bool diamond = f.op == Op::diamond;
        bool result = !diamond;
        lts_.for_each_out(s, [&](ActionId a, StateId t) {
          if (a == f.action && result != diamond && eval(g, t) == diamond) result = diamond;
        });
        return result;
      }
      case Op::weak_diamond: {
        const Formula& g = arg(f, 0, 1);
        if (f.action == kTau) return tau_search(s, nullptr, [&](StateId x) { return eval(g, x); });
        // tau* to x, then a, then tau* to a state where g holds
        std::unordered_set<StateId> after;
        return tau_search(s, nullptr, [&](StateId x) {
          bool found = false;
          lts_.for_each_out(x, [&](ActionId a, StateId y) {
            if (found || a != f.action || !after.insert(y).second) return;
            found = tau_search(y, nullptr, [&](StateId z) { return eval(g, z); });
          });
          return found;
        });
      }
      case Op::until: {
        const Formula& before = arg(f, 0, 2);
        const Formula& after = f.args[1];
        return tau_search(s, &before, [&](StateId x) {
          if (f.action == kTau && eval(after, x)) return true;
          bool found = false;
          lts_.for_each_out(x, [&](ActionId a, StateId y) {
            if (!found && a == f.action && eval(after, y)) found = true;
          });
          return found;
        });
      }
      default: throw std::logic_error("holds: unknown operator");
    }
  }

  const Lts& lts_;
  std::unordered_map<std::pair<const Formula*, StateId>, bool, KeyHash> memo_;
};

}  // namespace

bool holds(const Lts& lts, StateId s, const Formula& f) {
  if (s >= lts.state_count()) throw std::out_of_range(fmt::format("holds: no state {}", s));
  return LocalEvaluator(lts).eval(f, s);
}

// ---- renaming -------------------------------------------------------------

Formula translate(const Formula& f, const ActionTable& from, const ActionTable& to) {
  std::vector<Formula> args;
  args.reserve(f.args.size());
  for (const auto& g : f.args) args.push_back(translate(g, from, to));
  switch (f.op) {
    case Op::truth:
    case Op::falsity: return {f.op, kTau, {}};
    case Op::negation: return Formula::negate(std::move(args.at(0)));
    case Op::conjunction: return Formula::all(std::move(args));
    case Op::disjunction: return Formula::any(std::move(args));
    case Op::diamond:
    case Op::box:
    case Op::weak_diamond:
    case Op::until: break;
  }
  if (f.action >= from.size()) throw std::out_of_range(fmt::format("translate: action {} is not in the table", f.action));
  const ActionId a = f.action == kTau ? kTau : to.find(from.name(f.action));
  if (a == ActionTable::kNone) {
    // No transition carries the action: nothing to take, nothing to forbid.
    return f.op == Op::box ? Formula::truth() : Formula::falsity();
  }
  return {f.op, a, std::move(args)};
}

}  // namespace xpmc::fsm_export
