// Helpers of the explorer tests: an explicit graph as a transition system
// (for CTL and latency answers worked out by hand), a naive reachability
// reference over model::Stepper, and inline Lulu models.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "workload.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/property.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::testing {

/// A graph given by successor lists; a node without successors is halted,
/// a node listed in `errors` is an error state. Each node has a set of
/// labels; the atom `LABEL[x]` reads 1 where the node has label x (and
/// `LABEL[*]` counts a node's labels). State words: {node}.
class GraphSystem final : public explorer::TransitionSystem {
 public:
  GraphSystem(std::vector<std::vector<std::uint32_t>> successors, std::vector<std::set<std::string>> labels,
              std::set<std::uint32_t> errors = {}, std::vector<std::uint32_t> initial = {0})
      : succ_(std::move(successors)), labels_(std::move(labels)), errors_(std::move(errors)), initial_(std::move(initial)) {
    labels_.resize(succ_.size());
  }

  std::uint32_t word_count() const override { return 1; }
  std::vector<explorer::WordDomain> domains() const override {
    explorer::WordDomain d;
    d.max = static_cast<std::uint32_t>(succ_.size() - 1);
    return {d};
  }
  std::vector<std::vector<std::uint32_t>> initial_states() const override {
    std::vector<std::vector<std::uint32_t>> out;
    for (auto i : initial_) out.push_back({i});
    return out;
  }
  /// Labels: {from, to}.
  model::StepStatus successors(std::span<const std::uint32_t> state, explorer::Successors& out) const override {
    out.clear(1);
    if (errors_.count(state[0])) return model::StepStatus::error;
    for (auto t : succ_[state[0]]) {
      const std::uint32_t to[] = {t};
      out.label_words().insert(out.label_words().end(), {state[0], t});
      out.add(to, 0);
    }
    return out.empty() ? model::StepStatus::halted : model::StepStatus::finished;
  }
  bool error_state(std::span<const std::uint32_t> state) const override { return errors_.count(state[0]) != 0; }
  std::string label_text(std::span<const std::uint32_t> label) const override {
    return fmt::format("n{} -> n{}", label[0], label[1]);
  }
  std::string state_text(std::span<const std::uint32_t> state) const override { return fmt::format("n{}", state[0]); }
  std::string word_text(std::uint32_t) const override { return "the node"; }

  std::unique_ptr<explorer::Term> resolve(const explorer::Expr& atom, model::Diagnostics& d) const override {
    if (atom.op != explorer::Op::count || atom.text != "LABEL") {
      d.error("property-unknown-name", atom.range, "a graph knows LABEL[x] only");
      return nullptr;
    }
    return std::make_unique<LabelTerm>(labels_, atom.pattern);
  }

 private:
  class LabelTerm final : public explorer::Term {
   public:
    LabelTerm(const std::vector<std::set<std::string>>& labels, std::string label) : labels_(labels), label_(std::move(label)) {}
    std::int64_t value(std::span<const std::uint32_t> state) const override {
      if (label_ == "*") return static_cast<std::int64_t>(labels_[state[0]].size());
      return labels_[state[0]].count(label_) ? 1 : 0;
    }

   private:
    const std::vector<std::set<std::string>>& labels_;
    std::string label_;
  };

  std::vector<std::vector<std::uint32_t>> succ_;
  std::vector<std::set<std::string>> labels_;
  std::set<std::uint32_t> errors_;
  std::vector<std::uint32_t> initial_;
};

/// A colony whose environment grows: AG_1 turns e into x, then swaps x out
/// for an e. Every two steps one more x sits in env: (e,0) (x,0) (e,1)
/// (x,1) ... With count bound K the search stores (e,k) and (x,k) for
/// k = 0..K: 2(K+1) states, and the successor of (x,K) has K+1 copies of
/// x: bound exceeded at depth 2K+2.
inline constexpr const char* kGrowth = R"(pi = {
    A = {x};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {AG_1};
        AG_1 = ({e}; < e->x >, < x<->e >);
}
)";

