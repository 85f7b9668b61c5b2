#include "diff_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "controller_input.hpp"
#include "exit_codes.hpp"
#include "option_names.hpp"
#include "output_file.hpp"
#include "robot_trace.hpp"
#include "run_limits.hpp"
#include "xpmc/fsm_export/controller_diff.hpp"
#include "xpmc/model/heap.hpp"
#include "xpmc/model/stop.hpp"

namespace xpmc::cli {

namespace fe = xpmc::fsm_export;

CLI::App* add_diff_command(CLI::App& app, DiffOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "diff", "Compare two robot controllers (colonies or FSMs) in their Kilobot loops: equivalences, "
              "distinguishing traces and formulas, sizes, latencies");
  cmd->add_option("A", options.a, "A colony (.lulu), an FSM file (.toml) or a built-in FSM (fsm:segregation)")
      ->required();
  cmd->add_option("B", options.b, "The other controller, as A")->required();
  cmd->add_option("-e,--equivalence", options.equivalences,
                  "strong, branching, trace or all (the default); may repeat");
  cmd->add_option("--observe", options.observe,
                  "What the output actions show: a comma list of led, motion, sent (default: all three)");
  cmd->add_option("--mode", options.mode, "Semantics of the colonies: " + model::kModeNames.alternatives(true))
      ->check(one_of(model::kModeNames));
  cmd->add_option("--profile", options.profile, "Control-alphabet profile file (TOML, docs/kilobot.md)");
  cmd->add_option("--scenario", options.scenario, "Scenario for both robots (one robot, docs/kilobot.md)");
  cmd->add_option("--assume", options.assume,
                  "Compare again under an environment assumption: a scenario file, or 'slow' (messages arrive "
                  "only while the controller is quiet); may repeat");
  cmd->add_option("--max-states", options.max_states, "Robot states per side before giving up (inconclusive)")
      ->check(whole_number<std::uint64_t>());
  cmd->add_option("--time-limit", options.time_limit,
                  "Stop after this many seconds, loading included (what is left open is inconclusive or unknown)")
      ->check(seconds());
  cmd->add_option("--max-memory", options.max_memory,
                  "Stop when the comparison's own structures pass this size, e.g. 512M, 2G (inconclusive)");
  cmd->add_flag("--no-progress", options.no_progress, "No progress line on stderr");
  cmd->add_flag("--progress", options.progress_given, "A progress line on stderr even when it is no terminal");
  cmd->add_flag("--no-latency", options.no_latency, "Leave out the latency table");
  cmd->add_flag("--json", options.json, "Print the whole report as JSON");
  cmd->add_flag("--strict", options.strict, "Treat every Lulu leniency as an error");
  cmd->add_option("--write-lts", options.write_lts,
                  "Write both LTSs and their quotients as Aldebaran .aut files into this directory");
  add_expansion_options(cmd, options.expansion);
  return cmd;
}

