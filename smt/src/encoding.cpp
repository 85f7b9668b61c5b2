#include "encoding.hpp"

#include <algorithm>
#include <map>

#include <fmt/format.h>

namespace xpmc::smt::detail {

using model::CompiledModel;
using model::CompiledRule;
using model::CompiledSimpleRule;
using model::EnvId;
using model::Mode;
using model::ObjectId;

std::uint64_t Counts::value(const z3::model& m, const z3::expr& x) const {
  const z3::expr v = m.eval(x, true);
  std::uint64_t out = 0;
  if (!v.is_numeral_u64(out)) {
    std::int64_t signed_value = 0;
    if (v.is_numeral_i64(signed_value) && signed_value < 0) {
      throw InternalError(fmt::format("the solver gave a negative count ({})", signed_value));
    }
    throw InternalError("the solver gave a count that is not a number: " + v.to_string());
  }
  return out;
}

namespace {

z3::expr any_of(z3::context& ctx, const std::vector<z3::expr>& xs) {
  if (xs.empty()) return ctx.bool_val(false);
  z3::expr_vector v(ctx);
  for (const auto& x : xs) v.push_back(x);
  return z3::mk_or(v);
}

z3::expr all_of(z3::context& ctx, const std::vector<z3::expr>& xs) {
  if (xs.empty()) return ctx.bool_val(true);
  z3::expr_vector v(ctx);
  for (const auto& x : xs) v.push_back(x);
  return z3::mk_and(v);
}

}  // namespace

Encoding::Encoding(z3::context& ctx, const CompiledModel& model, Mode mode, Theory theory, bool break_error_check,
                   const Arrivals& arrivals)
    : ctx_(ctx), model_(model), mode_(mode), counts_(ctx, theory), break_error_check_(break_error_check) {
  // What an agent or environment can ever hold: an over-approximation of
  // its own (not the explorer's): the initial contents, every right side an
  // agent's rules can give it, every left side a swap can put into an
  // environment.
  const auto& m = model_;
  const std::size_t objects = m.objects().size();
  agent_can_.assign(m.agents().size(), std::vector<bool>(objects, false));
  env_can_.assign(m.environment_count(), std::vector<bool>(objects, false));
  const auto& init = m.initial().words;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    for (std::uint32_t s = 0; s < agent.capacity; ++s) agent_can_[a][init[agent.first_slot + s]] = true;
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      const auto& prog = m.programs()[agent.first_program + p];
      for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
        const CompiledRule& rule = m.rules()[prog.first_rule + r];
        for (const CompiledSimpleRule* s : {&rule.first, &rule.alternative}) {
          if (s == &rule.alternative && !rule.checking) continue;
          agent_can_[a][s->rhs] = true;
          if (s->is_swap() && s->lhs != m.elementary_of(s->env)) env_can_[s->env][s->lhs] = true;
        }
      }
    }
  }
  // growth: per (environment, object), every agent's most puts in one program
  std::map<std::pair<EnvId, ObjectId>, std::uint64_t> growth;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    std::map<std::pair<EnvId, ObjectId>, std::uint64_t> most;
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      const auto& prog = m.programs()[agent.first_program + p];
      std::map<std::pair<EnvId, ObjectId>, std::uint64_t> puts;
      for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
        const CompiledRule& rule = m.rules()[prog.first_rule + r];
        std::vector<std::pair<EnvId, ObjectId>> keys;
        for (const CompiledSimpleRule* s : {&rule.first, &rule.alternative}) {
          if (s == &rule.alternative && !rule.checking) continue;
          if (s->is_swap() && s->lhs != m.elementary_of(s->env)) keys.emplace_back(s->env, s->lhs);
        }
        std::sort(keys.begin(), keys.end());
        keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
        for (const auto& k : keys) ++puts[k];
      }
      for (const auto& [k, n] : puts) most[k] = std::max(most[k], n);
    }
    for (const auto& [k, n] : most) growth[k] += n;
  }
  for (const auto& [env, o] : arrivals.env_objects) growth[{env, o}] += 1;  // one arrival per tick
  for (const auto& [k, n] : growth) max_growth_ = std::max(max_growth_, n);
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < objects; ++o) {
      if (o != m.elementary_of(env)) max_initial_ = std::max<std::uint64_t>(max_initial_, init[m.env_word(env, o)]);
    }
  }
  for (const auto& [a, o] : arrivals.agent_objects) agent_can_[a][o] = true;
  for (const auto& [env, o] : arrivals.env_objects) env_can_[env][o] = true;
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < objects; ++o) {
      if (init[m.env_word(env, o)] != 0) env_can_[env][o] = true;
    }
    env_can_[env][m.elementary_of(env)] = false;
  }
}

