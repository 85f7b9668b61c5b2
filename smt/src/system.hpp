// What bounded model checking and k-induction run on: a symbolic transition
// system whose states are Z3 expressions. The bare colony or P swarm is one
// (its configurations); a robot running the colony in its Kilobot control
// loop is another (the configuration and the loop's words: LED, motion,
// halted, what arrived, what is sent, the scenario's memory).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <z3++.h>

#include "encoding.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::smt::detail {

struct Sym {
  State colony;                  // the colony's configuration (a robot running an FSM: none)
  std::vector<z3::expr> own;     // a robot running an FSM: its state and latched event plus one (count sort)
  std::vector<z3::expr> extra;   // a robot: its loop's words past the controller's, in RobotLoop's layout (count sort)
  z3::expr stopped;              // a robot: the colony halted, the robot stopped for good
  std::vector<Sym> parts;        // a swarm of robots: each follower's state (extra: the links' words)
  std::vector<z3::expr> vars;    // every variable of the state
  explicit Sym(z3::context& ctx) : colony(ctx), stopped(ctx.bool_val(false)) {}
};

/// What one step decided, for the decoder.
struct Step {
  StepVars colony;
  z3::expr real;  // a step, not a terminal state repeating
  explicit Step(z3::context& ctx) : colony(ctx), real(ctx.bool_val(false)) {}
};

class Symbolic {
 public:
  Symbolic(z3::context& ctx, Theory theory) : ctx_(ctx), counts_(ctx, theory) {}
  virtual ~Symbolic() = default;
  z3::context& ctx() const noexcept { return ctx_; }
  const Counts& counts() const noexcept { return counts_; }

  virtual Sym fresh(const std::string& prefix) const = 0;
  virtual z3::expr initial(const Sym& s) const = 0;
  /// What every reachable state satisfies (k-induction starts from such states).
  virtual z3::expr well_formed(const Sym& s) const = 0;
  /// No successor: halted (the `halted` atom), and terminal (halted, error
  /// or wrapped), which repeats forever.
  virtual z3::expr halted(const Sym& s) const = 0;
  virtual z3::expr terminal(const Sym& s) const = 0;
  virtual z3::expr error(const Sym& s) const { return s.colony.error; }
  virtual z3::expr wrapped(const Sym& s) const { return s.colony.wrapped; }
  /// Some environment count is above `limit` (a system without counts: never).
  virtual z3::expr count_above(const Sym&, std::uint64_t) const { return ctx_.bool_val(false); }
  /// A bound on how fast counts grow (Encoding::max_growth), and the
  /// largest count at the start: no count passes L within fewer steps.
  virtual std::uint64_t max_growth() const { return 0; }
  virtual std::uint64_t max_initial_count() const { return 0; }
  /// Where the last state of `t` holds a count past 255 ("the count of x
  /// in the env of colony c reaches 256"), or empty.
  virtual std::string count_past_255(const Trace&) const { return {}; }
  z3::expr equal(const Sym& a, const Sym& b) const;

  virtual Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const = 0;

  /// A robot or a swarm: `s` is the loop's state `words`, and the words of
  /// `s` in a model (for the cross-checks of LoopUnrolling).
  virtual z3::expr is_words(const Sym& s, const std::vector<std::uint32_t>& words) const;
  virtual std::vector<std::uint32_t> words(const z3::model& m, const Sym& s) const;

  /// An atom (a count or a name) that is not one of the checker's own
  /// names; nothing (reported when `d` is given) when it does not resolve.
  virtual std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const = 0;
  /// The value of a symbol beside an enumerated observable (`led == red`).
  virtual std::optional<std::int64_t> symbol(const explorer::Expr&, std::string_view) const { return std::nullopt; }

