// What the explorer searches: a transition system whose states are
// fixed-width vectors of 32-bit words, with a domain per word, successors
// per state, and atoms the property language can ask about. The explorer
// knows nothing else about a model: the bare colony or swarm (ColonySystem)
// is one such system; the Kilobot closed loop and the FSM are others.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <span>
#include <string>
#include <vector>

#include "xpmc/explorer/property.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::explorer {

/// The values one word of a state can hold. The explorer packs a word into
/// the fewest bits its domain needs, so a domain must be sound: a state
/// whose word falls outside it is an internal error, reported as such.
struct WordDomain {
  /// The largest value; 0 for a word that is always 0 (stored in no bit).
  std::uint32_t max = 0;
  /// When not empty: the only values the word takes, increasing (they are
  /// stored as their index here, e.g. the objects an agent can hold).
  std::vector<std::uint32_t> values;
  /// A count that may grow without a bound the model shows (an environment
  /// that a rule keeps adding to): `max` is ignored and the explorer's count
  /// bound applies; a state past it is a `bound exceeded` finding.
  bool unbounded_count = false;
  /// An object count (in an environment): the words counts_fit() checks.
  bool count = false;
};

/// An integer-valued observable of a state (a count, a status, later a
/// robot's LED colour), as a resolved atom of the property language.
class Term {
 public:
  virtual ~Term() = default;
  virtual std::int64_t value(std::span<const std::uint32_t> state) const = 0;
  /// For an enumerated observable: the value a symbol stands for, so that
  /// `led == red` compares with red's value; nothing otherwise.
  virtual std::optional<std::int64_t> symbol(std::string_view) const { return std::nullopt; }
  /// Every symbol symbol() knows (for "did you mean" when a name is none of them).
  virtual std::vector<std::string> symbols() const { return {}; }
};

class TransitionSystem {
 public:
  virtual ~TransitionSystem() = default;

  virtual std::uint32_t word_count() const = 0;
  virtual std::vector<WordDomain> domains() const = 0;
  virtual std::vector<std::vector<std::uint32_t>> initial_states() const = 0;

  /// Computes the successors of `state` (finished), or says it has none:
  /// halted (nothing can act) or error (the state is an error state). The
  /// successors stay valid until the next call.
  virtual model::StepStatus expand(std::span<const std::uint32_t> state) = 0;
  virtual std::size_t successor_count() const = 0;
  /// True for a state that is an error state by what it holds (terminal
  /// without expansion), as expand() would say.
  virtual bool error_state(std::span<const std::uint32_t> state) const = 0;
  virtual std::span<const std::uint32_t> successor(std::size_t i) const = 0;

  /// A stable one-line text of a state, and what a word means
  /// ("count of l_p in env of pi").
  virtual std::string state_text(std::span<const std::uint32_t> state) const = 0;
  virtual std::string word_text(std::uint32_t word) const = 0;

  /// Resolves an atom of the property language (Op::count or Op::name)
  /// that the checker does not know itself; reports why not, at the atom's
  /// range, and returns nothing when it cannot.
  virtual std::unique_ptr<Term> resolve(const Expr& atom, model::Diagnostics& diagnostics) const = 0;
};

}  // namespace xpmc::explorer
