// Workloads for the step benchmarks (bench/step_bench.cpp) and the
// no-allocation test (tests/alloc/): reading a colony into a runnable
// CompiledModel, a generated colony of many agents and programs, the
// Kilobot distance sensor's answers injected by hand, and streams of
// configurations met along random trajectories.
//
// Header-only, so the test builds without the benchmarks.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/step.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::workload {

/// A model read, expanded and compiled; its parts point into each other, so
/// it lives behind a unique_ptr.
struct Runnable {
  std::unique_ptr<model::SourceFile> source;
  model::Model expanded;
  std::unique_ptr<model::CompiledModel> compiled;
};

/// Loads Lulu text (no wildcards expected) into a runnable model; throws
/// std::runtime_error with the diagnostics when any error stops it.
inline std::unique_ptr<Runnable> load_text(std::string name, std::string text) {
  auto r = std::make_unique<Runnable>();
  r->source = std::make_unique<model::SourceFile>(std::move(name), std::move(text));
  model::LoadResult loaded = model::load(*r->source);
  if (!loaded.ok()) {
    throw std::runtime_error(r->source->name() + ": does not load:\n" + model::render(loaded.diagnostics, *r->source));
  }
  model::Diagnostics diagnostics;
  auto expanded = model::expand(*loaded.model, model::ExpandOptions{}, diagnostics);
  if (!expanded || diagnostics.has_errors()) {
    throw std::runtime_error(r->source->name() + ": does not expand:\n" + model::render(diagnostics, *r->source));
  }
  r->expanded = std::move(*expanded);
  auto compiled = model::CompiledModel::compile(r->expanded, diagnostics);
  if (!compiled) {
    throw std::runtime_error(r->source->name() + ": does not compile:\n" + model::render(diagnostics, *r->source));
  }
  r->compiled = std::make_unique<model::CompiledModel>(std::move(*compiled));
  return r;
}

inline std::unique_ptr<Runnable> load_file(const std::filesystem::path& path) {
  std::string error;
  auto source = model::read_source_file(path, error);
  if (!source) throw std::runtime_error(path.string() + ": " + error);
  return load_text(source->name(), source->text());
}

/// The Kilobot dispersion colony of the corpus.
inline std::filesystem::path disperse_path(const std::filesystem::path& corpus_dir) {
  return corpus_dir / "lulu_kilobot_c__test_disperse.lulu";
}

/// Shape of the generated colony.
struct GeneratedShape {
  std::uint32_t agents = 16;
  std::uint32_t programs = 40;     // per agent
  std::uint32_t chooser_every = 4; // agents 0, 4, 8, ... choose among several programs
  std::uint32_t chooser_states = 3;
  std::uint32_t tokens = 4;        // t0 .. t3, shared through env
  std::uint32_t token_copies = 16; // of each token in env initially
  std::uint64_t seed = 20240611;
};

