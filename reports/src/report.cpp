// The HTML verification report and the trace picture (report.hpp).
#include "xpmc/reports/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <stdexcept>

#include <fmt/format.h>

#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/model/escape.hpp"
#include "xpmc/reports/views.hpp"

namespace xpmc::reports {

using nlohmann::json;

std::string html_escape(std::string_view text) { return model::escape::html(text); }

namespace {

std::string str(const json& j, const char* key, std::string fallback = {}) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

std::string joined(const json& list, std::string_view sep = " ") {
  std::string out;
  if (!list.is_array()) return out;
  for (const auto& x : list) {
    if (!out.empty()) out += sep;
    out += x.is_string() ? x.get<std::string>() : x.dump();
  }
  return out;
}

// --- the trace picture --------------------------------------------------------

// A robot's observables in a state text (RobotLoop::state_text ends in
// "| led red motion stop received {R} sent {R}").
struct Observables {
  std::string led, motion, sent;
};
std::optional<Observables> observables_of(const std::string& state_line) {
  static const std::regex tail(R"(\| led (\S+) motion (\S+) received \{[^}]*\} sent \{([^}]*)\}\s*$)");
  std::smatch m;
  if (!std::regex_search(state_line, m, tail)) return std::nullopt;
  return Observables{m[1], m[2], m[3]};
}

std::string observables_line(const std::string& led, const std::string& motion, const std::string& sent) {
  std::string out = fmt::format("led {}, {}", led, motion);
  if (!sent.empty()) out += fmt::format("\nsends {}", sent);
  return out;
}

// The colony environments of a colony's configuration text, the objects a
// robot's colony keeps between ticks (`... | env: R c_R}` gives "env: R c_R").
std::string environments_of(const std::string& configuration) {
  std::string out;
  for (std::size_t at = configuration.find("env:"); at != std::string::npos; at = configuration.find("env:", at + 1)) {
    if (at > 0 && configuration[at - 1] != ' ' && configuration[at - 1] != '{') continue;  // in_global_env: etc.
    const auto end = configuration.find_first_of("|}", at);
    std::string part = configuration.substr(at, end == std::string::npos ? std::string::npos : end - at);
    while (!part.empty() && part.back() == ' ') part.pop_back();
    if (part.ends_with(':')) part += " (empty)";
    out += (out.empty() ? "" : "\n") + part;
  }
  return out;
}

// A colony's configuration one part per line: `pi{AG_1: e f | env: f*3}`
// becomes "pi", "AG_1: e f" and "env: f*3".
std::string configuration_lines(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '|' || c == '{') {
      while (!out.empty() && out.back() == ' ') out.pop_back();
      out += '\n';
      while (i + 1 < text.size() && text[i + 1] == ' ') ++i;
    } else if (c != '}') {
      out += c;
    }
  }
  return out;
}

const char* fill_of_led(const std::string& led) {
  const auto c = kilobot::parse_colour(led);
  return c ? led_fill(*c) : "white";
}

struct TraceShape {
  std::vector<std::string> labels;  // per state, [0] the initial one
  std::vector<std::string> fills;   // per state
  std::vector<std::string> steps;   // per step (steps[i]: state i to i + 1)
};