bool Encoding::skips_halted() const noexcept { return mode_ == Mode::lulu && model_.colonies().size() > 1; }

State Encoding::fresh(const std::string& prefix) const {
  const auto& m = model_;
  State s(ctx_);
  s.agent.resize(m.agents().size());
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (!agent_can_[a][o]) {
        s.agent[a].push_back(counts_.lit(0));
        continue;
      }
      z3::expr v = counts_.var(fmt::format("{}a{}_{}", prefix, a, o));
      s.vars.push_back(v);
      s.agent[a].push_back(v);
    }
  }
  s.env.resize(m.environment_count());
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (!env_can_[env][o]) {
        s.env[env].push_back(counts_.lit(0));
        continue;
      }
      z3::expr v = counts_.var(fmt::format("{}e{}_{}", prefix, env, o));
      s.vars.push_back(v);
      s.env[env].push_back(v);
    }
  }
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) {
    if (!skips_halted()) {
      s.halted.push_back(ctx_.bool_val(false));
      continue;
    }
    z3::expr v = ctx_.bool_const(fmt::format("{}h{}", prefix, c).c_str());
    s.vars.push_back(v);
    s.halted.push_back(v);
  }
  s.error = ctx_.bool_const((prefix + "err").c_str());
  s.vars.push_back(s.error);
  if (counts_.bv()) {
    s.wrapped = ctx_.bool_const((prefix + "wrap").c_str());
    s.vars.push_back(s.wrapped);
  }
  return s;
}

State Encoding::constant(const model::Configuration& c) const {
  const auto& m = model_;
  State s(ctx_);
  s.agent.resize(m.agents().size());
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    std::vector<std::uint64_t> n(m.objects().size(), 0);
    for (std::uint32_t k = 0; k < agent.capacity; ++k) ++n[c.words[agent.first_slot + k]];
    for (ObjectId o = 0; o < m.objects().size(); ++o) s.agent[a].push_back(counts_.lit(n[o]));
  }
  s.env.resize(m.environment_count());
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) s.env[env].push_back(counts_.lit(c.words[m.env_word(env, o)]));
  }
  for (std::uint32_t col = 0; col < m.colonies().size(); ++col) {
    s.halted.push_back(ctx_.bool_val(c.words[m.halted_word(col)] != 0));
  }
  s.error = ctx_.bool_val(c.words[m.status_word()] != 0);
  return s;
}

z3::expr Encoding::is(const State& s, const model::Configuration& c) const {
  const State k = constant(c);
  std::vector<z3::expr> eqs;
  for (std::size_t a = 0; a < s.agent.size(); ++a) {
    for (std::size_t o = 0; o < s.agent[a].size(); ++o) eqs.push_back(s.agent[a][o] == k.agent[a][o]);
  }
  for (std::size_t e = 0; e < s.env.size(); ++e) {
    for (std::size_t o = 0; o < s.env[e].size(); ++o) eqs.push_back(s.env[e][o] == k.env[e][o]);
  }
  for (std::size_t col = 0; col < s.halted.size(); ++col) eqs.push_back(s.halted[col] == k.halted[col]);
  eqs.push_back(s.error == k.error);
  eqs.push_back(!s.wrapped);
  return all_of(ctx_, eqs);
}

z3::expr Encoding::equal(const State& a, const State& b) const {
  std::vector<z3::expr> eqs;
  for (std::size_t i = 0; i < a.vars.size(); ++i) eqs.push_back(a.vars[i] == b.vars[i]);
  return all_of(ctx_, eqs);
}

