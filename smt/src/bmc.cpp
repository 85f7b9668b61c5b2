#include "xpmc/smt/bmc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <fmt/format.h>

#include "encoding.hpp"
#include "xpmc/model/heap.hpp"
#include "formula.hpp"
#include "system.hpp"

namespace xpmc::smt {

using detail::Encoding;
using detail::Query;
using detail::Step;
using detail::Sym;
using detail::Symbolic;
using explorer::Verdict;

std::string_view to_string(Theory theory) noexcept {
  return kTheoryNames.name(theory);
}

std::optional<Theory> parse_theory(std::string_view text) noexcept {
  return kTheoryNames.parse(text);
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

// A path of states on one solver, one more step at a time, from the
// initial state or from any well-formed one; with the constraints that make
// it simple (pairwise distinct states) behind one assumption literal.
class Path {
 public:
  Path(const Symbolic& sys, z3::solver& solver, const std::string& name)
      : sys_(sys), solver_(solver), name_(name), simple_(sys.ctx().bool_const((name + "simple").c_str())) {}

  void start_initial() {
    states_.push_back(sys_.fresh(fmt::format("{}s0_", name_)));
    solver_.add(sys_.initial(states_[0]));
  }
  // From any well-formed state (k-induction).
  void start_anywhere() {
    states_.push_back(sys_.fresh(fmt::format("{}s0_", name_)));
    solver_.add(sys_.well_formed(states_[0]));
  }
  void extend() {
    const std::size_t j = states_.size();
    states_.push_back(sys_.fresh(fmt::format("{}s{}_", name_, j)));
    z3::expr_vector constraints(sys_.ctx());
    steps_.push_back(sys_.step(states_[j - 1], states_[j], fmt::format("{}t{}_", name_, j), constraints));
    for (unsigned i = 0; i < constraints.size(); ++i) solver_.add(constraints[i]);
    // redundant (every reachable state is well formed), but it bounds the counts for the solver
    solver_.add(sys_.well_formed(states_[j]));
    for (std::size_t i = 0; i < j; ++i) solver_.add(z3::implies(simple_, !sys_.equal(states_[i], states_[j])));
  }
  std::size_t depth() const noexcept { return states_.size() - 1; }
  const Sym& state(std::size_t i) const { return states_[i]; }
  const z3::expr& simple() const noexcept { return simple_; }

  Trace decode(const z3::model& m, std::size_t last) const { return sys_.decode(m, states_, steps_, last); }

 private:
  const Symbolic& sys_;
  z3::solver& solver_;
  std::string name_;
  z3::expr simple_;
  std::vector<Sym> states_;
  std::vector<Step> steps_;
};

// What stopped a check short: an interrupt, a wall-clock limit, a
// resource budget, or Z3 itself (`unknown`).
enum class Cut : std::uint8_t { none, interrupt, run_time, property_time, units, memory, unknown };

// Z3 at its max_memory (Options::max_memory): an exception, or an unknown.
bool out_of_memory(const z3::exception& e) { return std::string_view(e.msg()).find("memory") != std::string_view::npos; }

// One property (or the overflow finding, or the diameter probe) under way.
struct Pending {
  const explorer::Property* property = nullptr;  // nullptr: the firmware-overflow finding
  Query query;
  Result result;
  bool decided = false;
  bool stopped = false;  // a limit or unknown: no more checks
  Cut cut = Cut::none;   // why, when stopped
  double spent = 0;              // wall-clock seconds of its checks
  std::uint64_t units = 0;       // Z3 resource units of its checks
  std::uint64_t units_limit = 0; // its budget of them; 0: none
  bool is_probe = false;         // the diameter probe (no property)
  std::uint32_t checked_to = 0;  // depths 0..checked_to - 1 checked without deciding
  // An unbounded response: per depth k, "some trigger at i <= k, and the
  // response missing at i..k" on the path.
  std::vector<z3::expr> avoiding;
  // Its completeness probe, once the diameter D is known: a trigger at a
  // position start <= D (start_at[i]: start == i), then distinct states
  // without the response up to the path's end. When there is none at depth
  // j, every lasso lies within j steps.
  std::vector<z3::expr> start_at;
  std::optional<z3::expr> segment;  // the probe's literal
  std::size_t segment_states = 0;   // path states constrained so far
  std::optional<std::size_t> segment_bound;
};

class Engine {
 public:
  Engine(const Symbolic& sys, const Options& options)
      : sys_(sys), options_(options), ctx_(sys.ctx()), solver_(ctx_),
        path_(sys, solver_, "") {}

  std::optional<Report> run(const std::vector<explorer::Property>& properties, model::Diagnostics& d) {
    const auto started = Clock::now();
    // Bind every property once, on a scratch state, for its diagnostics.
    const Sym scratch = sys_.fresh("bind_");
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
      q.units_limit = options_.rlimit;
      for (const explorer::Expr* e : {q.query.good, q.query.trigger}) {
        if (!e) continue;
        if (!detail::state_formula(sys_, *e, scratch, &d)) bad = true;
      }
      pending_.push_back(std::move(q));
    }
    if (bad) return std::nullopt;
    Pending overflow;
    overflow.query.builtin = Query::Builtin::counts_fit;
    overflow.query.limit = 255;
    overflow.units_limit = options_.rlimit;
    pending_.push_back(std::move(overflow));
    probe_.is_probe = true;
    probe_.units_limit = options_.probe_rlimit;

    path_.start_initial();

    started_ = started;
    run_deadline_ = started + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(std::max(0.0, options_.time_limit)));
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
    report.depth_seconds = depth_seconds_;
    report.solver_calls = calls_;
    report.rlimit_units = units_;
    report.probe_rlimit_units = probe_.units;
    report.seconds = seconds_since(started);
    return report;
  }

