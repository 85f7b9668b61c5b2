// Labelled successors and traces: the label codecs read back what they
// wrote (and refuse words that are not a label), a graph that keeps labels
// is the graph without them plus, per edge, the label its system gives
// that transition, and trace_of builds the same trace from the graph's
// labels as from the system's successors, on every corpus colony, a robot
// and a swarm, and refuses a step the system cannot take.
#include <gtest/gtest.h>

#include <stdexcept>

#include "corpus.hpp"
#include "explorer_testing.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/explorer/trace.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace kb = xpmc::kilobot;
namespace xm = xpmc::model;
namespace xt = xpmc::testing;

TEST(StepLabel, ReadsBackWhatItWrote) {
  std::vector<xm::AgentChoice> choice{{-1, 0}, {3, 0x8000000000000001ull}, {0, 0xffffffffull}};
  xm::StepError error{2, 1, 4, 7, 3, true};
  for (auto status : {xm::StepStatus::finished, xm::StepStatus::error}) {
    std::vector<std::uint32_t> words{99};  // a label after other words
    xm::append_label(status, choice, error, words);
    std::size_t at = 1;
    const auto label = xm::read_step_label(words, at, choice.size());
    EXPECT_EQ(at, words.size());
    EXPECT_EQ(label.status, status);
    EXPECT_EQ(label.choice, choice);
    if (status == xm::StepStatus::error) {
      EXPECT_EQ(label.error.agent, 2u);
      EXPECT_EQ(label.error.rule, 4u);
      EXPECT_EQ(label.error.object, 7u);
      EXPECT_EQ(label.error.env, 3u);
      EXPECT_TRUE(label.error.in_agent);
    }
    // every shorter prefix is refused, never read past its end
    for (std::size_t n = 1; n < words.size(); ++n) {
      std::size_t from = 1;
      EXPECT_THROW(xm::read_step_label(std::span(words).first(n), from, choice.size()), std::invalid_argument) << n;
    }
  }
  std::vector<std::uint32_t> bad{7};
  std::size_t at = 0;
  EXPECT_THROW(xm::read_step_label(bad, at, 0), std::invalid_argument);
}

TEST(TickLabel, ReadsBackWhatItWrote) {
  kb::TickRecord r;
  r.input.received = {4, 4, 9};
  r.input.answers = {{1, 5}, {2, 6}};
  r.status = xm::StepStatus::error;
  r.choice = {{1, 2}, {-1, 0}};
  r.error = {1, 1, 0, 5, 0, false};
  r.fsm_transition = 0;
  r.fsm_last_message = 12;
  kb::SwarmRecord s{{r, kb::TickRecord{}}, {0, 3}};
  std::vector<std::uint32_t> words;
  kb::append_label(s, words);
  std::size_t at = 0;
  const auto back = kb::read_swarm_label(words, at);
  EXPECT_EQ(at, words.size());
  ASSERT_EQ(back.ticks.size(), 2u);
  EXPECT_EQ(back.heard, s.heard);
  const auto& t = back.ticks[0];
  EXPECT_EQ(t.input.received, r.input.received);
  EXPECT_EQ(t.input.answers, r.input.answers);
  EXPECT_EQ(t.status, r.status);
  EXPECT_EQ(t.choice, r.choice);
  EXPECT_EQ(t.error.object, 5u);
  EXPECT_EQ(t.fsm_transition, std::optional<std::uint32_t>(0));
  EXPECT_EQ(t.fsm_last_message, std::optional<xm::ObjectId>(12));
  EXPECT_FALSE(back.ticks[1].fsm_transition);
  EXPECT_TRUE(back.ticks[1].choice.empty());
  for (std::size_t n = 0; n < words.size(); ++n) {
    std::size_t from = 0;
    EXPECT_THROW(kb::read_swarm_label(std::span(words).first(n), from), std::invalid_argument) << n;
  }
  // a length past the words left is refused before anything is read
  std::vector<std::uint32_t> huge{0xffffffffu};
  at = 0;
  EXPECT_THROW(kb::read_tick_label(huge, at), std::invalid_argument);
}

