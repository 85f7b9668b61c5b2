#include "xpmc/model/validate.hpp"

#include <algorithm>
#include <deque>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "xpmc/model/stop.hpp"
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

// The names that may be present somewhere: exact names and the shapes of
// names (wildcard_shape) in hash sets, so that asking costs the same
// whatever the set holds.
class NameSet {
 public:
  bool insert(const std::string& name) {
    if (!exact_.insert(name).second) return false;
    std::string sh = wildcard_shape(name);
    if (wildcard_forms(name) != kWildcardNone) wild_shapes_.insert(sh);
    shapes_.insert(std::move(sh));
    return true;
  }
  bool may_contain(const std::string& name) const {
    if (exact_.contains(name)) return true;
    if (wild_shapes_.empty() && wildcard_forms(name) == kWildcardNone) return false;
    const std::string sh = wildcard_shape(name);
    // a wildcard of the set may denote it, or it (a wildcard) may denote a name of the set
    return wild_shapes_.contains(sh) || (wildcard_forms(name) != kWildcardNone && shapes_.contains(sh));
  }

 private:
  std::unordered_set<std::string> exact_;
  std::unordered_set<std::string> shapes_, wild_shapes_;
};

// Over-approximates, by a worklist fixpoint, which objects can ever be in
// each agent and environment, then warns about programs with a rule that can
// never fire. Names are interned first; a program waits for the names its
// rules need where they need them (a rule's left side in its agent, a swap's
// right side in its environment) and is re-examined only when such a name,
// or a wildcard of the same shape, arrives there. So each arrival wakes only
// the programs that wait for it, and the analysis stays near-linear in the
// size of the model (a million agents in seconds: bench/README.md).
class Flow {
 public:
  Flow(const Model& model, const ValidateOptions& options) : model_(model), stop_(options.stop) {
    std::uint32_t sets = 0;
    for (const auto& colony : model.colonies) {
      agent_base_.push_back(sets);
      sets += static_cast<std::uint32_t>(colony.agents.size());
    }
    env_base_ = sets;
    sets += static_cast<std::uint32_t>(model.colonies.size());
    global_ = sets++;
    in_global_ = sets++;
    out_global_ = sets++;
    // every name, interned, and the rules as ids
    for (const auto& input : options.external_inputs) {
      Input in{input.agent, intern(input.request), {}};
      for (const auto& response : input.responses) in.responses.push_back(intern(response));
      inputs_.push_back(std::move(in));
    }
    for (std::size_t i = 0; i < inputs_.size(); ++i) inputs_by_agent_[inputs_[i].agent].push_back(i);
    for (std::size_t c = 0; c < model.colonies.size(); ++c) {
      const auto& agents = model.colonies[c].agents;
      for (std::size_t a = 0; a < agents.size(); ++a) {
        stop_.poll();
        for (const auto& program : agents[a].programs) {
          programs_.push_back(ProgramIds{agent_set(c, a), static_cast<std::uint32_t>(rules_.size()),
                                         static_cast<std::uint32_t>(program.rules.size()), c, a, &program});
          for (const auto& rule : program.rules) {
            RuleIds r{ids_of(c, rule.first), {}, rule.alternative.has_value()};
            if (rule.alternative) r.alternative = ids_of(c, *rule.alternative);
            rules_.push_back(r);
          }
        }
      }
    }
    // (the multisets' names too, so that whether there are wildcards at all
    // is known before the programs start waiting)
    for (const auto* ms : {&model.global_env, &model.in_global_env, &model.out_global_env}) intern_all(*ms);
    for (const auto& colony : model.colonies) {
      intern(std::string(colony.e()));
      intern_all(colony.env);
      for (const auto& agent : colony.agents) {
        for (const auto& item : agent.objects.items) intern(item.value);
      }
    }
    intern("e");
    // what each program waits for
    for (std::uint32_t id = 0; id < programs_.size(); ++id) {
      const ProgramIds& p = programs_[id];
      for (std::uint32_t r = p.first_rule; r < p.first_rule + p.rule_count; ++r) {
        watch(p.agent_set, rules_[r].first.lhs, id);
        if (rules_[r].first.swap) watch(rules_[r].first.env, rules_[r].first.rhs, id);
        if (!rules_[r].checking) continue;
        watch(p.agent_set, rules_[r].alternative.lhs, id);
        if (rules_[r].alternative.swap) watch(rules_[r].alternative.env, rules_[r].alternative.rhs, id);
      }
    }
    for (auto* w : {&by_name_, &by_wild_shape_, &by_exact_shape_}) std::sort(w->begin(), w->end());
    queued_.assign(programs_.size(), true);
    for (std::uint32_t i = 0; i < programs_.size(); ++i) work_.push_back(i);
    present_.reserve(4 * programs_.size() + 16);
    auto seed = [&](std::uint32_t set, const std::optional<Multiset>& ms, std::string_view e) {
      add(set, intern(std::string(e)));
      if (ms) {
        for (const auto& item : ms->items) add(set, intern(item.value));
      }
    };
    seed(global_, model.global_env, "e");
    seed(out_global_, model.out_global_env, "e");
    for (std::size_t c = 0; c < model.colonies.size(); ++c) {
      const auto& colony = model.colonies[c];
      seed(env_base_ + static_cast<std::uint32_t>(c), colony.env, colony.e());
      for (std::size_t a = 0; a < colony.agents.size(); ++a) {
        stop_.poll();
        for (const auto& item : colony.agents[a].objects.items) add_to_agent(c, a, intern(item.value));
      }
    }
  }

