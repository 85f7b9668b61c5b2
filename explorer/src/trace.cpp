#include "xpmc/explorer/trace.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace xpmc::explorer {

namespace {

// The label of graph edge from -> to, when the graph keeps labels.
bool graph_label(const ExploredGraph& graph, std::uint32_t from, std::uint32_t to, Trace& t) {
  if (!graph.has_labels() || from == StateStore::kNone || to == StateStore::kNone) return false;
  const auto targets = graph.successors(from);
  const auto labels = graph.edge_labels(from);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i] != to) continue;
    const auto words = graph.labels().words(labels[i]);
    t.labels.emplace_back(words.begin(), words.end());
    t.probabilities.push_back(graph.labels().probability(labels[i]));
    return true;
  }
  return false;
}

}  // namespace

Trace trace_of(const TransitionSystem& system, const ExploredGraph& graph, const Evidence& evidence) {
  Trace t;
  std::vector<std::uint32_t> index;  // per state of t: its graph index, or kNone
  for (std::uint32_t s : evidence.states) {
    t.states.push_back(graph.words(s));
    index.push_back(s);
  }
  if (evidence.overflow) {
    t.states.push_back(evidence.overflow->words);
    index.push_back(StateStore::kNone);
  }
  if (evidence.loop_start) {
    if (*evidence.loop_start + 1 == evidence.states.size() && graph.terminal(evidence.states.back())) {
      t.terminal_loop = true;
    } else {
      // close the cycle: one more step, back to the loop's first state
      t.states.push_back(t.states[*evidence.loop_start]);
      index.push_back(index[*evidence.loop_start]);
    }
    t.loop_start = *evidence.loop_start;
  }
  Successors successors;
  for (std::size_t i = 0; i + 1 < t.states.size(); ++i) {
    if (graph_label(graph, index[i], index[i + 1], t)) continue;
    bool found = false;
    if (system.successors(t.states[i], successors) == model::StepStatus::finished) {
      for (std::size_t k = 0; k < successors.size() && !found; ++k) {
        const auto s = successors.state(k);
        if (!std::equal(s.begin(), s.end(), t.states[i + 1].begin(), t.states[i + 1].end())) continue;
        const auto label = successors.label(k);
        t.labels.emplace_back(label.begin(), label.end());
        t.probabilities.push_back(successors.probability(k));
        found = true;
      }
    }
    if (!found) {
      throw std::logic_error(
          fmt::format("internal error: step {} of the evidence is not a transition of the system", i + 1));
    }
  }
  return t;
}

}  // namespace xpmc::explorer
