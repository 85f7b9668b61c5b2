// `xpmc report` (report_command.hpp, docs/report.md).
#include "report_command.hpp"

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "check_command.hpp"
#include "controller_input.hpp"
#include "diff_command.hpp"
#include "exit_codes.hpp"
#include "output_file.hpp"
#include "report_spec.hpp"
#include "verify_command.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/reports/lts_views.hpp"
#include "xpmc/reports/report.hpp"
#include "xpmc/reports/views.hpp"

namespace xpmc::cli {

CLI::App* add_report_command(CLI::App& app, ReportOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "report", "Verify what a report spec names and write one self-contained HTML page of the results");
  cmd->add_option("SPEC", options.spec, "Report spec (TOML, docs/report.md)")->required();
  cmd->add_option("-o,--output", options.output, "The page to write (.html)")->required();
  cmd->add_flag("--json", options.json, "Print a summary of the report as JSON");
  cmd->add_flag("--progress", options.progress, "Show the verifier's progress on stderr");
  cmd->add_flag("--no-date", options.no_date, "Leave the date out of the page (else SOURCE_DATE_EPOCH's date when set, or now)");
  cmd->add_option("--verify-json", options.verify_json,
                  "Also write the xpmc-verify document of the properties (docs/json.md) to this file");
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

namespace {

// When the page was made: SOURCE_DATE_EPOCH when set (reproducible
// builds' convention), else now.
std::string generated_text(bool no_date) {
  if (no_date) return {};
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(epoch, &end, 10);
    if (end && *end == '\0' && v >= 0) t = static_cast<std::time_t>(v);
  }
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M UTC", &tm);
  return fmt::format("made {}", buffer);
}

// Runs one of the commands for its JSON document; its diagnostics go to
// `err`. Nothing when it failed (bad input, internal error) or printed no
// JSON.
template <class Options, class Run>
std::optional<nlohmann::json> document_of(const Options& options, Run run, int& status, std::ostream& err) {
  std::ostringstream json;
  status = run(options, json, err);
  if (status == kExitBadInput || status == kExitInternal) return std::nullopt;
  try {
    return nlohmann::json::parse(json.str());
  } catch (const nlohmann::json::exception& e) {
    err << fmt::format("xpmc: internal error: a command's JSON does not parse: {}\n", e.what());
    status = kExitInternal;
    return std::nullopt;
  }
}

}  // namespace

