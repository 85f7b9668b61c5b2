// `xpmc render` (render_command.hpp, docs/render.md).
#include "render_command.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <ostream>
#include <unordered_map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "option_names.hpp"
#include "output_file.hpp"
#include "robot_trace.hpp"
#include "run_limits.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/fsm_export/controller_diff.hpp"
#include "xpmc/model/heap.hpp"
#include "xpmc/model/step.hpp"
#include "xpmc/model/stop.hpp"
#include "xpmc/reports/lts_views.hpp"
#include "xpmc/reports/views.hpp"

namespace xpmc::cli {

namespace ex = xpmc::explorer;
namespace fe = xpmc::fsm_export;

CLI::App* add_render_command(CLI::App& app, RenderOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "render", "Draw a colony, an FSM, a state graph, a controller's minimised LTS or two controllers' diff "
                "through Graphviz");
  cmd->add_option("FILE", options.file,
                  "Lulu file (.lulu), FSM file (.toml) or built-in FSM (fsm:segregation)")
      ->required();
  cmd->add_option("--view", options.view,
                  "structure (a colony's agents and environments), fsm (an FSM's states and transitions), "
                  "states (the explored state graph), quotient (the controller's LTS in its loop minimised by "
                  "--equivalence) or diff (the product of FILE's and --against's LTSs with the trace that tells "
                  "them apart)")
      ->required()
      ->check(one_of(kViewNames));
  cmd->add_option("-o,--output", options.output, "The picture: OUT.svg, OUT.png, OUT.pdf or OUT.dot")->required();
  cmd->add_option("--layout", options.layout, "Graphviz layout: " + kLayoutNames.alternatives() + " (default: dot)")
      ->check(one_of(kLayoutNames));
  cmd->add_option("--trace", options.trace,
                  "states view: a trace to highlight (a file from verify --trace-dir or simulate --json)");
  cmd->add_option("--max-nodes", options.max_nodes,
                  "states view: past this many states draw the strongly connected components (or the search's "
                  "depths) instead; quotient view: the blocks nearest the initial one; diff view: the "
                  "distinguishing path and its neighbours")
      ->check(whole_number<std::size_t>())
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}));
  cmd->add_option("--max-edges", options.max_edges,
                  "states view: past this many transitions draw the strongly connected components (or the "
                  "search's depths) instead; quotient and diff views: past this many edges, as --max-nodes")
      ->check(whole_number<std::size_t>())
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  cmd->add_option("--against", options.against,
                  "diff view: the controller to compare FILE with (.lulu, .toml or fsm:NAME, as xpmc diff's B)");
  cmd->add_option("--equivalence", options.equivalence,
                  "quotient view: strong, branching (the default) or trace");
  cmd->add_option("--observe", options.observe,
                  "quotient and diff views: what the output actions show, a comma list of led, motion, sent "
                  "(default: all three)");
  cmd->add_option("--max-states", options.max_states,
                  "states view: explore at most this many states; quotient and diff views: robot states per "
                  "controller")
      ->check(whole_number<std::uint64_t>())
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 32));
  cmd->add_option("--mode", options.mode, "Semantics: " + model::kModeNames.alternatives(true))
      ->check(one_of(model::kModeNames));
  cmd->add_flag("--robot", options.robot, "states view: the colony in its Kilobot control loop");
  cmd->add_option("--profile", options.profile, "Control-alphabet profile file; implies --robot");
  cmd->add_option("--scenario", options.scenario,
                  "Scenario file; implies --robot (quotient and diff views: one robot, not a swarm)");
  cmd->add_flag("--json", options.json, "Print what was drawn as JSON");
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_option("--max-memory", options.max_memory,
                  "Stop when the run (the search, the drawing and Graphviz's layout) would need more than this "
                  "size, e.g. 512M, 2G (exit 3)");
  cmd->add_option("--time-limit", options.time_limit,
                  "Stop after this many seconds, loading, search and layout included (exit 3)")
      ->check(seconds());
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

