// Evidence for branching bisimulation (internal to fsm_export; compare()
// and the tests use it): a Hennessy-Milner formula, in the fragment that
// characterises branching bisimilarity (truth, negation, conjunction and the
// until operator `f <a> g` of hml.hpp; no <a> on tau, no <<a>>), true in one
// state and false in another that branching_bisimulation() separates.
#pragma once

#include <cstdint>
#include <memory>

#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/fsm_export/hml.hpp"
#include "xpmc/fsm_export/lts.hpp"

namespace xpmc::fsm_export {

/// Where the refinement starts keeping counts of steps instead of looking
/// through them: blocks of more than `big_block` states, and states with
/// more than `many_steps` steps of one action. Only the cost depends on
/// them (the tests set them to 0 to run that bookkeeping on small LTSs).
struct BranchingTuning {
  std::uint32_t big_block = 32;
  std::uint32_t many_steps = 32;
};

/// branching_bisimulation() with other thresholds.
Partition branching_bisimulation(const Lts& lts, const BranchingTuning& tuning);

/// A formula true at s and false at t, where p is branching_bisimulation(u)
/// and p puts s and t in different blocks. Throws std::invalid_argument when
/// s or t is not a state of u, when p does not fit u, or when s and t are
/// branching bisimilar; std::length_error when the formula would nest deeper
/// than BranchingEvidence::kMaxNesting or have more than
/// BranchingEvidence::kMaxSize operators.
Formula branching_distinguishing_formula(const Lts& u, StateId s, StateId t, const Partition& p);

/// The refinement of branching_bisimulation() run once with its history
/// kept (which block was split by which splitter), so that many pairs of
/// states can be told apart without refining again.
class BranchingEvidence {
 public:
  /// Formulas nest about as deep as the refinement that separated the two
  /// states; beyond this they are not built (nor could they be printed).
  static constexpr std::size_t kMaxNesting = 2000;
  /// Nor are formulas of more operators than this built (a formula is a
  /// tree: shared subformulas are copies).
  static constexpr std::size_t kMaxSize = 1'000'000;

  explicit BranchingEvidence(const Lts& u, const BranchingTuning& tuning = {});
  ~BranchingEvidence();
  BranchingEvidence(const BranchingEvidence&) = delete;
  BranchingEvidence& operator=(const BranchingEvidence&) = delete;

  /// The coarsest branching bisimulation (the same as branching_bisimulation(u)).
  const Partition& partition() const;
  /// As branching_distinguishing_formula() (u being the LTS given to the constructor).
  Formula distinguish(StateId s, StateId t);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace xpmc::fsm_export
