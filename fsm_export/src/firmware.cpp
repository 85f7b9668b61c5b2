#include "xpmc/fsm_export/firmware.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>
#include <variant>

#include <fmt/format.h>

#define XXH_INLINE_ALL
#include <xxhash.h>

#include "xpmc/model/escape.hpp"
#include "xpmc/model/printer.hpp"

namespace xpmc::fsm_export {

namespace detail {
const std::vector<std::pair<std::string, std::string>>& embedded_runtime_files();
}

namespace {

using model::CompiledModel;
using model::EnvId;
using model::ObjectId;

constexpr std::uint32_t kMaxObjects = 255;
constexpr std::uint32_t kMaxAgents = 254;
constexpr std::uint32_t kMaxCells = 0xfe;  // 0xfe and 0xff mark e and "never there"
constexpr std::uint32_t kMaxPrograms = 255;
constexpr std::uint32_t kMaxSlots = 255;
constexpr std::uint32_t kMaxCapacity = 16;  // an operation's rule number is 4 bits
constexpr std::uint32_t kMaxRules = 65535;
constexpr std::uint32_t kECell = 0xfe;

// The count cells as firmware_layout() sets them, before any check.
FirmwareLayout layout_of(const CompiledModel& m, const kilobot::RobotLoop* loop) {
  FirmwareLayout l;
  for (const auto& a : m.agents()) l.slots += a.capacity;
  std::vector<std::set<ObjectId>> in(m.environment_count());
  // what is there at the start ...
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (m.initial().words[m.env_word(env, o)] != 0) in[env].insert(o);
    }
  }
  // ... what an agent can put there (the left side of a swap rule) ...
  for (const auto& rule : m.rules()) {
    for (const auto* s : {&rule.first, rule.checking ? &rule.alternative : nullptr}) {
      if (s && s->is_swap() && s->lhs != m.elementary_of(s->env)) in[s->env].insert(s->lhs);
    }
  }
  // ... and what messages bring
  if (loop) {
    for (ObjectId o : loop->receivable()) in[m.in_global_env()].insert(o);
  }
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    l.env_first.push_back(static_cast<std::uint32_t>(l.cells.size()));
    for (ObjectId o : in[env]) l.cells.push_back({env, o});
  }
  l.env_first.push_back(static_cast<std::uint32_t>(l.cells.size()));
  if (loop) {
    for (ObjectId o : loop->receivable()) l.receivable.push_back({o, l.cell(m.in_global_env(), o)});
    for (ObjectId o : loop->sendable()) l.sendable.push_back({o, l.cell(m.out_global_env(), o)});
    if (auto end = loop->end_object()) l.end_cell = l.cell(m.out_global_env(), *end);
  }
  return l;
}

using model::escape::c_string;

// A comment line's text: nothing that could end the comment.
std::string comment_safe(std::string_view text) { return model::escape::c_comment(text); }

// How the Kilobot glue answers a request, from the built-in profile's
// input agents (semantics.md section 7, step 2).
std::string_view sensor_of(std::string_view agent, std::string_view request) {
  if (agent == "msg_distance" && request == "d_all") return "XPMC_SENSOR_DISTANCE_ALL";
  if (agent == "msg_distance" && request == "d_next") return "XPMC_SENSOR_DISTANCE_NEXT";
  if (agent == "light_sensor" && request == "l") return "XPMC_SENSOR_LIGHT";
  if (agent == "timer" && request == "t_start") return "XPMC_SENSOR_TIMER_START";
  if (agent == "timer" && request == "T_ON") return "XPMC_SENSOR_TIMER_FIRE";
  return "XPMC_SENSOR_CUSTOM";
}

// Emits a table; C99 has no empty arrays, so an empty one gets a single
// zero entry that no loop reaches.
template <typename Row>
void table(std::string& out, std::string_view type, std::string_view name, const std::vector<Row>& rows,
           std::string_view empty_row) {
  out += fmt::format("const {} {}[] XPMC_FLASH = {{\n", type, name);
  if (rows.empty()) out += fmt::format("    {}  /* none */\n", empty_row);
  for (const auto& row : rows) out += fmt::format("    {},\n", row);
  out += "};\n\n";
}

// --- The plan: what the runtime looks up instead of reading objects ---------
//
// An agent's content (its multiset of objects, sorted) is a number. Per
// program, its checking rules whose first rule is a swap from a real count
// cell are its selectors: on a snapshot, the alternative is selected when
// that cell is empty (semantics.md section 4, mode lulu; a swap of e always
// finds it, a cell that never exists never does, so those selections are
// fixed). Each of the 2^m selections is a variant, with the left sides it
// needs in the agent, the objects it leaves there, and its count
// operations in rule order. Per content, the programs with a variant whose
// left sides the content holds are the candidates, each with every
// variant's resulting content.

constexpr std::uint32_t kMaxContents = 254;  // 0xff: "does not fit"
constexpr std::uint32_t kMaxSelectors = 6;
constexpr std::uint32_t kMaxOpBytes = 65535;
constexpr std::uint32_t kMaxChoiceBytes = 65535;  // 0xffff: "does not fit"

struct Op {
  std::uint32_t rule, need, take, give;  // take, give: a cell or kECell
  bool operator<(const Op& o) const {
    return std::tie(rule, need, take, give) < std::tie(o.rule, o.need, o.take, o.give);
  }
  bool operator==(const Op& o) const = default;
};

struct Variant {
  bool possible = true;  // false: a selected swap takes from a cell that never exists
  std::vector<ObjectId> lhs, rhs;  // sorted
  std::vector<Op> ops;
};

struct ProgramPlan {
  std::vector<std::uint32_t> selector_cells;
  std::vector<Variant> variants;  // 2^selectors, bit j: selector j takes the alternative
};

