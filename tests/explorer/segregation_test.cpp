// The follower of the paper's segregation task (examples/segregation.lulu,
// docs/segregation.md) in its robot's control loop, under free inputs (any
// subset of {R, G, B} may arrive at every tick), built-in Kilobot profile,
// mode lulu: the size of the closed loop, the verdict of every property of
// examples/segregation.props, and the step counts the paper reports.
//
// Hand analysis of the step counts. One tick = one colony step. A latency
// counts transitions from the state after the tick in which the command
// checked in_global_env, so "k steps of the command" is a latency of k - 1
// to its next idle state {e, e, e}, and "the motion agent holds m_0 at the
// paper's 4th step" a latency of 3.
//
//   one signal c, colour N or c (paper: 3 decision steps, 4 to stop)
//     t0 check      {e,e,e} -> {R,e,e}          < e<I=>R / e->e, ... x3 >
//     t1 generate   {R,e,e} -> {N|R, c_R, m_0}  R<->N / R<->R writes R as the colour
//     t2 send       {N|R, c_R, m_0} -> {e,e,e}  c_R, m_0 into env, old colour dropped
//     t3            motion takes m_0, led_rgb takes c_R and makes R + END
//                   (and the command checks again)
//     t4            led_rgb puts R + END into out_global_env
//     t5            the loop broadcasts R (step 3 of the tick)
//     => the command is idle 2 after t0 (3 steps); the motion agent holds
//        m_0 and the LED is red 3 after t0; sent[R] 5 after t0.
//   one signal, another colour (the paper gives no figure)
//     t0 check, t1 take the old colour, make c_W and a random m_X,
//     t2 send c_W and m_X (the old colour becomes N), t3 store N (and the
//     motion agent takes m_X, the LED agent c_W)
//     => 4 steps: idle 3 after t0, the motion agent holds the move 3 after t0.
//   several signals (paper: 5 decision steps)
//     t0 check {R,G,e}, t1 reduce to {W,e,e}, t2 take the colour, make c_W
//     and m_X, t3 send, t4 store N (the motion agent takes m_X)
//     => 5 steps: idle 4 after t0, the motion agent holds the move 4 after t0.
//   Around these: the command checks at least every 5 ticks (the several
//   path), so a colour that arrives is taken within 4; R and G arriving
//   together make the robot move within 6 (4 from an idle command, 2 more
//   when it has just taken a single signal to stop on: generate and send
//   first), or 0 to 3 when a move decided earlier reaches the motors first.
#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_set>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "explorer_testing.hpp"
#include "xpmc/explorer/robot_system.hpp"

namespace {

namespace ex = xpmc::explorer;
namespace kb = xpmc::kilobot;
namespace xt = xpmc::testing;
using xpmc::model::Mode;

std::filesystem::path example(const char* name) { return xt::source_dir() / "examples" / name; }

std::uint32_t agent_index(const xpmc::model::CompiledModel& m, std::string_view name) {
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    if (m.agents()[a].name == name) return a;
  }
  ADD_FAILURE() << "no agent " << name;
  return 0;
}

std::size_t nth_line_offset(const std::string& text, std::uint32_t line) {
  std::size_t offset = 0;
  for (std::uint32_t l = 1; l < line && offset != std::string::npos; ++l) {
    offset = text.find('\n', offset);
    if (offset != std::string::npos) ++offset;
  }
  return offset == std::string::npos ? text.size() : offset;
}

