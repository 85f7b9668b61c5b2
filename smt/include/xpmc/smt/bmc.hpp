// The SMT engine: the step relation of semantics.md (sections 4-6, both
// modes, colonies and P swarms) encoded for Z3, bounded model checking to a
// depth k, incremental in k on one solver, and k-induction with simple-path
// constraints. Every counterexample or witness Z3 gives is decoded into a
// trace and replayed through model::Stepper before it is returned; a trace
// that does not replay is an InternalError, never a result.
//
// Z3 stays behind this header: nothing of its API is part of xpmc's.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/explorer/trace.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/names.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::smt {

/// How counts are encoded: unbounded integers, or 8-bit vectors that wrap
/// as the firmware's uint8_t does (a step whose count wraps is flagged, and
/// the state it reaches is not stepped from: the counts there are the
/// robot's garbage, as a state past the explorer's count bound is unexplored).
enum class Theory : std::uint8_t { integer, bitvector };
inline constexpr model::NameTable<Theory, 2> kTheoryNames{
    {{{Theory::integer, "int", "unbounded"}, {Theory::bitvector, "bv", "8 bits, wrapping as uint8_t"}}}};
std::string_view to_string(Theory theory) noexcept;
std::optional<Theory> parse_theory(std::string_view text) noexcept;

/// A bug of the engine (a trace that does not replay, a model Z3 gives that
/// decodes to no configuration): never a verdict.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Where BMC is, for a progress line.
struct Progress {
  std::uint32_t depth = 0;      // the depth just finished (BMC), or the k just tried (induction)
  bool induction = false;
  std::size_t open = 0;         // properties not decided yet
  std::size_t properties = 0;
  double seconds = 0;           // since the start
};

/// Z3's random seed for every check: with a fixed seed, the same input and
/// the same resource limits, Z3 does the same work and gives the same
/// answers on every run, whatever the machine's load.
inline constexpr unsigned kSeed = 0;
/// The diameter probe's own budget in Z3 resource units (Options::probe_rlimit).
inline constexpr std::uint64_t kDefaultProbeRlimit = 20'000'000;

struct Options {
  Theory theory = Theory::integer;
  std::uint32_t depth = 20;        // BMC bound: paths of up to this many steps
  bool induction = false;          // try k-induction, k = 1..depth+1, on what BMC leaves undecided
  /// Deterministic budgets, which decide what is attempted: Z3 resource
  /// units (its `rlimit`) per property, all its checks together (0: none),
  /// and for the diameter probe, all its checks together.
  std::uint64_t rlimit = 0;
  std::uint64_t probe_rlimit = kDefaultProbeRlimit;
  /// Wall-clock limits, which can only turn what they cut inconclusive
  /// (saying so): seconds per property (all its solver calls together), and
  /// seconds for the whole run; 0: none.
  double query_time_limit = 0;
  double time_limit = 0;
  /// Bytes Z3 may hold (its solvers' `max_memory`, counted by Z3 itself);
  /// 0: none. A check that reaches it is cut, and says so.
  std::size_t max_memory = 0;
  /// Set (from a signal handler, say) to stop: a solver call under way is
  /// interrupted, and what is undecided becomes inconclusive.
  const std::atomic<bool>* interrupt = nullptr;
  std::function<void(const Progress&)> progress;  // after each depth and each induction step
  /// For tests: drop the environment check of execution, so that steps that
  /// err are taken as if they had finished. The traces Z3 then finds must
  /// fail to replay (an InternalError).
  bool break_error_check_for_tests = false;
};

/// One step of a decoded trace, as model::Stepper::apply replayed it.
struct TraceStep {
  model::StepStatus status = model::StepStatus::finished;  // finished or error
  std::vector<model::AgentChoice> choice;                  // one per agent
  model::StepError error;                                  // when status == error
};

