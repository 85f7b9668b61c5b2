#include "xpmc/model/step.hpp"

#include <algorithm>
#include <stdexcept>

namespace xpmc::model {

std::string_view to_string(StepStatus status) noexcept {
  switch (status) {
    case StepStatus::finished: return "finished";
    case StepStatus::halted: return "halted";
    case StepStatus::error: return "error";
  }
  return "?";
}

void append_label(StepStatus status, std::span<const AgentChoice> choice, const StepError& error,
                  std::vector<std::uint32_t>& out) {
  out.push_back(static_cast<std::uint32_t>(status));
  for (const AgentChoice& c : choice) {
    out.push_back(static_cast<std::uint32_t>(c.program + 1));
    out.push_back(static_cast<std::uint32_t>(c.alternatives));
    out.push_back(static_cast<std::uint32_t>(c.alternatives >> 32));
  }
  if (status == StepStatus::error) {
    out.insert(out.end(), {error.agent, error.program, error.rule, error.object, error.env,
                           error.in_agent ? 1u : 0u});
  }
}

StepLabel read_step_label(std::span<const std::uint32_t> words, std::size_t& at, std::size_t agents) {
  auto next = [&] {
    if (at >= words.size()) throw std::invalid_argument("a step label ends early");
    return words[at++];
  };
  StepLabel label;
  const std::uint32_t status = next();
  if (status > static_cast<std::uint32_t>(StepStatus::error)) throw std::invalid_argument("a step label's status");
  label.status = static_cast<StepStatus>(status);
  label.choice.resize(agents);
  for (AgentChoice& c : label.choice) {
    c.program = static_cast<std::int32_t>(next()) - 1;
    const std::uint64_t low = next();
    c.alternatives = low | (std::uint64_t{next()} << 32);
  }
  if (label.status == StepStatus::error) {
    StepError& e = label.error;
    e.agent = next();
    e.program = next();
    e.rule = next();
    e.object = next();
    e.env = next();
    e.in_agent = next() != 0;
  }
  return label;
}

std::uint64_t Random::below(std::uint64_t bound) {
  // Rejection sampling on the top of the range: unbiased, and the same
  // sequence wherever std::mt19937_64 is (the standard fixes it).
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % bound);
  std::uint64_t x = engine_();
  while (x >= limit) x = engine_();
  return x % bound;
}

Stepper::Stepper(const CompiledModel& model, Mode mode) : model_(model), mode_(mode) {
  options_.resize(model.programs().size());
  option_count_.assign(model.agents().size(), 0);
  choice_.resize(model.agents().size());
  std::uint32_t max_capacity = 0;
  for (const auto& a : model.agents()) max_capacity = std::max(max_capacity, a.capacity);
  lhs_scratch_.resize(max_capacity);
  req_scratch_.resize(max_capacity);
  sets_.resize(model.colonies().size());
  set_count_.assign(model.colonies().size(), 0);
  set_scratch_.resize(model.agents().size());
  level_state_.resize(model.colonies().size());
  for (auto& c : level_state_) c.words.resize(model.word_count());
  remaining_.words.resize(model.word_count());
  max_capacity_ = std::max<std::uint32_t>(max_capacity, 1);
  needs_.resize(model.programs().size() * max_capacity_);
  need_count_.assign(model.programs().size(), 0);
  uncontended_.assign(model.programs().size(), 0);
}

bool Stepper::in_agent(const CompiledAgent& agent, const Configuration& c, ObjectId object) const {
  const auto* begin = c.words.data() + agent.first_slot;
  return std::find(begin, begin + agent.capacity, object) != begin + agent.capacity;
}

bool Stepper::present(const CompiledSimpleRule& rule, const Configuration& c) const {
  return rule.rhs == model_.elementary_of(rule.env) || c.words[model_.env_word(rule.env, rule.rhs)] != 0;
}