namespace {

std::string range_text(const fe::Settling& s) {
  if (s.unknown) return "unknown";
  if (!s.min) return "never settles";
  if (s.may_never_settle) return fmt::format("{}..never", *s.min);
  if (*s.min == *s.max) return fmt::format("{}", *s.min);
  return fmt::format("{}..{}", *s.min, *s.max);
}

std::string side_name(int side) { return side == 0 ? "A" : "B"; }

nlohmann::json settling_json(const fe::Settling& s) {
  nlohmann::json j;
  j["min"] = s.min ? nlohmann::json(*s.min) : nlohmann::json(nullptr);
  j["max"] = s.max ? nlohmann::json(*s.max) : nlohmann::json(nullptr);
  j["may_never_settle"] = s.may_never_settle;
  j["unknown"] = s.unknown ? nlohmann::json(*s.unknown) : nlohmann::json(nullptr);
  j["settled_in"] = s.settled_in;
  return j;
}

nlohmann::json run_json(const fe::TraceRun& r) {
  nlohmann::json ticks = nlohmann::json::array();
  for (const auto& t : r.ticks) {
    ticks.push_back({{"input", t.input}, {"output", t.output}, {"state", t.state}, {"partial", t.partial}});
  }
  return {{"matched", r.matched}, {"complete", r.complete}, {"ticks", ticks}, {"offered", r.offered}};
}

nlohmann::json part_json(const fe::DiffPart& p) {
  nlohmann::json j;
  j["assumption"] = p.assumption.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.assumption);
  auto size = [](const fe::SideSize& s) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& q : s.minimised) {
      m[std::string(fe::to_string(q.equivalence))] =
          q.done ? nlohmann::json{{"states", q.states}, {"transitions", q.transitions}} : nlohmann::json(nullptr);
    }
    return nlohmann::json{{"robot_states", s.robot_states}, {"ticks", s.ticks},
                          {"lts_states", s.lts_states},     {"lts_transitions", s.lts_transitions},
                          {"complete", s.complete},         {"minimised", m}};
  };
  j["sizes"] = {{"a", size(p.a)}, {"b", size(p.b)}};
  j["verdicts"] = nlohmann::json::array();
  for (const auto& v : p.verdicts) {
    nlohmann::json x;
    x["equivalence"] = fe::to_string(v.equivalence);
    x["verdict"] = v.inconclusive ? "inconclusive" : v.equivalent ? "equivalent" : "not equivalent";
    if (v.inconclusive) x["reason"] = *v.inconclusive;
    if (v.trace) {
      x["trace"] = *v.trace;
      x["trace_side"] = side_name(v.trace_side);
      x["run_a"] = run_json(*v.run_a);
      x["run_b"] = run_json(*v.run_b);
    }
    if (v.formula) {
      x["formula"] = *v.formula;
      x["formula_size"] = v.formula_size;
    }
    j["verdicts"].push_back(std::move(x));
  }
  j["latency"] = nlohmann::json::array();
  for (const auto& row : p.latencies) {
    j["latency"].push_back(
        {{"class", row.input_class}, {"stimulus", row.stimulus}, {"a", settling_json(row.a)}, {"b", settling_json(row.b)}});
  }
  return j;
}

void print_run(const fe::TraceRun& r, const std::string& label, std::size_t trace_length, std::ostream& out) {
  if (r.complete) {
    out << fmt::format("      {} performs it in {} tick{}:\n", label, r.ticks.size(), r.ticks.size() == 1 ? "" : "s");
  } else {
    out << fmt::format("      {} performs {} of its {} actions, in {} tick{}, then cannot go on:\n", label, r.matched,
                       trace_length, r.ticks.size(), r.ticks.size() == 1 ? "" : "s");
  }
  for (std::size_t i = 0; i < r.ticks.size(); ++i) {
    const auto& t = r.ticks[i];
    out << fmt::format("        tick {:>3}: {:<22} -> {}\n", i + 1, t.input.empty() ? "nothing arrives" : t.input,
                       t.partial            ? "(the tick's output is still to come)"
                       : t.output.empty()   ? "no visible change"
                                            : t.output);
  }
  if (!r.complete) {
    out << fmt::format("        it offers instead: {}\n",
                       r.offered.empty() ? "nothing (it is stuck)" : fmt::format("{}", fmt::join(r.offered, "  ")));
  }
}

