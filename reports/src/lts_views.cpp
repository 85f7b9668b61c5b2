// The quotient and diff views of controller LTSs (lts_views.hpp).
#include "xpmc/reports/lts_views.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "xpmc/reports/views.hpp"

namespace xpmc::reports {

namespace fe = xpmc::fsm_export;

namespace {

const char* const kRed = "#d62728";
const char* const kLightRed = "#ff9896";  // an edge to a mismatch off the path
const char* const kGrey = "#888888";

std::string plural(std::size_t n, std::string_view one, std::string_view many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

// `out(led=red, motion=stop)` -> `led=red, motion=stop`; nothing for any
// other action (an input, halted, error).
std::optional<std::string> observation_of_action(const std::string& action) {
  if (!action.starts_with("out(") || !action.ends_with(")")) return std::nullopt;
  return action.substr(4, action.size() - 5);
}

// The LED of an observation text (`led=red, ...`), when it shows one.
std::optional<kilobot::Colour> led_of_text(std::string_view text) {
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find(", ", at), text.size());
    const std::string_view part = text.substr(at, end - at);
    if (part.starts_with("led=")) return kilobot::parse_colour(part.substr(4));
    at = end + 2;
  }
  return std::nullopt;
}

// The observation of every LTS state (an intermediate one shows what the
// robot state its tick left shows), from the side's robot observations or,
// without them, from the LTS's output actions: robot states joined by a
// silent tick show the same, and the target of `out(X)` shows X.
std::vector<std::optional<Observation>> state_observations(const fe::ControllerLts& c, const ControllerSide& side) {
  const std::size_t robots = c.robot_states.size();
  std::vector<std::optional<Observation>> robot(robots);
  if (side.observations.size() == robots) {
    for (std::size_t r = 0; r < robots; ++r) robot[r] = side.observations[r];
  } else {
    std::vector<std::uint32_t> parent(robots);
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::vector<std::pair<std::uint32_t, std::string>> entered;  // (robot state, what it shows)
    for (fe::StateId u = 0; u < c.lts.state_count(); ++u) {
      c.lts.for_each_out(u, [&](fe::ActionId a, fe::StateId t) {
        if (t >= robots) return;  // an input's intermediate state
        if (a == fe::kTau) {
          parent[find(c.robot_of[u])] = find(t);
        } else if (auto text = observation_of_action(c.lts.actions().name(a))) {
          entered.emplace_back(t, std::move(*text));
        }
      });
    }
    std::unordered_map<std::uint32_t, std::string> shown;  // component -> observation
    for (auto& [t, text] : entered) shown.emplace(find(t), std::move(text));
    for (std::uint32_t r = 0; r < robots; ++r) {
      if (auto it = shown.find(find(r)); it != shown.end()) robot[r] = Observation{it->second, led_of_text(it->second)};
    }
  }
  std::vector<std::optional<Observation>> out(c.lts.state_count());
  for (std::size_t s = 0; s < out.size(); ++s) {
    if (s < c.robot_of.size() && c.robot_of[s] < robots) out[s] = robot[c.robot_of[s]];
  }
  return out;
}

// What a node says of the LTS states it stands for.
struct BlockInfo {
  std::size_t robots = 0, mids = 0;
  std::optional<Observation> shown;  // when every state shows the same
};

std::vector<BlockInfo> block_infos(const fe::ControllerLts& c, const std::vector<std::vector<fe::StateId>>& members,
                                   const std::vector<std::optional<Observation>>& observed) {
  std::vector<BlockInfo> out(members.size());
  for (std::size_t b = 0; b < members.size(); ++b) {
    bool same = !members[b].empty();
    for (const fe::StateId s : members[b]) {
      const bool mid = s < c.intermediate.size() && c.intermediate[s];
      ++(mid ? out[b].mids : out[b].robots);
      if (!observed[s] || (out[b].shown && !(*out[b].shown == *observed[s]))) same = false;
      if (same && !out[b].shown) out[b].shown = observed[s];
    }
    if (!same) out[b].shown.reset();
  }
  return out;
}

// "3 robot states", "2 robot states, 1 mid-tick", "4 mid-tick states".
std::string count_text(const BlockInfo& b) {
  if (b.robots == 0) return plural(b.mids, "mid-tick state", "mid-tick states");
  std::string text = plural(b.robots, "robot state", "robot states");
  if (b.mids) text += fmt::format(", {} mid-tick", b.mids);
  return text;
}

// The members of each state of `dfa`, a deterministic tau-free LTS with the
// weak traces of `lts`: the states of `lts` some weak trace leads to both
// there and to that state. A non-deterministic LTS has states in several.
std::vector<std::vector<fe::StateId>> trace_members(const fe::Lts& lts, const fe::Lts& dfa) {
  std::vector<std::vector<fe::StateId>> members(dfa.state_count());
  if (lts.state_count() == 0 || dfa.state_count() == 0) return members;
  std::vector<fe::ActionId> to_dfa(lts.actions().size());
  for (fe::ActionId a = 0; a < to_dfa.size(); ++a) to_dfa[a] = dfa.actions().find(lts.actions().name(a));
  const auto step = [&](fe::StateId d, fe::ActionId a) {
    fe::StateId found = fe::ActionTable::kNone;
    dfa.for_each_out(d, [&](fe::ActionId x, fe::StateId t) {
      if (x == a) found = t;
    });
    return found;
  };
  const std::uint64_t width = dfa.state_count();
  std::unordered_set<std::uint64_t> seen;
  std::deque<std::pair<fe::StateId, fe::StateId>> queue;
  const auto visit = [&](fe::StateId s, fe::StateId d) {
    if (seen.insert(std::uint64_t{s} * width + d).second) {
      members[d].push_back(s);
      queue.emplace_back(s, d);
    }
  };
  visit(lts.initial(), dfa.initial());
  while (!queue.empty()) {
    // (not a structured binding: clang 14 cannot capture one in a lambda)
    const fe::StateId s = queue.front().first, d = queue.front().second;
    queue.pop_front();
    lts.for_each_out(s, [&](fe::ActionId a, fe::StateId t) {
      if (a == fe::kTau) {
        visit(t, d);
      } else if (to_dfa[a] != fe::ActionTable::kNone) {
        if (const fe::StateId e = step(d, to_dfa[a]); e != fe::ActionTable::kNone) visit(t, e);
      }
    });
  }
  for (auto& m : members) std::sort(m.begin(), m.end());
  return members;
}

std::string equivalence_text(fe::Equivalence e) {
  switch (e) {
    case fe::Equivalence::strong: return "strong bisimulation";
    case fe::Equivalence::branching: return "branching bisimulation";
    case fe::Equivalence::trace: return "trace equivalence";
  }
  return "?";
}

// The label of an edge standing for several actions: visible ones by name,
// tau last (the first one kept first when asked), at most `max` lines.
std::string stacked(std::vector<std::string> actions, std::size_t max, bool keep_first = false) {
  std::sort(actions.begin() + (keep_first && !actions.empty() ? 1 : 0), actions.end(),
            [](const std::string& x, const std::string& y) {
              return std::pair(x == "tau", x) < std::pair(y == "tau", y);
            });
  std::string out;
  const std::size_t shown = actions.size() > max ? std::max<std::size_t>(max, 1) - 1 : actions.size();
  for (std::size_t i = 0; i < shown; ++i) out += (i ? "\n" : "") + actions[i];
  if (shown < actions.size()) out += fmt::format("{}+ {} more", shown ? "\n" : "", actions.size() - shown);
  return out;
}

void base_style(Drawing& d) {
  d.graph = {{"fontname", "Helvetica"}};
  d.node_defaults = {{"fontname", "Helvetica"}, {"fontsize", "10"}, {"shape", "box"}, {"style", "rounded,filled"},
                     {"fillcolor", "white"}};
  d.edge_defaults = {{"fontname", "Helvetica"}, {"fontsize", "9"}};
}

std::size_t add_start(Drawing& d, std::size_t initial) {
  const std::size_t start = d.add_node("start", "", {{"shape", "point"}, {"style", "filled"}, {"width", "0.1"}});
  d.add_edge(start, initial);
  return start;
}

}  // namespace

