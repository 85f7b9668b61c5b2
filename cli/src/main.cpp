// The xpmc binary: parses the command line and hands over to the library.
#include <iostream>

#include <CLI/CLI.hpp>

#include "check_command.hpp"
#include "diff_command.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "simulate_command.hpp"
#include "verify_command.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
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
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return xpmc::cli::kExitBadInput;
  }
  if (check_cmd->parsed()) return xpmc::cli::run_check(check, std::cout, std::cerr);
  if (simulate_cmd->parsed()) return xpmc::cli::run_simulate(simulate, std::cout, std::cerr);
  if (verify_cmd->parsed()) return xpmc::cli::run_verify(verify, std::cout, std::cerr);
  if (diff_cmd->parsed()) return xpmc::cli::run_diff(diff, std::cout, std::cerr);
  if (export_cmd->parsed()) return xpmc::cli::run_export(export_options, std::cout, std::cerr);
  if (render_cmd->parsed()) return xpmc::cli::run_render(render, std::cout, std::cerr);
  if (report_cmd->parsed()) return xpmc::cli::run_report(report, std::cout, std::cerr);
  return xpmc::cli::kExitBadInput;
}
