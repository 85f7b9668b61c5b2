#include "xpmc/model/validate.hpp"

#include <algorithm>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "xpmc/model/wildcard.hpp"

namespace xpmc::model {

namespace {

void note(Diagnostic& d, const SourceRange& range, std::string message) {
  d.notes.push_back(DiagnosticNote{range, std::move(message)});
}

// Checks a list (B or C) against the definitions it names.
template <class Def>
void check_list_against_definitions(const std::optional<NameList>& list, const std::vector<Def>& defs,
                                    std::string_view what, std::string_view list_key, const SourceRange& owner,
                                    std::string_view owner_desc, Diagnostics& diagnostics) {
  if (!list) {
    diagnostics.error("missing-key", owner, fmt::format("{} has no {} list '{}'", owner_desc, what, list_key));
    return;
  }
  std::unordered_map<std::string, const Name*> listed;
  for (const auto& item : list->items) {
    auto [it, inserted] = listed.emplace(item.value, &item);
    if (!inserted) {
      auto& d = diagnostics.error("duplicate-name", item.range,
                                  fmt::format("{} '{}' is listed twice in '{}'", what, item.value, list_key));
      note(d, it->second->range, "first listed here");
    }
  }
  std::unordered_map<std::string, const Def*> defined;
  for (const auto& def : defs) {
    auto [it, inserted] = defined.emplace(def.name.value, &def);
    if (!inserted) {
      auto& d = diagnostics.error("duplicate-name", def.name.range,
                                  fmt::format("{} '{}' is defined twice", what, def.name.value));
      note(d, it->second->name.range, "first defined here");
      continue;
    }
    if (!listed.contains(def.name.value)) {
      auto& d = diagnostics.error(
          "not-listed", def.name.range,
          fmt::format("{} '{}' is defined but not listed in '{}' (Lulu ignores it and stops reading {} here)", what,
                      def.name.value, list_key, owner_desc));
      note(d, list->range, fmt::format("'{}' is here", list_key));
    } else if (def.name.range.begin.offset < list->range.begin.offset) {
      auto& d = diagnostics.error("defined-before-list", def.name.range,
                                  fmt::format("{} '{}' is defined before '{}' lists it (Lulu only reads definitions "
                                              "of names already listed)",
                                              what, def.name.value, list_key));
      note(d, list->range, fmt::format("'{}' is here", list_key));
    }
  }
  for (const auto& item : list->items) {
    if (!defined.contains(item.value) && listed.at(item.value) == &item) {
      diagnostics.error("undefined-name", item.range,
                        fmt::format("{} '{}' is listed in '{}' but never defined", what, item.value, list_key));
    }
  }
}

// The names that may be present somewhere: exact names in a hash set, names
// with wildcards in a list compared by shape.
class NameSet {
 public:
  bool insert(const std::string& name) {
    if (wildcard_forms(name) != kWildcardNone) {
      if (std::find(patterns_.begin(), patterns_.end(), name) != patterns_.end()) return false;
      patterns_.push_back(name);
      return true;
    }
    return exact_.insert(name).second;
  }
  bool may_contain(const std::string& name) const {
    if (any_) return true;
    if (exact_.contains(name)) return true;
    for (const auto& p : patterns_) {
      if (may_denote_same(p, name)) return true;
    }
    if (wildcard_forms(name) != kWildcardNone) {
      for (const auto& e : exact_) {
        if (may_denote_same(name, e)) return true;
      }
    }
    return false;
  }
  void allow_anything() { any_ = true; }