void print_part(const fe::DiffPart& p, const ControllerInput& a, const ControllerInput& b, bool latency_wanted,
                std::ostream& out) {
  auto sizes = [&](const char* side, const ControllerInput& c, const fe::SideSize& s) {
    std::string mins;
    for (const auto& q : s.minimised) {
      mins += q.done ? fmt::format("  {} {}/{}", fe::to_string(q.equivalence), q.states, q.transitions)
                     : fmt::format("  {} -", fe::to_string(q.equivalence));
    }
    out << fmt::format("  {} {} ({}): {} robot states, {} ticks; LTS {} states, {} transitions;{}{}\n", side, c.spec,
                       c.kind(), s.robot_states, s.ticks, s.lts_states, s.lts_transitions,
                       mins.empty() ? "" : " minimised (states/transitions):", mins);
    if (!s.complete) out << "    (incomplete: a limit was reached)\n";
  };
  sizes("A", a, p.a);
  sizes("B", b, p.b);
  for (const auto& v : p.verdicts) {
    const std::string name = fmt::format("{} {}", fe::to_string(v.equivalence),
                                         v.equivalence == fe::Equivalence::trace ? "equivalence" : "bisimulation");
    if (v.inconclusive) {
      out << fmt::format("  {}: inconclusive ({})\n", name, *v.inconclusive);
      continue;
    }
    out << fmt::format("  {}: {}\n", name, v.equivalent ? "equivalent" : "NOT equivalent");
    if (v.trace) {
      out << fmt::format("    shortest distinguishing trace ({} can, {} cannot): {}\n", side_name(v.trace_side),
                         side_name(1 - v.trace_side), fmt::join(*v.trace, " "));
      print_run(*v.run_a, "A", v.trace->size(), out);
      print_run(*v.run_b, "B", v.trace->size(), out);
    } else if (!v.equivalent) {
      out << "    the two have the same traces: only the branching structure differs\n";
    }
    if (v.formula) {
      out << fmt::format("    distinguishing formula (true for A, false for B; checked on both): {}\n", *v.formula);
    }
  }
  if (!latency_wanted) {
  } else if (p.latencies.empty()) {
    out << "  latency: no message object either side receives, so no input class to measure\n";
  } else {
    out << "  latency: ticks from the first tick of the stimulus until the observables can no longer change\n";
    std::size_t w = 8;
    for (const auto& row : p.latencies) w = std::max(w, row.stimulus.size());
    out << fmt::format("    {:<{}}  {:>12}  {:>12}\n", "stimulus", w, "A", "B");
    for (const auto& row : p.latencies) {
      out << fmt::format("    {:<{}}  {:>12}  {:>12}\n", row.stimulus, w, range_text(row.a), range_text(row.b));
    }
    std::vector<std::string> why;
    for (const auto& row : p.latencies) {
      for (const auto* side : {&row.a, &row.b}) {
        if (side->unknown && std::find(why.begin(), why.end(), *side->unknown) == why.end()) {
          why.push_back(*side->unknown);
        }
      }
    }
    for (const auto& w : why) out << fmt::format("    unknown: {}\n", w);
    out << "    settled in (A | B):\n";
    for (const auto& row : p.latencies) {
      out << fmt::format("    {:<{}}  {} | {}\n", row.stimulus, w,
                         row.a.settled_in.empty() ? "-" : fmt::format("{}", fmt::join(row.a.settled_in, " or ")),
                         row.b.settled_in.empty() ? "-" : fmt::format("{}", fmt::join(row.b.settled_in, " or ")));
    }
  }
}

}  // namespace