/// A P colony (capacity 2) of `shape.agents` agents with `shape.programs`
/// programs each, deterministic for a given shape. Every agent holds one
/// state object q<i>_<s> and one "hand" object, e or a token t<k>; tokens
/// only move between hands and env or turn into other tokens, so their
/// number is conserved and env never runs out of all of them.
///
/// For every (state, hand) pair an agent has one program that always
/// applies: with e in hand `< q -> q', e <-> t / e -> e >` (take a token if
/// env has it), with a token `< q -> q', t <-> e >` or `< q -> q', t -> t' >`.
/// So no agent is ever idle and a run never halts; it ends only in an error
/// (mode lulu: two agents took the last copy of a token in one step).
/// Ordinary agents have 8 states x 5 hands = 40 such programs, exactly one
/// applicable at a time: 40 programs checked, 1 runs. Chooser agents have 3
/// states (15 programs that always apply) and 25 more programs on random
/// (state, hand) pairs with random moves, so they usually have 2-4
/// applicable programs; they make the branching of a step. (A colony whose
/// 16 agents all had several applicable programs would have thousands of
/// successors per step in mode lulu: the product of the agents' counts.)
inline std::string generated_colony_text(const GeneratedShape& shape = {}) {
  std::mt19937_64 rng(shape.seed);
  auto below = [&](std::uint32_t n) { return static_cast<std::uint32_t>(rng() % n); };
  const std::uint32_t hands = shape.tokens + 1;  // e, t0 .. t(T-1)
  auto token = [](std::uint32_t k) {
    std::string t = "t";  // (not "t" + ...: GCC 12 warns -Wrestrict on that at -O3)
    t += std::to_string(k);
    return t;
  };
  auto hand = [&](std::uint32_t h) { return h == 0 ? std::string("e") : token(h - 1); };
  std::ostringstream out;
  out << "# generated by bench/workload.hpp: " << shape.agents << " agents x " << shape.programs
      << " programs, seed " << shape.seed << "\n";
  out << "pi = {\n    A = {";
  for (std::uint32_t k = 0; k < shape.tokens; ++k) out << token(k) << ", ";
  std::vector<std::uint32_t> states(shape.agents);
  for (std::uint32_t i = 0; i < shape.agents; ++i) {
    const bool chooser = i % shape.chooser_every == 0;
    states[i] = chooser ? shape.chooser_states : shape.programs / hands;
    for (std::uint32_t s = 0; s < states[i]; ++s) out << "q" << i << "_" << s << (i + 1 == shape.agents && s + 1 == states[i] ? "" : ", ");
  }
  out << "};\n    e = e;\n    f = f;\n    n = 2;\n    env = {";
  for (std::uint32_t k = 0; k < shape.tokens; ++k) {
    for (std::uint32_t c = 0; c < shape.token_copies; ++c) out << (k + c == 0 ? "" : ", ") << token(k);
  }
  out << "};\n    B = {";
  for (std::uint32_t i = 0; i < shape.agents; ++i) out << (i ? ", " : "") << "AG_" << i;
  out << "};\n";
  auto other_token = [&](std::uint32_t k) { return (k + 1 + below(shape.tokens - 1)) % shape.tokens; };
  for (std::uint32_t i = 0; i < shape.agents; ++i) {
    const std::uint32_t S = states[i];
    auto q = [&](std::uint32_t s) {
      std::string name = "q";
      name += std::to_string(i);
      name += '_';
      name += std::to_string(s);
      return name;
    };
    std::vector<std::string> programs;
    // one program that always applies per (state, hand); moving to the next
    // state or the one after, and taking token s+i in state s, so that every
    // state and every token can be reached
    for (std::uint32_t s = 0; s < S; ++s) {
      for (std::uint32_t h = 0; h < hands; ++h) {
        const std::string move = q(s) + "->" + q((s + 1 + below(2)) % S);
        std::string second;
        if (h == 0) {
          second = "e<->" + token((s + i) % shape.tokens) + "/e->e";
        } else if (below(2) == 0) {
          second = hand(h) + "<->e";
        } else {
          second = hand(h) + "->" + token(other_token(h - 1));
        }
        programs.push_back("< " + move + ", " + second + " >");
      }
    }
    // extra programs on random (state, hand) pairs
    while (programs.size() < shape.programs) {
      const std::uint32_t s = below(S), h = below(hands);
      const std::string move = q(s) + "->" + q(below(S));
      std::string second;
      if (h == 0) {
        second = below(2) == 0 ? "e<->" + token(below(shape.tokens)) : "e->e";
      } else {
        switch (below(3)) {
          case 0: second = hand(h) + "<->e"; break;
          case 1: second = hand(h) + "->" + token(other_token(h - 1)); break;
          default: second = hand(h) + "<->" + token(other_token(h - 1)); break;  // exchange tokens with env
        }
      }
      programs.push_back("< " + move + ", " + second + " >");
    }
    // interleave, so the applicable programs are spread over the list
    // (Fisher-Yates by hand: std::shuffle's draws differ between libraries)
    for (std::size_t p = programs.size() - 1; p > 0; --p) {
      std::swap(programs[p], programs[below(static_cast<std::uint32_t>(p + 1))]);
    }
    out << "        AG_" << i << " = ({" << q(0) << ", e};\n";
    for (std::size_t p = 0; p < programs.size(); ++p) {
      out << "            " << programs[p] << (p + 1 == programs.size() ? ");\n" : ",\n");
    }
  }
  out << "}\n";
  return out.str();
}

inline std::unique_ptr<Runnable> load_generated(const GeneratedShape& shape = {}) {
  return load_text("generated_16x40.lulu", generated_colony_text(shape));
}