  void run() {
    while (!work_.empty()) {
      stop_.poll();
      const std::uint32_t id = work_.front();
      work_.pop_front();
      queued_[id] = false;
      const ProgramIds& p = programs_[id];
      if (first_impossible(id)) continue;
      for (std::uint32_t r = p.first_rule; r < p.first_rule + p.rule_count; ++r) {
        for (const SimpleIds* s : {&rules_[r].first, rules_[r].checking ? &rules_[r].alternative : nullptr}) {
          if (s == nullptr || !can_fire(p.agent_set, *s)) continue;
          add_to_agent(p.colony, p.agent, s->rhs);
          if (s->swap) add(s->env, s->lhs);
        }
      }
    }
  }

  std::size_t program_count() const noexcept { return programs_.size(); }
  /// The first rule of program `id` (in the order of the model's colonies,
  /// agents and programs) that can never fire, if any.
  std::optional<std::uint32_t> first_impossible(std::uint32_t id) const {
    const ProgramIds& p = programs_[id];
    for (std::uint32_t r = 0; r < p.rule_count; ++r) {
      const RuleIds& rule = rules_[p.first_rule + r];
      if (can_fire(p.agent_set, rule.first) || (rule.checking && can_fire(p.agent_set, rule.alternative))) continue;
      return r;
    }
    return std::nullopt;
  }
  /// Why a rule can never fire, and where it is.
  std::string why_not(std::uint32_t id, std::uint32_t rule) const {
    const ProgramIds& p = programs_[id];
    const Rule& source = p.program->rules[rule];
    const RuleIds& ids = rules_[p.first_rule + rule];
    std::string reason = why_not(p, ids.first, source.first);
    if (source.alternative) reason += fmt::format(", and {}", why_not(p, ids.alternative, *source.alternative));
    return reason;
  }
  const Rule& rule(std::uint32_t id, std::uint32_t rule) const { return programs_[id].program->rules[rule]; }
  const Agent& agent(std::uint32_t id) const {
    return model_.colonies[programs_[id].colony].agents[programs_[id].agent];
  }

 private:
  struct SimpleIds {
    std::uint32_t lhs = 0, rhs = 0;
    std::uint32_t env = 0;  // the set a swap exchanges with
    bool swap = false;
  };
  struct RuleIds {
    SimpleIds first, alternative;
    bool checking = false;
  };
  struct ProgramIds {
    std::uint32_t agent_set, first_rule, rule_count;
    std::size_t colony, agent;
    const Program* program;
  };
  struct Interned {
    std::uint32_t shape;
    bool wild;
  };
  struct Input {
    std::string agent;
    std::uint32_t request;
    std::vector<std::uint32_t> responses;
  };
  using Key = std::uint64_t;  // (set, name) or (set, shape)
  using Waiting = std::vector<std::pair<Key, std::uint32_t>>;  // sorted: the programs waiting for a key
  static Key key(std::uint32_t set, std::uint32_t x) { return Key{set} << 32 | x; }

