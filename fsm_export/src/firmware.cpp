#include "xpmc/fsm_export/firmware.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#define XXH_INLINE_ALL
#include <xxhash.h>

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
constexpr std::uint32_t kMaxCapacity = 16;  // a choice's alternatives are a uint16_t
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

std::string c_string(std::string_view text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n\"\n    \"";
    } else if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) >= 0x7f) {
      out += fmt::format("\\{:03o}", static_cast<unsigned char>(ch));
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

// A comment line's text: nothing that could end the comment.
std::string comment_safe(std::string text) {
  for (std::size_t i = 0; (i = text.find("*/", i)) != std::string::npos;) text.replace(i, 2, "* /");
  return text;
}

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

// How many distinct rules the programs have (as the tables store them).
std::size_t distinct_rules(const CompiledModel& m) {
  std::set<std::tuple<int, ObjectId, ObjectId, EnvId, bool, int, ObjectId, ObjectId, EnvId>> seen;
  for (const auto& r : m.rules()) {
    const auto& a = r.alternative;
    seen.insert({static_cast<int>(r.first.is_swap()), r.first.lhs, r.first.rhs, r.first.is_swap() ? r.first.env : 0,
                 r.checking, r.checking ? static_cast<int>(a.is_swap()) : 0, r.checking ? a.lhs : 0,
                 r.checking ? a.rhs : 0, r.checking && a.is_swap() ? a.env : 0});
  }
  return seen.size();
}

struct PrefilterTables {
  std::vector<std::uint8_t> agent_bits;     // agents x objects: the object's bit for the agent, or 0xff
  std::vector<std::uint32_t> program_need;  // per program (CompiledModel order): the bits it needs
  std::uint32_t bits = 0;                   // the most bits one agent uses
  std::vector<std::uint32_t> tracked_cells; // the cells whose presence is a bit (at most 32)
  std::vector<std::uint32_t> program_cells; // per program: the bits of the cells it takes from
};

PrefilterTables prefilter_of(const CompiledModel& m, const FirmwareLayout& layout) {
  PrefilterTables t;
  t.program_cells.assign(m.programs().size(), 0);
  for (std::uint32_t p = 0; p < m.programs().size(); ++p) {
    const auto& program = m.programs()[p];
    for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
      const auto& rule = m.rules()[r];
      if (rule.checking || !rule.first.is_swap() || rule.first.rhs == m.elementary_of(rule.first.env)) continue;
      const std::uint32_t cell = layout.cell(rule.first.env, rule.first.rhs);
      if (cell == FirmwareLayout::kNoCell) continue;  // never there: the full check says so
      auto it = std::find(t.tracked_cells.begin(), t.tracked_cells.end(), cell);
      if (it == t.tracked_cells.end()) {
        if (t.tracked_cells.size() == 32) continue;
        t.tracked_cells.push_back(cell);
        it = t.tracked_cells.end() - 1;
      }
      t.program_cells[p] |= std::uint32_t{1} << (it - t.tracked_cells.begin());
    }
  }
  const std::size_t objects = m.objects().size();
  t.agent_bits.assign(m.agents().size() * objects, 0xff);
  t.program_need.assign(m.programs().size(), 0);
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    std::uint32_t used = 0;
    for (std::uint32_t p = agent.first_program; p < agent.first_program + agent.program_count; ++p) {
      const auto& program = m.programs()[p];
      for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
        const auto& rule = m.rules()[r];
        if (rule.checking) continue;  // either side may do
        std::uint8_t& bit = t.agent_bits[a * objects + rule.first.lhs];
        if (bit == 0xff && used < 32) bit = static_cast<std::uint8_t>(used++);
        if (bit != 0xff) t.program_need[p] |= std::uint32_t{1} << bit;
      }
    }
    t.bits = std::max(t.bits, used);
  }
  return t;
}

// The contents an agent can have, over-approximated by the agent alone:
// from its initial objects, every program whose selected rules' left sides
// are in the agent (whatever the environments hold) and every answer of the
// input module. Every content a run reaches is among them, so a content
// not found at run time never happens; the runtime falls back to checking
// every program then all the same. Per content, the programs whose left
// sides it holds for some selection of their checking rules: the only ones
// that can be applicable there.
struct ContentIndex {
  std::vector<std::vector<ObjectId>> contents;         // sorted; empty: not indexed (too many)
  std::vector<std::vector<std::uint32_t>> candidates;  // per content: programs of the agent, in order
};


