// Definitions (agents, colonies) in the order their list (B, C) names them.
#pragma once

#include <string_view>
#include <unordered_map>
#include <vector>

#include "xpmc/model/model.hpp"

namespace xpmc::model::detail {

/// The definitions `list` names, in its order (the first definition of a
/// name); with `unlisted_too`, the definitions it does not name follow.
/// Linear in the sizes of both.
template <class Def>
std::vector<const Def*> in_list_order(const std::vector<Def>& defs, const std::optional<NameList>& list,
                                      bool unlisted_too) {
  std::vector<const Def*> out;
  std::vector<bool> taken(defs.size(), false);
  if (list) {
    std::unordered_map<std::string_view, std::size_t> first;  // name -> its first definition
    first.reserve(defs.size());
    for (std::size_t i = 0; i < defs.size(); ++i) first.try_emplace(defs[i].name.value, i);
    for (const auto& item : list->items) {
      const auto it = first.find(item.value);
      if (it == first.end() || taken[it->second]) continue;
      taken[it->second] = true;
      out.push_back(&defs[it->second]);
    }
  }
  if (unlisted_too) {
    for (std::size_t i = 0; i < defs.size(); ++i) {
      if (!taken[i]) out.push_back(&defs[i]);
    }
  }
  return out;
}

}  // namespace xpmc::model::detail
