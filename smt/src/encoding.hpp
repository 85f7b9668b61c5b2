// The Z3 encoding of one step of a colony or P swarm (semantics.md
// sections 4-6). A state is a count per (agent, object) and per
// (environment, object), a halted flag per colony, and the error and
// wrapped flags; a step adds one Boolean per (agent, program), the choice.
// Objects an agent or an environment can never hold are constant 0, so
// they cost no variable.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <z3++.h>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/step.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::smt::detail {

/// The count theory: integers, or 8-bit vectors with unsigned comparisons.
/// Sums that may pass a count's range (joint needs) are taken wide: 16
/// bits. Atoms of properties are integers, or vectors of 32 bits read
/// unsigned; property arithmetic on them is exact (formula.cpp).
class Counts {
 public:
  Counts(z3::context& ctx, Theory theory) : ctx_(ctx), theory_(theory) {}
  Theory theory() const noexcept { return theory_; }
  bool bv() const noexcept { return theory_ == Theory::bitvector; }

  z3::expr var(const std::string& name) const { return bv() ? ctx_.bv_const(name.c_str(), 8) : ctx_.int_const(name.c_str()); }
  z3::expr lit(std::uint64_t v) const {
    return bv() ? ctx_.bv_val(static_cast<std::uint64_t>(v & 0xff), 8) : ctx_.int_val(static_cast<std::uint64_t>(v));
  }
  z3::expr ge(const z3::expr& a, const z3::expr& b) const { return bv() ? z3::uge(a, b) : a >= b; }
  z3::expr le(const z3::expr& a, const z3::expr& b) const { return bv() ? z3::ule(a, b) : a <= b; }
  z3::expr gt(const z3::expr& a, const z3::expr& b) const { return bv() ? z3::ugt(a, b) : a > b; }
  /// a count widened for sums (16 bits), and a wide literal
  z3::expr wide(const z3::expr& x) const { return bv() ? z3::zext(x, 8) : x; }
  z3::expr wide_lit(std::uint64_t v) const { return bv() ? ctx_.bv_val(v, 16) : ctx_.int_val(v); }
  z3::expr wide_le(const z3::expr& a, const z3::expr& b) const { return bv() ? z3::ule(a, b) : a <= b; }
  /// a count as the value of a property's atom, and a constant atom (a
  /// symbol, a flag, a leader's count: small and never negative)
  z3::expr term(const z3::expr& x) const { return bv() ? z3::zext(x, 24) : x; }
  z3::expr term_lit(std::int64_t v) const { return bv() ? ctx_.bv_val(v, 32) : ctx_.int_val(v); }
  /// The value of a count in a model, as a number.
  std::uint64_t value(const z3::model& m, const z3::expr& x) const;

 private:
  z3::context& ctx_;
  Theory theory_;
};

struct State {
  std::vector<std::vector<z3::expr>> agent;  // [agent][object]
  std::vector<std::vector<z3::expr>> env;    // [environment][object]; `e` of the environment is constant 0
  std::vector<z3::expr> halted;              // [colony]: skipped from now on (mode lulu, a swarm)
  std::vector<z3::expr> vars;                // every variable of the state (for equality and distinctness)
  z3::expr error;
  z3::expr wrapped;                          // bit-vectors: the step into this state wrapped a count
  explicit State(z3::context& ctx) : error(ctx.bool_val(false)), wrapped(ctx.bool_val(false)) {}
};

/// The decision variables of one step, and what the decoder reads.
struct StepVars {
  std::vector<std::vector<z3::expr>> chosen;                    // [agent][program]
  std::vector<std::vector<std::vector<z3::expr>>> alternative;  // [agent][program][rule]: the alternative runs
  z3::expr real;                                                // the step is one (not a terminal's stutter)
  explicit StepVars(z3::context& ctx) : real(ctx.bool_val(false)) {}
};

/// Objects that something outside the colony may put in: a robot's input
/// module into an agent, a message into an environment.
struct Arrivals {
  std::vector<std::pair<std::uint32_t, model::ObjectId>> agent_objects;
  std::vector<std::pair<model::EnvId, model::ObjectId>> env_objects;
};

class Encoding {
 public:
  Encoding(z3::context& ctx, const model::CompiledModel& model, model::Mode mode, Theory theory,
           bool break_error_check = false, const Arrivals& arrivals = {});

  z3::context& ctx() const noexcept { return ctx_; }
  const model::CompiledModel& model() const noexcept { return model_; }
  const Counts& counts() const noexcept { return counts_; }
  model::Mode mode() const noexcept { return mode_; }

  /// A state of fresh variables named after `prefix`.
  State fresh(const std::string& prefix) const;
  /// A state of constants.
  State constant(const model::Configuration& c) const;
  /// `s` is the configuration `c` (its error flag included; not wrapped).
  z3::expr is(const State& s, const model::Configuration& c) const;
  z3::expr equal(const State& a, const State& b) const;
  /// What every configuration satisfies: counts within range, an agent
  /// holding exactly its capacity. (k-induction starts from such states.)
  z3::expr well_formed(const State& s) const;

  /// Some colony that is not skipped has an agent with an applicable program.
  z3::expr can_act(const State& s) const;
  z3::expr halted(const State& s) const;    // a halted configuration: no error, nothing can act
  z3::expr terminal(const State& s) const;  // halted, error or wrapped: it repeats forever
  /// The most one environment count can grow in one step (every agent
  /// running its program that puts the most of it there), and the largest
  /// count of the initial configuration: no count passes L before
  /// (L + 1 - largest) / growth steps.
  std::uint64_t max_growth() const noexcept { return max_growth_; }
  std::uint64_t max_initial_count() const noexcept { return max_initial_; }
  /// Some environment count is above `limit`.
  z3::expr count_above(const State& s, std::uint64_t limit) const;

  /// The constraints that `to` follows `from` by one step, or repeats it
  /// when `from` is terminal; `prefix` names the step's variables.
  StepVars step(const State& from, const State& to, const std::string& prefix, z3::expr_vector& constraints) const;

  model::Configuration decode(const z3::model& m, const State& s) const;  // throws InternalError
  std::vector<model::AgentChoice> decode_choice(const z3::model& m, const StepVars& v) const;

 private:
  struct Applicability {
    std::vector<std::vector<z3::expr>> app;                      // [agent in colony][program]
    std::vector<std::vector<std::vector<z3::expr>>> alternative; // [agent in colony][program][rule]
  };
  Applicability applicability(std::uint32_t colony, const State& s) const;
  z3::expr colony_can_act(std::uint32_t colony, const State& s) const;
  z3::expr present(const model::CompiledSimpleRule& rule, const State& s) const;
  z3::expr in_agent(std::uint32_t agent, model::ObjectId o, const State& s) const;
  bool skips_halted() const noexcept;

  z3::context& ctx_;
  const model::CompiledModel& model_;
  model::Mode mode_;
  Counts counts_;
  bool break_error_check_;
  std::vector<std::vector<bool>> agent_can_;  // [agent][object]
  std::vector<std::vector<bool>> env_can_;    // [environment][object]
  std::uint64_t max_growth_ = 0, max_initial_ = 0;
};

}  // namespace xpmc::smt::detail
