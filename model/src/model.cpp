#include "xpmc/model/model.hpp"

#include <algorithm>

namespace xpmc::model {

bool NameList::contains(std::string_view name) const {
  return std::any_of(items.begin(), items.end(), [&](const Name& n) { return n.value == name; });
}

std::map<std::string, std::uint32_t> Multiset::counts() const {
  std::map<std::string, std::uint32_t> result;
  for (const auto& item : items) ++result[item.value];
  return result;
}

const RuleKindInfo& info(RuleKind kind) noexcept { return kRuleKinds[static_cast<std::size_t>(kind)]; }

std::string_view to_string(Environment environment) noexcept {
  switch (environment) {
    case Environment::none: return "agent";
    case Environment::colony: return "env";
    case Environment::global: return "global_env";
    case Environment::in_global: return "in_global_env";
    case Environment::out_global: return "out_global_env";
  }
  return "?";
}

const Agent* Colony::find_agent(std::string_view agent) const {
  auto it = std::find_if(agents.begin(), agents.end(), [&](const Agent& a) { return a.name.value == agent; });
  return it == agents.end() ? nullptr : &*it;
}

const Colony* Model::find_colony(std::string_view colony) const {
  auto it = std::find_if(colonies.begin(), colonies.end(), [&](const Colony& c) { return c.name.value == colony; });
  return it == colonies.end() ? nullptr : &*it;
}

}  // namespace xpmc::model