// Explores `system` with and without labels: the same graph, and each
// edge's label is the one the system gives that successor.
void expect_labels_agree(const ex::TransitionSystem& system, std::uint64_t max_states, const std::string& what) {
  ex::ExploreOptions plain;
  plain.max_states = max_states;
  ex::ExploreOptions labelled = plain;
  labelled.keep_labels = true;
  const auto a = ex::explore(system, plain);
  const auto b = ex::explore(system, labelled);
  const auto& ga = *a.graph;
  const auto& gb = *b.graph;
  ASSERT_FALSE(ga.has_labels()) << what;
  ASSERT_TRUE(gb.has_labels()) << what;
  ASSERT_EQ(ga.size(), gb.size()) << what;
  EXPECT_EQ(a.statistics.transitions, b.statistics.transitions) << what;
  EXPECT_GT(b.statistics.memory_bytes, a.statistics.memory_bytes) << what << ": the labels are counted";
  ex::Successors successors;
  for (std::uint32_t s = 0; s < gb.size(); ++s) {
    ASSERT_EQ(ga.words(s), gb.words(s)) << what;
    const auto ta = ga.successors(s), tb = gb.successors(s);
    ASSERT_TRUE(std::equal(ta.begin(), ta.end(), tb.begin(), tb.end())) << what << " state " << s;
    if (tb.empty() || gb.open(s)) continue;
    ASSERT_EQ(system.successors(gb.words(s), successors), xm::StepStatus::finished) << what;
    ASSERT_EQ(successors.size(), tb.size()) << what;
    for (std::size_t i = 0; i < tb.size(); ++i) {
      const auto label = gb.labels().words(gb.edge_labels(s)[i]);
      const auto want = successors.label(i);
      ASSERT_EQ(gb.find(successors.state(i)), tb[i]) << what;
      EXPECT_TRUE(std::equal(label.begin(), label.end(), want.begin(), want.end())) << what << " state " << s;
      EXPECT_EQ(gb.labels().probability(gb.edge_labels(s)[i]), successors.probability(i)) << what;
      EXPECT_FALSE(system.label_text(label).empty() && want.size() > 1 && dynamic_cast<const ex::ColonySystem*>(&system))
          << what;
    }
  }
  EXPECT_LE(gb.labels().size(), b.statistics.transitions) << what << ": each distinct label is kept once";
}

// Every state's shortest path as a trace, from the graph's labels and from
// the successors: the same.
void expect_traces_agree(const ex::TransitionSystem& system, std::uint64_t max_states, const std::string& what) {
  ex::ExploreOptions o;
  o.max_states = max_states;
  o.keep_labels = true;
  const auto labelled = ex::explore(system, o);
  o.keep_labels = false;
  const auto plain = ex::explore(system, o);
  for (std::uint32_t s = 0; s < plain.graph->size(); s += 1 + plain.graph->size() / 50) {
    ex::Evidence e;
    e.states = plain.graph->path_to(s);
    const auto t1 = ex::trace_of(system, *plain.graph, e);
    const auto t2 = ex::trace_of(system, *labelled.graph, e);
    ASSERT_EQ(t1.steps(), e.states.size() - 1) << what;
    EXPECT_EQ(t1.states, t2.states) << what;
    EXPECT_EQ(t1.labels, t2.labels) << what;
    EXPECT_EQ(t1.probabilities, t2.probabilities) << what;
  }
}

TEST(Trace, GraphLabelsAreTheSystemsOnEveryCorpusColony) {
  std::size_t checked = 0;
  for (const auto& path : xt::corpus_files()) {
    auto r = xpmc::workload::load_file(path);
    if (!r) continue;
    for (auto mode : {xm::Mode::lulu, xm::Mode::formal}) {
      ex::ColonySystem system(*r->compiled, mode);
      const std::string what = fmt::format("{} ({})", path.filename().string(), xm::to_string(mode));
      expect_labels_agree(system, 3000, what);
      expect_traces_agree(system, 3000, what);
      ++checked;
    }
  }
  EXPECT_GE(checked, 20u);
}

