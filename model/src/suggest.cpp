#include "xpmc/model/suggest.hpp"

#include <algorithm>
#include <cctype>
#include <numeric>
#include <vector>

#include <fmt/format.h>

namespace xpmc::model {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // three rows: the one before the previous for transpositions
  std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), row(b.size() + 1);
  std::iota(previous.begin(), previous.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      row[j] = std::min({previous[j] + 1, row[j - 1] + 1, previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) row[j] = std::min(row[j], before[j - 2] + 1);
    }
    std::swap(before, previous);
    std::swap(previous, row);
  }
  return previous[b.size()];
}

NearestName::NearestName(std::string_view name)
    : name_(name), limit_(std::max<std::size_t>(1, name.size() / 3)) {}

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

void NearestName::consider(std::string_view candidate) {
  if (candidate == name_ || candidate.empty()) return;
  // the distance is at least the difference in length: most candidates of
  // a long list are dismissed without computing it
  const std::size_t gap = candidate.size() > name_.size() ? candidate.size() - name_.size()
                                                          : name_.size() - candidate.size();
  if (gap > limit_ || (found_ && gap > best_distance_)) return;
  const std::size_t d = edit_distance(name_, candidate);
  if (d > limit_) return;
  // among candidates as near, one that differs only in case is nearer
  const std::size_t folded = edit_distance(lower(name_), lower(candidate));
  // a candidate that shares nothing with the name is no typo of it ('s' for 'R')
  if (folded >= std::max(name_.size(), candidate.size())) return;
  if (found_ && (d > best_distance_ || (d == best_distance_ && folded >= best_folded_))) return;
  best_ = std::string(candidate);
  best_distance_ = d;
  best_folded_ = folded;
  found_ = true;
}

std::string NearestName::did_you_mean() const {
  return found_ ? fmt::format(": did you mean '{}'?", best_) : std::string();
}

std::string NearestName::did_you_mean_or(std::string_view otherwise) const {
  return found_ ? fmt::format(": did you mean '{}'? ({})", best_, otherwise) : fmt::format(": {}", otherwise);
}

}  // namespace xpmc::model