bool Stepper::applicable_alone(const CompiledAgent& agent, const CompiledSimpleRule& rule,
                               const Configuration& c) const {
  return in_agent(agent, c, rule.lhs) && (!rule.is_swap() || present(rule, c));
}

// semantics.md section 4: selects each rule (a checking rule's alternative
// on the snapshot), then checks the aggregate: the selected left sides fit
// the agent, the selected right sides (e aside) fit their environments.
bool Stepper::check_program(const CompiledAgent& agent, std::uint32_t program, const Configuration& c,
                            AgentChoice& out) {
  const CompiledProgram& p = model_.programs()[agent.first_program + program];
  out.program = static_cast<std::int32_t>(program);
  out.alternatives = 0;
  std::uint32_t nl = 0, nr = 0;
  for (std::uint32_t r = 0; r < p.rule_count; ++r) {
    const CompiledRule& rule = model_.rules()[p.first_rule + r];
    const CompiledSimpleRule* selected = &rule.first;
    if (!rule.checking) {
      if (!applicable_alone(agent, rule.first, c)) return false;
    } else if (mode_ == Mode::lulu) {
      // Lulu's quirk: r1 stays selected unless it is a swap whose right side
      // is absent, even when its left side is not in the agent.
      if (!in_agent(agent, c, rule.first.lhs) && !in_agent(agent, c, rule.alternative.lhs)) return false;
      if (rule.first.is_swap() && !present(rule.first, c)) {
        if (rule.alternative.is_swap() && !present(rule.alternative, c)) return false;
        selected = &rule.alternative;
      }
    } else {
      if (!applicable_alone(agent, rule.first, c)) {
        if (!applicable_alone(agent, rule.alternative, c)) return false;
        selected = &rule.alternative;
      }
    }
    if (selected == &rule.alternative) out.alternatives |= std::uint64_t{1} << r;
    lhs_scratch_[nl++] = selected->lhs;
    if (selected->is_swap() && selected->rhs != model_.elementary_of(selected->env)) {
      req_scratch_[nr++] = Requirement{selected->env, selected->rhs};
    }
  }
  const auto* slots = c.words.data() + agent.first_slot;
  for (std::uint32_t i = 0; i < nl; ++i) {
    const ObjectId o = lhs_scratch_[i];
    if (std::find(lhs_scratch_.data(), lhs_scratch_.data() + i, o) != lhs_scratch_.data() + i) continue;
    const auto need = std::count(lhs_scratch_.data() + i, lhs_scratch_.data() + nl, o);
    if (std::count(slots, slots + agent.capacity, o) < need) return false;
  }
  for (std::uint32_t i = 0; i < nr; ++i) {
    const Requirement q = req_scratch_[i];
    bool seen = false;
    for (std::uint32_t j = 0; j < i; ++j) seen = seen || (req_scratch_[j].env == q.env && req_scratch_[j].object == q.object);
    if (seen) continue;
    std::uint32_t need = 0;
    for (std::uint32_t j = i; j < nr; ++j) need += req_scratch_[j].env == q.env && req_scratch_[j].object == q.object;
    if (c.words[model_.env_word(q.env, q.object)] < need) return false;
  }
  return true;
}

std::span<const AgentChoice> Stepper::applicable(std::uint32_t agent, const Configuration& config) {
  const CompiledAgent& a = model_.agents()[agent];
  std::uint32_t k = 0;
  for (std::uint32_t p = 0; p < a.program_count; ++p) {
    if (!check_program(a, p, config, options_[a.first_program + k])) continue;
    if (mode_ == Mode::formal) cache_requirements(a, a.first_program + k);
    ++k;
  }
  option_count_[agent] = k;
  return {options_.data() + a.first_program, k};
}