int run_report(const ReportOptions& options, std::ostream& out, std::ostream& err) {
  const model::InputLog inputs;
  const std::string extension = std::filesystem::path(options.output).extension().string();
  if (extension != ".html" && extension != ".htm") {
    err << fmt::format("xpmc: error: '{}': the report's name must end in .html\n", options.output);
    return kExitBadInput;
  }
  if (!options.verify_json.empty() && same_output(options.output, options.verify_json)) {
    err << fmt::format("xpmc: error: the page and --verify-json are both '{}'\n", options.output);
    return kExitBadInput;
  }
  std::string read_error;
  auto file = model::read_source_file(options.spec, read_error);
  if (!file) {
    err << fmt::format("xpmc: error: {}\n", read_error);
    return kExitBadInput;
  }
  model::Diagnostics d;
  auto spec = parse_report_spec(*file, d);
  err << model::render(d, *file);
  if (!spec) return kExitBadInput;

  // The controller and the pictures of it.
  auto controller = read_controller(spec->model, options.strict, options.expansion, err);
  if (!controller) return kExitBadInput;
  reports::ReportInput input;
  input.title = spec->title;
  input.version = "xpmc 0.1.0";
  input.generated = generated_text(options.no_date);
  input.max_trace_states = spec->max_trace_states;
  input.inputs.emplace_back("spec", options.spec);
  input.inputs.emplace_back(controller->is_fsm() ? "FSM" : "model", spec->model);
  for (const auto& p : spec->properties) input.inputs.emplace_back("properties", p);
  if (!spec->profile.empty()) input.inputs.emplace_back("profile", spec->profile);
  int status = 0;
  try {
    if (controller->is_fsm()) {
      input.figures.push_back({reports::Figure::Section::model,
                               fmt::format("The FSM {} (states filled with their LED colour)", controller->fsm->name),
                               reports::render(reports::fsm_view(*controller->fsm, ""), reports::Format::svg)});
    } else {
      CheckOptions check;
      check.file = spec->model;
      check.json = true;
      check.strict = options.strict;
      check.expansion = options.expansion;
      auto checked = document_of(check, run_check, status, err);
      if (!checked) return status;
      if (checked->contains("model")) input.model = (*checked)["model"];
      input.figures.push_back(
          {reports::Figure::Section::model,
           "The structure: each agent with its initial objects, the environments, and what each agent puts into "
           "and takes from each of them",
           reports::render(reports::structure_view(*controller->colony->compiled, ""), reports::Format::svg)});
    }
  } catch (const reports::RenderError& e) {
    err << fmt::format("xpmc: error: {}\n", e.what());
    return kExitInternal;
  }

  // The properties.
  VerifyOptions verify;
  verify.file = spec->model;
  verify.property_files = spec->properties;
  verify.mode = spec->mode;
  verify.engine = spec->engine;
  verify.theory = spec->theory;
  verify.depth = spec->depth;
  verify.induction = spec->induction;
  verify.max_states = spec->max_states;
  verify.time_limit = spec->time_limit;
  verify.count_bound = spec->count_bound;
  verify.profile = spec->profile;
  verify.strict = options.strict;
  verify.expansion = options.expansion;
  verify.json = true;
  verify.no_progress = !options.progress;
  verify.progress_given = options.progress;
  int verified = 0;
  auto verdicts = document_of(verify, run_verify, verified, err);
  if (!verdicts) return verified;
  input.verify = std::move(*verdicts);

  // The comparison.
  if (!spec->compare.empty()) {
    DiffOptions diff;
    diff.a = spec->model;
    diff.b = spec->compare;
    diff.observe = spec->observe;
    diff.mode = spec->mode;
    diff.profile = spec->profile;
    diff.scenario = spec->compare_scenario;
    diff.assume = spec->assume;
    diff.strict = options.strict;
    diff.expansion = options.expansion;
    diff.json = true;
    auto compared = compute_diff(diff, err);
    if (!compared) return kExitBadInput;
    input.diff = diff_document(*compared, diff);
    input.inputs.emplace_back("compared with", spec->compare);
    try {
      const auto observe = parse_observe(spec->observe);  // compute_diff has checked it
      const auto& part = compared->parts.at(0);
      const reports::ControllerSide a{spec->model, reports::robot_observations(part.lts_a, *compared->loop_a, *observe)};
      const reports::ControllerSide b{spec->compare, reports::robot_observations(part.lts_b, *compared->loop_b, *observe)};
      reports::LtsViewOptions lo;
      lo.max_nodes = spec->max_nodes;
      auto drawn = reports::diff_view(part, a, b, lo, "");
      input.figures.push_back(
          {reports::Figure::Section::diff,
           fmt::format("The product of the two controllers' trace-minimal LTSs ({} pairs{}): a mismatch (red "
                       "octagon) is what only one side can do next; the shortest distinguishing trace is drawn red "
                       "and numbered",
                       drawn.product_states, drawn.reduced ? ", only the path and its neighbours drawn" : ""),
           reports::render(drawn.drawing, reports::Format::svg)});
      if (compared->b->is_fsm()) {
        input.figures.push_back({reports::Figure::Section::diff, fmt::format("The FSM {}", compared->b->fsm->name),
                                 reports::render(reports::fsm_view(*compared->b->fsm, ""), reports::Format::svg)});
      }
    } catch (const reports::RenderError& e) {
      err << fmt::format("xpmc: error: {}\n", e.what());
      return kExitInternal;
    } catch (const fsm_export::LimitExceeded& e) {
      err << fmt::format("xpmc: {}: the diff picture is left out: the trace minimisation stopped at a limit: {}\n",
                         spec->compare, e.what());
    }
  }

  std::string page;
  try {
    page = reports::html_report(input);
  } catch (const std::exception& e) {  // a document the page cannot read, a picture Graphviz cannot draw
    err << fmt::format("xpmc: internal error: the report cannot be made: {}\n", e.what());
    return kExitInternal;
  }
  // Both outputs are checked against the inputs before either is written.
  for (const std::string& path : {options.output, options.verify_json}) {
    if (path.empty()) continue;
    if (auto input = input_at(path)) {
      err << fmt::format("xpmc: error: refusing to write '{}': it is the same file as the input '{}'\n", path, *input);
      return kExitBadInput;
    }
  }
  if (const std::string failed = write_file(options.output, page); !failed.empty()) {
    err << fmt::format("xpmc: error: {}\n", failed);
    return kExitBadInput;
  }
  if (!options.verify_json.empty()) {
    if (const std::string failed = write_file(options.verify_json, json_document(input.verify)); !failed.empty()) {
      err << fmt::format("xpmc: error: {}\n", failed);
      return kExitBadInput;
    }
  }

  // What was written.
  std::size_t holds = 0, violated = 0, open = 0;
  std::vector<std::string> failed;
  for (const auto& run : input.verify.at("runs")) {
    for (const auto& p : run.at("properties")) {
      const std::string v = p.value("verdict", "");
      holds += v == "holds";
      violated += v == "violated";
      open += v != "holds" && v != "violated";
      if (v != "holds") failed.push_back(fmt::format("{} {}", v, p.value("name", p.value("text", ""))));
    }
  }
  if (options.json) {
    nlohmann::json j = {{"format", "xpmc-report"},
                        {"version", 1},
                        {"spec", options.spec},
                        {"output", options.output},
                        {"bytes", page.size()},
                        {"result", input.verify.value("result", "")},
                        {"holds", holds},
                        {"violated", violated},
                        {"inconclusive", open}};
    nlohmann::json eq = nlohmann::json::array();
    if (input.diff) {
      for (const auto& v : input.diff->at("parts").at(0).at("verdicts")) {
        eq.push_back({{"equivalence", v.at("equivalence")}, {"verdict", v.at("verdict")}});
      }
    }
    j["compare"] = input.diff ? nlohmann::json{{"controller", spec->compare}, {"verdicts", eq}} : nlohmann::json(nullptr);
    out << json_document(j);
  } else {
    out << fmt::format("report {}: {} propert{}: {} hold, {} violated, {} inconclusive\n", spec->model,
                       holds + violated + open, holds + violated + open == 1 ? "y" : "ies", holds, violated, open);
    for (const auto& f : failed) out << "  " << f << "\n";
    if (input.diff) {
      for (const auto& v : input.diff->at("parts").at(0).at("verdicts")) {
        out << fmt::format("  against {}: {} {}\n", spec->compare, v.at("equivalence").get<std::string>(),
                           v.at("verdict").get<std::string>());
      }
    }
    out << fmt::format("written to {} ({} bytes)\n", options.output, page.size());
  }
  return verified;
}

}  // namespace xpmc::cli
