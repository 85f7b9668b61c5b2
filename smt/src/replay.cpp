// Replaying what Z3 found through model::Stepper, and direct access to the
// encoding for cross-checks.
#include <fmt/format.h>

#include "encoding.hpp"
#include "xpmc/smt/bmc.hpp"

namespace xpmc::smt {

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
    // A bit-vector count that wrapped and was then found missing errs on
    // the robot where the unbounded step does not: the wrap comes first.
    const bool last = i + 1 == trace.steps.size();
    if (!same && !(bv && last && trace.terminal && status == model::StepStatus::finished)) {
      throw InternalError(fmt::format("step {} of the trace found by Z3 leads to {}, but the model's step gives {}",
                                      i + 1, model.to_text(claimed), model.to_text(to)));
    }
    if (wrapped) throw InternalError(fmt::format("the trace found by Z3 goes on after a count wrapped (step {})", i));
    wrapped = passes;
    claimed = to;
  }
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
