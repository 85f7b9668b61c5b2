// The views of `xpmc render` (views.hpp).
#include "xpmc/reports/views.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <fmt/format.h>

namespace xpmc::reports {

namespace {

std::string join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? std::string(sep) : std::string()) + parts[i];
  return out;
}

// A multiset as `a b*2 c` (names sorted, `e` left out where it is never counted).
std::string multiset(const std::map<std::string, std::uint32_t>& counts) {
  std::vector<std::string> parts;
  for (const auto& [name, n] : counts) parts.push_back(n == 1 ? name : fmt::format("{}*{}", name, n));
  return parts.empty() ? "(empty)" : join(parts, " ");
}

}  // namespace

const char* led_fill(kilobot::Colour c) noexcept {
  switch (c) {
    case kilobot::Colour::off: return "white";
    case kilobot::Colour::red: return "#f4a6a6";
    case kilobot::Colour::green: return "#a6e3a6";
    case kilobot::Colour::blue: return "#a6c8f4";
    case kilobot::Colour::white: return "#eeeeee";
  }
  return "white";
}

// ---------------------------------------------------------------------------

Drawing structure_view(const model::CompiledModel& m, const std::string& title) {
  Drawing d;
  d.title = title;
  d.graph = {{"rankdir", "LR"}, {"fontname", "Helvetica"}};
  d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "11"}};
  d.edge_defaults = {{"fontname", "Helvetica"}, {"fontsize", "10"}};
  const auto& words = m.initial().words;
  const auto& objects = m.objects();
  // the environments: each colony's, and a swarm's global, IN and OUT
  std::vector<std::size_t> env_node(m.environment_count(), SIZE_MAX);
  const auto env_label = [&](model::EnvId env, std::string_view name) {
    std::map<std::string, std::uint32_t> counts;
    for (model::ObjectId o = 0; o < objects.size(); ++o) {
      if (const auto n = words[m.env_word(env, o)]) counts[objects[o]] = n;
    }
    return fmt::format("{}\n{}", name, multiset(counts));
  };
  for (std::size_t c = 0; c < m.colonies().size(); ++c) {
    const auto& colony = m.colonies()[c];
    d.clusters.push_back({fmt::format("colony {}", colony.name), {{"style", "rounded"}, {"color", "#777777"}}});
    const std::size_t n = d.add_node(fmt::format("env_{}", c), env_label(colony.env, "env"),
                                     {{"shape", "cylinder"}, {"style", "filled"}, {"fillcolor", "#fff5d6"}});
    d.nodes[n].cluster = c;
    env_node[colony.env] = n;
  }
  if (m.kind() == model::ModelKind::swarm) {
    for (model::EnvId env : {m.global_env(), m.in_global_env(), m.out_global_env()}) {
      env_node[env] = d.add_node(fmt::format("genv_{}", env), env_label(env, m.environment_name(env)),
                                 {{"shape", "cylinder"}, {"style", "filled"}, {"fillcolor", "#e8f0ff"}});
    }
  }
  // the agents with their initial objects, and per (agent, environment) what it puts and takes
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    std::map<std::string, std::uint32_t> held;
    for (std::uint32_t k = 0; k < agent.capacity; ++k) ++held[objects[words[agent.first_slot + k]]];
    const std::size_t n =
        d.add_node(fmt::format("agent_{}", a), fmt::format("{}\n{}", agent.name, multiset(held)),
                   {{"shape", "box"}, {"style", "rounded,filled"}, {"fillcolor", "#ffffff"}});
    d.nodes[n].cluster = agent.colony;
    std::map<model::EnvId, std::pair<std::set<std::string>, std::set<std::string>>> exchanges;  // puts, takes
    for (std::uint32_t p = agent.first_program; p < agent.first_program + agent.program_count; ++p) {
      const auto& program = m.programs()[p];
      for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
        const auto& rule = m.rules()[r];
        for (const auto* s : {&rule.first, &rule.alternative}) {
          if (!s->is_swap() || (s == &rule.alternative && !rule.checking)) continue;
          const model::ObjectId e = m.elementary_of(s->env);
          auto& [puts, takes] = exchanges[s->env];
          if (s->lhs != e) puts.insert(objects[s->lhs]);
          if (s->rhs != e) takes.insert(objects[s->rhs]);
        }
      }
    }
    for (const auto& [env, io] : exchanges) {
      if (env >= env_node.size() || env_node[env] == SIZE_MAX) continue;
      // one edge per (agent, environment): what the agent puts there, and
      // what it takes (a pair of opposite edges trips Graphviz 2.42's dot
      // layout inside a cluster)
      const auto& [puts, takes] = io;
      if (puts.empty() && takes.empty()) continue;
      std::vector<std::string> lines;
      if (!puts.empty()) lines.push_back("puts " + join({puts.begin(), puts.end()}, " "));
      if (!takes.empty()) lines.push_back("takes " + join({takes.begin(), takes.end()}, " "));
      d.add_edge(n, env_node[env], join(lines, "\n"),
                 {{"dir", puts.empty() ? "back" : takes.empty() ? "forward" : "both"}});
    }
  }
  return d;
}