TraceShape shape_of(const json& trace) {
  const std::string format = str(trace, "format");
  const auto& steps = trace.at("steps");
  TraceShape s;
  const bool fsm = str(trace, "controller") == "fsm";
  if (format == "xpmc-trace") {
    s.labels.push_back(configuration_lines(trace.at("initial").get<std::string>()));
    for (const auto& st : steps) {
      s.labels.push_back(configuration_lines(st.at("configuration").get<std::string>()));
      std::vector<std::string> chosen;
      for (const auto& c : st.at("choices")) {
        chosen.push_back(fmt::format("{} p{}", str(c, "agent"), c.at("program").get<long long>()));
      }
      std::string label = fmt::format("step {}", st.at("step").get<long long>());
      if (!chosen.empty()) label += "\n" + fmt::format("{}", fmt::join(chosen, ", "));
      if (str(st, "status") != "finished") label += "\n" + str(st, "status");
      s.steps.push_back(std::move(label));
    }
    s.fills.assign(s.labels.size(), "white");
  } else if (format == "xpmc-robot-trace") {
    const auto first = observables_of(trace.at("initial_state").get<std::string>());
    std::string label = fsm ? str(trace, "initial") + "\n" : std::string();
    label += first ? observables_line(first->led, first->motion, first->sent) : std::string("initial");
    if (!fsm) label += "\n" + environments_of(str(trace, "initial"));
    s.labels.push_back(std::move(label));
    s.fills.push_back(first ? fill_of_led(first->led) : "white");
    for (const auto& st : steps) {
      std::string l = fsm ? str(st, "configuration") + "\n" : std::string();
      l += observables_line(str(st, "led"), str(st, "motion"), joined(st.at("sent")));
      if (!fsm) l += "\n" + environments_of(str(st, "configuration"));
      if (str(st, "status") != "finished") l += "\n" + str(st, "status");
      s.labels.push_back(std::move(l));
      s.fills.push_back(fill_of_led(str(st, "led")));
      std::string edge = fmt::format("tick {}", st.at("tick").get<long long>());
      if (!st.at("received").empty()) edge += "\nin " + joined(st.at("received"));
      for (const auto& a : st.at("answers")) edge += fmt::format("\n{} answers {}", str(a, "agent"), str(a, "response"));
      s.steps.push_back(std::move(edge));
    }
  } else if (format == "xpmc-swarm-trace") {
    // robots one per line: "robot 3: led red, stop, sends R"
    std::vector<std::string> lines;
    std::string text = trace.at("initial_state").get<std::string>(), line;
    std::string label;
    for (std::size_t at = 0; at <= text.size(); ++at) {
      if (at < text.size() && text[at] != '\n') {
        line += text[at];
        continue;
      }
      const auto colon = line.find(':');
      const auto o = observables_of(line);
      if (o && colon != std::string::npos) {
        label += fmt::format("{}{}: led {}, {}{}", label.empty() ? "" : "\n", line.substr(0, colon), o->led, o->motion,
                             o->sent.empty() ? "" : ", sends " + o->sent);
      }
      line.clear();
    }
    s.labels.push_back(label.empty() ? std::string("initial") : label);
    s.fills.push_back("white");
    for (const auto& st : steps) {
      std::string l;
      for (const auto& r : st.at("robots")) {
        const std::string sent = joined(r.at("sent"));
        l += fmt::format("{}robot {}: led {}, {}{}{}", l.empty() ? "" : "\n", r.at("robot").get<long long>(),
                         str(r, "led"), str(r, "motion"), sent.empty() ? "" : ", sends " + sent,
                         str(r, "status") == "finished" ? "" : ", " + str(r, "status"));
      }
      s.labels.push_back(std::move(l));
      s.fills.push_back("white");
      std::vector<std::string> heard;
      for (const auto& h : st.at("heard")) heard.push_back(fmt::format("{}\u2192{}", h.at(0).get<long long>(), h.at(1).get<long long>()));
      std::string edge = fmt::format("tick {}", st.at("tick").get<long long>());
      if (!heard.empty()) edge += "\nheard " + fmt::format("{}", fmt::join(heard, " "));
      s.steps.push_back(std::move(edge));
    }
  } else {
    throw std::invalid_argument(fmt::format("not a trace document (format '{}')", format));
  }
  return s;
}

}  // namespace

Drawing trace_view(const json& trace, const std::string& title, std::size_t max_states) {
  if (!trace.is_object() || !trace.contains("steps")) throw std::invalid_argument("not a trace document");
  TraceShape s;
  try {
    s = shape_of(trace);
  } catch (const json::exception& e) {
    throw std::invalid_argument(fmt::format("not a trace document: {}", e.what()));
  }
  max_states = std::max<std::size_t>(max_states, 5);
  const std::size_t n = s.labels.size();  // states
  const std::string result = str(trace, "result");
  std::optional<std::size_t> loop_start;
  if (result == "lasso" && trace.contains("loop_start")) loop_start = trace.at("loop_start").get<std::size_t>();

  Drawing d;
  d.title = title;
  d.graph = {{"rankdir", "LR"}, {"fontname", "Helvetica"}, {"nodesep", "0.2"}, {"ranksep", "0.3"}};
  d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "10"}, {"shape", "box"}, {"style", "rounded,filled"}};
  d.edge_defaults = {{"fontname", "Helvetica"}, {"fontsize", "9"}};
  // A lasso's last state is the state its loop starts at: drawn once.
  const std::size_t drawn = loop_start && *loop_start < n - 1 ? n - 1 : n;
  const bool elide = drawn > max_states;
  const std::size_t head = elide ? (max_states - 1) / 2 : drawn;
  const std::size_t tail_from = elide ? drawn - (max_states - 1 - head) : drawn;
  std::vector<std::size_t> node(n, SIZE_MAX);
  std::size_t gap = SIZE_MAX;
  for (std::size_t i = 0; i < drawn; ++i) {
    if (i >= head && i < tail_from) {
      if (gap == SIZE_MAX) {
        gap = d.add_node("gap", fmt::format("\u2026 {} states left out \u2026", tail_from - head),
                         {{"style", "dashed"}, {"shape", "box"}});
      }
      node[i] = gap;
      continue;
    }
    Attributes a{{"fillcolor", s.fills[i]}};
    if (i == 0) a["penwidth"] = "2";
    if (i + 1 == drawn && !loop_start) {
      a["color"] = "#c00000";
      a["penwidth"] = "2.5";
    }
    if (loop_start && i == *loop_start) a["peripheries"] = "2";
    node[i] = d.add_node(fmt::format("s{}", i), fmt::format("{}\n{}", i == 0 ? "initial" : fmt::format("state {}", i), s.labels[i]), a);
  }
  if (drawn < n) node[n - 1] = node[*loop_start];
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t from = node[i], to = node[i + 1];
    if (from == gap && to == gap) continue;
    Attributes a;
    std::string label = s.steps[i];
    if (drawn < n && i + 2 == n) {
      a = {{"style", "dashed"}, {"color", "#c00000"}, {"constraint", "false"}};
      label += "\n(the loop again)";
    }
    d.add_edge(from, to, label, a);
  }
  const bool start_marker = n > 0;
  if (start_marker) {
    const std::size_t start = d.add_node("start", "", {{"shape", "point"}, {"style", "filled"}, {"width", "0.08"}});
    d.add_edge(start, node[0]);
  }
  return d;
}

