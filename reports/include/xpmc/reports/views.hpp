// The pictures `xpmc render` draws (docs/render.md), each as a Drawing
// (render.hpp):
//   - structure: a colony or P swarm as the literature draws it: each
//     colony a box of agents with their initial objects beside its
//     environment, the global, IN and OUT environments, and an arrow per
//     exchange (what an agent puts into an environment, what it takes);
//   - fsm: an event-driven FSM as the paper draws its Figure 7: states
//     filled with their LED colour, transitions labelled by event, guard
//     and weight;
//   - states: an explored state graph, initial, halted, error and open
//     states marked, a trace highlighted; past `max_nodes` states or
//     `max_edges` edges it draws the strongly connected components instead,
//     or past that bands of BFS depths, and its title says so.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "xpmc/explorer/explore.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/reports/render.hpp"

namespace xpmc::reports {

/// The fill of a node that shows an LED colour, the same in every view.
const char* led_fill(kilobot::Colour c) noexcept;

Drawing structure_view(const model::CompiledModel& model, const std::string& title);

Drawing fsm_view(const kilobot::Fsm& fsm, const std::string& title);

/// What the states view asks the system about its states.
struct StateLabels {
  /// A compact label of a state (a few short lines).
  std::function<std::string(std::span<const std::uint32_t>)> state;
  /// The text of an edge from its label and probability (the graph's, when
  /// it keeps labels: ExploreOptions::keep_labels); empty: edges unlabelled.
  std::function<std::string(std::span<const std::uint32_t> label, double probability)> edge;
};

struct StatesOptions {
  /// Past this many states, or this many edges between them, the picture
  /// shows groups of states instead (Graphviz's dot layout takes minutes on
  /// a hundred nodes with a thousand edges, and nobody can read them).
  std::size_t max_nodes = 300;
  std::size_t max_edges = 600;
  /// A path of explored states (a trace), drawn highlighted.
  std::vector<std::uint32_t> highlight;
};

/// How the states view drew the graph.
enum class StatesShown : std::uint8_t { states, components, levels };

struct StatesDrawing {
  Drawing drawing;
  StatesShown shown = StatesShown::states;
  std::size_t states = 0;  // of the explored graph
};

/// The explored graph (its edges kept) drawn as StatesOptions asks.
StatesDrawing states_view(const explorer::ExploredGraph& graph, const StateLabels& labels,
                          const StatesOptions& options, const std::string& title);

}  // namespace xpmc::reports
