// `xpmc export FORMAT FILE`: writes the model in another tool's language.
// `export promela` gives a Promela model for SPIN with exactly the
// reachable configurations of mode lulu (fsm_export/promela.hpp,
// docs/promela.md); further formats are further sub-subcommands.
#pragma once

#include <iosfwd>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "model_input.hpp"

namespace xpmc::cli {

struct ExportPromelaOptions {
  std::string file{};
  std::string output{};  // -o; stdout when empty
  bool strict = false;
  bool no_assert = false;
  bool end_label = false;
  bool print_states = false;
  bool json = false;  // a summary of what was written (docs/json.md), the model in it without -o
  ExpansionOptions expansion{};
};

/// `xpmc export firmware` (docs/firmware.md).
struct ExportFirmwareOptions {
  std::string file{};
  std::vector<std::string> property_files{};  // --props
  std::string output{};                       // -o DIR
  std::string profile{};                      // a profile file; empty: the built-in Kilobot one
  bool unverified = false;                    // export even when a property fails or is inconclusive
  bool strict = false;
  bool json = false;
  bool progress = false;
  std::uint64_t max_states = 0;
  double time_limit = 0;
  ExpansionOptions expansion{};
};

struct ExportOptions {
  std::string format{};  // the sub-subcommand given: "promela" or "firmware"
  ExportPromelaOptions promela{};
  ExportFirmwareOptions firmware{};
};

/// Registers `export` and its sub-subcommands; `options` is filled when
/// one of them is parsed.
CLI::App* add_export_command(CLI::App& app, ExportOptions& options);

/// Runs the export; returns the process exit code (0 written, 2 bad input
/// or a model the format cannot express, with a diagnostic on `err`).
int run_export(const ExportOptions& options, std::ostream& out, std::ostream& err);

/// `xpmc export firmware`: verifies, then writes the tables, the runtime
/// and a Makefile into the output directory. Exit code: 0 written and
/// every property holds; 1 / 3 a property is violated / inconclusive (not
/// written, unless --unverified); 2 bad input; 4 internal error.
int run_export_firmware(const ExportFirmwareOptions& options, std::ostream& out, std::ostream& err);

/// `xpmc export promela`.
int run_export_promela(const ExportPromelaOptions& options, std::ostream& out, std::ostream& err);

}  // namespace xpmc::cli