 private:
  bool interrupted() const { return options_.interrupt && options_.interrupt->load(); }

  void report_progress(std::uint32_t depth, bool induction) const {
    if (!options_.progress) return;
    Progress p;
    p.depth = depth;
    p.induction = induction;
    for (const auto& q : pending_) {
      if (!q.property) continue;
      ++p.properties;
      if (!q.decided && !q.stopped) ++p.open;
    }
    p.seconds = seconds_since(started_);
    options_.progress(p);
  }

  // The condition on a state that the query wants everywhere (or somewhere).
  z3::expr good(const Pending& q, const Sym& s) const {
    switch (q.query.builtin) {
      case Query::Builtin::not_halted: return !sys_.halted(s);
      case Query::Builtin::not_error: return !sys_.error(s);
      case Query::Builtin::counts_fit: return !sys_.count_above(s, q.query.limit);
      case Query::Builtin::none: break;
    }
    return *detail::state_formula(sys_, *q.query.good, s, nullptr);
  }
  // States past a wrap are the robot's garbage: no query but counts_fit looks there.
  z3::expr sane(const Pending& q, const Sym& s) const {
    return q.query.builtin == Query::Builtin::counts_fit ? ctx_.bool_val(true) : !sys_.wrapped(s);
  }
  z3::expr trigger(const Pending& q, const Sym& s) const {
    return q.query.trigger ? *detail::state_formula(sys_, *q.query.trigger, s, nullptr) : ctx_.bool_val(true);
  }

  // Z3's count of the resource units spent in this context so far: a
  // measure of work that, unlike time, is the same on every run.
  static std::uint64_t units_spent(z3::solver& solver) {
    const z3::stats st = solver.statistics();
    for (unsigned i = 0; i < st.size(); ++i) {
      if (st.key(i) != "rlimit count") continue;
      return st.is_uint(i) ? st.uint_value(i) : static_cast<std::uint64_t>(st.double_value(i));
    }
    return 0;
  }

  std::string run_time_text() const {
    return fmt::format("the time limit of {} s (--time-limit) ran out", options_.time_limit);
  }
  std::string property_time_text() const {
    return fmt::format("the time limit of {} s per property (--query-time-limit) ran out", options_.query_time_limit);
  }
  std::string units_text(const Pending& q) const {
    return q.is_probe ? fmt::format("the diameter probe's resource limit of {} Z3 units (--probe-rlimit) ran out",
                                    q.units_limit)
                      : fmt::format("the resource limit of {} Z3 units per property (--rlimit) ran out", q.units_limit);
  }