std::vector<Observation> robot_observations(const fe::ControllerLts& c, const kilobot::RobotLoop& loop,
                                            const fe::Observe& observe) {
  std::vector<Observation> out;
  out.reserve(c.robot_states.size());
  for (const auto& words : c.robot_states) {
    Observation o;
    o.text = *observation_of_action(fe::observation_label(loop, words, observe));
    if (observe.led) o.led = static_cast<kilobot::Colour>(words[loop.led_word()]);
    out.push_back(std::move(o));
  }
  return out;
}

// ---------------------------------------------------------------------------

LtsDrawing quotient_view(const fe::ControllerLts& c, const ControllerSide& side, fe::Equivalence e,
                         const LtsViewOptions& options) {
  LtsDrawing out;
  out.lts_states = c.lts.state_count();
  out.lts_transitions = c.lts.transition_count();
  Drawing& d = out.drawing;
  base_style(d);
  // The blocks and their members. A bisimulation's blocks of reachable
  // states are those of the reachable part, so the partition of the whole
  // LTS keeps the states' numbers.
  fe::Lts q;
  std::vector<std::vector<fe::StateId>> members;
  if (c.lts.state_count() != 0) {
    if (e == fe::Equivalence::trace) {
      q = fe::minimise(c.lts, e, options.limits);
      members = trace_members(c.lts, q);
    } else {
      const fe::Partition p =
          e == fe::Equivalence::strong ? fe::strong_bisimulation(c.lts) : fe::branching_bisimulation(c.lts);
      q = fe::quotient(c.lts, p, e);
      members.resize(p.count);
      for (fe::StateId s = 0; s < p.block.size(); ++s) members[p.block[s]].push_back(s);
    }
  }
  // the blocks reachable from the initial one, breadth first
  std::vector<std::uint32_t> order;
  std::vector<std::uint32_t> rank(q.state_count(), fe::ActionTable::kNone);
  if (q.state_count() != 0) {
    rank[q.initial()] = 0;
    order.push_back(q.initial());
    for (std::size_t i = 0; i < order.size(); ++i) {
      q.for_each_out(order[i], [&](fe::ActionId, fe::StateId t) {
        if (rank[t] == fe::ActionTable::kNone) {
          rank[t] = static_cast<std::uint32_t>(order.size());
          order.push_back(t);
        }
      });
    }
  }
  // the edges between blocks, parallel ones merged
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::string>> merged;  // by rank
  for (const std::uint32_t b : order) {
    q.for_each_out(b, [&](fe::ActionId a, fe::StateId t) {
      ++out.quotient_transitions;
      merged[{rank[b], rank[t]}].push_back(q.actions().name(a));
    });
  }
  out.quotient_states = order.size();
  // Too many: the blocks nearest the initial one, as many as fit.
  std::size_t drawn = order.size();
  if (order.size() > options.max_nodes || merged.size() > options.max_edges) {
    out.reduced = true;
    std::vector<std::vector<std::uint32_t>> touching(order.size());  // ranks joined by an edge
    for (const auto& [key, actions] : merged) {
      touching[key.first].push_back(key.second);
      if (key.first != key.second) touching[key.second].push_back(key.first);
    }
    std::size_t edges = 0;
    drawn = 0;
    while (drawn < order.size() && drawn < options.max_nodes) {
      std::size_t more = 0;  // edges between the next block and those drawn (itself included)
      for (auto r : touching[drawn]) more += r <= drawn ? 1 : 0;
      if (drawn > 0 && edges + more > options.max_edges) break;
      edges += more;
      ++drawn;
    }
  }
  const auto info = block_infos(c, members, state_observations(c, side));
  for (std::size_t r = 0; r < drawn; ++r) {
    const BlockInfo& b = info[order[r]];
    std::string label = count_text(b);
    Attributes a;
    if (b.shown) {
      label += "\n" + b.shown->text;
      if (b.shown->led) a["fillcolor"] = led_fill(*b.shown->led);
    }
    if (r == 0) a["penwidth"] = "2.5";
    d.add_node(fmt::format("b{}", order[r]), std::move(label), std::move(a));
  }
  if (out.reduced) {
    // a block with a successor not drawn: dashed
    for (const auto& [key, actions] : merged) {
      if (key.first < drawn && key.second >= drawn) d.nodes[key.first].attributes["style"] = "rounded,filled,dashed";
    }
  }
  for (const auto& [key, actions] : merged) {
    if (key.first >= drawn || key.second >= drawn) continue;
    Attributes a;
    if (std::all_of(actions.begin(), actions.end(), [](const std::string& x) { return x == "tau"; })) {
      a = {{"style", "dashed"}, {"color", kGrey}, {"fontcolor", kGrey}};
    }
    d.add_edge(key.first, key.second, stacked(actions, options.max_label_actions), std::move(a));
  }
  if (drawn > 0) add_start(d, 0);
  d.title = fmt::format("{}: the LTS of {} states / {} transitions minimised by {}: {} states, {} transitions",
                        side.name, out.lts_states, out.lts_transitions, equivalence_text(e), out.quotient_states,
                        out.quotient_transitions);
  if (!c.complete) {
    d.title += fmt::format("\n(a prefix: the exploration stopped at {} robot states)", c.robot_states.size());
  }
  if (out.reduced) {
    d.title += fmt::format(
        "\nmore than {} nodes or {} edges: only the {} blocks nearest the initial one are drawn (dashed: a block "
        "with successors not drawn)",
        options.max_nodes, options.max_edges, drawn);
  }
  return out;
}

