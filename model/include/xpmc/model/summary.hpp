// A one-screen description of a model, as `xpmc check` shows it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xpmc/model/model.hpp"

namespace xpmc::model {

struct AgentSummary {
  std::string name;
  std::uint32_t objects = 0;   // size of the initial multiset
  std::uint32_t programs = 0;  // as written, before wildcard expansion
  std::uint32_t checking_rules = 0;
  std::string initial;         // the initial multiset, as Lulu text
};

struct ColonySummary {
  std::string name;
  std::uint32_t capacity = 0;
  std::uint32_t alphabet_size = 0;  // names in A, as written
  std::uint32_t env_objects = 0;    // objects in env, e excluded
  std::uint32_t programs = 0;
  std::array<std::uint32_t, kRuleKinds.size()> rules_by_kind{};  // simple rules, alternatives included
  std::vector<AgentSummary> agents;  // in the order of B where B names them
};

struct Summary {
  ModelKind kind = ModelKind::colony;
  std::string name;
  std::vector<ColonySummary> colonies;  // in the order of C where C names them
  std::uint8_t wildcards = 0;           // WildcardForm flags used anywhere
  std::uint32_t global_env_objects = 0, in_global_env_objects = 0, out_global_env_objects = 0;
};

Summary summarize(const Model& model);

}  // namespace xpmc::model
