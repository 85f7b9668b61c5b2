// Hennessy-Milner logic over an LTS's actions, with the operator that
// branching bisimulation needs: formulas distinguish two states when they
// are not equivalent, and are checked on both LTSs before they are shown.
//
//   true | false | !f | f && g | f || g
//   <a> f       some a-transition leads to a state where f holds
//   [a] f       every a-transition leads to a state where f holds
//   <<a>> f     weak: tau* a tau* (for a == tau: tau*) to a state with f
//   f <a> g     branching "until": a path s = s0 -tau-> ... -tau-> sk with
//               f in every si, then sk -a-> s' with g in s' (for a == tau
//               also: g in sk itself)
//
// Strong bisimilarity is characterised by the fragment without the weak
// and until operators, branching bisimilarity by the fragment without
// <a>/[a] on tau and without <<a>>, but with until (De Nicola and
// Vaandrager, 1995); trace equivalence needs only <a>/<<a>> chains.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "xpmc/fsm_export/lts.hpp"

namespace xpmc::fsm_export {

struct Formula {
  enum class Op : std::uint8_t { truth, falsity, negation, conjunction, disjunction, diamond, box, weak_diamond, until };
  Op op = Op::truth;
  ActionId action = kTau;  // diamond, box, weak_diamond, until (names in the LTS's action table)
  std::vector<Formula> args;  // negation: 1; conjunction/disjunction: any; diamond/box/weak_diamond: 1; until: 2

  /// Structural equality (the same tree, the same action ids).
  friend bool operator==(const Formula&, const Formula&) = default;

  static Formula truth() { return {}; }
  static Formula falsity() { return {Op::falsity, kTau, {}}; }
  // The three below simplify as they build: !!f is f, !true is false, nested
  // conjunctions are flattened, true conjuncts and repeated conjuncts
  // dropped, a false conjunct makes the whole false, a single conjunct is
  // returned as it is (and dually for disjunctions).
  static Formula negate(Formula f);
  static Formula all(std::vector<Formula> fs);  // conjunction (true when empty)
  static Formula any(std::vector<Formula> fs);  // disjunction (false when empty)
  static Formula diamond(ActionId a, Formula f) { return {Op::diamond, a, {std::move(f)}}; }
  static Formula box(ActionId a, Formula f) { return {Op::box, a, {std::move(f)}}; }
  static Formula weak_diamond(ActionId a, Formula f) { return {Op::weak_diamond, a, {std::move(f)}}; }
  static Formula until(Formula f, ActionId a, Formula g) { return {Op::until, a, {std::move(f), std::move(g)}}; }
};

/// The number of operators in f (its size).
std::size_t formula_size(const Formula& f);
/// The nesting depth of modal operators.
std::size_t modal_depth(const Formula& f);

/// The formula as text, with the action names of `actions` (quoted when
/// they are not plain identifiers).
std::string to_string(const Formula& f, const ActionTable& actions);

/// The states of `lts` where f holds (a bit per state), by a fixpoint-free
/// bottom-up evaluation over f's subformulas (O(|f| * (n + m))).
std::vector<bool> satisfying_states(const Lts& lts, const Formula& f);
/// Whether f holds in state s, evaluated on the fly from s (it visits only
/// the states f leads to, so checking a formula at the initial state of a
/// large LTS is cheap when the formula is small).
bool holds(const Lts& lts, StateId s, const Formula& f);

/// The formula with its actions renamed from `from`'s table to `to`'s (by
/// name); an action `to` lacks makes a diamond false and a box true.
Formula translate(const Formula& f, const ActionTable& from, const ActionTable& to);

}  // namespace xpmc::fsm_export