// Mode formal: the environment objects option `slot` takes, as (env,
// object, count) with no repeats, kept beside the option.
void Stepper::cache_requirements(const CompiledAgent& agent, std::uint32_t slot) {
  const std::uint32_t nr = requirements(agent, options_[slot]);
  Need* out = needs_.data() + static_cast<std::size_t>(slot) * max_capacity_;
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < nr; ++i) {
    std::uint32_t j = 0;
    while (j < n && !(out[j].env == req_scratch_[i].env && out[j].object == req_scratch_[i].object)) ++j;
    if (j == n) out[n++] = Need{req_scratch_[i].env, req_scratch_[i].object, 0};
    ++out[j].count;
  }
  need_count_[slot] = n;
}

bool Stepper::collect_options(std::uint32_t colony, const Configuration& c) {
  const CompiledColony& col = model_.colonies()[colony];
  bool any = false;
  for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
    any = !applicable(a, c).empty() || any;
  }
  return any;
}

// Lulu skips a colony that halted in every later step (section 6); a lone
// colony that halts ends the run, so it needs no flag.
void Stepper::mark_halted(std::uint32_t colony, Configuration& c) const {
  if (mode_ == Mode::lulu && model_.colonies().size() > 1) c.words[model_.halted_word(colony)] = 1;
}

// An error step's successor: the configuration before the step, marked error.
void Stepper::mark_error(const Configuration& from, Configuration& to) const {
  to.words = from.words;
  to.words[model_.status_word()] = static_cast<std::uint32_t>(RunStatus::error);
}

// The non-e right sides a choice takes from environments, into req_scratch_.
std::uint32_t Stepper::requirements(const CompiledAgent& agent, const AgentChoice& choice) {
  const CompiledProgram& p = model_.programs()[agent.first_program + static_cast<std::uint32_t>(choice.program)];
  std::uint32_t nr = 0;
  for (std::uint32_t r = 0; r < p.rule_count; ++r) {
    const CompiledRule& rule = model_.rules()[p.first_rule + r];
    const CompiledSimpleRule& s = (choice.alternatives >> r) & 1 ? rule.alternative : rule.first;
    if (s.is_swap() && s.rhs != model_.elementary_of(s.env)) req_scratch_[nr++] = Requirement{s.env, s.rhs};
  }
  return nr;
}

// Runs one agent's chosen program, rule by rule, against `c` as already
// changed by earlier agents (semantics.md section 5, step 2).
bool Stepper::execute(std::uint32_t agent, const AgentChoice& choice, Configuration& c, StepError& error) const {
  const CompiledAgent& a = model_.agents()[agent];
  const CompiledProgram& p = model_.programs()[a.first_program + static_cast<std::uint32_t>(choice.program)];
  auto* slots = c.words.data() + a.first_slot;
  for (std::uint32_t r = 0; r < p.rule_count; ++r) {
    const CompiledRule& rule = model_.rules()[p.first_rule + r];
    const CompiledSimpleRule& s = (choice.alternatives >> r) & 1 ? rule.alternative : rule.first;
    auto* slot = std::find(slots, slots + a.capacity, s.lhs);
    if (slot == slots + a.capacity) {
      error = StepError{agent, static_cast<std::uint32_t>(choice.program), r, s.lhs, s.env, true};
      return false;
    }
    if (s.is_swap()) {
      const ObjectId e = model_.elementary_of(s.env);
      if (s.rhs != e) {
        auto& count = c.words[model_.env_word(s.env, s.rhs)];
        if (count == 0) {
          error = StepError{agent, static_cast<std::uint32_t>(choice.program), r, s.rhs, s.env, false};
          return false;
        }
        --count;
      }
      if (s.lhs != e) ++c.words[model_.env_word(s.env, s.lhs)];
    }
    *slot = s.rhs;
  }
  std::sort(slots, slots + a.capacity);
  return true;
}

bool Stepper::execute_colony(std::uint32_t colony, Configuration& c, StepError& error) const {
  const CompiledColony& col = model_.colonies()[colony];
  for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
    if (choice_[a].program >= 0 && !execute(a, choice_[a], c, error)) return false;
  }
  return true;
}

