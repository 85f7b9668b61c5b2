// Wildcard expansion (semantics.md section 3), done before anything else:
// the model an engine runs has no wildcard left.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/names.hpp"

namespace xpmc::model {

/// What `*` (and `_W_ALL`) ranges over.
enum class WildcardFlavour : std::uint8_t {
  every_id,      // every robot id, the robot's own included (the Python simulator's `*`)
  every_other,   // every robot id but the robot's own (the C tool chain's `_W_ALL`)
};

inline constexpr NameTable<WildcardFlavour, 2> kWildcardFlavourNames{
    {{{WildcardFlavour::every_id, "every-id", "the Python simulator"},
      {WildcardFlavour::every_other, "every-other-id", "the C tool chain"}}}};
std::string_view to_string(WildcardFlavour flavour) noexcept;
/// A table's spelling, or the tools' names for them: python (every-id) and c (every-other-id).
std::optional<WildcardFlavour> parse_wildcard_flavour(std::string_view text) noexcept;

struct ExpandOptions {
  std::uint32_t robots = 1;  // robot ids are 0 .. robots-1
  std::uint32_t own_id = 0;  // what `%id` and `_W_ID` become
  WildcardFlavour flavour = WildcardFlavour::every_id;
};

/// The ids `*` takes under `options`, in increasing order.
std::vector<std::uint32_t> wildcard_ids(const ExpandOptions& options);

/// Expands every wildcard of `model`: in `A` and in multisets a name with
/// `*` becomes one name per id (same count), a program with `*` is replaced,
/// where it stands, by one copy per id (every `*` of a copy taking the same
/// id), and `%id` becomes the robot's own id. `_W_ALL` and `_W_ID` are read
/// as `*` and `%id`. Reports (as errors) an own id outside the robot ids.
/// Positions are kept, so diagnostics on the expanded model point at the
/// source.
std::optional<Model> expand(const Model& model, const ExpandOptions& options, Diagnostics& diagnostics);
/// The same, moving the model when it has no wildcard: nothing to expand,
/// and a model of a million agents is not copied.
std::optional<Model> expand(Model&& model, const ExpandOptions& options, Diagnostics& diagnostics);

/// Whether any name of `model` has a wildcard (summary.hpp's `wildcards`,
/// without building the summary).
bool has_wildcards(const Model& model);

}  // namespace xpmc::model
