#include "xpmc/model/compiled.hpp"

#include <algorithm>
#include <unordered_map>

#include <fmt/format.h>

#include "list_order.hpp"
#include "xpmc/model/wildcard.hpp"

namespace xpmc::model {

std::string_view to_string(Mode mode) noexcept { return kModeNames.name(mode); }

std::optional<Mode> parse_mode(std::string_view text) noexcept { return kModeNames.parse(text); }

std::optional<CompiledModel> CompiledModel::compile(const Model& model, Diagnostics& diagnostics) {
  CompiledModel m;
  m.source_ = &model;
  m.kind_ = model.kind;
  std::unordered_map<std::string, ObjectId> ids;
  auto intern = [&](const std::string& name) {
    auto [it, inserted] = ids.emplace(name, static_cast<ObjectId>(m.objects_.size()));
    if (inserted) m.objects_.push_back(name);
    return it->second;
  };
  const std::size_t errors_before = diagnostics.error_count();
  auto reject_wildcard = [&](const Name& n) {
    if (wildcard_forms(n.value) != kWildcardNone) {
      diagnostics.error("unexpanded-wildcard", n.range,
                        fmt::format("'{}' still has a wildcard: expand the model first", n.value));
    }
  };

  const auto colonies = model.kind == ModelKind::swarm ? detail::in_list_order(model.colonies, model.colony_names, false)
                                                       : std::vector<const Colony*>{&model.colonies.front()};
  m.env_count_ = static_cast<std::uint32_t>(colonies.size()) + 3;
  const EnvId global = m.env_count_ - 3;
  m.env_e_.assign(m.env_count_, 0);
  intern("e");
  for (EnvId g = global; g < m.env_count_; ++g) m.env_e_[g] = intern("e");

  std::uint32_t slot = 0;
  for (std::uint32_t c = 0; c < colonies.size(); ++c) {
    const Colony& colony = *colonies[c];
    CompiledColony cc;
    cc.name = colony.name.value;
    cc.env = c;
    cc.e = intern(std::string(colony.e()));
    m.env_e_[c] = cc.e;
    cc.first_agent = static_cast<std::uint32_t>(m.agents_.size());
    const std::uint32_t n = colony.capacity ? colony.capacity->value : 0;
    if (n > kMaxCompiledCapacity) {
      diagnostics.error("capacity-range", colony.capacity->range,
                        fmt::format("capacity n = {} is above {}, the most the step engine runs", n,
                                    kMaxCompiledCapacity));
    }
    for (const Agent* agent : detail::in_list_order(colony.agents, colony.agent_names, false)) {
      CompiledAgent ca;
      ca.name = agent->name.value;
      ca.colony = c;
      ca.capacity = n;
      ca.first_slot = slot;
      if (agent->objects.size() != n) {
        diagnostics.error("capacity-mismatch", agent->objects.range,
                          fmt::format("agent '{}' holds {} objects but n is {}", ca.name, agent->objects.size(), n));
      }
      slot += n;
      for (const auto& item : agent->objects.items) {
        reject_wildcard(item);
        intern(item.value);
      }
      ca.first_program = static_cast<std::uint32_t>(m.programs_.size());
      for (const auto& program : agent->programs) {
        if (program.rules.size() != n) {
          diagnostics.error("capacity-mismatch", program.range,
                            fmt::format("this program of agent '{}' has {} rules but n is {}", ca.name,
                                        program.rules.size(), n));
        }
        CompiledProgram cp;
        cp.first_rule = static_cast<std::uint32_t>(m.rules_.size());
        cp.rule_count = static_cast<std::uint32_t>(program.rules.size());
        cp.source = &program;
        for (const auto& rule : program.rules) {
          CompiledRule cr;
          cr.source = &rule;
          cr.checking = rule.is_checking();
          for (auto [from, to] : {std::pair{&rule.first, &cr.first},
                                  std::pair{rule.alternative ? &*rule.alternative : nullptr, &cr.alternative}}) {
            if (from == nullptr) continue;
            reject_wildcard(from->lhs);
            reject_wildcard(from->rhs);
            to->kind = from->kind;
            to->lhs = intern(from->lhs.value);
            to->rhs = intern(from->rhs.value);
            switch (info(from->kind).environment) {
              case Environment::none:
              case Environment::colony: to->env = c; break;
              case Environment::global: to->env = global; break;
              case Environment::in_global: to->env = global + 1; break;
              case Environment::out_global: to->env = global + 2; break;
            }
          }
          m.rules_.push_back(cr);
        }
        m.programs_.push_back(cp);
      }
      ca.program_count = static_cast<std::uint32_t>(m.programs_.size()) - ca.first_program;
      m.agents_.push_back(std::move(ca));
    }
    cc.agent_count = static_cast<std::uint32_t>(m.agents_.size()) - cc.first_agent;
    m.colonies_.push_back(std::move(cc));
  }
  auto intern_set = [&](const std::optional<Multiset>& set) {
    if (!set) return;
    for (const auto& item : set->items) {
      reject_wildcard(item);
      intern(item.value);
    }
  };
  for (const Colony* colony : colonies) intern_set(colony->env);
  intern_set(model.global_env);
  intern_set(model.in_global_env);
  intern_set(model.out_global_env);
  if (diagnostics.error_count() != errors_before) return std::nullopt;

  const auto k = static_cast<std::uint32_t>(m.objects_.size());
  m.env_base_ = slot;
  m.halted_base_ = m.env_base_ + m.env_count_ * k;
  m.word_count_ = m.halted_base_ + static_cast<std::uint32_t>(m.colonies_.size()) + 1;

  Configuration& init = m.initial_;
  init.words.assign(m.word_count_, 0);
  for (std::uint32_t c = 0; c < colonies.size(); ++c) {
    std::uint32_t a = m.colonies_[c].first_agent;
    for (const Agent* agent : detail::in_list_order(colonies[c]->agents, colonies[c]->agent_names, false)) {
      std::vector<ObjectId> objects;
      for (const auto& item : agent->objects.items) objects.push_back(ids.at(item.value));
      std::sort(objects.begin(), objects.end());
      std::copy(objects.begin(), objects.end(), init.words.begin() + m.agents_[a].first_slot);
      ++a;
    }
  }
  auto fill = [&](EnvId env, const std::optional<Multiset>& set) {
    if (!set) return;
    for (const auto& item : set->items) {
      const ObjectId o = ids.at(item.value);
      if (o != m.env_e_[env]) ++init.words[m.env_word(env, o)];
    }
  };
  for (std::uint32_t c = 0; c < colonies.size(); ++c) fill(c, colonies[c]->env);
  fill(global, model.global_env);
  fill(global + 1, model.in_global_env);
  fill(global + 2, model.out_global_env);
  return m;
}

std::optional<ObjectId> CompiledModel::find_object(std::string_view name) const {
  auto it = std::find(objects_.begin(), objects_.end(), name);
  if (it == objects_.end()) return std::nullopt;
  return static_cast<ObjectId>(it - objects_.begin());
}

std::string_view CompiledModel::environment_name(EnvId env) const {
  if (env < colonies_.size()) return "env";
  if (env == global_env()) return "global_env";
  if (env == in_global_env()) return "in_global_env";
  return "out_global_env";
}

std::string CompiledModel::to_text(const Configuration& c) const {
  auto env_text = [&](EnvId env) {
    std::string out;
    for (ObjectId o = 0; o < objects_.size(); ++o) {
      const std::uint32_t count = c.words[env_word(env, o)];
      if (count == 0) continue;
      if (!out.empty()) out += ' ';
      out += objects_[o];
      if (count != 1) out += fmt::format("*{}", count);
    }
    return out;
  };
  std::string out;
  for (std::uint32_t ci = 0; ci < colonies_.size(); ++ci) {
    const auto& colony = colonies_[ci];
    if (ci != 0) out += ' ';
    out += colony.name + '{';
    for (std::uint32_t a = colony.first_agent; a < colony.first_agent + colony.agent_count; ++a) {
      out += agents_[a].name + ':';
      for (std::uint32_t s = 0; s < agents_[a].capacity; ++s) out += ' ' + objects_[c.words[agents_[a].first_slot + s]];
      out += " | ";
    }
    out += "env: " + env_text(colony.env) + '}';
    if (c.words[halted_word(ci)] != 0) out += "(halted)";
  }
  if (kind_ == ModelKind::swarm) {
    for (EnvId g = global_env(); g < env_count_; ++g) {
      out += fmt::format(" {}{{{}}}", environment_name(g), env_text(g));
    }
  }
  if (c.words[status_word()] == static_cast<std::uint32_t>(RunStatus::error)) out += " !error";
  return out;
}

void encode(const Configuration& c, std::string& out) {
  out.clear();
  for (std::uint32_t w : c.words) {
    do {
      const auto byte = static_cast<unsigned char>(w & 0x7f);
      w >>= 7;
      out.push_back(static_cast<char>(w != 0 ? byte | 0x80 : byte));
    } while (w != 0);
  }
}

bool decode(std::string_view bytes, std::uint32_t words, Configuration& out) {
  out.words.assign(words, 0);
  std::size_t i = 0;
  for (std::uint32_t k = 0; k < words; ++k) {
    std::uint64_t value = 0;
    for (unsigned shift = 0;; shift += 7) {
      if (i >= bytes.size() || shift > 28) return false;
      const auto byte = static_cast<unsigned char>(bytes[i++]);
      value |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if ((byte & 0x80) == 0) break;
    }
    if (value > 0xffffffffu) return false;
    out.words[k] = static_cast<std::uint32_t>(value);
  }
  return i == bytes.size();
}

}  // namespace xpmc::model
