#include "controller_input.hpp"

#include <ostream>

#include <fmt/format.h>

namespace xpmc::cli {

bool names_fsm(const std::string& spec) { return spec.starts_with("fsm:") || spec.ends_with(".toml"); }

std::unique_ptr<ControllerInput> read_controller(const std::string& spec, bool strict,
                                                 const ExpansionOptions& expansion, std::ostream& err) {
  auto in = std::make_unique<ControllerInput>();
  in->spec = spec;
  if (spec.starts_with("fsm:")) {
    const std::string name = spec.substr(4);
    in->fsm = kilobot::builtin_fsm(name);
    if (!in->fsm) {
      std::string known;
      for (auto n : kilobot::builtin_fsm_names()) known += fmt::format("{}fsm:{}", known.empty() ? "" : ", ", n);
      err << fmt::format("xpmc: error: there is no built-in FSM '{}' (the built-in ones: {})\n", name, known);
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
    in->fsm = kilobot::parse_fsm(*in->fsm_file, d);
    err << model::render(d, *in->fsm_file);
    if (!in->fsm || d.has_errors()) {
      err << fmt::format("{}: {} error{}\n", spec, d.error_count(), d.error_count() == 1 ? "" : "s");
      return nullptr;
    }
    return in;
  }
  in->colony = read_runnable(spec, strict, expansion, err);
  if (!in->colony) return nullptr;
  return in;
}

}  // namespace xpmc::cli
