// Evidence about a robot in its control loop (`xpmc verify --robot`): the
// ticks of a path, each with its inputs (messages, sensor answers), the
// colony's step and what the robot shows after it, as text and as the
// replayable `xpmc-robot-trace` JSON document that `xpmc simulate --replay`
// checks tick by tick.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model_input.hpp"
#include "trace_format.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/explorer/system.hpp"
#include "xpmc/explorer/trace.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"

namespace xpmc::cli {

/// What `--robot`, `--profile` and `--scenario` read.
struct RobotSetup {
  std::string profile_path;   // empty: the built-in Kilobot profile
  std::string scenario_path;  // empty: free inputs
  kilobot::Profile profile;
  kilobot::Scenario scenario;
  std::unique_ptr<model::SourceFile> profile_file, scenario_file;
};

/// Reads the profile and scenario files; reports on `err` and returns
/// nothing on any error.
std::optional<RobotSetup> read_robot_setup(const std::string& profile_path, const std::string& scenario_path,
                                           std::ostream& err);

struct RobotTrace {
  std::vector<std::vector<std::uint32_t>> states;  // [0] initial
  std::vector<kilobot::TickRecord> ticks;          // ticks[i] leads from states[i] to states[i + 1]
  std::optional<std::size_t> loop_start;
  bool terminal_loop = false;
};

/// The explorer's trace of a robot, its labels read as ticks.
RobotTrace robot_trace(const explorer::Trace& trace, const explorer::RobotSystem& system);
void print_robot_trace(const RobotTrace& trace, const kilobot::RobotLoop& loop, std::ostream& out);
/// `r` is the colony as read (nullptr for an FSM, whose trace names it by `file`).
nlohmann::json robot_trace_json(const RobotTrace& trace, const kilobot::RobotLoop& loop, const RunnableModel* r,
                                const std::string& file, model::Mode mode, const RobotSetup& setup,
                                const std::string& what);

/// The followers' colonies of a swarm scenario: the model itself for each,
/// or, when it uses wildcards, the model expanded with the swarm's size and
/// each follower's index as its id. Empty (reported on `err`) on an error.
struct SwarmModels {
  std::vector<std::unique_ptr<RunnableModel>> owned;
  std::vector<const model::CompiledModel*> models;
};
std::optional<SwarmModels> swarm_models(const RunnableModel& base, const std::string& file, bool strict,
                                        const kilobot::Scenario& scenario, std::ostream& err);

struct SwarmTrace {
  std::vector<std::vector<std::uint32_t>> states;
  std::vector<kilobot::SwarmRecord> ticks;
  std::optional<std::size_t> loop_start;
  bool terminal_loop = false;
};
SwarmTrace swarm_trace(const explorer::Trace& trace, const explorer::SwarmSystem& system);
void print_swarm_trace(const SwarmTrace& trace, const kilobot::SwarmLoop& swarm, std::ostream& out);
nlohmann::json swarm_trace_json(const SwarmTrace& trace, const kilobot::SwarmLoop& swarm, const RunnableModel* r,
                                const std::string& file, model::Mode mode, const RobotSetup& setup,
                                const std::string& what);

/// The `expansion` of a trace, checked, as read_runnable takes it.
ExpansionOptions read_trace_expansion(const nlohmann::json& trace);
/// Checks an evidence text's claim about a count (trace_format.hpp) on the
/// last of `states`: WORD (a word of `system`, as word_text names it) is N
/// there, or passes the count bound B there, having been within it in
/// every earlier state (without B, only this: above its value in every
/// earlier state). Returns why not, empty when it holds.
std::string count_claim(const explorer::TransitionSystem& system,
                        const std::vector<std::span<const std::uint32_t>>& states, const EvidenceClaim& claim);

/// Replays an `xpmc-robot-trace` or `xpmc-swarm-trace`: every tick must be one the loop allows
/// (its inputs within the scenario, its choices applicable) and give the
/// recorded state. Exit code as `xpmc simulate --replay`.
int replay_robot_trace(const nlohmann::json& trace, const std::string& trace_path, const std::string& file,
                       bool strict, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