// Mode formal: every set of (agent, program) pairs whose joint requirements
// fit the snapshot and that no idle agent could join. Options come from
// collect_options on the same snapshot. An agent is tried idle only when it
// could end up unable to join: not when one of its options fits now and
// needs nothing a later agent of the colony could take.
void Stepper::formal_sets(std::uint32_t colony, const Configuration& snapshot) {
  const CompiledColony& col = model_.colonies()[colony];
  set_count_[colony] = 0;
  remaining_.words = snapshot.words;
  const std::uint32_t end = col.first_agent + col.agent_count;
  for (std::uint32_t a = col.first_agent; a < end; ++a) {
    const std::uint32_t first = model_.agents()[a].first_program;
    for (std::uint32_t i = 0; i < option_count_[a]; ++i) {
      const Need* mine = needs_.data() + static_cast<std::size_t>(first + i) * max_capacity_;
      bool free = true;
      for (std::uint32_t b = a + 1; b < end && free; ++b) {
        const std::uint32_t bf = model_.agents()[b].first_program;
        for (std::uint32_t j = 0; j < option_count_[b] && free; ++j) {
          const Need* theirs = needs_.data() + static_cast<std::size_t>(bf + j) * max_capacity_;
          for (std::uint32_t x = 0; x < need_count_[first + i] && free; ++x) {
            for (std::uint32_t y = 0; y < need_count_[bf + j] && free; ++y) {
              free = !(mine[x].env == theirs[y].env && mine[x].object == theirs[y].object);
            }
          }
        }
      }
      uncontended_[first + i] = free;
    }
  }
  formal_dfs(colony, col.first_agent, remaining_);
}

// The choice of the k-th agent of `colony` in its maximal set `set`.
AgentChoice Stepper::set_choice(std::uint32_t colony, std::uint32_t set, std::uint32_t k) const {
  const CompiledColony& col = model_.colonies()[colony];
  const std::int32_t opt = sets_[colony][set * col.agent_count + k];
  if (opt < 0) return AgentChoice{};
  return options_[model_.agents()[col.first_agent + k].first_program + static_cast<std::uint32_t>(opt)];
}

bool Stepper::fits(std::uint32_t slot, const Configuration& remaining) const {
  const Need* needs = needs_.data() + static_cast<std::size_t>(slot) * max_capacity_;
  for (std::uint32_t i = 0; i < need_count_[slot]; ++i) {
    if (remaining.words[model_.env_word(needs[i].env, needs[i].object)] < needs[i].count) return false;
  }
  return true;
}

void Stepper::take(std::uint32_t slot, Configuration& remaining, bool give_back) const {
  const Need* needs = needs_.data() + static_cast<std::size_t>(slot) * max_capacity_;
  for (std::uint32_t i = 0; i < need_count_[slot]; ++i) {
    auto& w = remaining.words[model_.env_word(needs[i].env, needs[i].object)];
    w = give_back ? w + needs[i].count : w - needs[i].count;
  }
}

void Stepper::formal_dfs(std::uint32_t colony, std::uint32_t agent, Configuration& remaining) {
  const CompiledColony& col = model_.colonies()[colony];
  if (agent == col.first_agent + col.agent_count) {
    bool any = false;
    for (std::uint32_t a = col.first_agent; a < agent; ++a) {
      if (set_scratch_[a] >= 0) {
        any = true;
        continue;
      }
      const std::uint32_t first = model_.agents()[a].first_program;
      for (std::uint32_t i = 0; i < option_count_[a]; ++i) {
        if (fits(first + i, remaining)) return;  // an idle agent could join: not maximal
      }
    }
    if (!any) return;
    auto& sets = sets_[colony];
    const std::size_t need = (set_count_[colony] + 1) * col.agent_count;
    if (sets.size() < need) sets.resize(std::max(need, 2 * sets.size()));
    std::copy(set_scratch_.begin() + col.first_agent, set_scratch_.begin() + col.first_agent + col.agent_count,
              sets.begin() + static_cast<std::ptrdiff_t>(set_count_[colony] * col.agent_count));
    ++set_count_[colony];
    return;
  }
  const std::uint32_t first = model_.agents()[agent].first_program;
  bool may_idle = true;
  for (std::uint32_t i = 0; i < option_count_[agent]; ++i) {
    if (!fits(first + i, remaining)) continue;
    if (uncontended_[first + i]) may_idle = false;
    take(first + i, remaining, false);
    set_scratch_[agent] = static_cast<std::int32_t>(i);
    formal_dfs(colony, agent + 1, remaining);
    take(first + i, remaining, true);
  }
  if (!may_idle) return;
  set_scratch_[agent] = -1;
  formal_dfs(colony, agent + 1, remaining);
}

