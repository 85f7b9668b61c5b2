// How a run of a colony is written: per step the programs each agent ran
// and what changed, as text, and the replayable `xpmc-trace` JSON document
// that `xpmc simulate --json` writes and `--replay` reads (also written by
// `xpmc verify` for every counterexample and witness).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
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

}  // namespace xpmc::cli