/// The scalable family of bench/compare_spin.py: a P swarm of `k` copies of
/// one small colony sharing `tokens` tokens in the global environment. Each
/// colony has one agent that may take a token (q0 -> q1, by a checking rule
/// that does without when none is left), holds it (q1 -> q3), gives it back
/// (q3 -> q0), or takes a detour without it (q0 -> q2 -> q0 or q2 -> q4 ->
/// q0). The colonies step one after the other, so they never conflict, and
/// some agent can always act: no error, no halt, and the state space grows
/// about six-fold per copy (5, 25, 148, 926, 5 785, 35 616, 215 905,
/// 1 290 507 states for k = 1..8 with 2 tokens).
inline std::string swarm_family_text(std::uint32_t k, std::uint32_t tokens = 2) {
  std::ostringstream out;
  out << "# the swarm family of bench/: " << k << " copies of one colony sharing " << tokens
      << " tokens in global_env\npswarm = {\n    global_env = {";
  for (std::uint32_t t = 0; t < tokens; ++t) out << (t ? ", " : "") << "t";
  out << "};\n    C = {";
  for (std::uint32_t i = 0; i < k; ++i) out << (i ? ", " : "") << "c" << i;
  out << "};\n";
  for (std::uint32_t i = 0; i < k; ++i) {
    out << "    c" << i << " = {\n"
        << "        A = {q0, q1, q2, q3, q4, t};\n"
        << "        e = e;\n"
        << "        f = f;\n"
        << "        n = 2;\n"
        << "        env = {};\n"
        << "        B = {w};\n"
        << "        w = ({q0, e};\n"
        << "            < q0->q1, e<=>t / e->e >,\n"
        << "            < q0->q2, e->e >,\n"
        << "            < q1->q3, e->e >,\n"
        << "            < q1->q3, t->t >,\n"
        << "            < q2->q0, e->e >,\n"
        << "            < q2->q4, e->e >,\n"
        << "            < q4->q0, e->e >,\n"
        << "            < q3->q0, t<=>e >,\n"
        << "            < q3->q0, e->e >);\n"
        << "    };\n";
  }
  out << "}\n";
  return out.str();
}

/// The answers of the Kilobot input module to `d_all` (semantics.md section
/// 7, step 2): before a step, a `d_all` that agent `msg_distance` holds
/// becomes `S_all` or `B_all`, chosen at random. Inactive (does nothing)
/// on a model without that agent or those objects.
class DistanceSensor {
 public:
  explicit DistanceSensor(const model::CompiledModel& m) {
    const auto d = m.find_object("d_all"), s = m.find_object("S_all"), b = m.find_object("B_all");
    if (!d || !s || !b) return;
    for (const auto& a : m.agents()) {
      if (a.name == "msg_distance") {
        first_slot_ = a.first_slot;
        capacity_ = a.capacity;
        request_ = *d;
        answers_[0] = *s;
        answers_[1] = *b;
        active_ = true;
        break;
      }
    }
  }
  bool active() const noexcept { return active_; }
  /// Answers the request if it is pending; true when it did. No allocation.
  bool answer(model::Configuration& c, model::Random& random) const {
    if (!active_) return false;
    auto* slots = c.words.data() + first_slot_;
    auto* at = std::find(slots, slots + capacity_, request_);
    if (at == slots + capacity_) return false;
    *at = answers_[random.below(2)];
    std::sort(slots, slots + capacity_);  // an agent's objects stay sorted
    return true;
  }

 private:
  bool active_ = false;
  std::uint32_t first_slot_ = 0, capacity_ = 0;
  model::ObjectId request_ = 0;
  model::ObjectId answers_[2] = {0, 0};
};

/// What a trajectory met.
struct StreamStats {
  std::size_t steps = 0, halts = 0, errors = 0, answers = 0;
};

/// `count` configurations met along random trajectories in `mode` (the
/// sensor answering, when active, before each step), each one a
/// configuration a step is then taken from: a run that halts or errs starts
/// again from the initial configuration (the terminal one is not kept).
inline std::vector<model::Configuration> trajectory_stream(const model::CompiledModel& m, model::Mode mode,
                                                           std::size_t count, std::uint64_t seed,
                                                           StreamStats* stats = nullptr) {
  model::Stepper stepper(m, mode);
  model::Random random(seed);
  const DistanceSensor sensor(m);
  std::vector<model::Configuration> out;
  out.reserve(count);
  model::Configuration cur = m.initial(), next;
  std::vector<model::AgentChoice> choice;
  model::StepError error;
  StreamStats local;
  std::size_t since_restart = 0, failed_starts = 0;
  while (out.size() < count) {
    local.answers += sensor.answer(cur, random);
    const auto status = stepper.random_step(cur, random, next, choice, error);
    ++local.steps;
    if (status != model::StepStatus::finished) {
      (status == model::StepStatus::halted ? local.halts : local.errors) += 1;
      if (since_restart == 0 && ++failed_starts > 1000) {
        throw std::runtime_error("the runs halt or fail in their first step");
      }
      cur = m.initial();
      since_restart = 0;
      continue;
    }
    out.push_back(cur);
    ++since_restart;
    std::swap(cur, next);
  }
  if (stats) *stats = local;
  return out;
}

}  // namespace xpmc::workload
