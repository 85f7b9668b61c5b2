// Properties of Stepper over ~300 randomly generated small colonies and
// P swarms (fixed seeds, so every run checks the same models), at random
// reachable configurations, in both modes:
//   - enumerate() gives exactly the successors, with the probabilities, of a
//     naive reference written here from semantics.md sections 4-6;
//   - the probabilities sum to 1;
//   - random_step is halted exactly when enumerate is, always lands on a
//     listed successor, and reaches every listed successor for some seed;
//   - apply() accepts every successor's recorded choice and gives the same
//     configuration (and the same error);
//   - a step keeps every agent at n objects.
#include <algorithm>
#include <cstdint>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "generated_models.hpp"
#include "model_testing.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/step.hpp"

namespace {

using namespace xpmc::model;
namespace xt = xpmc::testing;
using xt::GAgent;
using xt::GColony;
using xt::GModel;
using xt::GProgram;
using xt::GRule;
using xt::GSimple;
using xt::Generator;
using xt::text_of;

// ---------------------------------------------------------------------------
// The reference: multisets of names, the rules read literally.

struct RState {
  std::vector<std::map<std::string, int>> agents;  // C order, then B order
  std::vector<std::map<std::string, int>> envs;    // colony envs in C order, global, in, out
  std::vector<bool> halted;
  bool error = false;
};

std::string key(const GModel& g, const RState& s) {
  auto counts = [](const std::map<std::string, int>& m) {
    std::string out;
    for (const auto& [name, n] : m) {
      if (n == 0) continue;
      if (!out.empty()) out += ' ';
      out += name + (n == 1 ? "" : "*" + std::to_string(n));
    }
    return out;
  };
  std::string out;
  std::size_t a = 0;
  for (std::size_t c = 0; c < g.colonies.size(); ++c) {
    for (const auto& agent : g.colonies[c].agents) out += agent.name + "{" + counts(s.agents[a++]) + "} ";
    out += g.colonies[c].name + ".env{" + counts(s.envs[c]) + "} ";
  }
  const std::size_t k = g.colonies.size();
  out += "global{" + counts(s.envs[k]) + "} in{" + counts(s.envs[k + 1]) + "} out{" + counts(s.envs[k + 2]) + "}";
  for (std::size_t c = 0; c < k; ++c) {
    if (s.halted[c]) out += " " + g.colonies[c].name + "(halted)";
  }
  if (s.error) out += " !error";
  return out;
}

RState initial_state(const GModel& g) {
  RState s;
  for (const auto& col : g.colonies) {
    for (const auto& agent : col.agents) {
      s.agents.emplace_back();
      for (const auto& o : agent.objects) ++s.agents.back()[o];
    }
  }
  auto env = [](const std::vector<std::string>& items) {
    std::map<std::string, int> m;
    for (const auto& o : items) {
      if (o != "e") ++m[o];
    }
    return m;
  };
  for (const auto& col : g.colonies) s.envs.push_back(env(col.env));
  s.envs.push_back(env(g.global));
  s.envs.push_back(env(g.in));
  s.envs.push_back(env(g.out));
  s.halted.assign(g.colonies.size(), false);
  return s;
}

// The compiled configuration read back by names into the reference's shape.
RState from_configuration(const GModel& g, const CompiledModel& m, const Configuration& c) {
  RState s;
  EXPECT_EQ(m.colonies().size(), g.colonies.size());
  std::size_t a = 0;
  for (std::size_t ci = 0; ci < g.colonies.size(); ++ci) {
    EXPECT_EQ(m.colonies()[ci].name, g.colonies[ci].name) << "colonies out of the order of C";
    for (const auto& agent : g.colonies[ci].agents) {
      const CompiledAgent& ca = m.agents()[a++];
      EXPECT_EQ(ca.name, agent.name) << "agents out of the order of B";
      s.agents.emplace_back();
      for (std::uint32_t slot = 0; slot < ca.capacity; ++slot) ++s.agents.back()[m.objects().at(c.words[ca.first_slot + slot])];
    }
  }
  std::vector<EnvId> envs;
  for (const auto& col : m.colonies()) envs.push_back(col.env);
  envs.push_back(m.global_env());
  envs.push_back(m.in_global_env());
  envs.push_back(m.out_global_env());
  for (EnvId env : envs) {
    s.envs.emplace_back();
    for (ObjectId o = 0; o < m.objects().size(); ++o) {
      if (const auto n = c.words[m.env_word(env, o)]; n != 0) s.envs.back()[m.objects()[o]] = static_cast<int>(n);
    }
  }
  for (std::uint32_t ci = 0; ci < m.colonies().size(); ++ci) s.halted.push_back(c.words[m.halted_word(ci)] != 0);
  s.error = c.words[m.status_word()] == static_cast<std::uint32_t>(RunStatus::error);
  return s;
}

struct Option {
  std::vector<const GSimple*> selected;
  std::vector<std::pair<std::size_t, std::string>> takes;  // (env, object), e left out
};

class Reference {
 public:
  Reference(const GModel& g, Mode mode) : g_(g), mode_(mode) {
    for (std::size_t c = 0; c < g.colonies.size(); ++c) {
      first_agent_.push_back(agent_count_);
      agent_count_ += g.colonies[c].agents.size();
    }
  }