 private:
  std::unordered_set<std::string> exact_;
  std::vector<std::string> patterns_;
  bool any_ = false;
};

struct Flow {
  std::vector<std::vector<NameSet>> agents;  // [colony][agent]
  std::vector<NameSet> envs;                 // [colony]
  NameSet global, in_global, out_global;
};

NameSet& environment_of(Flow& flow, std::size_t colony, Environment env) {
  switch (env) {
    case Environment::colony: return flow.envs[colony];
    case Environment::global: return flow.global;
    case Environment::in_global: return flow.in_global;
    case Environment::out_global: return flow.out_global;
    case Environment::none: break;
  }
  return flow.envs[colony];
}

bool can_fire(Flow& flow, std::size_t c, std::size_t a, const SimpleRule& r) {
  if (!flow.agents[c][a].may_contain(r.lhs.value)) return false;
  return !r.is_swap() || environment_of(flow, c, info(r.kind).environment).may_contain(r.rhs.value);
}

bool apply(Flow& flow, std::size_t c, std::size_t a, const SimpleRule& r) {
  bool changed = flow.agents[c][a].insert(r.rhs.value);
  if (r.is_swap()) changed |= environment_of(flow, c, info(r.kind).environment).insert(r.lhs.value);
  return changed;
}

// Over-approximates, by a fixpoint, which objects can ever be in each agent
// and environment, then warns about programs with a rule that can never fire.
// Messages from other robots may bring anything into in_global_env.
void check_impossible_programs(const Model& model, const ValidateOptions& options, Diagnostics& diagnostics) {
  Flow flow;
  auto seed = [](NameSet& set, const std::optional<Multiset>& ms, std::string_view e) {
    set.insert(std::string(e));
    if (ms) {
      for (const auto& item : ms->items) set.insert(item.value);
    }
  };
  seed(flow.global, model.global_env, "e");
  seed(flow.out_global, model.out_global_env, "e");
  flow.in_global.allow_anything();
  for (const auto& colony : model.colonies) {
    flow.envs.emplace_back();
    seed(flow.envs.back(), colony.env, colony.e());
    flow.agents.emplace_back();
    for (const auto& agent : colony.agents) {
      flow.agents.back().emplace_back();
      for (const auto& item : agent.objects.items) flow.agents.back().back().insert(item.value);
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t c = 0; c < model.colonies.size(); ++c) {
      const auto& agents = model.colonies[c].agents;
      for (std::size_t a = 0; a < agents.size(); ++a) {
        for (const auto& input : options.external_inputs) {
          if (input.agent != agents[a].name.value || !flow.agents[c][a].may_contain(input.request)) continue;
          for (const auto& response : input.responses) changed |= flow.agents[c][a].insert(response);
        }
        for (const auto& program : agents[a].programs) {
          const bool runs = std::all_of(program.rules.begin(), program.rules.end(), [&](const Rule& r) {
            return can_fire(flow, c, a, r.first) || (r.alternative && can_fire(flow, c, a, *r.alternative));
          });
          if (!runs) continue;
          for (const auto& r : program.rules) {
            if (can_fire(flow, c, a, r.first)) changed |= apply(flow, c, a, r.first);
            if (r.alternative && can_fire(flow, c, a, *r.alternative)) changed |= apply(flow, c, a, *r.alternative);
          }
        }
      }
    }
  }
  auto why = [&](std::size_t c, std::size_t a, const SimpleRule& r) {
    const auto& agent = model.colonies[c].agents[a];
    if (!flow.agents[c][a].may_contain(r.lhs.value)) {
      return fmt::format("agent '{}' can never hold '{}'", agent.name.value, r.lhs.value);
    }
    return fmt::format("'{}' can never be in {}", r.rhs.value, to_string(info(r.kind).environment));
  };
  for (std::size_t c = 0; c < model.colonies.size(); ++c) {
    const auto& agents = model.colonies[c].agents;
    for (std::size_t a = 0; a < agents.size(); ++a) {
      for (const auto& program : agents[a].programs) {
        for (const auto& r : program.rules) {
          if (can_fire(flow, c, a, r.first) || (r.alternative && can_fire(flow, c, a, *r.alternative))) continue;
          std::string reason = why(c, a, r.first);
          if (r.alternative) reason += fmt::format(", and {}", why(c, a, *r.alternative));
          diagnostics.warning("impossible-program", r.range,
                              fmt::format("this program of agent '{}' can never run: {}", agents[a].name.value,
                                          reason));
          break;
        }
      }
    }
  }
}

// Objects used but not declared in `A` (Lulu allows that: a warning).
class AlphabetCheck {
 public:
  AlphabetCheck(const Colony& colony, Diagnostics& diagnostics) : colony_(colony), diagnostics_(diagnostics) {
    for (const auto& item : colony.alphabet->items) alphabet_.insert(item.value);
    exempt_.insert(std::string(colony.e()));
    if (colony.final_object) exempt_.insert(colony.final_object->value);
  }
  void use(const Name& object) {
    if (exempt_.contains(object.value) || alphabet_.may_contain(object.value)) return;
    if (!reported_.insert(object.value).second) return;
    auto& d = diagnostics_.warning(
        "object-not-in-alphabet", object.range,
        fmt::format("object '{}' is not in the alphabet A of colony '{}'", object.value, colony_.name.value));
    note(d, colony_.alphabet->range, "the alphabet is here");
  }