TEST(Trace, ALassoAndAnOverflowCloseAsTheEvidenceSays) {
  // growth: (e,0) -> (x,0) -> (e,1) -> ... past the count bound
  auto r = xpmc::workload::load_text("growth.lulu", xt::kGrowth);
  ex::ColonySystem system(*r->compiled, xm::Mode::lulu);
  ex::ExploreOptions o;
  o.count_bound = 3;
  o.keep_labels = true;
  const auto result = ex::explore(system, o);
  ASSERT_FALSE(result.overflows.empty());
  const auto& overflow = result.overflows.front();
  ex::Evidence e;
  e.states = result.graph->path_to(overflow.parent);
  e.overflow = overflow;
  const auto t = ex::trace_of(system, *result.graph, e);
  EXPECT_EQ(t.states.size(), e.states.size() + 1);
  EXPECT_EQ(t.states.back(), overflow.words);
  EXPECT_EQ(t.steps(), e.states.size());
  for (const auto& label : t.labels) EXPECT_EQ(system.step_label(label).choice.size(), r->compiled->agents().size());
  // a state followed by one it cannot step to is refused
  ex::Evidence wrong;
  wrong.states = {e.states.back(), e.states.front()};
  if (e.states.size() > 2) {
    EXPECT_THROW(ex::trace_of(system, *result.graph, wrong), std::logic_error);
  }
  // a lasso on a graph: 0 -> 1 -> 2 -> 1
  xt::GraphSystem g({{1}, {2}, {1}}, {});
  const auto gr = ex::explore(g, {});
  ex::Evidence lasso;
  lasso.states = {0, 1, 2};
  lasso.loop_start = 1;
  const auto lt = ex::trace_of(g, *gr.graph, lasso);
  ASSERT_EQ(lt.steps(), 3u);
  EXPECT_EQ(lt.states.back(), lt.states[1]);
  EXPECT_EQ(g.label_text(lt.labels.back()), "n2 -> n1");
  EXPECT_FALSE(lt.terminal_loop);
}

TEST(Trace, RobotAndSwarmLabelsAreTheirLoopsRecords) {
  auto r = xpmc::workload::load_file(xt::source_dir() / "examples" / "segregation.lulu");
  ASSERT_TRUE(r);
  ex::RobotSystem robot(*r->compiled, kb::builtin_profile(), xm::Mode::lulu);
  expect_labels_agree(robot, 2000, "follower robot");
  expect_traces_agree(robot, 2000, "follower robot");
  // a tick's label is its loop's record
  kb::RobotLoop loop(*r->compiled, kb::builtin_profile(), xm::Mode::lulu);
  ex::Successors successors;
  ASSERT_EQ(robot.successors(loop.initial(), successors), loop.expand(loop.initial()));
  ASSERT_EQ(successors.size(), loop.successor_count());
  for (std::size_t k = 0; k < successors.size(); ++k) {
    const auto rec = robot.tick_record(successors.label(k));
    EXPECT_EQ(rec.input.received, loop.successor_record(k).input.received);
    EXPECT_EQ(rec.input.answers, loop.successor_record(k).input.answers);
    EXPECT_EQ(rec.choice, loop.successor_record(k).choice);
  }
  // the same buffer used with another system gets that system's workspace
  ex::ColonySystem colony(*r->compiled, xm::Mode::lulu);
  EXPECT_EQ(colony.successors(r->compiled->initial().words, successors), xm::StepStatus::finished);
  EXPECT_EQ(successors.state(0).size(), r->compiled->word_count());
  robot.successors(loop.initial(), successors);
  EXPECT_EQ(successors.state(0).size(), loop.word_count());

  xm::Diagnostics d;
  xpmc::model::SourceFile file("swarm.toml",
                              "links = [[0, 1], [0, 2]]\n[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\nled = \"red\"\n"
                              "[[robot]]\nrole = \"follower\"\n[[robot]]\nrole = \"follower\"\n");
  auto scenario = kb::parse_scenario(file, d);
  ASSERT_TRUE(scenario) << xm::render(d, file);
  ex::SwarmSystem swarm(std::vector<const xm::CompiledModel*>{r->compiled.get(), r->compiled.get()}, kb::builtin_profile(),
                        xm::Mode::lulu, *scenario, d);
  ASSERT_FALSE(d.has_errors()) << xm::render(d, file);
  expect_labels_agree(swarm, 2000, "swarm");
  expect_traces_agree(swarm, 2000, "swarm");
}

}  // namespace
