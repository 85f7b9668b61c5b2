#include "xpmc/fsm_export/promela.hpp"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "xpmc/model/escape.hpp"
#include "xpmc/model/printer.hpp"

namespace xpmc::fsm_export {

namespace {

using model::CompiledAgent;
using model::CompiledModel;
using model::CompiledProgram;
using model::CompiledRule;
using model::CompiledSimpleRule;
using model::EnvId;
using model::ObjectId;

using EnvObject = std::pair<EnvId, ObjectId>;

// Mode lulu selects a checking rule's alternative only when its first rule
// is a swap whose right side is absent from its environment (semantics.md
// section 4); when that right side is the environment's e, which is always
// there, the first rule is always selected. Only the other checking rules
// make the selection depend on the snapshot.
bool undecided(const CompiledModel& m, const CompiledRule& rule) {
  return rule.checking && rule.first.is_swap() && rule.first.rhs != m.elementary_of(rule.first.env);
}

std::vector<std::uint32_t> undecided_rules(const CompiledModel& m, const CompiledProgram& p) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t r = 0; r < p.rule_count; ++r) {
    if (undecided(m, m.rules()[p.first_rule + r])) out.push_back(r);
  }
  return out;
}

bool identifier_part(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// Text from the model or the user inside a /* */ comment (SPIN runs the
// model through the C preprocessor).
std::string comment_safe(std::string_view text) { return model::escape::c_comment(text); }

// The narrowest Promela integer type that holds 0..bound.
std::string_view type_for(std::uint64_t bound) {
  if (bound <= 255) return "byte";
  if (bound <= 32767) return "short";
  return "int";
}

std::string join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i != 0) out += sep;
    out += parts[i];
  }
  return out;
}

// One way an agent can run a program: the program, the checking rules that
// take their alternative, and the guard that holds exactly on the
// snapshots where Stepper::applicable lists this choice.
struct Option {
  std::uint32_t program = 0;  // among the agent's programs
  std::uint64_t alternatives = 0;
  std::string guard;
  std::string comment;
};

// A configuration variable: an agent's count of one object, an
// environment's count of one object, a colony's halted flag, the status.
struct Variable {
  PromelaVariable::Kind kind = PromelaVariable::Kind::status;
  std::uint32_t index = 0;
  ObjectId object = 0;
  std::string name;
  std::string_view type;
  std::uint64_t initial = 0;
  bool mutable_ = false;  // some rule changes it: saved before a step, restored on error
  std::string comment;
  std::string heading;  // the comment lines declared before it
};

class Writer {
 public:
  Writer(const CompiledModel& m, const PromelaOptions& options) : m_(m), settings_(options) {}

  std::vector<PromelaVariable> layout() {
    collect_objects();
    bound_objects();
    collect_variables();
    std::vector<PromelaVariable> out;
    for (const Variable& v : variables_) out.push_back(PromelaVariable{v.kind, v.index, v.object, v.name});
    return out;
  }

  std::string run() {
    collect_objects();
    bound_objects();
    collect_options();
    collect_variables();
    header();
    declarations();
    macros();
    process();
    return std::move(out_);
  }

 private:
  bool swarm_flags() const { return m_.colonies().size() > 1; }

  std::string agent_var(std::uint32_t agent, ObjectId o) const { return fmt::format("a{}_{}", agent, m_.objects()[o]); }

  std::string env_var(EnvId env, ObjectId o) const {
    const std::string& name = m_.objects()[o];
    if (env < m_.colonies().size()) return fmt::format("env{}_{}", env, name);
    if (env == m_.global_env()) return "genv_" + name;
    if (env == m_.in_global_env()) return "inenv_" + name;
    return "outenv_" + name;
  }

  std::string env_title(EnvId env) const {
    if (env < m_.colonies().size()) return m_.colonies()[env].name + ".env";
    return std::string(m_.environment_name(env));
  }

  std::string agent_title(std::uint32_t agent) const {
    const CompiledAgent& a = m_.agents()[agent];
    return m_.colonies()[a.colony].name + "." + a.name;
  }

  const CompiledProgram& program_of(std::uint32_t agent, std::uint32_t program) const {
    return m_.programs()[m_.agents()[agent].first_program + program];
  }