  // The successors of `from` (key -> probability); empty when halted.
  std::map<std::string, double> successors(const RState& from) {
    out_.clear();
    acted_ = false;
    from_ = &from;
    if (from.error) return out_;
    colony(0, from, 1.0);
    if (!acted_) out_.clear();
    return out_;
  }

 private:
  std::size_t env_of(std::size_t colony, const GSimple& s) const {
    return s.kind <= 1 ? colony : g_.colonies.size() + static_cast<std::size_t>(s.kind - 2);
  }
  static bool has(const std::map<std::string, int>& m, const std::string& o) {
    const auto it = m.find(o);
    return it != m.end() && it->second > 0;
  }
  bool present(std::size_t colony, const GSimple& s, const RState& st) const {
    return s.rhs == "e" || has(st.envs[env_of(colony, s)], s.rhs);
  }

  std::vector<Option> options(std::size_t colony, std::size_t agent, const RState& st) const {
    const auto& objects = st.agents[first_agent_[colony] + agent];
    std::vector<Option> out;
    for (const GProgram& program : g_.colonies[colony].agents[agent].programs) {
      Option option;
      bool ok = true;
      for (const GRule& rule : program) {
        const GSimple* chosen = &rule.first;
        if (!rule.alternative) {
          ok = has(objects, rule.first.lhs) && (rule.first.kind == 0 || present(colony, rule.first, st));
        } else if (mode_ == Mode::lulu) {
          const GSimple& r1 = rule.first;
          const GSimple& r2 = *rule.alternative;
          if (!has(objects, r1.lhs) && !has(objects, r2.lhs)) {
            ok = false;
          } else if (r1.kind != 0 && !present(colony, r1, st)) {
            ok = r2.kind == 0 || present(colony, r2, st);
            chosen = &r2;
          }
        } else {
          auto alone = [&](const GSimple& s) { return has(objects, s.lhs) && (s.kind == 0 || present(colony, s, st)); };
          if (!alone(rule.first)) {
            ok = alone(*rule.alternative);
            chosen = &*rule.alternative;
          }
        }
        if (!ok) break;
        option.selected.push_back(chosen);
        if (chosen->kind != 0 && chosen->rhs != "e") option.takes.emplace_back(env_of(colony, *chosen), chosen->rhs);
      }
      if (!ok) continue;
      std::map<std::string, int> need;
      for (const GSimple* s : option.selected) ++need[s->lhs];
      for (const auto& [o, n] : need) ok = ok && has(objects, o) && objects.at(o) >= n;
      std::map<std::pair<std::size_t, std::string>, int> take;
      for (const auto& t : option.takes) ++take[t];
      for (const auto& [t, n] : take) ok = ok && has(st.envs[t.first], t.second) && st.envs[t.first].at(t.second) >= n;
      if (ok) out.push_back(option);
    }
    return out;
  }

  bool execute(std::size_t colony, std::size_t agent, const Option& option, RState& st) const {
    auto& objects = st.agents[first_agent_[colony] + agent];
    for (const GSimple* s : option.selected) {
      if (!has(objects, s->lhs)) return false;
      if (s->kind != 0) {
        auto& env = st.envs[env_of(colony, *s)];
        if (s->rhs != "e") {
          if (!has(env, s->rhs)) return false;
          --env[s->rhs];
        }
        if (s->lhs != "e") ++env[s->lhs];
      }
      --objects[s->lhs];
      ++objects[s->rhs];
    }
    return true;
  }