struct Candidate {
  std::uint32_t program;               // within the agent
  std::vector<std::uint32_t> results;  // per variant: the content after, or kNoContent
};
constexpr std::uint32_t kNoContent = 0xff;

struct AgentPlan {
  std::vector<std::vector<ObjectId>> contents;       // sorted
  std::vector<std::vector<Candidate>> candidates;    // per content, in program order
  std::uint32_t initial = 0;
};

struct Plan {
  std::vector<ProgramPlan> programs;  // CompiledModel order
  std::vector<AgentPlan> agents;
};

// The program's selectors and variants, or why the runtime cannot hold them.
std::variant<ProgramPlan, std::string> program_plan(const CompiledModel& m, const FirmwareLayout& l,
                                                    const model::CompiledProgram& program, std::string_view agent) {
  ProgramPlan plan;
  std::vector<std::uint32_t> selector_rule;
  auto take_of = [&](const model::CompiledSimpleRule& s) {
    return s.rhs == m.elementary_of(s.env) ? kECell : l.cell(s.env, s.rhs);
  };
  for (std::uint32_t r = 0; r < program.rule_count; ++r) {
    const auto& rule = m.rules()[program.first_rule + r];
    if (!rule.checking || !rule.first.is_swap()) continue;
    const std::uint32_t take = take_of(rule.first);
    if (take == kECell || take == FirmwareLayout::kNoCell) continue;
    selector_rule.push_back(r);
    plan.selector_cells.push_back(take);
  }
  if (plan.selector_cells.size() > kMaxSelectors) {
    return fmt::format("agent '{}' has a program with {} checking rules whose first rule swaps with a counted "
                       "object; the runtime handles at most {} per program",
                       agent, plan.selector_cells.size(), kMaxSelectors);
  }
  for (std::uint32_t v = 0; v < (1u << plan.selector_cells.size()); ++v) {
    Variant var;
    std::map<std::uint32_t, std::uint32_t> taken;
    for (std::uint32_t r = 0, j = 0; r < program.rule_count; ++r) {
      const auto& rule = m.rules()[program.first_rule + r];
      bool alternative = false;
      if (j < selector_rule.size() && selector_rule[j] == r) {
        alternative = (v >> j++) & 1;
      } else if (rule.checking && rule.first.is_swap()) {
        alternative = take_of(rule.first) == FirmwareLayout::kNoCell;
      }
      const auto& s = alternative ? rule.alternative : rule.first;
      var.lhs.push_back(s.lhs);
      var.rhs.push_back(s.rhs);
      if (!s.is_swap()) continue;
      const std::uint32_t take = take_of(s);
      const std::uint32_t give = s.lhs == m.elementary_of(s.env) ? kECell : l.cell(s.env, s.lhs);
      // layout_of gives every swap's left side a cell in its environment
      if (give == FirmwareLayout::kNoCell) throw std::logic_error("firmware: a swap gives to a cell the layout lacks");
      if (take == FirmwareLayout::kNoCell) var.possible = false;
      if (take == kECell && give == kECell) continue;
      var.ops.push_back({r, take == kECell ? 1 : ++taken[take], take, give});
    }
    std::sort(var.lhs.begin(), var.lhs.end());
    std::sort(var.rhs.begin(), var.rhs.end());
    plan.variants.push_back(std::move(var));
  }
  return plan;
}

// `content` after `v`, or nothing when v's left sides are not all there.
std::optional<std::vector<ObjectId>> after(const std::vector<ObjectId>& content, const Variant& v) {
  if (!v.possible || !std::includes(content.begin(), content.end(), v.lhs.begin(), v.lhs.end())) return std::nullopt;
  std::vector<ObjectId> rest, out;
  std::set_difference(content.begin(), content.end(), v.lhs.begin(), v.lhs.end(), std::back_inserter(rest));
  std::merge(rest.begin(), rest.end(), v.rhs.begin(), v.rhs.end(), std::back_inserter(out));
  return out;
}

// The contents agent a can reach: from its initial objects, through its
// programs' variants (whatever the environments hold) and the input
// module's answers, as kilobot::RobotLoop gives them. Sound, since the
// environments only decide which variant runs.
std::variant<AgentPlan, std::string> agent_plan(const CompiledModel& m, const kilobot::RobotLoop* loop,
                                                const std::vector<ProgramPlan>& programs, std::uint32_t a) {
  const auto& agent = m.agents()[a];
  std::set<std::vector<ObjectId>> seen;
  std::vector<std::vector<ObjectId>> work;
  auto add = [&](std::vector<ObjectId> c) {
    if (seen.insert(c).second) work.push_back(std::move(c));
  };
  std::vector<ObjectId> initial(m.initial().words.begin() + agent.first_slot,
                                m.initial().words.begin() + agent.first_slot + agent.capacity);
  std::sort(initial.begin(), initial.end());
  add(initial);
  while (!work.empty()) {
    if (seen.size() > kMaxContents) {
      return fmt::format("agent '{}' can hold more than {} different multisets of objects; the runtime numbers an "
                         "agent's contents with a byte",
                         agent.name, kMaxContents);
    }
    std::vector<ObjectId> c = std::move(work.back());
    work.pop_back();
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      for (const auto& v : programs[agent.first_program + p].variants) {
        if (auto next = after(c, v)) add(std::move(*next));
      }
    }
    if (!loop) continue;
    for (const auto& ans : loop->answerables()) {
      if (ans.agent != a || std::find(c.begin(), c.end(), ans.request) == c.end()) continue;
      for (ObjectId response : ans.responses) {
        // every request of the agent that the response answers becomes it
        std::vector<ObjectId> next = c;
        for (const auto& other : loop->answerables()) {
          if (other.agent != a ||
              std::find(other.responses.begin(), other.responses.end(), response) == other.responses.end()) {
            continue;
          }
          std::replace(next.begin(), next.end(), other.request, response);
        }
        std::sort(next.begin(), next.end());
        add(std::move(next));
      }
    }
  }
  AgentPlan plan;
  plan.contents.assign(seen.begin(), seen.end());
  auto number = [&plan](const std::vector<ObjectId>& c) {
    return static_cast<std::uint32_t>(std::lower_bound(plan.contents.begin(), plan.contents.end(), c) -
                                      plan.contents.begin());
  };
  plan.initial = number(initial);
  for (const auto& c : plan.contents) {
    std::vector<Candidate> here;
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      Candidate cand{p, {}};
      bool some = false;
      for (const auto& v : programs[agent.first_program + p].variants) {
        auto next = after(c, v);
        cand.results.push_back(next ? number(*next) : kNoContent);
        some = some || next.has_value();
      }
      if (some) here.push_back(std::move(cand));
    }
    plan.candidates.push_back(std::move(here));
  }
  return plan;
}