 private:
  const Colony& colony_;
  Diagnostics& diagnostics_;
  NameSet alphabet_;
  std::set<std::string> exempt_;
  std::set<std::string> reported_;
};

void validate_colony(const Model& model, const Colony& colony, Diagnostics& diagnostics) {
  const std::string desc = fmt::format("colony '{}'", colony.name.value);
  if (!colony.elementary) diagnostics.error("missing-key", colony.name.range, fmt::format("{} does not declare 'e'", desc));
  if (!colony.final_object) diagnostics.error("missing-key", colony.name.range, fmt::format("{} does not declare 'f'", desc));
  if (!colony.capacity) {
    diagnostics.error("missing-key", colony.name.range, fmt::format("{} does not declare its capacity 'n'", desc));
  } else if (colony.capacity->value == 0) {
    diagnostics.error("capacity-range", colony.capacity->range, "capacity n must be at least 1");
  }
  check_list_against_definitions(colony.agent_names, colony.agents, "agent", "B", colony.name.range, desc,
                                 diagnostics);
  if (!colony.alphabet) {
    diagnostics.warning("missing-key", colony.name.range,
                        fmt::format("{} has no alphabet 'A' (Lulu allows it; objects are not checked)", desc));
  }
  std::optional<AlphabetCheck> alphabet;
  if (colony.alphabet) alphabet.emplace(colony, diagnostics);
  auto use = [&](const Name& object) {
    if (alphabet) alphabet->use(object);
  };
  if (colony.env) {
    for (const auto& item : colony.env->items) use(item);
  }
  for (const auto& agent : colony.agents) {
    for (const auto& item : agent.objects.items) use(item);
    if (colony.capacity && colony.capacity->value != 0 && agent.objects.size() != colony.capacity->value) {
      auto& d = diagnostics.error("capacity-mismatch", agent.objects.range,
                                  fmt::format("agent '{}' holds {} object{} but the capacity n of {} is {}",
                                              agent.name.value, agent.objects.size(),
                                              agent.objects.size() == 1 ? "" : "s", desc, colony.capacity->value));
      note(d, colony.capacity->range, "n is declared here");
    }
    if (agent.programs.empty()) {
      diagnostics.warning("no-programs", agent.name.range,
                          fmt::format("agent '{}' has no programs: it can never act", agent.name.value));
    }
    for (const auto& program : agent.programs) {
      if (colony.capacity && colony.capacity->value != 0 && program.rules.size() != colony.capacity->value) {
        auto& d = diagnostics.error(
            "capacity-mismatch", program.range,
            fmt::format("this program of agent '{}' has {} rule{} but the capacity n of {} is {}", agent.name.value,
                        program.rules.size(), program.rules.size() == 1 ? "" : "s", desc, colony.capacity->value));
        note(d, colony.capacity->range, "n is declared here");
      }
      for (const auto& rule : program.rules) {
        for (const SimpleRule* r : {&rule.first, rule.alternative ? &*rule.alternative : nullptr}) {
          if (r == nullptr) continue;
          use(r->lhs);
          use(r->rhs);
          const Environment env = info(r->kind).environment;
          if (model.kind == ModelKind::colony && env != Environment::none && env != Environment::colony) {
            diagnostics.error("needs-swarm", r->range,
                              fmt::format("'{}' exchanges with {}, which only a P swarm has (write the model as "
                                          "'pswarm = {{ ... }}')",
                                          info(r->kind).op, to_string(env)));
          }
        }
      }
    }
  }
}

}  // namespace

const std::vector<ExternalInput>& kilobot_input_layer() {
  static const std::vector<ExternalInput> table{
      {"msg_distance", "d_all", {"S_all", "B_all"}},
      {"msg_distance", "d_next", {"S_*", "B_*", "B_all"}},
      {"light_sensor", "l", {"l_S", "l_B"}},
      {"timer", "t_start", {"T_ON"}},
      {"timer", "T_ON", {"T_I"}},
  };
  return table;
}

void validate(const Model& model, Diagnostics& diagnostics, const ValidateOptions& options) {
  if (model.kind == ModelKind::swarm) {
    check_list_against_definitions(model.colony_names, model.colonies, "colony", "C", model.name.range,
                                   "the P swarm", diagnostics);
  }
  for (const auto& colony : model.colonies) validate_colony(model, colony, diagnostics);
  // Global environments: an object no colony declares is worth a warning.
  for (const auto* env : {&model.global_env, &model.in_global_env, &model.out_global_env}) {
    if (!*env) continue;
    std::set<std::string> reported;
    for (const auto& item : (*env)->items) {
      if (item.value == "e") continue;
      bool declared = false;
      bool any_alphabet = false;
      for (const auto& colony : model.colonies) {
        if (!colony.alphabet) continue;
        any_alphabet = true;
        if (item.value == colony.e() || (colony.final_object && item.value == colony.final_object->value)) declared = true;
        for (const auto& a : colony.alphabet->items) declared = declared || may_denote_same(a.value, item.value);
      }
      if (any_alphabet && !declared && reported.insert(item.value).second) {
        diagnostics.warning("object-not-in-alphabet", item.range,
                            fmt::format("object '{}' is not in the alphabet A of any colony", item.value));
      }
    }
  }
  check_impossible_programs(model, options, diagnostics);
}

}  // namespace xpmc::model