z3::expr Encoding::well_formed(const State& s) const {
  const auto& m = model_;
  std::vector<z3::expr> out;
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    z3::expr sum = counts_.wide_lit(0);
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (!agent_can_[a][o]) continue;
      if (!counts_.bv()) out.push_back(s.agent[a][o] >= 0);
      sum = sum + counts_.wide(s.agent[a][o]);
    }
    out.push_back(sum == counts_.wide_lit(m.agents()[a].capacity));
  }
  if (!counts_.bv()) {
    for (EnvId env = 0; env < m.environment_count(); ++env) {
      for (ObjectId o = 0; o < m.objects().size(); ++o) {
        if (env_can_[env][o]) out.push_back(s.env[env][o] >= 0);
      }
    }
  }
  return all_of(ctx_, out);
}

z3::expr Encoding::in_agent(std::uint32_t agent, ObjectId o, const State& s) const {
  return counts_.ge(s.agent[agent][o], counts_.lit(1));
}

z3::expr Encoding::present(const CompiledSimpleRule& rule, const State& s) const {
  if (rule.rhs == model_.elementary_of(rule.env)) return ctx_.bool_val(true);
  return counts_.ge(s.env[rule.env][rule.rhs], counts_.lit(1));
}

// semantics.md section 4, as Stepper::check_program has it: each rule's
// selection (a checking rule's alternative on the snapshot), then the
// aggregate: the selected left sides fit the agent, the selected right
// sides (e aside) fit their environments.
Encoding::Applicability Encoding::applicability(std::uint32_t colony, const State& s) const {
  const auto& m = model_;
  const auto& col = m.colonies()[colony];
  Applicability out;
  for (std::uint32_t k = 0; k < col.agent_count; ++k) {
    const std::uint32_t a = col.first_agent + k;
    const auto& agent = m.agents()[a];
    out.app.emplace_back();
    out.alternative.emplace_back();
    for (std::uint32_t p = 0; p < agent.program_count; ++p) {
      const auto& prog = m.programs()[agent.first_program + p];
      std::vector<z3::expr> conds, alts;
      for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
        const CompiledRule& rule = m.rules()[prog.first_rule + r];
        const auto alone = [&](const CompiledSimpleRule& x) {
          return x.is_swap() ? in_agent(a, x.lhs, s) && present(x, s) : in_agent(a, x.lhs, s);
        };
        if (!rule.checking) {
          conds.push_back(alone(rule.first));
          alts.push_back(ctx_.bool_val(false));
        } else if (mode_ == Mode::lulu) {
          // Lulu's quirk: r1 stays selected unless it is a swap whose right
          // side is absent, even when its left side is not in the agent.
          const z3::expr r1_absent = rule.first.is_swap() ? !present(rule.first, s) : ctx_.bool_val(false);
          const z3::expr r2_absent = rule.alternative.is_swap() ? !present(rule.alternative, s) : ctx_.bool_val(false);
          conds.push_back((in_agent(a, rule.first.lhs, s) || in_agent(a, rule.alternative.lhs, s)) &&
                          !(r1_absent && r2_absent));
          alts.push_back(r1_absent);
        } else {
          const z3::expr first = alone(rule.first);
          conds.push_back(first || alone(rule.alternative));
          alts.push_back(!first);
        }
      }
      // the aggregate, per object of the agent and per (environment, object)
      std::vector<ObjectId> lhs_objects;
      std::vector<std::pair<EnvId, ObjectId>> rhs_needs;
      for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
        const CompiledRule& rule = m.rules()[prog.first_rule + r];
        for (const CompiledSimpleRule* x : {&rule.first, &rule.alternative}) {
          if (x == &rule.alternative && !rule.checking) continue;
          lhs_objects.push_back(x->lhs);
          if (x->is_swap() && x->rhs != m.elementary_of(x->env)) rhs_needs.emplace_back(x->env, x->rhs);
        }
      }
      std::sort(lhs_objects.begin(), lhs_objects.end());
      lhs_objects.erase(std::unique(lhs_objects.begin(), lhs_objects.end()), lhs_objects.end());
      std::sort(rhs_needs.begin(), rhs_needs.end());
      rhs_needs.erase(std::unique(rhs_needs.begin(), rhs_needs.end()), rhs_needs.end());
      // how many selected rules have a given left side / take a given object
      const auto selected_count = [&](auto&& matches) {
        z3::expr n = counts_.lit(0);
        std::uint64_t fixed = 0;
        for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
          const CompiledRule& rule = m.rules()[prog.first_rule + r];
          const bool f = matches(rule.first);
          const bool g = rule.checking && matches(rule.alternative);
          if (!rule.checking || f == g) {
            fixed += f ? 1 : 0;
          } else {
            n = n + z3::ite(f ? !alts[r] : alts[r], counts_.lit(1), counts_.lit(0));
          }
        }
        return n + counts_.lit(fixed);
      };
      for (ObjectId o : lhs_objects) {
        const z3::expr need = selected_count([&](const CompiledSimpleRule& x) { return x.lhs == o; });
        conds.push_back(counts_.le(need, s.agent[a][o]));
      }
      for (const auto& [env, o] : rhs_needs) {
        const z3::expr need = selected_count([&, env = env, o = o](const CompiledSimpleRule& x) {
          return x.is_swap() && x.env == env && x.rhs == o;
        });
        conds.push_back(counts_.le(need, s.env[env][o]));
      }
      out.app.back().push_back(all_of(ctx_, conds).simplify());
      out.alternative.back().push_back(std::vector<z3::expr>(alts.begin(), alts.end()));
    }
  }
  return out;
}