// ---------------------------------------------------------------------------

namespace {

// One side of the product: its trace-minimal LTS with its transitions by
// global action id, and what each of its states stands for.
struct DiffSide {
  fe::Lts dfa;
  std::vector<std::vector<std::pair<fe::ActionId, fe::StateId>>> out;  // by global action, sorted
  std::vector<BlockInfo> info;
};

DiffSide diff_side(const fe::ControllerLts& c, const fe::SideSize& size, const ControllerSide& side,
                   fe::ActionTable& global, const LtsViewOptions& options) {
  DiffSide s;
  const auto held = std::find_if(size.minimised.begin(), size.minimised.end(), [](const auto& m) {
    return m.equivalence == fe::Equivalence::trace && m.done && m.quotient;
  });
  s.dfa = held != size.minimised.end() ? *held->quotient : fe::minimise(c.lts, fe::Equivalence::trace, options.limits);
  std::vector<fe::ActionId> to_global(s.dfa.actions().size());
  for (fe::ActionId a = 0; a < to_global.size(); ++a) to_global[a] = global.intern(s.dfa.actions().name(a));
  s.out.resize(s.dfa.state_count());
  for (fe::StateId x = 0; x < s.dfa.state_count(); ++x) {
    s.dfa.for_each_out(x, [&](fe::ActionId a, fe::StateId t) { s.out[x].emplace_back(to_global[a], t); });
    std::sort(s.out[x].begin(), s.out[x].end());
  }
  s.info = block_infos(c, trace_members(c.lts, s.dfa), state_observations(c, side));
  return s;
}

// The product of the two sides over their visible actions.
struct Product {
  std::vector<std::pair<fe::StateId, fe::StateId>> pairs;  // in BFS order, [0] initial
  std::vector<std::uint32_t> parent;                      // BFS tree: the pair before (kNone for [0])
  std::vector<fe::ActionId> via;                          // and the action from it
  struct Edge {
    std::uint32_t from;
    int only;             // -1: both sides move (to pair `to`); 0: only A can; 1: only B can
    std::uint32_t to = 0;
    fe::ActionId action;
  };
  std::vector<Edge> edges;
  bool complete = true;
  std::optional<std::size_t> first_mismatch;  // the edge a BFS met first
};

constexpr std::uint32_t kNoPair = 0xffffffffu;

Product product_of(const DiffSide& a, const DiffSide& b, std::size_t max_pairs) {
  Product p;
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  const auto pair_id = [&](fe::StateId x, fe::StateId y) -> std::uint32_t {
    const std::uint64_t key = (std::uint64_t{x} << 32) | y;
    if (auto it = index.find(key); it != index.end()) return it->second;
    if (p.pairs.size() >= max_pairs) return kNoPair;
    const auto id = static_cast<std::uint32_t>(p.pairs.size());
    index.emplace(key, id);
    p.pairs.emplace_back(x, y);
    return id;
  };
  if (a.dfa.state_count() == 0 || b.dfa.state_count() == 0) return p;
  pair_id(a.dfa.initial(), b.dfa.initial());
  p.parent.push_back(kNoPair);
  p.via.push_back(fe::kTau);
  for (std::uint32_t i = 0; i < p.pairs.size(); ++i) {
    const auto [x, y] = p.pairs[i];
    const auto& ea = a.out[x];
    const auto& eb = b.out[y];
    std::size_t ia = 0, ib = 0;
    while (ia < ea.size() || ib < eb.size()) {
      const fe::ActionId aa = ia < ea.size() ? ea[ia].first : fe::ActionTable::kNone;
      const fe::ActionId ab = ib < eb.size() ? eb[ib].first : fe::ActionTable::kNone;
      if (aa == ab) {
        const std::uint32_t before = static_cast<std::uint32_t>(p.pairs.size());
        const std::uint32_t to = pair_id(ea[ia].second, eb[ib].second);
        if (to == kNoPair) {
          p.complete = false;
        } else {
          if (to == before) {
            p.parent.push_back(i);
            p.via.push_back(aa);
          }
          p.edges.push_back({i, -1, to, aa});
        }
        ++ia;
        ++ib;
      } else if (aa < ab) {
        if (!p.first_mismatch) p.first_mismatch = p.edges.size();
        p.edges.push_back({i, 0, 0, aa});
        ++ia;
      } else {
        if (!p.first_mismatch) p.first_mismatch = p.edges.size();
        p.edges.push_back({i, 1, 0, ab});
        ++ib;
      }
    }
  }
  return p;
}

// The pairs along `trace` from the initial one, when the product has it as
// a distinguishing trace of `side`: every action but the last taken by
// both, the last by `side` alone.
std::optional<std::vector<std::uint32_t>> walk(const Product& p, const fe::ActionTable& global,
                                               const std::vector<std::string>& trace, int side) {
  if (trace.empty() || p.pairs.empty()) return std::nullopt;
  std::vector<std::vector<std::size_t>> out_edges(p.pairs.size());
  for (std::size_t k = 0; k < p.edges.size(); ++k) out_edges[p.edges[k].from].push_back(k);
  std::vector<std::uint32_t> path{0};
  for (std::size_t i = 0; i < trace.size(); ++i) {
    const fe::ActionId a = global.find(trace[i]);
    if (a == fe::ActionTable::kNone) return std::nullopt;
    const bool last = i + 1 == trace.size();
    const Product::Edge* found = nullptr;
    for (auto k : out_edges[path.back()]) {
      const auto& e = p.edges[k];
      if (e.action == a && e.only == (last ? side : -1)) found = &e;
    }
    if (!found) return std::nullopt;
    if (!last) path.push_back(found->to);
  }
  return path;
}

std::string pair_label(const BlockInfo& a, const BlockInfo& b) {
  std::string label = "A: " + count_text(a);
  if (a.shown) label += "\n" + a.shown->text;
  label += "\nB: " + count_text(b);
  if (b.shown) label += "\n" + b.shown->text;
  return label;
}

Attributes pair_fill(const BlockInfo& a, const BlockInfo& b) {
  const auto led = [](const BlockInfo& x) { return x.shown ? x.shown->led : std::nullopt; };
  const auto la = led(a), lb = led(b);
  if (la && lb && *la != *lb) {
    // both colours, A's above B's
    return {{"style", "striped"}, {"fillcolor", fmt::format("{};0.5:{}", led_fill(*la), led_fill(*lb))}};
  }
  if (la && lb) return {{"fillcolor", led_fill(*la)}};
  return {};
}

}  // namespace

