// Comparing two robot controllers (colonies or FSMs) in their loops: the
// equivalences of their LTSs (controller_lts.hpp) with the evidence when
// they differ, tick by tick, the sizes before and after minimisation, and
// a latency table per input class. What `xpmc diff A B` reports
// (docs/diff.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/fsm_export/budget.hpp"
#include "xpmc/fsm_export/controller_lts.hpp"
#include "xpmc/fsm_export/equivalence.hpp"

namespace xpmc::fsm_export {

/// One tick of a run, as the diff shows it.
struct TickLine {
  std::string input;   // empty: nothing arrived
  std::string output;  // empty: nothing observable changed
  std::string state;   // the robot's state after the tick (RobotLoop::state_text)
  bool partial = false;  // the run stops inside this tick, after its input
};

/// How one side fares on a trace: the ticks of a run along the longest
/// prefix of the trace it can perform (all of it for the side that has
/// the trace), and, when it cannot go on, the visible actions it offers
/// there instead.
struct TraceRun {
  std::vector<TickLine> ticks;
  std::size_t matched = 0;  // actions of the trace performed
  bool complete = false;    // matched == the trace's length
  std::vector<std::string> offered;
};
TraceRun run_trace(const ControllerLts& c, kilobot::RobotLoop& loop, const std::vector<std::string>& trace);

/// The verdict under one equivalence.
struct Verdict {
  Equivalence equivalence = Equivalence::strong;
  bool equivalent = false;
  std::optional<std::string> inconclusive;  // why no verdict (a determinisation limit)
  std::optional<std::vector<std::string>> trace;
  int trace_side = 0;  // 0: a has the trace, 1: b has it
  std::optional<std::string> formula;  // true in a, false in b (checked on both)
  std::size_t formula_size = 0;
  std::optional<TraceRun> run_a, run_b;  // both sides on the trace
};

struct SideSize {
  std::size_t robot_states = 0, ticks = 0;
  std::size_t lts_states = 0, lts_transitions = 0;
  struct Minimised {
    Equivalence equivalence;
    std::size_t states = 0, transitions = 0;
    bool done = false;  // false: inconclusive (limit)
    std::optional<Lts> quotient;  // when done
  };
  std::vector<Minimised> minimised;
  bool complete = true;
};

/// The settling time of one side for one input class: the ticks from the
/// first tick of the stimulus until the observables can no longer change
/// (min and max over every run; no max when some run may change them
/// forever), and the observations it settles in. When a limit cut the search
/// (`unknown` says which), no figure is known: min and max are empty and
/// may_never_settle is false, and none of them means "never".
struct Settling {
  std::optional<std::uint64_t> min, max;
  bool may_never_settle = false;
  std::optional<std::string> unknown;  // why there is no figure (a limit)
  std::vector<std::string> settled_in;  // observation labels
};

struct LatencyRow {
  std::string input_class;  // "one colour held", "two colours in a tick", "a colour change"
  std::string stimulus;     // "R every tick", "{G,R} in one tick, then nothing", "R every tick, settled; then G every tick"
  Settling a, b;
};

/// Settling times for every input class over the message objects either
/// side can receive (each side ignores the objects it cannot receive):
/// each object held (arriving every tick), each pair in one tick then
/// nothing, each change from one held object to another once settled.
/// A row whose search passed `max_states` states or a limit of `budget` has
/// its figures unknown (Settling::unknown), and so has a colour change that
/// starts from such a row's settled states.
std::vector<LatencyRow> latency_table(kilobot::RobotLoop& a, kilobot::RobotLoop& b, const Observe& observe,
                                      std::size_t max_states = 1u << 22, Budget* budget = nullptr);

struct DiffPart {
  std::string assumption;  // empty: the loops as given; else what was assumed (a scenario)
  SideSize a, b;
  ControllerLts lts_a, lts_b;  // the LTSs compared
  std::vector<Verdict> verdicts;
  std::vector<LatencyRow> latencies;
};

struct DiffOptions {
  std::vector<Equivalence> equivalences{Equivalence::strong, Equivalence::branching, Equivalence::trace};
  Observe observe;
  std::size_t max_states = 1u << 22;  // robot states per side
  bool latencies = true;
  Budget* budget = nullptr;  // time, memory, interrupt, progress; none: max_states only
};

/// Compares the controllers of two loops (each with its scenario).
DiffPart diff_controllers(kilobot::RobotLoop& a, kilobot::RobotLoop& b, const DiffOptions& options);

}  // namespace xpmc::fsm_export