/// Two agents race for the one x in env: both choose `e<->x`, and the
/// second finds it gone, an error in the first step.
inline constexpr const char* kConflict = R"(pi = {
    A = {x};
    e = e;
    f = f;
    n = 1;
    env = {x};
    B = {AG_1, AG_2};
        AG_1 = ({e}; < e<->x >);
        AG_2 = ({e}; < e<->x >);
}
)";

/// Parses properties given as text; fails the test on any diagnostic.
struct ParsedProperties {
  std::unique_ptr<model::SourceFile> file;
  std::vector<explorer::Property> properties;
};
inline ParsedProperties parse_props(std::string text) {
  ParsedProperties p;
  p.file = std::make_unique<model::SourceFile>("test.props", std::move(text));
  model::Diagnostics d;
  p.properties = explorer::parse_properties(*p.file, d);
  EXPECT_FALSE(d.has_errors()) << model::render(d, *p.file);
  return p;
}

/// Explores `system` and checks `props` on it.
struct Checked {
  explorer::ExploreResult result;
  std::vector<explorer::PropertyResult> verdicts;
};
inline Checked check(const explorer::TransitionSystem& system, const ParsedProperties& props,
                     explorer::ExploreOptions options = {}) {
  model::Diagnostics d;
  auto checker = explorer::PropertyChecker::bind(props.properties, system, d);
  EXPECT_TRUE(checker) << model::render(d, *props.file);
  Checked c;
  options.keep_edges = true;
  c.result = explorer::explore(system, options);
  if (checker) c.verdicts = checker->check(c.result);
  return c;
}

/// The configurations reachable from the initial one, by a plain
/// breadth-first search over Stepper::enumerate into a std::set: the
/// reference the explorer's counts are compared with.
struct NaiveCount {
  std::size_t states = 0, transitions = 0, halted = 0, errors = 0;
  bool capped = false;
};
inline NaiveCount naive_reachable(const model::CompiledModel& m, model::Mode mode, std::size_t cap = 200000) {
  model::Stepper stepper(m, mode);
  std::set<std::vector<std::uint32_t>> seen{m.initial().words};
  std::vector<std::vector<std::uint32_t>> queue{m.initial().words};
  NaiveCount n;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const model::Configuration c{queue[i]};
    const auto status = stepper.enumerate(c);
    if (status == model::StepStatus::halted) ++n.halted;
    if (status == model::StepStatus::error) ++n.errors;
    for (const auto& s : stepper.successors()) {
      ++n.transitions;
      std::vector<std::uint32_t> w(s.words.begin(), s.words.end());
      if (seen.insert(w).second) {
        if (seen.size() > cap) {
          n.capped = true;
          n.states = seen.size();
          return n;
        }
        queue.push_back(std::move(w));
      }
    }
  }
  n.states = seen.size();
  return n;
}

// A plain breadth-first search over `expand` into a std::set (SwarmLoop or
// RobotLoop); the transitions are the distinct successors of every state,
// as the explorer counts them.
struct Naive {
  std::size_t states = 0, transitions = 0;
  std::vector<std::vector<std::uint32_t>> all;
};
template <typename Loop>
inline Naive naive(Loop& loop, std::size_t cap = 10000) {
  std::set<std::vector<std::uint32_t>> seen{loop.initial()};
  std::vector<std::vector<std::uint32_t>> queue{loop.initial()};
  Naive n;
  for (std::size_t i = 0; i < queue.size() && seen.size() <= cap; ++i) {
    const std::vector<std::uint32_t> state = queue[i];
    loop.expand(state);
    n.transitions += loop.successor_count();
    std::vector<std::vector<std::uint32_t>> next;
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      next.emplace_back(loop.successor(k).begin(), loop.successor(k).end());
    }
    for (auto& w : next) {
      if (seen.insert(w).second) queue.push_back(std::move(w));
    }
  }
  n.states = seen.size();
  n.all = queue;
  return n;
}


}  // namespace xpmc::testing