namespace {

// The states of a trace file, as state texts: a colony's configurations, or
// a robot's or a swarm's states.
std::optional<std::vector<std::string>> trace_texts(const std::string& path, std::ostream& err) {
  std::ifstream f(path);
  if (!f) {
    err << fmt::format("xpmc: error: cannot read the trace '{}'\n", path);
    return std::nullopt;
  }
  model::InputLog::note(path);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(f);
    const std::string format = doc.at("format");
    std::vector<std::string> out;
    if (format == "xpmc-trace") {
      out.push_back(doc.at("initial"));
      for (const auto& s : doc.at("steps")) out.push_back(s.at("configuration"));
    } else if (format == "xpmc-robot-trace" || format == "xpmc-swarm-trace") {
      out.push_back(doc.at("initial_state"));
      for (const auto& s : doc.at("steps")) out.push_back(s.at("state"));
    } else {
      err << fmt::format("xpmc: error: {}: not a trace (format '{}')\n", path, format);
      return std::nullopt;
    }
    return out;
  } catch (const nlohmann::json::exception& e) {
    err << fmt::format("xpmc: error: {}: not a trace: {}\n", path, e.what());
    return std::nullopt;
  }
}

std::string words_list(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : " ") + p;
  return out;
}

// A robot's state in a few words: the FSM's state, or nothing of the
// colony's (its configuration is long); LED and motion; what it sends.
std::string robot_label(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> s) {
  std::vector<std::string> lines;
  if (loop.is_fsm()) lines.push_back(loop.controller_text(s));
  lines.push_back(fmt::format("led {}, {}", kilobot::to_string(static_cast<kilobot::Colour>(s[loop.led_word()])),
                              kilobot::to_string(static_cast<kilobot::Motion>(s[loop.motion_word()]))));
  std::vector<std::string> sent;
  for (std::size_t i = 0; i < loop.sendable().size(); ++i) {
    if (s[loop.sent_word(i)]) sent.push_back(loop.object_names()[loop.sendable()[i]]);
  }
  if (!sent.empty()) lines.push_back(fmt::format("sends {}", words_list(sent)));
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

// A colony's configuration one part per line: `pi{AG_1: e f | env: f*3}`
// becomes "AG_1: e f" and "env: f*3".
std::string colony_label(const model::CompiledModel& m, std::span<const std::uint32_t> s) {
  std::string text = m.to_text(model::Configuration{{s.begin(), s.end()}});
  std::string out;
  for (char c : text) {
    if (c == '|' || c == '{') {
      out += '\n';
    } else if (c != '}') {
      out += c;
    }
  }
  // trim the blanks around the breaks
  std::string tidy;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i] == ' ' && ((i + 1 < out.size() && out[i + 1] == '\n') || (i > 0 && out[i - 1] == '\n'))) continue;
    tidy += out[i];
  }
  return tidy;
}

std::string verdict_text(const fe::Verdict& v) {
  return v.inconclusive ? "inconclusive" : v.equivalent ? "equivalent" : "not equivalent";
}

