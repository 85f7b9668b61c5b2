// The views of `xpmc render` drawn through Graphviz and read back: the SVG
// parses, and it has the nodes, edges and clusters the model says it must.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "svg_testing.hpp"
#include "small_models.hpp"
#include "workload.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/reports/render.hpp"
#include "xpmc/reports/views.hpp"

namespace {

namespace kb = xpmc::kilobot;
namespace rp = xpmc::reports;
using xpmc::testing::Svg;

std::string example(const char* name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

Svg svg_of(const rp::Drawing& d) { return Svg(rp::render(d, rp::Format::svg)); }

bool has_text(const Svg& svg, const std::string& text) {
  for (const auto& t : svg.strings("//s:text")) {
    if (t == text) return true;
  }
  return false;
}

TEST(FsmView, DrawsEveryStateAndTransitionOfTheBuiltIns) {
  // segregation: 5 states and the start point; per colour a transition from
  // INIT, its own STOP and WHITE_MOVE_RAND (3 edges) and one from the two
  // other STOPs (2 edges): 3 x 5 = 15, and the start arrow
  const Svg seg = svg_of(rp::fsm_view(*kb::builtin_fsm("segregation"), "segregation"));
  ASSERT_TRUE(seg.valid());
  EXPECT_EQ(seg.nodes(), 6u);
  EXPECT_EQ(seg.edges(), 16u);
  for (const char* state : {"INIT", "RED_STOP", "GREEN_STOP", "BLUE_STOP", "WHITE_MOVE_RAND"}) {
    EXPECT_TRUE(has_text(seg, state)) << state;
  }
  EXPECT_TRUE(has_text(seg, "RECV_RED")) << "transitions are labelled by their events";
  // dispersion: 5 states; from every state (*) to 3 weighted targets on
  // NEIGHBOR_CLOSE (15) and to WHITE_STOP (5); the start arrow with the
  // initial event
  const Svg disp = svg_of(rp::fsm_view(*kb::builtin_fsm("dispersion"), "dispersion"));
  ASSERT_TRUE(disp.valid());
  EXPECT_EQ(disp.nodes(), 6u);
  EXPECT_EQ(disp.edges(), 21u);
  EXPECT_TRUE(has_text(disp, "NEIGHBOR_CLOSE (2/4)")) << "a weighted target shows its weight";
  EXPECT_TRUE(has_text(disp, "ALL_NEIGHBORS_DISTANT")) << "the start arrow shows the initial event";
}

TEST(StructureView, DrawsAgentsEnvironmentsAndExchanges) {
  // segregation.lulu: one colony of 6 agents and its env, the three global
  // environments; exchanges: motion and led_rgb take from env, command puts
  // and takes there and puts into out_global_env, each dedup agent puts
  // and takes in in_global_env, led_rgb puts into out_global_env (8 edges)
  auto seg = xpmc::workload::load_file(example("segregation.lulu"));
  const Svg s = svg_of(rp::structure_view(*seg->compiled, "segregation"));
  ASSERT_TRUE(s.valid());
  EXPECT_EQ(s.nodes(), 6u + 1u + 3u);
  EXPECT_EQ(s.edges(), 8u);
  EXPECT_EQ(s.clusters(), 1u);
  EXPECT_TRUE(has_text(s, "colony follower"));
  EXPECT_TRUE(has_text(s, "in_global_env"));
  // a colony alone (no global environments): pairs.lulu has agents that
  // swap with their env only
  auto pairs = xpmc::workload::load_text("pairs.lulu", xpmc::testing::kPairs);
  const auto& m = *pairs->compiled;
  const Svg p = svg_of(rp::structure_view(m, "pairs"));
  ASSERT_TRUE(p.valid());
  EXPECT_EQ(p.nodes(), m.agents().size() + m.colonies().size());
  EXPECT_EQ(p.clusters(), m.colonies().size());
}

struct Explored {
  std::unique_ptr<xpmc::workload::Runnable> model;
  std::unique_ptr<xpmc::explorer::RobotSystem> system;
  xpmc::explorer::ExploreResult result;
};

Explored explore_robot(const std::string& scenario_text) {
  Explored e;
  e.model = xpmc::workload::load_file(example("segregation.lulu"));
  xpmc::model::Diagnostics d;
  const xpmc::model::SourceFile file("scenario.toml", scenario_text);
  const auto scenario = kb::parse_scenario(file, d);
  EXPECT_TRUE(scenario);
  e.system = std::make_unique<xpmc::explorer::RobotSystem>(kb::Controller{e.model->compiled.get(), nullptr},
                                                           kb::builtin_profile(), xpmc::model::Mode::lulu,
                                                           *scenario, d);
  e.result = xpmc::explorer::explore(*e.system, {});
  return e;
}

TEST(StatesView, DrawsEveryStateAndEdgeAndHighlightsATrace) {
  const Explored e = explore_robot("messages = [[], [\"R\"]]\n");
  const auto& g = *e.result.graph;
  std::size_t edges = 0;
  for (std::uint32_t s = 0; s < g.size(); ++s) edges += g.successors(s).size();
  rp::StateLabels labels;
  labels.state = [&](std::span<const std::uint32_t> w) { return e.system->state_text(w); };
  rp::StatesOptions o;
  // a path to the last state found, highlighted
  o.highlight = g.path_to(g.size() - 1);
  ASSERT_GE(o.highlight.size(), 3u);
  const auto drawn = rp::states_view(g, labels, o, "only red");
  EXPECT_EQ(drawn.shown, rp::StatesShown::states);
  const Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.nodes(), g.size());
  EXPECT_EQ(svg.edges(), edges);
  // the highlighted nodes and edges are stroked red
  EXPECT_EQ(svg.count("//s:g[@class='node'][s:*[@stroke='#d62728']]"), o.highlight.size());
  EXPECT_EQ(svg.count("//s:g[@class='edge'][s:path[@stroke='#d62728']]"), o.highlight.size() - 1);
}

TEST(StatesView, PastMaxNodesDrawsComponentsOrDepthsAndSaysSo) {
  const Explored e = explore_robot("");  // free inputs: 2 869 states
  const auto& g = *e.result.graph;
  ASSERT_GT(g.size(), 1000u);
  rp::StateLabels labels;
  labels.state = [&](std::span<const std::uint32_t> w) { return e.system->state_text(w); };
  rp::StatesOptions o;
  o.max_nodes = 400;
  o.max_edges = 2000;  // the components' DAG has some 1 250 edges
  auto drawn = rp::states_view(g, labels, o, "free");
  EXPECT_EQ(drawn.shown, rp::StatesShown::components);
  EXPECT_LE(drawn.drawing.nodes.size(), o.max_nodes);
  Svg svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.nodes(), drawn.drawing.nodes.size());
  EXPECT_NE(drawn.drawing.title.find("strongly connected component"), std::string::npos) << drawn.drawing.title;
  // fewer nodes than components: bands of BFS depths, at most max_nodes
  o.max_nodes = 5;
  o.max_edges = 600;
  drawn = rp::states_view(g, labels, o, "free");
  EXPECT_EQ(drawn.shown, rp::StatesShown::levels);
  EXPECT_LE(drawn.drawing.nodes.size(), 5u);
  EXPECT_GE(drawn.drawing.nodes.size(), 2u);
  svg = svg_of(drawn.drawing);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.nodes(), drawn.drawing.nodes.size());
  EXPECT_NE(drawn.drawing.title.find("band of search depths"), std::string::npos) << drawn.drawing.title;
}