// The example explored once and its properties checked once, for every test
// of the suite that needs them (the search is the expensive part under the
// sanitizers, and ctest runs each test in a process of its own: done on
// first use).
class Segregation : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    verdicts_.reset();
    props_.reset();
    explored_.reset();
    system_.reset();
    runnable_.reset();
  }
  static const xpmc::model::CompiledModel& model() {
    if (!runnable_) runnable_ = xpmc::workload::load_file(example("segregation.lulu"));
    return *runnable_->compiled;
  }
  static ex::RobotSystem& system() {
    if (!system_) system_ = std::make_unique<ex::RobotSystem>(model(), kb::builtin_profile(), Mode::lulu);
    return *system_;
  }
  // the closed loop explored, with its edges (CTL and latency need them)
  static const ex::ExploreResult& explored() {
    if (!explored_) {
      ex::ExploreOptions o;
      o.keep_edges = true;
      explored_ = std::make_unique<ex::ExploreResult>(ex::explore(system(), o));
    }
    return *explored_;
  }
  static const ex::ExploredGraph& graph() { return *explored().graph; }
  // the properties of examples/segregation.props checked on it
  static const std::vector<ex::PropertyResult>& verdicts() {
    if (!verdicts_) {
      // the %robot section: the properties before the first %scenario
      std::string text = xt::read_text(example("segregation.props"));
      const auto directives = ex::take_directives(text);
      EXPECT_FALSE(directives.empty());
      EXPECT_EQ(directives.front().word, "robot");
      for (const auto& d : directives) {
        if (d.word != "scenario") continue;
        const auto cut = nth_line_offset(text, d.line);
        text.replace(cut, std::string::npos, std::string(text.size() - cut, ' '));
        break;
      }
      props_ = std::make_unique<xt::ParsedProperties>(xt::parse_props(text));
      xpmc::model::Diagnostics d;
      auto checker = ex::PropertyChecker::bind(props_->properties, system(), d);
      EXPECT_TRUE(checker) << xpmc::model::render(d, *props_->file);
      verdicts_ = std::make_unique<std::vector<ex::PropertyResult>>();
      if (checker) *verdicts_ = checker->check(explored());
    }
    return *verdicts_;
  }

 private:
  static inline std::unique_ptr<xpmc::workload::Runnable> runnable_;
  static inline std::unique_ptr<ex::RobotSystem> system_;
  static inline std::unique_ptr<xt::ParsedProperties> props_;
  static inline std::unique_ptr<ex::ExploreResult> explored_;
  static inline std::unique_ptr<std::vector<ex::PropertyResult>> verdicts_;
};

// A plain breadth-first search over RobotLoop::expand into a hash set: the
// reference for the explorer's state and transition counts (the transitions
// are the distinct successors of every state, as the explorer counts them).
struct Naive {
  std::size_t states = 0, transitions = 0, terminal = 0;
};
struct WordsHash {
  std::size_t operator()(const std::vector<std::uint32_t>& w) const noexcept {
    std::size_t h = 1469598103934665603ull;
    for (auto x : w) h = (h ^ x) * 1099511628211ull;
    return h;
  }
};
Naive naive_search(kb::RobotLoop& loop) {
  std::unordered_set<std::vector<std::uint32_t>, WordsHash> seen{loop.initial()};
  std::vector<std::vector<std::uint32_t>> queue{loop.initial()};
  Naive n;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const auto state = queue[i];
    if (loop.expand(state) != xpmc::model::StepStatus::finished) ++n.terminal;
    n.transitions += loop.successor_count();
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      std::vector<std::uint32_t> s(loop.successor(k).begin(), loop.successor(k).end());
      if (seen.insert(s).second) queue.push_back(std::move(s));
    }
  }
  n.states = seen.size();
  return n;
}