/// A path from the initial state: of a colony (its configurations and
/// steps), of a robot in its loop or of a swarm of robots (the loop's state
/// words, and each tick's inputs and step as the replay found them). When the last state is
/// terminal (halted, error, or a count wrapped), `terminal` says so: it
/// repeats forever.
struct Trace {
  std::vector<model::Configuration> configurations;  // a colony: [0] the initial one
  std::vector<TraceStep> steps;                      // steps[i] leads from configurations[i] to [i+1]
  std::vector<std::vector<std::uint32_t>> robot_states;  // a robot or a swarm: its loop's words, [0] initial
  std::vector<kilobot::TickRecord> ticks;                // a robot: ticks[i] leads from robot_states[i] to [i+1]
  std::vector<kilobot::SwarmRecord> swarm_ticks;         // a swarm: the same, for the whole swarm
  bool terminal = false;
  /// Bit-vectors: the path ends in a step (a robot's tick) inside which a
  /// count passed 255 although no state shows it past 255, as the messages
  /// of a tick arrived or in the middle of a colony's step: where ("the
  /// count of R in in_global_env reaches 256 as the tick's messages arrive,
  /// inside tick 1"). The explorer, whose states are those between steps,
  /// cannot see such a wrap. Empty otherwise.
  std::string wrap;
  bool wrap_inside_step = false;
  /// Bit-vectors: the path ends where a count passed 255 (at the end of its
  /// last step, or inside it). Its terminal end is then the engine's (it
  /// does not step from a state past a wrap), not the model's: for the
  /// model the path is a finite prefix. Z3's claim when decoded, which the
  /// replay checks.
  bool wrapped = false;
  std::size_t length() const noexcept { return robot_states.empty() ? steps.size() : robot_states.size() - 1; }
};

/// The trace as the explorer's systems would give it (explorer/trace.hpp):
/// the configurations' or loop's words, each step's label as
/// ColonySystem, RobotSystem or SwarmSystem write theirs, and a terminal
/// end as a terminal loop (not one past a wrap: for the model that path
/// is a finite prefix). Call it on a replayed trace.
explorer::Trace as_trace(const Trace& trace);

/// Replays a trace through model::Stepper: every step's choice must be one
/// the step relation allows and must lead to the next configuration; for a
/// bit-vector trace counts are compared modulo 256, and the trace then
/// gets the Stepper's own (unwrapped) counts. A trace that claims to end
/// `wrapped` must have a count pass 255 in its last step, at its end or in
/// its middle (then Z3's last configuration, the robot's garbage past the
/// wrap, gives way to the Stepper's, and `wrap` says where). Fills in each
/// step's status and error. Throws InternalError, saying which step and
/// why, otherwise.
void replay(const model::CompiledModel& model, model::Mode mode, Theory theory, Trace& trace);

struct Result {
  const explorer::Property* property = nullptr;
  explorer::Verdict verdict = explorer::Verdict::inconclusive;
  std::string message;                 // one line: why this verdict
  std::string evidence_what;           // what the trace shows, e.g. "a shortest path to an error state"
  std::optional<Trace> evidence;       // counterexample or witness
  std::uint32_t depth = 0;             // the BMC depth completed without deciding (or where it was decided)
  std::optional<std::uint32_t> induction_k;  // k of the k-induction that proved it
  std::optional<std::uint32_t> diameter;     // every reachable configuration lies within this many steps
  double seconds = 0;                  // solver time spent on this property
  std::uint64_t rlimit_units = 0;      // Z3 resource units spent on this property (deterministic)
  /// A time limit (--time-limit, --query-time-limit) or an interrupt cut
  /// it: the verdict depends on the machine's speed.
  bool cut_by_clock = false;
};

/// What the engine found besides the properties: a count past 255, which
/// the firmware's uint8_t cannot hold (both theories look for it).
struct Finding {
  std::string kind;     // "firmware-overflow"
  std::string message;
  Trace trace;
};

struct Report {
  std::vector<Result> results;  // in the order of the properties
  std::vector<Finding> findings;
  std::uint32_t depth = 0;      // the deepest BMC step encoded
  /// Seconds since the start when BMC finished each depth (0, 1, ...).
  std::vector<double> depth_seconds;
  std::uint64_t solver_calls = 0;
  double seconds = 0;
  std::uint64_t rlimit_units = 0;         // Z3 resource units of every check together
  std::uint64_t probe_rlimit_units = 0;   // of which the diameter probe's
};

/// Whether the engine can check a property, and if not why (one line).
std::optional<std::string> unsupported(const explorer::Property& property);

