#include "check_command.hpp"

#include <optional>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "exit_codes.hpp"
#include "output_file.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/printer.hpp"
#include "xpmc/model/summary.hpp"
#include "xpmc/model/wildcard.hpp"

namespace xpmc::cli {

namespace {

using model::Severity;

struct WildcardName {
  std::uint8_t flag;
  const char* json;
  const char* text;
};
constexpr WildcardName kWildcardNames[] = {
    {model::kWildcardStar, "*", "'*' (every robot id)"},
    {model::kWildcardId, "%id", "'%id' (the robot's own id)"},
    {model::kWildcardWAll, "_W_ALL", "'_W_ALL' (every robot id but its own)"},
    {model::kWildcardWId, "_W_ID", "'_W_ID' (the robot's own id)"},
};

nlohmann::json location_json(const model::SourceRange& r) {
  return {{"line", r.begin.line}, {"column", r.begin.column}, {"length", r.length}};
}

nlohmann::json diagnostics_json(const model::Diagnostics& diagnostics, const std::string& file) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : diagnostics.all()) {
    nlohmann::json j = {{"severity", model::to_string(d.severity)},
                        {"code", d.code},
                        {"message", d.message},
                        {"file", file},
                        {"location", location_json(d.range)}};
    nlohmann::json notes = nlohmann::json::array();
    for (const auto& n : d.notes) notes.push_back({{"message", n.message}, {"location", location_json(n.range)}});
    j["notes"] = std::move(notes);
    out.push_back(std::move(j));
  }
  return out;
}

nlohmann::json summary_json(const model::Summary& s) {
  nlohmann::json colonies = nlohmann::json::array();
  for (const auto& c : s.colonies) {
    nlohmann::json agents = nlohmann::json::array();
    for (const auto& a : c.agents) {
      agents.push_back({{"name", a.name},
                        {"objects", a.objects},
                        {"initial", a.initial},
                        {"programs", a.programs},
                        {"checking_rules", a.checking_rules}});
    }
    nlohmann::json rules = nlohmann::json::object();
    for (const auto& k : model::kRuleKinds) rules[std::string(k.name)] = c.rules_by_kind[static_cast<std::size_t>(k.kind)];
    colonies.push_back({{"name", c.name},
                        {"capacity", c.capacity},
                        {"alphabet_size", c.alphabet_size},
                        {"env_objects", c.env_objects},
                        {"programs", c.programs},
                        {"rules", std::move(rules)},
                        {"agents", std::move(agents)}});
  }
  nlohmann::json wildcards = nlohmann::json::array();
  for (const auto& w : kWildcardNames) {
    if (s.wildcards & w.flag) wildcards.push_back(w.json);
  }
  nlohmann::json j = {{"kind", s.kind == model::ModelKind::swarm ? "swarm" : "colony"},
                      {"name", s.name},
                      {"colonies", std::move(colonies)},
                      {"wildcards", std::move(wildcards)}};
  if (s.kind == model::ModelKind::swarm) {
    j["global_env_objects"] = s.global_env_objects;
    j["in_global_env_objects"] = s.in_global_env_objects;
    j["out_global_env_objects"] = s.out_global_env_objects;
  }
  return j;
}

std::string plural(std::size_t n, std::string_view word) {
  return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s");
}

void print_summary(const model::Summary& s, const model::Diagnostics& diagnostics, const std::string& file,
                   std::ostream& out) {
  out << fmt::format("{}: {} '{}' with {}; {}, {}\n", file, s.kind == model::ModelKind::swarm ? "P swarm" : "P colony",
                     s.name, plural(s.colonies.size(), "colony").replace(0, 0, ""),
                     plural(diagnostics.error_count(), "error"), plural(diagnostics.warning_count(), "warning"));
  for (const auto& c : s.colonies) {
    out << fmt::format("\ncolony {}: capacity n = {}, {}, {}, alphabet of {}, {} in env\n", c.name, c.capacity,
                       plural(c.agents.size(), "agent"), plural(c.programs, "program"),
                       plural(c.alphabet_size, "object"), plural(c.env_objects, "object"));
    std::string rules;
    for (const auto& k : model::kRuleKinds) {
      const auto n = c.rules_by_kind[static_cast<std::size_t>(k.kind)];
      if (n == 0) continue;
      rules += fmt::format("{}{} {} ({})", rules.empty() ? "" : ", ", n, k.name, k.op);
    }
    out << fmt::format("  rules: {}\n", rules.empty() ? "none" : rules);
    std::size_t name_width = 5, initial_width = 7;
    for (const auto& a : c.agents) {
      name_width = std::max(name_width, a.name.size());
      initial_width = std::max(initial_width, a.initial.size());
    }
    out << fmt::format("  {:<{}}  {:<{}}  {:>8}  {:>8}\n", "agent", name_width, "initial", initial_width, "programs",
                       "checking");
    for (const auto& a : c.agents) {
      out << fmt::format("  {:<{}}  {:<{}}  {:>8}  {:>8}\n", a.name, name_width, a.initial, initial_width, a.programs,
                         a.checking_rules);
    }
  }
  if (s.kind == model::ModelKind::swarm) {
    out << fmt::format("\nglobal environments: global_env {}, in_global_env {}, out_global_env {}\n",
                       plural(s.global_env_objects, "object"), plural(s.in_global_env_objects, "object"),
                       plural(s.out_global_env_objects, "object"));
  }
  std::string wildcards;
  for (const auto& w : kWildcardNames) {
    if (s.wildcards & w.flag) wildcards += fmt::format("{}{}", wildcards.empty() ? "" : ", ", w.text);
  }
  out << fmt::format("wildcards: {}\n", wildcards.empty() ? "none" : wildcards);
}

}  // namespace

