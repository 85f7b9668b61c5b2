#include "export_command.hpp"

#include <fstream>
#include <ostream>

#include <fmt/format.h>

#include "exit_codes.hpp"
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
  add_expansion_options(promela, p.expansion);
  promela->callback([&options] { options.format = "promela"; });
  return cmd;
}

int run_export(const ExportOptions& options, std::ostream& out, std::ostream& err) {
  if (options.format == "promela") return run_export_promela(options.promela, out, err);
  err << fmt::format("xpmc: error: unknown export format '{}'\n", options.format);
  return kExitBadInput;
}

int run_export_promela(const ExportPromelaOptions& options, std::ostream& out, std::ostream& err) {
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
  if (options.output.empty()) {
    out << text;
    return kExitHolds;
  }
  std::ofstream file(options.output, std::ios::binary);
  file << text;
  file.close();
  if (!file) {
    err << fmt::format("xpmc: error: cannot write '{}'\n", options.output);
    return kExitBadInput;
  }
  out << fmt::format("wrote {}: Promela model of {} (mode lulu)\n"
                     "check it with: spin -a {} && cc -O2 -DSAFETY -o pan pan.c && ./pan -c0\n",
                     options.output, options.file, options.output);
  return kExitHolds;
}

}  // namespace xpmc::cli