z3::expr Encoding::colony_can_act(std::uint32_t colony, const State& s) const {
  const Applicability ap = applicability(colony, s);
  std::vector<z3::expr> any;
  for (const auto& agent : ap.app) any.insert(any.end(), agent.begin(), agent.end());
  return any_of(ctx_, any);
}

z3::expr Encoding::can_act(const State& s) const {
  // When no colony can act on the configuration itself, none acts in the
  // step either: colonies change the global environments only by acting.
  std::vector<z3::expr> any;
  for (std::uint32_t c = 0; c < model_.colonies().size(); ++c) {
    any.push_back(!s.halted[c] && colony_can_act(c, s));
  }
  return any_of(ctx_, any);
}

z3::expr Encoding::halted(const State& s) const { return !s.error && !s.wrapped && !can_act(s); }

z3::expr Encoding::terminal(const State& s) const { return s.error || s.wrapped || !can_act(s); }

z3::expr Encoding::count_above(const State& s, std::uint64_t limit) const {
  std::vector<z3::expr> out;
  for (EnvId env = 0; env < model_.environment_count(); ++env) {
    for (ObjectId o = 0; o < model_.objects().size(); ++o) {
      if (!env_can_[env][o]) continue;
      if (counts_.bv()) {
        if (limit < 255) out.push_back(counts_.gt(s.env[env][o], counts_.lit(limit)));
      } else {
        out.push_back(s.env[env][o] > ctx_.int_val(static_cast<std::uint64_t>(limit)));
      }
    }
  }
  if (counts_.bv()) out.push_back(s.wrapped);  // a count passed 255
  return any_of(ctx_, out);
}