namespace {

std::uint64_t hash_words(const std::vector<std::uint32_t>& words, StepStatus status) {
  // Four independent lanes, so the multiplications overlap instead of
  // waiting on each other; mixed together at the end.
  constexpr std::uint64_t k = 0xff51afd7ed558ccdull;
  std::uint64_t h[4] = {0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(status), 0xc2b2ae3d27d4eb4full,
                        0x165667b19e3779f9ull, 0x27d4eb2f165667c5ull};
  const std::size_t n = words.size();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (std::size_t l = 0; l < 4; ++l) {
      const std::uint64_t w = (std::uint64_t{words[i + 2 * l]} << 32) | words[i + 2 * l + 1];
      h[l] = (h[l] ^ w) * k;
      h[l] ^= h[l] >> 29;
    }
  }
  for (; i < n; ++i) {
    h[0] = (h[0] ^ words[i]) * k;
    h[0] ^= h[0] >> 29;
  }
  std::uint64_t out = h[0];
  for (std::size_t l = 1; l < 4; ++l) {
    out = (out ^ h[l]) * k;
    out ^= out >> 32;
  }
  return out;
}

}  // namespace

// Adds a successor, merging it with an equal one found through an
// open-addressing table of result indices (stamped per enumeration, so it
// is never cleared).
void Stepper::emit(StepStatus status, const Configuration& c, double probability, const StepError* error) {
  const std::uint64_t h = hash_words(c.words, status);
  const std::size_t words = model_.word_count();
  const std::size_t agents = model_.agents().size();
  auto stored = [&](std::size_t i) { return result_words_.data() + i * words; };
  if (table_.size() < 2 * (result_count_ + 1)) {
    // grow (power of two) and re-insert what this enumeration already has
    std::size_t size = std::max<std::size_t>(64, table_.size() * 2);
    while (size < 2 * (result_count_ + 1)) size *= 2;
    table_.assign(size, Slot{});
    ++stamp_;
    for (std::size_t i = 0; i < result_count_; ++i) {
      std::size_t at = result_hash_[i] & (table_.size() - 1);
      while (table_[at].stamp == stamp_) at = (at + 1) & (table_.size() - 1);
      table_[at] = Slot{stamp_, static_cast<std::uint32_t>(i)};
    }
  }
  std::size_t at = h & (table_.size() - 1);
  for (; table_[at].stamp == stamp_; at = (at + 1) & (table_.size() - 1)) {
    const std::size_t i = table_[at].index;
    if (result_hash_[i] == h && results_[i].status == status &&
        std::equal(c.words.begin(), c.words.end(), stored(i))) {
      results_[i].probability += probability;
      return;
    }
  }
  const std::size_t i = result_count_++;
  if (i == results_.size()) {
    results_.emplace_back();
    result_hash_.emplace_back();
    if (result_words_.size() < (i + 1) * words) result_words_.resize(std::max(result_words_.size() * 2, (i + 1) * words));
    if (result_choices_.size() < (i + 1) * agents) {
      result_choices_.resize(std::max(result_choices_.size() * 2, (i + 1) * agents));
    }
  }
  table_[at] = Slot{stamp_, static_cast<std::uint32_t>(i)};
  result_hash_[i] = h;
  std::copy(c.words.begin(), c.words.end(), stored(i));
  std::copy(choice_.begin(), choice_.end(), result_choices_.begin() + static_cast<std::ptrdiff_t>(i * agents));
  Successor& s = results_[i];
  s.status = status;
  s.probability = probability;
  s.error = error ? *error : StepError{};
}

