#include "controller_input.hpp"

#include <ostream>
#include <sstream>

#include <fmt/format.h>

#include "xpmc/model/suggest.hpp"

namespace xpmc::cli {

bool names_fsm(const std::string& spec) { return spec.starts_with("fsm:") || spec.ends_with(".toml"); }

std::unique_ptr<ControllerInput> read_controller(const std::string& spec, bool strict,
                                                 const ExpansionOptions& expansion, std::ostream& err,
                                                 const model::StopCheck& stop) {
  auto in = std::make_unique<ControllerInput>();
  in->spec = spec;
  if (spec.starts_with("fsm:")) {
    const std::string name = spec.substr(4);
    in->fsm = kilobot::builtin_fsm(name);
    if (!in->fsm) {
      std::string known;
      for (auto n : kilobot::builtin_fsm_names()) known += fmt::format("{}fsm:{}", known.empty() ? "" : ", ", n);
      err << fmt::format("xpmc: error: there is no built-in FSM '{}'{} (the built-in ones: {})\n", name,
                         model::did_you_mean(name, kilobot::builtin_fsm_names()), known);
      return nullptr;
    }
    in->builtin = true;
    return in;
  }
  if (names_fsm(spec)) {
    std::string why;
    auto file = model::read_source_file(spec, why);
    if (!file) {
      err << fmt::format("xpmc: error: {}\n", why);
      return nullptr;
    }
    in->fsm_file = std::make_unique<model::SourceFile>(std::move(*file));
    model::Diagnostics d;
    in->fsm = kilobot::parse_fsm(*in->fsm_file, d, stop);
    err << model::render(d, *in->fsm_file);
    if (!in->fsm || d.has_errors()) {
      err << fmt::format("{}: {} error{}\n", spec, d.error_count(), d.error_count() == 1 ? "" : "s");
      return nullptr;
    }
    return in;
  }
  in->colony = read_runnable(spec, strict, expansion, err, stop);
  if (!in->colony) return nullptr;
  return in;
}

std::optional<RobotSetup> read_one_robot_setup(const std::string& profile_path, const std::string& scenario_path,
                                               std::string_view refusal, std::ostream& err) {
  auto setup = read_robot_setup(profile_path, scenario_path, err);
  if (!setup) return std::nullopt;
  if (setup->scenario.swarm()) {
    err << fmt::format("xpmc: error: {}: {}\n", scenario_path, refusal);
    return std::nullopt;
  }
  return setup;
}

std::optional<fsm_export::Observe> parse_observe(const std::string& text) {
  fsm_export::Observe o{false, false, false};
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "led") {
      o.led = true;
    } else if (item == "motion") {
      o.motion = true;
    } else if (item == "sent") {
      o.sent = true;
    } else {
      return std::nullopt;
    }
  }
  if (!o.led && !o.motion && !o.sent) return std::nullopt;
  return o;
}

std::unique_ptr<kilobot::RobotLoop> controller_loop(const ControllerInput& controller, const kilobot::Profile& profile,
                                                    model::Mode mode, const kilobot::Scenario& scenario,
                                                    const model::SourceFile* where, std::ostream& err) {
  model::Diagnostics d;
  auto loop = std::make_unique<kilobot::RobotLoop>(controller.controller(), profile, mode, scenario, d);
  if (where) {
    err << model::render(d, *where);
  } else {
    for (const auto& x : d.all()) err << fmt::format("xpmc: {}: {}\n", x.code, x.message);
  }
  if (d.has_errors()) return nullptr;
  return loop;
}

}  // namespace xpmc::cli