std::variant<Plan, std::string> plan_of(const CompiledModel& m, const FirmwareLayout& l,
                                        const kilobot::RobotLoop* loop) {
  Plan plan;
  std::uint32_t a = 0;
  for (std::uint32_t g = 0; g < m.programs().size(); ++g) {
    while (a + 1 < m.agents().size() && g >= m.agents()[a].first_program + m.agents()[a].program_count) ++a;
    auto p = program_plan(m, l, m.programs()[g], m.agents()[a].name);
    if (auto* why = std::get_if<std::string>(&p)) return *why;
    plan.programs.push_back(std::move(std::get<ProgramPlan>(p)));
  }
  for (a = 0; a < m.agents().size(); ++a) {
    auto p = agent_plan(m, loop, plan.programs, a);
    if (auto* why = std::get_if<std::string>(&p)) return *why;
    plan.agents.push_back(std::move(std::get<AgentPlan>(p)));
  }
  return plan;
}

// A variant's check: t, then per cell it takes from (need - 1, cell), with
// need how many it takes there.
std::vector<std::uint32_t> check_bytes(const std::vector<Op>& ops) {
  std::map<std::uint32_t, std::uint32_t> need;
  for (const Op& op : ops) {
    if (op.take != kECell) need[op.take] = std::max(need[op.take], op.need);
  }
  std::vector<std::uint32_t> out{static_cast<std::uint32_t>(need.size())};
  for (const auto& [cell, n] : need) out.insert(out.end(), {n - 1, cell});
  return out;
}

// A variant's operations as xpmc_ops holds them: its check's pairs, t,
// then (where the variant's offset points) n and per operation (rule,
// take, give), take and give a cell or XPMC_E_CELL. Sets *entry to where
// n is.
std::vector<std::uint32_t> op_bytes(const std::vector<Op>& ops, std::uint32_t* entry = nullptr) {
  const auto check = check_bytes(ops);
  std::vector<std::uint32_t> out(check.begin() + 1, check.end());
  out.push_back(check[0]);
  if (entry) *entry = static_cast<std::uint32_t>(out.size());
  out.push_back(static_cast<std::uint32_t>(ops.size()));
  for (const Op& op : ops) out.insert(out.end(), {op.rule, op.take, op.give});
  return out;
}

// The distinct operation lists of the variants that some content can run,
// each once in xpmc_ops, with its offset there.
struct OpLists {
  std::vector<std::vector<Op>> lists;
  std::map<std::vector<Op>, std::uint32_t> offset;
  std::uint32_t bytes = 0;

  OpLists(const CompiledModel& m, const Plan& plan) {
    for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
      for (const auto& here : plan.agents[a].candidates) {
        for (const auto& cand : here) {
          const ProgramPlan& program = plan.programs[m.agents()[a].first_program + cand.program];
          for (std::size_t v = 0; v < program.variants.size(); ++v) {
            if (cand.results[v] == kNoContent) continue;
            const auto& ops = program.variants[v].ops;
            if (offset.count(ops) == 0) {
              std::uint32_t entry = 0;
              const auto size = static_cast<std::uint32_t>(op_bytes(ops, &entry).size());
              offset.emplace(ops, bytes + entry);
              lists.push_back(ops);
              bytes += size;
            }
          }
        }
      }
    }
  }
  std::uint32_t of(const std::vector<Op>& ops) const { return offset.at(ops); }
};

// The bytes of xpmc_choices for one candidate: p, m, the selector cells
// (m = 0: the variant's check instead), then per variant the offset in
// xpmc_choices of the content it leaves (0xffff: it does not fit here) and
// the offset of its operations in xpmc_ops, each 16 bits low byte first.
// `block` gives each of the agent's contents its offset (empty: sizes only).
std::vector<std::uint32_t> choice_bytes(const Candidate& cand, const ProgramPlan& program, const OpLists& lists,
                                        const std::vector<std::uint32_t>& block) {
  std::vector<std::uint32_t> out{cand.program, static_cast<std::uint32_t>(program.selector_cells.size())};
  if (program.selector_cells.empty()) {  // one variant, which fits: its check comes first, inline
    const auto check = check_bytes(program.variants[0].ops);
    out.insert(out.end(), check.begin(), check.end());
  }
  out.insert(out.end(), program.selector_cells.begin(), program.selector_cells.end());
  for (std::size_t v = 0; v < program.variants.size(); ++v) {
    const bool fits = cand.results[v] != kNoContent;
    const std::uint32_t to = !fits ? 0xffff : block.empty() ? 0 : block[cand.results[v]];
    const std::uint32_t at = fits ? lists.of(program.variants[v].ops) : 0;
    out.insert(out.end(), {to & 0xff, to >> 8, at & 0xff, at >> 8});
  }
  return out;
}

