// What bounded model checking and k-induction run on: a symbolic transition
// system whose states are Z3 expressions. The bare colony or P swarm is one
// (its configurations); a robot running the colony in its Kilobot control
// loop is another (the configuration and the loop's words: LED, motion,
// halted, what arrived, what is sent, the scenario's memory).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <z3++.h>

#include "encoding.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::smt::detail {

struct Sym {
  State colony;                  // the controller's configuration
  std::vector<z3::expr> extra;   // a robot: its loop's words past the colony's, in RobotLoop's layout (count sort)
  z3::expr stopped;              // a robot: the colony halted, the robot stopped for good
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
  explicit Symbolic(const Encoding& enc) : enc_(enc) {}
  virtual ~Symbolic() = default;
  const Encoding& enc() const noexcept { return enc_; }
  z3::context& ctx() const noexcept { return enc_.ctx(); }
  const Counts& counts() const noexcept { return enc_.counts(); }

  virtual Sym fresh(const std::string& prefix) const = 0;
  virtual z3::expr initial(const Sym& s) const = 0;
  /// What every reachable state satisfies (k-induction starts from such states).
  virtual z3::expr well_formed(const Sym& s) const = 0;
  /// No successor: halted (the `halted` atom), and terminal (halted, error
  /// or wrapped), which repeats forever.
  virtual z3::expr halted(const Sym& s) const = 0;
  virtual z3::expr terminal(const Sym& s) const = 0;
  z3::expr error(const Sym& s) const { return s.colony.error; }
  z3::expr wrapped(const Sym& s) const { return s.colony.wrapped; }
  z3::expr count_above(const Sym& s, std::uint64_t limit) const { return enc_.count_above(s.colony, limit); }
  z3::expr equal(const Sym& a, const Sym& b) const;

  virtual Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const = 0;

  /// An atom (a count or a name) that is not one of the checker's own
  /// names; nothing (reported when `d` is given) when it does not resolve.
  virtual std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const = 0;
  /// The value of a symbol beside an enumerated observable (`led == red`).
  virtual std::optional<std::int64_t> symbol(const explorer::Expr&, std::string_view) const { return std::nullopt; }
  /// Why a name cannot be checked by this engine (`quiet`), if so.
  virtual std::optional<std::string> unsupported_name(std::string_view) const { return std::nullopt; }

  /// The path s[0..last] of a model as a trace (before replay), cut where a
  /// terminal state starts repeating.
  virtual Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                       std::size_t last) const = 0;
  /// Replays a decoded trace through the model's own step relation; throws
  /// InternalError when it does not replay.
  virtual void replay(Trace& trace) const = 0;

 protected:
  const Encoding& enc_;
};

class ColonySymbolic final : public Symbolic {
 public:
  using Symbolic::Symbolic;
  Sym fresh(const std::string& prefix) const override;
  z3::expr initial(const Sym& s) const override { return enc_.is(s.colony, enc_.model().initial()); }
  z3::expr well_formed(const Sym& s) const override { return enc_.well_formed(s.colony); }
  z3::expr halted(const Sym& s) const override { return enc_.halted(s.colony); }
  z3::expr terminal(const Sym& s) const override { return enc_.terminal(s.colony); }
  Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const override;
  std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const override;
  Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
               std::size_t last) const override;
  void replay(Trace& trace) const override;
};

/// A robot running the colony in its control loop (semantics.md section 7):
/// free inputs within the scenario (message sets, sensor answers, a fixed
/// sequence, a rate limit). A slow environment, FSMs and swarms are not
/// encoded (robot_unsupported says so).
class RobotSymbolic final : public Symbolic {
 public:
  RobotSymbolic(const Encoding& enc, kilobot::RobotLoop& loop);
  Sym fresh(const std::string& prefix) const override;
  z3::expr initial(const Sym& s) const override;
  z3::expr well_formed(const Sym& s) const override;
  z3::expr halted(const Sym& s) const override { return s.stopped && !s.colony.error && !s.colony.wrapped; }
  z3::expr terminal(const Sym& s) const override { return s.stopped || s.colony.error || s.colony.wrapped; }
  Step step(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints) const override;
  std::optional<z3::expr> atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const override;
  std::optional<std::int64_t> symbol(const explorer::Expr& term, std::string_view name) const override;
  std::optional<std::string> unsupported_name(std::string_view name) const override;
  Trace decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
               std::size_t last) const override;
  void replay(Trace& trace) const override;

 private:
  std::uint32_t extra_index(std::uint32_t word) const { return word - loop_.controller_words(); }
  z3::expr bit(const z3::expr& b) const { return z3::ite(b, counts().lit(1), counts().lit(0)); }
  kilobot::RobotLoop& loop_;
};

/// What the robot's loop may bring into its colony.
Arrivals loop_arrivals(const kilobot::RobotLoop& loop);

/// Why the SMT engine cannot encode this robot's loop, if it cannot.
std::optional<std::string> robot_unsupported(const kilobot::RobotLoop& loop);

}  // namespace xpmc::smt::detail
