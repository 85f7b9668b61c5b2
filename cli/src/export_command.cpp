#include "export_command.hpp"
#include "run_limits.hpp"

#include <ostream>

#include <algorithm>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"
#include "output_file.hpp"
#include "xpmc/fsm_export/promela.hpp"

namespace xpmc::cli {

CLI::App* add_export_command(CLI::App& app, ExportOptions& options) {
  CLI::App* cmd = app.add_subcommand("export", "Write the model in another tool's language");
  cmd->require_subcommand(1);

  CLI::App* promela = cmd->add_subcommand(
      "promela", "A Promela model for SPIN with exactly the reachable configurations of mode lulu");
  ExportPromelaOptions& p = options.promela;
  promela->add_option("FILE", p.file, "Lulu file (.lulu)")->required();
  promela->add_option("-o,--output", p.output, "Write the Promela model here instead of stdout");
  promela->add_flag("--strict", p.strict, "Treat every Lulu leniency as an error");
  promela->add_flag("--no-assert", p.no_assert, "Leave out the assert that makes pan report error configurations");
  promela->add_flag("--end-label", p.end_label,
                    "Label the loop head 'end': halted configurations become valid end states");
  promela->add_flag("--print-states", p.print_states,
                    "Print every configuration a step reaches (SPIN simulations; pan built with -DPRINTF)");
  promela->add_flag("--json", p.json,
                    "Print what was written as JSON (format xpmc-export); without -o the model is in it");
  add_expansion_options(promela, p.expansion);
  promela->callback([&options] { options.format = "promela"; });

  CLI::App* firmware = cmd->add_subcommand(
      "firmware", "C99 tables and runtime for the Kilobot (AVR) of a verified robot colony (docs/firmware.md)");
  ExportFirmwareOptions& f = options.firmware;
  firmware->add_option("FILE", f.file, "Lulu file (.lulu): the robot's colony")->required();
  firmware->add_option("--props", f.property_files,
                       "Property file checked before exporting (docs/properties.md); may repeat");
  firmware->add_option("-o,--output", f.output, "Directory to write the firmware files into")->required();
  firmware->add_option("--profile", f.profile, "Control-alphabet profile file (TOML, docs/kilobot.md)");
  firmware->add_flag("--unverified", f.unverified,
                     "Export even when a property is violated or inconclusive (or none is given); the files say so");
  firmware->add_option("--max-states", f.max_states, "Stop each exploration after this many states (0: no limit)")
      ->check(whole_number<std::uint64_t>());
  firmware->add_option("--time-limit", f.time_limit, "Stop each exploration after this many seconds (0: none)")
      ->check(seconds());
  firmware->add_flag("--strict", f.strict, "Treat every Lulu leniency as an error");
  firmware->add_flag("--progress", f.progress, "Show the verification's progress on stderr");
  firmware->add_flag("--json", f.json, "Print what was verified and written as JSON (format xpmc-firmware)");
  add_expansion_options(firmware, f.expansion);
  firmware->callback([&options] { options.format = "firmware"; });
  return cmd;
}

int run_export(const ExportOptions& options, std::ostream& out, std::ostream& err) {
  if (options.format == "promela") return run_export_promela(options.promela, out, err);
  if (options.format == "firmware") return run_export_firmware(options.firmware, out, err);
  err << fmt::format("xpmc: error: unknown export format '{}'\n", options.format);
  return kExitBadInput;
}

int run_export_promela(const ExportPromelaOptions& options, std::ostream& out, std::ostream& err) {
  const model::InputLog inputs;
  auto runnable = read_runnable(options.file, options.strict, options.expansion, err);
  if (!runnable) return kExitBadInput;
  const model::CompiledModel& m = *runnable->compiled;
  if (auto why = fsm_export::promela_unsupported(m)) {
    err << fmt::format("xpmc: error: {} cannot be exported to Promela: {}\n", options.file, *why);
    return kExitBadInput;
  }
  fsm_export::PromelaOptions promela;
  promela.assert_no_error = !options.no_assert;
  promela.end_label = options.end_label;
  promela.print_states = options.print_states;
  promela.source_name = options.file;
  if (runnable->uses_wildcards) {
    promela.note = fmt::format("Wildcards expanded {} over robots 0..{} (own id {}).",
                               model::to_string(runnable->expansion.flavour), runnable->expansion.robots - 1,
                               runnable->expansion.own_id);
  }
  const std::string text = fsm_export::to_promela(m, promela);
  if (!options.output.empty()) {
    if (const std::string failed = write_file(options.output, text); !failed.empty()) {
      err << fmt::format("xpmc: error: {}\n", failed);
      return kExitBadInput;
    }
  }
  if (options.json) {
    // The same fields as every --json document (docs/json.md): what was
    // exported, how, where to and how big; the text itself when it went
    // nowhere else, so that stdout stays one JSON document.
    nlohmann::json doc = {
        {"format", "xpmc-export"},
        {"version", 1},
        {"export", "promela"},
        {"file", options.file},
        {"mode", "lulu"},
        {"expansion",
         {{"robots", runnable->expansion.robots},
          {"id", runnable->expansion.own_id},
          {"wildcards", std::string(model::to_string(runnable->expansion.flavour))},
          {"used", runnable->uses_wildcards}}},
        {"options",
         {{"assert", promela.assert_no_error}, {"end_label", promela.end_label}, {"print_states", promela.print_states}}},
        {"output", options.output.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.output)},
        {"bytes", text.size()},
        {"lines", static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'))}};
    if (options.output.empty()) doc["text"] = text;
    out << json_document(doc);
    return kExitHolds;
  }
  if (options.output.empty()) {
    out << text;
    return kExitHolds;
  }
  out << fmt::format("wrote {}: Promela model of {} (mode lulu)\n"
                     "check it with: spin -a {} && cc -O2 -DSAFETY -o pan pan.c && ./pan -c0\n",
                     options.output, options.file, options.output);
  return kExitHolds;
}

}  // namespace xpmc::cli
