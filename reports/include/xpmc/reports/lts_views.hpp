// The pictures of controller LTSs (fsm_export/controller_lts.hpp) that
// `xpmc render` draws (docs/render.md), each as a Drawing (render.hpp):
//   - quotient: one controller's LTS minimised under an equivalence, one
//     node per block (how many robot states it stands for and, when they
//     all show the same, what they show), one edge per pair of blocks with
//     the actions between them stacked on it;
//   - diff: two controllers side by side as the synchronous product of
//     their trace-minimal LTSs over the visible actions, a red mismatch
//     node wherever only one side can go on, and the shortest
//     distinguishing trace numbered in red.
// Past `max_nodes` nodes or `max_edges` edges both draw only a part (the
// blocks nearest the initial one; the distinguishing path and its one-step
// neighbours) and say so in the title.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/fsm_export/controller_diff.hpp"
#include "xpmc/fsm_export/controller_lts.hpp"
#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/reports/render.hpp"

namespace xpmc::reports {

/// What a robot state shows, as its output action writes it without the
/// `out(...)` around it (`led=red, motion=stop, sent={R}`), and its LED
/// (none when the LED is not observed), the fill of the nodes that show it.
struct Observation {
  std::string text;
  std::optional<kilobot::Colour> led;
  friend bool operator==(const Observation&, const Observation&) = default;
};

/// The observation of every robot state of `c` (robot states 0..n-1, as
/// controller_lts numbered them), read from the loop's words as `observe`
/// asks. `loop` is the one `c` was built from.
std::vector<Observation> robot_observations(const fsm_export::ControllerLts& c, const kilobot::RobotLoop& loop,
                                            const fsm_export::Observe& observe);

/// One controller as the LTS views name and label it.
struct ControllerSide {
  std::string name;  // as the titles name it: a file, fsm:NAME
  /// robot_observations of the side's LTS. Empty: read off the LTS's own
  /// output actions instead (a state entered by `out(X)` shows X, a silent
  /// step keeps what was shown), which leaves unknown the states no output
  /// action leads to, often the initial one; a block with an unknown state
  /// shows no observation.
  std::vector<Observation> observations;
};

struct LtsViewOptions {
  /// Past this many nodes, or this many edges, only a part is drawn (dot
  /// takes minutes on a few hundred nodes with a thousand edges).
  std::size_t max_nodes = 300;
  std::size_t max_edges = 600;
  /// The subset constructions of trace minimisation (LimitExceeded past them).
  fsm_export::SubsetLimits limits{};
  /// diff: the product is built up to this many pairs, then drawn reduced.
  std::size_t max_product_states = 1'000'000;
  /// An edge stands for every action between its two nodes, one per line;
  /// past this many lines the rest are counted ("+ 7 more").
  std::size_t max_label_actions = 6;
};

/// What a view drew. The fields a view has no use for stay 0 / empty.
struct LtsDrawing {
  Drawing drawing;
  /// Only a part was drawn (limits of LtsViewOptions); the title says which.
  bool reduced = false;
  // quotient: the controller's LTS and the minimised one (all of it, drawn or not)
  std::size_t lts_states = 0, lts_transitions = 0;
  std::size_t quotient_states = 0, quotient_transitions = 0;
  // diff: the pairs of the product (reachable from the initial pair; when
  // product_complete is false, the ones built before max_product_states),
  // its edges between pairs and to mismatches (actions, not merged), the
  // (pair, side) mismatches, and each side's trace-minimal LTS
  std::size_t product_states = 0, product_transitions = 0, mismatches = 0;
  bool product_complete = true;
  std::size_t states_a = 0, states_b = 0;
  /// diff: the distinguishing trace highlighted, and who can perform it
  /// (0: A, 1: B); empty when the two have the same traces.
  std::vector<std::string> trace;
  int trace_side = 0;
};

/// The quotient of `c` by `e`: strong or branching bisimulation (the
/// blocks of the coarsest one), or trace equivalence (the states of the
/// minimal deterministic LTS; a robot state belongs to every state its
/// weak traces lead to). Only blocks reachable from the initial one are
/// drawn, so the nodes are minimise(c.lts, e)'s states, plus the point the
/// start arrow comes from. Throws fsm_export::LimitExceeded when the
/// trace minimisation passes options.limits.
LtsDrawing quotient_view(const fsm_export::ControllerLts& c, const ControllerSide& side, fsm_export::Equivalence e,
                         const LtsViewOptions& options);

/// The diff of `part` (as fsm_export::diff_controllers made it: its LTSs,
/// sizes and verdicts; a trace-minimal LTS it holds is used as it is).
/// The distinguishing trace drawn is the part's trace verdict's (else any
/// verdict's trace, else the product's shortest path to a mismatch); when
/// the two have the same traces the title says whether the part's strong
/// and branching verdicts (computed here when the part has none) tell them
/// apart. `title` is the first line of the picture's title. Throws
/// fsm_export::LimitExceeded when a trace minimisation passes options.limits.
LtsDrawing diff_view(const fsm_export::DiffPart& part, const ControllerSide& a, const ControllerSide& b,
                     const LtsViewOptions& options, const std::string& title);

}  // namespace xpmc::reports