/// Checks `properties` on the colony or P swarm `model` in `mode`. Atoms
/// that do not resolve go to `diagnostics` (at their ranges), and nothing is
/// checked then. Properties the engine cannot check get an inconclusive
/// verdict saying so.
std::optional<Report> check(const model::CompiledModel& model, model::Mode mode,
                            const std::vector<explorer::Property>& properties, const Options& options,
                            model::Diagnostics& diagnostics);

/// Why the SMT engine cannot encode this robot's loop in `theory` (a rate
/// window over 8 ticks, a remembered answer id past 8 bits, an FSM with
/// more states or events than 8 bits hold), if it cannot.
std::optional<std::string> robot_unsupported(const kilobot::RobotLoop& loop, Theory theory = Theory::integer);

/// Checks `properties` on a robot running its colony or FSM in the control
/// loop (semantics.md sections 7 and 8) under the loop's scenario, one step per tick.
/// `loop` must be one robot_unsupported() accepts (else
/// std::invalid_argument); the replay of every trace runs through it.
std::optional<Report> check_robot(kilobot::RobotLoop& loop, model::Mode mode,
                                  const std::vector<explorer::Property>& properties, const Options& options,
                                  model::Diagnostics& diagnostics);

/// Why the SMT engine cannot encode this swarm of robots (a follower's loop
/// it cannot encode, a link's memory too wide for 8-bit vectors),
/// if it cannot.
std::optional<std::string> swarm_unsupported(const kilobot::SwarmLoop& swarm, Theory theory);

/// Checks `properties` on a swarm of robots in their loops, one step per
/// tick of the whole swarm (kilobot::SwarmLoop), with the swarm's atoms
/// (`robot[i].led`, ...). `swarm` must be one swarm_unsupported() accepts
/// (else std::invalid_argument); the replay of every trace runs through it.
std::optional<Report> check_swarm(kilobot::SwarmLoop& swarm, model::Mode mode,
                                  const std::vector<explorer::Property>& properties, const Options& options,
                                  model::Diagnostics& diagnostics);

/// The encoded tick of a robot's loop or of a swarm, for cross-checks
/// against kilobot::RobotLoop::expand and SwarmLoop::expand.
class LoopUnrolling {
 public:
  LoopUnrolling(kilobot::RobotLoop& loop, model::Mode mode, Theory theory);
  LoopUnrolling(kilobot::SwarmLoop& swarm, model::Mode mode, Theory theory);
  ~LoopUnrolling();
  LoopUnrolling(const LoopUnrolling&) = delete;
  LoopUnrolling& operator=(const LoopUnrolling&) = delete;

  /// The successors of the state `from` (the loop's words) by the encoded
  /// tick, as words: empty when `from` is terminal; nothing past `limit`.
  std::optional<std::vector<std::vector<std::uint32_t>>> successors(const std::vector<std::uint32_t>& from,
                                                                    std::size_t limit);
  /// Whether the encoding calls `from` terminal (no tick: stopped, error).
  bool terminal(const std::vector<std::uint32_t>& from);
  /// Whether the encoding calls `from` quiet (for a swarm: every follower),
  /// or nothing when Z3 cannot tell.
  std::optional<bool> quiet(const std::vector<std::uint32_t>& from);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Direct access to the encoding, for cross-checks against the explorer.
class Unrolling {
 public:
  Unrolling(const model::CompiledModel& model, model::Mode mode, Theory theory);
  ~Unrolling();
  Unrolling(const Unrolling&) = delete;
  Unrolling& operator=(const Unrolling&) = delete;

  /// Every configuration at the end of a path of exactly `depth` steps from
  /// the initial one (a terminal configuration repeating itself), or nothing
  /// when there are more than `limit`.
  std::optional<std::vector<model::Configuration>> configurations_at(std::uint32_t depth, std::size_t limit);
  /// The successors of `from` by the encoded step relation (not its
  /// stutter): empty when `from` is terminal.
  std::vector<model::Configuration> successors(const model::Configuration& from, std::size_t limit);
  /// Whether `from` is halted by the encoding (no agent can act).
  bool halted(const model::Configuration& from);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace xpmc::smt
