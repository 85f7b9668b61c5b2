#include "xpmc/model/validate.hpp"

#include <algorithm>
#include <deque>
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

// Over-approximates, by a worklist fixpoint, which objects can ever be in
// each agent and environment, then warns about programs with a rule that can
// never fire. A program is re-examined only when a name it waits for (or any
// name, for programs with wildcards) arrives somewhere, so the analysis
// stays near-linear in the size of the model.
class Flow {
 public:
  Flow(const Model& model, const ValidateOptions& options) : model_(model), options_(options) {
    for (std::size_t c = 0; c < model.colonies.size(); ++c) {
      const auto& agents = model.colonies[c].agents;
      for (std::size_t a = 0; a < agents.size(); ++a) {
        for (const auto& program : agents[a].programs) {
          const std::size_t id = programs_.size();
          programs_.push_back(Ref{c, a, &program});
          bool wild = false;
          for (const auto& rule : program.rules) {
            for (const SimpleRule* r : {&rule.first, rule.alternative ? &*rule.alternative : nullptr}) {
              if (r == nullptr) continue;
              for (const Name* n : {&r->lhs, &r->rhs}) {
                if (wildcard_forms(n->value) != kWildcardNone) wild = true;
                waiting_[n->value].push_back(id);
              }
            }
          }
          if (wild) wildcard_programs_.push_back(id);
        }
      }
    }
    queued_.assign(programs_.size(), true);
    for (std::size_t i = 0; i < programs_.size(); ++i) work_.push_back(i);
    agents_.resize(model.colonies.size());
    envs_.resize(model.colonies.size());
    auto seed = [&](NameSet& set, const std::optional<Multiset>& ms, std::string_view e) {
      set.insert(std::string(e));
      if (ms) {
        for (const auto& item : ms->items) set.insert(item.value);
      }
    };
    seed(global_, model.global_env, "e");
    seed(out_global_, model.out_global_env, "e");
    in_global_.allow_anything();  // messages from other robots
    for (std::size_t c = 0; c < model.colonies.size(); ++c) {
      const auto& colony = model.colonies[c];
      seed(envs_[c], colony.env, colony.e());
      agents_[c].resize(colony.agents.size());
      for (std::size_t a = 0; a < colony.agents.size(); ++a) {
        for (const auto& item : colony.agents[a].objects.items) add_to_agent(c, a, item.value);
      }
    }
  }

  void run() {
    while (!work_.empty()) {
      const std::size_t id = work_.front();
      work_.pop_front();
      queued_[id] = false;
      const Ref& p = programs_[id];
      const bool runs = std::all_of(p.program->rules.begin(), p.program->rules.end(),
                                    [&](const Rule& r) { return can_fire(p.c, p.a, r); });
      if (!runs) continue;
      for (const auto& r : p.program->rules) {
        for (const SimpleRule* s : {&r.first, r.alternative ? &*r.alternative : nullptr}) {
          if (s == nullptr || !can_fire(p.c, p.a, *s)) continue;
          add_to_agent(p.c, p.a, s->rhs.value);
          if (s->is_swap()) add(environment(p.c, info(s->kind).environment), s->lhs.value);
        }
      }
    }
  }

  bool can_fire(std::size_t c, std::size_t a, const SimpleRule& r) const {
    if (!agents_[c][a].may_contain(r.lhs.value)) return false;
    return !r.is_swap() || environment(c, info(r.kind).environment).may_contain(r.rhs.value);
  }
  bool can_fire(std::size_t c, std::size_t a, const Rule& r) const {
    return can_fire(c, a, r.first) || (r.alternative && can_fire(c, a, *r.alternative));
  }
  std::string why_not(std::size_t c, std::size_t a, const SimpleRule& r) const {
    if (!agents_[c][a].may_contain(r.lhs.value)) {
      return fmt::format("agent '{}' can never hold '{}'", model_.colonies[c].agents[a].name.value, r.lhs.value);
    }
    return fmt::format("'{}' can never be in {}", r.rhs.value, to_string(info(r.kind).environment));
  }

