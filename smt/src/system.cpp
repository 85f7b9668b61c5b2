#include "system.hpp"

#include <fmt/format.h>

#include "xpmc/explorer/colony_system.hpp"

namespace xpmc::smt::detail {

z3::expr Symbolic::equal(const Sym& a, const Sym& b) const {
  z3::expr_vector eqs(ctx());
  for (std::size_t i = 0; i < a.vars.size(); ++i) eqs.push_back(a.vars[i] == b.vars[i]);
  return eqs.empty() ? ctx().bool_val(true) : z3::mk_and(eqs);
}

z3::expr Symbolic::is_words(const Sym&, const std::vector<std::uint32_t>&) const {
  throw std::logic_error("is_words: not a robot or a swarm");
}

std::vector<std::uint32_t> Symbolic::words(const z3::model&, const Sym&) const {
  throw std::logic_error("words: not a robot or a swarm");
}

std::string count_past(const model::CompiledModel& m, std::span<const std::uint32_t> words) {
  for (model::EnvId env = 0; env < m.environment_count(); ++env) {
    for (model::ObjectId o = 0; o < m.objects().size(); ++o) {
      const auto v = words[m.env_word(env, o)];
      if (v <= 255) continue;
      return fmt::format("the count of {} in {} reaches {}", m.objects()[o],
                         env < m.colonies().size() ? fmt::format("the env of colony {}", m.colonies()[env].name)
                                                   : std::string(m.environment_name(env)),
                         v);
    }
  }
  return {};
}

Trace Symbolic::decode_words(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                             std::size_t last) const {
  Trace t;
  t.robot_states.push_back(words(m, states[0]));
  for (std::size_t i = 1; i <= last; ++i) {
    if (!m.eval(steps[i - 1].real, true).is_true()) {
      t.terminal = true;
      break;
    }
    t.robot_states.push_back(words(m, states[i]));
  }
  const Sym& end = states[t.robot_states.size() - 1];
  if (!t.terminal && m.eval(terminal(end), true).is_true()) t.terminal = true;
  t.wrapped = m.eval(wrapped(end), true).is_true();  // Z3's claim, for the replay to check
  return t;
}

std::string ColonySymbolic::count_past_255(const Trace& t) const {
  return t.configurations.empty() ? std::string() : count_past(enc_.model(), t.configurations.back().words);
}

Sym ColonySymbolic::fresh(const std::string& prefix) const {
  Sym s(ctx());
  s.colony = enc_.fresh(prefix);
  s.vars = s.colony.vars;
  return s;
}

Step ColonySymbolic::step(const Sym& from, const Sym& to, const std::string& prefix,
                          z3::expr_vector& constraints) const {
  Step st(ctx());
  st.colony = enc_.step(from.colony, to.colony, prefix, constraints);
  st.real = st.colony.real;
  return st;
}

std::optional<z3::expr> colony_atom(const Encoding& enc, const explorer::Expr& e, const State& s,
                                    model::Diagnostics* d) {
  model::Diagnostics quiet;
  auto atom = explorer::resolve_colony_atom(enc.model(), e, d ? *d : quiet);
  if (!atom) return std::nullopt;
  const Counts& c = enc.counts();
  if (atom->kind == explorer::ColonyAtom::Kind::colony_halted) {
    return z3::ite(s.halted[atom->index], c.term_lit(1), c.term_lit(0));
  }
  const auto& counts = atom->kind == explorer::ColonyAtom::Kind::agent ? s.agent[atom->index] : s.env[atom->index];
  z3::expr sum = c.term_lit(0);
  for (std::size_t o = 0; o < atom->objects.size(); ++o) {
    if (atom->objects[o]) sum = sum + c.term(counts[o]);
  }
  return sum.simplify();
}

std::optional<z3::expr> ColonySymbolic::atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const {
  return colony_atom(enc_, e, s.colony, d);
}

Trace ColonySymbolic::decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                             std::size_t last) const {
  Trace t;
  t.configurations.push_back(enc_.decode(m, states[0].colony));
  for (std::size_t i = 1; i <= last; ++i) {
    if (!m.eval(steps[i - 1].real, true).is_true()) {
      t.terminal = true;
      break;
    }
    TraceStep step;
    step.choice = enc_.decode_choice(m, steps[i - 1].colony);
    t.steps.push_back(std::move(step));
    t.configurations.push_back(enc_.decode(m, states[i].colony));
  }
  const Sym& end = states[t.configurations.size() - 1];
  if (!t.terminal && m.eval(terminal(end), true).is_true()) t.terminal = true;
  t.wrapped = m.eval(wrapped(end), true).is_true();  // Z3's claim, for the replay to check
  return t;
}

void ColonySymbolic::replay(Trace& trace) const {
  smt::replay(enc_.model(), enc_.mode(), counts().theory(), trace);
}

}  // namespace xpmc::smt::detail