TEST_F(Segregation, TheClosedLoopIsSmallAndAgreesWithAPlainSearch) {
  const auto& loop = system().loop();
  // R, G, B arrive (what <I=> rules take); R, G, B are sent (what <=O> rules give)
  ASSERT_EQ(loop.receivable().size(), 3u);
  ASSERT_EQ(loop.sendable().size(), 3u);

  const auto& result = explored();
  ASSERT_TRUE(result.complete());
  EXPECT_TRUE(result.overflows.empty());
  EXPECT_EQ(result.statistics.states, 2869u);
  EXPECT_EQ(result.statistics.transitions, 25288u);
  EXPECT_EQ(result.statistics.depth, 9u);

  kb::RobotLoop plain(model(), kb::builtin_profile(), Mode::lulu);
  const Naive n = naive_search(plain);
  EXPECT_EQ(n.states, 2869u);
  EXPECT_EQ(n.transitions, 25288u);
  EXPECT_EQ(n.terminal, 0u);  // never halted, never an error

  // What each agent goes through, counted by hand from its programs:
  //   command: idle {e,e,e}; after a check the 7 non-empty subsets of
  //     {R,G,B}; {N|c, c_c, m_0} for c in R,G,B (6); {c_W, m_X, S} for X in
  //     S,L,R and S in N,R,G,B (12); {W,e,e}; {N,e,e}: 28 in all;
  //   motion: {e,e,e} and {m_X,e,e} for the 4 motion objects: 5;
  //   led_rgb: {e,e,e}, {c_X, X, END} for X in R,G,B, {c_W, END, e}: 5;
  //   the dedup agents never change ({X,X,e}): 1 each.
  // The colony as a whole has 456 configurations (its words without the
  // loop's), 134 of them when in_global_env is left out: the messages
  // waiting for the command's next check and, in the loop, what arrived in
  // the last tick, the message being sent and the LED and motors make the
  // rest.
  const auto& m = model();
  for (const auto& [name, expected] : std::map<std::string, std::size_t>{
           {"command", 28}, {"motion", 5}, {"led_rgb", 5}, {"dedup_R", 1}, {"dedup_G", 1}, {"dedup_B", 1}}) {
    const auto& a = m.agents()[agent_index(m, name)];
    std::set<std::vector<std::uint32_t>> contents;
    for (std::uint32_t s = 0; s < graph().size(); ++s) {
      const auto w = graph().words(s);
      contents.emplace(w.begin() + a.first_slot, w.begin() + a.first_slot + a.capacity);
    }
    EXPECT_EQ(contents.size(), expected) << name;
  }
  std::set<std::vector<std::uint32_t>> colony, without_in;
  for (std::uint32_t s = 0; s < graph().size(); ++s) {
    const auto w = graph().words(s);
    std::vector<std::uint32_t> c(w.begin(), w.begin() + m.word_count());
    colony.insert(c);
    for (auto x : loop.receivable()) c[m.env_word(m.in_global_env(), x)] = 0;
    without_in.insert(c);
  }
  EXPECT_EQ(colony.size(), 456u);
  EXPECT_EQ(without_in.size(), 134u);
}

// The choices Lulu makes at random: in every reachable colony configuration,
// for every subset of messages that may arrive, the command has exactly one
// applicable program or the four move programs (two straight, one left, one
// right: 50/25/25 %), and every other agent at most one. So no decision but
// the direction is left to chance, and no idle program competes with a
// useful one.
TEST_F(Segregation, OnlyTheDirectionIsChosenAtRandom) {
  const auto& m = model();
  xpmc::model::Stepper stepper(m, Mode::lulu);
  const auto command = agent_index(m, "command");
  const auto end = m.find_object("END");
  ASSERT_TRUE(end);
  // applicability depends on the colony's words only
  std::set<std::vector<std::uint32_t>> configurations;
  for (std::uint32_t s = 0; s < graph().size(); ++s) {
    const auto w = graph().words(s);
    configurations.emplace(w.begin(), w.begin() + m.word_count());
  }
  std::map<std::string, std::size_t> directions;  // of the four move programs, by motion object
  std::size_t four = 0;
  for (const auto& words : configurations) {
    for (std::uint32_t mask = 0; mask < 8; ++mask) {
      // the tick before its colony step: messages in, out_global_env sent
      xpmc::model::Configuration config{words};
      for (std::size_t i = 0; i < 3; ++i) {
        if ((mask >> i) & 1) ++config.words[m.env_word(m.in_global_env(), system().loop().receivable()[i])];
      }
      if (config.words[m.env_word(m.out_global_env(), *end)] != 0) {
        for (xpmc::model::ObjectId o = 0; o < m.objects().size(); ++o) config.words[m.env_word(m.out_global_env(), o)] = 0;
      }
      for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
        const auto options = stepper.applicable(a, config);
        if (a != command) {
          ASSERT_LE(options.size(), 1u) << m.agents()[a].name << " in " << m.to_text(config);
          continue;
        }
        ASSERT_TRUE(options.size() == 1 || options.size() == 4) << m.to_text(config);
        if (options.size() != 4 || four++ > 0) continue;
        for (const auto& o : options) {
          const auto& p = m.programs()[m.agents()[a].first_program + static_cast<std::uint32_t>(o.program)];
          for (std::uint32_t k = 0; k < p.rule_count; ++k) {
            const auto& rule = m.rules()[p.first_rule + k].first;
            if (m.objects()[rule.rhs].starts_with("m_")) ++directions[m.objects()[rule.rhs]];
          }
        }
      }
    }
  }
  EXPECT_GT(four, 0u);
  EXPECT_EQ(directions, (std::map<std::string, std::size_t>{{"m_L", 1}, {"m_R", 1}, {"m_S", 2}}));
}