  void stop(Pending& q, Cut cut, std::string message) {
    q.stopped = true;
    q.cut = cut;
    q.result.message = std::move(message);
    q.result.cut_by_clock = cut == Cut::interrupt || cut == Cut::run_time || cut == Cut::property_time;
  }

  // Runs one check under `assumption` for `q`. What it may use is decided
  // by deterministic limits: a fixed seed, and Z3 resource units (q's
  // budget). Wall-clock limits (the run's, q's) and an interrupt only stop
  // it, from a watcher thread, and q then says which one did.
  z3::check_result check(Pending& q, z3::solver& solver, const z3::expr& assumption) {
    if (interrupted()) {
      stop(q, Cut::interrupt, "interrupted");
      return z3::unknown;
    }
    const auto now = Clock::now();
    std::optional<Clock::time_point> deadline;
    Cut deadline_cut = Cut::none;
    if (options_.time_limit > 0) {
      deadline = run_deadline_;
      deadline_cut = Cut::run_time;
    }
    if (!q.is_probe && options_.query_time_limit > 0) {
      const auto own = now + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(std::max(0.0, options_.query_time_limit - q.spent)));
      if (!deadline || own < *deadline) {
        deadline = own;
        deadline_cut = Cut::property_time;
      }
    }
    if (deadline && now >= *deadline) {
      stop(q, deadline_cut, deadline_cut == Cut::run_time ? run_time_text() : property_time_text());
      return z3::unknown;
    }
    if (q.units_limit > 0 && q.units >= q.units_limit) {
      stop(q, Cut::units, units_text(q));
      return z3::unknown;
    }
    z3::params params(ctx_);
    params.set("random_seed", kSeed);
    // rlimit is relative to the units spent before the check, and 32 bits wide
    const std::uint64_t left = q.units_limit > 0 ? q.units_limit - q.units : 0;
    params.set("rlimit", static_cast<unsigned>(std::min<std::uint64_t>(left, std::numeric_limits<unsigned>::max())));
    if (options_.max_memory != 0) {  // MiB, at least 1
      params.set("max_memory", static_cast<unsigned>(std::clamp<std::size_t>(options_.max_memory >> 20, 1, 1u << 30)));
    }
    solver.set(params);
    z3::expr_vector assumptions(ctx_);
    assumptions.push_back(assumption);
    // the watcher stops the call under way at an interrupt or a deadline
    std::atomic<bool> done{false};
    std::atomic<Cut> fired{Cut::none};
    std::thread watcher;
    if (options_.interrupt || deadline) {
      watcher = std::thread([&] {
        while (!done.load()) {
          Cut cut = Cut::none;
          if (options_.interrupt && options_.interrupt->load()) cut = Cut::interrupt;
          else if (deadline && Clock::now() >= *deadline) cut = deadline_cut;
          if (cut != Cut::none) {
            fired.store(cut);
            ctx_.interrupt();
            return;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      });
    }
    struct JoinWatcher {  // also when the check throws (Z3 out of memory, say)
      std::atomic<bool>& done;
      std::thread& watcher;
      ~JoinWatcher() {
        done.store(true);
        if (watcher.joinable()) watcher.join();
      }
    };
    std::optional<JoinWatcher> join_watcher;
    join_watcher.emplace(JoinWatcher{done, watcher});
    const std::uint64_t units_before = units_spent(solver);
    const auto t0 = Clock::now();
    z3::check_result r = z3::unknown;
    std::string memory_out;  // Z3's own limit (max_memory) reached: it throws instead of answering
    try {
      r = solver.check(assumptions);
    } catch (const z3::exception& e) {
      if (!out_of_memory(e)) throw;
      memory_out = e.msg();
    }
    const double dt = seconds_since(t0);
    join_watcher.reset();
    const std::uint64_t used = units_spent(solver) - units_before;
    ++calls_;
    units_ += used;
    q.units += used;
    q.result.rlimit_units += used;
    q.spent += dt;
    q.result.seconds += dt;
    if (r == z3::unknown) {
      const Cut cut = fired.load();
      const std::string reason = memory_out.empty() ? std::string(solver.reason_unknown()) : memory_out;
      switch (cut) {
        case Cut::interrupt: stop(q, cut, "interrupted"); break;
        case Cut::run_time: stop(q, cut, run_time_text()); break;
        case Cut::property_time: stop(q, cut, property_time_text()); break;
        default:
          if (q.units_limit > 0 && q.units >= q.units_limit) {
            stop(q, Cut::units, units_text(q));
          } else if (options_.max_memory != 0 && reason.find("memory") != std::string::npos) {
            stop(q, Cut::memory,
                 fmt::format("the --max-memory limit was reached in Z3 ({} MiB left for it: {})",
                             options_.max_memory >> 20, reason));
          } else {
            stop(q, Cut::unknown, fmt::format("Z3 could not decide ({})", reason));
          }
          break;
      }
    }
    return r;
  }

  z3::expr literal(const std::string& name) { return ctx_.bool_const(fmt::format("{}_{}", name, literals_++).c_str()); }

  // The condition whose satisfaction at depth j decides `q`, if any.
  std::optional<z3::expr> target(const Pending& q, std::size_t j) const {
    const Sym& s = path_.state(j);
    switch (q.query.kind) {
      case Query::Kind::initial:
        if (j != 0) return std::nullopt;
        return !good(q, s);
      case Query::Kind::invariant:
        if (q.query.bound && j > *q.query.bound) return std::nullopt;
        if (q.query.builtin == Query::Builtin::counts_fit && j < first_count_depth(q.query.limit)) return std::nullopt;
        return !good(q, s) && sane(q, s);
      case Query::Kind::reach:
        if (q.query.bound && j > *q.query.bound) return std::nullopt;
        return good(q, s) && sane(q, s);
      case Query::Kind::response: {
        if (!q.query.bound) {
          // a lasso: the response avoided since a trigger, back at a configuration
          // passed since then (a terminal one repeats itself)
          if (j == 0) return std::nullopt;
          z3::expr back = ctx_.bool_val(false);
          for (std::size_t l = 0; l < j; ++l) back = back || (q.avoiding[l] && sys_.equal(path_.state(l), s));
          return q.avoiding[j] && back;
        }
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

  // The first depth at which some count can pass `limit` (a wrap in
  // bit-vectors: pass 255): before it the check cannot fail.
  std::size_t first_count_depth(std::uint64_t limit) const {
    if (sys_.counts().bv()) limit = std::min<std::uint64_t>(limit, 255);
    if (sys_.max_initial_count() > limit) return 0;
    if (sys_.max_growth() == 0) return std::numeric_limits<std::size_t>::max();
    const std::uint64_t gap = limit + 1 - sys_.max_initial_count();
    return static_cast<std::size_t>((gap + sys_.max_growth() - 1) / sys_.max_growth());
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
        if (!q.query.bound) return q.segment_bound;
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
    sys_.replay(t);
    return t;
  }

  void found(Pending& q, std::size_t j) {
    const z3::model m = solver_.get_model();
    q.result.evidence = evidence(m, j);
    q.result.depth = static_cast<std::uint32_t>(j);
    const auto n = q.result.evidence->length();
    switch (q.query.kind) {
      case Query::Kind::initial:
        decide(q, Verdict::violated, "it fails in the initial configuration");
        q.result.evidence_what = "the initial configuration";
        break;
      case Query::Kind::invariant: {
        const char* what = q.query.builtin == Query::Builtin::not_halted ? "a halted configuration (no agent can act)"
                           : q.query.builtin == Query::Builtin::not_error ? "an error configuration"
                           : q.query.builtin == Query::Builtin::counts_fit
                               ? (sys_.counts().bv() ? "a configuration whose count passed the limit or wrapped"
                                                     : "a configuration with a count past the limit")
                               : "a configuration where it fails";
        decide(q, Verdict::violated, fmt::format("{} is reachable in {}", what, steps_text(n)));
        q.result.evidence_what = fmt::format("a shortest path to {}", what);
        if (q.result.evidence->wrap_inside_step) {
          // no configuration shows it: say where the count wrapped
          q.result.message = fmt::format("{}: the firmware's uint8_t count wraps, though no configuration between "
                                         "steps shows it past 255",
                                         q.result.evidence->wrap);
          q.result.evidence_what = "a shortest path to a step inside which a count passes 255";
        }
        if (!q.property) q.result.message = overflow_message(*q.result.evidence);
        break;
      }
      case Query::Kind::reach:
        decide(q, Verdict::holds, fmt::format("a configuration where it holds is reachable in {}", steps_text(n)));
        q.result.evidence_what = "a shortest path to a configuration where it holds";
        break;
      case Query::Kind::response:
        if (!q.query.bound) {
          const Trace& t = *q.result.evidence;
          if (t.terminal) {
            decide(q, Verdict::violated,
                   fmt::format("a path meets the trigger and then ends in a terminal configuration without the "
                               "response, {} from the initial one",
                               steps_text(n)));
          } else {
            decide(q, Verdict::violated,
                   fmt::format("a path meets the trigger and then avoids the response for ever: after {} it is back "
                               "at a configuration it passed since the trigger",
                               steps_text(n)));
          }
          q.result.evidence_what = "a path on which the response never comes (a lasso: its last configuration "
                                   "repeats an earlier one, or is terminal)";
          break;
        }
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
    if (t.wrap_inside_step) return fmt::format("{}: the Kilobot firmware's uint8_t count would wrap", t.wrap);
    const std::string where = sys_.count_past_255(t);
    if (!where.empty()) {
      return fmt::format("{} in {}: the Kilobot firmware's uint8_t count would wrap", where, steps_text(t.length()));
    }
    return fmt::format("a count passes 255 within step {}: the Kilobot firmware's uint8_t count wraps",
                       t.length());
  }

  // Every property decided or stopped (the overflow finding is looked for
  // only as deep as the properties take the path).
  bool all_decided() const {
    for (const auto& q : pending_) {
      if (q.property && !q.decided && !q.stopped) return false;
    }
    return true;
  }

  // Checks `q` at depth j of the path.
  void check_at(Pending& q, std::size_t j) {
    if (q.query.kind == Query::Kind::response && !q.query.bound) {
      while (q.avoiding.size() <= j) {
        const std::size_t k = q.avoiding.size();
        const Sym& s = path_.state(k);
        const z3::expr starts = q.query.from_initial ? ctx_.bool_val(k == 0) : trigger(q, s);
        const z3::expr before = k == 0 ? ctx_.bool_val(false) : q.avoiding[k - 1];
        q.avoiding.push_back(!good(q, s) && sane(q, s) && (starts || before));
      }
    }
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
    if (q.query.kind == Query::Kind::response && !q.query.bound && diameter_ && !q.segment_bound) {
      segment_probe(q, j);
    }
    if (auto last = last_depth(q); last && j >= *last) exhausted(q);
  }

  // Whether some trigger within the diameter starts a run of j - start
  // distinct states without the response (see Pending::segment); none: the
  // lasso search to depth j was complete.
  void segment_probe(Pending& q, std::size_t j) {
    const std::size_t d = *diameter_;
    if (!q.segment) {
      q.segment = literal("seg");
      z3::expr_vector one(ctx_);
      for (std::size_t i = 0; i <= d; ++i) {
        q.start_at.push_back(literal("start"));
        one.push_back(q.start_at.back());
      }
      solver_.add(z3::implies(*q.segment, z3::mk_or(one)));
      for (std::size_t a = 0; a <= d; ++a) {
        for (std::size_t b = a + 1; b <= d; ++b) solver_.add(!q.start_at[a] || !q.start_at[b]);
      }
    }
    const auto started_by = [&](std::size_t k) {  // start <= k
      z3::expr e = ctx_.bool_val(false);
      for (std::size_t i = 0; i <= std::min(k, d); ++i) e = e || q.start_at[i];
      return e;
    };
    for (; q.segment_states <= j; ++q.segment_states) {
      const std::size_t k = q.segment_states;
      const Sym& s = path_.state(k);
      if (k <= d) {
        solver_.add(z3::implies(q.start_at[k], q.query.from_initial ? ctx_.bool_val(k == 0) : trigger(q, s)));
      }
      solver_.add(z3::implies(*q.segment && started_by(k), !good(q, s) && sane(q, s)));
      for (std::size_t a = 0; a < k; ++a) {
        solver_.add(z3::implies(*q.segment && started_by(a), !sys_.equal(path_.state(a), s)));
      }
    }
    const z3::expr lit = literal("segj");
    solver_.add(z3::implies(lit, *q.segment && started_by(j)));
    // q's own work, on q's budget
    if (check(q, solver_, lit) == z3::unsat) q.segment_bound = j;
  }

  void bmc() {
    for (std::size_t j = 0;; ++j) {
      if (j > 0) path_.extend();
      for (auto& q : pending_) {
        if (!q.decided && !q.stopped) check_at(q, j);
      }
      // Completeness: when no simple path has j steps, every reachable
      // configuration lies within j - 1 steps, and what was checked so far
      // decides every query whose paths lie within that. The probe has a
      // budget of its own (Options::probe_rlimit), in resource units, so
      // that whether it is tried at a depth, and what it finds, is the same
      // on every run; on a model with a long simple path it costs little.
      if (j > 0 && !diameter_ && !all_decided() && !probe_.stopped) {
        const auto r = check(probe_, solver_, path_.simple());
        probe_depth_ = j;
        if (r == z3::unsat) {
          diameter_ = j - 1;
          for (auto& q : pending_) {
            if (q.decided || q.stopped) continue;
            if (auto last = last_depth(q); last && q.checked_to > *last) exhausted(q);
          }
        } else if (r == z3::unknown && probe_.result.cut_by_clock) {
          // what the probe would have decided is left open by the clock: say so
          for (auto& q : pending_) {
            if (!q.decided && !q.stopped) stop(q, probe_.cut, probe_.result.message + " (in the diameter probe)");
          }
        }
      }
      depth_seconds_.push_back(seconds_since(started_));
      report_progress(static_cast<std::uint32_t>(j), false);
      if (all_decided() || j >= options_.depth) break;
      // a cut by the clock or Ctrl-C between checks: what is open says so
      const bool late = options_.time_limit > 0 && Clock::now() >= run_deadline_;
      if (interrupted() || late) {
        for (auto& q : pending_) {
          if (!q.decided && !q.stopped) {
            stop(q, late ? Cut::run_time : Cut::interrupt, late ? run_time_text() : std::string("interrupted"));
          }
        }
        break;
      }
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
               q.query.bound ? fmt::format("{}every path from each trigger meets the response within {}", within,
                                           steps_text(*q.query.bound))
                             : within + "no path from a trigger avoids the response until it returns to a "
                                        "configuration or ends: every path meets it");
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
      Path path(sys_, solver, fmt::format("ind{}_", literals_++));
      path.start_anywhere();
      for (std::uint32_t k = 1; k <= q.checked_to && !q.stopped; ++k) {
        const Sym& before = path.state(k - 1);
        solver.add(good(q, before) || !sane(q, before));
        path.extend();
        const Sym& now = path.state(k);
        const z3::expr lit = literal("ind");
        solver.add(z3::implies(lit, !good(q, now) && sane(q, now)));
        solver.add(path.simple());
        const auto r = check(q, solver, lit);
        report_progress(k, true);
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
    const bool wraps = sys_.counts().bv() && overflow.decided && overflow.result.verdict == Verdict::violated;
    for (auto& q : pending_) {
      if (!q.property) continue;
      if (wraps && q.decided && q.result.verdict == Verdict::holds && q.query.builtin != Query::Builtin::counts_fit &&
          q.query.kind != Query::Kind::reach) {
        q.result.verdict = Verdict::inconclusive;
        q.result.message = fmt::format("{}; but a count wraps in {} (firmware-overflow), and past that the robot's "
                                       "counts are not the model's",
                                       q.result.message, steps_text(overflow.result.evidence->length()));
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
      if (!diameter_ && probe_.cut == Cut::units) {
        q.result.message += fmt::format("; {} at depth {}, so the diameter is not known", probe_.result.message,
                                        probe_depth_);
      }
    }
  }

  const Symbolic& sys_;
  Options options_;
  z3::context& ctx_;
  z3::solver solver_;
  Path path_;
  std::vector<Pending> pending_;
  std::optional<std::size_t> diameter_;
  Pending probe_;  // the diameter probe
  std::size_t probe_depth_ = 0;  // the depth it last ran at
  Clock::time_point started_, run_deadline_;
  std::vector<double> depth_seconds_;
  std::uint64_t calls_ = 0;
  std::uint64_t units_ = 0;
  std::uint64_t literals_ = 0;
};

}  // namespace

std::optional<Report> check(const model::CompiledModel& model, model::Mode mode,
                            const std::vector<explorer::Property>& properties, const Options& options,
                            model::Diagnostics& diagnostics) {
  try {
    z3::context ctx;
    const Encoding enc(ctx, model, mode, options.theory, options.break_error_check_for_tests);
    const detail::ColonySymbolic sys(enc);
    Engine engine(sys, options);
    return engine.run(properties, diagnostics);
  } catch (const z3::exception& e) {
    // Z3 out of its max_memory outside a check (encoding): the run stops
    // at the limit (exit 3, json_errors.hpp), it is no internal error
    if (options.max_memory != 0 && out_of_memory(e)) throw model::heap::LimitReached();
    throw InternalError(std::string("Z3: ") + e.msg());
  }
}

std::optional<std::string> robot_unsupported(const kilobot::RobotLoop& loop, Theory theory) {
  return detail::robot_unsupported(loop, theory);
}

namespace {
// The encoding of a robot's colony with what its loop may bring; none for an FSM.
std::unique_ptr<Encoding> robot_encoding(z3::context& ctx, const kilobot::RobotLoop& loop, model::Mode mode,
                                         Theory theory, bool broken) {
  if (loop.is_fsm()) return nullptr;
  return std::make_unique<Encoding>(ctx, loop.model(), mode, theory, broken, detail::loop_arrivals(loop));
}
}  // namespace

std::optional<Report> check_robot(kilobot::RobotLoop& loop, model::Mode mode,
                                  const std::vector<explorer::Property>& properties, const Options& options,
                                  model::Diagnostics& diagnostics) {
  if (auto why = detail::robot_unsupported(loop, options.theory)) throw std::invalid_argument(*why);
  try {
    z3::context ctx;
    const auto enc = robot_encoding(ctx, loop, mode, options.theory, options.break_error_check_for_tests);
    const detail::RobotSymbolic sys(ctx, options.theory, enc.get(), loop);
    Engine engine(sys, options);
    return engine.run(properties, diagnostics);
  } catch (const z3::exception& e) {
    // Z3 out of its max_memory outside a check (encoding): the run stops
    // at the limit (exit 3, json_errors.hpp), it is no internal error
    if (options.max_memory != 0 && out_of_memory(e)) throw model::heap::LimitReached();
    throw InternalError(std::string("Z3: ") + e.msg());
  }
}

std::optional<std::string> swarm_unsupported(const kilobot::SwarmLoop& swarm, Theory theory) {
  return detail::swarm_unsupported(swarm, theory);
}

namespace {
// The encodings of a swarm's followers, each with what its links may bring.
std::vector<std::unique_ptr<Encoding>> follower_encodings(z3::context& ctx, const kilobot::SwarmLoop& swarm,
                                                          model::Mode mode, Theory theory, bool broken) {
  std::vector<std::unique_ptr<Encoding>> out;
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
    if (swarm.loop(k).is_fsm()) {
      out.push_back(nullptr);
      continue;
    }
    out.push_back(std::make_unique<Encoding>(ctx, swarm.loop(k).model(), mode, theory, broken,
                                             detail::swarm_arrivals(swarm, k)));
  }
  return out;
}
std::vector<const Encoding*> pointers(const std::vector<std::unique_ptr<Encoding>>& encodings) {
  std::vector<const Encoding*> out;
  for (const auto& e : encodings) out.push_back(e.get());
  return out;
}
}  // namespace

std::optional<Report> check_swarm(kilobot::SwarmLoop& swarm, model::Mode mode,
                                  const std::vector<explorer::Property>& properties, const Options& options,
                                  model::Diagnostics& diagnostics) {
  if (auto why = detail::swarm_unsupported(swarm, options.theory)) throw std::invalid_argument(*why);
  if (swarm.follower_count() == 0) throw std::invalid_argument("the swarm has no follower");
  try {
    z3::context ctx;
    const auto encodings = follower_encodings(ctx, swarm, mode, options.theory, options.break_error_check_for_tests);
    const detail::SwarmSymbolic sys(ctx, options.theory, pointers(encodings), swarm);
    Engine engine(sys, options);
    return engine.run(properties, diagnostics);
  } catch (const z3::exception& e) {
    // Z3 out of its max_memory outside a check (encoding): the run stops
    // at the limit (exit 3, json_errors.hpp), it is no internal error
    if (options.max_memory != 0 && out_of_memory(e)) throw model::heap::LimitReached();
    throw InternalError(std::string("Z3: ") + e.msg());
  }
}

struct LoopUnrolling::Impl {
  z3::context ctx;
  std::vector<std::unique_ptr<Encoding>> encodings;
  std::unique_ptr<detail::Symbolic> sys;
  z3::solver solver;
  std::optional<detail::Sym> from, to;
  std::unique_ptr<z3::expr> real;
  explicit Impl() : solver(ctx) {}
  void prepare() {
    from.emplace(sys->fresh("f_"));
    to.emplace(sys->fresh("g_"));
    z3::expr_vector c(ctx);
    const detail::Step st = sys->step(*from, *to, "u_", c);
    for (unsigned i = 0; i < c.size(); ++i) solver.add(c[i]);
    real = std::make_unique<z3::expr>(st.real);
  }
};

LoopUnrolling::LoopUnrolling(kilobot::RobotLoop& loop, model::Mode mode, Theory theory)
    : impl_(std::make_unique<Impl>()) {
  if (auto why = detail::robot_unsupported(loop, theory)) throw std::invalid_argument(*why);
  impl_->encodings.push_back(robot_encoding(impl_->ctx, loop, mode, theory, false));
  impl_->sys = std::make_unique<detail::RobotSymbolic>(impl_->ctx, theory, impl_->encodings[0].get(), loop);
  impl_->prepare();
}

LoopUnrolling::LoopUnrolling(kilobot::SwarmLoop& swarm, model::Mode mode, Theory theory)
    : impl_(std::make_unique<Impl>()) {
  if (auto why = detail::swarm_unsupported(swarm, theory)) throw std::invalid_argument(*why);
  impl_->encodings = follower_encodings(impl_->ctx, swarm, mode, theory, false);
  impl_->sys = std::make_unique<detail::SwarmSymbolic>(impl_->ctx, theory, pointers(impl_->encodings), swarm);
  impl_->prepare();
}

LoopUnrolling::~LoopUnrolling() = default;

std::optional<std::vector<std::vector<std::uint32_t>>> LoopUnrolling::successors(
    const std::vector<std::uint32_t>& from, std::size_t limit) {
  Impl& u = *impl_;
  try {
    u.solver.push();
    u.solver.add(u.sys->is_words(*u.from, from));
    u.solver.add(*u.real);
    std::vector<std::vector<std::uint32_t>> out;
    bool over = false;
    while (u.solver.check() == z3::sat) {
      if (out.size() == limit) {
        over = true;
        break;
      }
      const z3::model m = u.solver.get_model();
      out.push_back(u.sys->words(m, *u.to));
      z3::expr_vector differs(u.ctx);
      for (const auto& v : u.to->vars) differs.push_back(v != m.eval(v, true));
      u.solver.add(z3::mk_or(differs));
    }
    u.solver.pop();
    if (over) return std::nullopt;
    return out;
  } catch (const z3::exception& e) {
    throw InternalError(std::string("Z3: ") + e.msg());
  }
}

std::optional<bool> LoopUnrolling::quiet(const std::vector<std::uint32_t>& from) {
  Impl& u = *impl_;
  explorer::Expr atom;
  atom.op = explorer::Op::name;
  atom.text = "quiet";
  const auto q = u.sys->atom(atom, *u.from, nullptr);
  if (!q) throw std::logic_error("quiet: no such atom");
  u.solver.push();
  u.solver.add(u.sys->is_words(*u.from, from));
  u.solver.add(*q > u.sys->counts().term_lit(0));
  const auto r = u.solver.check();
  u.solver.pop();
  if (r == z3::unknown) return std::nullopt;
  return r == z3::sat;
}

bool LoopUnrolling::terminal(const std::vector<std::uint32_t>& from) {
  Impl& u = *impl_;
  u.solver.push();
  u.solver.add(u.sys->is_words(*u.from, from));
  u.solver.add(u.sys->terminal(*u.from));
  const bool out = u.solver.check() == z3::sat;
  u.solver.pop();
  return out;
}

}  // namespace xpmc::smt
