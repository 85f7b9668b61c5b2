#include "verify_command.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <ostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "option_names.hpp"
#include "output_file.hpp"
#include "robot_trace.hpp"
#include "run_limits.hpp"
#include "trace_format.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/explorer/trace.hpp"
#include "xpmc/model/heap.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::cli {

namespace {

namespace ex = xpmc::explorer;
using model::CompiledModel;
using model::Configuration;

// One property source: a file, a --property text, or the defaults.
struct PropertySource {
  const model::SourceFile* file = nullptr;
  std::vector<ex::Property> properties;
  std::unique_ptr<ex::PropertyChecker> checker;
};

// One step of a colony's trace: what the step did and where it led.
struct TraceStep {
  model::StepStatus status = model::StepStatus::finished;
  std::vector<model::AgentChoice> choice;
  model::StepError error;
  Configuration after;
};

struct Trace {
  std::vector<Configuration> configurations;  // [0] initial
  std::vector<TraceStep> steps;
  std::optional<std::size_t> loop_start;      // the configuration after this step recurs at the end
  bool terminal_loop = false;
};

// The explorer's trace of a colony, its labels read as steps.
Trace colony_trace(const ex::Trace& trace, const ex::ColonySystem& system) {
  Trace t;
  for (const auto& s : trace.states) t.configurations.push_back(Configuration{s});
  for (std::size_t i = 0; i < trace.steps(); ++i) {
    auto label = system.step_label(trace.labels[i]);
    t.steps.push_back(TraceStep{label.status, std::move(label.choice), label.error, t.configurations[i + 1]});
  }
  t.loop_start = trace.loop_start;
  t.terminal_loop = trace.terminal_loop;
  return t;
}

nlohmann::json trace_json(const Trace& t, const RunnableModel& r, const std::string& file, model::Mode mode,
                          const std::string& what) {
  const CompiledModel& m = *r.compiled;
  nlohmann::json doc = trace_header(file, mode, r.expansion, r.uses_wildcards, m);
  doc["evidence"] = what;
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < t.steps.size(); ++i) {
    const TraceStep& s = t.steps[i];
    nlohmann::json j = {{"step", i + 1},
                        {"status", model::to_string(s.status)},
                        {"choices", choices_json(m, s.choice)},
                        {"configuration", m.to_text(s.after)}};
    if (s.status == model::StepStatus::error) j["error"] = error_json(m, s.error);
    steps.push_back(std::move(j));
  }
  doc["steps"] = std::move(steps);
  const Configuration& last = t.configurations.back();
  const bool error = last.words[m.status_word()] != 0;
  doc["result"] = error ? "error" : t.terminal_loop ? "halted" : t.loop_start ? "lasso" : "path";
  if (t.loop_start) doc["loop_start"] = *t.loop_start;
  doc["final"] = m.to_text(last);
  return doc;
}

void print_trace(const Trace& t, const CompiledModel& m, std::ostream& out) {
  out << fmt::format("      initial: {}\n", m.to_text(t.configurations.front()));
  constexpr std::size_t kShown = 15;  // a longer text trace shows its first and last steps
  const std::size_t n = t.steps.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (n > 2 * kShown && i == kShown) {
      out << fmt::format("      ... {} steps not shown (every step is in the trace of --trace-dir and --json) ...\n",
                         n - 2 * kShown);
      i = n - kShown - 1;
      continue;
    }
    std::ostringstream step;
    print_step_text(m, i + 1, t.steps[i].status, t.steps[i].choice, t.configurations[i], t.steps[i].after, step);
    std::istringstream lines(step.str());
    for (std::string line; std::getline(lines, line);) out << "      " << line << "\n";
    if (t.steps[i].status == model::StepStatus::error) {
      out << "        " << error_text(m, t.steps[i].error) << "\n";
    }
    if (t.loop_start && i + 1 == t.steps.size() && !t.terminal_loop) {
      out << fmt::format("      (back to the configuration after step {}: the cycle repeats)\n", *t.loop_start);
    }
  }
  if (t.terminal_loop) out << "      (a terminal configuration: it stays so forever)\n";
  out << fmt::format("      final: {}\n", m.to_text(t.configurations.back()));
}