  const CompiledSimpleRule& selected(const CompiledRule& rule, std::uint64_t alternatives, std::uint32_t r) const {
    return (alternatives >> r) & 1 ? rule.alternative : rule.first;
  }

  template <class F>
  void for_each_simple_rule(std::uint32_t agent, F&& f) const {
    const CompiledAgent& a = m_.agents()[agent];
    for (std::uint32_t p = 0; p < a.program_count; ++p) {
      const CompiledProgram& prog = program_of(agent, p);
      for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
        const CompiledRule& rule = m_.rules()[prog.first_rule + r];
        f(rule.first);
        if (rule.checking) f(rule.alternative);
      }
    }
  }

  // Which counts can be other than 0 or are read by a guard: an agent's
  // initial objects and every object its rules name; an environment's
  // initial objects and every counted object a swap with it names. Every
  // other count is 0 in every reachable configuration, so leaving it out
  // changes no state.
  void collect_objects() {
    const auto& init = m_.initial().words;
    agent_objects_.resize(m_.agents().size());
    agent_mutable_.resize(m_.agents().size());
    env_objects_.resize(m_.environment_count());
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      const CompiledAgent& agent = m_.agents()[a];
      for (std::uint32_t s = 0; s < agent.capacity; ++s) agent_objects_[a].insert(init[agent.first_slot + s]);
      for_each_simple_rule(a, [&](const CompiledSimpleRule& s) {
        agent_objects_[a].insert(s.lhs);
        agent_objects_[a].insert(s.rhs);
        if (s.lhs != s.rhs) {
          agent_mutable_[a].insert(s.lhs);
          agent_mutable_[a].insert(s.rhs);
        }
        if (!s.is_swap()) return;
        const ObjectId e = m_.elementary_of(s.env);
        for (ObjectId o : {s.lhs, s.rhs}) {
          if (o == e) continue;
          env_objects_[s.env].insert(o);
          if (s.lhs != s.rhs) env_mutable_.insert({s.env, o});
        }
      });
    }
    for (EnvId env = 0; env < m_.environment_count(); ++env) {
      for (ObjectId o = 0; o < m_.objects().size(); ++o) {
        if (init[m_.env_word(env, o)] != 0) env_objects_[env].insert(o);
      }
    }
  }

  // The total count of a non-e object over every agent and environment
  // changes only by an evolution rule, or by a swap that takes it as an
  // environment's e (never used up): where no rule creates an object, no
  // count of it exceeds its initial total, and a narrow type holds it.
  // Other environment counts may grow: int.
  void bound_objects() {
    const auto& init = m_.initial().words;
    std::vector<bool> created(m_.objects().size(), false);
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      for_each_simple_rule(a, [&](const CompiledSimpleRule& s) {
        if (s.lhs == s.rhs) return;
        if (!s.is_swap() || s.rhs == m_.elementary_of(s.env)) created[s.rhs] = true;
      });
    }
    total_.assign(m_.objects().size(), 0);
    for (const CompiledAgent& agent : m_.agents()) {
      for (std::uint32_t s = 0; s < agent.capacity; ++s) ++total_[init[agent.first_slot + s]];
    }
    for (EnvId env = 0; env < m_.environment_count(); ++env) {
      for (ObjectId o = 0; o < m_.objects().size(); ++o) total_[o] += init[m_.env_word(env, o)];
    }
    bounded_.assign(m_.objects().size(), false);
    for (ObjectId o = 0; o < m_.objects().size(); ++o) bounded_[o] = !created[o];
  }

  std::string_view env_type(ObjectId o) const { return bounded_[o] ? type_for(total_[o]) : "int"; }

  // The options of every agent, in program order, and for a program with
  // undecided checking rules one option per way of selecting them.
  void collect_options() {
    options_.resize(m_.agents().size());
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      const CompiledAgent& agent = m_.agents()[a];
      for (std::uint32_t p = 0; p < agent.program_count; ++p) {
        const CompiledProgram& prog = program_of(a, p);
        const auto und = undecided_rules(m_, prog);
        for (std::uint64_t way = 0; way < (std::uint64_t{1} << und.size()); ++way) {
          std::uint64_t alternatives = 0;
          for (std::size_t i = 0; i < und.size(); ++i) {
            if ((way >> i) & 1) alternatives |= std::uint64_t{1} << und[i];
          }
          auto option = make_option(a, p, alternatives, und);
          if (option) options_[a].push_back(std::move(*option));
        }
      }
    }
  }

  // The guard of a choice (semantics.md section 4, mode lulu): for each
  // undecided checking rule taking its alternative, its first rule's right
  // side is absent; then the aggregate check of the selected rules. The
  // rest of the applicability test follows from the aggregate: a selected
  // left side must be in the agent (so a checking rule with neither left
  // side fails, and so does the quirk that selects r1 without lhs1), a
  // selected counted right side must be in its environment. Returns nothing
  // for a selection no snapshot allows (a right side both absent and needed).
  std::optional<Option> make_option(std::uint32_t a, std::uint32_t p, std::uint64_t alternatives,
                                    const std::vector<std::uint32_t>& und) const {
    const CompiledProgram& prog = program_of(a, p);
    std::map<ObjectId, std::uint32_t> agent_need;
    std::map<EnvObject, std::uint32_t> env_need;
    std::set<EnvObject> env_absent;
    for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
      const CompiledRule& rule = m_.rules()[prog.first_rule + r];
      const CompiledSimpleRule& s = selected(rule, alternatives, r);
      ++agent_need[s.lhs];
      if (s.is_swap() && s.rhs != m_.elementary_of(s.env)) ++env_need[{s.env, s.rhs}];
      if ((alternatives >> r) & 1) env_absent.insert({rule.first.env, rule.first.rhs});
    }
    for (const auto& key : env_absent) {
      if (env_need.count(key) != 0) return std::nullopt;
    }
    std::vector<std::string> terms;
    for (const auto& [o, n] : agent_need) terms.push_back(fmt::format("{} >= {}", agent_var(a, o), n));
    for (const auto& [key, n] : env_need) terms.push_back(fmt::format("{} >= {}", env_var(key.first, key.second), n));
    for (const auto& key : env_absent) terms.push_back(fmt::format("{} == 0", env_var(key.first, key.second)));
    Option option;
    option.program = p;
    option.alternatives = alternatives;
    option.guard = fmt::format("({})", join(terms, " && "));
    option.comment = fmt::format("program {} (line {}): {}", p + 1, prog.source->range.begin.line,
                                 model::print(*prog.source));
    std::vector<std::string> ways;
    for (std::uint32_t r : und) {
      const CompiledRule& rule = m_.rules()[prog.first_rule + r];
      const bool alt = (alternatives >> r) & 1;
      ways.push_back(fmt::format("rule {} as {}", r + 1,
                                 model::print(alt ? *rule.source->alternative : rule.source->first)));
    }
    if (!ways.empty()) option.comment += ", " + join(ways, ", ");
    option.comment = comment_safe(option.comment);
    return option;
  }

  void header() {
    std::string name = m_.source().name.value;
    out_ += "/* Promela model of the ";
    out_ += m_.kind() == model::ModelKind::swarm ? "P swarm" : "P colony";
    out_ += fmt::format(" '{}'", comment_safe(name));
    if (!settings_.source_name.empty()) out_ += fmt::format(" of {}", comment_safe(settings_.source_name));
    out_ += ",\n   written by `xpmc export promela` for SPIN.\n";
    if (!settings_.note.empty()) out_ += fmt::format("   {}\n", comment_safe(settings_.note));
    out_ +=
        "\n"
        "   The step is xpmc's mode lulu (semantics.md sections 4-6, docs/promela.md):\n"
        "   every agent with applicable programs picks one (each nondeterministic\n"
        "   choice below is one program, or one way its checking rules select),\n"
        "   colonies in the order of C, agents in the order of B; the chosen\n"
        "   programs run rule by rule, and a rule whose object is missing ends the\n"
        "   step in error, in the configuration before the step. A state pan\n"
        "   stores is one configuration: the variables under 'configuration' (the\n"
        "   scratch variables are 0 in every stored state); halted configurations\n"
        "   have no successor.\n"
        "\n"
        "   spin -a model.pml && cc -O2 -DSAFETY -o pan pan.c && ./pan -c0\n"
        "   'states, stored'             the number of reachable configurations\n";
    if (settings_.assert_no_error) {
      out_ += "   'assertion violated'         a reachable error configuration (no_error fails)\n";
    }
    if (!settings_.end_label) {
      out_ += "   'invalid end state'          a reachable halted configuration (deadlock_free fails)\n";
    } else {
      out_ += "   (the loop head is labelled end: halted configurations are valid end states)\n";
    }
    out_ +=
        "   Add -E to ignore invalid end states, -A to ignore assertions, -mN when\n"
        "   pan reports its search depth too small.\n"
        "*/\n\n"
        "#define RUNNING 0\n"
        "#define ERROR 1\n\n";
  }

  // The configuration variables in declaration order, each with the
  // comment heading its group; status last.
  void collect_variables() {
    const auto& init = m_.initial().words;
    for (std::uint32_t c = 0; c < m_.colonies().size(); ++c) {
      const auto& colony = m_.colonies()[c];
      std::string heading = fmt::format("\n/* colony {} ({}), capacity n = {}, e = {} */\n", c, colony.name,
                                        colony.agent_count ? m_.agents()[colony.first_agent].capacity : 0,
                                        m_.objects()[colony.e]);
      for (std::uint32_t a = colony.first_agent; a < colony.first_agent + colony.agent_count; ++a) {
        const CompiledAgent& agent = m_.agents()[a];
        heading += fmt::format("/* agent {}: {}, counts of its objects */\n", a, agent_title(a));
        for (ObjectId o : agent_objects_[a]) {
          const auto* slots = init.data() + agent.first_slot;
          Variable v;
          v.kind = PromelaVariable::Kind::agent_count;
          v.index = a;
          v.object = o;
          v.name = agent_var(a, o);
          v.type = "byte";  // at most n <= 64
          v.initial = static_cast<std::uint64_t>(std::count(slots, slots + agent.capacity, o));
          v.mutable_ = agent_mutable_[a].count(o) != 0;
          v.comment = fmt::format("{}: {}{}", agent_title(a), m_.objects()[o], v.mutable_ ? "" : " (constant)");
          v.heading = std::exchange(heading, {});
          variables_.push_back(std::move(v));
        }
      }
      env_variables(c, heading);
    }
    for (EnvId g = m_.global_env(); g < m_.environment_count(); ++g) env_variables(g, "\n");
    if (swarm_flags()) {
      for (std::uint32_t c = 0; c < m_.colonies().size(); ++c) {
        Variable v;
        v.kind = PromelaVariable::Kind::halted;
        v.index = c;
        v.name = fmt::format("halted{}", c);
        v.type = "bit";
        v.mutable_ = true;
        v.comment = "colony " + m_.colonies()[c].name;
        if (c == 0) v.heading = "\n/* halted flags: a colony whose step was halted is skipped in every later step */\n";
        variables_.push_back(std::move(v));
      }
    }
    Variable status;
    status.kind = PromelaVariable::Kind::status;
    status.name = "status";
    status.type = "byte";
    status.comment = "RUNNING, or ERROR once a step failed (terminal)";
    status.heading = "\n";
    variables_.push_back(std::move(status));
  }

  void env_variables(EnvId env, std::string heading) {
    if (env_objects_[env].empty()) return;
    const auto& init = m_.initial().words;
    heading += fmt::format("/* {}, counts of its objects ({} never counted) */\n", env_title(env),
                           m_.objects()[m_.elementary_of(env)]);
    for (ObjectId o : env_objects_[env]) {
      Variable v;
      v.kind = PromelaVariable::Kind::env_count;
      v.index = env;
      v.object = o;
      v.name = env_var(env, o);
      v.type = env_type(o);
      v.initial = init[m_.env_word(env, o)];
      v.mutable_ = env_mutable_.count({env, o}) != 0;
      v.comment = fmt::format("{}: {}{}", env_title(env), m_.objects()[o], v.mutable_ ? "" : " (constant)");
      v.heading = std::exchange(heading, {});
      variables_.push_back(std::move(v));
    }
  }

  void declarations() {
    out_ += "/* ---- configuration ---- */\n";
    for (const Variable& v : variables_) {
      out_ += v.heading;
      out_ += fmt::format("{} {} = {};  /* {} */\n", v.type, v.name,
                          v.kind == PromelaVariable::Kind::status ? std::string("RUNNING") : std::to_string(v.initial),
                          v.comment);
    }
    out_ += "\n/* ---- scratch: 0 in every state pan stores ---- */\n";
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      if (options_[a].empty()) continue;
      out_ += fmt::format("{} choice{} = 0;  /* option chosen by {} (0: idle) */\n", type_for(options_[a].size()), a,
                          agent_title(a));
    }
    out_ += "bit err = 0;  /* a rule of this step found its object missing */\n";
    out_ += "/* the configuration before the step, restored when it ends in error */\n";
    for (const Variable& v : variables_) {
      if (v.mutable_) out_ += fmt::format("{} pre_{} = 0;\n", v.type, v.name);
    }
  }

  std::string can_act(std::uint32_t c) const {
    const auto& colony = m_.colonies()[c];
    std::vector<std::string> parts;
    for (std::uint32_t a = colony.first_agent; a < colony.first_agent + colony.agent_count; ++a) {
      for (std::size_t k = 0; k < options_[a].size(); ++k) parts.push_back(fmt::format("OPT_{}_{}", a, k + 1));
    }
    return parts.empty() ? std::string("false") : fmt::format("({})", join(parts, " || "));
  }

  void macros() {
    out_ += "\n/* ---- options: OPT_<agent>_<k> holds when agent <agent> may choose option k ---- */\n";
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      out_ += fmt::format("\n/* {} */\n", agent_title(a));
      if (options_[a].empty()) out_ += "/* (no program) */\n";
      for (std::size_t k = 0; k < options_[a].size(); ++k) {
        out_ += fmt::format("/* {}: {} */\n#define OPT_{}_{} {}\n", k + 1, options_[a][k].comment, a, k + 1,
                            options_[a][k].guard);
      }
    }
    out_ += "\n/* some agent of the colony has an applicable program */\n";
    std::vector<std::string> any;
    for (std::uint32_t c = 0; c < m_.colonies().size(); ++c) {
      out_ += fmt::format("#define CAN_ACT_{} {}  /* {} */\n", c, can_act(c), m_.colonies()[c].name);
      any.push_back(swarm_flags() ? fmt::format("(halted{} == 0 && CAN_ACT_{})", c, c) : fmt::format("CAN_ACT_{}", c));
    }
    out_ += "/* a step can be taken: running, and some agent of a colony still stepping can act */\n";
    out_ += fmt::format("#define STEP_ENABLED (status == RUNNING && ({}))\n", any.empty() ? "false" : join(any, " || "));
  }

  static std::string indent(int n) { return std::string(static_cast<std::size_t>(n), ' '); }

  // The d_step that runs the chosen programs of colony `c`, agents in the
  // order of B, each program rule by rule against the configuration as the
  // earlier agents left it (semantics.md section 5, step 2).
  void execute_colony(std::uint32_t c, int in) {
    const auto& colony = m_.colonies()[c];
    out_ += indent(in) + "d_step {\n";
    for (std::uint32_t a = colony.first_agent; a < colony.first_agent + colony.agent_count; ++a) {
      if (options_[a].empty()) continue;
      out_ += indent(in + 2) + fmt::format("/* {} runs its choice */\n", agent_title(a));
      out_ += indent(in + 2) + "if\n";
      for (std::size_t k = 0; k < options_[a].size(); ++k) {
        const Option& option = options_[a][k];
        const CompiledProgram& prog = program_of(a, option.program);
        out_ += indent(in + 2) + fmt::format(":: choice{} == {} ->  /* {} */\n", a, k + 1, option.comment);
        for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
          const CompiledSimpleRule& s = selected(m_.rules()[prog.first_rule + r], option.alternatives, r);
          const auto info = model::info(s.kind);
          out_ += indent(in + 5) + rule_statement(a, s, c) + (r + 1 < prog.rule_count ? ";" : "") +
                  fmt::format("  /* {}{}{} */\n", m_.objects()[s.lhs], info.op, m_.objects()[s.rhs]);
        }
      }
      out_ += indent(in + 2) + ":: else -> skip\n";
      out_ += indent(in + 2) + "fi;\n";
    }
    out_ += indent(in) + fmt::format("done{}:\n", c);
    out_ += indent(in + 2) + "skip\n";
    out_ += indent(in) + "}";
  }

  // One rule at execution time (Stepper::execute): its left side must still
  // be in the agent and a counted right side in its environment, else the
  // step ends in error.
  std::string rule_statement(std::uint32_t a, const CompiledSimpleRule& s, std::uint32_t c) const {
    std::vector<std::string> checks{agent_var(a, s.lhs) + " > 0"};
    std::vector<std::string> updates;
    if (s.is_swap()) {
      const ObjectId e = m_.elementary_of(s.env);
      if (s.rhs != e) checks.push_back(env_var(s.env, s.rhs) + " > 0");
      if (s.lhs != s.rhs) {
        if (s.rhs != e) updates.push_back(env_var(s.env, s.rhs) + "--");
        if (s.lhs != e) updates.push_back(env_var(s.env, s.lhs) + "++");
      }
    }
    if (s.lhs != s.rhs) {
      updates.push_back(agent_var(a, s.lhs) + "--");
      updates.push_back(agent_var(a, s.rhs) + "++");
    }
    return fmt::format("if :: {} -> {} :: else -> err = 1; goto done{} fi", join(checks, " && "),
                       updates.empty() ? "skip" : join(updates, "; "), c);
  }

  void choose(std::uint32_t a, int in) {
    if (options_[a].empty()) {
      out_ += indent(in) + fmt::format("/* {} has no program */\n", agent_title(a));
      return;
    }
    out_ += indent(in) + fmt::format("/* {} chooses */\n", agent_title(a));
    out_ += indent(in) + "if\n";
    for (std::size_t k = 0; k < options_[a].size(); ++k) {
      out_ += indent(in) + fmt::format(":: OPT_{}_{} -> choice{} = {}\n", a, k + 1, a, k + 1);
    }
    out_ += indent(in) + ":: else -> skip  /* no applicable program: idle */\n";
    out_ += indent(in) + "fi;\n";
  }

  // Colony `c` chooses on the configuration the colonies before it left,
  // then runs its choices.
  void colony_step(std::uint32_t c, int in) {
    const auto& colony = m_.colonies()[c];
    out_ += indent(in) + fmt::format("/* colony {} ({}) */\n", c, colony.name);
    auto body = [&](int at) {
      for (std::uint32_t a = colony.first_agent; a < colony.first_agent + colony.agent_count; ++a) choose(a, at);
      execute_colony(c, at);
    };
    if (!swarm_flags()) {
      // STEP_ENABLED says this lone colony can act.
      body(in);
      out_ += ";\n";
      return;
    }
    out_ += indent(in) + "if\n";
    out_ += indent(in) + fmt::format(":: {}halted{} == 0 ->\n", c == 0 ? "" : "err == 0 && ", c);
    out_ += indent(in + 3) + "if\n";
    out_ += indent(in + 3) + fmt::format(":: CAN_ACT_{} ->\n", c);
    body(in + 6);
    out_ += "\n";
    out_ += indent(in + 3) + fmt::format(":: else -> halted{} = 1  /* no agent can act: skipped from now on */\n", c);
    out_ += indent(in + 3) + "fi\n";
    out_ += indent(in) + ":: else -> skip\n";
    out_ += indent(in) + "fi;\n";
  }

  void process() {
    out_ += "\nactive proctype lulu()\n{\n";
    if (settings_.end_label) out_ += "end:\n";
    out_ += "  do\n";
    out_ += "  :: atomic {\n";
    const int in = 7;
    out_ += indent(in) + "STEP_ENABLED ->\n";
    out_ += indent(in) + "/* the configuration before the step */\n";
    out_ += indent(in) + "d_step {\n";
    for (const Variable& v : variables_) {
      if (v.mutable_) out_ += indent(in + 2) + fmt::format("pre_{} = {};\n", v.name, v.name);
    }
    out_ += indent(in + 2) + "skip\n";
    out_ += indent(in) + "};\n";
    for (std::uint32_t c = 0; c < m_.colonies().size(); ++c) colony_step(c, in);
    out_ += indent(in) + "d_step {\n";
    out_ += indent(in + 2) + "if\n";
    out_ += indent(in + 2) + ":: err != 0 ->\n";
    out_ += indent(in + 5) + "/* the step ends in error: the configuration before it, marked error */\n";
    for (const Variable& v : variables_) {
      if (v.mutable_) out_ += indent(in + 5) + fmt::format("{} = pre_{};\n", v.name, v.name);
    }
    out_ += indent(in + 5) + "status = ERROR\n";
    out_ += indent(in + 2) + ":: else -> skip\n";
    out_ += indent(in + 2) + "fi;\n";
    if (settings_.print_states) {
      std::vector<std::string> names;
      for (const Variable& v : variables_) names.push_back(v.name);
      out_ += indent(in + 2) + fmt::format("/* the configuration reached: xpmc-state {} */\n", join(names, " "));
      out_ += indent(in + 2) + "printf(\"xpmc-state\");\n";
      for (const Variable& v : variables_) out_ += indent(in + 2) + fmt::format("printf(\" %d\", {});\n", v.name);
      out_ += indent(in + 2) + "printf(\"\\n\");\n";
    }
    if (settings_.assert_no_error) out_ += indent(in + 2) + "assert(status != ERROR);  /* no_error */\n";
    out_ += indent(in + 2) + "/* scratch back to 0 before pan stores the state */\n";
    for (std::uint32_t a = 0; a < m_.agents().size(); ++a) {
      if (!options_[a].empty()) out_ += indent(in + 2) + fmt::format("choice{} = 0;\n", a);
    }
    for (const Variable& v : variables_) {
      if (v.mutable_) out_ += indent(in + 2) + fmt::format("pre_{} = 0;\n", v.name);
    }
    out_ += indent(in + 2) + "err = 0\n";
    out_ += indent(in) + "}\n";
    out_ += "     }\n";
    out_ += "  :: status == ERROR  /* terminal; this self-loop keeps pan from calling it an invalid end state */\n";
    out_ += "  od\n}\n";
  }

  const CompiledModel& m_;
  const PromelaOptions& settings_;
  std::string out_;
  std::vector<std::set<ObjectId>> agent_objects_;
  std::vector<std::set<ObjectId>> agent_mutable_;
  std::vector<std::set<ObjectId>> env_objects_;
  std::set<EnvObject> env_mutable_;
  std::vector<std::uint64_t> total_;
  std::vector<bool> bounded_;
  std::vector<std::vector<Option>> options_;
  std::vector<Variable> variables_;
};

}  // namespace