  /// The path s[0..last] of a model as a trace (before replay), cut where a
  /// terminal state starts repeating.
  virtual Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                       std::size_t last) const = 0;
  /// Replays a decoded trace through the model's own step relation; throws
  /// InternalError when it does not replay.
  virtual void replay(Trace& trace) const = 0;

 protected:
  /// A robot's or a swarm's path as loop states (Trace::robot_states).
  Trace decode_words(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                     std::size_t last) const;

 private:
  z3::context& ctx_;
  Counts counts_;
};

class ColonySymbolic final : public Symbolic {
 public:
  explicit ColonySymbolic(const Encoding& enc) : Symbolic(enc.ctx(), enc.counts().theory()), enc_(enc) {}
  Sym fresh(const std::string& prefix) const override;
  z3::expr initial(const Sym& s) const override { return enc_.is(s.colony, enc_.model().initial()); }
  z3::expr well_formed(const Sym& s) const override { return enc_.well_formed(s.colony); }
  z3::expr halted(const Sym& s) const override { return enc_.halted(s.colony); }
  z3::expr terminal(const Sym& s) const override { return enc_.terminal(s.colony); }
  z3::expr count_above(const Sym& s, std::uint64_t limit) const override { return enc_.count_above(s.colony, limit); }
  std::uint64_t max_growth() const override { return enc_.max_growth(); }
  std::uint64_t max_initial_count() const override { return enc_.max_initial_count(); }
  std::string count_past_255(const Trace& t) const override;
  Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const override;
  std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const override;
  Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
               std::size_t last) const override;
  void replay(Trace& trace) const override;

 private:
  const Encoding& enc_;
};

/// A robot running its controller in its control loop (semantics.md
/// section 7): a colony (`enc`, built with loop_arrivals or swarm_arrivals)
/// or an FSM (no encoding: semantics.md section 8, docs/fsm.md). Inputs are
/// free within the scenario (message sets, sensor answers, a fixed
/// sequence, a rate limit, a slow environment), or what a swarm's links
/// bring.
class RobotSymbolic final : public Symbolic {
 public:
  /// What a swarm's links bring into the robot in one tick: per object of
  /// its controller, how many messages carrying it count (count sort), and
  /// whether anything arrived at all.
  struct Incoming {
    std::vector<z3::expr> added;
    z3::expr any;
    std::optional<z3::expr> calm;  // a slow environment: the robot is quiet (computed once by the swarm)
  };
  /// `enc` is null exactly when the loop runs an FSM.
  RobotSymbolic(z3::context& ctx, Theory theory, const Encoding* enc, kilobot::RobotLoop& loop);
  const kilobot::RobotLoop& loop() const noexcept { return loop_; }
  Sym fresh(const std::string& prefix) const override;
  z3::expr initial(const Sym& s) const override;
  z3::expr well_formed(const Sym& s) const override;
  z3::expr halted(const Sym& s) const override { return s.stopped && !s.colony.error && !s.colony.wrapped; }
  z3::expr terminal(const Sym& s) const override { return s.stopped || s.colony.error || s.colony.wrapped; }
  z3::expr count_above(const Sym& s, std::uint64_t limit) const override;
  std::uint64_t max_growth() const override { return enc_ ? enc_->max_growth() : 0; }
  std::uint64_t max_initial_count() const override { return enc_ ? enc_->max_initial_count() : 0; }
  std::string count_past_255(const Trace& t) const override;
  Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const override {
    return tick(from, to, prefix, constraints, !terminal(from), nullptr);
  }
  /// One tick when `real` (else `to` repeats `from`): with the scenario's
  /// free messages, or with what a swarm's links bring (`incoming`).
  Step tick(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints,
            const z3::expr& real, const Incoming* incoming, bool quiet_check = false) const;
  /// RobotLoop::quiet: a tick without messages, with any answers, changes
  /// nothing the robot has or shows, whatever the controller chooses. A
  /// universal formula over the tick's variables (a stopped robot is quiet,
  /// one in error is not).
  z3::expr quiet(const Sym& s) const;
  /// The rate limit's window allows messages now (a slow environment also
  /// wants the robot quiet: see quiet()).
  z3::expr window_allows(const Sym& s) const;
  z3::expr is_words(const Sym& s, const std::vector<std::uint32_t>& words) const override;
  std::vector<std::uint32_t> words(const z3::model& m, const Sym& s) const override;
  std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const override;
  std::optional<std::int64_t> symbol(const explorer::Expr& term, std::string_view name) const override;
  Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
               std::size_t last) const override {
    return decode_words(m, states, steps, last);
  }
  void replay(Trace& trace) const override;

 private:
  // The tick's inputs: per receivable object whether it arrived, whether
  // anything did, and per answerable request whether it is held and its
  // answer (an index among its responses).
  struct Inputs {
    std::vector<z3::expr> rx;
    z3::expr any;
    std::vector<z3::expr> held, answer;
  };
  // What the controller does with them: the loop's outputs after the tick.
  struct Outputs {
    z3::expr led, motion, stopped;
    std::vector<z3::expr> sent;
  };
  z3::expr answer_is(const Inputs& in, std::size_t answerable, model::ObjectId response) const;
  Outputs colony_tick(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints,
                      const z3::expr& real, const Incoming* incoming, const Inputs& in, Step& st) const;
  Outputs fsm_tick(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints,
                   const z3::expr& real, const Inputs& in) const;
  std::uint32_t extra_index(std::uint32_t word) const { return word - loop_.controller_words(); }
  z3::expr bit(const z3::expr& b) const { return z3::ite(b, counts().lit(1), counts().lit(0)); }
  const Encoding* enc_;
  kilobot::RobotLoop& loop_;
  mutable std::uint64_t quiet_checks_ = 0;  // names the variables of each quiet formula
};

