// Reading a robot controller named on the command line: a Lulu colony
// (FILE.lulu, read as every command reads a model), an FSM file
// (FILE.toml, docs/fsm.md) or a built-in FSM by name (fsm:segregation).
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "model_input.hpp"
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
/// nothing on an error (an unknown built-in lists the known ones).
std::unique_ptr<ControllerInput> read_controller(const std::string& spec, bool strict,
                                                 const ExpansionOptions& expansion, std::ostream& err);

}  // namespace xpmc::cli