void Stepper::level(std::uint32_t colony, const Configuration& state, double probability) {
  if (colony == model_.colonies().size()) {
    emit(StepStatus::finished, state, probability, nullptr);
    return;
  }
  const CompiledColony& col = model_.colonies()[colony];
  const auto idle = [&] {
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) choice_[a] = AgentChoice{};
  };
  if (mode_ == Mode::lulu && state.words[model_.halted_word(colony)] != 0) {
    idle();
    level(colony + 1, state, probability);
    return;
  }
  const bool any = collect_options(colony, state);
  Configuration& next = level_state_[colony];
  if (!any) {
    idle();
    next.words = state.words;
    mark_halted(colony, next);
    level(colony + 1, next, probability);
    return;
  }
  acted_ = true;
  StepError error;
  auto run = [&](double p) {
    next.words = state.words;
    if (!execute_colony(colony, next, error)) {
      mark_error(*from_, next);
      emit(StepStatus::error, next, p, &error);
      return;
    }
    level(colony + 1, next, p);
  };
  if (mode_ == Mode::formal) {
    formal_sets(colony, state);
    const std::uint32_t m = set_count_[colony];
    for (std::uint32_t s = 0; s < m; ++s) {
      for (std::uint32_t k = 0; k < col.agent_count; ++k) {
        const std::uint32_t a = col.first_agent + k;
        choice_[a] = set_choice(colony, s, k);
      }
      run(probability / m);
    }
    return;
  }
  // Mode lulu: every agent with options picks one independently.
  double p = probability;
  for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
    if (option_count_[a] != 0) p /= option_count_[a];
  }
  std::uint32_t* digits = reinterpret_cast<std::uint32_t*>(set_scratch_.data());  // odometer, one digit per agent
  for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) digits[a] = 0;
  for (;;) {
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
      choice_[a] = option_count_[a] == 0 ? AgentChoice{} : options_[model_.agents()[a].first_program + digits[a]];
    }
    run(p);
    std::uint32_t a = col.first_agent;
    for (; a < col.first_agent + col.agent_count; ++a) {
      if (option_count_[a] == 0) continue;
      if (++digits[a] < option_count_[a]) break;
      digits[a] = 0;
    }
    if (a == col.first_agent + col.agent_count) break;
  }
}

StepStatus Stepper::enumerate(const Configuration& from) {
  result_count_ = 0;
  ++stamp_;
  if (from.words[model_.status_word()] == static_cast<std::uint32_t>(RunStatus::error)) return StepStatus::error;
  from_ = &from;
  acted_ = false;
  level(0, from, 1.0);
  if (!acted_) {
    result_count_ = 0;
    return StepStatus::halted;
  }
  // The storage may have moved while it grew: point the results at it now.
  const std::size_t words = model_.word_count();
  const std::size_t agents = model_.agents().size();
  for (std::size_t i = 0; i < result_count_; ++i) {
    results_[i].words = {result_words_.data() + i * words, words};
    results_[i].choice = {result_choices_.data() + i * agents, agents};
  }
  return StepStatus::finished;
}

