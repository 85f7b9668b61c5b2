// Replaying what Z3 found through model::Stepper, and direct access to the
// encoding for cross-checks.
#include <fmt/format.h>

#include <map>

#include "encoding.hpp"
#include "system.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::smt {

explorer::Trace as_trace(const Trace& trace) {
  explorer::Trace out;
  std::vector<std::uint32_t> label;
  if (trace.robot_states.empty()) {
    for (const auto& c : trace.configurations) out.states.push_back(c.words);
    for (const auto& step : trace.steps) {
      label.clear();
      model::append_label(step.status, step.choice, step.error, label);
      out.labels.push_back(label);
    }
  } else {
    out.states = trace.robot_states;
    for (const auto& tick : trace.ticks) {
      label.clear();
      kilobot::append_label(tick, label);
      out.labels.push_back(label);
    }
    for (const auto& tick : trace.swarm_ticks) {
      label.clear();
      kilobot::append_label(tick, label);
      out.labels.push_back(label);
    }
  }
  out.probabilities.assign(out.labels.size(), 0);
  out.terminal_loop = trace.terminal && !trace.wrapped;
  if (out.terminal_loop) out.loop_start = out.labels.size();
  return out;
}

namespace detail {

std::string count_past_in_step(const model::CompiledModel& m, std::vector<std::uint32_t> words,
                               std::span<const model::AgentChoice> choice, const model::StepError* error) {
  for (std::uint32_t a = 0; a < m.agents().size() && a < choice.size(); ++a) {
    if (choice[a].program < 0) continue;
    const auto& agent = m.agents()[a];
    const auto& program = m.programs()[agent.first_program + static_cast<std::uint32_t>(choice[a].program)];
    for (std::uint32_t r = 0; r < program.rule_count; ++r) {
      if (error && error->agent == a && error->rule == r) return {};  // the step fails here
      const model::CompiledRule& rule = m.rules()[program.first_rule + r];
      const model::CompiledSimpleRule& simple = (choice[a].alternatives >> r) & 1 ? rule.alternative : rule.first;
      if (!simple.is_swap()) continue;
      const model::ObjectId e = m.elementary_of(simple.env);
      if (simple.rhs != e) {
        auto& count = words[m.env_word(simple.env, simple.rhs)];
        if (count == 0) return {};  // an error the record did not name: nothing past 255 before it
        --count;
      }
      if (simple.lhs != e && ++words[m.env_word(simple.env, simple.lhs)] > 255) return count_past(m, words);
    }
  }
  return {};
}

std::string count_past_in_tick(const kilobot::RobotLoop& loop, std::span<const std::uint32_t> from,
                               const kilobot::TickRecord& record) {
  if (loop.is_fsm()) return {};
  const model::CompiledModel& m = loop.model();
  std::vector<std::uint32_t> words(from.begin(), from.begin() + m.word_count());
  // 1. each message's objects arrive in in_global_env
  for (model::ObjectId o : record.input.received) ++words[m.env_word(m.in_global_env(), o)];
  if (auto where = count_past(m, words); !where.empty()) return where + " as the tick's messages arrive";
  // 2. answers change agents only; 3. END empties out_global_env
  if (auto end = loop.end_object(); end && words[m.env_word(m.out_global_env(), *end)] != 0) {
    for (model::ObjectId o = 0; o < m.objects().size(); ++o) words[m.env_word(m.out_global_env(), o)] = 0;
  }
  // 4. the colony's step
  if (record.status == model::StepStatus::halted) return {};
  auto where = count_past_in_step(m, std::move(words), record.choice,
                                  record.status == model::StepStatus::error ? &record.error : nullptr);
  return where.empty() ? where : where + " in the colony's step";
}

}  // namespace detail