namespace {

// --- the page -----------------------------------------------------------------

constexpr const char* kStyle = R"(
:root { --ok: #1a7f37; --bad: #c00000; --open: #9a6700; --line: #d0d7de; --soft: #f6f8fa; }
* { box-sizing: border-box; }
body { font: 14px/1.45 -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #1f2328; margin: 0; }
header, main, footer { max-width: 1200px; margin: 0 auto; padding: 0 1.5rem; }
header { padding-top: 1.2rem; border-bottom: 1px solid var(--line); }
h1 { font-size: 1.6rem; margin: 0 0 .3rem; }
h2 { font-size: 1.25rem; margin: 2rem 0 .6rem; border-bottom: 1px solid var(--line); padding-bottom: .2rem; }
h3 { font-size: 1.05rem; margin: 1.4rem 0 .4rem; }
nav a { margin-right: 1rem; }
dl.inputs { display: grid; grid-template-columns: max-content 1fr; gap: .1rem 1rem; margin: .5rem 0 1rem; }
dl.inputs dt { color: #57606a; } dl.inputs dd { margin: 0; font-family: ui-monospace, monospace; }
.tiles { display: flex; gap: 1rem; flex-wrap: wrap; margin: .8rem 0; }
.tile { border: 1px solid var(--line); border-radius: 6px; padding: .5rem 1rem; min-width: 9rem; }
.tile b { display: block; font-size: 1.6rem; }
table { border-collapse: collapse; width: 100%; margin: .4rem 0 1rem; font-size: 13px; }
th, td { border: 1px solid var(--line); padding: .25rem .45rem; text-align: left; vertical-align: top; }
th { background: var(--soft); }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code, .mono { font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size: 12px; }
.verdict { font-weight: 600; white-space: nowrap; }
.holds, .equivalent { color: var(--ok); } .violated, .not-equivalent { color: var(--bad); }
.inconclusive { color: var(--open); }
tr.row-violated td { background: #fff5f5; }
tr.row-inconclusive td { background: #fffbea; }
td { overflow-wrap: break-word; }
table#properties { table-layout: fixed; } table#properties td { overflow-wrap: anywhere; }
figure { margin: .6rem 0 1.2rem; overflow-x: auto; border: 1px solid var(--line); border-radius: 6px; padding: .5rem; }
figure svg { height: auto; display: block; margin: 0 auto; }  /* natural size: a wide picture scrolls */
figcaption { color: #57606a; font-size: 12px; margin-top: .3rem; }
details { margin: .4rem 0 1rem; } summary { cursor: pointer; color: #0969da; }
.note { color: #57606a; }
footer { color: #57606a; font-size: 12px; padding: 2rem 1.5rem; }
)";

std::string verdict_class(const std::string& v) {
  if (v == "holds" || v == "equivalent") return "holds";
  if (v == "violated" || v == "not equivalent") return "violated";
  return "inconclusive";
}

std::string verdict_span(const std::string& v) {
  return fmt::format(R"(<span class="verdict {}">{}</span>)", verdict_class(v), html_escape(v));
}

std::string num(double x) {
  if (x == static_cast<double>(static_cast<long long>(x))) return fmt::format("{}", static_cast<long long>(x));
  return fmt::format("{:.3g}", x);
}

std::string seconds(double s) { return s < 0.01 ? fmt::format("{:.1f} ms", s * 1000) : fmt::format("{:.2f} s", s); }

std::string bytes(double b) {
  if (b >= 1 << 20) return fmt::format("{:.1f} MiB", b / (1 << 20));
  if (b >= 1 << 10) return fmt::format("{:.1f} KiB", b / (1 << 10));
  return fmt::format("{} B", static_cast<long long>(b));
}

// An inline SVG from render(): its XML prolog dropped and its ids made
// unique in the page (Graphviz numbers them per picture).
std::string inline_svg(const std::string& svg, const std::string& prefix) {
  const auto start = svg.find("<svg");
  if (start == std::string::npos) throw RenderError("a picture is not SVG");
  std::string body = svg.substr(start);
  std::string out;
  out.reserve(body.size() + 256);
  const std::string from = " id=\"", to = fmt::format(" id=\"{}-", prefix);
  std::size_t at = 0;
  for (std::size_t hit; (hit = body.find(from, at)) != std::string::npos; at = hit + from.size()) {
    out.append(body, at, hit - at);
    out += to;
  }
  out.append(body, at);
  return out;
}

// A part of the page; its pictures are numbered under its own prefix, so
// that parts can be built apart and joined.
struct Page {
  std::string prefix = "fig";
  std::string html;
  std::size_t figures = 0;
  void figure(const std::string& svg, const std::string& caption) {
    const std::string id = fmt::format("{}{}", prefix, figures++);
    html += fmt::format("<figure id=\"{}\">\n{}\n<figcaption>{}</figcaption></figure>\n", id, inline_svg(svg, id),
                        html_escape(caption));
  }
};

// A run's exploration, or null for an SMT-only run (no exploration).
const json* exploration_of(const json& run) {
  const auto it = run.find("exploration");
  return it != run.end() && it->is_object() ? &*it : nullptr;
}

// Where a run checked its properties, in words.
std::string run_where(const json& run) {
  const auto it = run.find("robot");
  if (it == run.end() || it->is_null()) return "the colony on its own";
  const std::string scenario = it->contains("scenario") && !(*it)["scenario"].is_null() ? (*it)["scenario"].get<std::string>() : "";
  const bool swarm = it->value("swarm", false);
  if (scenario.empty()) return "the robot's loop, free inputs";
  return fmt::format("{} under {}", swarm ? "the swarm" : "the robot's loop", scenario);
}

std::string property_id(std::size_t i) { return fmt::format("p{}", i + 1); }

// A trace's steps as a table: what arrived, what the colony chose, what
// the robot shows afterwards.
std::string step_table(const json& trace) {
  const std::string format = str(trace, "format");
  const auto& steps = trace.at("steps");
  std::string h = "<table class=\"steps\">\n";
  if (format == "xpmc-trace") {
    h += "<tr><th>step</th><th>status</th><th>programs chosen</th><th>configuration after</th></tr>\n";
    h += fmt::format("<tr><td class=\"num\">0</td><td></td><td>(initial)</td><td class=\"mono\">{}</td></tr>\n",
                     html_escape(str(trace, "initial")));
    for (const auto& st : steps) {
      std::string chosen;
      for (const auto& c : st.at("choices")) {
        chosen += fmt::format("{}<code>{}</code> program {} (line {}): <code>{}</code>", chosen.empty() ? "" : "<br>",
                              html_escape(str(c, "agent")), c.at("program").get<long long>(),
                              c.at("line").get<long long>(), html_escape(str(c, "text")));
      }
      if (st.contains("error")) chosen += "<br><b>error:</b> " + html_escape(str(st.at("error"), "message"));
      h += fmt::format("<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td class=\"mono\">{}</td></tr>\n",
                       st.at("step").get<long long>(), html_escape(str(st, "status")), chosen,
                       html_escape(str(st, "configuration")));
    }
  } else if (format == "xpmc-robot-trace") {
    h += "<tr><th>tick</th><th>arrived</th><th>what the controller did</th><th>LED</th><th>motion</th><th>sends</th>"
         "<th>controller after</th></tr>\n";
    h += fmt::format("<tr><td class=\"num\">0</td><td></td><td>(initial)</td><td></td><td></td><td></td>"
                     "<td class=\"mono\">{}</td></tr>\n",
                     html_escape(str(trace, "initial")));
    for (const auto& st : steps) {
      std::string arrived = joined(st.at("received"));
      for (const auto& a : st.at("answers")) {
        arrived += fmt::format("{}{} answers {}", arrived.empty() ? "" : "; ", str(a, "agent"), str(a, "response"));
      }
      std::string did;
      if (st.contains("choices")) {
        for (const auto& c : st.at("choices")) {
          did += fmt::format("{}<code>{}</code> p{} (line {})", did.empty() ? "" : ", ", html_escape(str(c, "agent")),
                             c.at("program").get<long long>(), c.at("line").get<long long>());
        }
      } else if (st.contains("fsm")) {
        const auto& f = st.at("fsm");
        did = f.at("transition").is_null() ? "no transition fires"
                                           : fmt::format("transition {} fires", f.at("transition").get<long long>());
        if (!f.at("last_message").is_null()) did += fmt::format(" (last message {})", html_escape(str(f, "last_message")));
      }
      if (str(st, "status") != "finished") did += fmt::format(" <b>{}</b>", html_escape(str(st, "status")));
      if (st.contains("error")) did += "<br><b>error:</b> " + html_escape(str(st.at("error"), "message"));
      h += fmt::format(
          "<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td class=\"mono\">{}</td></tr>\n",
          st.at("tick").get<long long>(), html_escape(arrived.empty() ? "nothing" : arrived), did,
          html_escape(str(st, "led")), html_escape(str(st, "motion")), html_escape(joined(st.at("sent"))),
          html_escape(str(st, "configuration")));
    }
  } else {  // swarm
    h += "<tr><th>tick</th><th>heard (from\u2192to)</th><th>robot</th><th>arrived</th><th>LED</th><th>motion</th>"
         "<th>sends</th><th>controller after</th></tr>\n";
    for (const auto& st : steps) {
      std::vector<std::string> heard;
      for (const auto& l : st.at("heard")) heard.push_back(fmt::format("{}\u2192{}", l.at(0).get<long long>(), l.at(1).get<long long>()));
      const auto& robots = st.at("robots");
      for (std::size_t k = 0; k < robots.size(); ++k) {
        const auto& r = robots[k];
        std::string first;
        if (k == 0) {
          first = fmt::format("<td class=\"num\" rowspan=\"{0}\">{1}</td><td rowspan=\"{0}\">{2}</td>", robots.size(),
                              st.at("tick").get<long long>(), html_escape(fmt::format("{}", fmt::join(heard, " "))));
        }
        const std::string arrived = joined(r.at("received"));
        h += fmt::format(
            "<tr>{}<td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"mono\">{}</td></tr>\n",
            first, r.at("robot").get<long long>(), html_escape(arrived.empty() ? "nothing" : arrived),
            html_escape(str(r, "led")), html_escape(str(r, "motion")), html_escape(joined(r.at("sent"))),
            html_escape(str(r, "configuration")));
      }
    }
  }
  h += "</table>\n";
  if (str(trace, "result") == "lasso" && trace.contains("loop_start")) {
    h += fmt::format("<p class=\"note\">A lasso: after the last step the run is back in state {}, and repeats the "
                     "steps from there forever.</p>\n",
                     trace.at("loop_start").get<long long>());
  }
  return h;
}

// One trace: its picture (when asked) and its step table.
void trace_block(Page& page, const json& trace, const std::string& caption, bool picture, std::size_t max_states) {
  const std::size_t steps = trace.at("steps").size();
  if (picture) {
    page.figure(render(trace_view(trace, "", max_states), Format::svg), caption);
  } else {
    page.html += fmt::format("<p class=\"note\">{}</p>\n", html_escape(caption));
  }
  page.html += fmt::format("<details{}><summary>the {} step{} as a table</summary>\n", steps <= 40 ? " open" : "", steps,
                           steps == 1 ? "" : "s");
  page.html += step_table(trace);
  page.html += "</details>\n";
}

void model_section(Page& page, const ReportInput& in) {
  page.html += "<section id=\"model\"><h2>The model</h2>\n";
  const json& m = in.model;
  if (m.is_object() && m.contains("colonies")) {
    page.html += fmt::format("<p>{} <code>{}</code>: {} colon{}.</p>\n", str(m, "kind") == "swarm" ? "A P swarm" : "A P colony",
                             html_escape(str(m, "name")), m["colonies"].size(), m["colonies"].size() == 1 ? "y" : "ies");
    page.html += "<table id=\"colonies\"><tr><th>colony</th><th>capacity</th><th>alphabet</th><th>agents</th>"
                 "<th>programs</th><th>rules</th><th>environment objects</th></tr>\n";
    for (const auto& c : m["colonies"]) {
      std::string rules;
      long long total = 0;
      for (const auto& [kind, n] : c.at("rules").items()) {
        if (n.get<long long>() == 0) continue;
        total += n.get<long long>();
        rules += fmt::format("{}{} {}", rules.empty() ? "" : ", ", n.get<long long>(), kind);
      }
      page.html += fmt::format(
          "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>"
          "<td class=\"num\">{}</td><td>{} ({})</td><td class=\"num\">{}</td></tr>\n",
          html_escape(str(c, "name")), c.at("capacity").dump(), c.at("alphabet_size").dump(), c.at("agents").size(),
          c.at("programs").dump(), total, html_escape(rules), c.at("env_objects").dump());
    }
    page.html += "</table>\n";
  }
  for (const auto& f : in.figures) {
    if (f.section == Figure::Section::model) page.figure(f.svg, f.caption);
  }
  page.html += "</section>\n";
}

void properties_section(Page& page, const json& verify) {
  const auto& runs = verify.at("runs");
  page.html += "<section id=\"properties-section\"><h2>Properties</h2>\n";
  page.html += "<table id=\"properties\"><colgroup><col style=\"width:3%\"><col style=\"width:13%\">"
               "<col style=\"width:24%\"><col style=\"width:13%\"><col style=\"width:8%\"><col style=\"width:6%\">"
               "<col style=\"width:6%\"><col style=\"width:6%\"><col style=\"width:21%\"></colgroup>\n";
  page.html += "<tr><th>#</th><th>name</th><th>property</th><th>checked on</th>"
               "<th>verdict</th><th>engine</th><th>states explored</th><th>search time</th><th>why</th></tr>\n";
  std::size_t i = 0;
  for (const auto& run : runs) {
    const std::string where = run_where(run);
    const json* exploration = exploration_of(run);
    for (const auto& p : run.at("properties")) {
      const std::string verdict = str(p, "verdict");
      std::string states = exploration ? (*exploration).at("states").dump() : "";
      std::string time = exploration ? seconds((*exploration).at("seconds").get<double>()) : "";
      std::string why = html_escape(str(p, "message"));
      if (p.contains("smt") && p["smt"].is_object()) {
        const auto& s = p["smt"];
        why += fmt::format("<br>SMT: {} ({}, depth {}{})", verdict_span(str(s, "verdict")), html_escape(str(s, "message")),
                           s.at("depth").dump(),
                           s.contains("induction_k") && !s["induction_k"].is_null() ? fmt::format(", k = {}", s["induction_k"].dump()) : "");
        if (!exploration) {
          states = fmt::format("depth {}", s.at("depth").dump());
          time = seconds(s.at("seconds").get<double>());
        } else {
          time += fmt::format(" + {}", seconds(s.at("seconds").get<double>()));
        }
      }
      const bool has_cx = verdict == "violated" && !p.at("evidence").empty();
      page.html += fmt::format(
          "<tr class=\"row-{}\" id=\"{}\"><td class=\"num\">{}</td><td><code>{}</code></td><td><code>{}</code></td>"
          "<td>{}</td><td>{}{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}<br><span "
          "class=\"note\">{}</span></td></tr>\n",
          verdict_class(verdict), property_id(i), i + 1, html_escape(str(p, "name")), html_escape(str(p, "text")),
          html_escape(where), verdict_span(verdict),
          has_cx ? fmt::format(" <a href=\"#cx-{}\">counterexample</a>", property_id(i)) : "",
          html_escape(str(p, "engine")), html_escape(states), html_escape(time), why, html_escape(str(p, "source")));
      ++i;
    }
  }
  page.html += "</table>\n</section>\n";
}

void explorations_section(Page& page, const json& verify) {
  page.html += "<section id=\"explorations-section\"><h2>Explorations</h2>\n";
  page.html += "<p>One exploration per section of the property files; every property of a section is checked on "
               "its graph.</p>\n";
  page.html += "<table id=\"explorations\"><tr><th>run</th><th>checked on</th><th>delivery</th><th>states</th>"
               "<th>transitions</th><th>depth</th><th>complete</th><th>time</th><th>states/s</th><th>bytes/state</th>"
               "<th>memory</th><th>properties</th></tr>\n";
  std::size_t k = 0;
  for (const auto& run : verify.at("runs")) {
    const std::string delivery = run.contains("robot") && run["robot"].is_object() ? str(run["robot"], "delivery") : "";
    if (!exploration_of(run)) {
      page.html += fmt::format("<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td colspan=\"8\">SMT only: no "
                               "exploration</td><td class=\"num\">{}</td></tr>\n",
                               k, html_escape(run_where(run)), html_escape(delivery), run.at("properties").size());
      ++k;
      continue;
    }
    const auto& e = run.at("exploration");
    const bool complete = e.at("complete").get<bool>();
    page.html += fmt::format(
        "<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>"
        "<td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td "
        "class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>\n",
        k, html_escape(run_where(run)), html_escape(delivery), e.at("states").dump(), e.at("transitions").dump(),
        e.at("depth").dump(),
        complete ? "yes" : fmt::format("<span class=\"inconclusive\">no: {}</span>", html_escape(str(e, "limit"))),
        seconds(e.at("seconds").get<double>()), num(std::round(e.at("states_per_second").get<double>())),
        num(std::round(e.at("bytes_per_state").get<double>())), bytes(e.at("peak_memory_bytes").get<double>()),
        run.at("properties").size());
    ++k;
  }
  page.html += "</table>\n</section>\n";
}

void latency_section(Page& page, const json& verify) {
  std::string rows;
  std::size_t i = 0;
  for (const auto& run : verify.at("runs")) {
    for (const auto& p : run.at("properties")) {
      if (p.contains("latency")) {
        const auto& l = p.at("latency");
        const auto bound = [](const json& x) { return x.is_null() ? std::string("\u2013") : x.dump(); };
        rows += fmt::format(
            "<tr><td><a href=\"#{}\"><code>{}</code></a></td><td><code>{}</code></td><td>{}</td><td "
            "class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n",
            property_id(i), html_escape(str(p, "name")), html_escape(str(p, "text")), html_escape(run_where(run)),
            l.at("p_states").dump(), bound(l.at("min")), bound(l.at("max")),
            l.at("unbounded").get<bool>() ? "<span class=\"violated\">yes: Q can be avoided forever</span>" : "no",
            verdict_span(str(p, "verdict")));
      }
      ++i;
    }
  }
  if (rows.empty()) return;
  page.html += "<section id=\"latency-section\"><h2>Step latencies</h2>\n<p>For <code>latency P ~&gt; Q</code>: "
               "over every reachable state where P holds, the fewest and the most steps (ticks, in a robot's loop) "
               "until Q holds.</p>\n";
  page.html += "<table id=\"latency\"><tr><th>name</th><th>property</th><th>checked on</th><th>P-states</th>"
               "<th>min</th><th>max</th><th>unbounded</th><th>verdict</th></tr>\n" +
               rows + "</table>\n</section>\n";
}

void counterexamples_section(Page& page, const ReportInput& in) {
  Page cx, found;
  cx.prefix = "cx-fig";
  found.prefix = "finding-fig";
  std::size_t i = 0;
  for (const auto& run : in.verify.at("runs")) {
    for (const auto& p : run.at("properties")) {
      if (str(p, "verdict") == "violated" && !p.at("evidence").empty()) {
        cx.html += fmt::format("<article id=\"cx-{}\"><h3>{} <code>{}</code>: {}</h3>\n", property_id(i),
                               property_id(i), html_escape(str(p, "name")), verdict_span("violated"));
        cx.html += fmt::format("<p><code>{}</code> on {} ({}). {}.</p>\n", html_escape(str(p, "text")),
                               html_escape(run_where(run)), html_escape(str(p, "source")), html_escape(str(p, "message")));
        for (const auto& e : p.at("evidence")) {
          if (e.contains("trace")) {
            trace_block(cx, e.at("trace"), str(e, "what", str(e.at("trace"), "evidence")), true, in.max_trace_states);
          }
        }
        cx.html += "</article>\n";
      }
      ++i;
    }
    for (const auto& f : run.at("findings")) {
      found.html += fmt::format("<h3>{} on {}</h3>\n<p>{}.</p>\n", html_escape(str(f, "kind")),
                                html_escape(run_where(run)), html_escape(str(f, "message")));
      if (f.contains("trace")) trace_block(found, f.at("trace"), str(f.at("trace"), "evidence"), true, in.max_trace_states);
    }
  }
  if (!cx.html.empty()) {
    page.html += "<section id=\"counterexamples\"><h2>Counterexamples</h2>\n<p>Each violated property with the run "
                 "that violates it: the picture shows the states of the run (the last one, or the start of the "
                 "loop of a lasso, marked), the table every step.</p>\n" +
                 cx.html + "</section>\n";
  }
  if (!found.html.empty()) {
    page.html += "<section id=\"findings\"><h2>Findings of the explorations</h2>\n<p>What the explorer found besides "
                 "the properties: a count past the bound, a firmware overflow.</p>\n" +
                 found.html + "</section>\n";
  }
}

std::string settling(const json& s) {
  if (s.contains("unknown") && !s.at("unknown").is_null()) {  // a limit: no figure, and not "never"
    return fmt::format("<span class=\"unknown\" title=\"{}\">unknown</span>", html_escape(s.at("unknown").get<std::string>()));
  }
  if (s.at("min").is_null()) return "never settles";
  if (s.at("may_never_settle").get<bool>()) return fmt::format("{}..never", s["min"].dump());
  if (s.at("min") == s.at("max")) return s["min"].dump();
  return fmt::format("{}..{}", s["min"].dump(), s["max"].dump());
}

std::string run_table(const json& run, const std::string& side) {
  std::string h = fmt::format("<p>{} {}:</p>\n<table class=\"run\"><tr><th>tick</th><th>input</th><th>output</th>"
                              "<th>state after</th></tr>\n",
                              side, run.at("complete").get<bool>() ? "performs the trace" : fmt::format("performs {} of its actions, then cannot go on", run.at("matched").dump()));
  std::size_t k = 0;
  for (const auto& t : run.at("ticks")) {
    ++k;
    h += fmt::format("<tr><td class=\"num\">{}</td><td><code>{}</code></td><td><code>{}</code></td><td "
                     "class=\"mono\">{}</td></tr>\n",
                     k, html_escape(str(t, "input").empty() ? "nothing arrives" : str(t, "input")),
                     html_escape(t.at("partial").get<bool>() ? "(still to come)"
                                 : str(t, "output").empty()  ? "no visible change"
                                                             : str(t, "output")),
                     html_escape(str(t, "state")));
  }
  h += "</table>\n";
  if (!run.at("complete").get<bool>()) {
    h += fmt::format("<p class=\"note\">It offers instead: <code>{}</code></p>\n",
                     html_escape(run.at("offered").empty() ? "nothing (it is stuck)" : joined(run.at("offered"), "  ")));
  }
  return h;
}

void diff_section(Page& page, const ReportInput& in) {
  if (!in.diff) return;
  const json& d = *in.diff;
  const std::string a = str(d.at("a"), "controller"), b = str(d.at("b"), "controller");
  page.html += fmt::format("<section id=\"diff\"><h2>Against {}</h2>\n<p>A = <code>{}</code> ({}), B = <code>{}</code> "
                           "({}), each in the robot's control loop, observing {}; inputs {}.</p>\n",
                           html_escape(b), html_escape(a), html_escape(str(d.at("a"), "kind")), html_escape(b),
                           html_escape(str(d.at("b"), "kind")), html_escape(str(d, "observe")),
                           d.at("scenario").is_null() ? "free" : "of " + html_escape(d["scenario"].get<std::string>()));
  for (const auto& part : d.at("parts")) {
    page.html += part.at("assumption").is_null()
                     ? std::string("<h3>As given</h3>\n")
                     : fmt::format("<h3>Assuming {}</h3>\n", html_escape(part["assumption"].get<std::string>()));
    page.html += "<table class=\"sizes\"><tr><th>side</th><th>robot states</th><th>ticks</th><th>LTS states</th>"
                 "<th>LTS transitions</th><th>minimised (states/transitions)</th></tr>\n";
    for (const auto& [side, name] : {std::pair{"a", a}, std::pair{"b", b}}) {
      const auto& s = part.at("sizes").at(side);
      std::string mins;
      for (const auto& [e, q] : s.at("minimised").items()) {
        mins += fmt::format("{}{} {}", mins.empty() ? "" : ", ", e,
                            q.is_null() ? std::string("\u2013") : fmt::format("{}/{}", q["states"].dump(), q["transitions"].dump()));
      }
      page.html += fmt::format("<tr><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">{}</td><td "
                               "class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>\n",
                               html_escape(name), s.at("robot_states").dump(), s.at("ticks").dump(),
                               s.at("lts_states").dump(), s.at("lts_transitions").dump(), html_escape(mins));
    }
    page.html += "</table>\n<table class=\"equivalences\"><tr><th>equivalence</th><th>verdict</th><th>evidence</th></tr>\n";
    std::string runs;
    for (const auto& v : part.at("verdicts")) {
      std::string evidence;
      if (v.contains("reason")) evidence = html_escape(str(v, "reason"));
      if (v.contains("trace")) {
        evidence += fmt::format("shortest distinguishing trace ({} can, the other cannot): <code>{}</code>",
                                html_escape(str(v, "trace_side")), html_escape(joined(v.at("trace"))));
        if (runs.empty()) {
          runs = fmt::format("<p>The trace of the {} comparison, tick by tick:</p>\n", html_escape(str(v, "equivalence"))) + run_table(v.at("run_a"), "A") +
                 run_table(v.at("run_b"), "B");
        }
      } else if (str(v, "verdict") == "not equivalent") {
        evidence += "the same traces: only the branching structure differs";
      }
      if (v.contains("formula")) {
        evidence += fmt::format("<br>distinguishing formula (true for A, false for B): <code>{}</code>",
                                html_escape(str(v, "formula")));
      }
      page.html += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", html_escape(str(v, "equivalence")),
                               verdict_span(str(v, "verdict")), evidence);
    }
    page.html += "</table>\n" + runs;
    if (!part.at("latency").empty()) {
      page.html += "<p>Settling times: ticks from the first tick of the stimulus until the observables can no longer "
                   "change.</p>\n<table class=\"diff-latency\"><tr><th>input class</th><th>stimulus</th><th>A</th>"
                   "<th>B</th><th>A settles in</th><th>B settles in</th></tr>\n";
      for (const auto& row : part.at("latency")) {
        page.html += fmt::format(
            "<tr><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td><code>{}</code></td>"
            "<td><code>{}</code></td></tr>\n",
            html_escape(str(row, "class")), html_escape(str(row, "stimulus")), settling(row.at("a")),
            settling(row.at("b")), html_escape(joined(row.at("a").at("settled_in"), " or ")),
            html_escape(joined(row.at("b").at("settled_in"), " or ")));
      }
      page.html += "</table>\n";
    }
  }
  for (const auto& f : in.figures) {
    if (f.section == Figure::Section::diff) page.figure(f.svg, f.caption);
  }
  page.html += "</section>\n";
}

}  // namespace

std::string html_report(const ReportInput& in) {
  const json& v = in.verify;
  if (!v.is_object() || str(v, "format") != "xpmc-verify" || !v.contains("runs")) {
    throw std::invalid_argument("the report needs an xpmc-verify document");
  }
  std::size_t holds = 0, violated = 0, open = 0, runs = 0, states = 0;
  for (const auto& run : v.at("runs")) {
    ++runs;
    if (const json* e = exploration_of(run)) states += e->at("states").get<std::size_t>();
    for (const auto& p : run.at("properties")) {
      const std::string verdict = str(p, "verdict");
      holds += verdict == "holds";
      violated += verdict == "violated";
      open += verdict != "holds" && verdict != "violated";
    }
  }
  Page page;
  page.html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      // nothing to load from anywhere: a self-contained page says so
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; "
      "img-src data:\">\n<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<header>\n<h1>{}</h1>\n",
      html_escape(in.title), kStyle, html_escape(in.title));
  page.html += "<dl class=\"inputs\">\n";
  for (const auto& [what, value] : in.inputs) {
    page.html += fmt::format("<dt>{}</dt><dd>{}</dd>\n", html_escape(what), html_escape(value));
  }
  page.html += fmt::format("<dt>semantics</dt><dd>{}</dd>\n<dt>engine</dt><dd>{}</dd>\n", html_escape(str(v, "mode")),
                           html_escape(str(v, "engine")));
  page.html += "</dl>\n<nav><a href=\"#summary\">summary</a><a href=\"#model\">model</a><a "
               "href=\"#properties-section\">properties</a><a href=\"#explorations-section\">explorations</a>";
  if (violated) page.html += "<a href=\"#counterexamples\">counterexamples</a>";
  if (in.diff) page.html += "<a href=\"#diff\">diff</a>";
  page.html += "</nav>\n</header>\n<main>\n";
  page.html += fmt::format(
      "<section id=\"summary\"><h2>Summary</h2>\n<div class=\"tiles\">"
      "<div class=\"tile\"><b class=\"{}\">{}</b>result</div>"
      "<div class=\"tile\"><b class=\"holds\">{}</b>hold</div>"
      "<div class=\"tile\"><b class=\"violated\">{}</b>violated</div>"
      "<div class=\"tile\"><b class=\"inconclusive\">{}</b>inconclusive</div>"
      "<div class=\"tile\"><b>{}</b>explorations, {} states in all</div></div>\n</section>\n",
      verdict_class(str(v, "result")), html_escape(str(v, "result")), holds, violated, open, runs, states);
  model_section(page, in);
  properties_section(page, v);
  explorations_section(page, v);
  latency_section(page, v);
  counterexamples_section(page, in);
  diff_section(page, in);
  page.html += "</main>\n<footer>";
  page.html += html_escape(in.version);
  if (!in.generated.empty()) page.html += ", " + html_escape(in.generated);
  page.html += ". Every verdict above is in the <code>xpmc-verify</code> document of the same run (docs/json.md).</footer>\n"
               "</body>\n</html>\n";
  return page.html;
}

}  // namespace xpmc::reports
