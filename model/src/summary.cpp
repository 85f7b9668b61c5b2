#include "xpmc/model/summary.hpp"

#include <algorithm>

#include "list_order.hpp"
#include "xpmc/model/wildcard.hpp"

namespace xpmc::model {

namespace {

std::string braces(const Multiset& set) {
  std::string out = "{";
  for (std::size_t i = 0; i < set.items.size(); ++i) out += (i ? ", " : "") + set.items[i].value;
  return out + "}";
}

std::uint32_t count_without_e(const std::optional<Multiset>& set, std::string_view e) {
  if (!set) return 0;
  return static_cast<std::uint32_t>(
      std::count_if(set->items.begin(), set->items.end(), [&](const Name& n) { return n.value != e; }));
}

// Orders definitions as their list names them; unlisted ones follow.

}  // namespace

Summary summarize(const Model& model) {
  Summary s;
  s.kind = model.kind;
  s.name = model.name.value;
  auto note_names = [&](const std::vector<Name>& names) {
    for (const auto& n : names) s.wildcards |= wildcard_forms(n.value);
  };
  for (const auto* env : {&model.global_env, &model.in_global_env, &model.out_global_env}) {
    if (*env) note_names((*env)->items);
  }
  s.global_env_objects = count_without_e(model.global_env, "e");
  s.in_global_env_objects = count_without_e(model.in_global_env, "e");
  s.out_global_env_objects = count_without_e(model.out_global_env, "e");
  for (const Colony* colony : detail::in_list_order(model.colonies, model.colony_names, true)) {
    ColonySummary cs;
    cs.name = colony->name.value;
    cs.capacity = colony->capacity ? colony->capacity->value : 0;
    if (colony->alphabet) {
      cs.alphabet_size = static_cast<std::uint32_t>(colony->alphabet->items.size());
      note_names(colony->alphabet->items);
    }
    if (colony->env) note_names(colony->env->items);
    cs.env_objects = count_without_e(colony->env, colony->e());
    for (const Agent* agent : detail::in_list_order(colony->agents, colony->agent_names, true)) {
      AgentSummary as;
      as.name = agent->name.value;
      as.objects = agent->objects.size();
      as.programs = static_cast<std::uint32_t>(agent->programs.size());
      as.initial = braces(agent->objects);
      note_names(agent->objects.items);
      for (const auto& program : agent->programs) {
        for (const auto& rule : program.rules) {
          as.checking_rules += rule.is_checking() ? 1 : 0;
          for (const SimpleRule* r : {&rule.first, rule.alternative ? &*rule.alternative : nullptr}) {
            if (r == nullptr) continue;
            ++cs.rules_by_kind[static_cast<std::size_t>(r->kind)];
            s.wildcards |= wildcard_forms(r->lhs.value) | wildcard_forms(r->rhs.value);
          }
        }
      }
      cs.programs += as.programs;
      cs.agents.push_back(std::move(as));
    }
    s.colonies.push_back(std::move(cs));
  }
  return s;
}

}  // namespace xpmc::model