StepVars Encoding::step(const State& from, const State& to, const std::string& prefix,
                        z3::expr_vector& constraints) const {
  const auto& m = model_;
  StepVars v(ctx_);
  v.chosen.resize(m.agents().size());
  v.alternative.resize(m.agents().size());
  const z3::expr real = !terminal(from);
  v.real = real;

  State cur = from;  // the configuration as the colonies before have left it
  z3::expr failed_so_far = ctx_.bool_val(false), wrapped_so_far = ctx_.bool_val(false);
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) {
    const auto& col = m.colonies()[c];
    const Applicability ap = applicability(c, cur);
    const z3::expr active = real && !cur.halted[c];
    std::vector<z3::expr> colony_any;
    for (std::uint32_t k = 0; k < col.agent_count; ++k) {
      const std::uint32_t a = col.first_agent + k;
      const auto& agent = m.agents()[a];
      std::vector<z3::expr> xs;
      z3::expr_vector xv(ctx_);
      for (std::uint32_t p = 0; p < agent.program_count; ++p) {
        z3::expr x = ctx_.bool_const(fmt::format("{}x{}_{}", prefix, a, p).c_str());
        xs.push_back(x);
        xv.push_back(x);
        constraints.push_back(z3::implies(x, active && ap.app[k][p]));
      }
      if (agent.program_count > 1) constraints.push_back(z3::atmost(xv, 1));
      const z3::expr agent_any = any_of(ctx_, ap.app[k]);
      colony_any.push_back(agent_any);
      if (mode_ == Mode::lulu) constraints.push_back(z3::implies(active && agent_any, any_of(ctx_, xs)));
      v.chosen[a] = xs;
      v.alternative[a] = ap.alternative[k];
    }
    const z3::expr any = any_of(ctx_, colony_any);

    // What a chosen program's rule r does, as selected on the snapshot.
    const auto selected = [&](std::uint32_t a, std::uint32_t p, std::uint32_t r, bool alternative) {
      const z3::expr& alt = v.alternative[a][p][r];
      return v.chosen[a][p] && (alternative ? alt : !alt);
    };

    if (mode_ == Mode::formal) {
      // A maximal set of (agent, program) pairs whose joint needs fit.
      constraints.push_back(z3::implies(active && any, [&] {
        std::vector<z3::expr> xs;
        for (std::uint32_t k = 0; k < col.agent_count; ++k) {
          const auto& x = v.chosen[col.first_agent + k];
          xs.insert(xs.end(), x.begin(), x.end());
        }
        return any_of(ctx_, xs);
      }()));
      // need[a][p]: (env, object) -> wide count taken
      std::vector<std::pair<EnvId, ObjectId>> keys;
      for (std::uint32_t k = 0; k < col.agent_count; ++k) {
        const auto& agent = m.agents()[col.first_agent + k];
        for (std::uint32_t p = 0; p < agent.program_count; ++p) {
          const auto& prog = m.programs()[agent.first_program + p];
          for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
            const CompiledRule& rule = m.rules()[prog.first_rule + r];
            for (const CompiledSimpleRule* x : {&rule.first, &rule.alternative}) {
              if (x == &rule.alternative && !rule.checking) continue;
              if (x->is_swap() && x->rhs != m.elementary_of(x->env)) keys.emplace_back(x->env, x->rhs);
            }
          }
        }
      }
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      // per key: the need of every (agent, program) as selected on the snapshot
      const auto need_of = [&](std::uint32_t a, std::uint32_t p, EnvId env, ObjectId o) {
        const auto& prog = m.programs()[m.agents()[a].first_program + p];
        z3::expr n = counts_.wide_lit(0);
        for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
          const CompiledRule& rule = m.rules()[prog.first_rule + r];
          const auto takes = [&](const CompiledSimpleRule& x) { return x.is_swap() && x.env == env && x.rhs == o; };
          const bool f = takes(rule.first), g = rule.checking && takes(rule.alternative);
          if (!f && !g) continue;
          const z3::expr& alt = v.alternative[a][p][r];
          const z3::expr cond = f && g ? ctx_.bool_val(true) : f ? !alt : alt;
          n = n + z3::ite(cond, counts_.wide_lit(1), counts_.wide_lit(0));
        }
        return n.simplify();
      };
      std::vector<z3::expr> remaining;
      for (const auto& [env, o] : keys) {
        z3::expr joint = counts_.wide_lit(0);
        for (std::uint32_t k = 0; k < col.agent_count; ++k) {
          const std::uint32_t a = col.first_agent + k;
          for (std::uint32_t p = 0; p < m.agents()[a].program_count; ++p) {
            joint = joint + z3::ite(v.chosen[a][p], need_of(a, p, env, o), counts_.wide_lit(0));
          }
        }
        const z3::expr have = counts_.wide(cur.env[env][o]);
        constraints.push_back(z3::implies(active, counts_.wide_le(joint, have)));
        remaining.push_back(have - joint);
      }
      // no idle agent could still run a program with what is left
      for (std::uint32_t k = 0; k < col.agent_count; ++k) {
        const std::uint32_t a = col.first_agent + k;
        const z3::expr idle = !any_of(ctx_, v.chosen[a]);
        for (std::uint32_t p = 0; p < m.agents()[a].program_count; ++p) {
          std::vector<z3::expr> fits;
          for (std::size_t i = 0; i < keys.size(); ++i) {
            fits.push_back(counts_.wide_le(need_of(a, p, keys[i].first, keys[i].second), remaining[i]));
          }
          constraints.push_back(z3::implies(active && idle && ap.app[k][p], !all_of(ctx_, fits)));
        }
      }
    }

    // Execution, agents in B order, rules in program order, against the
    // configuration as changed so far: an environment object taken when
    // none is left is an error, and ends the step (what follows is not
    // run); a count passing 255 wraps (bit-vectors), and the step goes on.
    State next = cur;
    for (std::uint32_t k = 0; k < col.agent_count; ++k) {
      const std::uint32_t a = col.first_agent + k;
      const auto& agent = m.agents()[a];
      for (std::uint32_t r = 0; r < agent.capacity; ++r) {
        // what rule r of the chosen program takes from and puts into each environment
        std::map<std::pair<EnvId, ObjectId>, std::pair<std::vector<z3::expr>, std::vector<z3::expr>>> moves;
        for (std::uint32_t p = 0; p < agent.program_count; ++p) {
          const auto& prog = m.programs()[agent.first_program + p];
          if (r >= prog.rule_count) continue;
          const CompiledRule& rule = m.rules()[prog.first_rule + r];
          for (bool alternative : {false, true}) {
            if (alternative && !rule.checking) continue;
            const CompiledSimpleRule& x = alternative ? rule.alternative : rule.first;
            if (!x.is_swap()) continue;
            const z3::expr when = rule.checking ? selected(a, p, r, alternative) : v.chosen[a][p];
            const ObjectId e = m.elementary_of(x.env);
            if (x.rhs != e) moves[{x.env, x.rhs}].first.push_back(when);
            if (x.lhs != e) moves[{x.env, x.lhs}].second.push_back(when);
          }
        }
        for (auto& [key, move] : moves) {  // takes first: a rule takes its right side, then puts its left side
          if (move.first.empty()) continue;
          z3::expr& value = next.env[key.first][key.second];
          const z3::expr t = any_of(ctx_, move.first);
          if (!break_error_check_) failed_so_far = failed_so_far || (t && value == counts_.lit(0));
          value = z3::ite(t, value - counts_.lit(1), value);
        }
        for (auto& [key, move] : moves) {
          if (move.second.empty()) continue;
          z3::expr& value = next.env[key.first][key.second];
          const z3::expr u = any_of(ctx_, move.second);
          if (counts_.bv()) wrapped_so_far = wrapped_so_far || (!failed_so_far && u && value == counts_.lit(255));
          value = z3::ite(u, value + counts_.lit(1), value);
        }
      }
    }
    // the agents' own objects: each chosen rule turns its left side into its right side
    for (std::uint32_t k = 0; k < col.agent_count; ++k) {
      const std::uint32_t a = col.first_agent + k;
      const auto& agent = m.agents()[a];
      std::vector<z3::expr> delta(m.objects().size(), counts_.lit(0));
      std::vector<bool> touched(m.objects().size(), false);
      for (std::uint32_t p = 0; p < agent.program_count; ++p) {
        const auto& prog = m.programs()[agent.first_program + p];
        for (std::uint32_t r = 0; r < prog.rule_count; ++r) {
          const CompiledRule& rule = m.rules()[prog.first_rule + r];
          for (bool alternative : {false, true}) {
            if (alternative && !rule.checking) continue;
            const CompiledSimpleRule& x = alternative ? rule.alternative : rule.first;
            if (x.lhs == x.rhs) continue;
            const z3::expr when = rule.checking ? selected(a, p, r, alternative) : v.chosen[a][p];
            delta[x.lhs] = delta[x.lhs] - z3::ite(when, counts_.lit(1), counts_.lit(0));
            delta[x.rhs] = delta[x.rhs] + z3::ite(when, counts_.lit(1), counts_.lit(0));
            touched[x.lhs] = touched[x.rhs] = true;
          }
        }
      }
      for (ObjectId o = 0; o < m.objects().size(); ++o) {
        if (touched[o]) next.agent[a][o] = cur.agent[a][o] + delta[o];
      }
    }
    if (skips_halted()) next.halted[c] = cur.halted[c] || !any;
    cur = next;
  }

  // The successor: the configuration the colonies leave; after an error,
  // the one before the step, marked error; a terminal one repeats.
  // A count that wrapped before the error: the wrap is the finding.
  const z3::expr wrapped = wrapped_so_far;
  const z3::expr failed = failed_so_far && !wrapped;
  for (std::size_t a = 0; a < to.agent.size(); ++a) {
    for (std::size_t o = 0; o < to.agent[a].size(); ++o) {
      if (!agent_can_[a][o]) continue;
      constraints.push_back(to.agent[a][o] ==
                            z3::ite(real && !failed, cur.agent[a][o], from.agent[a][o]));
    }
  }
  for (std::size_t e = 0; e < to.env.size(); ++e) {
    for (std::size_t o = 0; o < to.env[e].size(); ++o) {
      if (!env_can_[e][o]) continue;
      constraints.push_back(to.env[e][o] == z3::ite(real && !failed, cur.env[e][o], from.env[e][o]));
    }
  }
  for (std::size_t c = 0; c < to.halted.size(); ++c) {
    if (!skips_halted()) continue;
    constraints.push_back(to.halted[c] == z3::ite(real && !failed, cur.halted[c], from.halted[c]));
  }
  constraints.push_back(to.error == z3::ite(real, failed, from.error));
  if (counts_.bv()) constraints.push_back(to.wrapped == z3::ite(real, wrapped, from.wrapped));
  return v;
}