// A content's gate: when every candidate has no selector and takes
// something, one cell each of them takes from (the first); if all of them
// are empty, none of the candidates is applicable, which the runtime learns
// from these cells alone. Empty when there is no gate (or it would not pay).
std::vector<std::uint32_t> gate_of(const std::vector<Candidate>& here, const std::vector<ProgramPlan>& programs,
                                   std::uint32_t first_program) {
  std::set<std::uint32_t> cells;
  for (const auto& cand : here) {
    const ProgramPlan& program = programs[first_program + cand.program];
    if (!program.selector_cells.empty()) return {};
    const auto check = check_bytes(program.variants[0].ops);
    if (check[0] == 0) return {};
    cells.insert(check[2]);
  }
  if (here.size() < 2) return {};
  return {cells.begin(), cells.end()};
}

// Where each agent's contents are in xpmc_choices: per content its number
// (a byte), how many candidates, its gate (how many cells, then the
// cells), then the candidates. Sets *bytes to the table's size.
std::vector<std::vector<std::uint32_t>> choice_blocks(const CompiledModel& m, const Plan& plan, const OpLists& lists,
                                                      std::size_t* bytes) {
  std::vector<std::vector<std::uint32_t>> blocks;
  std::size_t at = 0;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    blocks.emplace_back();
    for (const auto& here : plan.agents[a].candidates) {
      blocks.back().push_back(static_cast<std::uint32_t>(std::min<std::size_t>(at, 0xffff)));
      at += 3 + gate_of(here, plan.programs, m.agents()[a].first_program).size();
      for (const auto& cand : here) {
        at += choice_bytes(cand, plan.programs[m.agents()[a].first_program + cand.program], lists, {}).size();
      }
    }
  }
  *bytes = at;
  return blocks;
}

}  // namespace

std::uint32_t FirmwareLayout::cell(EnvId env, ObjectId object) const {
  if (env + 1 >= env_first.size()) return kNoCell;
  const auto begin = cells.begin() + env_first[env];
  const auto end = cells.begin() + env_first[env + 1];
  auto it = std::lower_bound(begin, end, object, [](const Cell& c, ObjectId o) { return c.object < o; });
  if (it == end || it->object != object) return kNoCell;
  return static_cast<std::uint32_t>(it - cells.begin());
}

std::optional<std::string> firmware_unsupported(const CompiledModel& m, const kilobot::RobotLoop* loop) {
  if (m.objects().size() > kMaxObjects) {
    return fmt::format("the model has {} objects; the runtime's ids are bytes (at most {})", m.objects().size(),
                       kMaxObjects);
  }
  if (m.agents().size() > kMaxAgents) {
    return fmt::format("the model has {} agents; the runtime handles at most {}", m.agents().size(), kMaxAgents);
  }
  if (m.colonies().size() > 255) return fmt::format("the model has {} colonies; at most 255", m.colonies().size());
  if (m.rules().size() > kMaxRules) return fmt::format("the model has {} rules; at most {}", m.rules().size(), kMaxRules);
  std::uint32_t slots = 0;
  for (const auto& a : m.agents()) {
    slots += a.capacity;
    if (a.capacity > kMaxCapacity) {
      return fmt::format("agent '{}' has capacity {}; the runtime handles at most {}", a.name, a.capacity,
                         kMaxCapacity);
    }
    if (a.program_count > kMaxPrograms) {
      return fmt::format("agent '{}' has {} programs; the runtime handles at most {} per agent", a.name,
                         a.program_count, kMaxPrograms);
    }
    for (std::uint32_t p = 0; p < a.program_count; ++p) {
      const auto& program = m.programs()[a.first_program + p];
      if (program.rule_count != a.capacity ||
          program.first_rule != m.programs()[a.first_program].first_rule + p * a.capacity) {
        return fmt::format("agent '{}': its programs' rules are not laid out one after another", a.name);
      }
    }
  }
  if (slots > kMaxSlots) {
    return fmt::format("the agents hold {} objects together; the runtime's slot indices are bytes (at most {})", slots,
                       kMaxSlots);
  }
  const FirmwareLayout l = layout_of(m, loop);
  if (l.cells.size() > kMaxCells) {
    return fmt::format("{} (environment, object) pairs can be counted; the runtime's cell indices are bytes (at "
                       "most {})",
                       l.cells.size(), kMaxCells);
  }
  if (m.rules().size() > 0 && std::any_of(m.initial().words.begin(), m.initial().words.end(),
                                          [](std::uint32_t w) { return w > 255; })) {
    return std::string("an initial count is above 255, past the runtime's uint8_t counts");
  }
  if (loop) {
    if (m.colonies().size() != 1) {
      return fmt::format("a robot runs one colony; this model has {}", m.colonies().size());
    }
    const auto& p = loop->profile();
    for (ObjectId o : loop->receivable()) {
      if (o >= p.message_id_limit || o >= 56) {
        return fmt::format("'{}' arrives in messages but its id {} is not below {}: a Kilobot message carries ids "
                           "below 56 (7 payload bytes as a bitmask)",
                           m.objects()[o], o, std::min<std::uint32_t>(p.message_id_limit, 56));
      }
    }
    for (ObjectId o : loop->sendable()) {
      if (o >= p.message_id_limit || o >= 56) {
        return fmt::format("'{}' is sent in messages but its id {} is not below {}: a Kilobot message carries ids "
                           "below 56 (7 payload bytes as a bitmask)",
                           m.objects()[o], o, std::min<std::uint32_t>(p.message_id_limit, 56));
      }
    }
    std::size_t responses = 0;
    for (const auto& a : loop->answerables()) responses += a.responses.size();
    if (responses > 255) return fmt::format("the input module has {} answers; at most 255", responses);
  }
  auto plan = plan_of(m, l, loop);
  if (auto* why = std::get_if<std::string>(&plan)) return *why;
  const Plan& p = std::get<Plan>(plan);
  const OpLists lists(m, p);
  std::size_t bytes = 0;
  choice_blocks(m, p, lists, &bytes);
  if (lists.bytes > kMaxOpBytes) {
    return fmt::format("the count changes would take {} bytes; the runtime's offsets are 16 bits (at most {})",
                       lists.bytes, kMaxOpBytes);
  }
  if (bytes >= kMaxChoiceBytes) {
    return fmt::format("the choice tables would take {} bytes; the runtime's offsets are 16 bits (at most {})", bytes,
                       kMaxChoiceBytes);
  }
  return std::nullopt;
}

