// The quotient and diff views (reports/lts_views.hpp) drawn through
// Graphviz and read back: the nodes and edges of a quotient are the blocks
// of minimise() and the pairs of blocks it joins; the diff of the
// segregation colony and the paper's FSM, and of that FSM and a variant
// that differs late, draws the shortest distinguishing trace as a chain of
// red edges from the initial pair to a mismatch; a controller against
// itself has no mismatch; past the limits only the path and its neighbours
// are drawn.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "svg_testing.hpp"
#include "workload.hpp"
#include "xpmc/fsm_export/controller_diff.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/reports/lts_views.hpp"
#include "xpmc/reports/render.hpp"

namespace {

namespace fe = xpmc::fsm_export;
namespace kb = xpmc::kilobot;
namespace rp = xpmc::reports;
using xpmc::testing::Svg;

const std::string kRed = "#d62728";

std::string example(const std::string& name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

Svg svg_of(const rp::Drawing& d) { return Svg(rp::render(d, rp::Format::svg)); }

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A controller in its loop: a colony file or a built-in FSM, free inputs
// or a scenario file.
struct Controller {
  std::unique_ptr<xpmc::workload::Runnable> colony;
  std::optional<kb::Fsm> fsm;
  std::unique_ptr<xpmc::model::SourceFile> scenario_file;
  std::unique_ptr<kb::RobotLoop> loop;
  fe::ControllerLts lts;

  Controller(const std::string& spec, const std::string& scenario, const fe::Observe& observe = {},
             std::optional<kb::Fsm> given = std::nullopt) {
    kb::Controller c{nullptr, nullptr};
    if (given || spec.starts_with("fsm:")) {
      fsm = given ? std::move(given) : kb::builtin_fsm(spec.substr(4));
      c.fsm = &*fsm;
    } else {
      colony = xpmc::workload::load_file(spec);
      c.colony = colony->compiled.get();
    }
    kb::Scenario s;
    xpmc::model::Diagnostics d;
    if (!scenario.empty()) {
      scenario_file = std::make_unique<xpmc::model::SourceFile>(scenario, file_text(scenario));
      auto parsed = kb::parse_scenario(*scenario_file, d);
      EXPECT_TRUE(parsed) << scenario;
      if (parsed) s = *parsed;
    }
    loop = std::make_unique<kb::RobotLoop>(c, kb::builtin_profile(), xpmc::model::Mode::lulu, s, d);
    EXPECT_FALSE(d.has_errors()) << spec;
    lts = fe::controller_lts(*loop, observe);
  }
  rp::ControllerSide side(const std::string& name, const fe::Observe& observe = {}) const {
    return {name, rp::robot_observations(lts, *loop, observe)};
  }
};

// The paper's segregation FSM, but BLUE_STOP stops red at once on R
// instead of moving off: the two differ only after B, then R.
kb::Fsm late_variant() {
  std::string text = file_text(example("fsm/segregation.toml"));
  const std::string old = "from = [\"GREEN_STOP\", \"BLUE_STOP\"]\non = \"RECV_RED\"\nto = \"WHITE_MOVE_RAND\"\n";
  const auto at = text.find(old);
  EXPECT_NE(at, std::string::npos) << "examples/fsm/segregation.toml changed";
  if (at != std::string::npos) {
    text.replace(at, old.size(),
                 "from = [\"GREEN_STOP\"]\non = \"RECV_RED\"\nto = \"WHITE_MOVE_RAND\"\n\n"
                 "[[transition]]\nfrom = [\"BLUE_STOP\"]\non = \"RECV_RED\"\nto = \"RED_STOP\"\n");
  }
  xpmc::model::Diagnostics d;
  const xpmc::model::SourceFile file("variant.toml", text);
  auto fsm = kb::parse_fsm(file, d);
  EXPECT_TRUE(fsm) << xpmc::model::render(d, file);
  return fsm ? *fsm : kb::Fsm{};
}

std::size_t block_pairs(const fe::Lts& m) {
  std::set<std::pair<fe::StateId, fe::StateId>> pairs;
  for (fe::StateId s = 0; s < m.state_count(); ++s) {
    m.for_each_out(s, [&](fe::ActionId, fe::StateId t) { pairs.insert({s, t}); });
  }
  return pairs.size();
}

bool some_text(const Svg& svg, const std::string& part) {
  for (const auto& t : svg.strings("//s:text")) {
    if (t.find(part) != std::string::npos) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------

TEST(QuotientView, OneNodePerBlockAndOneEdgePerPairOfBlocks) {
  struct Case {
    std::string spec, scenario;
  };
  const Case cases[] = {
      {"fsm:segregation", ""},
      {"fsm:segregation", example("scenarios/only_red.toml")},
      {example("segregation.lulu"), example("scenarios/only_red.toml")},
  };
  for (const auto& c : cases) {
    const Controller ctl(c.spec, c.scenario);
    for (auto e : {fe::Equivalence::strong, fe::Equivalence::branching, fe::Equivalence::trace}) {
      const fe::Lts m = fe::minimise(ctl.lts.lts, e);
      ASSERT_LE(m.state_count(), 300u) << c.spec << " " << c.scenario << ": the case should be drawn whole";
      const auto drawn = rp::quotient_view(ctl.lts, ctl.side(c.spec), e, {});
      EXPECT_FALSE(drawn.reduced);
      EXPECT_EQ(drawn.quotient_states, m.state_count());
      EXPECT_EQ(drawn.quotient_transitions, m.transition_count());
      EXPECT_EQ(drawn.lts_states, ctl.lts.lts.state_count());
      const Svg svg = svg_of(drawn.drawing);
      ASSERT_TRUE(svg.valid());
      const std::string what = fmt::format("{} {} {}", c.spec, c.scenario, fe::to_string(e));
      // the blocks and the point the start arrow comes from
      EXPECT_EQ(svg.nodes(), m.state_count() + 1) << what;
      EXPECT_EQ(svg.edges(), block_pairs(m) + 1) << what;
      const std::string minimised_by =
          e == fe::Equivalence::trace ? "minimised by trace equivalence"
                                      : fmt::format("minimised by {} bisimulation", fe::to_string(e));
      EXPECT_TRUE(some_text(svg, fmt::format("the LTS of {} states / {} transitions {}: {} states, {} transitions",
                                             ctl.lts.lts.state_count(), ctl.lts.lts.transition_count(),
                                             minimised_by, m.state_count(), m.transition_count())))
          << what << ": " << drawn.drawing.title;
    }
  }
}

TEST(QuotientView, ABlockShowsWhatItsStatesShowWhenTheyAgree) {
  // Computed again from the strong partition: the blocks whose states (an
  // intermediate one as the robot state it left) all show one observation.
  const Controller ctl(example("segregation.lulu"), example("scenarios/only_red.toml"));
  const fe::Partition p = fe::strong_bisimulation(ctl.lts.lts);
  std::vector<std::set<std::string>> shown(p.count);
  for (fe::StateId s = 0; s < p.block.size(); ++s) {
    shown[p.block[s]].insert(
        fe::observation_label(*ctl.loop, ctl.lts.robot_states[ctl.lts.robot_of[s]], fe::Observe{}));
  }
  std::size_t agreeing = 0, red = 0;
  for (const auto& labels : shown) {
    agreeing += labels.size() == 1 ? 1 : 0;
    red += labels.size() == 1 && labels.begin()->starts_with("out(led=red") ? 1 : 0;
  }
  ASSERT_GT(agreeing, 0u);
  const Svg svg = svg_of(rp::quotient_view(ctl.lts, ctl.side("colony"), fe::Equivalence::strong, {}).drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.count("//s:g[@class='node'][s:text[starts-with(., 'led=')]]"), agreeing);
  // filled with the LED colour as the FSM view fills its states
  EXPECT_EQ(svg.count("//s:g[@class='node'][s:path[@fill='#f4a6a6']]"), red);
  // the initial block in bold, tau edges dashed
  EXPECT_EQ(svg.count("//s:g[@class='node'][s:path[@stroke-width='2.5']]"), 1u);
}

TEST(QuotientView, WithoutTheLoopReadsWhatIsShownOffTheOutputActions) {
  // Read off the LTS, a block shows an observation only where the loop's
  // words show the same one.
  const Controller ctl("fsm:segregation", "");
  const auto with_loop = rp::quotient_view(ctl.lts, ctl.side("fsm"), fe::Equivalence::branching, {});
  const auto inferred = rp::quotient_view(ctl.lts, {"fsm", {}}, fe::Equivalence::branching, {});
  ASSERT_EQ(inferred.drawing.nodes.size(), with_loop.drawing.nodes.size());
  std::size_t shown = 0;
  for (std::size_t i = 0; i < inferred.drawing.nodes.size(); ++i) {
    const auto& label = inferred.drawing.nodes[i].label;
    EXPECT_TRUE(with_loop.drawing.nodes[i].label.starts_with(label)) << label;
    shown += label.find("led=") != std::string::npos ? 1 : 0;
  }
  EXPECT_GT(shown, 0u);
}

TEST(QuotientView, PastTheLimitsDrawsTheBlocksNearestTheInitialOne) {
  // the colony under free inputs: hundreds of blocks
  const Controller ctl(example("segregation.lulu"), "");
  const fe::Lts m = fe::minimise(ctl.lts.lts, fe::Equivalence::branching);
  rp::LtsViewOptions o;
  o.max_nodes = 25;
  o.max_edges = 80;
  ASSERT_GT(m.state_count(), o.max_nodes);
  const auto drawn = rp::quotient_view(ctl.lts, ctl.side("colony"), fe::Equivalence::branching, o);
  EXPECT_TRUE(drawn.reduced);
  EXPECT_EQ(drawn.quotient_states, m.state_count());
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_LE(svg.nodes(), o.max_nodes + 1);
  EXPECT_LE(svg.edges(), o.max_edges + 1);
  EXPECT_GE(svg.nodes(), 3u);
  EXPECT_TRUE(some_text(svg, "only the")) << drawn.drawing.title;
  EXPECT_TRUE(some_text(svg, fmt::format("{} states", m.state_count()))) << drawn.drawing.title;
}

// ---------------------------------------------------------------------------

struct Diffed {
  Controller a, b;
  fe::DiffPart part;
  Diffed(const std::string& sa, const std::string& sb, const std::string& scenario,
         std::optional<kb::Fsm> fsm_b = std::nullopt, std::size_t max_states = 1u << 22)
      : a(sa, scenario), b(sb, scenario, {}, std::move(fsm_b)) {
    fe::DiffOptions o;
    o.latencies = false;
    o.max_states = max_states;
    part = fe::diff_controllers(*a.loop, *b.loop, o);
  }
};

// The red edges of the SVG as (from, to) node names, and the chain they
// make from the initial pair: its nodes.
std::vector<std::string> red_chain(const Svg& svg, std::size_t& red_edges) {
  const auto titles = svg.strings("//s:g[@class='edge'][s:path[@stroke='" + kRed + "']]/s:title");
  red_edges = titles.size();
  std::map<std::string, std::string> next;
  for (const auto& t : titles) {
    const auto arrow = t.find("->");
    if (arrow != std::string::npos) next[t.substr(0, arrow)] = t.substr(arrow + 2);
  }
  std::vector<std::string> chain{"p0"};
  while (next.count(chain.back()) && chain.size() <= titles.size()) chain.push_back(next[chain.back()]);
  return chain;
}

void expect_path_of_trace(const Diffed& d, const rp::LtsDrawing& drawn, const Svg& svg) {
  const fe::Comparison c = fe::compare(d.a.lts.lts, d.b.lts.lts, fe::Equivalence::trace);
  ASSERT_FALSE(c.equivalent);
  ASSERT_TRUE(c.trace);
  EXPECT_EQ(drawn.trace.size(), c.trace->size());
  EXPECT_EQ(drawn.trace_side, c.trace_side);
  std::size_t red_edges = 0;
  const auto chain = red_chain(svg, red_edges);
  EXPECT_EQ(red_edges, c.trace->size());
  ASSERT_EQ(chain.size(), c.trace->size() + 1) << "the red edges make one chain from the initial pair";
  // the chain ends at the mismatch of the side that has the trace
  EXPECT_EQ(chain.back().front(), 'm');
  EXPECT_EQ(chain.back().back(), c.trace_side == 0 ? 'a' : 'b');
  // which lists the trace's last action, even among many
  const auto texts = svg.strings("//s:g[@class='node'][s:title='" + chain.back() + "']/s:text");
  ASSERT_GE(texts.size(), 2u);
  EXPECT_EQ(texts[1], c.trace->back());
  for (std::size_t i = 0; i < c.trace->size(); ++i) {
    EXPECT_TRUE(some_text(svg, fmt::format("{}. {}", i + 1, (*c.trace)[i]))) << "step " << i + 1;
  }
  EXPECT_TRUE(some_text(svg, c.trace_side == 0 ? "only A can:" : "only B can:"));
  EXPECT_TRUE(some_text(svg, "not trace equivalent"));
}

TEST(DiffView, TheColonyAgainstTheFsmHighlightsTheShortestDistinguishingTrace) {
  const Diffed d(example("segregation.lulu"), "fsm:segregation", example("scenarios/only_red.toml"));
  const auto drawn = rp::diff_view(d.part, d.a.side("A"), d.b.side("B"), {}, "colony vs FSM");
  ASSERT_FALSE(drawn.reduced) << "the case should be drawn whole: " << drawn.product_states << " pairs";
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  expect_path_of_trace(d, drawn, svg);
  // every pair, every (pair, side) mismatch, the start point
  EXPECT_EQ(svg.nodes(), drawn.product_states + drawn.mismatches + 1);
  EXPECT_GT(drawn.mismatches, 0u);
  EXPECT_EQ(svg.count("//s:g[@class='node'][starts-with(s:title, 'm')]"), drawn.mismatches);
  EXPECT_TRUE(some_text(svg, "colony vs FSM"));
}

TEST(DiffView, TwoFsmsThatDifferLateDrawTheirCommonPartAndThePath) {
  const Diffed d("fsm:segregation", "variant", "", late_variant());
  const auto drawn = rp::diff_view(d.part, d.a.side("A"), d.b.side("B"), {}, "FSM vs variant");
  ASSERT_FALSE(drawn.reduced) << drawn.product_states << " pairs";
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  expect_path_of_trace(d, drawn, svg);
  EXPECT_GE(drawn.trace.size(), 4u) << "B, its output, R, its output";
  EXPECT_EQ(svg.nodes(), drawn.product_states + drawn.mismatches + 1);
  // an edge per pair of nodes the product joins
  std::set<std::pair<std::string, std::string>> joined;
  for (const auto& e : drawn.drawing.edges) {
    joined.insert({drawn.drawing.nodes[e.from].id, drawn.drawing.nodes[e.to].id});
  }
  EXPECT_EQ(joined.size(), drawn.drawing.edges.size()) << "parallel edges are merged";
  EXPECT_EQ(svg.edges(), drawn.drawing.edges.size());
}

TEST(DiffView, PastTheLimitsDrawsOnlyThePathAndItsNeighbours) {
  const Diffed d("fsm:segregation", "variant", "", late_variant());
  rp::LtsViewOptions o;
  o.max_nodes = 12;
  o.max_edges = 30;
  const auto drawn = rp::diff_view(d.part, d.a.side("A"), d.b.side("B"), o, "colony vs FSM");
  EXPECT_TRUE(drawn.reduced);
  EXPECT_GT(drawn.product_states, o.max_nodes);
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_LE(svg.nodes(), o.max_nodes + 1);
  EXPECT_LE(svg.edges(), o.max_edges + 1);
  EXPECT_GT(svg.nodes(), drawn.trace.size() + 2) << "some neighbours besides the path";
  expect_path_of_trace(d, drawn, svg);
  EXPECT_TRUE(some_text(svg, "only the distinguishing path")) << drawn.drawing.title;
  // the product's size is said, though not drawn
  EXPECT_TRUE(some_text(svg, fmt::format("{} pairs", drawn.product_states))) << drawn.drawing.title;
}

TEST(DiffView, AControllerAgainstItselfIsTraceEquivalent) {
  for (const std::string& spec : {std::string("fsm:segregation"), example("segregation.lulu")}) {
    const Diffed d(spec, spec, example("scenarios/only_red.toml"));
    const auto drawn = rp::diff_view(d.part, d.a.side("A"), d.b.side("B"), {}, "itself");
    const Svg svg = svg_of(drawn.drawing);
    ASSERT_TRUE(svg.valid());
    EXPECT_EQ(drawn.mismatches, 0u);
    EXPECT_TRUE(drawn.trace.empty());
    // the diagonal: a pair per state of the trace-minimal LTS
    const auto m = fe::minimise(d.a.lts.lts, fe::Equivalence::trace);
    EXPECT_EQ(drawn.product_states, m.state_count()) << spec;
    EXPECT_EQ(svg.nodes(), m.state_count() + 1) << spec;
    EXPECT_EQ(svg.edges(), block_pairs(m) + 1) << spec;
    EXPECT_EQ(svg.count("//s:g[@class='edge'][s:path[@stroke='" + kRed + "']]"), 0u);
    EXPECT_FALSE(some_text(svg, "only A can"));
    EXPECT_TRUE(some_text(svg, "trace equivalent: their product has no mismatch")) << drawn.drawing.title;
    EXPECT_TRUE(some_text(svg, "strongly and branching bisimilar too")) << drawn.drawing.title;
    // past the limits: the initial pair and its neighbours
    rp::LtsViewOptions o;
    o.max_nodes = 2;
    const auto small = rp::diff_view(d.part, d.a.side("A"), d.b.side("B"), o, "itself");
    EXPECT_TRUE(small.reduced);
    const Svg s = svg_of(small.drawing);
    ASSERT_TRUE(s.valid());
    EXPECT_LE(s.nodes(), 3u);
    EXPECT_GE(s.nodes(), 2u);
    EXPECT_TRUE(some_text(s, "only the initial pair")) << small.drawing.title;
  }
}

TEST(DiffView, PrefixesOfTheLoopsGiveNoVerdict) {
  // the first 10 robot states of each side: the LTSs are prefixes
  const Diffed same("fsm:segregation", "fsm:segregation", "", std::nullopt, 10);
  ASSERT_FALSE(same.part.lts_a.complete);
  const auto drawn = rp::diff_view(same.part, same.a.side("A"), same.b.side("B"), {}, "prefixes");
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_TRUE(some_text(svg, "no mismatch between the explored prefixes")) << drawn.drawing.title;
  EXPECT_FALSE(some_text(svg, "trace equivalent")) << drawn.drawing.title;
  EXPECT_TRUE(some_text(svg, "the exploration stopped at 10 robot states")) << drawn.drawing.title;
}

// Two hand-made LTSs with the same traces, a.b and a.c, where one decides
// at a and the other after it: not branching bisimilar.
fe::ControllerLts hand_made(bool decides_early) {
  fe::LtsBuilder b;
  if (decides_early) {
    b.add_transition(0, "a", 1);
    b.add_transition(0, "a", 2);
    b.add_transition(1, "b", 3);
    b.add_transition(2, "c", 3);
  } else {
    b.add_transition(0, "a", 1);
    b.add_transition(1, "b", 2);
    b.add_transition(1, "c", 2);
  }
  fe::ControllerLts c;
  c.lts = b.build();
  const auto n = static_cast<std::uint32_t>(c.lts.state_count());
  c.robot_states.assign(n, {});
  for (std::uint32_t s = 0; s < n; ++s) c.robot_of.push_back(s);
  c.intermediate.assign(n, false);
  return c;
}

TEST(DiffView, TheSameTracesButNotBranchingBisimilarSaysSo) {
  fe::DiffPart part;  // no verdicts: the view computes them
  part.lts_a = hand_made(true);
  part.lts_b = hand_made(false);
  const auto drawn = rp::diff_view(part, {"early", {}}, {"late", {}}, {}, "early vs late");
  EXPECT_EQ(drawn.mismatches, 0u);
  EXPECT_TRUE(drawn.trace.empty());
  // a; then b or c; then nothing: three states on each side, and pairs
  const auto m = fe::minimise(part.lts_b.lts, fe::Equivalence::trace);
  EXPECT_EQ(drawn.product_states, m.state_count());
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.nodes(), m.state_count() + 1);
  EXPECT_TRUE(some_text(svg, "they differ in branching only")) << drawn.drawing.title;
  // what the states show, given: a pair whose sides show two LED colours
  // is striped with both
  const rp::ControllerSide red{"red", std::vector<rp::Observation>(part.lts_a.robot_states.size(),
                                                                   {"led=red", kb::Colour::red})};
  const rp::ControllerSide blue{"blue", std::vector<rp::Observation>(part.lts_b.robot_states.size(),
                                                                     {"led=blue", kb::Colour::blue})};
  const Svg striped = svg_of(rp::diff_view(part, red, blue, {}, "red vs blue").drawing);
  ASSERT_TRUE(striped.valid());
  EXPECT_EQ(striped.count("//s:g[@class='node'][s:polygon[@fill='#f4a6a6']][s:polygon[@fill='#a6c8f4']]"),
            m.state_count());
  EXPECT_EQ(striped.count("//s:g[@class='node'][s:text='led=red'][s:text='led=blue']"), m.state_count());
  // with a verdict that says otherwise, the view believes the part
  fe::Verdict v;
  v.equivalence = fe::Equivalence::branching;
  v.equivalent = true;
  part.verdicts.push_back(v);
  v.equivalence = fe::Equivalence::strong;
  part.verdicts.push_back(v);
  const auto believed = rp::diff_view(part, {"early", {}}, {"late", {}}, {}, "early vs late");
  EXPECT_NE(believed.drawing.title.find("strongly and branching bisimilar too"), std::string::npos)
      << believed.drawing.title;
}

}  // namespace