  std::uint32_t intern(const std::string& name) {
    const auto [it, inserted] = ids_.try_emplace(name, static_cast<std::uint32_t>(names_.size()));
    if (inserted) {
      const bool wild = wildcard_forms(name) != kWildcardNone;
      // a name's shape matters only where wildcards are: a model without
      // any (every expanded one) keeps none
      std::uint32_t shape = 0;
      if (wild) {
        any_wild_ = true;
        for (std::uint32_t earlier = 0; earlier < names_.size(); ++earlier) names_[earlier].shape = shape_of(earlier);
      }
      if (any_wild_) shape = shape_id(name);
      names_.push_back(Interned{shape, wild});
      spelled_.push_back(&it->first);
    }
    return it->second;
  }
  void intern_all(const std::optional<Multiset>& ms) {
    if (!ms) return;
    for (const auto& item : ms->items) intern(item.value);
  }
  std::uint32_t shape_id(const std::string& name) {
    const auto [sh, fresh] = shape_ids_.try_emplace(wildcard_shape(name), static_cast<std::uint32_t>(shape_ids_.size()));
    return sh->second;
  }
  std::uint32_t shape_of(std::uint32_t name) { return shape_id(*spelled_[name]); }
  SimpleIds ids_of(std::size_t c, const SimpleRule& r) {
    return SimpleIds{intern(r.lhs.value), intern(r.rhs.value), environment(c, info(r.kind).environment), r.is_swap()};
  }

  std::uint32_t agent_set(std::size_t c, std::size_t a) const {
    return agent_base_[c] + static_cast<std::uint32_t>(a);
  }
  std::uint32_t environment(std::size_t c, Environment env) const {
    switch (env) {
      case Environment::global: return global_;
      case Environment::in_global: return in_global_;
      case Environment::out_global: return out_global_;
      case Environment::colony:
      case Environment::none: break;
    }
    return env_base_ + static_cast<std::uint32_t>(c);
  }

  bool can_fire(std::uint32_t agent_set, const SimpleIds& r) const {
    return may_contain(agent_set, r.lhs) && (!r.swap || may_contain(r.env, r.rhs));
  }
  std::string why_not(const ProgramIds& p, const SimpleIds& ids, const SimpleRule& r) const {
    if (!may_contain(p.agent_set, ids.lhs)) {
      return fmt::format("agent '{}' can never hold '{}'", model_.colonies[p.colony].agents[p.agent].name.value,
                         r.lhs.value);
    }
    return fmt::format("'{}' can never be in {}", r.rhs.value, to_string(info(r.kind).environment));
  }

  // The semantics of may_denote_same over interned names: the same name, or
  // the same shape where either one is a wildcard.
  bool may_contain(std::uint32_t set, std::uint32_t name) const {
    if (set == in_global_) return true;  // messages from other robots may bring anything
    if (present_.contains(key(set, name))) return true;
    if (!any_wild_) return false;
    const Interned& n = names_[name];
    if (wild_shapes_.contains(key(set, n.shape))) return true;
    return n.wild && shapes_.contains(key(set, n.shape));
  }

  void watch(std::uint32_t set, std::uint32_t name, std::uint32_t program) {
    if (set == in_global_) return;  // anything may be there from the start: no news to wait for
    const Interned& n = names_[name];
    if (n.wild) {
      by_wild_shape_.emplace_back(key(set, n.shape), program);
      return;
    }
    by_name_.emplace_back(key(set, name), program);
    if (any_wild_) by_exact_shape_.emplace_back(key(set, n.shape), program);
  }
  void wake(const Waiting& waiting, Key k) {
    auto it = std::lower_bound(waiting.begin(), waiting.end(), std::pair<Key, std::uint32_t>(k, 0));
    for (; it != waiting.end() && it->first == k; ++it) {
      stop_.poll();  // once per program looked at: the polls count the analysis' work
      if (queued_[it->second]) continue;
      queued_[it->second] = true;
      work_.push_back(it->second);
    }
  }

