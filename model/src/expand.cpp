#include "xpmc/model/expand.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "xpmc/model/wildcard.hpp"

namespace xpmc::model {

std::string_view to_string(WildcardFlavour flavour) noexcept {
  return kWildcardFlavourNames.name(flavour);
}

std::optional<WildcardFlavour> parse_wildcard_flavour(std::string_view text) noexcept {
  if (text == "python") return WildcardFlavour::every_id;
  if (text == "c") return WildcardFlavour::every_other;
  return kWildcardFlavourNames.parse(text);
}

std::vector<std::uint32_t> wildcard_ids(const ExpandOptions& options) {
  std::vector<std::uint32_t> ids;
  for (std::uint32_t id = 0; id < options.robots; ++id) {
    if (options.flavour == WildcardFlavour::every_other && id == options.own_id) continue;
    ids.push_back(id);
  }
  return ids;
}

namespace {

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

// `%id` / `_W_ID` become the own id.
std::string with_own_id(std::string name, const std::string& own) {
  replace_all(name, "%id", own);
  replace_all(name, "_W_ID", "_" + own);
  return name;
}

bool has_all(std::string_view name) {
  return (wildcard_forms(name) & (kWildcardStar | kWildcardWAll)) != 0;
}

// `*` / `_W_ALL` become `id`.
std::string with_all(std::string name, const std::string& id) {
  replace_all(name, "*", id);
  replace_all(name, "_W_ALL", "_" + id);
  return name;
}

std::vector<Name> expand_names(const std::vector<Name>& names, const std::string& own,
                               const std::vector<std::string>& ids) {
  std::vector<Name> out;
  out.reserve(names.size());
  for (const auto& n : names) {
    std::string v = with_own_id(n.value, own);
    if (!has_all(v)) {
      out.push_back(Name{std::move(v), n.range});
      continue;
    }
    for (const auto& id : ids) out.push_back(Name{with_all(v, id), n.range});
  }
  return out;
}

bool program_has_all(const Program& p) {
  for (const auto& r : p.rules) {
    if (has_all(r.first.lhs.value) || has_all(r.first.rhs.value)) return true;
    if (r.alternative && (has_all(r.alternative->lhs.value) || has_all(r.alternative->rhs.value))) return true;
  }
  return false;
}

template <class F>
Program map_names(const Program& p, F&& f) {
  Program out = p;
  for (auto& r : out.rules) {
    for (SimpleRule* s : {&r.first, r.alternative ? &*r.alternative : nullptr}) {
      if (s == nullptr) continue;
      s->lhs.value = f(s->lhs.value);
      s->rhs.value = f(s->rhs.value);
    }
  }
  return out;
}

}  // namespace

namespace {

bool valid_options(const Model& model, const ExpandOptions& options, Diagnostics& diagnostics) {
  if (options.robots == 0 || options.own_id >= options.robots) {
    diagnostics.error("expand-options", model.name.range,
                      fmt::format("robot id {} is not one of the {} robot id{} 0..{}", options.own_id, options.robots,
                                  options.robots == 1 ? "" : "s", options.robots == 0 ? 0 : options.robots - 1));
    return false;
  }
  return true;
}

bool any_wild(const std::vector<Name>& names) {
  return std::any_of(names.begin(), names.end(), [](const Name& n) { return wildcard_forms(n.value) != kWildcardNone; });
}
bool any_wild(const std::optional<Multiset>& set) { return set && any_wild(set->items); }

}  // namespace

bool has_wildcards(const Model& model) {
  if (any_wild(model.global_env) || any_wild(model.in_global_env) || any_wild(model.out_global_env)) return true;
  for (const auto& colony : model.colonies) {
    if ((colony.alphabet && any_wild(colony.alphabet->items)) || any_wild(colony.env)) return true;
    for (const auto& agent : colony.agents) {
      if (any_wild(agent.objects.items)) return true;
      for (const auto& program : agent.programs) {
        for (const auto& r : program.rules) {
          for (const SimpleRule* s : {&r.first, r.alternative ? &*r.alternative : nullptr}) {
            if (s && (wildcard_forms(s->lhs.value) != kWildcardNone || wildcard_forms(s->rhs.value) != kWildcardNone)) {
              return true;
            }
          }
        }
      }
    }
  }
  return false;
}

std::optional<Model> expand(Model&& model, const ExpandOptions& options, Diagnostics& diagnostics) {
  if (!valid_options(model, options, diagnostics)) return std::nullopt;
  if (!has_wildcards(model)) return std::move(model);
  return expand(static_cast<const Model&>(model), options, diagnostics);
}

std::optional<Model> expand(const Model& model, const ExpandOptions& options, Diagnostics& diagnostics) {
  if (!valid_options(model, options, diagnostics)) return std::nullopt;
  const std::string own = std::to_string(options.own_id);
  std::vector<std::string> ids;
  for (std::uint32_t id : wildcard_ids(options)) ids.push_back(std::to_string(id));

  Model out = model;
  auto expand_set = [&](std::optional<Multiset>& set) {
    if (set) set->items = expand_names(set->items, own, ids);
  };
  expand_set(out.global_env);
  expand_set(out.in_global_env);
  expand_set(out.out_global_env);
  for (auto& colony : out.colonies) {
    if (colony.alphabet) colony.alphabet->items = expand_names(colony.alphabet->items, own, ids);
    expand_set(colony.env);
    for (auto& agent : colony.agents) {
      agent.objects.items = expand_names(agent.objects.items, own, ids);
      std::vector<Program> programs;
      programs.reserve(agent.programs.size());
      for (const auto& p : agent.programs) {
        Program mine = map_names(p, [&](const std::string& n) { return with_own_id(n, own); });
        if (!program_has_all(mine)) {
          programs.push_back(std::move(mine));
          continue;
        }
        for (const auto& id : ids) {
          programs.push_back(map_names(mine, [&](const std::string& n) { return with_all(n, id); }));
        }
      }
      agent.programs = std::move(programs);
    }
  }
  return out;
}

}  // namespace xpmc::model