model::Configuration Encoding::decode(const z3::model& mdl, const State& s) const {
  const auto& m = model_;
  model::Configuration c;
  c.words.assign(m.word_count(), 0);
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    std::uint32_t slot = 0;
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      const std::uint64_t n = counts_.value(mdl, s.agent[a][o]);
      for (std::uint64_t i = 0; i < n; ++i) {
        if (slot == agent.capacity) {
          throw InternalError(fmt::format("the solver gave agent '{}' more than its {} objects", agent.name,
                                          agent.capacity));
        }
        c.words[agent.first_slot + slot++] = o;
      }
    }
    if (slot != agent.capacity) {
      throw InternalError(fmt::format("the solver gave agent '{}' {} objects, not {}", agent.name, slot,
                                      agent.capacity));
    }
  }
  for (EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      c.words[m.env_word(env, o)] = static_cast<std::uint32_t>(counts_.value(mdl, s.env[env][o]));
    }
  }
  for (std::uint32_t col = 0; col < m.colonies().size(); ++col) {
    c.words[m.halted_word(col)] = mdl.eval(s.halted[col], true).is_true() ? 1 : 0;
  }
  c.words[m.status_word()] = mdl.eval(s.error, true).is_true() ? 1 : 0;
  return c;
}

std::vector<model::AgentChoice> Encoding::decode_choice(const z3::model& mdl, const StepVars& v) const {
  std::vector<model::AgentChoice> out(model_.agents().size());
  for (std::size_t a = 0; a < v.chosen.size(); ++a) {
    for (std::size_t p = 0; p < v.chosen[a].size(); ++p) {
      if (!mdl.eval(v.chosen[a][p], true).is_true()) continue;
      out[a].program = static_cast<std::int32_t>(p);
      for (std::size_t r = 0; r < v.alternative[a][p].size(); ++r) {
        if (mdl.eval(v.alternative[a][p][r], true).is_true()) out[a].alternatives |= std::uint64_t{1} << r;
      }
    }
  }
  return out;
}

}  // namespace xpmc::smt::detail
