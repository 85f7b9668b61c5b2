// How a run of a colony is written: per step the programs each agent ran
// and what changed, as text, and the replayable `xpmc-trace` JSON document
// that `xpmc simulate --json` writes and `--replay` reads (also written by
// `xpmc verify` for every counterexample and witness).
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <iosfwd>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::cli {

nlohmann::json choices_json(const model::CompiledModel& m, std::span<const model::AgentChoice> choice);
/// What changed between two configurations, as short phrases.
std::vector<std::string> changes(const model::CompiledModel& m, const model::Configuration& before,
                                 const model::Configuration& after);
std::string error_text(const model::CompiledModel& m, const model::StepError& e);
nlohmann::json error_json(const model::CompiledModel& m, const model::StepError& e);
void print_step_text(const model::CompiledModel& m, std::uint64_t step, model::StepStatus status,
                     std::span<const model::AgentChoice> choice, const model::Configuration& before,
                     const model::Configuration& after, std::ostream& out);

/// The header fields of an `xpmc-trace` document (format, version, file,
/// mode, expansion, initial); the caller adds steps and result.
nlohmann::json trace_header(const std::string& file, model::Mode mode, const model::ExpandOptions& expansion,
                            bool uses_wildcards, const model::CompiledModel& m);

// ---------------------------------------------------------------------------
// Replaying a trace (`xpmc simulate --replay`): every field is re-derived
// and compared; the first mismatch is reported with its step (or tick) and
// field, and the replay exits 2.

/// A trace that says something its replay does not re-derive. what() is
/// "WHERE: FIELD: WHY" (WHERE, e.g. "step 40" or "tick 3: robot 4", is left
/// out for a field of the document itself).
class TraceMismatch : public std::runtime_error {
 public:
  TraceMismatch(const std::string& where, std::string_view field, const std::string& why);
};
[[noreturn]] void reject(const std::string& where, std::string_view field, const std::string& why);

/// A JSON value in a message: compact, and cut after about 200 characters.
std::string json_text(const nlohmann::json& value);

/// Typed access to a trace's fields; each complaint names `where` and the field.
const nlohmann::json& trace_field(const nlohmann::json& object, std::string_view key, const std::string& where,
                                  std::string_view field = {});
std::string trace_string(const nlohmann::json& object, std::string_view key, const std::string& where,
                         std::string_view field = {});
/// A non-negative integer no larger than `max` (1.5, 1.0, -1 and "1" are refused).
std::uint64_t trace_count(const nlohmann::json& object, std::string_view key, const std::string& where,
                          std::uint64_t max, std::string_view field = {});
std::uint64_t trace_value_count(const nlohmann::json& value, const std::string& where, std::string_view field,
                                std::uint64_t max);
/// Refuses an object that is not an object or has a field outside `allowed`.
void trace_fields_only(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                       const std::string& where, std::string_view field = {});

/// Refuses a trace whose `version` is not 1.
void check_trace_version(const nlohmann::json& trace);
/// Compares the header fields of `trace` (all but `format`) with `derived`,
/// the header replay writes for the model as read.
void require_header(const nlohmann::json& trace, const nlohmann::json& derived);

/// Reads a step's `choices` (as choices_json writes them) for `m`: each an
/// object of exactly its fields, naming an agent of the model once, with
/// the number, line and text of one of its programs and the numbers of
/// checking rules of that program, in increasing order. One entry per
/// agent (program -1: idle).
std::vector<model::AgentChoice> read_choices(const model::CompiledModel& m, const nlohmann::json& choices,
                                             const std::string& where);
/// Choices in words: "AG_1 runs program 2 (alternative of rule 2)", or "every agent idles".
std::string choices_text(const model::CompiledModel& m, std::span<const model::AgentChoice> choice);

/// One step of an `xpmc-trace` as xpmc writes it.
nlohmann::json colony_step_json(const model::CompiledModel& m, std::uint64_t step, model::StepStatus status,
                                std::span<const model::AgentChoice> choice, const model::StepError& error,
                                const model::Configuration& after);

/// The same JSON, as require_same compares it.
bool same_json(const nlohmann::json& a, const nlohmann::json& b);
/// Refuses `trace` where it differs from `derived`, the same part
/// re-derived: a field it lacks or has in excess, or another value (1.0 is
/// not 1). Fields are named "choices[0].text".
void require_same(const nlohmann::json& trace, const nlohmann::json& derived, const std::string& where,
                  const std::string& field_prefix = {});

/// What a trace's `evidence` says its path shows, as far as the trace alone
/// can confirm it (the texts xpmc's engines write: docs/json.md).
struct EvidenceClaim {
  bool halted = false;    // ends in a halted state
  bool error = false;     // ends in an error state
  bool terminal = false;  // ends in a terminal state, which repeats (loop_start = the number of steps)
  bool lasso = false;     // has a loop
  bool initial = false;   // no step at all
  std::uint64_t at_least_steps = 0;
  std::string count_word;                    // "where WORD is N" or "where WORD passes the count bound B"
  std::optional<std::uint64_t> count_value;  // N
  std::optional<std::uint64_t> count_bound;  // B (nothing in a trace that does not say it)
};
EvidenceClaim evidence_claim(std::string_view what);

/// The end of a replayed trace, for check_trace_end: what replay derived.
struct ReplayedEnd {
  enum class Kind { colony, robot, swarm } kind = Kind::colony;
  std::string unit = "step";        // "step" or "tick"
  std::vector<std::string> states;  // the state after each step as text, [0] the initial one
  std::string final_text;           // the last state as `final` writes it
  bool error = false;               // the last state is an error state
  bool halted = false;              // colony: no step applies; robot: it halted; swarm: every follower halted
  bool terminal = false;            // the last state has no successor
  std::string why_not_halted;       // "agent 'x' can still apply program 2"
  std::string why_not_terminal;     // "tick ... can follow"
  /// Checks the claim of count_word, count_value and count_bound (see
  /// count_claim in robot_trace.hpp); returns why not, empty when it holds.
  std::function<std::string(const EvidenceClaim& claim)> check_count;
};
/// Checks an evidence trace's `result`, `loop_start`, `final` and
/// `evidence` against what replay derived; returns the loop_start (checked).
std::optional<std::uint64_t> check_trace_end(const nlohmann::json& trace, const ReplayedEnd& end);

}  // namespace xpmc::cli