  void emit(const RState& st, double p) { out_[key(g_, st)] += p; }

  void colony(std::size_t c, const RState& st, double p) {
    if (c == g_.colonies.size()) {
      emit(st, p);
      return;
    }
    if (mode_ == Mode::lulu && st.halted[c]) {
      colony(c + 1, st, p);
      return;
    }
    const std::size_t agents = g_.colonies[c].agents.size();
    std::vector<std::vector<Option>> opts(agents);
    bool any = false;
    for (std::size_t a = 0; a < agents; ++a) {
      opts[a] = options(c, a, st);
      any = any || !opts[a].empty();
    }
    if (!any) {
      RState next = st;
      if (mode_ == Mode::lulu && g_.colonies.size() > 1) next.halted[c] = true;
      colony(c + 1, next, p);
      return;
    }
    acted_ = true;
    // Every assignment: -1 idle, else an option index.
    std::vector<std::vector<int>> assignments;
    std::vector<int> current(agents, -1);
    auto rec = [&](auto&& self, std::size_t a) -> void {
      if (a == agents) {
        assignments.push_back(current);
        return;
      }
      if (mode_ == Mode::formal || opts[a].empty()) {
        current[a] = -1;
        self(self, a + 1);
      }
      for (std::size_t i = 0; i < opts[a].size(); ++i) {
        current[a] = static_cast<int>(i);
        self(self, a + 1);
      }
    };
    rec(rec, 0);
    if (mode_ == Mode::formal) {
      std::vector<std::vector<int>> maximal;
      for (const auto& as : assignments) {
        std::map<std::pair<std::size_t, std::string>, int> left;
        for (std::size_t e = 0; e < st.envs.size(); ++e) {
          for (const auto& [o, n] : st.envs[e]) left[{e, o}] = n;
        }
        bool fits = true, acting = false;
        for (std::size_t a = 0; a < agents; ++a) {
          if (as[a] < 0) continue;
          acting = true;
          for (const auto& t : opts[a][static_cast<std::size_t>(as[a])].takes) fits = fits && --left[t] >= 0;
        }
        if (!fits || !acting) continue;
        bool is_maximal = true;
        for (std::size_t a = 0; a < agents && is_maximal; ++a) {
          if (as[a] >= 0) continue;
          for (const auto& o : opts[a]) {
            auto l = left;
            bool f = true;
            for (const auto& t : o.takes) f = f && --l[t] >= 0;
            if (f) is_maximal = false;
          }
        }
        if (is_maximal) maximal.push_back(as);
      }
      assignments = maximal;
    }
    double q = p / static_cast<double>(assignments.size());
    for (const auto& as : assignments) {
      RState next = st;
      bool ok = true;
      for (std::size_t a = 0; a < agents && ok; ++a) {
        if (as[a] >= 0) ok = execute(c, a, opts[a][static_cast<std::size_t>(as[a])], next);
      }
      if (!ok) {
        RState failed = *from_;
        failed.error = true;
        emit(failed, q);
        continue;
      }
      colony(c + 1, next, q);
    }
  }