std::optional<DiffRun> compute_diff(const DiffOptions& options, std::ostream& err) {
  const auto mode = mode_option(options.mode, err);
  if (!mode) return std::nullopt;
  fe::DiffOptions diff;
  diff.max_states = static_cast<std::size_t>(options.max_states);
  fe::BudgetLimits limits;
  limits.time_limit = options.time_limit;
  const auto memory_option = max_memory_option(options.max_memory, err);
  if (!memory_option) return std::nullopt;
  limits.max_memory = *memory_option;
  limits.interrupt = &interrupted();
  const bool show_progress = !options.no_progress && (options.progress_given || isatty(STDERR_FILENO));
  bool progress_shown = false;
  if (show_progress) {
    limits.progress = [&err, &progress_shown](const fe::DiffProgress& p) {
      progress_shown = true;
      err << fmt::format("\r  diff: {}: {} states, {:.1f} s, {}   ", p.phase, p.states, p.seconds,
                         human_bytes(static_cast<double>(p.memory_bytes)))
          << std::flush;
    };
  }
  struct EndLine {  // the progress line ends before anything else is written
    const bool& on;
    std::ostream& err;
    ~EndLine() {
      if (on) err << "\n";
    }
  } end_line{progress_shown, err};
  InterruptScope interrupt_scope;
  fe::Budget budget(std::move(limits));
  diff.budget = &budget;
  diff.latencies = !options.no_latency;
  auto observe = parse_observe(options.observe);
  if (!observe) {
    err << fmt::format("xpmc: error: --observe '{}' is not a comma list of led, motion, sent\n", options.observe);
    return std::nullopt;
  }
  diff.observe = *observe;
  if (!options.equivalences.empty()) {
    diff.equivalences.clear();
    for (const auto& e : options.equivalences) {
      if (e == "all") {
        diff.equivalences = {fe::Equivalence::strong, fe::Equivalence::branching, fe::Equivalence::trace};
        break;
      }
      auto parsed = fe::parse_equivalence(e);
      if (!parsed) {
        err << fmt::format("xpmc: error: unknown equivalence '{}' (strong, branching, trace or all)\n", e);
        return std::nullopt;
      }
      if (std::find(diff.equivalences.begin(), diff.equivalences.end(), *parsed) == diff.equivalences.end()) {
        diff.equivalences.push_back(*parsed);
      }
    }
  }
  DiffRun run;
  run.latencies = diff.latencies;
  // --time-limit covers loading too (model::Stopped, caught by run_diff).
  const model::StopCheck stop = model::stop_after(options.time_limit);
  run.a = read_controller(options.a, options.strict, options.expansion, err, stop);
  run.b = read_controller(options.b, options.strict, options.expansion, err, stop);
  if (!run.a || !run.b) return std::nullopt;
  const auto& a = run.a;
  const auto& b = run.b;
  auto setup = read_one_robot_setup(options.profile, options.scenario,
                                    "diff compares one robot's controllers; this scenario is a swarm", err);
  if (!setup) return std::nullopt;

  // The parts: the loops as given, then each assumption.
  struct Assumed {
    std::string label;
    kilobot::Scenario scenario;
    std::unique_ptr<model::SourceFile> file;
  };
  std::vector<Assumed> assumed;
  assumed.push_back({"", setup->scenario, nullptr});
  for (const auto& what : options.assume) {
    if (what == "slow") {
      Assumed s{"slow: messages arrive only while the controller is quiet", setup->scenario, nullptr};
      s.scenario.slow = true;
      assumed.push_back(std::move(s));
      continue;
    }
    auto other =
        read_one_robot_setup(options.profile, what, "an assumption is a scenario for one robot, not a swarm", err);
    if (!other) return std::nullopt;
    assumed.push_back({fmt::format("the scenario {}", what), other->scenario, std::move(other->scenario_file)});
  }

  for (const auto& as : assumed) {
    const model::SourceFile* where = as.file ? as.file.get() : setup->scenario_file.get();
    auto la = controller_loop(*a, setup->profile, *mode, as.scenario, where, err);
    auto lb = controller_loop(*b, setup->profile, *mode, as.scenario, where, err);
    if (!la || !lb) return std::nullopt;
    fe::DiffPart part = fe::diff_controllers(*la, *lb, diff);
    part.assumption = as.label;
    run.parts.push_back(std::move(part));
    if (!run.loop_a) {  // the loops as given, for what their states show
      run.loop_a = std::move(la);
      run.loop_b = std::move(lb);
    }
  }
  return run;
}

nlohmann::json diff_document(const DiffRun& run, const DiffOptions& options) {
  nlohmann::json j;
  j["format"] = "xpmc-diff";
  j["version"] = 1;
  const int code = diff_exit_code(run);
  j["result"] = code == kExitViolated ? "not equivalent" : code == kExitInconclusive ? "inconclusive" : "equivalent";
  j["a"] = {{"controller", run.a->spec}, {"kind", run.a->kind()}};
  j["b"] = {{"controller", run.b->spec}, {"kind", run.b->kind()}};
  j["observe"] = options.observe;
  j["scenario"] = options.scenario.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.scenario);
  j["parts"] = nlohmann::json::array();
  for (const auto& p : run.parts) j["parts"].push_back(part_json(p));
  return j;
}

