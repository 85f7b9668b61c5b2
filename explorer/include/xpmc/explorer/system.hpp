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

/// What a system keeps between calls of successors(): its scratch space,
/// one per caller (a search, a trace builder, later a thread), made by the
/// system on a caller's first call.
class Workspace {
 public:
  virtual ~Workspace() = default;
  const void* owner = nullptr;  // the system that made it
};

/// The successors of one state, as TransitionSystem::successors() writes
/// them: each a state, the label of the transition (words whose meaning
/// the system gives: the choices a colony's agents made, a robot's inputs
/// and its colony's step, every follower's tick) and its probability. The
/// caller owns the buffer and reuses it; what it holds stays valid until the
/// next call with it.
class Successors {
 public:
  /// Whether the caller wants labels; a system may skip writing them when not.
  bool labels = true;

  std::size_t size() const noexcept { return probabilities_.size(); }
  bool empty() const noexcept { return probabilities_.empty(); }
  std::span<const std::uint32_t> state(std::size_t i) const noexcept {
    return {states_.data() + i * width_, width_};
  }
  std::span<const std::uint32_t> label(std::size_t i) const noexcept {
    return {labels_.data() + label_starts_[i], label_starts_[i + 1] - label_starts_[i]};
  }
  double probability(std::size_t i) const noexcept { return probabilities_[i]; }

  /// For systems: starts a state's successors, each `width` words.
  void clear(std::size_t width) {
    width_ = width;
    states_.clear();
    labels_.clear();
    label_starts_.assign(1, 0);
    probabilities_.clear();
  }
  /// Adds one successor; its label is what was appended to label_words()
  /// since the last add.
  void add(std::span<const std::uint32_t> state, double probability) {
    states_.insert(states_.end(), state.begin(), state.end());
    label_starts_.push_back(labels_.size());
    probabilities_.push_back(probability);
  }
  std::vector<std::uint32_t>& label_words() noexcept { return labels_; }
  /// For systems: the buffer's workspace of type `Space`, made by
  /// `make()` when it has none of `owner`'s (a buffer used with another
  /// system before gets a new one).
  template <class Space, class Make>
  Space& workspace(const void* owner, Make&& make) {
    if (!workspace_ || workspace_->owner != owner) {
      workspace_ = make();
      workspace_->owner = owner;
    }
    return static_cast<Space&>(*workspace_);
  }

 private:
  std::size_t width_ = 0;
  std::vector<std::uint32_t> states_;
  std::vector<std::uint32_t> labels_;
  std::vector<std::size_t> label_starts_{0};
  std::vector<double> probabilities_;
  std::unique_ptr<Workspace> workspace_;
};

class TransitionSystem {
 public:
  virtual ~TransitionSystem() = default;

  virtual std::uint32_t word_count() const = 0;
  virtual std::vector<WordDomain> domains() const = 0;
  virtual std::vector<std::vector<std::uint32_t>> initial_states() const = 0;

  /// Writes the successors of `state` into `out` (status finished, with at
  /// least one), or says it has none: halted (nothing can act) or error
  /// (the state is an error state). Successors are distinct states, in the
  /// system's own order; each keeps the label of the first way to reach it.
  /// A system is not changed by the call: every caller brings its own buffer
  /// (and with it its own Workspace).
  virtual model::StepStatus successors(std::span<const std::uint32_t> state, Successors& out) const = 0;
  /// True for a state that is an error state by what it holds (terminal
  /// without expansion), as successors() would say.
  virtual bool error_state(std::span<const std::uint32_t> state) const = 0;
  /// One line saying what a label of successors() means.
  virtual std::string label_text(std::span<const std::uint32_t> label) const = 0;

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
