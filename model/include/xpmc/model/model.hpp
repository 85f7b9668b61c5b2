// The structure of a P colony or P swarm as written in a Lulu file: objects,
// multisets, rules, programs, agents, colonies, swarms. Every part remembers
// where it was written; equality compares content only, never positions.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/source.hpp"

namespace xpmc::model {

/// A value and where it was written. Two Located values are equal when
/// their values are, wherever they were written.
template <class T>
struct Located {
  T value{};
  SourceRange range{};
  friend bool operator==(const Located& a, const Located& b) { return a.value == b.value; }
};

using Name = Located<std::string>;

/// An ordered list of names (the alphabet `A`, the agent order `B`, the
/// colony order `C`), compared in order.
struct NameList {
  std::vector<Name> items;
  SourceRange range;  // the braces
  bool contains(std::string_view name) const;
  friend bool operator==(const NameList& a, const NameList& b) { return a.items == b.items; }
};

/// A multiset of objects, kept as written (one entry per occurrence);
/// compared by counts, so `{a, b, a}` equals `{a, a, b}`.
struct Multiset {
  std::vector<Name> items;
  SourceRange range;  // the braces
  std::map<std::string, std::uint32_t> counts() const;
  std::uint32_t size() const noexcept { return static_cast<std::uint32_t>(items.size()); }
  friend bool operator==(const Multiset& a, const Multiset& b) { return a.counts() == b.counts(); }
};

enum class RuleKind : std::uint8_t { evolution, communication, exteroceptive, in_exteroceptive, out_exteroceptive };

/// The environment a rule exchanges objects with.
enum class Environment : std::uint8_t { none, colony, global, in_global, out_global };

/// One row per rule kind: the single table from which the parser, the
/// printer and the messages take operator spellings and names.
struct RuleKindInfo {
  RuleKind kind;
  std::string_view op;    // as written in Lulu
  std::string_view name;  // as named in messages and JSON
  Environment environment;
};
inline constexpr std::array<RuleKindInfo, 5> kRuleKinds{{
    {RuleKind::evolution, "->", "evolution", Environment::none},
    {RuleKind::communication, "<->", "communication", Environment::colony},
    {RuleKind::exteroceptive, "<=>", "exteroceptive", Environment::global},
    {RuleKind::in_exteroceptive, "<I=>", "in_exteroceptive", Environment::in_global},
    {RuleKind::out_exteroceptive, "<=O>", "out_exteroceptive", Environment::out_global},
}};
const RuleKindInfo& info(RuleKind kind) noexcept;
std::string_view to_string(Environment environment) noexcept;

/// `lhs op rhs`.
struct SimpleRule {
  RuleKind kind = RuleKind::evolution;
  Name lhs;
  Name rhs;
  SourceRange range;
  bool is_swap() const noexcept { return kind != RuleKind::evolution; }
  friend bool operator==(const SimpleRule& a, const SimpleRule& b) {
    return a.kind == b.kind && a.lhs == b.lhs && a.rhs == b.rhs;
  }
};

/// A simple rule, or a checking rule `first / alternative`.
struct Rule {
  SimpleRule first;
  std::optional<SimpleRule> alternative;
  SourceRange range;
  bool is_checking() const noexcept { return alternative.has_value(); }
  friend bool operator==(const Rule& a, const Rule& b) {
    return a.first == b.first && a.alternative == b.alternative;
  }
};

struct Program {
  std::vector<Rule> rules;
  SourceRange range;  // from '<' to '>'
  friend bool operator==(const Program& a, const Program& b) { return a.rules == b.rules; }
};

struct Agent {
  Name name;
  Multiset objects;
  std::vector<Program> programs;
  SourceRange range;  // the whole definition
  friend bool operator==(const Agent& a, const Agent& b) {
    return a.name == b.name && a.objects == b.objects && a.programs == b.programs;
  }
};

/// A P colony. Keys are optional because a file may omit them; validation
/// says which omissions are errors.
struct Colony {
  Name name;
  std::optional<NameList> alphabet;  // A
  std::optional<Name> elementary;    // e
  std::optional<Name> final_object;  // f
  std::optional<Located<std::uint32_t>> capacity;  // n
  std::optional<Multiset> env;
  std::optional<NameList> agent_names;  // B
  std::vector<Agent> agents;            // in definition order
  SourceRange range;

  const Agent* find_agent(std::string_view agent) const;
  /// `e` and `f` as declared, or Lulu's defaults "e" and "f" when undeclared.
  std::string_view e() const { return elementary ? std::string_view(elementary->value) : std::string_view("e"); }
  std::string_view f() const { return final_object ? std::string_view(final_object->value) : std::string_view("f"); }

  friend bool operator==(const Colony& a, const Colony& b) {
    // e and f compare as Lulu reads them: undeclared means 'e' and 'f'.
    return a.name == b.name && a.alphabet == b.alphabet && a.e() == b.e() && a.f() == b.f() &&
           a.capacity == b.capacity && a.env == b.env &&
           a.agent_names == b.agent_names && a.agents == b.agents;
  }
};

enum class ModelKind : std::uint8_t { colony, swarm };

/// What a Lulu file defines: a single colony (`pi = {...}`) or a P swarm
/// (`pswarm = {...}`). A single colony is held as a swarm of one colony with
/// no global environments, so every engine sees one shape.
struct Model {
  ModelKind kind = ModelKind::colony;
  Name name;  // the top-level name ("pi", "pswarm", ...)
  std::optional<Multiset> global_env;
  std::optional<Multiset> in_global_env;
  std::optional<Multiset> out_global_env;
  std::optional<NameList> colony_names;  // C (swarms only)
  std::vector<Colony> colonies;          // in definition order

  const Colony* find_colony(std::string_view colony) const;

  friend bool operator==(const Model& a, const Model& b) {
    return a.kind == b.kind && a.name == b.name && a.global_env == b.global_env &&
           a.in_global_env == b.in_global_env && a.out_global_env == b.out_global_env &&
           a.colony_names == b.colony_names && a.colonies == b.colonies;
  }
};

}  // namespace xpmc::model