  const GModel& g_;
  Mode mode_;
  std::vector<std::size_t> first_agent_;
  std::size_t agent_count_ = 0;
  std::map<std::string, double> out_;
  const RState* from_ = nullptr;
  bool acted_ = false;
};

// ---------------------------------------------------------------------------

struct Built {
  xt::Loaded loaded;
  std::unique_ptr<Model> expanded;
  std::unique_ptr<CompiledModel> compiled;
};

std::unique_ptr<Built> build(const std::string& text) {
  auto b = std::make_unique<Built>();
  b->loaded = xt::load_text(text);
  if (!b->loaded.result.ok()) {
    ADD_FAILURE() << "generated model does not load:\n" << text << xt::dump(b->loaded.result.diagnostics);
    return nullptr;
  }
  Diagnostics d;
  auto expanded = expand(*b->loaded.result.model, ExpandOptions{}, d);
  if (!expanded) {
    ADD_FAILURE() << xt::dump(d);
    return nullptr;
  }
  b->expanded = std::make_unique<Model>(std::move(*expanded));
  auto compiled = CompiledModel::compile(*b->expanded, d);
  if (!compiled) {
    ADD_FAILURE() << "generated model does not compile:\n" << text << xt::dump(d);
    return nullptr;
  }
  b->compiled = std::make_unique<CompiledModel>(std::move(*compiled));
  return b;
}

struct Copy {
  StepStatus status;
  Configuration configuration;
  double probability;
  std::vector<AgentChoice> choice;
  StepError error;
};

struct Stats {
  std::size_t configurations = 0, successors = 0, errors = 0, halted = 0, multi = 0, rare = 0;
};

// Checks every property at `from`; returns false after a failure.
bool check_configuration(const GModel& g, const CompiledModel& m, Mode mode, Stepper& stepper, Reference& reference,
                         const Configuration& from, const std::string& text, Stats& stats) {
  SCOPED_TRACE(::testing::Message() << "mode " << to_string(mode) << ", at " << m.to_text(from) << "\nmodel:\n" << text);
  ++stats.configurations;
  const RState rfrom = from_configuration(g, m, from);
  const auto expected = reference.successors(rfrom);

  const StepStatus status = stepper.enumerate(from);
  std::vector<Copy> successors;
  for (const auto& s : stepper.successors()) {
    successors.push_back({s.status, s.configuration(), s.probability, {s.choice.begin(), s.choice.end()}, s.error});
  }
  if (rfrom.error) {
    EXPECT_EQ(status, StepStatus::error);
    EXPECT_TRUE(successors.empty());
    return !::testing::Test::HasFailure();
  }
  if (expected.empty()) {
    ++stats.halted;
    EXPECT_EQ(status, StepStatus::halted) << "the reference finds no successor";
    EXPECT_TRUE(successors.empty());
  } else {
    EXPECT_EQ(status, StepStatus::finished);
  }

  // Same successors, same probabilities, summing to 1.
  std::map<std::string, double> actual;
  double sum = 0;
  for (const auto& s : successors) {
    const RState rs = from_configuration(g, m, s.configuration);
    const std::string k = key(g, rs);
    EXPECT_EQ(actual.count(k), 0u) << "successor listed twice: " << k;
    actual[k] += s.probability;
    sum += s.probability;
    EXPECT_EQ(s.status == StepStatus::error, rs.error) << k;
    EXPECT_EQ(s.configuration.words.size(), m.word_count());
    EXPECT_EQ(s.choice.size(), m.agents().size());
    // Every agent still holds n objects, as sorted valid ids.
    for (const auto& agent : m.agents()) {
      const auto* slots = s.configuration.words.data() + agent.first_slot;
      EXPECT_TRUE(std::is_sorted(slots, slots + agent.capacity));
      for (std::uint32_t i = 0; i < agent.capacity; ++i) EXPECT_LT(slots[i], m.objects().size());
    }
    if (s.status == StepStatus::error) ++stats.errors;
  }
  for (std::size_t a = 0; a < rfrom.agents.size(); ++a) {
    int n = 0;
    for (const auto& [o, k] : rfrom.agents[a]) n += k;
    EXPECT_EQ(n, static_cast<int>(m.agents()[a].capacity));
  }
  if (!expected.empty()) {
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  stats.successors += successors.size();
  if (successors.size() > 1) ++stats.multi;
  {
    std::string a, e;
    for (const auto& [k, p] : actual) a += "    " + std::to_string(p) + " " + k + "\n";
    for (const auto& [k, p] : expected) e += "    " + std::to_string(p) + " " + k + "\n";
    EXPECT_EQ(actual.size(), expected.size()) << "stepper:\n" << a << "reference:\n" << e;
    for (const auto& [k, p] : expected) {
      const auto it = actual.find(k);
      if (it == actual.end()) {
        ADD_FAILURE() << "the stepper misses " << k << "\nstepper:\n" << a << "reference:\n" << e;
        continue;
      }
      EXPECT_NEAR(it->second, p, 1e-9) << k << "\nstepper:\n" << a << "reference:\n" << e;
    }
  }
  if (::testing::Test::HasFailure()) return false;

  // apply() replays every successor's choice.
  for (const auto& s : successors) {
    Configuration to;
    StepStatus st{};
    StepError error;
    std::string why;
    EXPECT_TRUE(stepper.apply(from, s.choice, to, st, error, why)) << why;
    EXPECT_EQ(st, s.status);
    EXPECT_EQ(to, s.configuration);
    if (s.status == StepStatus::error) {
      EXPECT_EQ(error.agent, s.error.agent);
      EXPECT_EQ(error.program, s.error.program);
      EXPECT_EQ(error.rule, s.error.rule);
      EXPECT_EQ(error.object, s.error.object);
      EXPECT_EQ(error.env, s.error.env);
      EXPECT_EQ(error.in_agent, s.error.in_agent);
    }
  }

  // random_step lands on listed successors and reaches every one of them.
  const std::uint64_t seeds = successors.empty() ? 5 : 8000;
  std::vector<bool> reached(successors.size(), false);
  std::size_t left = successors.size();
  Configuration to;
  std::vector<AgentChoice> choice;
  StepError error;
  for (std::uint64_t seed = 0; seed < seeds && (successors.empty() || left != 0); ++seed) {
    Random random(seed * 7919 + 1);
    const StepStatus st = stepper.random_step(from, random, to, choice, error);
    if (successors.empty()) {
      EXPECT_EQ(st, StepStatus::halted);
      EXPECT_EQ(to, from);
      continue;
    }
    EXPECT_NE(st, StepStatus::halted);
    std::size_t i = 0;
    while (i < successors.size() && !(successors[i].status == st && successors[i].configuration == to)) ++i;
    if (i == successors.size()) {
      ADD_FAILURE() << "random_step gives an unlisted configuration " << m.to_text(to);
      break;
    }
    if (!reached[i]) {
      reached[i] = true;
      --left;
    }
  }
  for (std::size_t i = 0; i < successors.size(); ++i) {
    if (successors[i].probability < 1.0 / 512) {
      ++stats.rare;  // (1 - 1/512)^8000 ~ 2e-7: only the likelier ones must be reached
      continue;
    }
    EXPECT_TRUE(reached[i]) << "random_step never reached " << m.to_text(successors[i].configuration) << " (p "
                            << successors[i].probability << ")";
  }
  return !::testing::Test::HasFailure();
}

TEST(StepProperty, RandomModelsAgreeWithTheReference) {
  Generator generator(0x5eed2024u);
  Stats stats;
  const int models = 300;
  for (int i = 0; i < models; ++i) {
    const GModel g = generator.model(i);
    const std::string text = text_of(g);
    auto b = build(text);
    ASSERT_TRUE(b) << text;
    const CompiledModel& m = *b->compiled;
    ASSERT_EQ(key(g, from_configuration(g, m, m.initial())), key(g, initial_state(g))) << text;
    for (Mode mode : {Mode::lulu, Mode::formal}) {
      Stepper stepper(m, mode);
      Reference reference(g, mode);
      for (std::uint64_t walk = 0; walk < 3; ++walk) {
        Random random(static_cast<std::uint64_t>(i) * 31 + walk);
        Configuration current = m.initial(), next;
        std::vector<AgentChoice> choice;
        StepError error;
        for (int step = 0; step < 10; ++step) {
          if (!check_configuration(g, m, mode, stepper, reference, current, text, stats)) return;
          const StepStatus st = stepper.random_step(current, random, next, choice, error);
          if (st == StepStatus::halted) break;
          current = next;
          if (st == StepStatus::error) {
            if (!check_configuration(g, m, mode, stepper, reference, current, text, stats)) return;
            break;
          }
        }
      }
    }
  }
  // The generator must exercise what the properties are about.
  EXPECT_GT(stats.configurations, 2000u);
  EXPECT_GT(stats.multi, 300u);
  EXPECT_GT(stats.errors, 20u);
  EXPECT_GT(stats.halted, 100u);
  std::cout << "checked " << stats.configurations << " configurations, " << stats.successors << " successors ("
            << stats.multi << " with several, " << stats.errors << " error successors, " << stats.halted
            << " halted, " << stats.rare << " too rare to require from random_step)\n";
}

}  // namespace
