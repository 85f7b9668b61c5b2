// Definitions (agents, colonies) in the order their list (B, C) names them.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include "xpmc/model/model.hpp"

namespace xpmc::model::detail {

/// The definitions `list` names, in its order (the first definition of a
/// name); with `unlisted_too`, the definitions it does not name follow.
template <class Def>
std::vector<const Def*> in_list_order(const std::vector<Def>& defs, const std::optional<NameList>& list,
                                      bool unlisted_too) {
  std::vector<const Def*> out;
  if (list) {
    for (const auto& item : list->items) {
      for (const auto& d : defs) {
        if (d.name.value == item.value) {
          if (std::find(out.begin(), out.end(), &d) == out.end()) out.push_back(&d);
          break;
        }
      }
    }
  }
  if (unlisted_too) {
    for (const auto& d : defs) {
      if (std::find(out.begin(), out.end(), &d) == out.end()) out.push_back(&d);
    }
  }
  return out;
}

}  // namespace xpmc::model::detail