// The quotient and diff views: the controllers in one robot's loop as LTSs
// (what `xpmc diff` compares). Fills the drawing, the summary and a line
// for the text output; returns the exit code when it cannot.
int draw_lts_view(const RenderOptions& options, const ControllerInput& controller, model::Mode mode,
                  fe::Equivalence equivalence, const fe::Observe& observe, fe::Budget& budget,
                  reports::Drawing& drawing, nlohmann::json& summary, std::string& note, std::ostream& err) {
  auto setup = read_one_robot_setup(
      options.profile, options.scenario,
      fmt::format("the {} view draws one robot's controller; this scenario is a swarm", options.view), err);
  if (!setup) return kExitBadInput;
  const model::SourceFile* where = setup->scenario_file.get();
  const std::string inputs = options.scenario.empty() ? "free inputs" : options.scenario;
  const std::string observed = options.observe.empty() ? "led,motion,sent" : options.observe;
  reports::LtsViewOptions lo;
  lo.max_nodes = options.max_nodes;
  lo.max_edges = options.max_edges;
  const auto max_states = static_cast<std::size_t>(options.max_states);
  try {
    if (options.view == "quotient") {
      auto loop = controller_loop(controller, setup->profile, mode, setup->scenario, where, err);
      if (!loop) return kExitBadInput;
      const fe::ControllerLts c = fe::controller_lts(*loop, observe, max_states, &budget);
      reports::ControllerSide side{fmt::format("{} ({}, observing {})", options.file, inputs, observed),
                                   reports::robot_observations(c, *loop, observe)};
      auto drawn = reports::quotient_view(c, side, equivalence, lo);
      drawing = std::move(drawn.drawing);
      summary["equivalence"] = fe::to_string(equivalence);
      summary["robot_states"] = c.robot_states.size();
      summary["complete"] = c.complete;
      summary["lts_states"] = drawn.lts_states;
      summary["lts_transitions"] = drawn.lts_transitions;
      summary["quotient_states"] = drawn.quotient_states;
      summary["quotient_transitions"] = drawn.quotient_transitions;
      summary["reduced"] = drawn.reduced;
      if (drawn.reduced) {
        note = fmt::format("  {} blocks: more than --max-nodes {} or --max-edges {}, so the picture shows the "
                           "blocks nearest the initial one\n",
                           drawn.quotient_states, options.max_nodes, options.max_edges);
      }
      return kExitHolds;
    }
    // diff
    auto other = read_controller(options.against, options.strict, options.expansion, err);
    if (!other) return kExitBadInput;
    auto la = controller_loop(controller, setup->profile, mode, setup->scenario, where, err);
    auto lb = controller_loop(*other, setup->profile, mode, setup->scenario, where, err);
    if (!la || !lb) return kExitBadInput;
    fe::DiffOptions dopt;
    dopt.observe = observe;
    dopt.max_states = max_states;
    dopt.latencies = false;
    dopt.budget = &budget;
    const fe::DiffPart part = fe::diff_controllers(*la, *lb, dopt);
    const reports::ControllerSide a{options.file, reports::robot_observations(part.lts_a, *la, observe)};
    const reports::ControllerSide b{options.against, reports::robot_observations(part.lts_b, *lb, observe)};
    auto drawn = reports::diff_view(
        part, a, b, lo,
        fmt::format("A = {} ({}), B = {} ({}); {}, observing {}", options.file, controller.kind(), options.against,
                    other->kind(), inputs, observed));
    drawing = std::move(drawn.drawing);
    summary["against"] = options.against;
    summary["complete"] = part.lts_a.complete && part.lts_b.complete;
    summary["states_a"] = drawn.states_a;
    summary["states_b"] = drawn.states_b;
    summary["product_states"] = drawn.product_states;
    summary["product_transitions"] = drawn.product_transitions;
    summary["product_complete"] = drawn.product_complete;
    summary["mismatches"] = drawn.mismatches;
    summary["reduced"] = drawn.reduced;
    summary["trace"] = drawn.trace.empty() ? nlohmann::json(nullptr) : nlohmann::json(drawn.trace);
    summary["trace_side"] =
        drawn.trace.empty() ? nlohmann::json(nullptr) : nlohmann::json(drawn.trace_side ? "B" : "A");
    // as xpmc-diff and xpmc-report give them: a list of {equivalence, verdict}
    summary["verdicts"] = nlohmann::json::array();
    for (const auto& v : part.verdicts) {
      summary["verdicts"].push_back({{"equivalence", std::string(fe::to_string(v.equivalence))}, {"verdict", verdict_text(v)}});
    }
    if (drawn.reduced) {
      note = fmt::format("  the product has {} pairs and {} mismatches: more than --max-nodes {} or --max-edges {}, "
                         "so the picture shows only {} and {} one-step neighbours\n",
                         drawn.product_states, drawn.mismatches, options.max_nodes, options.max_edges,
                         drawn.trace.empty() ? "the initial pair" : "the distinguishing path",
                         drawn.trace.empty() ? "its" : "its pairs'");
    }
    return kExitHolds;
  } catch (const fe::LimitExceeded& e) {
    err << fmt::format("xpmc: {}: the trace minimisation stopped at a limit: {}\n", options.file, e.what());
    return kExitInconclusive;
  }
}

}  // namespace