  // Inserts `name` into `set`; when it is new there, wakes the programs that
  // wait for it (or for a name of its shape that it may denote).
  bool add(std::uint32_t set, std::uint32_t name) {
    if (!present_.insert(key(set, name)).second) return false;
    wake(by_name_, key(set, name));
    if (!any_wild_) return true;
    const Interned& n = names_[name];
    shapes_.insert(key(set, n.shape));
    if (n.wild) wild_shapes_.insert(key(set, n.shape));
    wake(by_wild_shape_, key(set, n.shape));
    if (n.wild) wake(by_exact_shape_, key(set, n.shape));
    return true;
  }
  // And the input module's responses to a request it may now hold.
  void add_to_agent(std::size_t c, std::size_t a, std::uint32_t name) {
    if (!add(agent_set(c, a), name)) return;
    if (inputs_.empty()) return;
    const auto inputs = inputs_by_agent_.find(model_.colonies[c].agents[a].name.value);
    if (inputs == inputs_by_agent_.end()) return;
    for (std::size_t i : inputs->second) {
      const Input& input = inputs_[i];
      const bool same = input.request == name ||
                        (any_wild_ && (names_[input.request].wild || names_[name].wild) &&
                         names_[input.request].shape == names_[name].shape);
      if (!same) continue;
      for (std::uint32_t response : input.responses) add_to_agent(c, a, response);
    }
  }

  const Model& model_;
  StopPoll stop_;
  std::unordered_map<std::string, std::uint32_t> ids_, shape_ids_;
  std::vector<Interned> names_;
  std::vector<const std::string*> spelled_;  // per name id, its text (keys of ids_)
  bool any_wild_ = false;
  std::vector<Input> inputs_;
  std::unordered_map<std::string_view, std::vector<std::size_t>> inputs_by_agent_;
  std::vector<std::uint32_t> agent_base_;  // per colony, the set of its first agent
  std::uint32_t env_base_ = 0, global_ = 0, in_global_ = 0, out_global_ = 0;
  std::vector<ProgramIds> programs_;
  std::vector<RuleIds> rules_;
  Waiting by_name_, by_wild_shape_, by_exact_shape_;
  std::deque<std::uint32_t> work_;
  std::vector<bool> queued_;
  std::unordered_set<Key> present_, shapes_, wild_shapes_;
};

void check_impossible_programs(const Model& model, const ValidateOptions& options, Diagnostics& diagnostics) {
  Flow flow(model, options);
  flow.run();
  for (std::uint32_t id = 0; id < flow.program_count(); ++id) {
    const auto rule = flow.first_impossible(id);
    if (!rule) continue;
    diagnostics.warning("impossible-program", flow.rule(id, *rule).range,
                        fmt::format("this program of agent '{}' can never run: {}", flow.agent(id).name.value,
                                    flow.why_not(id, *rule)));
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

void validate_colony(const Model& model, const Colony& colony, Diagnostics& diagnostics, StopPoll& stop) {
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
    stop.poll();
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
  StopPoll stop(options.stop, 256);
  for (const auto& colony : model.colonies) validate_colony(model, colony, diagnostics, stop);
  // Global environments: an object no colony declares is worth a warning.
  NameSet declared;
  bool any_alphabet = false;
  for (const auto& colony : model.colonies) {
    if (!colony.alphabet) continue;
    any_alphabet = true;
    declared.insert(std::string(colony.e()));
    declared.insert(std::string(colony.f()));
    for (const auto& a : colony.alphabet->items) declared.insert(a.value);
  }
  for (const auto* env : {&model.global_env, &model.in_global_env, &model.out_global_env}) {
    if (!*env || !any_alphabet) continue;
    std::unordered_set<std::string> reported;
    for (const auto& item : (*env)->items) {
      if (item.value == "e" || declared.may_contain(item.value)) continue;
      if (reported.insert(item.value).second) {
        diagnostics.warning("object-not-in-alphabet", item.range,
                            fmt::format("object '{}' is not in the alphabet A of any colony", item.value));
      }
    }
  }
  // On a model with errors the analysis would only repeat them in other words.
  if (!diagnostics.has_errors()) check_impossible_programs(model, options, diagnostics);
}

}  // namespace xpmc::model