LtsDrawing diff_view(const fe::DiffPart& part, const ControllerSide& a, const ControllerSide& b,
                     const LtsViewOptions& options, const std::string& title) {
  LtsDrawing out;
  fe::ActionTable global;
  const DiffSide sa = diff_side(part.lts_a, part.a, a, global, options);
  const DiffSide sb = diff_side(part.lts_b, part.b, b, global, options);
  out.states_a = sa.dfa.state_count();
  out.states_b = sb.dfa.state_count();
  const Product p = product_of(sa, sb, std::max<std::size_t>(options.max_product_states, 1));
  out.product_states = p.pairs.size();
  out.product_transitions = p.edges.size();
  out.product_complete = p.complete;

  // The drawing's nodes of the product: each pair, and each (pair, side)
  // where only that side can go on; merged edges between them.
  const std::size_t n_pairs = p.pairs.size();
  std::map<std::pair<std::uint32_t, int>, std::size_t> mismatch_of;  // (pair, side) -> node n_pairs + k
  std::vector<std::pair<std::uint32_t, int>> mismatch_key;
  std::vector<std::vector<std::string>> mismatch_actions;
  std::map<std::pair<std::size_t, std::size_t>, std::vector<fe::ActionId>> merged;
  for (const auto& e : p.edges) {
    std::size_t to = e.to;
    if (e.only >= 0) {
      auto [it, fresh] = mismatch_of.emplace(std::pair{e.from, e.only}, n_pairs + mismatch_key.size());
      if (fresh) {
        mismatch_key.emplace_back(e.from, e.only);
        mismatch_actions.emplace_back();
      }
      to = it->second;
      mismatch_actions[to - n_pairs].push_back(global.name(e.action));
    }
    merged[{e.from, to}].push_back(e.action);
  }
  out.mismatches = mismatch_key.size();

  // The distinguishing path: the part's trace verdict's, another verdict's,
  // or the product's first mismatch (a BFS: a shortest one).
  std::vector<std::uint32_t> path;  // pairs; the path ends at a mismatch of its last pair
  const fe::Verdict* with_trace = nullptr;
  for (const auto& v : part.verdicts) {
    if (v.trace && (!with_trace || v.equivalence == fe::Equivalence::trace)) with_trace = &v;
  }
  if (with_trace) {
    if (auto w = walk(p, global, *with_trace->trace, with_trace->trace_side)) {
      path = std::move(*w);
      out.trace = *with_trace->trace;
      out.trace_side = with_trace->trace_side;
    }
  }
  if (out.trace.empty() && p.first_mismatch) {
    const auto& e = p.edges[*p.first_mismatch];
    for (std::uint32_t x = e.from; x != kNoPair; x = p.parent[x]) path.push_back(x);
    std::reverse(path.begin(), path.end());
    for (std::size_t i = 1; i < path.size(); ++i) out.trace.push_back(global.name(p.via[path[i]]));
    out.trace.push_back(global.name(e.action));
    out.trace_side = e.only;
  }
  constexpr std::size_t kNoNode = SIZE_MAX;
  const std::size_t path_end = out.trace.empty() ? kNoNode : mismatch_of.at({path.back(), out.trace_side});
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> path_step;  // merged edge -> step on the path (0-based)
  for (std::size_t i = 0; i + 1 < path.size(); ++i) path_step[{path[i], path[i + 1]}] = i;
  if (path_end != kNoNode) path_step[{path.back(), path_end}] = path.size() - 1;

  // What is drawn: everything, or the core (the path, or the initial pair
  // when there is none) and its pairs' one-step neighbours, with the edges
  // that have an end in the core.
  const std::size_t n_nodes = n_pairs + mismatch_key.size();
  std::vector<bool> drawn(n_nodes, true);
  std::vector<bool> on_path(n_nodes, false);
  for (auto x : path) on_path[x] = true;
  if (path_end != kNoNode) on_path[path_end] = true;
  std::vector<bool> core_node(n_nodes, true);
  if (n_nodes > options.max_nodes || merged.size() > options.max_edges || !p.complete) {
    out.reduced = true;
    core_node = on_path;
    if (path.empty() && n_pairs) core_node[0] = true;
    drawn = core_node;
    std::vector<std::vector<std::size_t>> out_of(n_nodes), into(n_nodes);
    std::size_t nodes = 0, edges = 0;
    for (const auto& [key, actions] : merged) {
      out_of[key.first].push_back(key.second);
      into[key.second].push_back(key.first);
      edges += core_node[key.first] && core_node[key.second] ? 1 : 0;
    }
    for (std::size_t x = 0; x < n_nodes; ++x) nodes += core_node[x] ? 1 : 0;
    // the neighbours of the core's pairs, the mismatches first
    for (int mismatches = 1; mismatches >= 0; --mismatches) {
      for (std::size_t x = 0; x < n_pairs; ++x) {
        if (!core_node[x]) continue;
        for (auto y : out_of[x]) {
          if (drawn[y] || (y >= n_pairs) != (mismatches == 1)) continue;
          std::size_t more = 0;  // the edges between y and the core
          for (auto z : out_of[y]) more += core_node[z] ? 1 : 0;
          for (auto z : into[y]) more += core_node[z] ? 1 : 0;
          if (nodes + 1 > options.max_nodes || edges + more > options.max_edges) continue;
          drawn[y] = true;
          ++nodes;
          edges += more;
        }
      }
    }
  }

  Drawing& d = out.drawing;
  base_style(d);
  std::vector<std::size_t> node_of(n_nodes, SIZE_MAX);
  for (std::size_t x = 0; x < n_nodes; ++x) {
    if (!drawn[x]) continue;
    if (x < n_pairs) {
      const auto [pa, pb] = p.pairs[x];
      Attributes at = pair_fill(sa.info[pa], sb.info[pb]);
      if (x == 0) at["penwidth"] = "2.5";
      if (on_path[x]) {
        at["color"] = kRed;
        at["penwidth"] = "3";
      }
      if (out.reduced && !core_node[x]) {
        at["style"] = at.count("style") ? at["style"] + ",dashed" : "rounded,filled,dashed";
      }
      node_of[x] = d.add_node(fmt::format("p{}", x), pair_label(sa.info[pa], sb.info[pb]), std::move(at));
    } else {
      const auto [pair, side] = mismatch_key[x - n_pairs];
      std::vector<std::string> actions = mismatch_actions[x - n_pairs];
      if (path_end == x) {
        // the trace's last action first, whatever else is counted
        std::erase(actions, out.trace.back());
        actions.insert(actions.begin(), out.trace.back());
      }
      Attributes at{{"shape", "octagon"}, {"style", "filled"}, {"fillcolor", kRed}, {"fontcolor", "white"}};
      if (on_path[x]) at["penwidth"] = "3";
      node_of[x] = d.add_node(fmt::format("m{}{}", pair, side == 0 ? "a" : "b"),
                              fmt::format("only {} can:\n{}", side == 0 ? "A" : "B",
                                          stacked(std::move(actions), options.max_label_actions, path_end == x)),
                              std::move(at));
    }
  }
  for (const auto& [key, actions] : merged) {
    const auto [from, to] = key;
    if (!drawn[from] || !drawn[to] || (!core_node[from] && !core_node[to])) continue;
    std::vector<std::string> names;
    Attributes at;
    const auto step = path_step.find(key);
    for (auto x : actions) {
      const std::string& name = global.name(x);
      if (step != path_step.end() && name == out.trace[step->second]) {
        names.push_back(fmt::format("{}. {}", step->second + 1, name));
      } else if (to < n_pairs) {
        names.push_back(name);  // a mismatch node lists its own actions
      }
    }
    if (step != path_step.end()) {
      at = {{"color", kRed}, {"fontcolor", kRed}, {"penwidth", "2.5"}};
      // the numbered step first, then the other actions of the edge
      const std::string numbered = fmt::format("{}. {}", step->second + 1, out.trace[step->second]);
      std::erase(names, numbered);
      d.add_edge(node_of[from], node_of[to],
                 names.empty() ? numbered : numbered + "\n" + stacked(names, options.max_label_actions),
                 std::move(at));
    } else if (to >= n_pairs) {
      at = {{"color", kLightRed}};
      d.add_edge(node_of[from], node_of[to], {}, std::move(at));
    } else {
      d.add_edge(node_of[from], node_of[to], stacked(names, options.max_label_actions), std::move(at));
    }
  }
  if (n_pairs) add_start(d, node_of[0]);

  // The title: what was compared, the verdict, the sizes, what is left out.
  d.title = title;
  const auto side_name = [](int s) { return s == 0 ? "A" : "B"; };
  const bool prefixes = !part.lts_a.complete || !part.lts_b.complete;
  if (prefixes) {
    // a prefix lacks the transitions out of its last states: a mismatch
    // may be where one of them stops, and no mismatch proves nothing
    d.title += out.trace.empty()
                   ? std::string("\nno mismatch between the explored prefixes (no verdict: the exploration stopped)")
                   : fmt::format("\nthe explored prefixes differ: the shortest trace that tells them apart ({}, {}) "
                                 "is numbered in red: {} can perform it, {} cannot, perhaps only because a prefix "
                                 "ends there",
                                 plural(out.trace.size(), "action", "actions"), fmt::join(out.trace, " "),
                                 side_name(out.trace_side), side_name(1 - out.trace_side));
  } else if (!out.trace.empty()) {
    d.title += fmt::format(
        "\nnot trace equivalent: the shortest distinguishing trace ({}, {}) is numbered in red: {} can perform it, "
        "{} cannot",
        plural(out.trace.size(), "action", "actions"), fmt::join(out.trace, " "), side_name(out.trace_side),
        side_name(1 - out.trace_side));
  } else if (!p.complete) {
    d.title += fmt::format("\nno mismatch among the first {} pairs of the product (it was not built further)",
                           out.product_states);
  } else {
    // the same traces: do the bisimulations tell them apart?
    const auto equivalent = [&](fe::Equivalence e) -> std::optional<bool> {
      for (const auto& v : part.verdicts) {
        if (v.equivalence == e) return v.inconclusive ? std::nullopt : std::optional<bool>(v.equivalent);
      }
      if (!part.lts_a.complete || !part.lts_b.complete) return std::nullopt;
      if (part.lts_a.lts.state_count() == 0 || part.lts_b.lts.state_count() == 0) return std::nullopt;
      return fe::compare(part.lts_a.lts, part.lts_b.lts, e, options.limits).equivalent;
    };
    const auto branching = equivalent(fe::Equivalence::branching);
    const auto strong = equivalent(fe::Equivalence::strong);
    std::string verdict = "trace equivalent: their product has no mismatch";
    if (branching == false) {
      verdict += "; they differ in branching only (not branching bisimilar)";
    } else if (strong == false) {
      verdict += branching ? "; branching bisimilar, they differ in branching only through their silent steps (not "
                             "strongly bisimilar)"
                           : "; they differ in branching only (not strongly bisimilar)";
    } else if (branching && strong) {
      verdict += "; strongly and branching bisimilar too";
    }
    d.title += "\n" + verdict;
  }
  if (!part.lts_a.complete || !part.lts_b.complete) {
    d.title += fmt::format("\n(a prefix: the exploration stopped at {} robot states on {})",
                           std::max(part.lts_a.robot_states.size(), part.lts_b.robot_states.size()),
                           !part.lts_a.complete && !part.lts_b.complete ? "both sides"
                           : !part.lts_a.complete                       ? "A's side"
                                                                        : "B's side");
  }
  d.title += fmt::format(
      "\nthe product of their trace-minimal LTSs (A {} states, B {}): {}{}, {}, {} (red: only that side can go "
      "on)",
      out.states_a, out.states_b, plural(out.product_states, "pair", "pairs"), p.complete ? "" : " or more",
      plural(out.product_transitions, "transition", "transitions"),
      plural(out.mismatches, "(pair, side) mismatch", "(pair, side) mismatches"));
  if (out.reduced) {
    d.title += fmt::format(
        "\n{}: only {} and {} one-step neighbours are drawn (dashed: their other edges are not)",
        p.complete ? fmt::format("more than {} nodes or {} edges", options.max_nodes, options.max_edges)
                   : fmt::format("more than {} pairs", options.max_product_states),
        out.trace.empty() ? "the initial pair" : "the distinguishing path", out.trace.empty() ? "its" : "its pairs'");
  }
  return out;
}

}  // namespace xpmc::reports