int diff_exit_code(const DiffRun& run) {
  bool different = false, inconclusive = false;
  for (const auto& v : run.parts.at(0).verdicts) {
    if (v.inconclusive) {
      inconclusive = true;
    } else if (!v.equivalent) {
      different = true;
    }
  }
  if (different) return kExitViolated;
  return inconclusive ? kExitInconclusive : kExitHolds;
}

int run_diff(const DiffOptions& options, std::ostream& out, std::ostream& err) {
  const model::InputLog inputs;
  // --max-memory bounds the whole run (model/heap.hpp); a size that is not
  // one is compute_diff's error.
  const model::heap::LimitScope heap_limit(parse_memory_size(options.max_memory).value_or(0));
  std::optional<DiffRun> computed;
  try {
    computed = compute_diff(options, err);
  } catch (const model::Stopped&) {
    err << fmt::format("xpmc: stopped: time limit reached while loading {} and {} (--time-limit {} s): "
                       "inconclusive\n",
                       options.a, options.b, options.time_limit);
    return kExitInconclusive;
  }
  if (!computed) return kExitBadInput;
  const DiffRun& run = *computed;
  const auto& parts = run.parts;
  const auto& a = run.a;
  const auto& b = run.b;
  if (!options.write_lts.empty()) {
    // One directory of .aut files, written whole (output_file.hpp).
    const fe::DiffPart& part = parts[0];
    std::vector<OutputFile> files;
    auto add = [&](const std::string& name, const fe::Lts& lts) {
      std::ostringstream text;
      fe::write_aut(text, lts);
      files.push_back({name, text.str()});
    };
    for (auto [side, lts, size] : {std::tuple{"a", &part.lts_a, &part.a}, std::tuple{"b", &part.lts_b, &part.b}}) {
      add(fmt::format("{}.aut", side), lts->lts);
      for (const auto& m : size->minimised) {
        if (m.quotient) add(fmt::format("{}.{}.aut", side, fe::to_string(m.equivalence)), *m.quotient);
      }
    }
    const auto aut_file = [](std::string_view entry) {  // a.aut, b.branching.aut, ...
      return (entry.starts_with("a.") || entry.starts_with("b.")) && entry.ends_with(".aut") &&
             entry.find('/') == std::string_view::npos;
    };
    std::string warning;
    if (const std::string failed = write_directory(options.write_lts, files, aut_file, &warning); !failed.empty()) {
      err << fmt::format("xpmc: error: --write-lts: {}\n", failed);
      return kExitBadInput;
    }
    if (!warning.empty()) err << fmt::format("xpmc: warning: {}\n", warning);
  }
  if (options.json) {
    out << json_document(diff_document(run, options));
  } else {
    out << fmt::format("xpmc diff: A = {} ({}), B = {} ({})\n", a->spec, a->kind(), b->spec, b->kind());
    out << fmt::format("observing {}; inputs: {}\n", options.observe,
                       options.scenario.empty() ? "free (any set of messages each tick)" : options.scenario);
    for (std::size_t i = 0; i < parts.size(); ++i) {
      out << "\n"
          << (parts[i].assumption.empty() ? std::string("as given:")
                                           : fmt::format("assuming {}:", parts[i].assumption))
          << "\n";
      print_part(parts[i], *a, *b, run.latencies, out);
      if (i == 0) continue;
      for (std::size_t k = 0; k < parts[i].verdicts.size(); ++k) {
        const auto& before = parts[0].verdicts[k];
        const auto& now = parts[i].verdicts[k];
        if (!before.inconclusive && !now.inconclusive && !before.equivalent && now.equivalent) {
          out << fmt::format("  => under this assumption A and B become {} equivalent\n",
                             fe::to_string(now.equivalence));
        }
      }
    }
  }
  return diff_exit_code(run);
}

}  // namespace xpmc::cli
