// The controller diff (controller_lts.hpp, controller_diff.hpp): the
// segregation colony against the paper's segregation FSM, with the
// differences the report must find pinned; the LTS of a loop against its
// robot states; a pair of FSMs that differ only while inputs arrive during
// a decision, and so become equivalent when the environment is slow.
#include <algorithm>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "fsm_export_testing.hpp"
#include "xpmc/fsm_export/controller_diff.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"

namespace {

namespace fe = xpmc::fsm_export;
namespace kb = xpmc::kilobot;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Colony {
  std::unique_ptr<xpmc::testing::CompiledFile> file;
  explicit Colony(const std::string& path) {
    std::string error;
    file = xpmc::testing::compile_text(path, file_text(path), error);
    EXPECT_TRUE(file) << error;
  }
  kb::Controller controller() const { return {file->compiled.get(), nullptr}; }
};

kb::Fsm fsm_of(const std::string& text) {
  Diagnostics d;
  const xpmc::model::SourceFile file("test.toml", text);
  auto f = kb::parse_fsm(file, d);
  EXPECT_TRUE(f) << xpmc::model::render(d, file);
  return f ? *f : kb::Fsm{};
}

struct Pair {
  kb::RobotLoop a, b;
  Pair(kb::Controller ca, kb::Controller cb, const kb::Scenario& s = {})
      : a(ca, kb::builtin_profile(), Mode::lulu, s, d), b(cb, kb::builtin_profile(), Mode::lulu, s, d2) {
    EXPECT_FALSE(d.has_errors() || d2.has_errors());
  }
  Diagnostics d, d2;
};

const fe::Verdict& verdict(const fe::DiffPart& p, fe::Equivalence e) {
  for (const auto& v : p.verdicts) {
    if (v.equivalence == e) return v;
  }
  throw std::logic_error("no such verdict");
}

const fe::LatencyRow& row(const fe::DiffPart& p, const std::string& stimulus) {
  for (const auto& r : p.latencies) {
    if (r.stimulus == stimulus) return r;
  }
  throw std::logic_error("no latency row " + stimulus);
}

const std::string kSegregation = XPMC_SOURCE_DIR "/examples/segregation.lulu";

// ---------------------------------------------------------------------------
// The LTS of a loop: a robot state per loop state, one tick per loop
// transition, and the labels of the alphabet both kinds of controller share.

TEST(ControllerLts, FsmLoopAsAnLts) {
  const kb::Fsm fsm = *kb::builtin_fsm("segregation");
  Diagnostics d;
  kb::RobotLoop loop(kb::Controller{nullptr, &fsm}, kb::builtin_profile(), Mode::lulu, {}, d);
  const fe::ControllerLts c = fe::controller_lts(loop, {});
  ASSERT_TRUE(c.complete);
  // Every robot state of the loop, and no other: the same count as
  // expanding the loop breadth-first by hand.
  std::set<std::vector<std::uint32_t>> seen{loop.initial()};
  std::vector<std::vector<std::uint32_t>> todo{loop.initial()};
  std::size_t ticks = 0;
  while (!todo.empty()) {
    auto s = todo.back();
    todo.pop_back();
    loop.expand(s);
    for (std::size_t i = 0; i < loop.successor_count(); ++i) {
      ++ticks;
      std::vector<std::uint32_t> t(loop.successor(i).begin(), loop.successor(i).end());
      if (seen.insert(t).second) todo.push_back(t);
    }
  }
  EXPECT_EQ(c.robot_states.size(), seen.size());
  EXPECT_EQ(c.ticks, ticks);
  // From INIT: in(R) then out(red, stopped, sending R) in the same tick.
  bool in_r = false, then_red = false;
  c.lts.for_each_out(c.lts.initial(), [&](fe::ActionId a, fe::StateId mid) {
    if (c.lts.actions().name(a) != "in(R)") return;
    in_r = true;
    EXPECT_TRUE(c.intermediate[mid]);
    c.lts.for_each_out(mid, [&](fe::ActionId o, fe::StateId) {
      then_red |= c.lts.actions().name(o) == "out(led=red, motion=stop, sent={R})";
    });
  });
  EXPECT_TRUE(in_r);
  EXPECT_TRUE(then_red);
  // Nothing arriving in INIT changes nothing: a silent step to itself.
  bool quiet = false;
  c.lts.for_each_out(c.lts.initial(), [&](fe::ActionId a, fe::StateId t) { quiet |= a == fe::kTau && t == 0; });
  EXPECT_TRUE(quiet);
}

TEST(ControllerLts, ObservingLessMergesLabels) {
  const kb::Fsm fsm = *kb::builtin_fsm("segregation");
  Diagnostics d;
  kb::RobotLoop loop(kb::Controller{nullptr, &fsm}, kb::builtin_profile(), Mode::lulu, {}, d);
  const auto all = fe::controller_lts(loop, {});
  const auto led = fe::controller_lts(loop, {true, false, false});
  std::size_t outs_all = 0, outs_led = 0;
  for (const auto& n : all.lts.actions().names()) outs_all += n.starts_with("out(") ? 1 : 0;
  for (const auto& n : led.lts.actions().names()) outs_led += n.starts_with("out(") ? 1 : 0;
  EXPECT_EQ(outs_led, 4u);  // red, green, blue, white: the LED is off only before the first change
  EXPECT_GT(outs_all, outs_led);
}

// ---------------------------------------------------------------------------
// The segregation colony against the paper's FSM.

class SegregationDiff : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    colony_ = new Colony(kSegregation);
    fsm_ = new kb::Fsm(*kb::builtin_fsm("segregation"));
    Pair p(colony_->controller(), kb::Controller{nullptr, fsm_});
    part_ = new fe::DiffPart(fe::diff_controllers(p.a, p.b, {}));
  }
  static void TearDownTestSuite() {
    delete part_;
    delete fsm_;
    delete colony_;
  }
  static Colony* colony_;
  static kb::Fsm* fsm_;
  static fe::DiffPart* part_;
};
Colony* SegregationDiff::colony_ = nullptr;
kb::Fsm* SegregationDiff::fsm_ = nullptr;
fe::DiffPart* SegregationDiff::part_ = nullptr;