// ---------------------------------------------------------------------------

Drawing fsm_view(const kilobot::Fsm& f, const std::string& title) {
  Drawing d;
  d.title = title;
  d.graph = {{"rankdir", "LR"}, {"fontname", "Helvetica"}};
  d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "11"}, {"shape", "box"}, {"style", "rounded,filled"}};
  d.edge_defaults = {{"fontname", "Helvetica"}, {"fontsize", "10"}};
  const auto motion_text = [](const std::vector<kilobot::FsmWeighted>& motion) {
    std::vector<std::string> parts;
    for (const auto& w : motion) {
      const auto name = std::string(kilobot::to_string(static_cast<kilobot::Motion>(w.value)));
      parts.push_back(motion.size() == 1 ? name : fmt::format("{} {}", name, w.weight));
    }
    return join(parts, ", ");
  };
  const auto broadcast_text = [&](const std::vector<kilobot::FsmObject>& objects) {
    std::vector<std::string> names;
    for (auto o : objects) names.push_back(f.objects[o]);
    return fmt::format("sends {{{}}}", join(names, ", "));
  };
  for (std::size_t s = 0; s < f.states.size(); ++s) {
    const auto& st = f.states[s];
    std::vector<std::string> lines{st.name};
    if (!st.action.motion.empty()) lines.push_back(motion_text(st.action.motion));
    if (st.action.broadcast) lines.push_back(broadcast_text(*st.action.broadcast));
    Attributes a{{"fillcolor", st.action.led ? led_fill(*st.action.led) : "white"}};
    if (s == f.initial) a["penwidth"] = "2";
    d.add_node(fmt::format("s{}", s), join(lines, "\n"), std::move(a));
  }
  // the initial state: an arrow from nowhere, labelled with the initial event
  const std::size_t start = d.add_node("start", "", {{"shape", "point"}, {"style", "filled"}, {"width", "0.1"}});
  d.add_edge(start, f.initial, f.initial_event ? f.events[*f.initial_event].name : std::string());
  for (const auto& t : f.transitions) {
    std::uint64_t total = 0;
    for (const auto& w : t.to) total += w.weight;
    std::vector<std::string> guards;
    for (const auto& g : t.guards) {
      guards.push_back(fmt::format("{} = {}", f.objects[f.sensors[g.sensor].request], f.objects[g.response]));
    }
    std::string label = f.events[t.event].name;
    if (!guards.empty()) label += fmt::format(" [{}]", join(guards, ", "));
    std::vector<std::string> sets;
    if (t.action.led) sets.push_back(fmt::format("led {}", kilobot::to_string(*t.action.led)));
    if (!t.action.motion.empty()) sets.push_back(motion_text(t.action.motion));
    if (t.action.broadcast) sets.push_back(broadcast_text(*t.action.broadcast));
    for (std::uint32_t from : t.from) {
      for (const auto& target : t.to) {
        std::string l = label;
        if (t.to.size() > 1) l += fmt::format(" ({}/{})", target.weight, total);
        if (!sets.empty()) l += "\n/ " + join(sets, ", ");
        d.add_edge(from, target.value, l);
      }
    }
  }
  return d;
}

// ---------------------------------------------------------------------------

