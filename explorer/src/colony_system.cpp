#include "xpmc/explorer/colony_system.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <fmt/format.h>

#include "xpmc/model/suggest.hpp"

namespace xpmc::explorer {

namespace {

using model::CompiledModel;
using model::EnvId;
using model::ObjectId;

// The names a colony model knows besides its counts (the checker's own and status).
constexpr std::array<std::string_view, 7> kColonyNames{"halted",  "error",   "deadlock", "terminal",
                                                       "running", "initial", "status"};

class AgentCount final : public Term {
 public:
  AgentCount(std::uint32_t first_slot, std::uint32_t capacity, std::vector<bool> match)
      : first_(first_slot), capacity_(capacity), match_(std::move(match)) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override {
    std::int64_t n = 0;
    for (std::uint32_t s = 0; s < capacity_; ++s) n += match_[state[first_ + s]] ? 1 : 0;
    return n;
  }

 private:
  std::uint32_t first_, capacity_;
  std::vector<bool> match_;
};

class WordSum final : public Term {
 public:
  explicit WordSum(std::vector<std::uint32_t> words) : words_(std::move(words)) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override {
    std::int64_t n = 0;
    for (std::uint32_t w : words_) n += state[w];
    return n;
  }

 private:
  std::vector<std::uint32_t> words_;
};

std::string colony_names(const CompiledModel& m, const std::vector<std::uint32_t>& colonies) {
  std::string out;
  for (std::size_t i = 0; i < colonies.size(); ++i) {
    out += fmt::format("{}'{}'", i == 0 ? "" : ", ", m.colonies()[colonies[i]].name);
  }
  return out;
}

}  // namespace

ColonySystem::ColonySystem(const model::CompiledModel& model, model::Mode mode, Injections injections)
    : model_(model), mode_(mode), injections_(std::move(injections)) {
  analyse();
}

// A fixpoint over rules, not programs: a rule "can fire" once its left side
// can be in the agent and (for a swap) its right side in the environment.
// That ignores which rules must fire together, so it over-approximates what
// can be where, which is what a packing domain must do.
void ColonySystem::analyse() {
  const auto& m = model_;
  const std::size_t k = m.objects().size();
  agent_objects_.assign(m.agents().size(), std::vector<bool>(k, false));
  env_objects_.assign(m.environment_count(), std::vector<bool>(k, false));
  env_unbounded_.assign(m.environment_count(), false);
  env_total_.assign(m.environment_count(), 0);
  const auto& init = m.initial().words;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    for (std::uint32_t s = 0; s < agent.capacity; ++s) agent_objects_[a][init[agent.first_slot + s]] = true;
  }
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < k; ++o) {
      const auto count = init[m.env_word(env, o)];
      if (count == 0) continue;
      env_objects_[env][o] = true;
      env_total_[env] += count;
    }
  }
  for (const auto& [a, o] : injections_.agent_objects) agent_objects_[a][o] = true;
  for (const auto& [env, o] : injections_.env_objects) {
    if (o == m.elementary_of(env)) continue;
    env_objects_[env][o] = true;
    env_unbounded_[env] = true;  // arrivals have no bound the model shows
  }
  auto fire = [&](std::uint32_t a, const model::CompiledSimpleRule& rule) {
    bool changed = false;
    auto add = [&](std::vector<bool>& set, ObjectId o) {
      if (!set[o]) {
        set[o] = true;
        changed = true;
      }
    };
    if (!agent_objects_[a][rule.lhs]) return false;
    if (!rule.is_swap()) {
      add(agent_objects_[a], rule.rhs);
      return changed;
    }
    const ObjectId e = m.elementary_of(rule.env);
    if (rule.rhs != e && !env_objects_[rule.env][rule.rhs]) return false;
    add(agent_objects_[a], rule.rhs);
    if (rule.lhs != e) add(env_objects_[rule.env], rule.lhs);
    if (rule.lhs != e && rule.rhs == e && !env_unbounded_[rule.env]) {
      env_unbounded_[rule.env] = true;
      changed = true;
    }
    return changed;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
      const auto& agent = m.agents()[a];
      for (std::uint32_t p = agent.first_program; p < agent.first_program + agent.program_count; ++p) {
        const auto& program = m.programs()[p];
        for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
          const auto& rule = m.rules()[r];
          changed |= fire(a, rule.first);
          if (rule.checking) changed |= fire(a, rule.alternative);
        }
      }
    }
  }
}