TEST_F(SegregationDiff, SizesAndMinimisation) {
  const auto& p = *part_;
  EXPECT_EQ(p.a.robot_states, 2869u);  // the colony's loop, as `xpmc verify` explores it
  EXPECT_EQ(p.a.ticks, 25288u);
  EXPECT_TRUE(p.a.complete && p.b.complete);
  for (const auto* side : {&p.a, &p.b}) {
    ASSERT_EQ(side->minimised.size(), 3u);
    for (const auto& m : side->minimised) {
      EXPECT_TRUE(m.done);
      EXPECT_LT(m.states, side->lts_states) << fe::to_string(m.equivalence);
    }
    // branching equivalence is coarser than strong bisimilarity
    EXPECT_LE(side->minimised[1].states, side->minimised[0].states);
  }
}

TEST_F(SegregationDiff, NotEquivalentUnderAnyEquivalence) {
  for (auto e : {fe::Equivalence::strong, fe::Equivalence::branching, fe::Equivalence::trace}) {
    const auto& v = verdict(*part_, e);
    EXPECT_FALSE(v.inconclusive);
    EXPECT_FALSE(v.equivalent) << fe::to_string(e);
    ASSERT_TRUE(v.formula) << fe::to_string(e);
    // The shortest difference: R arrives in two ticks running. The colony
    // takes both without showing anything yet; the FSM shows red in the
    // first tick already, so it cannot take the second R before it.
    ASSERT_TRUE(v.trace);
    EXPECT_EQ(*v.trace, (std::vector<std::string>{"in(R)", "in(R)"}));
    EXPECT_EQ(v.trace_side, 0);
    ASSERT_TRUE(v.run_a && v.run_b);
    EXPECT_TRUE(v.run_a->complete);
    EXPECT_FALSE(v.run_b->complete);
    EXPECT_EQ(v.run_b->matched, 1u);
    EXPECT_EQ(v.run_b->offered, (std::vector<std::string>{"out(led=red, motion=stop, sent={R})"}));
  }
}