// The selections a program's rules can take on some snapshot (a checking
// rule's alternative only when its first rule is a swap), each with the
// agent's objects it ends with, when the left sides are in `content`.
void selections(const CompiledModel& m, const model::CompiledProgram& program, const std::vector<ObjectId>& content,
                const std::function<void(std::vector<ObjectId>)>& emit) {
  const std::uint32_t n = program.rule_count;
  std::vector<int> choice(n, 0);
  for (;;) {
    // the selected left sides, with multiplicity, fit the agent (the
    // aggregate check), then the rules replace them one by one
    std::vector<ObjectId> lhs, have = content;
    for (std::uint32_t r = 0; r < n; ++r) {
      const auto& rule = m.rules()[program.first_rule + r];
      lhs.push_back((choice[r] ? rule.alternative : rule.first).lhs);
    }
    std::sort(lhs.begin(), lhs.end());
    std::sort(have.begin(), have.end());
    bool ok = std::includes(have.begin(), have.end(), lhs.begin(), lhs.end());
    std::vector<ObjectId> after = content;
    for (std::uint32_t r = 0; r < n && ok; ++r) {
      const auto& rule = m.rules()[program.first_rule + r];
      const auto& s = choice[r] ? rule.alternative : rule.first;
      auto slot = std::find(after.begin(), after.end(), s.lhs);
      if (slot == after.end()) {
        ok = false;
      } else {
        *slot = s.rhs;
      }
    }
    if (ok) {
      std::sort(after.begin(), after.end());
      emit(std::move(after));
    }
    std::uint32_t r = 0;
    for (; r < n; ++r) {
      const auto& rule = m.rules()[program.first_rule + r];
      if (!rule.checking || !rule.first.is_swap()) continue;
      if (++choice[r] < 2) break;
      choice[r] = 0;
    }
    if (r == n) break;
  }
}

ContentIndex content_index(const CompiledModel& m, const kilobot::RobotLoop* loop, std::uint32_t a,
                           std::size_t max_contents) {
  ContentIndex index;
  const auto& agent = m.agents()[a];
  std::set<std::vector<ObjectId>> seen;
  std::vector<std::vector<ObjectId>> work;
  auto add = [&](std::vector<ObjectId> c) {
    if (seen.insert(c).second) work.push_back(std::move(c));
  };
  add(std::vector<ObjectId>(m.initial().words.begin() + agent.first_slot,
                            m.initial().words.begin() + agent.first_slot + agent.capacity));
  while (!work.empty()) {
    if (seen.size() > max_contents) return {};
    std::vector<ObjectId> c = std::move(work.back());
    work.pop_back();
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      selections(m, m.programs()[agent.first_program + p], c, add);
    }
    if (!loop) continue;
    for (const auto& ans : loop->answerables()) {
      if (ans.agent != a || std::find(c.begin(), c.end(), ans.request) == c.end()) continue;
      for (ObjectId response : ans.responses) {
        // as the input module answers (kilobot::RobotLoop): every request of the agent the response answers
        std::vector<ObjectId> after = c;
        for (const auto& other : loop->answerables()) {
          if (other.agent != a ||
              std::find(other.responses.begin(), other.responses.end(), response) == other.responses.end()) {
            continue;
          }
          std::replace(after.begin(), after.end(), other.request, response);
        }
        std::sort(after.begin(), after.end());
        add(std::move(after));
      }
    }
  }
  index.contents.assign(seen.begin(), seen.end());
  for (const auto& c : index.contents) {
    std::vector<std::uint32_t> programs;
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      bool some = false;
      selections(m, m.programs()[agent.first_program + p], c, [&some](std::vector<ObjectId>) { some = true; });
      if (some) programs.push_back(p);
    }
    index.candidates.push_back(std::move(programs));
  }
  return index;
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
  return std::nullopt;
}