namespace {

Attributes state_attributes(const explorer::ExploredGraph& g, std::uint32_t s) {
  Attributes a{{"shape", "box"}, {"style", "rounded,filled"}, {"fillcolor", "white"}};
  switch (g.kind(s)) {
    case explorer::StateKind::error: a["fillcolor"] = "#f4a6a6"; break;
    case explorer::StateKind::halted: a["fillcolor"] = "#dddddd"; break;
    case explorer::StateKind::frontier:
    case explorer::StateKind::partial: a["style"] = "rounded,dashed"; break;
    case explorer::StateKind::running: break;
  }
  if (std::find(g.initial().begin(), g.initial().end(), s) != g.initial().end()) a["penwidth"] = "2.5";
  return a;
}

const char* kind_text(explorer::StateKind k) {
  switch (k) {
    case explorer::StateKind::error: return "error";
    case explorer::StateKind::halted: return "halted";
    case explorer::StateKind::frontier: return "not expanded";
    case explorer::StateKind::partial: return "partly expanded";
    case explorer::StateKind::running: return "";
  }
  return "";
}

const Attributes kHighlightNode{{"color", "#d62728"}, {"penwidth", "3"}};
const Attributes kHighlightEdge{{"color", "#d62728"}, {"penwidth", "2.5"}};

void highlight(Attributes& a, const Attributes& h) {
  for (const auto& [k, v] : h) a[k] = v;
}

// Groups of states (components or levels) drawn as one node each, with an
// edge between two groups when some state of one has a successor in the other.
StatesDrawing grouped(const explorer::ExploredGraph& g, const std::vector<std::uint32_t>& group_of,
                      std::uint32_t groups, const std::vector<std::string>& labels, const StatesOptions& options,
                      StatesShown shown, std::string title) {
  StatesDrawing out;
  out.shown = shown;
  out.states = g.size();
  Drawing& d = out.drawing;
  d.title = std::move(title);
  d.graph = {{"fontname", "Helvetica"}};
  d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "11"}, {"shape", "box"}, {"style", "rounded,filled"},
                     {"fillcolor", "white"}};
  std::set<std::uint32_t> marked;
  for (auto s : options.highlight) {
    if (s < group_of.size()) marked.insert(group_of[s]);
  }
  std::vector<bool> initial(groups, false), error(groups, false);
  for (auto s : g.initial()) initial[group_of[s]] = true;
  for (std::uint32_t s = 0; s < g.size(); ++s) error[group_of[s]] = error[group_of[s]] || g.kind(s) == explorer::StateKind::error;
  for (std::uint32_t k = 0; k < groups; ++k) {
    Attributes a;
    if (initial[k]) a["penwidth"] = "2.5";
    if (error[k]) a["fillcolor"] = "#f4a6a6";
    if (marked.count(k)) highlight(a, kHighlightNode);
    d.add_node(fmt::format("g{}", k), labels[k], std::move(a));
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (std::uint32_t s = 0; s < g.size(); ++s) {
    for (auto t : g.successors(s)) {
      const auto a = group_of[s], b = group_of[t];
      if (a == b || !seen.insert({a, b}).second) continue;
      d.add_edge(a, b);
    }
  }
  return out;
}

}  // namespace