StepStatus Stepper::random_step(const Configuration& from, Random& random, Configuration& to,
                                std::vector<AgentChoice>& choice, StepError& error) {
  to.words = from.words;
  choice.assign(model_.agents().size(), AgentChoice{});
  if (from.words[model_.status_word()] == static_cast<std::uint32_t>(RunStatus::error)) return StepStatus::error;
  bool acted = false;
  for (std::uint32_t c = 0; c < model_.colonies().size(); ++c) {
    const CompiledColony& col = model_.colonies()[c];
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) choice_[a] = AgentChoice{};
    if (mode_ == Mode::lulu && to.words[model_.halted_word(c)] != 0) continue;
    if (!collect_options(c, to)) {
      mark_halted(c, to);
      continue;
    }
    acted = true;
    if (mode_ == Mode::lulu) {
      for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
        if (option_count_[a] == 0) continue;
        choice_[a] = options_[model_.agents()[a].first_program + random.below(option_count_[a])];
      }
    } else {
      formal_sets(c, to);
      const auto s = static_cast<std::uint32_t>(random.below(set_count_[c]));
      for (std::uint32_t k = 0; k < col.agent_count; ++k) {
        const std::uint32_t a = col.first_agent + k;
        choice_[a] = set_choice(c, s, k);
      }
    }
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) choice[a] = choice_[a];
    if (!execute_colony(c, to, error)) {
      mark_error(from, to);
      return StepStatus::error;
    }
  }
  if (!acted) {
    to.words = from.words;
    return StepStatus::halted;
  }
  return StepStatus::finished;
}

bool Stepper::apply(const Configuration& from, std::span<const AgentChoice> choice, Configuration& to,
                    StepStatus& status, StepError& error, std::string& why) {
  why.clear();
  if (choice.size() != model_.agents().size()) {
    why = "the choice names " + std::to_string(choice.size()) + " agents, the model has " +
          std::to_string(model_.agents().size());
    return false;
  }
  to.words = from.words;
  if (from.words[model_.status_word()] == static_cast<std::uint32_t>(RunStatus::error)) {
    why = "the configuration is an error state";
    return false;
  }
  bool acted = false;
  for (std::uint32_t c = 0; c < model_.colonies().size(); ++c) {
    const CompiledColony& col = model_.colonies()[c];
    const bool skipped = mode_ == Mode::lulu && to.words[model_.halted_word(c)] != 0;
    if (!skipped) collect_options(c, to);
    bool any = false;
    for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) {
      const AgentChoice& want = choice[a];
      const std::uint32_t k = skipped ? 0 : option_count_[a];
      any = any || k != 0;
      const AgentChoice* opts = options_.data() + model_.agents()[a].first_program;
      if (want.program < 0) {
        if (k != 0 && mode_ == Mode::lulu) {
          why = "agent '" + model_.agents()[a].name + "' idles but has an applicable program";
          return false;
        }
        choice_[a] = AgentChoice{};
        continue;
      }
      if (std::find(opts, opts + k, want) == opts + k) {
        why = "program " + std::to_string(want.program + 1) + " of agent '" + model_.agents()[a].name +
              "' is not applicable" + (want.alternatives != 0 ? " with the recorded alternatives" : "");
        return false;
      }
      choice_[a] = want;
    }
    if (skipped) continue;
    if (!any) {
      mark_halted(c, to);
      continue;
    }
    acted = true;
    if (mode_ == Mode::formal) {
      formal_sets(c, to);
      bool found = false;
      for (std::uint32_t s = 0; s < set_count_[c] && !found; ++s) {
        found = true;
        for (std::uint32_t k = 0; k < col.agent_count && found; ++k) {
          const std::uint32_t a = col.first_agent + k;
          found = set_choice(c, s, k) == choice[a];
        }
      }
      if (!found) {
        why = "the choices of colony '" + col.name + "' are not a maximal set that fits the environments";
        return false;
      }
      for (std::uint32_t a = col.first_agent; a < col.first_agent + col.agent_count; ++a) choice_[a] = choice[a];
    }
    if (!execute_colony(c, to, error)) {
      mark_error(from, to);
      status = StepStatus::error;
      return true;
    }
  }
  if (!acted) {
    why = "no agent can act: the configuration is halted";
    return false;
  }
  status = StepStatus::finished;
  return true;
}

}  // namespace xpmc::model