/// A swarm of robots in their loops (kilobot::SwarmLoop): each follower a
/// RobotSymbolic on its own encoding, the links' words (up, the last
/// message heard), leaders as constants. One step is one tick of the whole
/// swarm; it is terminal when every follower has stopped or one is in
/// error (or wrapped).
class SwarmSymbolic final : public Symbolic {
 public:
  /// `encodings[k]` is follower k's, built with swarm_arrivals(swarm, k)
  /// (null for a follower running an FSM).
  SwarmSymbolic(z3::context& ctx, Theory theory, const std::vector<const Encoding*>& encodings,
                kilobot::SwarmLoop& swarm);
  Sym fresh(const std::string& prefix) const override;
  z3::expr initial(const Sym& s) const override;
  z3::expr well_formed(const Sym& s) const override;
  z3::expr halted(const Sym& s) const override;
  z3::expr terminal(const Sym& s) const override;
  z3::expr error(const Sym& s) const override;
  z3::expr wrapped(const Sym& s) const override;
  z3::expr count_above(const Sym& s, std::uint64_t limit) const override;
  std::uint64_t max_growth() const override;
  std::uint64_t max_initial_count() const override;
  std::string count_past_255(const Trace& t) const override;
  Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const override;
  z3::expr is_words(const Sym& s, const std::vector<std::uint32_t>& words) const override;
  std::vector<std::uint32_t> words(const z3::model& m, const Sym& s) const override;
  std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const override;
  std::optional<std::int64_t> symbol(const explorer::Expr& term, std::string_view name) const override;
  Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
               std::size_t last) const override {
    return decode_words(m, states, steps, last);
  }
  void replay(Trace& trace) const override;

 private:
  // `robot[i].rest`: the robot and the rest, or nothing (reported to `d`).
  struct Named {
    std::size_t robot;
    std::string rest;
  };
  std::optional<Named> named(const explorer::Expr& e, model::Diagnostics* d) const;
  // What link l carries now, in the receiver's objects: per object, when.
  std::vector<std::pair<model::ObjectId, z3::expr>> carried(const Sym& s, std::size_t link) const;
  z3::expr code(const Sym& s, std::size_t link) const;  // the message's bitmask over the sender's sendable objects
  z3::expr moves(const Sym& s, std::size_t robot) const;

  kilobot::SwarmLoop& swarm_;
  std::vector<RobotSymbolic> parts_;
};