CLI::App* add_check_command(CLI::App& app, CheckOptions& options) {
  CLI::App* cmd = app.add_subcommand("check", "Parse and validate a Lulu file, and summarise the model");
  cmd->add_option("FILE", options.file, "Lulu file (.lulu)")->required();
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_flag("--print", options.print, "Print the model as canonical Lulu instead of the summary");
  cmd->add_flag("--json", options.json, "Print a JSON document instead of text");
  cmd->add_flag("--expand", options.expand,
                "Print the model as canonical Lulu with its wildcards expanded (see --robots, --id, --wildcards)");
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

int run_check(const CheckOptions& options, std::ostream& out, std::ostream& err) {
  std::string read_error;
  auto source = model::read_source_file(options.file, read_error);
  if (!source) {
    if (options.json) {
      out << json_document({{"format", "xpmc-check"}, {"version", 1}, {"file", options.file}, {"status", "error"},
                            {"error", read_error}});
    } else {
      err << fmt::format("xpmc: error: {}\n", read_error);
    }
    return kExitBadInput;
  }
  const model::LoadResult result = model::load(*source, [&] { model::LoadOptions o; o.strict = options.strict; return o; }());
  bool ok = result.ok();
  std::optional<model::Model> expanded;
  model::ExpandOptions used;
  std::ostringstream expand_err;
  if (ok && options.expand) {
    expanded.emplace();
    if (!expand_model(*result.model, *source, options.expansion, *expanded, used, expand_err)) {
      expanded.reset();
      ok = false;
    }
  }
  const auto expanded_text = [&] {
    return fmt::format("# expanded by xpmc: robot ids 0..{}, own id {}, '*' takes {}\n", used.robots - 1, used.own_id,
                       model::to_string(used.flavour)) +
           model::print(*expanded);
  };
  if (options.json) {
    nlohmann::json j = {{"format", "xpmc-check"},
                        {"version", 1},
                        {"file", options.file},
                        {"status", ok ? "ok" : "error"},
                        {"strict", options.strict},
                        {"errors", result.diagnostics.error_count()},
                        {"warnings", result.diagnostics.warning_count()},
                        {"diagnostics", diagnostics_json(result.diagnostics, options.file)}};
    if (result.model) j["model"] = summary_json(model::summarize(*result.model));
    if (ok && options.print) j["canonical"] = model::print(*result.model);
    if (expanded) {
      j["expanded"] = expanded_text();
      j["expansion"] = {{"robots", used.robots}, {"id", used.own_id}, {"wildcards", model::to_string(used.flavour)}};
    }
    if (!expand_err.str().empty()) j["expand_error"] = expand_err.str();
    out << json_document(j);
    return ok ? kExitHolds : kExitBadInput;
  }
  err << model::render(result.diagnostics, *source) << expand_err.str();
  if (!ok) {
    err << fmt::format("{}: {}, {}\n", options.file, plural(result.diagnostics.error_count(), "error"),
                       plural(result.diagnostics.warning_count(), "warning"));
    return kExitBadInput;
  }
  if (expanded) {
    out << expanded_text();
  } else if (options.print) {
    out << model::print(*result.model);
  } else {
    print_summary(model::summarize(*result.model), result.diagnostics, options.file, out);
  }
  return kExitHolds;
}

}  // namespace xpmc::cli