std::vector<WordDomain> ColonySystem::domains() const {
  const auto& m = model_;
  std::vector<WordDomain> out(m.word_count());
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    WordDomain d;
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (agent_objects_[a][o]) d.values.push_back(o);
    }
    d.max = d.values.empty() ? 0 : d.values.back();
    for (std::uint32_t s = 0; s < agent.capacity; ++s) out[agent.first_slot + s] = d;
  }
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      WordDomain& d = out[m.env_word(env, o)];
      d.count = true;
      if (!env_objects_[env][o] || o == m.elementary_of(env)) continue;  // always 0
      // Without a rule that swaps an object in against `e`, every swap into
      // this environment takes one object out for the one it puts in, so
      // no count can pass the initial total.
      if (env_unbounded_[env]) {
        d.unbounded_count = true;
      } else {
        d.max = env_total_[env];
      }
    }
  }
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) out[m.halted_word(c)].max = 1;
  out[m.status_word()].max = 1;
  return out;
}

std::vector<std::vector<std::uint32_t>> ColonySystem::initial_states() const { return {model_.initial().words}; }

namespace {
struct StepperSpace final : Workspace {
  StepperSpace(const CompiledModel& model, model::Mode mode) : stepper(model, mode) {
    from.words.resize(model.word_count());
  }
  model::Stepper stepper;
  model::Configuration from;
};
}  // namespace

model::StepStatus ColonySystem::successors(std::span<const std::uint32_t> state, Successors& out) const {
  auto& space = out.workspace<StepperSpace>(this, [&] { return std::make_unique<StepperSpace>(model_, mode_); });
  std::copy(state.begin(), state.end(), space.from.words.begin());
  out.clear(model_.word_count());
  const auto status = space.stepper.enumerate(space.from);
  if (status != model::StepStatus::finished) return status;
  for (const auto& s : space.stepper.successors()) {
    if (out.labels) model::append_label(s.status, s.choice, s.error, out.label_words());
    out.add(s.words, s.probability);
  }
  return status;
}

model::StepLabel ColonySystem::step_label(std::span<const std::uint32_t> label) const {
  std::size_t at = 0;
  auto step = model::read_step_label(label, at, model_.agents().size());
  if (at != label.size()) throw std::invalid_argument("a step label has words past its end");
  return step;
}

std::string ColonySystem::label_text(std::span<const std::uint32_t> label) const {
  const auto step = step_label(label);
  std::string out;
  for (std::size_t a = 0; a < step.choice.size(); ++a) {
    const auto& agent = model_.agents()[a];
    const auto& c = step.choice[a];
    out += fmt::format("{}{}: {}", out.empty() ? "" : ", ", agent.name,
                       c.program < 0 ? std::string("idle") : fmt::format("program {}", c.program + 1));
  }
  if (step.status == model::StepStatus::error) out += " (error)";
  return out;
}

std::string ColonySystem::state_text(std::span<const std::uint32_t> state) const {
  model::Configuration c{{state.begin(), state.end()}};
  return model_.to_text(c);
}

std::string ColonySystem::word_text(std::uint32_t word) const {
  const auto& m = model_;
  if (word == m.status_word()) return "the status";
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) {
    if (word == m.halted_word(c)) return fmt::format("the halted flag of colony {}", m.colonies()[c].name);
  }
  for (const auto& agent : m.agents()) {
    if (word >= agent.first_slot && word < agent.first_slot + agent.capacity) {
      return fmt::format("object {} of agent {}", word - agent.first_slot + 1, agent.name);
    }
  }
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (m.env_word(env, o) != word) continue;
      if (env < m.colonies().size()) {
        return fmt::format("the count of {} in the env of colony {}", m.objects()[o], m.colonies()[env].name);
      }
      return fmt::format("the count of {} in {}", m.objects()[o], m.environment_name(env));
    }
  }
  return fmt::format("word {}", word);
}