FirmwareLayout firmware_layout(const CompiledModel& m, const kilobot::RobotLoop* loop) { return layout_of(m, loop); }

std::uint64_t firmware_model_hash(const model::Model& expanded) {
  const std::string text = model::print(expanded);
  return XXH3_64bits(text.data(), text.size());
}

std::vector<FirmwareFile> firmware_tables(const CompiledModel& m, const kilobot::RobotLoop* loop,
                                          const FirmwareStamp& stamp, const FirmwareTuning& tuning) {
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

  // The stamp, as comment lines and as text on the robot.
  std::string stamp_lines = fmt::format("{}\nmodel: {} ({}), XXH3-64 {:016x}\n", stamp.xpmc_version, stamp.source,
                                        m.source().name.value, stamp.model_hash);
  if (!stamp.expansion.empty()) stamp_lines += stamp.expansion + "\n";
  stamp_lines += stamp.verified
                     ? fmt::format("verified: all {} properties hold\n", stamp.properties.size())
                     : fmt::format("UNVERIFIED: exported with --unverified ({} hold, {} violated, {} inconclusive)\n",
                                   holds, violated, inconclusive);
  for (const auto& v : stamp.properties) stamp_lines += fmt::format("  {}: {}\n", v.name, v.verdict);
  std::string comment;
  {
    std::string line;
    for (char ch : comment_safe(stamp_lines)) {
      if (ch == '\n') {
        comment += " * " + line + "\n";
        line.clear();
      } else {
        line += ch;
      }
    }
  }

  std::vector<ContentIndex> indexes;
  bool all_indexed = true;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    indexes.push_back(content_index(m, loop, a, tuning.max_contents));
    all_indexed = all_indexed && !indexes.back().contents.empty();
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
  h += fmt::format("#define {:<24} {} /* indices into xpmc_rules */\n", "XPMC_RULE_INDEX_T",
                   distinct_rules(m) > 255 ? "uint16_t" : "uint8_t");
  {
    const PrefilterTables t = prefilter_of(m, l);
    auto type = [](std::size_t bits) { return bits <= 8 ? "uint8_t" : bits <= 16 ? "uint16_t" : "uint32_t"; };
    h += fmt::format("#define {:<24} {} /* a program's needed agent objects as bits */\n", "XPMC_MASK_T",
                     type(t.bits));
    h += fmt::format("#define {:<24} {} /* the environment cells it takes from as bits */\n", "XPMC_CELL_MASK_T",
                     type(t.tracked_cells.size()));
    def("XPMC_TRACKED_CELLS", all_indexed ? 0 : t.tracked_cells.size(), "cells whose presence is a bit");
    h += fmt::format("#define {:<24} {} /* 1: some agent is not indexed, and its programs get the quick test */\n",
                     "XPMC_QUICK_TEST", all_indexed ? 0 : 1);
  }
  def("XPMC_SLOTS", l.slots, "objects the agents hold");
  def("XPMC_SLOTS_ALLOC", std::max<std::uint32_t>(l.slots, 1), "");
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
  def("XPMC_MOTION_OBJECTS", loop ? loop->motion_objects().size() : 0, "");
  def("XPMC_LED_OBJECTS", loop ? loop->led_objects().size() : 0, "");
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
  auto cell_text = [](std::uint32_t cell) {
    return cell == kECell ? std::string("XPMC_E_CELL")
                          : cell == FirmwareLayout::kNoCell ? std::string("XPMC_NO_CELL") : std::to_string(cell);
  };
  auto simple = [&](const model::CompiledSimpleRule& s) {
    if (!s.is_swap()) return fmt::format("{{{}, {}, 0, XPMC_E_CELL, XPMC_E_CELL}}", s.lhs, s.rhs);
    const ObjectId e = m.elementary_of(s.env);
    const std::uint32_t take = s.rhs == e ? kECell : l.cell(s.env, s.rhs);
    const std::uint32_t give = s.lhs == e ? kECell : l.cell(s.env, s.lhs);
    return fmt::format("{{{}, {}, {}, {}, {}}}", s.lhs, s.rhs, s.env, cell_text(take), cell_text(give));
  };
  // The rules, each distinct one once (programs repeat rules a lot: e->e),
  // and per program its rules as indices into them.
  std::vector<std::string> rows, rule_rows, program_rules;
  std::vector<std::uint32_t> agent_first_rule;
  {
    std::map<std::string, std::uint32_t> index_of;
    for (const auto& a : m.agents()) {
      agent_first_rule.push_back(static_cast<std::uint32_t>(program_rules.size()));
      for (std::uint32_t p = 0; p < a.program_count; ++p) {
        const auto& program = m.programs()[a.first_program + p];
        for (std::uint32_t r = 0; r < program.rule_count; ++r) {
          const auto& rule = m.rules()[program.first_rule + r];
          std::string flags;
          auto add_flag = [&flags](std::string_view f) { flags += (flags.empty() ? "" : " | ") + std::string(f); };
          if (rule.first.is_swap()) add_flag("XPMC_RULE_SWAP");
          if (rule.checking) add_flag("XPMC_RULE_CHECKING");
          if (rule.checking && rule.alternative.is_swap()) add_flag("XPMC_RULE_ALT_SWAP");
          if (flags.empty()) flags = "0";
          const std::string row =
              fmt::format("{{{}, {}, {}}}", flags, simple(rule.first),
                          rule.checking ? simple(rule.alternative) : "{0, 0, 0, XPMC_E_CELL, XPMC_E_CELL}");
          auto [it, fresh] = index_of.emplace(row, static_cast<std::uint32_t>(rule_rows.size()));
          if (fresh) {
            const std::string text = rule.source ? comment_safe(model::print(*rule.source)) : std::string();
            rule_rows.push_back(fmt::format("{} /* {} */", row, text));
          }
          program_rules.push_back(std::to_string(it->second));
        }
      }
    }
  }
  table(c, "xpmc_rule_t", "xpmc_rules", rule_rows, "{0, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}}");
  table(c, "xpmc_rule_index_t", "xpmc_program_rules", program_rules, "0");
  rows.clear();
  for (std::uint32_t i = 0; i < m.agents().size(); ++i) {
    const auto& a = m.agents()[i];
    rows.push_back(fmt::format("{{{}, {}, {}, {}, {}}} /* {} */", agent_first_rule[i], a.first_program,
                               a.program_count, a.first_slot, a.capacity, a.name));
  }
  // The quick test of the choice: per agent, a bit for each object its
  // programs' plain rules need (the first 32 such objects), and per
  // program the bits it needs; a program whose bits the agent's objects do
  // not all set cannot be applicable, and the full check is skipped.
  const PrefilterTables prefilter = all_indexed ? PrefilterTables{} : prefilter_of(m, l);
  if (!all_indexed) {
    std::vector<std::string> bits;
    for (std::size_t i = 0; i < prefilter.agent_bits.size(); ++i) {
      bits.push_back(prefilter.agent_bits[i] == 0xff ? std::string("0xff") : std::to_string(prefilter.agent_bits[i]));
    }
    table(c, "uint8_t", "xpmc_agent_bits", bits, "0xff");
    std::vector<std::string> needs;
    for (auto n : prefilter.program_need) needs.push_back(fmt::format("0x{:x}u", n));
    table(c, "xpmc_mask_t", "xpmc_program_need", needs, "0");
    std::vector<std::string> cells_rows, tracked;
    for (auto n : prefilter.program_cells) cells_rows.push_back(fmt::format("0x{:x}u", n));
    table(c, "xpmc_cell_mask_t", "xpmc_program_cells", cells_rows, "0");
    for (auto cell : prefilter.tracked_cells) tracked.push_back(std::to_string(cell));
    table(c, "uint8_t", "xpmc_tracked_cells", tracked, "0");
  }
  // The content index (content_index above): per agent its contents,
  // sorted, each with its candidate programs; per program without a
  // checking rule, the cells it takes from with how many it needs (all its
  // check once the agent's objects are known to fit).
  {
    std::vector<std::string> agent_rows, content_bytes, spans, candidates;
    for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
      const ContentIndex& index = indexes[a];
      agent_rows.push_back(fmt::format("{{{}, {}}} /* {}{} */", spans.size(), index.contents.size(),
                                       m.agents()[a].name, index.contents.empty() ? ": too many contents" : ""));
      for (std::size_t i = 0; i < index.contents.size(); ++i) {
        std::string bytes, names;
        for (ObjectId o : index.contents[i]) {
          bytes += fmt::format("{}{}", bytes.empty() ? "" : ", ", o);
          names += (names.empty() ? "" : " ") + m.objects()[o];
        }
        // every content XPMC_MAX_CAPACITY bytes long, so that agents of colonies with another n share the table
        for (std::size_t pad = index.contents[i].size(); pad < max_capacity; ++pad) bytes += ", 0";
        content_bytes.push_back(fmt::format("{} /* {} */", bytes, names));
        spans.push_back(fmt::format("{{{}, {}}}", candidates.size(), index.candidates[i].size()));
        for (auto p : index.candidates[i]) candidates.push_back(std::to_string(p));
      }
    }
    table(c, "xpmc_span_t", "xpmc_agent_contents", agent_rows, "{0, 0}");
    table(c, "uint8_t", "xpmc_contents", content_bytes, "0");
    table(c, "xpmc_span_t", "xpmc_content_candidates", spans, "{0, 0}");
    table(c, "uint8_t", "xpmc_candidate_programs", candidates, "0");
    std::vector<std::string> takes_rows, pairs;
    for (std::uint32_t g = 0; g < m.programs().size(); ++g) {
      const auto& program = m.programs()[g];
      bool checking = false;
      std::map<std::uint32_t, std::uint32_t> need;
      for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
        const auto& rule = m.rules()[r];
        checking = checking || rule.checking;
        if (rule.first.is_swap() && rule.first.rhs != m.elementary_of(rule.first.env)) {
          ++need[l.cell(rule.first.env, rule.first.rhs)];
        }
      }
      if (checking) {
        takes_rows.push_back("{0, 0xff} /* checking rules: the full check */");
        continue;
      }
      takes_rows.push_back(fmt::format("{{{}, {}}}", pairs.size(), need.size()));
      for (const auto& [cell, count] : need) pairs.push_back(fmt::format("{}, {}", cell_text(cell), count));
    }
    table(c, "xpmc_span_t", "xpmc_program_takes", takes_rows, "{0, 0}");
    table(c, "uint8_t", "xpmc_take_pairs", pairs, "0");
  }
  table(c, "xpmc_agent_t", "xpmc_agents", rows, "{0, 0, 0, 0, 0}");
  rows.clear();
  for (const auto& col : m.colonies()) {
    rows.push_back(fmt::format("{{{}, {}}} /* {} */", col.first_agent, col.agent_count, col.name));
  }
  table(c, "xpmc_colony_t", "xpmc_colonies", rows, "{0, 0}");
  rows.clear();
  for (std::uint32_t s = 0; s < l.slots; ++s) {
    const ObjectId o = m.initial().words[s];
    rows.push_back(fmt::format("{} /* {} */", o, m.objects()[o]));
  }
  table(c, "uint8_t", "xpmc_initial_slots", rows, "0");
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
  rows.clear();
  if (loop) {
    for (const auto& [o, meaning] : loop->motion_objects()) {
      rows.push_back(fmt::format("{{{}, {}}} /* {}: {} */", o, static_cast<int>(meaning), m.objects()[o],
                                 kilobot::to_string(meaning)));
    }
  }
  table(c, "xpmc_output_t", "xpmc_motion_objects", rows, "{0, 0}");
  rows.clear();
  if (loop) {
    for (const auto& [o, meaning] : loop->led_objects()) {
      rows.push_back(fmt::format("{{{}, {}}} /* {}: {} */", o, static_cast<int>(meaning), m.objects()[o],
                                 kilobot::to_string(meaning)));
    }
  }
  table(c, "xpmc_output_t", "xpmc_led_objects", rows, "{0, 0}");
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

const std::vector<FirmwareFile>& firmware_runtime() {
  static const std::vector<FirmwareFile> files = [] {
    std::vector<FirmwareFile> out;
    for (const auto& [name, text] : detail::embedded_runtime_files()) out.push_back({name, text});
    return out;
  }();
  return files;
}

}  // namespace xpmc::fsm_export
