// The wildcard forms an object name may carry (expansion is a later step).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace xpmc::model {

/// Bit flags: which wildcard forms a name uses.
enum WildcardForm : std::uint8_t {
  kWildcardNone = 0,
  kWildcardStar = 1,   // `*`: every robot id (Python simulator's flavour)
  kWildcardId = 2,     // `%id`: the robot's own id
  kWildcardWAll = 4,   // `_W_ALL`: every robot id but the robot's own (lulu_c's `$`)
  kWildcardWId = 8,    // `_W_ID`: the robot's own id (lulu_c's `$id`)
};

std::uint8_t wildcard_forms(std::string_view name) noexcept;

/// The name with each wildcard and each run of digits replaced by '#'
/// (neighbours merged): two names that can denote the same object have the
/// same shape, so may_denote_same(a, b) is a == b, or, when either has a
/// wildcard, equal shapes.
std::string wildcard_shape(std::string_view name);

/// True when some expansion of `a` may equal some expansion of `b`, robot
/// ids being decimal numbers. Exact for names without wildcards; for names
/// with wildcards it may answer true where no expansion matches (it is
/// meant for warnings, which must not cry wolf).
bool may_denote_same(std::string_view a, std::string_view b);

}  // namespace xpmc::model
