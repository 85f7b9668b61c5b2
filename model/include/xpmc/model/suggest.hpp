// "Did you mean ...?": the known name nearest to a misspelt one, for the
// diagnostics of every reader (models, profiles, scenarios, FSMs, report
// specs, property files).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace xpmc::model {

/// The edit distance: insertions, deletions, substitutions and swaps of two
/// neighbours ("motoin" is one edit from "motion"), each counting one.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// Collects candidates and keeps the one nearest to `name`, if it is near
/// enough to be a typo of it: at most max(1, |name| / 3) edits (1 for up to
/// 5 characters, 2 up to 8, ...), something in common with it (not every
/// character replaced, case aside), and not `name` itself. Of candidates as
/// near, one nearer when case is ignored wins (`m_s` suggests `m_S` before
/// `m_0`); then the first one seen.
class NearestName {
 public:
  explicit NearestName(std::string_view name);
  void consider(std::string_view candidate);
  template <class Range>
  NearestName& consider_all(const Range& candidates) {
    for (const auto& c : candidates) consider(std::string_view(c));
    return *this;
  }
  bool found() const noexcept { return found_; }
  const std::string& best() const noexcept { return best_; }
  /// ": did you mean 'BEST'?", or nothing when no candidate is near.
  std::string did_you_mean() const;
  /// With what a message says next: ": did you mean 'BEST'? (ELSE)", or
  /// ": ELSE" when no candidate is near.
  std::string did_you_mean_or(std::string_view otherwise) const;

 private:
  std::string name_;
  std::size_t limit_;  // a candidate must be within this many edits
  std::string best_;
  std::size_t best_distance_ = 0, best_folded_ = 0;
  bool found_ = false;
};

/// ": did you mean 'X'?" for the nearest of `candidates`, or "".
template <class Range>
std::string did_you_mean(std::string_view name, const Range& candidates) {
  return NearestName(name).consider_all(candidates).did_you_mean();
}

}  // namespace xpmc::model
