// Reading a robot controller named on the command line: a Lulu colony
// (FILE.lulu, read as every command reads a model), an FSM file
// (FILE.toml, docs/fsm.md) or a built-in FSM by name (fsm:segregation);
// and that controller in one robot's loop (`xpmc diff`, `xpmc render --view
// diff|quotient`).
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "model_input.hpp"
#include "robot_trace.hpp"
#include "xpmc/fsm_export/controller_lts.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace xpmc::cli {

struct ControllerInput {
  std::string spec;                           // as given
  std::unique_ptr<RunnableModel> colony;      // a colony, or
  std::optional<kilobot::Fsm> fsm;            // an FSM
  std::unique_ptr<model::SourceFile> fsm_file;  // the FSM's file (none for a built-in)
  bool builtin = false;

  bool is_fsm() const noexcept { return fsm.has_value(); }
  kilobot::Controller controller() const {
    return is_fsm() ? kilobot::Controller{nullptr, &*fsm} : kilobot::Controller{colony->compiled.get(), nullptr};
  }
  /// "colony", "FSM", "built-in FSM".
  std::string kind() const { return !is_fsm() ? "colony" : builtin ? "built-in FSM" : "FSM"; }
};

/// Whether `spec` names an FSM (fsm:NAME or a .toml file) rather than a colony.
bool names_fsm(const std::string& spec);

/// Reads the controller; prints located diagnostics on `err` and returns
/// nothing on an error (an unknown built-in lists the known ones). Polls
/// `stop` while it reads and throws model::Stopped when it says to stop.
std::unique_ptr<ControllerInput> read_controller(const std::string& spec, bool strict,
                                                 const ExpansionOptions& expansion, std::ostream& err,
                                                 const model::StopCheck& stop = {});

/// The profile and scenario files of one robot (read_robot_setup); a swarm
/// scenario is refused with `xpmc: error: SCENARIO: <refusal>`, the
/// refusal saying what needs one robot. Reports on `err`; nothing on an error.
std::optional<RobotSetup> read_one_robot_setup(const std::string& profile_path, const std::string& scenario_path,
                                               std::string_view refusal, std::ostream& err);

/// `--observe`: a comma list of led, motion, sent; nothing for anything else.
std::optional<fsm_export::Observe> parse_observe(const std::string& text);

/// The controller in one robot's loop under `scenario`. The loop's problems
/// are printed on `err`, located in `where` (the scenario's file) when
/// given; nothing is returned when one is an error.
std::unique_ptr<kilobot::RobotLoop> controller_loop(const ControllerInput& controller, const kilobot::Profile& profile,
                                                    model::Mode mode, const kilobot::Scenario& scenario,
                                                    const model::SourceFile* where, std::ostream& err);

}  // namespace xpmc::cli