FirmwareLayout firmware_layout(const CompiledModel& m, const kilobot::RobotLoop* loop) { return layout_of(m, loop); }

std::uint64_t firmware_model_hash(const model::Model& expanded) {
  const std::string text = model::print(expanded);
  return XXH3_64bits(text.data(), text.size());
}

std::vector<FirmwareFile> firmware_tables(const CompiledModel& m, const kilobot::RobotLoop* loop,
                                          const FirmwareStamp& stamp) {
  if (auto why = firmware_unsupported(m, loop)) throw std::invalid_argument(*why);
  const FirmwareLayout l = layout_of(m, loop);
  std::uint32_t max_capacity = 1;
  for (const auto& a : m.agents()) max_capacity = std::max(max_capacity, a.capacity);
  std::size_t holds = 0, violated = 0, inconclusive = 0;
  for (const auto& v : stamp.properties) {
    holds += v.verdict == "holds";
    violated += v.verdict == "violated";
    inconclusive += v.verdict == "inconclusive";
  }

  // The stamp, as comment lines and as text on the robot: the lines hold
  // the exact text (a file name with a newline is one line).
  std::vector<std::string> lines{
      stamp.xpmc_version,
      fmt::format("model: {} ({}), XXH3-64 {:016x}", stamp.source, m.source().name.value, stamp.model_hash)};
  if (!stamp.expansion.empty()) lines.push_back(stamp.expansion);
  lines.push_back(stamp.verified
                      ? fmt::format("verified: all {} properties hold", stamp.properties.size())
                      : fmt::format("UNVERIFIED: exported with --unverified ({} hold, {} violated, {} inconclusive)",
                                    holds, violated, inconclusive));
  for (const auto& v : stamp.properties) {
    lines.push_back(v.run.empty() ? fmt::format("  {}: {}", v.name, v.verdict)
                                  : fmt::format("  {}: {} ({})", v.name, v.verdict, v.run));
  }
  std::string stamp_lines, comment;
  for (const auto& line : lines) {
    stamp_lines += line + "\n";
    comment += " * " + comment_safe(line) + "\n";
  }

  const Plan plan = std::get<Plan>(plan_of(m, l, loop));
  std::uint32_t contents = 0;
  for (const auto& a : plan.agents) contents += static_cast<std::uint32_t>(a.contents.size());

  // The choice stream and the operation lists (list 0: no operations).
  const OpLists lists(m, plan);
  std::size_t choice_size = 0;
  const auto blocks = choice_blocks(m, plan, lists, &choice_size);
  std::vector<std::string> choice_rows, content_choices, initial_choices;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    const AgentPlan& ap = plan.agents[a];
    initial_choices.push_back(fmt::format("{} /* {} #{} */", blocks[a][ap.initial], agent.name, ap.initial));
    for (std::size_t k = 0; k < ap.contents.size(); ++k) {
      content_choices.push_back(fmt::format("{} /* {} #{} */", blocks[a][k], agent.name, k));
      const auto gate = gate_of(ap.candidates[k], plan.programs, agent.first_program);
      std::string gate_text = std::to_string(gate.size());
      for (auto cell : gate) gate_text += fmt::format(", {}", cell);
      choice_rows.push_back(fmt::format("{}, {}, {}, /* @{}: {} #{}, {} programs{} */", k, ap.candidates[k].size(),
                                        gate_text, blocks[a][k], agent.name, k, ap.candidates[k].size(),
                                        gate.empty() ? "" : ", gated"));
      for (const auto& cand : ap.candidates[k]) {
        const auto& program = m.programs()[agent.first_program + cand.program];
        const auto bytes = choice_bytes(cand, plan.programs[agent.first_program + cand.program], lists, blocks[a]);
        std::string row;
        for (auto b : bytes) row += fmt::format("{}{}", row.empty() ? "" : ", ", b);
        const std::string text =
            program.source ? comment_safe(model::print(*program.source)) : fmt::format("program {}", cand.program);
        choice_rows.push_back(fmt::format("{}, /* {} #{}: {} */", row, agent.name, k, text));
      }
    }
  }
  std::vector<std::string> op_rows;
  for (const auto& list : lists.lists) {
    std::string row;
    for (auto b : op_bytes(list)) row += fmt::format("{}, ", b == kECell ? std::string("XPMC_E_CELL") : std::to_string(b));
    std::string what;
    for (const Op& op : list) {
      what += fmt::format("{}rule {}:", what.empty() ? "" : "; ", op.rule);
      if (op.take != kECell) what += fmt::format(" take {}", m.objects()[l.cells[op.take].object]);
      if (op.give != kECell) what += fmt::format(" give {}", m.objects()[l.cells[op.give].object]);
    }
    op_rows.push_back(fmt::format("{}/* @{}: {} */", row, lists.of(list), what.empty() ? "nothing" : what));
  }

  // --- xpmc_model.h
  std::string h = "/* Generated by xpmc export firmware: do not edit (docs/firmware.md).\n" + comment + " */\n";
  h += "#ifndef XPMC_MODEL_H\n#define XPMC_MODEL_H\n\n";
  auto def = [&h](std::string_view name, auto value, std::string_view what) {
    h += fmt::format("#define {:<24} {}u /* {} */\n", name, value, what);
  };
  const auto cells = static_cast<std::uint32_t>(l.cells.size());
  def("XPMC_OBJECTS", m.objects().size(), "objects (ids 0 .. XPMC_OBJECTS - 1)");
  def("XPMC_COLONIES", m.colonies().size(), "colonies");
  def("XPMC_AGENTS", m.agents().size(), "agents");
  def("XPMC_RULES", m.rules().size(), "rules of all programs");
  def("XPMC_CONTENTS", contents, "agents' contents, all agents together");
  def("XPMC_OP_LISTS", lists.lists.size(), "distinct lists of count changes");
  h += fmt::format("#define {:<24} {} /* offsets into xpmc_choices */\n", "XPMC_CHOICE_INDEX_T",
                   choice_size > 255 ? "uint16_t" : "uint8_t");
  def("XPMC_SLOTS", l.slots, "objects the agents hold");
  def("XPMC_CELLS", cells, "environment counts kept");
  def("XPMC_CELLS_ALLOC", std::max<std::uint32_t>(cells, 1), "");
  def("XPMC_MAX_CAPACITY", max_capacity, "the largest capacity n");
  def("XPMC_ENVS", m.environment_count(), "environments: colonies', then global, IN, OUT");
  def("XPMC_GLOBAL_ENV", m.global_env(), "");
  def("XPMC_IN_ENV", m.in_global_env(), "");
  def("XPMC_OUT_ENV", m.out_global_env(), "");
  def("XPMC_OUT_FIRST_CELL", l.env_first[m.out_global_env()], "out_global_env's cells are the last ones");
  h += fmt::format("#define {:<24} {} /* is there a robot loop (receive, answer, tick) */\n", "XPMC_ROBOT",
                   loop ? 1 : 0);
  def("XPMC_RECEIVABLE", l.receivable.size(), "objects messages bring");
  def("XPMC_SENDABLE", l.sendable.size(), "objects END sends");
  h += fmt::format("#define {:<24} 0x{:02x}u /* END's cell in out_global_env (0xff: none) */\n", "XPMC_END_CELL",
                   l.end_cell);
  const auto answerables = loop ? loop->answerables().size() : 0;
  def("XPMC_ANSWERABLE", answerables, "requests the input module answers");
  std::int32_t motion_agent = loop ? loop->motion_agent() : -1;
  std::int32_t led_agent = loop ? loop->led_agent() : -1;
  h += fmt::format("#define {:<24} 0x{:02x}u /* the motion agent (0xff: none) */\n", "XPMC_MOTION_AGENT",
                   motion_agent < 0 ? 0xff : motion_agent);
  h += fmt::format("#define {:<24} 0x{:02x}u /* the LED agent (0xff: none) */\n", "XPMC_LED_AGENT",
                   led_agent < 0 ? 0xff : led_agent);
  def("XPMC_ROBOTS", stamp.robots, "robot ids 0 .. XPMC_ROBOTS - 1 (wildcard expansion)");
  def("XPMC_ROBOT_ID", stamp.robot_id, "this robot's own id");
  def("XPMC_MESSAGE_ID_LIMIT", loop ? std::min<std::uint32_t>(loop->profile().message_id_limit, 56) : 56,
      "objects with smaller ids travel in messages");
  def("XPMC_VERIFIED", stamp.verified ? 1 : 0, "1: every property held when exported");
  def("XPMC_CHANGED_ONLY", loop && loop->profile().delivery == kilobot::Delivery::changed_only ? 1 : 0,
      "1: a neighbour's repeated message adds nothing (the CRC filter)");
  bool custom = false;
  if (loop) {
    for (const auto& a : loop->answerables()) {
      custom = custom || sensor_of(m.agents()[a.agent].name, m.objects()[a.request]) == "XPMC_SENSOR_CUSTOM";
    }
  }
  def("XPMC_HAS_CUSTOM_SENSOR", custom ? 1 : 0, "1: the glue needs xpmc_custom_answer()");
  h += "\n/* object ids */\n";
  for (ObjectId o = 0; o < m.objects().size(); ++o) {
    h += fmt::format("#define XPMC_OBJ_{} {}u\n", m.objects()[o], o);
  }
  h += "\n/* agent ids (xpmc_agents); in a swarm, with their colony's name */\n";
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    h += m.colonies().size() == 1
             ? fmt::format("#define XPMC_AGENT_{} {}u\n", agent.name, a)
             : fmt::format("#define XPMC_AGENT_{}_{} {}u\n", m.colonies()[agent.colony].name, agent.name, a);
  }
  // The robot's answers, by meaning, for the glue (0xff: the colony does not know the object).
  if (loop) {
    auto id_of = [&m](const std::string& name) -> std::uint32_t {
      auto o = m.find_object(name);
      return o ? *o : 0xffu;
    };
    h += "\n/* the input module's answers the glue gives (0xff: the colony does not know it) */\n";
    for (const auto& [macro, name] : std::vector<std::pair<std::string, std::string>>{{"XPMC_ANSWER_S_ALL", "S_all"},
                                                                                     {"XPMC_ANSWER_B_ALL", "B_all"},
                                                                                     {"XPMC_ANSWER_LIGHT_SMALL", "l_S"},
                                                                                     {"XPMC_ANSWER_LIGHT_BIG", "l_B"},
                                                                                     {"XPMC_ANSWER_TIMER_ON", "T_ON"},
                                                                                     {"XPMC_ANSWER_TIMER_FIRED", "T_I"}}) {
      h += fmt::format("#define {:<24} 0x{:02x}u\n", macro, id_of(name));
    }
  }
  h += "\n#endif /* XPMC_MODEL_H */\n";

  // --- xpmc_model.c
  std::string c = "/* Generated by xpmc export firmware: do not edit (docs/firmware.md).\n" + comment + " */\n";
  c += "#include \"xpmc_runtime.h\"\n\n";
  std::vector<std::string> rows;
  {
    std::vector<std::string> agent_rows, content_rows;
    std::uint32_t first = 0;
    for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
      const auto& agent = m.agents()[a];
      const AgentPlan& ap = plan.agents[a];
      agent_rows.push_back(fmt::format("{{{}, {}, {}, {}}} /* {} */", first, ap.contents.size(), agent.first_slot,
                                       agent.capacity, agent.name));
      first += static_cast<std::uint32_t>(ap.contents.size());
      for (std::size_t k = 0; k < ap.contents.size(); ++k) {
        std::string bytes, names;
        for (ObjectId o : ap.contents[k]) {
          bytes += fmt::format("{}{}", bytes.empty() ? "" : ", ", o);
          names += (names.empty() ? "" : " ") + m.objects()[o];
        }
        // every content XPMC_MAX_CAPACITY bytes long, so that agents of colonies with another n share the table
        for (std::size_t pad = ap.contents[k].size(); pad < max_capacity; ++pad) bytes += ", 0";
        content_rows.push_back(fmt::format("{} /* {} #{}: {} */", bytes, agent.name, k, names));
      }
    }
    table(c, "xpmc_agent_t", "xpmc_agents", agent_rows, "{0, 0, 0, 0}");
    table(c, "uint8_t", "xpmc_contents", content_rows, "0");
    table(c, "XPMC_CHOICE_INDEX_T", "xpmc_content_choices", content_choices, "0");
    c += "const uint8_t xpmc_choices[] XPMC_FLASH = {\n";
    if (choice_rows.empty()) c += "    0  /* none */\n";
    for (const auto& row : choice_rows) c += "    " + row + "\n";
    c += "};\n\n";
    c += "const uint8_t xpmc_ops[] XPMC_FLASH = {\n";
    if (op_rows.empty()) c += "    0  /* none */\n";
    for (const auto& row : op_rows) c += "    " + row + "\n";
    c += "};\n\n";
    table(c, "XPMC_CHOICE_INDEX_T", "xpmc_initial_choices", initial_choices, "0");
  }
  rows.clear();
  for (const auto& col : m.colonies()) {
    rows.push_back(fmt::format("{{{}, {}}} /* {} */", col.first_agent, col.agent_count, col.name));
  }
  table(c, "xpmc_colony_t", "xpmc_colonies", rows, "{0, 0}");
  std::vector<std::string> counts, objects, envs;
  for (const auto& cell : l.cells) {
    counts.push_back(fmt::format("{} /* {}: {} */", m.initial().words[m.env_word(cell.env, cell.object)],
                                 m.environment_name(cell.env), m.objects()[cell.object]));
    objects.push_back(std::to_string(cell.object));
    envs.push_back(std::to_string(cell.env));
  }
  table(c, "uint8_t", "xpmc_initial_counts", counts, "0");
  table(c, "uint8_t", "xpmc_cell_object", objects, "0");
  table(c, "uint8_t", "xpmc_cell_env", envs, "0");
  rows.clear();
  for (const auto& t : l.receivable) rows.push_back(fmt::format("{{{}, {}}} /* {} */", t.object, t.cell, m.objects()[t.object]));
  table(c, "xpmc_travel_t", "xpmc_receivable", rows, "{0, 0}");
  rows.clear();
  for (const auto& t : l.sendable) rows.push_back(fmt::format("{{{}, {}}} /* {} */", t.object, t.cell, m.objects()[t.object]));
  table(c, "xpmc_travel_t", "xpmc_sendable", rows, "{0, 0}");
  rows.clear();
  std::vector<std::string> responses;
  if (loop) {
    for (const auto& a : loop->answerables()) {
      const std::string& agent = m.agents()[a.agent].name;
      rows.push_back(fmt::format("{{{}, {}, {}, {}, {}}} /* {}: {} */", a.agent, a.request, responses.size(),
                                 a.responses.size(), sensor_of(agent, m.objects()[a.request]), agent,
                                 m.objects()[a.request]));
      for (ObjectId o : a.responses) responses.push_back(fmt::format("{} /* {} */", o, m.objects()[o]));
    }
  }
  table(c, "xpmc_answerable_t", "xpmc_answerables", rows, "{0, 0, 0, 0, 0}");
  table(c, "uint8_t", "xpmc_responses", responses, "0");
  // The output module per content of the output agent: its objects in
  // order, the last one that means something winning (kilobot::RobotLoop).
  auto meanings = [&](std::int32_t agent, const auto& objects, std::string_view name) {
    std::vector<std::string> out;
    if (agent >= 0) {
      const AgentPlan& ap = plan.agents[static_cast<std::uint32_t>(agent)];
      for (std::size_t k = 0; k < ap.contents.size(); ++k) {
        std::string row = fmt::format("0xff /* #{}: none */", k);
        for (ObjectId o : ap.contents[k]) {
          for (const auto& [object, what] : objects) {
            if (object == o) {
              row = fmt::format("{} /* #{}: {}, {} */", static_cast<int>(what), k, m.objects()[o],
                                kilobot::to_string(what));
            }
          }
        }
        out.push_back(std::move(row));
      }
    }
    table(c, "uint8_t", name, out, "0xff");
  };
  const std::vector<std::pair<ObjectId, kilobot::Motion>> no_motion;
  const std::vector<std::pair<ObjectId, kilobot::Colour>> no_colour;
  meanings(motion_agent, loop ? loop->motion_objects() : no_motion, "xpmc_motion_of");
  meanings(led_agent, loop ? loop->led_objects() : no_colour, "xpmc_led_of");
  // d_next's answers by robot id: S_<id> for a close neighbour, B_<id> for a far one.
  for (const char* prefix : {"S_", "B_"}) {
    rows.clear();
    for (std::uint32_t id = 0; id < stamp.robots; ++id) {
      auto o = m.find_object(fmt::format("{}{}", prefix, id));
      rows.push_back(o ? fmt::format("{} /* {}{} */", *o, prefix, id) : std::string("0xffu"));
    }
    table(c, "uint8_t", prefix[0] == 'S' ? "xpmc_next_close" : "xpmc_next_far", rows, "0xffu");
  }
  // The stamp, readable on the robot.
  c += "const xpmc_stamp_t xpmc_stamp XPMC_FLASH = {\n";
  c += "    {";
  for (int i = 7; i >= 0; --i) c += fmt::format("0x{:02x}{}", (stamp.model_hash >> (8 * i)) & 0xff, i ? ", " : "");
  c += fmt::format("}}, /* model hash, XXH3-64, most significant byte first */\n    {}, {}, {}, {}, {}\n}};\n\n",
                   stamp.verified ? 1 : 0, stamp.properties.size(), holds, violated, inconclusive);
  c += "const char xpmc_stamp_text[] XPMC_FLASH =\n    " + c_string(stamp_lines) + ";\n";
  return {{"xpmc_model.h", std::move(h)}, {"xpmc_model.c", std::move(c)}};
}