TEST_F(SegregationDiff, LatencyTablePinsTheDifferences) {
  const auto& p = *part_;
  EXPECT_EQ(p.latencies.size(), 3u + 3u + 6u);
  // One colour held: the FSM stops on it in the tick it arrives; the colony
  // needs 6 ticks until its LED, motors and message stop changing (3 to
  // decide, then the LED, the stop, the message).
  for (const std::string c : {"R", "G", "B"}) {
    const auto& r = row(p, c + " every tick");
    EXPECT_EQ(r.input_class, "one colour held");
    EXPECT_EQ(r.a.min, 6u);
    EXPECT_EQ(r.a.max, 6u);
    EXPECT_EQ(r.b.min, 1u);
    EXPECT_EQ(r.b.max, 1u);
    EXPECT_EQ(r.a.settled_in, r.b.settled_in);  // the same colour, stopped, sending it
  }
  // Two colours in one tick: the colony moves off white at random; the FSM
  // stops on whichever message came last.
  const auto& two = row(p, "{G,R} in one tick, then nothing");
  EXPECT_EQ(two.a.settled_in, (std::vector<std::string>{"out(led=white, motion=left, sent={})",
                                                        "out(led=white, motion=right, sent={})",
                                                        "out(led=white, motion=straight, sent={})"}));
  EXPECT_EQ(two.b.settled_in, (std::vector<std::string>{"out(led=green, motion=stop, sent={G})",
                                                        "out(led=red, motion=stop, sent={R})"}));
  EXPECT_EQ(two.b.max, 1u);
  // A colour change: the FSM is white for one tick and takes the new colour
  // in the next (its event is never cleared); the colony goes neutral and
  // takes the new colour once it hears it again.
  const auto& change = row(p, "R every tick until settled, then G every tick");
  EXPECT_EQ(change.input_class, "a colour change");
  EXPECT_EQ(change.b.min, 2u);
  EXPECT_EQ(change.b.max, 2u);
  ASSERT_TRUE(change.a.min && change.a.max);
  EXPECT_GT(*change.a.min, *change.b.max);
  EXPECT_EQ(change.a.settled_in, (std::vector<std::string>{"out(led=green, motion=stop, sent={G})"}));
  EXPECT_EQ(change.b.settled_in, change.a.settled_in);
}

TEST_F(SegregationDiff, SlowOneColourEnvironmentLeavesTheLatchQuirk) {
  // Only one colour per tick, and only while the controller is quiet; the
  // message sent is not observed. What is left is the FSM's latched event:
  // after red, G makes it white for a tick and then green, whatever arrives;
  // the colony turns white and waits, and so can take R next.
  kb::Scenario s;
  s.message_sets = std::vector<std::vector<std::string>>{{}, {"R"}, {"G"}, {"B"}};
  s.slow = true;
  Pair p(colony_->controller(), kb::Controller{nullptr, fsm_}, s);
  fe::DiffOptions o;
  o.observe = {true, true, false};
  o.latencies = false;
  const auto part = fe::diff_controllers(p.a, p.b, o);
  const auto& v = verdict(part, fe::Equivalence::branching);
  EXPECT_FALSE(v.equivalent);
  ASSERT_TRUE(v.trace);
  EXPECT_EQ(*v.trace, (std::vector<std::string>{"in(R)", "out(led=red, motion=stop)", "in(G)",
                                                "out(led=white, motion=straight)", "in(R)"}));
  EXPECT_EQ(v.trace_side, 0);
}

// ---------------------------------------------------------------------------
// Two FSMs that differ only in a decision tick: B waits one tick before it
// shows red. While inputs may arrive during that tick they are told apart;
// when inputs arrive only while a controller is quiet, B's waiting tick is
// silent and inert, and the two are branching bisimilar (not strongly).

const std::string kImmediate = XPMC_SOURCE_DIR "/tests/fsm_export/fsm/immediate.toml";

const std::string kDelayed = XPMC_SOURCE_DIR "/tests/fsm_export/fsm/delayed.toml";

