// A model ready to run: wildcards expanded, objects interned as dense ids,
// agents in the order of B and colonies in the order of C, rules as plain
// index records. Every engine (simulator, explorer, SMT encoder, exported
// firmware) starts from this one form.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/names.hpp"

namespace xpmc::model {

using ObjectId = std::uint32_t;

/// The largest capacity n a compiled model may have: a choice records which
/// rules of a program took their alternative as bits of one 64-bit word.
inline constexpr std::uint32_t kMaxCompiledCapacity = 64;

/// The two readings of applicability and of a step (semantics.md section 4).
enum class Mode : std::uint8_t { lulu, formal };
inline constexpr NameTable<Mode, 2> kModeNames{{{{Mode::lulu, "lulu", "as the Lulu simulators and firmware"},
                                                  {Mode::formal, "formal", "maximal parallelism, docs/semantics.md"}}}};
std::string_view to_string(Mode mode) noexcept;
std::optional<Mode> parse_mode(std::string_view text) noexcept;

/// An environment of the configuration: a colony's env, or one of the
/// swarm's global, IN and OUT environments.
using EnvId = std::uint32_t;

struct CompiledSimpleRule {
  RuleKind kind = RuleKind::evolution;
  ObjectId lhs = 0;
  ObjectId rhs = 0;
  EnvId env = 0;  // for swap rules: the environment exchanged with
  bool is_swap() const noexcept { return kind != RuleKind::evolution; }
};

struct CompiledRule {
  CompiledSimpleRule first;
  CompiledSimpleRule alternative;
  bool checking = false;
  const Rule* source = nullptr;
};

struct CompiledProgram {
  std::uint32_t first_rule = 0;  // into CompiledModel::rules
  std::uint32_t rule_count = 0;
  const Program* source = nullptr;
};

struct CompiledAgent {
  std::string name;
  std::uint32_t colony = 0;
  std::uint32_t first_program = 0;  // into CompiledModel::programs
  std::uint32_t program_count = 0;
  std::uint32_t first_slot = 0;     // its objects in Configuration::words
  std::uint32_t capacity = 0;
};

struct CompiledColony {
  std::string name;
  std::uint32_t first_agent = 0;  // into CompiledModel::agents, in B order
  std::uint32_t agent_count = 0;
  EnvId env = 0;
  ObjectId e = 0;
};

/// A configuration (semantics.md section 5): the objects of every agent (as
/// `capacity` object ids, sorted), the count of every object in every
/// environment (`e` never counted there), one halted flag per colony, and
/// the status. Plain words, so it compares, hashes and copies cheaply.
struct Configuration {
  std::vector<std::uint32_t> words;
  friend bool operator==(const Configuration&, const Configuration&) = default;
};

enum class RunStatus : std::uint32_t { running = 0, error = 1 };

class CompiledModel {
 public:
  /// Compiles a model that has no wildcard left (see expand.hpp) and passed
  /// validation. Reports what cannot be compiled (a wildcard, an agent or
  /// program whose size differs from n, n above kMaxCompiledCapacity) into
  /// `diagnostics` and returns nothing then. The compiled model refers to
  /// `model`, which must outlive it.
  static std::optional<CompiledModel> compile(const Model& model, Diagnostics& diagnostics);

  const Model& source() const noexcept { return *source_; }
  ModelKind kind() const noexcept { return kind_; }

  const std::vector<std::string>& objects() const noexcept { return objects_; }
  std::optional<ObjectId> find_object(std::string_view name) const;
  const std::vector<CompiledColony>& colonies() const noexcept { return colonies_; }
  const std::vector<CompiledAgent>& agents() const noexcept { return agents_; }
  const std::vector<CompiledProgram>& programs() const noexcept { return programs_; }
  const std::vector<CompiledRule>& rules() const noexcept { return rules_; }
  std::uint32_t environment_count() const noexcept { return env_count_; }
  std::string_view environment_name(EnvId env) const;
  EnvId global_env() const noexcept { return env_count_ - 3; }
  EnvId in_global_env() const noexcept { return env_count_ - 2; }
  EnvId out_global_env() const noexcept { return env_count_ - 1; }
  /// The object never counted in `env` (the colony's `e`; "e" for the
  /// global environments, as Lulu has it).
  ObjectId elementary_of(EnvId env) const noexcept { return env_e_[env]; }

  // Layout of Configuration::words.
  std::uint32_t word_count() const noexcept { return word_count_; }
  std::uint32_t env_word(EnvId env, ObjectId object) const noexcept {
    return env_base_ + env * static_cast<std::uint32_t>(objects_.size()) + object;
  }
  std::uint32_t halted_word(std::uint32_t colony) const noexcept { return halted_base_ + colony; }
  std::uint32_t status_word() const noexcept { return word_count_ - 1; }

  const Configuration& initial() const noexcept { return initial_; }

  /// Stable, human-readable text of a configuration, e.g.
  /// `pi{AG_1: e f | env: f*3 l_p}`; a swarm adds `global_env: ...` etc.,
  /// halted colonies are marked `(halted)` and an error state ends `!error`.
  std::string to_text(const Configuration& c) const;

 private:
  CompiledModel() = default;
  const Model* source_ = nullptr;
  ModelKind kind_ = ModelKind::colony;
  std::vector<std::string> objects_;
  std::vector<CompiledColony> colonies_;
  std::vector<CompiledAgent> agents_;
  std::vector<CompiledProgram> programs_;
  std::vector<CompiledRule> rules_;
  std::vector<ObjectId> env_e_;
  std::uint32_t env_count_ = 0;
  std::uint32_t env_base_ = 0;
  std::uint32_t halted_base_ = 0;
  std::uint32_t word_count_ = 0;
  Configuration initial_;
};

/// The canonical binary encoding of a configuration: every word as an
/// unsigned LEB128 varint, in layout order. Equal configurations of one
/// compiled model have equal encodings; later engines hash these bytes.
void encode(const Configuration& c, std::string& out);
/// The inverse of encode(); false when `bytes` is not `words` varints.
bool decode(std::string_view bytes, std::uint32_t words, Configuration& out);

}  // namespace xpmc::model