std::string firmware_makefile(const std::string& source) {
  // The source path goes into a comment line: a newline or another control
  // character would end it, so they are written as \xNN.
  std::string named;
  for (const char ch : source) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      named += fmt::format("\\x{:02x}", u);
    } else {
      named += ch;
    }
  }
  return fmt::format(R"(# Generated by xpmc export firmware from {}: do not edit (docs/firmware.md).
#
#   make KILOLIB=/path/to/kilolib    the robot's firmware, xpmc.hex (kilolib built with make)
#   make tables                      the runtime and the tables alone (no kilolib needed)
#   make size                        what the runtime and the tables take on the robot (flash, RAM)
KILOLIB ?= ../kilolib
MCU ?= atmega328p
F_CPU ?= 8000000
CC = avr-gcc
CFLAGS = -std=c99 -mmcu=$(MCU) -DF_CPU=$(F_CPU) -Os -Wall -Werror -ffunction-sections -fdata-sections

all: xpmc.hex

xpmc.elf: xpmc_kilobot.c xpmc_runtime.c xpmc_model.c xpmc_runtime.h xpmc_model.h
	$(CC) $(CFLAGS) -I$(KILOLIB) -o $@ xpmc_kilobot.c xpmc_runtime.c xpmc_model.c $(KILOLIB)/build/kilolib.a -Wl,--gc-sections

xpmc.hex: xpmc.elf
	avr-objcopy -O ihex -R .eeprom $< $@

tables: xpmc_runtime.o xpmc_model.o

%.o: %.c xpmc_runtime.h xpmc_model.h
	$(CC) $(CFLAGS) -c -o $@ $<

# The glue against the declarations in kilolib/ (a check that it builds).
glue: xpmc_kilobot.c xpmc_runtime.h xpmc_model.h
	$(CC) $(CFLAGS) -Ikilolib -c -o xpmc_kilobot.o xpmc_kilobot.c

# A probe that calls every runtime entry point, linked with --gc-sections,
# less an empty program (the C start-up): flash is .text + .data, RAM is
# .data + .bss (the robot's state and the step's scratch included).
xpmc_probe.elf: xpmc_size_probe.c xpmc_runtime.c xpmc_model.c xpmc_runtime.h xpmc_model.h
	$(CC) $(CFLAGS) -Wl,--gc-sections -o $@ xpmc_size_probe.c xpmc_runtime.c xpmc_model.c

xpmc_empty.elf: xpmc_size_probe.c
	$(CC) $(CFLAGS) -Wl,--gc-sections -DXPMC_PROBE_EMPTY -o $@ xpmc_size_probe.c

size: xpmc_probe.elf xpmc_empty.elf
	@avr-size -A xpmc_probe.elf xpmc_empty.elf | awk 'BEGIN {{ e = 0 }} /^xpmc_empty.elf/ {{ e = 1 }} \
	  $$1 == ".text" || $$1 == ".data" || $$1 == ".bss" {{ s[e, $$1] = $$2 }} \
	  END {{ printf "runtime + tables: %d bytes of flash, %d bytes of RAM ($(MCU), avr-gcc -Os)\n", \
	    s[0, ".text"] + s[0, ".data"] - s[1, ".text"] - s[1, ".data"], \
	    s[0, ".data"] + s[0, ".bss"] - s[1, ".data"] - s[1, ".bss"] }}'

clean:
	rm -f *.o *.elf xpmc.hex

.PHONY: all tables glue size clean
)",
                     named);
}

const std::vector<FirmwareFile>& firmware_runtime() {
  static const std::vector<FirmwareFile> files = [] {
    std::vector<FirmwareFile> out;
    for (const auto& [name, text] : detail::embedded_runtime_files()) out.push_back({name, text});
    return out;
  }();
  return files;
}

}  // namespace xpmc::fsm_export