TEST(ControllerDiff, EquivalentOnlyUnderASlowEnvironment) {
  const kb::Fsm a = fsm_of(file_text(kImmediate)), b = fsm_of(file_text(kDelayed));
  {
    Pair p(kb::Controller{nullptr, &a}, kb::Controller{nullptr, &b});
    const auto part = fe::diff_controllers(p.a, p.b, {});
    EXPECT_FALSE(verdict(part, fe::Equivalence::strong).equivalent);
    EXPECT_FALSE(verdict(part, fe::Equivalence::branching).equivalent);
    // the traces too: B can take a second R before it shows red
    EXPECT_FALSE(verdict(part, fe::Equivalence::trace).equivalent);
    const auto& r = row(part, "R every tick");
    EXPECT_EQ(r.a.max, 1u);
    EXPECT_EQ(r.b.max, 2u);
  }
  kb::Scenario slow;
  slow.slow = true;
  Pair p(kb::Controller{nullptr, &a}, kb::Controller{nullptr, &b}, slow);
  const auto part = fe::diff_controllers(p.a, p.b, {});
  EXPECT_FALSE(verdict(part, fe::Equivalence::strong).equivalent);
  const auto& branching = verdict(part, fe::Equivalence::branching);
  EXPECT_TRUE(branching.equivalent);
  EXPECT_FALSE(branching.formula);
  EXPECT_TRUE(verdict(part, fe::Equivalence::trace).equivalent);
}

TEST(ControllerDiff, AControllerEqualsItselfAndTheExampleFileEqualsTheBuiltin) {
  const kb::Fsm builtin = *kb::builtin_fsm("segregation");
  const kb::Fsm file = fsm_of(file_text(XPMC_SOURCE_DIR "/examples/fsm/segregation.toml"));
  Pair p(kb::Controller{nullptr, &builtin}, kb::Controller{nullptr, &file});
  fe::DiffOptions o;
  const auto part = fe::diff_controllers(p.a, p.b, o);
  for (const auto& v : part.verdicts) {
    EXPECT_TRUE(v.equivalent) << fe::to_string(v.equivalence);
    EXPECT_FALSE(v.trace);
    EXPECT_FALSE(v.formula);
  }
  for (const auto& r : part.latencies) {
    EXPECT_EQ(r.a.min, r.b.min) << r.stimulus;
    EXPECT_EQ(r.a.max, r.b.max) << r.stimulus;
    EXPECT_EQ(r.a.settled_in, r.b.settled_in) << r.stimulus;
  }
}

TEST(ControllerDiff, MinimisedLoopIsEquivalentToItsLoop) {
  Colony colony(kSegregation);
  Diagnostics d;
  kb::Scenario s;
  s.message_sets = std::vector<std::vector<std::string>>{{}, {"R"}, {"G"}};
  kb::RobotLoop loop(colony.controller(), kb::builtin_profile(), Mode::lulu, s, d);
  const auto c = fe::controller_lts(loop, {});
  for (auto e : {fe::Equivalence::strong, fe::Equivalence::branching, fe::Equivalence::trace}) {
    const fe::Lts m = fe::minimise(c.lts, e);
    EXPECT_TRUE(fe::compare(c.lts, m, e).equivalent) << fe::to_string(e);
    const fe::Lts again = fe::minimise(m, e);
    EXPECT_EQ(again.state_count(), m.state_count()) << fe::to_string(e);
    EXPECT_EQ(again.transition_count(), m.transition_count()) << fe::to_string(e);
  }
}

}  // namespace

namespace {

// The corpus's dispersion colony against the paper's dispersion FSM: the
// same traces of observations, but the colony's silent decision ticks
// give it other branching structure.
TEST(ControllerDiff, DispersionColonyIsTraceEquivalentToTheDispersionFsm) {
  const std::string path = XPMC_CORPUS_DIR "/lulu_kilobot_c__test_disperse.lulu";
  XPMC_REQUIRE_CORPUS();
  Colony colony(path);
  const kb::Fsm fsm = *kb::builtin_fsm("dispersion");
  Pair p(colony.controller(), kb::Controller{nullptr, &fsm});
  const auto part = fe::diff_controllers(p.a, p.b, {});
  EXPECT_TRUE(verdict(part, fe::Equivalence::trace).equivalent);
  const auto& branching = verdict(part, fe::Equivalence::branching);
  EXPECT_FALSE(branching.equivalent);
  EXPECT_FALSE(branching.trace);  // no trace tells them apart
  EXPECT_TRUE(branching.formula);
  EXPECT_FALSE(verdict(part, fe::Equivalence::strong).equivalent);
  EXPECT_EQ(part.a.robot_states, 61u);  // as examples/dispersion.props explores it
  EXPECT_TRUE(part.latencies.empty());  // no message objects
}

}  // namespace