TEST(Render, WritesEveryFormat) {
  const auto d = rp::fsm_view(*kb::builtin_fsm("segregation"), "segregation");
  const std::string png = rp::render(d, rp::Format::png);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const std::string pdf = rp::render(d, rp::Format::pdf);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  const std::string dot = rp::render(d, rp::Format::dot);
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  EXPECT_NE(dot.find("RED_STOP"), std::string::npos);
  EXPECT_EQ(rp::format_of_path("a/b.svg"), rp::Format::svg);
  EXPECT_EQ(rp::format_of_path("b.gv"), rp::Format::dot);
  EXPECT_EQ(rp::format_of_path("b.jpeg"), std::nullopt);
  EXPECT_EQ(rp::format_of_path("noext"), std::nullopt);
}

TEST(Render, LabelsReachThePictureAsWritten) {
  rp::Drawing d;
  const std::string tricky = "a<b>&\"c\\d {x|y}";
  const auto a = d.add_node("a", tricky);
  const auto b = d.add_node("b", "two\nlines");
  d.add_edge(a, b, "\\N is no escape");
  d.add_edge(b, a);
  d.add_edge(a, b);  // a parallel edge stays an edge of its own
  const Svg svg = svg_of(d);
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.nodes(), 2u);
  EXPECT_EQ(svg.edges(), 3u);
  EXPECT_TRUE(has_text(svg, tricky));
  EXPECT_TRUE(has_text(svg, "two"));
  EXPECT_TRUE(has_text(svg, "lines"));
  EXPECT_TRUE(has_text(svg, "\\N is no escape"));
}

}  // namespace

namespace {

// Issue 20, item 11: labels from the inputs (an FSM's state names, a file
// name in the title) with quotes, markup, Graphviz's own escapes, control
// characters and invalid UTF-8 reach the SVG as the text they are, and the
// SVG stays well-formed XML (which forbids those control characters).
TEST(Hardening, Item11_HostileLabelsReachTheSvgAsTheirText) {
  rp::Drawing d;
  d.title = "title \x1b[31m & <b> \"q\" \xff";
  const auto a = d.add_node("a", "a\\N \"quoted\" <tag> & 'x' \x01\nsecond \xe2\x80\xae line");
  const auto b = d.add_node("b", "b");
  d.add_edge(a, b, "edge \\l \x7f */ ]]> -->");
  const Svg svg = svg_of(d);
  ASSERT_TRUE(svg.valid());
  EXPECT_TRUE(has_text(svg, "title \\x1b[31m & <b> \"q\" \\xff"));
  EXPECT_TRUE(has_text(svg, "a\\N \"quoted\" <tag> & 'x' \\x01"));
  EXPECT_TRUE(has_text(svg, "second \\u202e line"));
  EXPECT_TRUE(has_text(svg, "edge \\l \\x7f */ ]]> -->"));
  for (const auto format : {rp::Format::svg, rp::Format::dot}) {
    const std::string text = rp::render(d, format);
    for (char c : text) EXPECT_FALSE((static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') || c == 0x7f);
    EXPECT_EQ(text.find('\xff'), std::string::npos);
  }
}

}  // namespace