/// Where a count passes 255 in the middle of one step of `model` that
/// executes `choice` from the configuration `start`, as model::Stepper
/// executes it: agent by agent, each rule taking its right side from its
/// environment and then putting its left side there; a step that errs
/// (`error`, else nothing) stops at the rule that fails. "the count of x in
/// the env of colony c reaches 256"; empty when no count passes 255, even
/// for a moment.
std::string count_past_in_step(const model::CompiledModel& model, std::vector<std::uint32_t> start,
                               std::span<const model::AgentChoice> choice, const model::StepError* error);

/// Where a count of the robot's colony passes 255 inside one tick of its
/// loop from `from` (the loop's words) as `record` says the tick went: as
/// its messages arrive in in_global_env (semantics.md section 7, step 1), or
/// in its colony's step (step 4), whatever the count is when the tick ends.
/// "the count of R in in_global_env reaches 256 as the tick's messages
/// arrive"; empty when none does (and for an FSM, which has no counts).
std::string count_past_in_tick(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> from,
                               const kilobot::TickRecord& record);

/// Replays a decoded path of loop states (Trace::robot_states) through
/// `loop`, a kilobot::RobotLoop or SwarmLoop: it must start in the loop's
/// initial state, each state must be one of the loop's successors of the
/// one before (words where `count_word` is set compared mod 256 under
/// bit-vectors, and then replaced by the loop's), and a terminal end must
/// have no successor unless a count wrapped. A path that Z3 says ends
/// wrapped (Trace::wrapped) must have a count pass 255 in its last tick: at
/// its end, or inside it (`inside`: where, or empty, for a state and a
/// successor's record). The 8-bit counts after a wrap inside a tick are the
/// robot's garbage, so the last state is then the loop's own successor for
/// that tick, the one closest to Z3's, and the trace says where the count
/// wrapped (Trace::wrap). The successors' records go to
/// `records`. Throws InternalError, naming `what` ("robot", "swarm").
template <class Loop, class Record, class Inside>
void replay_words(Loop& loop, Trace& trace, const std::vector<bool>& count_word, bool bv, std::string_view what,
                  std::vector<Record>& records, Inside inside) {
  if (trace.robot_states.empty() || trace.robot_states.front() != loop.initial()) {
    throw InternalError(fmt::format("the {} trace found by Z3 does not start in the initial state", what));
  }
  records.clear();
  const bool claims_wrap = bv && trace.wrapped && trace.robot_states.size() > 1;
  trace.wrap.clear();
  trace.wrap_inside_step = false;
  trace.wrapped = false;
  const auto past_255 = [&](std::span<const std::uint32_t> words) {
    for (std::size_t w = 0; w < words.size(); ++w) {
      if (count_word[w] && words[w] > 255) return true;
    }
    return false;
  };
  for (std::size_t i = 0; i + 1 < trace.robot_states.size(); ++i) {
    const auto from = trace.robot_states[i];
    auto& claimed = trace.robot_states[i + 1];
    if (loop.expand(from) != model::StepStatus::finished) {
      throw InternalError(fmt::format("tick {} of the {} trace found by Z3 starts in a state with no successor:\n{}",
                                      i + 1, what, loop.state_text(from)));
    }
    // how many words of successor k agree with Z3's (counts mod 256 under bit-vectors)
    const auto agreement = [&](std::span<const std::uint32_t> s) {
      std::size_t n = 0;
      for (std::size_t w = 0; w < s.size() && w < claimed.size(); ++w) {
        n += s[w] == claimed[w] || (bv && count_word[w] && (s[w] & 0xffu) == claimed[w]) ? 1 : 0;
      }
      return n;
    };
    std::optional<std::size_t> match;
    for (std::size_t k = 0; k < loop.successor_count() && !match; ++k) {
      if (loop.successor(k).size() == claimed.size() && agreement(loop.successor(k)) == claimed.size()) match = k;
    }
    const bool last = i + 2 == trace.robot_states.size();
    if (claims_wrap && last && !(match && past_255(loop.successor(*match)))) {
      // the last tick of a path that Z3 says ends wrapped, with no count past
      // 255 after it: where a count passes 255 inside it (on the matching
      // successor first, else on the one closest to Z3's)
      std::optional<std::size_t> wrap_k;
      std::string where;
      if (match) {
        where = inside(from, loop.successor_record(*match));
        if (!where.empty()) wrap_k = match;
      }
      if (!wrap_k) {
        std::size_t best = 0;
        for (std::size_t k = 0; k < loop.successor_count(); ++k) {
          std::string w = inside(from, loop.successor_record(k));
          if (w.empty() || (wrap_k && agreement(loop.successor(k)) <= best)) continue;
          best = agreement(loop.successor(k));
          wrap_k = k;
          where = std::move(w);
        }
      }
      if (!wrap_k) {
        throw InternalError(fmt::format("the {} trace found by Z3 ends with a count that wraps in tick {}, but no "
                                        "count passes 255 in any tick of the {} from\n{}",
                                        what, i + 1, what, loop.state_text(from)));
      }
      const auto s = loop.successor(*wrap_k);
      claimed.assign(s.begin(), s.end());
      records.push_back(loop.successor_record(*wrap_k));
      trace.wrap = fmt::format("{}, inside tick {}", where, i + 1);
      trace.wrap_inside_step = true;
      trace.wrapped = true;
      continue;
    }
    if (!match) {
      throw InternalError(fmt::format("tick {} of the {} trace found by Z3 leads to\n{}\nwhich is no successor of\n{}",
                                      i + 1, what, loop.state_text(claimed), loop.state_text(from)));
    }
    const auto s = loop.successor(*match);
    claimed.assign(s.begin(), s.end());
    records.push_back(loop.successor_record(*match));
  }
  if (trace.terminal) {
    const auto& last = trace.robot_states.back();
    const bool wrapped = bv && (past_255(last) || trace.wrap_inside_step);
    if (claims_wrap && !wrapped) {
      throw InternalError(fmt::format("the {} trace found by Z3 ends with a count that wraps, but none passes 255 in "
                                      "its last tick:\n{}",
                                      what, loop.state_text(last)));
    }
    trace.wrapped = wrapped;
    if (!wrapped && loop.expand(last) == model::StepStatus::finished) {
      throw InternalError(fmt::format("the {} trace found by Z3 ends in\n{}\nas a terminal state, but the {} steps "
                                      "from it",
                                      what, loop.state_text(last), what));
    }
  }
}

/// "the count of x in the env of colony c reaches 256" when `words` (a
/// configuration's, then maybe a loop's) hold an environment count past
/// 255; else empty.
std::string count_past(const model::CompiledModel& model, std::span<const std::uint32_t> words);

/// What the robot's loop may bring into its colony.
Arrivals loop_arrivals(const kilobot::RobotLoop& loop);
/// What follower k of a swarm may get: its loop's answers, and per link
/// into it each object the link may carry (once per link: the growth bound
/// counts every message).
Arrivals swarm_arrivals(const kilobot::SwarmLoop& swarm, std::size_t follower);

/// Why the SMT engine cannot encode this robot's loop, if it cannot.
std::optional<std::string> robot_unsupported(const kilobot::RobotLoop& loop, Theory theory);
/// Why it cannot encode this swarm (a follower's loop it cannot encode, a
/// link memory too wide for 8 bits), if it cannot.
std::optional<std::string> swarm_unsupported(const kilobot::SwarmLoop& swarm, Theory theory);

}  // namespace xpmc::smt::detail