 private:
  struct Ref {
    std::size_t c, a;
    const Program* program;
  };

  const NameSet& environment(std::size_t c, Environment env) const {
    switch (env) {
      case Environment::global: return global_;
      case Environment::in_global: return in_global_;
      case Environment::out_global: return out_global_;
      case Environment::colony:
      case Environment::none: break;
    }
    return envs_[c];
  }
  NameSet& environment(std::size_t c, Environment env) {
    return const_cast<NameSet&>(static_cast<const Flow&>(*this).environment(c, env));
  }

  // Inserts `name`; when it is new, wakes the programs that may wait for it.
  bool add(NameSet& set, const std::string& name) {
    if (!set.insert(name)) return false;
    if (wildcard_forms(name) != kWildcardNone) {
      for (std::size_t i = 0; i < programs_.size(); ++i) enqueue(i);
      return true;
    }
    if (auto it = waiting_.find(name); it != waiting_.end()) {
      for (std::size_t i : it->second) enqueue(i);
    }
    for (std::size_t i : wildcard_programs_) enqueue(i);
    return true;
  }
  void add_to_agent(std::size_t c, std::size_t a, const std::string& name) {
    if (!add(agents_[c][a], name)) return;
    for (const auto& input : options_.external_inputs) {
      if (input.agent != model_.colonies[c].agents[a].name.value || !may_denote_same(input.request, name)) continue;
      for (const auto& response : input.responses) add_to_agent(c, a, response);
    }
  }
  void enqueue(std::size_t id) {
    if (queued_[id]) return;
    queued_[id] = true;
    work_.push_back(id);
  }

  const Model& model_;
  const ValidateOptions& options_;
  std::vector<Ref> programs_;
  std::unordered_map<std::string, std::vector<std::size_t>> waiting_;
  std::vector<std::size_t> wildcard_programs_;
  std::deque<std::size_t> work_;
  std::vector<bool> queued_;
  std::vector<std::vector<NameSet>> agents_;  // [colony][agent]
  std::vector<NameSet> envs_;                 // [colony]
  NameSet global_, in_global_, out_global_;
};

void check_impossible_programs(const Model& model, const ValidateOptions& options, Diagnostics& diagnostics) {
  Flow flow(model, options);
  flow.run();
  for (std::size_t c = 0; c < model.colonies.size(); ++c) {
    const auto& agents = model.colonies[c].agents;
    for (std::size_t a = 0; a < agents.size(); ++a) {
      for (const auto& program : agents[a].programs) {
        for (const auto& r : program.rules) {
          if (flow.can_fire(c, a, r)) continue;
          std::string reason = flow.why_not(c, a, r.first);
          if (r.alternative) reason += fmt::format(", and {}", flow.why_not(c, a, *r.alternative));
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
    exempt_.insert(std::string(colony.f()));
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
  if (!colony.elementary) {
    diagnostics.warning("lenient-default-key", colony.name.range,
                        fmt::format("{} does not declare 'e'; Lulu takes 'e = e;'", desc));
  }
  if (!colony.final_object) {
    diagnostics.warning("lenient-default-key", colony.name.range,
                        fmt::format("{} does not declare 'f'; Lulu takes 'f = f;'", desc));
  }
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
        if (item.value == colony.e() || item.value == colony.f()) declared = true;
        for (const auto& a : colony.alphabet->items) declared = declared || may_denote_same(a.value, item.value);
      }
      if (any_alphabet && !declared && reported.insert(item.value).second) {
        diagnostics.warning("object-not-in-alphabet", item.range,
                            fmt::format("object '{}' is not in the alphabet A of any colony", item.value));
      }
    }
  }
  // On a model with errors the analysis would only repeat them in other words.
  if (!diagnostics.has_errors()) check_impossible_programs(model, options, diagnostics);
}

}  // namespace xpmc::model