std::string verdicts_text(const std::vector<ex::PropertyResult>& verdicts) {
  std::string out;
  for (const auto& v : verdicts) {
    out += fmt::format("  {}: {} ({})\n", v.property->name, ex::to_string(v.verdict), v.message);
  }
  return out;
}

// Every property of examples/segregation.props, by name, with its verdict,
// and the exact latencies.
TEST_F(Segregation, ThePropertiesOfTheExampleHaveTheirVerdicts) {
  ASSERT_TRUE(explored().complete());
  const auto& verdicts = Segregation::verdicts();

  using V = ex::Verdict;
  const std::map<std::string, V> expected{
      {"no_conflict", V::holds},
      {"no_halt", V::holds},
      {"fits_firmware", V::holds},
      {"at_most_one", V::holds},
      {"one_colour", V::holds},
      {"colour_kept", V::holds},
      {"one_led_object", V::holds},
      {"stop_with_colour", V::holds},
      {"white_iff_moving", V::holds},
      {"stopped_red", V::holds},
      {"stopped_green", V::holds},
      {"stopped_blue", V::holds},
      // a red robot that hears G: one step after the check the command holds
      // the old colour R with c_W and a move, the environment no colour, and
      // the robot is still stopped and red (5 ticks from the start)
      {"stopped_red_naive", V::violated},
      {"one_broadcast", V::holds},
      {"reach_red", V::holds},
      {"reach_green", V::holds},
      {"reach_blue", V::holds},
      {"reach_white", V::holds},
      {"reach_straight", V::holds},
      {"reach_left", V::holds},
      {"reach_right", V::holds},
      {"reach_sent_red", V::holds},
      {"red_always_possible", V::holds},
      // free inputs: a robot may hear R with G, or G after R, and move
      {"recv_red", V::violated},
      {"recv_taken", V::holds},
      {"adopt_red_led", V::holds},
      {"adopt_red_stop", V::holds},
      {"adopt_red_sent", V::holds},
      {"white_silent", V::holds},
      {"stop_red_led", V::holds},
      {"stop_red_stop", V::holds},
      {"decide_stop", V::holds},
      {"decide_move", V::holds},
      {"move_after_other", V::holds},
      {"decide_several", V::holds},
      {"move_after_several", V::holds},
      {"recv_several_move", V::holds},
  };
  ASSERT_EQ(verdicts.size(), expected.size()) << verdicts_text(verdicts);
  std::map<std::string, const ex::PropertyResult*> by_name;
  for (const auto& v : verdicts) {
    ASSERT_FALSE(v.property->name.empty()) << "every property of the example is named";
    ASSERT_TRUE(by_name.emplace(v.property->name, &v).second) << "two properties named " << v.property->name;
  }
  for (const auto& [name, verdict] : expected) {
    ASSERT_TRUE(by_name.count(name)) << "no property " << name << "\n" << verdicts_text(verdicts);
    EXPECT_EQ(by_name[name]->verdict, verdict) << name << ": " << by_name[name]->message;
  }

  // the shortest ways there (BFS depth = ticks from the start): the first
  // colour after 4 ticks (R arrives and is taken, generate, send, the LED
  // agent takes c_R), white and a move after 5 (several signals: one more
  // step to reduce them), the first broadcast after 6 (the LED agent puts R
  // and END into out_global_env at tick 5, the loop sends them at tick 6)
  auto shortest = [&](const char* name) { return by_name[name]->evidence.at(0).states.size() - 1; };
  EXPECT_EQ(shortest("reach_red"), 4u);
  EXPECT_EQ(shortest("reach_white"), 5u);
  EXPECT_EQ(shortest("reach_left"), 5u);
  EXPECT_EQ(shortest("reach_sent_red"), 6u);
  EXPECT_EQ(shortest("stopped_red_naive"), 5u);

  struct Latency {
    std::uint64_t min, max;
  };
  const std::map<std::string, Latency> latencies{
      // every R is taken by the command's next check: at once, or after the
      // 4 further steps of a several-signal decision
      {"recv_taken", {0, 4}},
      // a neutral robot that takes R alone: LED red and motion agent holding
      // m_0 3 ticks later (the paper's 4 steps: check, generate, send,
      // take); broadcasting R 5 ticks later
      {"adopt_red_led", {3, 3}},
      {"adopt_red_stop", {3, 3}},
      {"adopt_red_sent", {5, 5}},
      // white: the empty message goes out 2 ticks later (out_global_env, sent)
      {"white_silent", {2, 2}},
      // neutral or red: a red robot's LED is already red (0); its motion
      // agent still holds the previous stop when it decides again at once (0)
      {"stop_red_led", {0, 3}},
      {"stop_red_stop", {0, 3}},
      // decision steps - 1: 3 (paper: 3), 4, 5 (paper: 5)
      {"decide_stop", {2, 2}},
      {"decide_move", {3, 3}},
      {"move_after_other", {3, 3}},
      {"decide_several", {4, 4}},
      {"move_after_several", {4, 4}},
      {"recv_several_move", {0, 6}},
  };
  for (const auto& [name, l] : latencies) {
    const auto* v = by_name[name];
    ASSERT_TRUE(v->latency) << name;
    EXPECT_FALSE(v->latency->unbounded) << name;
    EXPECT_EQ(v->latency->min, l.min) << name;
    EXPECT_EQ(v->latency->max, l.max) << name;
  }
  // recv_red: unbounded; the lasso avoids a red LED forever (R, G and B keep
  // arriving and the robot keeps moving)
  const auto* recv_red = by_name["recv_red"];
  ASSERT_TRUE(recv_red->latency);
  EXPECT_TRUE(recv_red->latency->unbounded);
  EXPECT_EQ(recv_red->latency->min, 0u);
  ASSERT_FALSE(recv_red->evidence.empty());
  EXPECT_TRUE(recv_red->evidence[0].loop_start.has_value());
}