std::uint64_t PromelaVariable::value(const CompiledModel& model, const model::Configuration& config) const {
  switch (kind) {
    case Kind::agent_count: {
      const CompiledAgent& a = model.agents()[index];
      const auto* slots = config.words.data() + a.first_slot;
      return static_cast<std::uint64_t>(std::count(slots, slots + a.capacity, object));
    }
    case Kind::env_count: return config.words[model.env_word(index, object)];
    case Kind::halted: return config.words[model.halted_word(index)];
    case Kind::status: return config.words[model.status_word()];
  }
  return 0;
}

std::vector<PromelaVariable> promela_variables(const CompiledModel& model) {
  const PromelaOptions defaults;
  return Writer(model, defaults).layout();
}

std::optional<std::string> promela_unsupported(const CompiledModel& m) {
  for (const auto& name : m.objects()) {
    if (!identifier_part(name)) {
      return fmt::format("object '{}' cannot be part of a Promela name (only letters, digits and '_')", name);
    }
  }
  for (const auto& agent : m.agents()) {
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      const CompiledProgram& prog = m.programs()[agent.first_program + p];
      const auto und = undecided_rules(m, prog);
      if (und.size() > kMaxUndecidedCheckingRules) {
        return fmt::format(
            "program {} of agent '{}' (line {}) has {} checking rules whose first rule takes an object from an "
            "environment; the export writes one option per way they can select (2^{}), and stops at 2^{}",
            p + 1, agent.name, prog.source->range.begin.line, und.size(), und.size(), kMaxUndecidedCheckingRules);
      }
    }
  }
  return std::nullopt;
}

std::string to_promela(const CompiledModel& model, const PromelaOptions& options) {
  if (auto why = promela_unsupported(model)) throw std::invalid_argument(*why);
  return Writer(model, options).run();
}

}  // namespace xpmc::fsm_export