std::string file_stem(const std::string& text) {
  std::string out;
  for (char c : text) {
    out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    if (out.size() >= 40) break;
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "property" : out;
}

// What --trace-dir may hold before it is replaced: trace files as
// write_trace names them ("03-no_error.json").
bool trace_dir_entry(std::string_view entry) {
  std::size_t i = 0;
  while (i < entry.size() && std::isdigit(static_cast<unsigned char>(entry[i]))) ++i;
  if (i < 2 || i >= entry.size() || entry[i] != '-' || !entry.ends_with(".json")) return false;
  const std::string_view stem = entry.substr(i + 1, entry.size() - i - 1 - 5);
  return !stem.empty() && std::all_of(stem.begin(), stem.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

smt::Theory theory_of(const VerifyOptions& o) { return smt::parse_theory(o.theory).value_or(smt::Theory::integer); }

std::string smt_settings(const VerifyOptions& o) {
  return fmt::format("bounded model checking to depth {} with {} counts{}{}{}", o.depth,
                     o.theory == "bv" ? "8-bit (uint8_t)" : "integer", o.induction ? ", k-induction" : "",
                     o.rlimit > 0 ? fmt::format(", {} Z3 units per property", o.rlimit) : "",
                     o.query_time_limit > 0 ? fmt::format(", {} s per property", o.query_time_limit) : "");
}

// The head of one property's entry in the JSON report.
nlohmann::json property_json(const model::SourceFile& file, const ex::Property& p, ex::Verdict verdict,
                             const std::string& message, const std::string& engine) {
  return {{"name", p.name},
          {"kind", std::string(ex::to_string(p.kind))},
          {"text", p.text},
          {"source", fmt::format("{}:{}:{}", file.name(), p.range.begin.line, p.range.begin.column)},
          {"verdict", std::string(ex::to_string(verdict))},
          {"message", message},
          {"engine", engine}};
}

nlohmann::json smt_result_json(const smt::Result& r) {
  nlohmann::json j = {{"verdict", std::string(ex::to_string(r.verdict))},
                      {"message", r.message},
                      {"depth", r.depth},
                      {"seconds", r.seconds}};
  j["induction_k"] = r.induction_k ? nlohmann::json(*r.induction_k) : nlohmann::json(nullptr);
  j["diameter"] = r.diameter ? nlohmann::json(*r.diameter) : nlohmann::json(nullptr);
  return j;
}

}  // namespace

CLI::App* add_verify_command(CLI::App& app, VerifyOptions& options) {
  CLI::App* cmd = app.add_subcommand("verify", "Explore every reachable configuration and check properties");
  cmd->add_option("FILE", options.file,
                  "Lulu file (.lulu), FSM file (.toml, docs/fsm.md) or built-in FSM (fsm:segregation)")
      ->required();
  cmd->add_option("--props", options.property_files, "Property file (docs/properties.md); may repeat");
  cmd->add_option("-p,--property", options.properties, "One property, as in a property file; may repeat");
  cmd->add_option("--mode", options.mode, "Semantics: " + model::kModeNames.alternatives(true))
      ->check(one_of(model::kModeNames));
  cmd->add_option("--search", options.search, "Search order: " + ex::kSearchOrderNames.alternatives(true))
      ->check(one_of(ex::kSearchOrderNames));
  cmd->add_option("--max-states", options.max_states, "Stop after storing this many states (inconclusive)")
      ->check(whole_number<std::uint64_t>());
  cmd->add_option("--max-depth", options.max_depth, "Do not expand states this many steps deep (inconclusive)")
      ->check(whole_number<std::uint32_t>());
  cmd->add_option("--max-memory", options.max_memory,
                  "Stop when the search's own structures pass this size, e.g. 512M, 2G (inconclusive)");
  cmd->add_option("--time-limit", options.time_limit, "Stop after this many seconds (inconclusive)")
      ->check(seconds());
  cmd->add_option("--count-bound", options.count_bound,
                  "Largest environment count explored; a state past it is a 'bound exceeded' finding")
      ->check(whole_number<std::uint32_t>())
      ->check(CLI::Range(1u, 0x7fffffffu));
  cmd->add_flag("--json", options.json, "Print the whole report as JSON, traces included");
  cmd->add_option("--trace-dir", options.trace_dir,
                  "Write each counterexample or witness there as a trace for 'xpmc simulate --replay'");
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_flag("--no-progress", options.no_progress, "No progress line on stderr");
  cmd->add_flag("--progress", options.progress_given, "A progress line on stderr even when it is no terminal");
  cmd->add_flag("--robot", options.robot,
                "Check the colony in its Kilobot control loop: one transition per tick, messages and sensor "
                "answers as inputs (docs/kilobot.md)");
  cmd->add_option("--profile", options.profile, "Control-alphabet profile file (TOML, docs/kilobot.md); implies --robot");
  cmd->add_option("--scenario", options.scenario,
                  "Scenario file restricting the robot's inputs (TOML, docs/kilobot.md); implies --robot");
  cmd->add_option("--engine", options.engine, kEngineNames.alternatives(true))->check(one_of(kEngineNames));
  cmd->add_option("--depth", options.depth, "SMT: check paths of up to this many steps")
      ->check(whole_number(100000u));
  cmd->add_flag("--induction", options.induction,
                "SMT: try k-induction on invariants BMC leaves open, which proves them for every depth");
  cmd->add_option("--theory", options.theory, "SMT: counts as " + smt::kTheoryNames.alternatives(true))
      ->check(one_of(smt::kTheoryNames));
  cmd->add_option("--query-time-limit", options.query_time_limit,
                  "SMT: seconds of solver time per property; past it the property is inconclusive")
      ->check(seconds());
  cmd->add_option("--rlimit", options.rlimit,
                  "SMT: Z3 resource units per property, all its checks together (0: none); deterministic, unlike "
                  "the time limits: the same verdicts on every run")
      ->check(whole_number<std::uint64_t>());
  cmd->add_option("--probe-rlimit", options.probe_rlimit,
                  "SMT: Z3 resource units for the diameter probe, all depths together (0: none)")
      ->check(whole_number<std::uint64_t>())
      ->capture_default_str();
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

namespace {

// Where properties are checked: the colony alone, or the robot in its
// loop with a profile and a scenario (one robot or a swarm).
struct Context {
  bool robot = false;
  std::string profile;   // path, empty: built-in
  std::string scenario;  // path, empty: free inputs
  friend bool operator==(const Context&, const Context&) = default;
};

// Directive lines of a property file (`%robot`, `%scenario PATH`,
// `%colony`): recorded with their line and blanked out, so that the
// parser sees the properties at their own lines and columns.
struct Directive {
  std::uint32_t line;
  Context context;
};

bool read_directives(std::string& text, const std::string& file, const Context& base, std::vector<Directive>& out,
                     std::ostream& err) {
  const auto dir = std::filesystem::path(file).parent_path();
  bool ok = true;
  for (const auto& d : ex::take_directives(text)) {
    Context c = out.empty() ? base : out.back().context;
    if (d.word == "robot" && d.argument.empty()) {
      c.robot = true;
      c.scenario.clear();
    } else if (d.word == "colony" && d.argument.empty()) {
      c = Context{};
    } else if (d.word == "scenario" && !d.argument.empty()) {
      c.robot = true;
      const std::filesystem::path path(d.argument);
      c.scenario = path.is_absolute() ? path.string() : (dir / path).string();
      std::error_code ec;
      if (!std::filesystem::is_regular_file(c.scenario, ec)) {
        // the scenario is read later, once per run: a wrong path is this line's error
        err << fmt::format("{}:{}:{}: error: %scenario names no file '{}'{} [property-directive]\n", file, d.line,
                           d.column, d.argument,
                           c.scenario == d.argument ? std::string() : fmt::format(" (at {})", c.scenario));
        ok = false;
      }
    } else {
      err << fmt::format("{}:{}:{}: error: unknown directive '%{}{}{}': a property file knows %robot, %scenario "
                         "PATH and %colony [property-directive]\n",
                         file, d.line, d.column, d.word, d.argument.empty() ? "" : " ", d.argument);
      ok = false;
    }
    out.push_back({d.line, c});
  }
  return ok;
}

}  // namespace

int run_verify(const VerifyOptions& options, std::ostream& stdout_stream, std::ostream& err) {
  const model::InputLog inputs;
  // With --json the document goes to stdout; the text report goes to
  // stdout without it, or to text_copy beside the document.
  std::ostringstream no_text;
  const bool text = !options.json || options.text_copy != nullptr;
  std::ostream& out = !options.json ? stdout_stream : options.text_copy ? *options.text_copy : no_text;
  bool text_pass = false;  // in the text part of a run that writes both: traces are already written
  const auto mode = mode_option(options.mode, err);
  if (!mode) return kExitBadInput;
  const auto memory_option = max_memory_option(options.max_memory, err);
  if (!memory_option) return kExitBadInput;
  const std::size_t max_memory = *memory_option;
  // --max-memory bounds the whole run (model/heap.hpp): loading and
  // expanding the model, the search, the properties' working sets.
  const model::heap::LimitScope heap_limit(max_memory);
  // --time-limit covers loading too: the readers poll this check, and the
  // search gets what is left of the limit.
  const auto started = std::chrono::steady_clock::now();
  const model::StopCheck stop = model::stop_after(options.time_limit);
  auto stopped_loading = [&] {
    err << fmt::format("xpmc: stopped: time limit reached while loading {} (--time-limit {} s): inconclusive\n",
                       options.file, options.time_limit);
    return kExitInconclusive;
  };
  std::unique_ptr<ControllerInput> controller;
  try {
    controller = read_controller(options.file, options.strict, options.expansion, err, stop);
  } catch (const model::Stopped&) {
    return stopped_loading();
  } catch (const model::heap::LimitReached&) {
    err << fmt::format("xpmc: stopped: the --max-memory limit ({}) was reached while loading {}: inconclusive\n",
                       human_bytes(static_cast<double>(max_memory)), options.file);
    return kExitInconclusive;
  }
  if (!controller) return kExitBadInput;
  const bool fsm = controller->is_fsm();
  RunnableModel* runnable = controller->colony.get();
  // An FSM exists only in a robot's loop: every run is a robot's.
  const Context base{fsm || options.robot || !options.profile.empty() || !options.scenario.empty(), options.profile,
                     options.scenario};

  // Property sources: every file, then every --property, else the defaults;
  // each property in the context its file's directives give it.
  struct Parsed {
    std::unique_ptr<model::SourceFile> file;
    std::vector<ex::Property> properties;
    std::vector<std::size_t> context;  // per property, an index into contexts
  };
  std::vector<Context> contexts;
  auto context_index = [&](const Context& c) {
    auto it = std::find(contexts.begin(), contexts.end(), c);
    if (it != contexts.end()) return static_cast<std::size_t>(it - contexts.begin());
    contexts.push_back(c);
    return contexts.size() - 1;
  };
  std::vector<Parsed> parsed;
  bool bad = false;
  auto add_source = [&](std::string name, std::string text, bool directives) {
    Parsed p;
    std::vector<Directive> found;
    if (directives && !read_directives(text, name, base, found, err)) bad = true;
    p.file = std::make_unique<model::SourceFile>(std::move(name), std::move(text));
    model::Diagnostics diagnostics;
    p.properties = ex::parse_properties(*p.file, diagnostics);
    err << model::render(diagnostics, *p.file);
    if (diagnostics.has_errors()) bad = true;
    for (const auto& prop : p.properties) {
      Context c = base;
      for (const auto& d : found) {
        if (d.line < prop.range.begin.line) c = d.context;
      }
      p.context.push_back(context_index(c));
    }
    parsed.push_back(std::move(p));
  };
  for (const auto& path : options.property_files) {
    std::string why;
    auto file = model::read_source_file(path, why);
    if (!file) {
      err << fmt::format("xpmc: error: {}\n", why);
      return kExitBadInput;
    }
    add_source(path, std::string(file->text()), true);
  }
  for (std::size_t i = 0; i < options.properties.size(); ++i) {
    add_source(fmt::format("<property {}>", i + 1), options.properties[i], false);
  }
  const bool defaults = parsed.empty();
  if (defaults) add_source("<default properties>", fsm ? "deadlock_free;" : "no_error; counts_fit(255);", false);
  if (bad) return kExitBadInput;
  std::size_t property_count = 0;
  for (const auto& s : parsed) property_count += s.properties.size();
  if (property_count == 0) {
    err << "xpmc: error: the property files hold no property\n";
    return kExitBadInput;
  }

  // One run per context: its system, and per source the checker of the
  // properties in that context.
  struct Run {
    Context context;
    std::optional<RobotSetup> setup;
    std::optional<SwarmModels> followers;
    std::unique_ptr<ex::TransitionSystem> system;
    ex::RobotSystem* robot_system = nullptr;
    ex::SwarmSystem* swarm_system = nullptr;
    std::vector<PropertySource> sources;
    std::string smt_skipped;  // --engine both: why the SMT engine does not run here
  };
  std::vector<Run> runs(contexts.size());
  for (std::size_t c = 0; c < contexts.size(); ++c) {
    Run& run = runs[c];
    run.context = contexts[c];
    if (run.context.robot) {
      run.setup = read_robot_setup(run.context.profile, run.context.scenario, err);
      if (!run.setup) return kExitBadInput;
      model::Diagnostics d;
      if (run.setup->scenario.swarm()) {
        std::vector<kilobot::Controller> controllers;
        if (fsm) {
          for (const auto& r : run.setup->scenario.robots) {
            if (!r.leader) controllers.push_back(controller->controller());
          }
        } else {
          run.followers = swarm_models(*runnable, options.file, options.strict, run.setup->scenario, err);
          if (!run.followers) return kExitBadInput;
          for (const auto* fm : run.followers->models) controllers.push_back({fm, nullptr});
        }
        auto ss = std::make_unique<ex::SwarmSystem>(controllers, run.setup->profile, *mode, run.setup->scenario, d);
        run.swarm_system = ss.get();
        run.system = std::move(ss);
      } else {
        auto rs = std::make_unique<ex::RobotSystem>(controller->controller(), run.setup->profile, *mode,
                                                    run.setup->scenario, d);
        run.robot_system = rs.get();
        run.system = std::move(rs);
      }
      if (run.setup->scenario_file) {
        err << model::render(d, *run.setup->scenario_file);
      } else if (runnable) {
        err << model::render(d, *runnable->source);
      } else if (controller->fsm_file) {
        err << model::render(d, *controller->fsm_file);
      } else {
        for (const auto& x : d.all()) err << fmt::format("xpmc: error: {} [{}]\n", x.message, x.code);
      }
      if (d.has_errors()) return kExitBadInput;
    } else if (fsm) {
      err << fmt::format("xpmc: error: {} is an FSM: it runs only in a robot's loop, so %colony properties do not "
                         "apply to it\n",
                         options.file);
      return kExitBadInput;
    } else {
      run.system = std::make_unique<ex::ColonySystem>(*runnable->compiled, *mode);
    }
    for (const auto& p : parsed) {
      PropertySource src;
      for (std::size_t i = 0; i < p.properties.size(); ++i) {
        if (p.context[i] == c) src.properties.push_back(p.properties[i]);
      }
      if (src.properties.empty()) continue;
      model::Diagnostics diagnostics;
      src.checker = ex::PropertyChecker::bind(src.properties, *run.system, diagnostics);
      err << model::render(diagnostics, *p.file);
      if (diagnostics.has_errors()) bad = true;
      src.file = p.file.get();
      run.sources.push_back(std::move(src));
    }
  }
  if (bad) return kExitBadInput;
  if (stop && stop()) return stopped_loading();
  const bool use_smt = options.engine != "explicit";
  if (use_smt) {
    for (auto& run : runs) {
      if (!run.context.robot) continue;
      std::string why;
      if (run.swarm_system) {
        if (auto no = smt::swarm_unsupported(run.swarm_system->swarm(), theory_of(options))) {
          why = *no;
        }
      } else if (auto no = smt::robot_unsupported(run.robot_system->loop(), theory_of(options))) {
        why = *no;
      }
      if (why.empty()) continue;
      if (options.engine == "both") {  // the explorer alone there, saying so
        run.smt_skipped = why;
        continue;
      }
      err << fmt::format("xpmc: error: --engine {}: {}{}: use --engine explicit or both there\n", options.engine,
                         why, run.context.scenario.empty() ? "" : fmt::format(" (scenario {})", run.context.scenario));
      return kExitBadInput;
    }
  }
  const smt::Theory theory = theory_of(options);
  bool internal = false;  // an engine's internal error, or the engines disagree

  std::size_t violated = 0, inconclusive = 0, holds = 0;
  // The traces of --trace-dir, written as one directory at the end.
  std::size_t trace_number = 0;
  std::vector<OutputFile> trace_files;
  if (!options.trace_dir.empty()) {
    if (const std::string refused = check_directory(options.trace_dir, trace_dir_entry); !refused.empty()) {
      err << fmt::format("xpmc: error: --trace-dir: {}\n", refused);
      return kExitBadInput;
    }
  }
  auto write_trace = [&](const nlohmann::json& doc, const std::string& label) -> std::string {
    if (options.trace_dir.empty() || (options.json && text_pass)) return {};
    ++trace_number;
    const std::string name = fmt::format("{:02}-{}.json", trace_number, file_stem(label));
    trace_files.push_back({name, json_document(doc)});
    return (std::filesystem::path(options.trace_dir) / name).string();
  };

  nlohmann::json json_runs = nlohmann::json::array();
  nlohmann::json json_properties = nlohmann::json::array();
  if (text) {
    if (options.engine == "smt") {
      out << fmt::format("verify {}: mode {}, engine smt ({})", options.file, options.mode, smt_settings(options));
    } else {
      out << fmt::format("verify {}: mode {}, {} search, count bound {}", options.file, options.mode, options.search,
                         options.count_bound);
      if (options.engine == "both") out << fmt::format("; and engine smt ({})", smt_settings(options));
    }
    if (runnable && runnable->uses_wildcards) {
      out << fmt::format(", wildcards {} over robots 0..{} (own id {})", model::to_string(runnable->expansion.flavour),
                         runnable->expansion.robots - 1, runnable->expansion.own_id);
    }
    if (defaults) out << "\n(no property given: checking no_error and counts_fit(255))";
    if (runs.size() > 1) out << fmt::format("\n{} runs: one per loop and scenario the properties ask for", runs.size());
    out << "\n";
  }
  for (std::size_t run_index = 0; run_index < runs.size(); ++run_index) {
    Run& run = runs[run_index];
    text_pass = false;
    const ex::TransitionSystem& system = *run.system;
    const auto* colony_system = dynamic_cast<const ex::ColonySystem*>(&system);
    ex::RobotSystem* robot_system = run.robot_system;
    ex::SwarmSystem* swarm_system = run.swarm_system;
    const bool robot = run.context.robot;
    const auto& setup = run.setup;
    const auto& sources = run.sources;

  auto print_run_heading = [&] {
    if (runs.size() < 2) return;
    out << fmt::format("\n== run {} of {}: {} ==", run_index + 1, runs.size(),
                       !robot                         ? std::string("the colony alone")
                       : run.context.scenario.empty() ? std::string("the robot in its loop, free inputs")
                                                      : fmt::format("scenario {}", run.context.scenario));
  };

  // The SMT engine on every source of this run: its results in source and
  // property order, and its findings (the same model each time: kept once).
  std::vector<std::pair<const PropertySource*, smt::Result>> smt_results;
  std::vector<smt::Finding> smt_findings;
  smt::Report smt_totals;
  auto run_smt = [&]() -> int {
    smt::Options so;
    so.theory = theory;
    so.depth = options.depth;
    so.induction = options.induction;
    so.query_time_limit = options.query_time_limit;
    so.time_limit = options.time_limit;
    so.rlimit = options.rlimit;
    so.probe_rlimit = options.probe_rlimit;
    if (max_memory != 0) {
      // Z3 counts its own memory, which the counted heap does not see: it
      // gets what the limit leaves beside the heap now, at least 1 MiB.
      const std::size_t held = model::heap::live();
      so.max_memory = std::max<std::size_t>(held < max_memory ? max_memory - held : 0, std::size_t{1} << 20);
    }
    so.interrupt = &interrupted();
    const bool smt_progress = !options.no_progress && (options.progress_given || isatty(STDERR_FILENO));
    if (smt_progress) {
      so.progress = [&err](const smt::Progress& p) {
        err << fmt::format("\r  smt: {} {} done, {} of {} propert{} open, {:.1f} s   ", p.induction ? "induction k" : "depth",
                           p.depth, p.open, p.properties, p.properties == 1 ? "y" : "ies", p.seconds)
            << std::flush;
      };
    }
    struct EndLine {  // the progress line ends before anything else is written
      bool on;
      std::ostream& err;
      ~EndLine() {
        if (on) err << "\n";
      }
    } end_line{smt_progress, err};
    InterruptScope interrupt_scope;
    try {
      // a loop of its own for a robot or a swarm: the SMT engine replays its traces through it
      std::optional<kilobot::RobotLoop> loop;
      std::optional<kilobot::SwarmLoop> swarm;
      model::Diagnostics again;  // the same problems, already reported
      if (robot_system) loop.emplace(robot_system->loop().controller(), setup->profile, *mode, setup->scenario, again);
      if (swarm_system) {
        std::vector<kilobot::Controller> controllers;
        for (std::size_t k = 0; k < swarm_system->swarm().follower_count(); ++k) {
          controllers.push_back(swarm_system->swarm().loop(k).controller());
        }
        swarm.emplace(controllers, setup->profile, *mode, setup->scenario, again);
      }
      for (const auto& src : sources) {
        model::Diagnostics d;
        auto report = loop    ? smt::check_robot(*loop, *mode, src.properties, so, d)
                      : swarm ? smt::check_swarm(*swarm, *mode, src.properties, so, d)
                              : smt::check(*runnable->compiled, *mode, src.properties, so, d);
        err << model::render(d, *src.file);
        if (!report) return kExitBadInput;
        for (auto& r : report->results) smt_results.emplace_back(&src, std::move(r));
        if (smt_findings.empty()) smt_findings = std::move(report->findings);
        smt_totals.depth = std::max(smt_totals.depth, report->depth);
        smt_totals.solver_calls += report->solver_calls;
        smt_totals.seconds += report->seconds;
        smt_totals.rlimit_units += report->rlimit_units;
        smt_totals.probe_rlimit_units += report->probe_rlimit_units;
      }
    } catch (const smt::InternalError& e) {
      err << fmt::format("xpmc: internal error: {} (please report)\n", e.what());
      return kExitInternal;
    }
    return kExitHolds;
  };
  auto smt_summary_json = [&]() {
    return nlohmann::json{{"depth", options.depth},
                          {"depth_reached", smt_totals.depth},
                          {"theory", options.theory},
                          {"induction", options.induction},
                          {"query_time_limit", options.query_time_limit},
                          {"solver_calls", smt_totals.solver_calls},
                          {"seconds", smt_totals.seconds}};
  };
  // The run's robot, for the JSON document (null for a bare colony).
  auto robot_document = [&]() -> nlohmann::json {
    if (!robot) return nullptr;
    return {{"profile", run.context.profile.empty() ? std::string("kilobot") : run.context.profile},
            {"scenario", run.context.scenario.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.context.scenario)},
            {"delivery", std::string(kilobot::to_string(setup->scenario.delivery.value_or(setup->profile.delivery)))},
            {"swarm", swarm_system != nullptr}};
  };
  // A trace of either engine, as JSON and as text.
  auto trace_document = [&](const ex::Trace& t, const std::string& what) {
    if (swarm_system) {
      return swarm_trace_json(swarm_trace(t, *swarm_system), swarm_system->swarm(), runnable, options.file, *mode,
                              *setup, what);
    }
    if (robot_system) {
      return robot_trace_json(robot_trace(t, *robot_system), robot_system->loop(), runnable, options.file, *mode,
                              *setup, what);
    }
    return trace_json(colony_trace(t, *colony_system), *runnable, options.file, *mode, what);
  };
  auto trace_text = [&](const ex::Trace& t, std::ostream& o) {
    if (swarm_system) {
      print_swarm_trace(swarm_trace(t, *swarm_system), swarm_system->swarm(), o);
    } else if (robot_system) {
      print_robot_trace(robot_trace(t, *robot_system), robot_system->loop(), o);
    } else {
      print_trace(colony_trace(t, *colony_system), *runnable->compiled, o);
    }
  };
  auto smt_trace_json = [&](const smt::Trace& t, const std::string& what) {
    return trace_document(smt::as_trace(t), what);
  };
  // One SMT evidence item of the JSON report, its trace written with --trace-dir.
  auto smt_evidence_json = [&](const smt::Result& r, const ex::Property& p) {
    auto t = smt_trace_json(*r.evidence, r.evidence_what);
    nlohmann::json item = {{"what", r.evidence_what}, {"engine", "smt"}};
    if (auto path = write_trace(t, p.name.empty() ? p.text : p.name); !path.empty()) item["trace_file"] = path;
    item["trace"] = std::move(t);
    return item;
  };
  const std::string encoded_what = swarm_system ? "the swarm's loops"
                                   : robot      ? "the robot's loop"
                                   : runnable->compiled->kind() == model::ModelKind::colony ? "the colony"
                                                                                            : "the P swarm";
  auto smt_trace_text = [&](const smt::Trace& t, std::ostream& o) { trace_text(smt::as_trace(t), o); };

  if (options.engine == "smt") {
    if (const int code = run_smt(); code != kExitHolds) return code;
    for (const auto& [src, r] : smt_results) {
      if (r.verdict == ex::Verdict::violated) ++violated;
      if (r.verdict == ex::Verdict::inconclusive) ++inconclusive;
      if (r.verdict == ex::Verdict::holds) ++holds;
    }
    if (options.json) {
      nlohmann::json doc;
      doc["robot"] = robot_document();
      doc["engine"] = "smt";
      doc["exploration"] = nullptr;
      doc["smt"] = smt_summary_json();
      nlohmann::json fj = nlohmann::json::array();
      for (const auto& f : smt_findings) {
        nlohmann::json j = {{"kind", f.kind}, {"message", f.message}};
        auto t = smt_trace_json(f.trace, f.message);
        if (auto path = write_trace(t, f.kind); !path.empty()) j["trace_file"] = path;
        j["trace"] = std::move(t);
        fj.push_back(std::move(j));
      }
      doc["findings"] = std::move(fj);
      nlohmann::json pj = nlohmann::json::array();
      for (const auto& [src, r] : smt_results) {
        const ex::Property& p = *r.property;
        nlohmann::json j = property_json(*src->file, p, r.verdict, r.message, "smt");
        j["smt"] = smt_result_json(r);
        nlohmann::json ev = nlohmann::json::array();
        if (r.evidence) ev.push_back(smt_evidence_json(r, p));
        j["evidence"] = std::move(ev);
        j["run"] = run_index;
        json_properties.push_back(j);
        pj.push_back(std::move(j));
      }
      doc["properties"] = std::move(pj);
      json_runs.push_back(std::move(doc));
      if (!text) continue;
    }
    text_pass = true;
    print_run_heading();
    if (swarm_system) {
      const auto& sw = swarm_system->swarm();
      out << fmt::format("\nswarm: {} robots ({} followers), {} links, under profile {}, scenario \"{}\"; one step "
                         "per tick of the swarm",
                         sw.robot_count(), sw.follower_count(), sw.scenario().links.size(),
                         model::escape::terminal(setup->profile.name), model::escape::terminal(setup->scenario.name));
    } else if (robot) {
      out << fmt::format("\nrobot: its control loop under profile {}, {}; one step per tick",
                         model::escape::terminal(setup->profile.name),
                         run.context.scenario.empty()
                             ? std::string("free inputs")
                             : fmt::format("scenario \"{}\"", model::escape::terminal(setup->scenario.name)));
    }
    out << fmt::format("\nsmt: encoded {} to depth {}, {} solver calls in {:.3f} s ({} Z3 resource units, {} of "
                       "them the diameter probe's)\n",
                       encoded_what, smt_totals.depth, smt_totals.solver_calls, smt_totals.seconds,
                       smt_totals.rlimit_units, smt_totals.probe_rlimit_units);
    for (const auto& f : smt_findings) {
      out << fmt::format("\n{}: {}\n    a shortest path there:\n", f.kind, f.message);
      smt_trace_text(f.trace, out);
      const auto path = write_trace(smt_trace_json(f.trace, f.message), f.kind);
      if (!path.empty()) out << fmt::format("    trace written to {}\n", path);
    }
    out << "\n";
    for (const auto& [src, r] : smt_results) {
      const ex::Property& p = *r.property;
      const std::string label = p.name.empty() ? p.text : fmt::format("{}: {}", p.name, p.text);
      const std::string verdict =
          r.verdict == ex::Verdict::violated ? "VIOLATED" : std::string(ex::to_string(r.verdict));
      out << fmt::format("{:<13} {}\n    {}\n", verdict, label, r.message);
      if (r.evidence) {
        if (r.verdict == ex::Verdict::violated) {
          out << fmt::format("    {}:\n", r.evidence_what);
          smt_trace_text(*r.evidence, out);
        } else {
          const std::size_t n = r.evidence->length();
          out << fmt::format("    witness: {} ({} step{})\n", r.evidence_what, n, n == 1 ? "" : "s");
        }
        const auto path = write_trace(smt_trace_json(*r.evidence, r.evidence_what), p.name.empty() ? p.text : p.name);
        if (!path.empty()) out << fmt::format("    trace written to {}\n", path);
      }
    }
    continue;
  }

  ex::ExploreOptions eo;
  eo.order = ex::kSearchOrderNames.parse(options.search).value_or(ex::SearchOrder::bfs);
  eo.max_states = options.max_states;
  eo.max_depth = options.max_depth;
  eo.keep_edges = std::any_of(sources.begin(), sources.end(), [](const auto& s) { return s.checker->needs_edges(); });
  eo.max_memory = max_memory;
  if (model::heap::counting() && max_memory != 0) {
    // The limit is the process's: the search leaves room for the checks
    // after it (their estimated working sets) and a sixteenth of the limit
    // for the report and its traces.
    eo.max_memory = max_memory - max_memory / 16;
    eo.after_search = [&sources](std::uint64_t states, std::uint64_t transitions) {
      std::size_t most = 0;  // the sources are checked one after another
      for (const auto& s : sources) most = std::max(most, s.checker->working_set(states, transitions));
      return most;
    };
  }
  if (options.time_limit > 0) {
    // what is left of the limit after loading and the runs before this one
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    eo.time_limit = std::max(options.time_limit - spent, 1e-6);
  }
  eo.count_bound = options.count_bound;
  const bool show_progress = !options.no_progress && (options.progress_given || isatty(STDERR_FILENO));
  if (show_progress) {
    eo.progress = [&err](const ex::Progress& p) {
      err << fmt::format("\r  {} states, {} transitions, depth {}, {}states/s, {}   ", p.states, p.transitions,
                         p.depth, human_rate(p.seconds > 0 ? static_cast<double>(p.states) / p.seconds : 0),
                         human_bytes(static_cast<double>(p.memory_bytes)))
          << std::flush;
    };
  }
  eo.interrupt = &interrupted();
  ex::ExploreResult result = [&] {
    InterruptScope interrupt_scope;
    return ex::explore(system, eo);
  }();
  if (show_progress) err << "\n";

  const ex::ExploredGraph& graph = *result.graph;
  const ex::Statistics& st = result.statistics;
  std::vector<std::pair<const PropertySource*, ex::PropertyResult>> results;
  try {
    for (const auto& s : sources) {
      for (auto& r : s.checker->check(result)) results.emplace_back(&s, std::move(r));
    }
  } catch (const std::bad_alloc&) {
    err << fmt::format("xpmc: stopped: {} while checking the properties on {} states: inconclusive\n",
                       model::heap::reached() ? "the --max-memory limit was reached" : "out of memory", st.states);
    return kExitInconclusive;
  }

  // Findings that are not properties: counts past the bound, and counts
  // past 255 (the firmware's uint8_t).
  // Evidence as a replayable trace and as text, for a colony or a robot.
  auto evidence_json = [&](const ex::Evidence& e) { return trace_document(ex::trace_of(system, graph, e), e.what); };
  auto evidence_text = [&](const ex::Evidence& e, std::ostream& o) { trace_text(ex::trace_of(system, graph, e), o); };
  auto evidence_steps = [&](const ex::Evidence& e) { return ex::trace_of(system, graph, e).steps(); };
  struct Finding {
    std::string kind, message;
    std::optional<ex::Evidence> evidence;
  };
  std::vector<Finding> findings;
  for (const ex::Overflow& o : result.overflows) {
    ex::Evidence e;
    e.what = fmt::format("a shortest path to a state where {} passes the count bound {}", system.word_text(o.word),
                         options.count_bound);
    if (o.parent != ex::StateStore::kNone) e.states = graph.path_to(o.parent);
    e.overflow = o;
    findings.push_back({"bound-exceeded",
                        fmt::format("{} reaches {} at depth {}, past --count-bound {}: the search did not go on "
                                    "from there",
                                    system.word_text(o.word), o.words[o.word], o.depth, options.count_bound),
                        std::move(e)});
  }
  if (auto f = ex::find_count_above(result, system, 255)) {
    findings.push_back({"firmware-overflow",
                        fmt::format("{} reaches {}: the Kilobot firmware's uint8_t count would wrap",
                                    system.word_text(f->word), f->value),
                        std::move(f->evidence)});
  }
  if (result.internal_error) {
    err << fmt::format("xpmc: internal error: the domain analysis missed a value of {} (please report)\n",
                       system.word_text(result.internal_error->word));
  }

  // Both engines: the SMT verdict beside each explicit one. Where one is
  // inconclusive the other decides; where both decide they must agree.
  std::vector<const smt::Result*> smt_of(results.size(), nullptr);
  std::vector<std::string> disagreements;
  if (options.engine == "both" && run.smt_skipped.empty()) {
    if (const int code = run_smt(); code != kExitHolds) return code;
    for (std::size_t i = 0; i < results.size() && i < smt_results.size(); ++i) {
      auto& r = results[i].second;
      const smt::Result& s = smt_results[i].second;
      smt_of[i] = &s;
      // With bit-vectors, a count that passes 255 inside a step (a robot's
      // tick) and comes back under it wraps the firmware's uint8_t, but no
      // state between steps shows it, and those are the explorer's: its
      // "holds" is true of the states, and counts_fit is violated for the
      // firmware. Not a disagreement: the SMT engine's violation decides.
      const bool wrap_unseen = r.property->kind == ex::PropertyKind::counts_fit && r.verdict == ex::Verdict::holds &&
                               s.verdict == ex::Verdict::violated && s.evidence && s.evidence->wrap_inside_step;
      if (wrap_unseen) {
        r.verdict = s.verdict;
        r.message = "smt: " + s.message + " (explicit: " + r.message +
                    "; its states are those between steps, where the count is back under 256)";
        r.evidence.clear();
      } else if (r.verdict != ex::Verdict::inconclusive && s.verdict != ex::Verdict::inconclusive &&
                 r.verdict != s.verdict) {
        disagreements.push_back(fmt::format("the engines disagree on '{}': explicit says {} ({}), smt says {} ({})",
                                            r.property->name.empty() ? r.property->text : r.property->name,
                                            ex::to_string(r.verdict), r.message, ex::to_string(s.verdict),
                                            s.message));
      } else if (r.verdict == ex::Verdict::inconclusive && s.verdict != ex::Verdict::inconclusive) {
        r.verdict = s.verdict;
        r.message = "smt: " + s.message + " (explicit: " + r.message + ")";
        r.evidence.clear();
      }
    }
    for (const auto& d : disagreements) err << "xpmc: internal error: " << d << " (please report)\n";
    if (!disagreements.empty()) internal = true;
  }

  for (const auto& [src, r] : results) {
    if (r.verdict == ex::Verdict::violated) ++violated;
    if (r.verdict == ex::Verdict::inconclusive) ++inconclusive;
    if (r.verdict == ex::Verdict::holds) ++holds;
  }

  const std::string limit_text = result.limit == ex::Limit::none ? "" : std::string(ex::to_string(result.limit));
  if (options.json) {
    nlohmann::json doc;
    doc["robot"] = robot_document();
    doc["exploration"] = {{"states", st.states},
                          {"transitions", st.transitions},
                          {"depth", st.depth},
                          {"complete", result.complete()},
                          {"limit", limit_text.empty() ? nlohmann::json(nullptr) : nlohmann::json(limit_text)},
                          {"seconds", st.seconds},
                          {"states_per_second", st.states_per_second()},
                          {"state_words", st.state_words},
                          {"state_bits", st.state_bits},
                          {"state_bytes", st.state_bytes},
                          {"bytes_per_state", st.bytes_per_state()},
                          {"memory_bytes", st.memory_bytes},
                          {"peak_memory_bytes", st.peak_memory_bytes},
                          {"peak_rss_bytes", peak_rss_bytes()},
                          {"peak_heap_bytes", model::heap::counting() ? nlohmann::json(model::heap::peak())
                                                                      : nlohmann::json(nullptr)}};
    nlohmann::json fj = nlohmann::json::array();
    for (const auto& f : findings) {
      nlohmann::json j = {{"kind", f.kind}, {"message", f.message}};
      if (f.evidence) {
        auto t = evidence_json(*f.evidence);
        if (auto path = write_trace(t, f.kind); !path.empty()) j["trace_file"] = path;
        j["trace"] = std::move(t);
      }
      fj.push_back(std::move(j));
    }
    doc["findings"] = std::move(fj);
    nlohmann::json pj = nlohmann::json::array();
    for (std::size_t index = 0; index < results.size(); ++index) {
      const auto& [src, r] = results[index];
      const ex::Property& p = *r.property;
      nlohmann::json j = property_json(*src->file, p, r.verdict, r.message, options.engine);
      if (smt_of[index]) j["smt"] = smt_result_json(*smt_of[index]);
      if (r.latency) {
        j["latency"] = {{"p_states", r.latency->p_states},
                        {"min", r.latency->min ? nlohmann::json(*r.latency->min) : nlohmann::json(nullptr)},
                        {"max", r.latency->max ? nlohmann::json(*r.latency->max) : nlohmann::json(nullptr)},
                        {"unbounded", r.latency->unbounded}};
      }
      nlohmann::json ev = nlohmann::json::array();
      for (const auto& e : r.evidence) {
        auto t = evidence_json(e);
        nlohmann::json item = {{"what", e.what}};
        if (auto path = write_trace(t, p.name.empty() ? p.text : p.name); !path.empty()) item["trace_file"] = path;
        item["trace"] = std::move(t);
        ev.push_back(std::move(item));
      }
      if (r.evidence.empty() && smt_of[index] && smt_of[index]->evidence && r.verdict == smt_of[index]->verdict) {
        ev.push_back(smt_evidence_json(*smt_of[index], p));
      }
      j["evidence"] = std::move(ev);
      j["run"] = run_index;
      json_properties.push_back(j);
      pj.push_back(std::move(j));
    }
    doc["properties"] = std::move(pj);
    doc["engine"] = options.engine;
    if (options.engine == "both") {
      doc["smt"] = run.smt_skipped.empty() ? smt_summary_json() : nlohmann::json{{"skipped", run.smt_skipped}};
    }
    json_runs.push_back(std::move(doc));
    if (!text) continue;
  }

  text_pass = true;
  print_run_heading();
  if (robot) {
    const auto delivery = setup->scenario.delivery.value_or(setup->profile.delivery);
    out << fmt::format("\nrobot: its control loop under profile {} ({} delivery), {}; one transition per tick",
                       model::escape::terminal(setup->profile.name), kilobot::to_string(delivery),
                       run.context.scenario.empty()
                           ? std::string("free inputs")
                           : fmt::format("scenario \"{}\"", model::escape::terminal(setup->scenario.name)));
    if (swarm_system) {
      const auto& sw = swarm_system->swarm();
      out << fmt::format("\nswarm: {} robots ({} followers running the {}), {} links, messages heard {}",
                         sw.robot_count(), sw.follower_count(), fsm ? "FSM" : "colony", setup->scenario.links.size(),
                         setup->scenario.hearing == kilobot::Hearing::always ? "in every tick"
                                                                             : "in any tick or not");
    }
  }
  out << fmt::format("\nexplored {} states and {} transitions to depth {}: {}, in {:.3f} s ({}states/s)\n", st.states,
                     st.transitions, st.depth,
                     result.complete() ? "complete"
                     : result.limit != ex::Limit::none
                         ? fmt::format("INCOMPLETE (stopped at {})", ex::to_string(result.limit))
                         : std::string("INCOMPLETE (bound exceeded)"),
                     st.seconds, human_rate(st.states_per_second()));
  out << fmt::format("state: {} words packed into {} bits ({} bytes); {:.1f} bytes per stored state; peak memory {} "
                     "(process {})\n",
                     st.state_words, st.state_bits, st.state_bytes, st.bytes_per_state(),
                     human_bytes(static_cast<double>(st.peak_memory_bytes)),
                     human_bytes(static_cast<double>(peak_rss_bytes())));
  // Each path is printed once: a finding and a property whose evidence is
  // the same path (a count past the bound is often all three of
  // bound-exceeded, firmware-overflow and counts_fit) refer to it after the
  // first; --trace-dir and --json keep every one whole.
  std::vector<std::pair<const ex::Evidence*, std::string>> printed;
  auto print_once = [&](const ex::Evidence& e, const std::string& label) {
    for (const auto& [before, where] : printed) {
      const bool same = before->states == e.states && before->loop_start == e.loop_start &&
                        before->overflow.has_value() == e.overflow.has_value() &&
                        (!e.overflow || before->overflow->words == e.overflow->words);
      if (same) {
        const std::size_t n = evidence_steps(e);
        out << fmt::format("    {}: the path of {} {}{} printed above for {}\n", e.what, n, robot ? "tick" : "step",
                           n == 1 ? "" : "s", where);
        return;
      }
    }
    out << fmt::format("    {}:\n", e.what);
    evidence_text(e, out);
    printed.emplace_back(&e, label);
  };
  for (const auto& f : findings) {
    out << fmt::format("\n{}: {}\n", f.kind, f.message);
    if (f.evidence) {
      print_once(*f.evidence, f.kind);
      const auto path = write_trace(evidence_json(*f.evidence), f.kind);
      if (!path.empty()) out << fmt::format("    trace written to {}\n", path);
    }
  }
  out << "\n";
  if (options.engine == "both" && !run.smt_skipped.empty()) {
    out << fmt::format("smt: not run here: {}\n", run.smt_skipped);
  } else if (options.engine == "both") {
    out << fmt::format("smt: encoded {} to depth {}, {} solver calls in {:.3f} s ({} Z3 resource units)\n",
                       encoded_what, smt_totals.depth, smt_totals.solver_calls, smt_totals.seconds,
                       smt_totals.rlimit_units);
  }
  for (std::size_t index = 0; index < results.size(); ++index) {
    const auto& [src, r] = results[index];
    const ex::Property& p = *r.property;
    const std::string label = p.name.empty() ? p.text : fmt::format("{}: {}", p.name, p.text);
    const std::string verdict = r.verdict == ex::Verdict::violated ? "VIOLATED" : std::string(ex::to_string(r.verdict));
    out << fmt::format("{:<13} {}\n    {}\n", verdict, label, r.message);
    if (const smt::Result* sr = smt_of[index]) {
      out << fmt::format("    smt: {}: {}\n", ex::to_string(sr->verdict), sr->message);
      if (r.evidence.empty() && sr->evidence && sr->verdict == r.verdict) {
        if (r.verdict == ex::Verdict::violated) {
          out << fmt::format("    {}:\n", sr->evidence_what);
          smt_trace_text(*sr->evidence, out);
        } else {
          const std::size_t n = sr->evidence->length();
          out << fmt::format("    witness: {} ({} step{})\n", sr->evidence_what, n, n == 1 ? "" : "s");
        }
        const auto path = write_trace(smt_trace_json(*sr->evidence, sr->evidence_what), p.name.empty() ? p.text : p.name);
        if (!path.empty()) out << fmt::format("    trace written to {}\n", path);
      }
    }
    for (const auto& e : r.evidence) {
      // A counterexample is printed step by step; a witness of what holds
      // in one line (its steps go to --trace-dir and --json).
      if (r.verdict == ex::Verdict::violated) {
        print_once(e, p.name.empty() ? p.text : p.name);
      } else {
        const std::size_t n = evidence_steps(e);
        const char* unit = robot ? "tick" : "step";
        out << fmt::format("    witness: {} ({} {}{})\n", e.what, n, unit, n == 1 ? "" : "s");
      }
      const auto path = write_trace(evidence_json(e), p.name.empty() ? p.text : p.name);
      if (!path.empty()) out << fmt::format("    trace written to {}\n", path);
    }
  }
  }  // runs

  if (!options.trace_dir.empty()) {
    std::string warning;
    if (const std::string failed = write_directory(options.trace_dir, trace_files, trace_dir_entry, &warning);
        !failed.empty()) {
      err << fmt::format("xpmc: error: --trace-dir: {}\n", failed);
      return kExitBadInput;
    }
    if (!warning.empty()) err << fmt::format("xpmc: warning: {}\n", warning);
  }
  const std::string overall = violated ? "violated" : inconclusive ? "inconclusive" : "holds";
  const int code = internal ? kExitInternal : violated ? kExitViolated : inconclusive ? kExitInconclusive : kExitHolds;
  if (options.json) {
    nlohmann::json doc;
    doc["format"] = "xpmc-verify";
    doc["version"] = 2;
    doc["file"] = options.file;
    doc["mode"] = options.mode;
    doc["engine"] = options.engine;
    doc["search"] = options.search;
    doc["count_bound"] = options.count_bound;
    if (runnable) {
      doc["expansion"] =
          trace_header(options.file, *mode, runnable->expansion, runnable->uses_wildcards, *runnable->compiled)["expansion"];
    } else {
      doc["controller"] = "fsm";
    }
    doc["runs"] = std::move(json_runs);
    doc["properties"] = std::move(json_properties);
    doc["result"] = overall;
    stdout_stream << json_document(doc);
    if (!text) return code;
  }
  out << fmt::format("\n{}: {} hold, {} violated, {} inconclusive\n", overall, holds, violated, inconclusive);
  if (internal) out << "INTERNAL ERROR: the engines disagree (see above)\n";
  return code;
}

}  // namespace xpmc::cli