std::optional<ColonyAtom> resolve_colony_atom(const model::CompiledModel& m, const Expr& atom,
                                             model::Diagnostics& diagnostics) {
  auto colony_named = [&](std::string_view name) -> std::optional<std::uint32_t> {
    for (std::uint32_t c = 0; c < m.colonies().size(); ++c) {
      if (m.colonies()[c].name == name) return c;
    }
    return std::nullopt;
  };
  auto nearest_colony = [&](std::string_view name) {
    model::NearestName near(name);
    for (const auto& c : m.colonies()) near.consider(c.name);
    return near.did_you_mean();
  };
  if (atom.op == Op::name) {
    const auto dot = atom.text.find('.');
    if (dot != std::string::npos && atom.text.substr(dot + 1) == "halted") {
      if (auto c = colony_named(atom.text.substr(0, dot))) return ColonyAtom{ColonyAtom::Kind::colony_halted, *c, {}};
      diagnostics.error("property-unknown-colony", atom.range,
                        fmt::format("the model has no colony '{}'{}", atom.text.substr(0, dot),
                                    nearest_colony(atom.text.substr(0, dot))));
      return std::nullopt;
    }
    model::NearestName near(atom.text);
    near.consider_all(kColonyNames);
    for (const auto& c : m.colonies()) near.consider(c.name + ".halted");
    diagnostics.error("property-unknown-name", atom.range,
                      fmt::format("unknown name '{}'{}", atom.text,
                                  near.did_you_mean_or("a colony model knows counts such as AGENT[object] and "
                                                       "env[object], the names halted, error, deadlock, terminal, "
                                                       "running and status, and COLONY.halted")));
    return std::nullopt;
  }
  if (atom.op != Op::count) {
    diagnostics.error("property-internal", atom.range, "not an atom");
    return std::nullopt;
  }

  std::vector<bool> match(m.objects().size(), false);
  bool any = false;
  for (ObjectId o = 0; o < m.objects().size(); ++o) {
    match[o] = pattern_matches(atom.pattern, m.objects()[o]);
    any |= match[o];
  }
  if (!any) {
    // an object no rule or multiset of the model mentions is never there:
    // an error, as it is most likely a misspelt one
    diagnostics.error("property-unknown-object", atom.range,
                      fmt::format("no object of the model matches '{}'{}", atom.pattern,
                                  model::did_you_mean(atom.pattern, m.objects())));
    return std::nullopt;
  }

  auto env_count = [&](EnvId env) {
    std::vector<bool> counted = match;
    counted[m.elementary_of(env)] = false;  // never counted in an environment
    return ColonyAtom{ColonyAtom::Kind::environment, env, std::move(counted)};
  };
  const std::string& where = atom.text;
  if (where == "global_env") return env_count(m.global_env());
  if (where == "in_global_env") return env_count(m.in_global_env());
  if (where == "out_global_env") return env_count(m.out_global_env());

  std::optional<std::uint32_t> colony;
  std::string_view local = where;
  if (const auto dot = where.find('.'); dot != std::string::npos) {
    colony = colony_named(where.substr(0, dot));
    if (!colony) {
      diagnostics.error("property-unknown-colony", atom.range,
                        fmt::format("the model has no colony '{}'{}", where.substr(0, dot),
                                    nearest_colony(where.substr(0, dot))));
      return std::nullopt;
    }
    local = std::string_view(where).substr(dot + 1);
  }
  if (local == "env") {
    if (!colony) {
      if (m.colonies().size() != 1) {
        diagnostics.error("property-ambiguous", atom.range,
                          "this swarm has several colonies: say whose env, as COLONY.env[...]");
        return std::nullopt;
      }
      colony = 0;
    }
    return env_count(m.colonies()[*colony].env);
  }
  std::vector<std::uint32_t> agents, owners;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    if (m.agents()[a].name == local && (!colony || m.agents()[a].colony == *colony)) {
      agents.push_back(a);
      owners.push_back(m.agents()[a].colony);
    }
  }
  if (agents.empty()) {
    model::NearestName near(local);
    for (const auto& a : m.agents()) {
      if (!colony || a.colony == *colony) near.consider(a.name);
    }
    near.consider("env");
    if (!colony) near.consider_all(std::array<std::string_view, 3>{"global_env", "in_global_env", "out_global_env"});
    diagnostics.error("property-unknown-agent", atom.range,
                      colony ? fmt::format("colony '{}' has no agent '{}'{}", m.colonies()[*colony].name, local,
                                           near.did_you_mean())
                             : fmt::format("the model has no agent '{}'{} (nor is it env, global_env, "
                                           "in_global_env or out_global_env)",
                                           local, near.did_you_mean()));
    return std::nullopt;
  }
  if (agents.size() > 1) {
    diagnostics.error("property-ambiguous", atom.range,
                      fmt::format("agent '{}' is in colonies {}: say which, as COLONY.{}[...]", local,
                                  colony_names(m, owners), local));
    return std::nullopt;
  }
  return ColonyAtom{ColonyAtom::Kind::agent, agents.front(), std::move(match)};
}

std::unique_ptr<Term> ColonySystem::resolve(const Expr& atom, model::Diagnostics& diagnostics) const {
  const auto& m = model_;
  auto resolved = resolve_colony_atom(m, atom, diagnostics);
  if (!resolved) return nullptr;
  switch (resolved->kind) {
    case ColonyAtom::Kind::colony_halted:
      return std::make_unique<WordSum>(std::vector<std::uint32_t>{m.halted_word(resolved->index)});
    case ColonyAtom::Kind::environment: {
      std::vector<std::uint32_t> words;
      for (ObjectId o = 0; o < m.objects().size(); ++o) {
        if (resolved->objects[o]) words.push_back(m.env_word(resolved->index, o));
      }
      return std::make_unique<WordSum>(std::move(words));
    }
    case ColonyAtom::Kind::agent: {
      const auto& agent = m.agents()[resolved->index];
      return std::make_unique<AgentCount>(agent.first_slot, agent.capacity, std::move(resolved->objects));
    }
  }
  return nullptr;
}

}  // namespace xpmc::explorer