// R and G heard at every tick, in the closed loop: the in_global_env count of
// R after each of `ticks` ticks (whatever the colony chooses: its only random
// choice, the direction, does not change the counts).
std::vector<std::uint32_t> r_counts_when_r_and_g_keep_arriving(const xpmc::model::CompiledModel& m, int ticks) {
  kb::RobotLoop loop(m, kb::builtin_profile(), Mode::lulu);
  const auto r = *m.find_object("R");
  const auto g = *m.find_object("G");
  std::vector<std::uint32_t> state = loop.initial(), counts;
  for (int t = 1; t <= ticks; ++t) {
    EXPECT_EQ(loop.expand(state), xpmc::model::StepStatus::finished);
    // the successor whose recv words say: R and G arrived, B did not
    std::size_t k = 0;
    for (; k < loop.successor_count(); ++k) {
      bool match = true;
      for (std::size_t i = 0; i < loop.receivable().size(); ++i) {
        const bool wanted = loop.receivable()[i] == r || loop.receivable()[i] == g;
        match = match && loop.successor(k)[loop.received_word(i)] == (wanted ? 1u : 0u);
      }
      if (match) break;
    }
    if (k == loop.successor_count()) {
      ADD_FAILURE() << "no successor for R and G at tick " << t;
      break;
    }
    state.assign(loop.successor(k).begin(), loop.successor(k).end());
    counts.push_back(state[m.env_word(m.in_global_env(), r)]);
  }
  return counts;
}

