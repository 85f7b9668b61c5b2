#include "xpmc/smt/bmc.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "encoding.hpp"
#include "formula.hpp"

namespace xpmc::smt {

using detail::Encoding;
using detail::Query;
using detail::State;
using detail::StepVars;
using explorer::Verdict;

std::string_view to_string(Theory theory) noexcept {
  return theory == Theory::integer ? "int" : "bv";
}

std::optional<Theory> parse_theory(std::string_view text) noexcept {
  if (text == "int") return Theory::integer;
  if (text == "bv") return Theory::bitvector;
  return std::nullopt;
}

std::optional<std::string> unsupported(const explorer::Property& property) {
  std::string why;
  if (detail::query_of(property, &why)) return std::nullopt;
  return why;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string steps_text(std::uint64_t n) { return fmt::format("{} step{}", n, n == 1 ? "" : "s"); }

// A path of states from the initial configuration on one solver, one more
// step at a time; optionally with the constraints that make it simple
// (pairwise distinct states), behind one assumption literal.
class Path {
 public:
  Path(const Encoding& enc, z3::solver& solver, const std::string& name)
      : enc_(enc), solver_(solver), name_(name), simple_(enc.ctx().bool_const((name + "simple").c_str())) {}

  // From any well-formed configuration (k-induction).
  void start_anywhere() {
    states_.push_back(enc_.fresh(fmt::format("{}s0_", name_)));
    solver_.add(enc_.well_formed(states_[0]));
  }
  void start_at(const model::Configuration& c) {
    states_.push_back(enc_.fresh(fmt::format("{}s0_", name_)));
    solver_.add(enc_.is(states_[0], c));
  }
  void extend() {
    const std::size_t j = states_.size();
    states_.push_back(enc_.fresh(fmt::format("{}s{}_", name_, j)));
    z3::expr_vector constraints(enc_.ctx());
    steps_.push_back(enc_.step(states_[j - 1], states_[j], fmt::format("{}t{}_", name_, j), constraints));
    for (unsigned i = 0; i < constraints.size(); ++i) solver_.add(constraints[i]);
    for (std::size_t i = 0; i < j; ++i) solver_.add(z3::implies(simple_, !enc_.equal(states_[i], states_[j])));
  }
  std::size_t depth() const noexcept { return states_.size() - 1; }
  const State& state(std::size_t i) const { return states_[i]; }
  const StepVars& step_into(std::size_t i) const { return steps_[i - 1]; }
  const z3::expr& simple() const noexcept { return simple_; }

  // The path up to state `last` in the solver's model, cut where a
  // terminal configuration starts repeating itself.
  Trace decode(const z3::model& m, std::size_t last) const {
    Trace t;
    t.configurations.push_back(enc_.decode(m, states_[0]));
    for (std::size_t i = 1; i <= last; ++i) {
      const StepVars& v = steps_[i - 1];
      if (!m.eval(v.real, true).is_true()) {
        t.terminal = true;
        break;
      }
      TraceStep step;
      step.choice = enc_.decode_choice(m, v);
      t.steps.push_back(std::move(step));
      t.configurations.push_back(enc_.decode(m, states_[i]));
    }
    if (!t.terminal && m.eval(enc_.terminal(states_[t.configurations.size() - 1]), true).is_true()) t.terminal = true;
    return t;
  }

 private:
  const Encoding& enc_;
  z3::solver& solver_;
  std::string name_;
  z3::expr simple_;
  std::vector<State> states_;
  std::vector<StepVars> steps_;
};

// One property (or the overflow finding) under way.
struct Pending {
  const explorer::Property* property = nullptr;  // nullptr: the firmware-overflow finding
  Query query;
  Result result;
  bool decided = false;
  bool stopped = false;  // a time limit or unknown: no more checks
  double spent = 0;
  std::uint32_t checked_to = 0;  // depths 0..checked_to - 1 checked without deciding
};

class Engine {
 public:
  Engine(const model::CompiledModel& model, model::Mode mode, const Options& options)
      : model_(model), mode_(mode), options_(options), enc_(ctx_, model, mode, options.theory,
                                                           options.break_error_check_for_tests),
        solver_(ctx_), path_(enc_, solver_, "") {}

  std::optional<Report> run(const std::vector<explorer::Property>& properties, model::Diagnostics& d) {
    const auto started = Clock::now();
    // Bind every property once, on a scratch state, for its diagnostics.
    const State scratch = enc_.fresh("bind_");
    bool bad = false;
    for (const auto& p : properties) {
      Pending q;
      q.property = &p;
      q.result.property = &p;
      std::string why;
      auto query = detail::query_of(p, &why);
      if (!query) {
        q.decided = true;
        q.result.verdict = Verdict::inconclusive;
        q.result.message = why;
        pending_.push_back(std::move(q));
        continue;
      }
      q.query = *query;
      for (const explorer::Expr* e : {q.query.good, q.query.trigger}) {
        if (e && !detail::state_formula(enc_, *e, scratch, &d)) bad = true;
      }
      pending_.push_back(std::move(q));
    }
    if (bad) return std::nullopt;
    Pending overflow;
    overflow.query.builtin = Query::Builtin::counts_fit;
    overflow.query.limit = 255;
    pending_.push_back(std::move(overflow));

    path_.start_at(model_.initial());

    bmc();
    if (options_.induction) induction();
    finish();

    Report report;
    for (auto& q : pending_) {
      if (q.property) {
        report.results.push_back(std::move(q.result));
      } else if (q.result.verdict == Verdict::violated && q.result.evidence) {
        report.findings.push_back(Finding{"firmware-overflow", q.result.message, std::move(*q.result.evidence)});
      }
    }
    report.depth = static_cast<std::uint32_t>(path_.depth());
    report.solver_calls = calls_;
    report.seconds = seconds_since(started);
    return report;
  }

 private:
  bool interrupted() const { return options_.interrupt && options_.interrupt->load(); }

  // The condition on a state that the query wants everywhere (or somewhere).
  z3::expr good(const Pending& q, const State& s) const {
    switch (q.query.builtin) {
      case Query::Builtin::not_halted: return !enc_.halted(s);
      case Query::Builtin::not_error: return !s.error;
      case Query::Builtin::counts_fit: return !enc_.count_above(s, q.query.limit);
      case Query::Builtin::none: break;
    }
    return *detail::state_formula(enc_, *q.query.good, s, nullptr);
  }
  // States past a wrap are the robot's garbage: no query but counts_fit looks there.
  z3::expr sane(const Pending& q, const State& s) const {
    return q.query.builtin == Query::Builtin::counts_fit ? enc_.ctx().bool_val(true) : !s.wrapped;
  }
  z3::expr trigger(const Pending& q, const State& s) const {
    return q.query.trigger ? *detail::state_formula(enc_, *q.query.trigger, s, nullptr) : enc_.ctx().bool_val(true);
  }

  // Runs one check under `assumption` for `q`, within its time budget.
  z3::check_result check(Pending& q, z3::solver& solver, const z3::expr& assumption) {
    if (interrupted()) {
      q.stopped = true;
      q.result.message = "interrupted";
      return z3::unknown;
    }
    z3::params params(ctx_);
    if (options_.query_time_limit > 0) {
      const double left = options_.query_time_limit - q.spent;
      if (left <= 0) {
        q.stopped = true;
        q.result.message = fmt::format("the time limit of {} s per property ran out", options_.query_time_limit);
        return z3::unknown;
      }
      params.set("timeout", static_cast<unsigned>(std::max(1.0, std::ceil(left * 1000))));
    } else {
      params.set("timeout", 0xffffffffu);
    }
    solver.set(params);
    const auto t0 = Clock::now();
    z3::expr_vector assumptions(ctx_);
    assumptions.push_back(assumption);
    const z3::check_result r = solver.check(assumptions);
    ++calls_;
    const double dt = seconds_since(t0);
    q.spent += dt;
    q.result.seconds += dt;
    if (r == z3::unknown) {
      q.stopped = true;
      const std::string reason = solver.reason_unknown();
      q.result.message = reason == "timeout" || reason == "canceled"
                             ? fmt::format("the time limit of {} s per property ran out", options_.query_time_limit)
                             : fmt::format("Z3 could not decide ({})", reason);
    }
    return r;
  }

  z3::expr literal(const std::string& name) { return ctx_.bool_const(fmt::format("{}_{}", name, literals_++).c_str()); }

  // The condition whose satisfaction at depth j decides `q`, if any.
  std::optional<z3::expr> target(const Pending& q, std::size_t j) const {
    const State& s = path_.state(j);
    switch (q.query.kind) {
      case Query::Kind::initial:
        if (j != 0) return std::nullopt;
        return !good(q, s);
      case Query::Kind::invariant:
        if (q.query.bound && j > *q.query.bound) return std::nullopt;
        return !good(q, s) && sane(q, s);
      case Query::Kind::reach:
        if (q.query.bound && j > *q.query.bound) return std::nullopt;
        return good(q, s) && sane(q, s);
      case Query::Kind::response: {
        const std::uint64_t b = *q.query.bound;
        if (j < b) return std::nullopt;
        const std::size_t i = j - b;
        if (q.query.from_initial && i != 0) return std::nullopt;
        z3::expr out = trigger(q, path_.state(i)) && sane(q, s);
        for (std::size_t k = i; k <= j; ++k) out = out && !good(q, path_.state(k));
        return out;
      }
    }
    return std::nullopt;
  }

  // The depth after which `q` is decided by exhaustion, if any: a bounded
  // query at its bound, the rest once the diameter is known.
  std::optional<std::size_t> last_depth(const Pending& q) const {
    switch (q.query.kind) {
      case Query::Kind::initial: return 0;
      case Query::Kind::invariant:
      case Query::Kind::reach:
        if (q.query.bound) return diameter_ ? std::min<std::size_t>(*q.query.bound, *diameter_) : *q.query.bound;
        return diameter_;
      case Query::Kind::response:
        if (!diameter_) return std::nullopt;
        return *diameter_ + *q.query.bound;
    }
    return std::nullopt;
  }

  void decide(Pending& q, Verdict v, std::string message) {
    q.decided = true;
    q.result.verdict = v;
    q.result.message = std::move(message);
  }

  Trace evidence(const z3::model& m, std::size_t last) {
    Trace t = path_.decode(m, last);
    replay(model_, mode_, options_.theory, t);
    return t;
  }

  void found(Pending& q, std::size_t j) {
    const z3::model m = solver_.get_model();
    q.result.evidence = evidence(m, j);
    q.result.depth = static_cast<std::uint32_t>(j);
    const auto n = q.result.evidence->steps.size();
    switch (q.query.kind) {
      case Query::Kind::initial:
        decide(q, Verdict::violated, "it fails in the initial configuration");
        q.result.evidence_what = "the initial configuration";
        break;
      case Query::Kind::invariant: {
        const char* what = q.query.builtin == Query::Builtin::not_halted ? "a halted configuration (no agent can act)"
                           : q.query.builtin == Query::Builtin::not_error ? "an error configuration"
                           : q.query.builtin == Query::Builtin::counts_fit
                               ? (enc_.counts().bv() ? "a configuration whose count passed the limit or wrapped"
                                                     : "a configuration with a count past the limit")
                               : "a configuration where it fails";
        decide(q, Verdict::violated, fmt::format("{} is reachable in {}", what, steps_text(n)));
        q.result.evidence_what = fmt::format("a shortest path to {}", what);
        if (!q.property) q.result.message = overflow_message(*q.result.evidence);
        break;
      }
      case Query::Kind::reach:
        decide(q, Verdict::holds, fmt::format("a configuration where it holds is reachable in {}", steps_text(n)));
        q.result.evidence_what = "a shortest path to a configuration where it holds";
        break;
      case Query::Kind::response:
        decide(q, Verdict::violated,
               fmt::format("a path meets the trigger {} from the initial configuration and then not the response "
                           "within {}",
                           steps_text(j - *q.query.bound), steps_text(*q.query.bound)));
        q.result.evidence_what =
            fmt::format("a path on which the response does not come within {}", steps_text(*q.query.bound));
        break;
    }
  }

  std::string overflow_message(const Trace& t) const {
    const auto& last = t.configurations.back();
    for (model::EnvId env = 0; env < model_.environment_count(); ++env) {
      for (model::ObjectId o = 0; o < model_.objects().size(); ++o) {
        const auto v = last.words[model_.env_word(env, o)];
        if (v > 255) {
          return fmt::format("the count of {} in {} reaches {} in {}: the Kilobot firmware's uint8_t count would "
                             "wrap",
                             model_.objects()[o], env < model_.colonies().size()
                                                      ? fmt::format("the env of colony {}", model_.colonies()[env].name)
                                                      : std::string(model_.environment_name(env)),
                             v, steps_text(t.steps.size()));
        }
      }
    }
    return fmt::format("a count passes 255 within step {}: the Kilobot firmware's uint8_t count wraps",
                       t.steps.size());
  }

  bool all_decided() const {
    for (const auto& q : pending_) {
      if (!q.decided && !q.stopped) return false;
    }
    return true;
  }

  // Checks `q` at depth j of the path.
  void check_at(Pending& q, std::size_t j) {
    if (auto t = target(q, j)) {
      const z3::expr lit = literal("q");
      solver_.add(z3::implies(lit, *t));
      const auto r = check(q, solver_, lit);
      if (r == z3::sat) {
        found(q, j);
        return;
      }
      if (r == z3::unknown) return;
    }
    q.checked_to = static_cast<std::uint32_t>(j + 1);
    q.result.depth = static_cast<std::uint32_t>(j);
    if (auto last = last_depth(q); last && j >= *last) exhausted(q);
  }

  void bmc() {
    for (std::size_t j = 0;; ++j) {
      if (j > 0) path_.extend();
      for (auto& q : pending_) {
        if (!q.decided && !q.stopped) check_at(q, j);
      }
      // Completeness: when no simple path has j steps, every reachable
      // configuration lies within j - 1 steps, and what was checked so far
      // decides every query whose paths lie within that.
      if (j > 0 && !diameter_ && !all_decided()) {
        Pending probe;
        if (check(probe, solver_, path_.simple()) == z3::unsat) {
          diameter_ = j - 1;
          for (auto& q : pending_) {
            if (q.decided || q.stopped) continue;
            if (auto last = last_depth(q); last && q.checked_to > *last) exhausted(q);
          }
        }
      }
      if (all_decided() || j >= options_.depth || interrupted()) break;
    }
  }

  // Every path the query could fail (or succeed) on was checked.
  void exhausted(Pending& q) {
    q.result.diameter = diameter_ ? std::optional<std::uint32_t>(static_cast<std::uint32_t>(*diameter_)) : std::nullopt;
    const std::string within =
        diameter_ ? fmt::format("every reachable configuration lies within {} of the initial one, and ",
                                steps_text(*diameter_))
                  : std::string();
    switch (q.query.kind) {
      case Query::Kind::initial: decide(q, Verdict::holds, "it holds in the initial configuration"); break;
      case Query::Kind::invariant:
        decide(q, Verdict::holds,
               q.query.bound && (!diameter_ || *q.query.bound < *diameter_)
                   ? fmt::format("it holds in every configuration reachable within {}", steps_text(*q.query.bound))
                   : within + "it holds in each");
        break;
      case Query::Kind::reach:
        decide(q, Verdict::violated,
               q.query.bound && (!diameter_ || *q.query.bound < *diameter_)
                   ? fmt::format("no configuration reachable within {} satisfies it", steps_text(*q.query.bound))
                   : within + "none satisfies it");
        break;
      case Query::Kind::response:
        decide(q, Verdict::holds,
               fmt::format("{}every path from each trigger meets the response within {}", within,
                           steps_text(*q.query.bound)));
        break;
    }
  }

  // k-induction with simple paths: an invariant that no path of k + 1
  // distinct well-formed states breaks after holding k times, and that
  // holds within k - 1 steps of the initial configuration, holds everywhere.
  void induction() {
    for (auto& q : pending_) {
      if (q.decided || q.stopped || q.query.kind != Query::Kind::invariant || q.query.bound) continue;
      z3::solver solver(ctx_);
      Path path(enc_, solver, fmt::format("ind{}_", literals_++));
      path.start_anywhere();
      for (std::uint32_t k = 1; k <= q.checked_to && !q.stopped; ++k) {
        const State& before = path.state(k - 1);
        solver.add(good(q, before) || !sane(q, before));
        path.extend();
        const State& now = path.state(k);
        const z3::expr lit = literal("ind");
        solver.add(z3::implies(lit, !good(q, now) && sane(q, now)));
        solver.add(path.simple());
        const auto r = check(q, solver, lit);
        if (r == z3::unsat) {
          q.result.induction_k = k;
          decide(q, Verdict::holds,
                 fmt::format("proved by {}-induction: it holds within {} of the initial configuration, and no path "
                             "of {} distinct configurations where it holds is followed by one where it fails",
                             k, steps_text(k - 1), k));
          break;
        }
      }
    }
  }

  void finish() {
    const Pending& overflow = pending_.back();
    const bool wraps = enc_.counts().bv() && overflow.decided && overflow.result.verdict == Verdict::violated;
    for (auto& q : pending_) {
      if (!q.property) continue;
      if (wraps && q.decided && q.result.verdict == Verdict::holds && q.query.builtin != Query::Builtin::counts_fit &&
          q.query.kind != Query::Kind::reach) {
        q.result.verdict = Verdict::inconclusive;
        q.result.message = fmt::format("{}; but a count wraps in {} (firmware-overflow), and past that the robot's "
                                       "counts are not the model's",
                                       q.result.message, steps_text(overflow.result.evidence->steps.size()));
      }
      if (q.decided) continue;
      q.result.verdict = Verdict::inconclusive;
      if (q.stopped) {
        q.result.message = fmt::format("{} after depth {}", q.result.message, q.checked_to ? q.checked_to - 1 : 0);
        continue;
      }
      const std::string kind = q.query.kind == Query::Kind::reach ? "no path of up to {} reaches it"
                                                                  : "no path of up to {} breaks it";
      q.result.message = fmt::vformat(kind, fmt::make_format_args(steps_text(q.checked_to ? q.checked_to - 1 : 0))) +
                         (q.query.kind == Query::Kind::invariant && !options_.induction
                              ? " (bounded model checking; raise --depth, or try --induction)"
                              : " (bounded model checking; raise --depth)");
    }
  }

  const model::CompiledModel& model_;
  model::Mode mode_;
  Options options_;
  z3::context ctx_;
  Encoding enc_;
  z3::solver solver_;
  Path path_;
  std::vector<Pending> pending_;
  std::optional<std::size_t> diameter_;
  std::uint64_t calls_ = 0;
  std::uint64_t literals_ = 0;
};

}  // namespace

std::optional<Report> check(const model::CompiledModel& model, model::Mode mode,
                            const std::vector<explorer::Property>& properties, const Options& options,
                            model::Diagnostics& diagnostics) {
  try {
    Engine engine(model, mode, options);
    return engine.run(properties, diagnostics);
  } catch (const z3::exception& e) {
    throw InternalError(std::string("Z3: ") + e.msg());
  }
}

}  // namespace xpmc::smt