void replay(const model::CompiledModel& model, model::Mode mode, Theory theory, Trace& trace) {
  if (trace.configurations.empty() || trace.configurations.size() != trace.steps.size() + 1) {
    throw InternalError(fmt::format("a trace of {} configurations and {} steps", trace.configurations.size(),
                                    trace.steps.size()));
  }
  if (trace.configurations.front() != model.initial()) {
    throw InternalError("the trace found by Z3 does not start in the initial configuration: " +
                        model.to_text(trace.configurations.front()));
  }
  const bool bv = theory == Theory::bitvector;
  // Which words are environment counts (compared modulo 256 for bit-vectors).
  std::vector<bool> count_word(model.word_count(), false);
  for (model::EnvId env = 0; env < model.environment_count(); ++env) {
    for (model::ObjectId o = 0; o < model.objects().size(); ++o) count_word[model.env_word(env, o)] = true;
  }
  model::Stepper stepper(model, mode);
  model::Configuration to;
  bool wrapped = false;
  const bool claims_wrap = bv && trace.wrapped && !trace.steps.empty();
  trace.wrap.clear();
  trace.wrap_inside_step = false;
  trace.wrapped = false;
  for (std::size_t i = 0; i < trace.steps.size(); ++i) {
    TraceStep& step = trace.steps[i];
    const model::Configuration& from = trace.configurations[i];
    std::string why;
    model::StepStatus status{};
    if (!stepper.apply(from, step.choice, to, status, step.error, why)) {
      throw InternalError(fmt::format("step {} of the trace found by Z3 does not replay: {}", i + 1, why));
    }
    step.status = status;
    model::Configuration& claimed = trace.configurations[i + 1];
    bool same = to.words.size() == claimed.words.size();
    bool passes = false;  // a count past 255 (the bit-vector one wrapped)
    for (std::size_t w = 0; same && w < to.words.size(); ++w) {
      if (bv && count_word[w] && to.words[w] > 255) passes = true;
      if (to.words[w] == claimed.words[w]) continue;
      same = bv && count_word[w] && (to.words[w] & 0xffu) == claimed.words[w];
    }
    // The last step of a path that ends wrapped: a count passed 255 inside
    // it (and stayed there, or came back), which the bit-vector step took
    // as a wrap. Past the wrap its 8-bit counts are the robot's garbage (a
    // count that wrapped to 0 and is then taken errs there, where the
    // unbounded step does not), so the model's own step replaces Z3's.
    const bool last = i + 1 == trace.steps.size();
    if (claims_wrap && last) {
      std::string where = detail::count_past_in_step(model, from.words, step.choice,
                                                     status == model::StepStatus::error ? &step.error : nullptr);
      if (where.empty()) {
        throw InternalError(fmt::format("the trace found by Z3 ends with a count that wraps in step {}, but no count "
                                        "passes 255 in the model's step: {}",
                                        i + 1, model.to_text(to)));
      }
      if (!passes) {
        trace.wrap = fmt::format("{} in the middle of step {}", where, i + 1);
        trace.wrap_inside_step = true;
      }
      passes = true;
      same = true;
    }
    if (!same) {
      throw InternalError(fmt::format("step {} of the trace found by Z3 leads to {}, but the model's step gives {}",
                                      i + 1, model.to_text(claimed), model.to_text(to)));
    }
    if (wrapped) throw InternalError(fmt::format("the trace found by Z3 goes on after a count wrapped (step {})", i));
    wrapped = passes;
    claimed = to;
  }
  trace.wrapped = wrapped;
  // A terminal end must be one for the model too.
  if (trace.terminal && !wrapped) {
    const model::Configuration& last = trace.configurations.back();
    const auto status = stepper.enumerate(last);
    if (status == model::StepStatus::finished) {
      throw InternalError("the trace found by Z3 ends in " + model.to_text(last) +
                          " as a terminal configuration, but the model can step from it");
    }
  }
}

struct Unrolling::Impl {
  z3::context ctx;
  detail::Encoding enc;
  // one step from a free state, and the path from the initial configuration,
  // each on a solver of its own; queries push and pop
  z3::solver step_solver, path_solver;
  detail::State from, to;
  z3::expr is_halted;
  std::vector<detail::State> path;

  Impl(const model::CompiledModel& model, model::Mode mode, Theory theory)
      : enc(ctx, model, mode, theory), step_solver(ctx), path_solver(ctx), from(enc.fresh("f_")), to(enc.fresh("g_")),
        is_halted(enc.halted(from)) {
    z3::expr_vector c(ctx);
    const detail::StepVars v = enc.step(from, to, "u_", c);
    for (unsigned i = 0; i < c.size(); ++i) step_solver.add(c[i]);
    step_solver.add(enc.well_formed(from));
    real = std::make_unique<z3::expr>(v.real);
    path.push_back(enc.fresh("s0_"));
    path_solver.add(enc.is(path[0], model.initial()));
  }
  std::unique_ptr<z3::expr> real;

  void extend_to(std::uint32_t depth) {
    while (path.size() <= depth) {
      const std::size_t j = path.size();
      path.push_back(enc.fresh(fmt::format("s{}_", j)));
      z3::expr_vector c(ctx);
      enc.step(path[j - 1], path[j], fmt::format("t{}_", j), c);
      for (unsigned i = 0; i < c.size(); ++i) path_solver.add(c[i]);
    }
  }

  // Every value of `s` the solver allows, decoded, or nothing past `limit`.
  std::optional<std::vector<model::Configuration>> all(z3::solver& solver, const detail::State& s, std::size_t limit) {
    std::vector<model::Configuration> out;
    while (solver.check() == z3::sat) {
      if (out.size() == limit) return std::nullopt;
      const z3::model m = solver.get_model();
      out.push_back(enc.decode(m, s));
      z3::expr_vector differs(ctx);
      for (const auto& v : s.vars) differs.push_back(v != m.eval(v, true));
      solver.add(z3::mk_or(differs));
    }
    return out;
  }
};

Unrolling::Unrolling(const model::CompiledModel& model, model::Mode mode, Theory theory)
    : impl_(std::make_unique<Impl>(model, mode, theory)) {}
Unrolling::~Unrolling() = default;

std::optional<std::vector<model::Configuration>> Unrolling::configurations_at(std::uint32_t depth, std::size_t limit) {
  impl_->extend_to(depth);
  impl_->path_solver.push();
  auto out = impl_->all(impl_->path_solver, impl_->path[depth], limit);
  impl_->path_solver.pop();
  return out;
}

std::vector<model::Configuration> Unrolling::successors(const model::Configuration& from, std::size_t limit) {
  z3::solver& solver = impl_->step_solver;
  solver.push();
  solver.add(impl_->enc.is(impl_->from, from));
  solver.add(*impl_->real);
  auto out = impl_->all(solver, impl_->to, limit);
  solver.pop();
  return out ? std::move(*out) : std::vector<model::Configuration>{};
}

bool Unrolling::halted(const model::Configuration& from) {
  z3::solver& solver = impl_->step_solver;
  solver.push();
  solver.add(impl_->enc.is(impl_->from, from));
  solver.add(impl_->is_halted);
  const bool out = solver.check() == z3::sat;
  solver.pop();
  return out;
}

}  // namespace xpmc::smt