StatesDrawing states_view(const explorer::ExploredGraph& g, const StateLabels& labels, const StatesOptions& options,
                          const std::string& title) {
  if (!g.has_edges()) throw std::invalid_argument("states_view: the graph was explored without its edges");
  const std::uint32_t n = g.size();
  std::size_t edge_count = 0;
  for (std::uint32_t s = 0; s < n; ++s) edge_count += g.successors(s).size();
  const auto too_many = [&](std::size_t nodes, std::size_t edges) {
    return nodes > options.max_nodes || edges > options.max_edges;
  };
  const std::string size_text = fmt::format("{} states and {} transitions", n, edge_count);
  const std::string limit_text = fmt::format("more than {} nodes or {} edges", options.max_nodes, options.max_edges);
  if (!too_many(n, edge_count)) {
    StatesDrawing out;
    out.states = n;
    Drawing& d = out.drawing;
    d.title = title;
    d.graph = {{"fontname", "Helvetica"}};
    d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "10"}};
    d.edge_defaults = {{"fontname", "Helvetica"}, {"fontsize", "9"}};
    std::set<std::pair<std::uint32_t, std::uint32_t>> path_edges;
    std::set<std::uint32_t> path_states(options.highlight.begin(), options.highlight.end());
    for (std::size_t i = 0; i + 1 < options.highlight.size(); ++i) {
      path_edges.insert({options.highlight[i], options.highlight[i + 1]});
    }
    for (std::uint32_t s = 0; s < n; ++s) {
      const auto w = g.words(s);
      std::string label = labels.state ? labels.state(w) : fmt::format("{}", s);
      if (const char* k = kind_text(g.kind(s)); *k) label += fmt::format("\n({})", k);
      Attributes a = state_attributes(g, s);
      if (path_states.count(s)) highlight(a, kHighlightNode);
      d.add_node(fmt::format("s{}", s), label, std::move(a));
    }
    for (std::uint32_t s = 0; s < n; ++s) {
      const auto targets = g.successors(s);
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const auto t = targets[i];
        Attributes a;
        if (path_edges.count({s, t})) highlight(a, kHighlightEdge);
        std::string text;
        if (labels.edge && g.has_labels()) {
          const auto label = g.edge_labels(s)[i];
          text = labels.edge(g.labels().words(label), g.labels().probability(label));
        }
        d.add_edge(s, t, text, std::move(a));
      }
    }
    return out;
  }
  // Too many states: the strongly connected components, each one node.
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
  Graph bg(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    for (auto t : g.successors(s)) boost::add_edge(s, t, bg);
  }
  std::vector<std::uint32_t> component(n);
  const auto count = static_cast<std::uint32_t>(boost::strong_components(bg, component.data()));
  std::set<std::pair<std::uint32_t, std::uint32_t>> condensed;
  for (std::uint32_t s = 0; s < n; ++s) {
    for (auto t : g.successors(s)) {
      if (component[s] != component[t]) condensed.insert({component[s], component[t]});
    }
  }
  if (!too_many(count, condensed.size())) {
    std::vector<std::uint32_t> size(count, 0), first(count, n);
    for (std::uint32_t s = 0; s < n; ++s) {
      ++size[component[s]];
      first[component[s]] = std::min(first[component[s]], s);
    }
    std::vector<std::string> texts(count);
    for (std::uint32_t k = 0; k < count; ++k) {
      texts[k] = size[k] == 1 && labels.state ? labels.state(g.words(first[k]))
                                             : fmt::format("{} states\n(a strongly connected component)", size[k]);
    }
    return grouped(g, component, count, texts, options, StatesShown::components,
                   fmt::format("{}\n{}: {}, so each strongly connected component is one node ({})", title,
                               size_text, limit_text, count));
  }
  // Still too many: the BFS levels (depths), in at most max_nodes bands.
  std::uint32_t max_depth = 0;
  for (std::uint32_t s = 0; s < n; ++s) max_depth = std::max(max_depth, g.depth(s));
  const std::uint32_t levels = max_depth + 1;
  const std::uint32_t per = (levels + static_cast<std::uint32_t>(std::max<std::size_t>(options.max_nodes, 1)) - 1) /
                            static_cast<std::uint32_t>(std::max<std::size_t>(options.max_nodes, 1));
  const std::uint32_t bands = (levels + per - 1) / per;
  std::vector<std::uint32_t> band(n), size(bands, 0);
  for (std::uint32_t s = 0; s < n; ++s) {
    band[s] = g.depth(s) / per;
    ++size[band[s]];
  }
  std::vector<std::string> texts(bands);
  for (std::uint32_t b = 0; b < bands; ++b) {
    const std::uint32_t lo = b * per, hi = std::min(levels, lo + per) - 1;
    texts[b] = lo == hi ? fmt::format("depth {}\n{} states", lo, size[b])
                        : fmt::format("depths {} to {}\n{} states", lo, hi, size[b]);
  }
  return grouped(g, band, bands, texts, options, StatesShown::levels,
                 fmt::format("{}\n{} in {} strongly connected components: {}, so each node is a band of search "
                             "depths",
                             title, size_text, count, limit_text));
}

}  // namespace xpmc::reports