// With the dedup agents: R and G at every tick keep the robot moving, and
// in_global_env never holds more than 1 copy after a tick.
TEST_F(Segregation, ColoursHeardAtEveryTickDoNotPileUp) {
  const auto counts = r_counts_when_r_and_g_keep_arriving(model(), 400);
  ASSERT_EQ(counts.size(), 400u);
  EXPECT_EQ(*std::max_element(counts.begin(), counts.end()), 1u);
}

// Without the dedup agents (the command alone reads in_global_env, as in the
// paper), a colour heard at every tick piles up while the command decides:
// it takes one copy of each colour per check, and checks only every 3 to 5
// ticks.
//   - The bound the complete model keeps (count bound 1) is passed after 3
//     ticks: R and G arrive and are taken at t1, R arrives again at t2 and
//     t3 while the command reduces and generates: 2 copies. (The search is
//     cut at depth 3: this is the shortest such trace.)
//   - Hearing R and G at every tick: the command checks at t1, t6, t11, ...
//     (the several path: check, reduce, generate, send, store) and takes one
//     R each time while 5 arrive, so after tick 5k + j (j = 1..5) R counts
//     4k + j - 1: 4k after every check, and 256, past the firmware's
//     uint8_t, first after tick 5 * 63 + 5 = 320.
TEST(SegregationWithoutDedup, MessagesPileUp) {
  std::string text = xt::read_text(example("segregation.lulu"));
  const std::string b = "B = {command, motion, led_rgb, dedup_R, dedup_G, dedup_B};";
  ASSERT_NE(text.find(b), std::string::npos);
  text.replace(text.find(b), b.size(), "B = {command, motion, led_rgb};");
  for (const char* agent : {"dedup_R = (", "dedup_G = (", "dedup_B = ("}) {
    const auto at = text.find(agent);
    ASSERT_NE(at, std::string::npos);
    text.erase(at, text.find('\n', at) - at);
  }
  auto r = xpmc::workload::load_text("segregation_without_dedup.lulu", text);
  const auto& m = *r->compiled;
  ASSERT_EQ(m.agents().size(), 3u);
  ex::RobotSystem system(m, kb::builtin_profile(), Mode::lulu);
  auto props = xt::parse_props("no_error; counts_fit(1)");
  ex::ExploreOptions o;
  o.count_bound = 1;
  o.max_depth = 3;
  auto c = xt::check(system, props, o);
  EXPECT_FALSE(c.result.complete());
  ASSERT_FALSE(c.result.overflows.empty());
  for (const auto& overflow : c.result.overflows) {
    bool in_global = false;  // only in_global_env overflows
    for (xpmc::model::ObjectId x : system.loop().receivable()) {
      in_global = in_global || overflow.word == m.env_word(m.in_global_env(), x);
    }
    EXPECT_TRUE(in_global) << system.word_text(overflow.word);
    EXPECT_EQ(overflow.depth, 3u);
  }
  ASSERT_EQ(c.verdicts.size(), 2u);
  EXPECT_EQ(c.verdicts[0].verdict, ex::Verdict::inconclusive);
  EXPECT_EQ(c.verdicts[1].verdict, ex::Verdict::violated);  // the trace to a count of 2
  ASSERT_EQ(c.verdicts[1].evidence.size(), 1u);
  EXPECT_TRUE(c.verdicts[1].evidence[0].overflow.has_value());
  EXPECT_EQ(c.verdicts[1].evidence[0].states.size(), 3u);  // t0, t1, t2, then the overflow at t3

  const auto counts = r_counts_when_r_and_g_keep_arriving(m, 321);
  ASSERT_EQ(counts.size(), 321u);
  for (int t = 1; t <= 321; ++t) {
    const int k = (t - 1) / 5, j = t - 5 * k;
    ASSERT_EQ(counts[static_cast<std::size_t>(t - 1)], static_cast<std::uint32_t>(4 * k + j - 1)) << "tick " << t;
  }
  EXPECT_EQ(counts[318], 255u);  // after tick 319
  EXPECT_EQ(counts[319], 256u);  // after tick 320
}

}  // namespace