int run_render(const RenderOptions& options, std::ostream& out, std::ostream& err) {
  const model::InputLog inputs;
  const auto format = reports::format_of_path(options.output);
  if (!format) {
    err << fmt::format("xpmc: error: '{}': the picture's name must end in .svg, .png, .pdf or .dot\n",
                       options.output);
    return kExitBadInput;
  }
  // the options of the quotient and diff views, refused with the others
  const bool lts_view = options.view == "quotient" || options.view == "diff";
  if (options.view == "diff" && options.against.empty()) {
    err << "xpmc: error: --view diff needs --against B, the controller to compare FILE with\n";
    return kExitBadInput;
  }
  if (options.view != "diff" && !options.against.empty()) {
    err << fmt::format("xpmc: error: --against is for --view diff, not --view {}\n", options.view);
    return kExitBadInput;
  }
  if (options.view != "quotient" && !options.equivalence.empty()) {
    err << fmt::format("xpmc: error: --equivalence is for --view quotient, not --view {}\n", options.view);
    return kExitBadInput;
  }
  if (!lts_view && !options.observe.empty()) {
    err << fmt::format("xpmc: error: --observe is for --view quotient or diff, not --view {}\n", options.view);
    return kExitBadInput;
  }
  const auto equivalence = options.equivalence.empty() ? std::optional(fe::Equivalence::branching)
                                                       : fe::parse_equivalence(options.equivalence);
  if (!equivalence) {
    err << fmt::format("xpmc: error: unknown equivalence '{}' (strong, branching or trace)\n", options.equivalence);
    return kExitBadInput;
  }
  const auto observe = parse_observe(options.observe.empty() ? "led,motion,sent" : options.observe);
  if (!observe) {
    err << fmt::format("xpmc: error: --observe '{}' is not a comma list of led, motion, sent\n", options.observe);
    return kExitBadInput;
  }
  const auto mode = mode_option(options.mode, err);
  if (!mode) return kExitBadInput;
  const auto memory_option = max_memory_option(options.max_memory, err);
  if (!memory_option) return kExitBadInput;
  const std::size_t max_memory = *memory_option;
  // Both limits cover the whole run (model/heap.hpp, model/stop.hpp); the
  // layout runs within what is left of them (reports::RenderLimits).
  const model::heap::LimitScope heap_limit(max_memory);
  const auto started = std::chrono::steady_clock::now();
  const model::StopCheck stop = model::stop_after(options.time_limit);
  const auto left = [&] {
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return std::max(options.time_limit - spent, 1e-6);
  };
  InterruptScope interrupt_scope;
  std::unique_ptr<ControllerInput> controller;
  try {
    controller = read_controller(options.file, options.strict, options.expansion, err, stop);
  } catch (const model::Stopped&) {
    err << fmt::format("xpmc: stopped: time limit reached while loading {} (--time-limit {} s)\n", options.file,
                       options.time_limit);
    return kExitInconclusive;
  }
  if (!controller) return kExitBadInput;
  fe::BudgetLimits budget_limits;
  budget_limits.time_limit = options.time_limit > 0 ? left() : 0;
  budget_limits.max_memory = max_memory;
  budget_limits.interrupt = &interrupted();
  fe::Budget budget(std::move(budget_limits));
  const bool robot = controller->is_fsm() || options.robot || !options.profile.empty() || !options.scenario.empty();

  reports::Drawing drawing;
  nlohmann::json summary = {{"format", "xpmc-render"}, {"version", 1}, {"file", options.file},
                            {"view", options.view}, {"output", options.output}};
  std::string note;  // a line for the text output
  if (lts_view) {
    const int code =
        draw_lts_view(options, *controller, *mode, *equivalence, *observe, budget, drawing, summary, note, err);
    if (code != kExitHolds) return code;
  } else if (options.view == "structure") {
    if (controller->is_fsm()) {
      err << fmt::format("xpmc: error: {} is an FSM: draw it with --view fsm\n", options.file);
      return kExitBadInput;
    }
    drawing = reports::structure_view(*controller->colony->compiled, fmt::format("{}: structure", options.file));
  } else if (options.view == "fsm") {
    if (!controller->is_fsm()) {
      err << fmt::format("xpmc: error: {} is a colony, not an FSM: draw it with --view structure or states\n",
                         options.file);
      return kExitBadInput;
    }
    drawing = reports::fsm_view(*controller->fsm, fmt::format("FSM {}", controller->fsm->name));
  } else {  // states
    std::unique_ptr<ex::TransitionSystem> system;
    ex::ColonySystem* colony_system = nullptr;
    ex::RobotSystem* robot_system = nullptr;
    ex::SwarmSystem* swarm_system = nullptr;
    std::optional<RobotSetup> setup;
    std::optional<SwarmModels> followers;
    std::string what;
    if (robot) {
      setup = read_robot_setup(options.profile, options.scenario, err);
      if (!setup) return kExitBadInput;
      model::Diagnostics d;
      if (setup->scenario.swarm()) {
        std::vector<kilobot::Controller> controllers;
        if (controller->is_fsm()) {
          for (const auto& r : setup->scenario.robots) {
            if (!r.leader) controllers.push_back(controller->controller());
          }
        } else {
          followers = swarm_models(*controller->colony, options.file, options.strict, setup->scenario, err);
          if (!followers) return kExitBadInput;
          for (const auto* fm : followers->models) controllers.push_back({fm, nullptr});
        }
        auto s = std::make_unique<ex::SwarmSystem>(controllers, setup->profile, *mode, setup->scenario, d);
        swarm_system = s.get();
        system = std::move(s);
        what = "the swarm's states";
      } else {
        auto s = std::make_unique<ex::RobotSystem>(controller->controller(), setup->profile, *mode, setup->scenario, d);
        robot_system = s.get();
        system = std::move(s);
        what = "the robot's states";
      }
      if (setup->scenario_file) {
        err << model::render(d, *setup->scenario_file);
      } else if (controller->fsm_file) {
        err << model::render(d, *controller->fsm_file);
      } else if (!controller->is_fsm()) {
        err << model::render(d, *controller->colony->source);
      } else {
        for (const auto& x : d.all()) err << fmt::format("xpmc: error: {} [{}]\n", x.message, x.code);
      }
      if (d.has_errors()) return kExitBadInput;
    } else {
      auto s = std::make_unique<ex::ColonySystem>(*controller->colony->compiled, *mode);
      colony_system = s.get();
      system = std::move(s);
      what = "the states";
    }
    ex::ExploreOptions eo;
    eo.max_states = options.max_states;
    // the drawing and the layout after the search get a quarter of the limit
    eo.max_memory = max_memory - max_memory / 4;
    if (options.time_limit > 0) eo.time_limit = left();
    eo.interrupt = &interrupted();
    eo.keep_labels = swarm_system == nullptr;  // the edges' texts
    const ex::ExploreResult result = ex::explore(*system, eo);
    const ex::ExploredGraph& graph = *result.graph;

    reports::StateLabels labels;
    if (colony_system) {
      const auto& m = *controller->colony->compiled;
      labels.state = [&m](std::span<const std::uint32_t> s) { return colony_label(m, s); };
      labels.edge = [](std::span<const std::uint32_t>, double p) { return fmt::format("p = {:.3g}", p); };
    } else if (robot_system) {
      const auto& loop = robot_system->loop();
      labels.state = [&loop](std::span<const std::uint32_t> s) { return robot_label(loop, s); };
      labels.edge = [robot_system](std::span<const std::uint32_t> label, double) {
        return robot_system->label_text(label);
      };
    } else {
      const auto& swarm = swarm_system->swarm();
      labels.state = [&swarm](std::span<const std::uint32_t> s) {
        std::string text;
        for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
          const auto part = swarm.robot_state(s, k);
          const auto& loop = swarm.loop(k);
          text += fmt::format("{}robot {}: led {}", text.empty() ? "" : "\n", swarm.robot_of(k),
                              kilobot::to_string(static_cast<kilobot::Colour>(part[loop.led_word()])));
          if (loop.is_fsm()) text += ", " + loop.fsm().states[part[0]].name;
        }
        return text;
      };
    }
    reports::StatesOptions so;
    so.max_nodes = options.max_nodes;
    so.max_edges = options.max_edges;
    if (!options.trace.empty()) {
      const auto texts = trace_texts(options.trace, err);
      if (!texts) return kExitBadInput;
      std::unordered_map<std::string, std::uint32_t> index;
      for (std::uint32_t s = 0; s < graph.size(); ++s) index.emplace(system->state_text(graph.words(s)), s);
      for (std::size_t i = 0; i < texts->size(); ++i) {
        const auto it = index.find((*texts)[i]);
        if (it == index.end()) {
          err << fmt::format("xpmc: error: {}: state {} of the trace is not among the {} explored states of {}: "
                             "is it a trace of this model, with the same options?\n",
                             options.trace, i, graph.size(), options.file);
          return kExitBadInput;
        }
        so.highlight.push_back(it->second);
      }
    }
    std::string title = fmt::format("{}: {}", options.file, what);
    if (!result.complete()) title += fmt::format(" (the first {} found; the search stopped early)", graph.size());
    auto drawn = reports::states_view(graph, labels, so, title);
    drawing = std::move(drawn.drawing);
    summary["states"] = graph.size();
    summary["complete"] = result.complete();
    summary["shown"] = drawn.shown == reports::StatesShown::states       ? "states"
                       : drawn.shown == reports::StatesShown::components ? "components"
                                                                          : "levels";
  }
  if (!options.layout.empty()) {
    drawing.layout = options.layout == "neato" ? reports::Layout::neato
                     : options.layout == "sfdp" ? reports::Layout::sfdp
                                                : reports::Layout::dot;
  }
  std::string bytes;
  try {
    reports::RenderLimits limits;
    limits.max_memory = max_memory;
    if (options.time_limit > 0) {
      limits.deadline = started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(options.time_limit));
    }
    limits.interrupt = &interrupted();
    bytes = reports::render(drawing, *format, limits);
  } catch (const reports::RenderError& e) {
    err << fmt::format("xpmc: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const reports::RenderStopped& e) {
    err << fmt::format("xpmc: stopped: {}; nothing was written to {}\n", e.what(), options.output);
    return kExitInconclusive;
  }
  if (const std::string failed = write_file(options.output, bytes); !failed.empty()) {
    err << fmt::format("xpmc: error: {}\n", failed);
    return kExitBadInput;
  }
  summary["nodes"] = drawing.nodes.size();
  summary["edges"] = drawing.edges.size();
  summary["bytes"] = bytes.size();
  if (options.json) {
    out << json_document(summary);
  } else {
    out << fmt::format("render {}: {} view, {} nodes and {} edges, written to {} ({} bytes)\n", options.file,
                       options.view, drawing.nodes.size(), drawing.edges.size(), options.output, bytes.size());
    out << note;
    if (summary.contains("shown") && summary["shown"] != "states") {
      out << fmt::format("  {} states: more than --max-nodes {} or --max-edges {}, so the picture shows {}\n",
                         summary["states"].get<std::size_t>(), options.max_nodes, options.max_edges,
                         summary["shown"] == "components" ? "the strongly connected components"
                                                          : "bands of search depths");
    }
  }
  return kExitHolds;
}

}  // namespace xpmc::cli
