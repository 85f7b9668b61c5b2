// The xpmc binary: parses the command line and hands over to the library.
#include <malloc.h>
#include <unistd.h>

#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <CLI/CLI.hpp>

#include "check_command.hpp"
#include "diff_command.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"
#include "json_errors.hpp"
#include "output_file.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "simulate_command.hpp"
#include "verify_command.hpp"
#include "version.hpp"

namespace {

// The document and version a command's --json writes ("export firmware",
// "verify", ...), for an error found before the command runs.
std::optional<std::pair<const char*, int>> json_format(const std::string& command) {
  if (command == "simulate") return std::pair{"xpmc-trace", 1};
  if (command == "verify") return std::pair{"xpmc-verify", 2};
  if (command == "diff") return std::pair{"xpmc-diff", 1};
  if (command == "export firmware") return std::pair{"xpmc-firmware", 1};
  if (command == "export promela") return std::pair{"xpmc-export", 1};
  if (command == "render") return std::pair{"xpmc-render", 1};
  if (command == "report") return std::pair{"xpmc-report", 1};
  return std::nullopt;
}

// Whether the command's stdout is text for a person (escaped for the
// terminal), not a document for a program (JSON, Lulu, Promela).
bool human_stdout(const CLI::App* check_cmd, const xpmc::cli::CheckOptions& check, const CLI::App* simulate_cmd,
                  const xpmc::cli::SimulateOptions& simulate, const CLI::App* verify_cmd,
                  const xpmc::cli::VerifyOptions& verify, const CLI::App* diff_cmd, const xpmc::cli::DiffOptions& diff,
                  const CLI::App* export_cmd, const xpmc::cli::ExportOptions& export_options,
                  const CLI::App* render_cmd, const xpmc::cli::RenderOptions& render, const CLI::App* report_cmd,
                  const xpmc::cli::ReportOptions& report) {
  if (check_cmd->parsed()) return !check.json && !check.print && !check.expand;
  if (simulate_cmd->parsed()) return !simulate.json;
  if (verify_cmd->parsed()) return !verify.json;
  if (diff_cmd->parsed()) return !diff.json;
  if (export_cmd->parsed()) {
    if (export_options.format == "firmware") return !export_options.firmware.json;
    return !export_options.promela.json && !export_options.promela.output.empty();  // else the model itself
  }
  if (render_cmd->parsed()) return !render.json;
  if (report_cmd->parsed()) return !report.json;
  return true;
}

int run(int argc, char** argv, std::ostream& out, std::ostream& err, xpmc::cli::DescriptorBuffer& out_buffer) {
  CLI::App app{"xpmc: verifier of P colony / XP colony robot controllers written in Lulu"};
  app.set_version_flag("--version", std::string("xpmc ") + xpmc::cli::kXpmcVersion);
  app.require_subcommand(1);

  xpmc::cli::CheckOptions check;
  CLI::App* check_cmd = xpmc::cli::add_check_command(app, check);
  xpmc::cli::SimulateOptions simulate;
  CLI::App* simulate_cmd = xpmc::cli::add_simulate_command(app, simulate);
  xpmc::cli::VerifyOptions verify;
  CLI::App* verify_cmd = xpmc::cli::add_verify_command(app, verify);
  xpmc::cli::DiffOptions diff;
  CLI::App* diff_cmd = xpmc::cli::add_diff_command(app, diff);
  xpmc::cli::ExportOptions export_options;
  CLI::App* export_cmd = xpmc::cli::add_export_command(app, export_options);
  xpmc::cli::RenderOptions render;
  CLI::App* render_cmd = xpmc::cli::add_render_command(app, render);
  xpmc::cli::ReportOptions report;
  CLI::App* report_cmd = xpmc::cli::add_report_command(app, report);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    app.exit(e, out, err);
    // a --json run writes a document also when its command line is wrong
    std::string command = argc > 1 ? argv[1] : "";
    if (command == "export" && argc > 2) command += std::string(" ") + argv[2];
    for (int i = 1; i < argc; ++i) {
      if (std::string_view(argv[i]) != "--json") continue;
      if (const auto f = json_format(command)) {
        out << xpmc::cli::json_document(xpmc::cli::error_document(
            f->first, f->second,
            nlohmann::json::array({{{"severity", "error"}, {"message", e.what()}, {"file", nullptr}, {"line", nullptr},
                                    {"column", nullptr}}})));
      }
      break;
    }
    return xpmc::cli::kExitBadInput;
  }
  out_buffer.set_escape(human_stdout(check_cmd, check, simulate_cmd, simulate, verify_cmd, verify, diff_cmd, diff,
                                      export_cmd, export_options, render_cmd, render, report_cmd, report));
  // Every --json run writes one document: on bad input, the error document
  // of its format (json_errors.hpp).
  using xpmc::cli::run_with_json_errors;
  if (check_cmd->parsed()) {  // its own document says "error"
    return xpmc::cli::run_within_memory([&](auto& o, auto& e) { return xpmc::cli::run_check(check, o, e); }, out,
                                        err);
  }
  if (simulate_cmd->parsed()) {
    return run_with_json_errors(simulate.json, "xpmc-trace", 1,
                                [&](auto& o, auto& e) { return xpmc::cli::run_simulate(simulate, o, e); }, out, err);
  }
  if (verify_cmd->parsed()) {
    return run_with_json_errors(verify.json, "xpmc-verify", 2,
                                [&](auto& o, auto& e) { return xpmc::cli::run_verify(verify, o, e); }, out, err);
  }
  if (diff_cmd->parsed()) {
    return run_with_json_errors(diff.json, "xpmc-diff", 1,
                                [&](auto& o, auto& e) { return xpmc::cli::run_diff(diff, o, e); }, out, err);
  }
  if (export_cmd->parsed()) {
    const bool firmware = export_options.format == "firmware";
    return run_with_json_errors(firmware ? export_options.firmware.json : export_options.promela.json,
                                firmware ? "xpmc-firmware" : "xpmc-export", 1,
                                [&](auto& o, auto& e) { return xpmc::cli::run_export(export_options, o, e); }, out,
                                err);
  }
  if (render_cmd->parsed()) {
    return run_with_json_errors(render.json, "xpmc-render", 1,
                                [&](auto& o, auto& e) { return xpmc::cli::run_render(render, o, e); }, out, err);
  }
  if (report_cmd->parsed()) {
    return run_with_json_errors(report.json, "xpmc-report", 1,
                                [&](auto& o, auto& e) { return xpmc::cli::run_report(report, o, e); }, out, err);
  }
  return xpmc::cli::kExitBadInput;
}

}  // namespace

// The commands write to stdout and stderr through DescriptorBuffers
// (output_file.hpp): stderr always escaped for the terminal, stdout when it
// is text for a person; a failed write or close of stdout is an error
// (exit 2), whatever the command found.
int main(int argc, char** argv) {
  // Large blocks (1 MiB and more) always from mmap, so that freeing one
  // returns it to the system: the resident set follows the counted heap
  // that --max-memory limits (model/heap.hpp), instead of keeping freed
  // tables (glibc's threshold otherwise rises with each such free).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  xpmc::cli::reserve_standard_descriptors();
  xpmc::cli::DescriptorBuffer out_buffer(STDOUT_FILENO, isatty(STDOUT_FILENO) == 1);
  xpmc::cli::DescriptorBuffer err_buffer(STDERR_FILENO, true);
  err_buffer.set_escape(true);
  std::ostream out(&out_buffer), err(&err_buffer);
  err.setf(std::ios::unitbuf);
  int code = run(argc, argv, out, err, out_buffer);
  out.flush();
  if (const std::string failed = out_buffer.finish(); !failed.empty()) {
    err << "xpmc: error: cannot write the output to stdout: " << failed << "\n";
    code = xpmc::cli::kExitBadInput;
  }
  err.flush();
  return code;
}
