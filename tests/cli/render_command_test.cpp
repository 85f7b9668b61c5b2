// `xpmc render`: every view of the examples written and read back, a trace
// from `xpmc verify` highlighted, the fallback past --max-nodes, the
// quotient and diff views with their --json figures, and bad input refused
// with exit code 2 and a message.
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../reports/svg_testing.hpp"
#include "exit_codes.hpp"
#include "render_command.hpp"
#include "verify_command.hpp"
#include "corpus.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::testing::contains;
using xpmc::testing::Outcome;
using xpmc::testing::Svg;
using xpmc::testing::temp_dir;

std::string example(const std::string& name) { return (xpmc::testing::source_dir() / "examples" / name).string(); }

Outcome render(xpmc::cli::RenderOptions o) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_render(o, out, err);
  return {code, out.str(), err.str()};
}

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Render, DrawsEveryViewOfTheExamples) {
  const auto dir = temp_dir("render_views");
  struct Case {
    std::string file, view, scenario;
    std::string shown = "states";  // the states view: what it shows
  };
  const Case cases[] = {
      {example("segregation.lulu"), "structure", ""},
      {example("light_follower.lulu"), "structure", ""},
      {"fsm:segregation", "fsm", ""},
      {example("fsm/dispersion.toml"), "fsm", ""},
      {example("segregation.lulu"), "states", example("scenarios/only_red.toml")},
      {"fsm:segregation", "states", example("scenarios/only_red.toml")},
      // 88 states and 1 384 transitions: past --max-edges, its components
      {"fsm:segregation", "states", "", "components"},
      {"fsm:segregation", "states", example("scenarios/two_leaders.toml"), "components"},
  };
  int n = 0;
  for (const auto& c : cases) {
    xpmc::cli::RenderOptions o;
    o.file = c.file;
    o.view = c.view;
    o.scenario = c.scenario;
    o.output = (dir / fmt::format("{}.svg", n++)).string();
    o.json = true;
    const auto r = render(o);
    ASSERT_EQ(r.code, 0) << c.file << " " << c.view << r.out << r.err;
    const auto summary = nlohmann::json::parse(r.out);
    const Svg svg(read(o.output));
    ASSERT_TRUE(svg.valid()) << o.output;
    EXPECT_EQ(svg.nodes(), summary.at("nodes").get<std::size_t>()) << c.file << " " << c.view;
    EXPECT_EQ(svg.edges(), summary.at("edges").get<std::size_t>()) << c.file << " " << c.view;
    EXPECT_GT(svg.nodes(), 0u);
    if (c.view == "states") {
      EXPECT_EQ(summary.at("shown"), c.shown) << c.file << " " << c.scenario;
      if (c.shown == "states") {
        EXPECT_EQ(summary.at("states").get<std::size_t>(), svg.nodes()) << "one node per state";
      } else {
        EXPECT_LT(svg.nodes(), summary.at("states").get<std::size_t>());
      }
    }
  }
}

TEST(Render, HighlightsATraceThatVerifyWrote) {
  const auto dir = temp_dir("render_trace");
  xpmc::cli::VerifyOptions v;
  v.file = "fsm:segregation";
  v.scenario = example("scenarios/only_red.toml");
  v.properties = {"never_red: invariant led != red"};
  v.trace_dir = (dir / "traces").string();
  const auto checked = xpmc::testing::verify(v);
  ASSERT_EQ(checked.code, xpmc::cli::kExitViolated) << checked.out << checked.err;
  std::string trace;
  for (const auto& entry : std::filesystem::directory_iterator(v.trace_dir)) trace = entry.path().string();
  ASSERT_FALSE(trace.empty());
  const auto doc = nlohmann::json::parse(read(trace));
  std::set<std::string> states{doc.at("initial_state").get<std::string>()};
  for (const auto& s : doc.at("steps")) states.insert(s.at("state").get<std::string>());
  xpmc::cli::RenderOptions o;
  o.file = "fsm:segregation";
  o.view = "states";
  o.scenario = example("scenarios/only_red.toml");
  o.trace = trace;
  o.output = (dir / "states.svg").string();
  const auto r = render(o);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Svg svg(read(o.output));
  ASSERT_TRUE(svg.valid());
  EXPECT_EQ(svg.count("//s:g[@class='node'][s:*[@stroke='#d62728']]"), states.size());
  EXPECT_EQ(svg.count("//s:g[@class='edge'][s:path[@stroke='#d62728']]"), doc.at("steps").size());
  // the same trace against another model is refused
  o.file = example("segregation.lulu");
  const auto wrong = render(o);
  EXPECT_EQ(wrong.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(wrong.err, "is not among the")) << wrong.err;
}

TEST(Render, PastMaxNodesDrawsComponentsAndSaysSo) {
  const auto dir = temp_dir("render_large");
  xpmc::cli::RenderOptions o;
  o.file = example("segregation.lulu");
  o.view = "states";
  o.robot = true;  // free inputs: 2 869 states
  o.max_nodes = 40;
  o.output = (dir / "large.svg").string();
  const auto r = render(o);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "more than --max-nodes 40")) << r.out;
  const Svg svg(read(o.output));
  ASSERT_TRUE(svg.valid());
  EXPECT_LE(svg.nodes(), 40u);
  bool titled = false;
  for (const auto& t : svg.strings("//s:text")) titled = titled || contains(t, "2869 states");
  EXPECT_TRUE(titled) << "the picture's title says how many states it stands for";
}

TEST(Render, RefusesBadInputWithAMessage) {
  const auto dir = temp_dir("render_bad");
  const auto bad = [&](xpmc::cli::RenderOptions o, const std::string& message) {
    const auto r = render(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << o.file << " " << o.view << r.out;
    EXPECT_TRUE(contains(r.err, message)) << r.err;
  };
  xpmc::cli::RenderOptions o;
  o.file = example("segregation.lulu");
  o.view = "structure";
  o.output = (dir / "x.jpeg").string();
  bad(o, "must end in .svg, .png, .pdf or .dot");
  o.output = (dir / "x.svg").string();
  o.view = "fsm";
  bad(o, "not an FSM");
  o.file = "fsm:segregation";
  o.view = "structure";
  bad(o, "draw it with --view fsm");
  o.file = "fsm:nosuch";
  bad(o, "segregation");
  o.file = "fsm:segregation";
  o.view = "states";
  o.trace = (dir / "missing.json").string();
  bad(o, "cannot read the trace");
  o.trace = xpmc::testing::write(dir, "not_a_trace.json", "{\"format\": \"xpmc-diff\"}");
  bad(o, "not a trace");
  o.trace = xpmc::testing::write(dir, "broken.json", "{");
  bad(o, "not a trace");
  o.trace.clear();
  o.output = (dir / "no" / "such" / "dir" / "x.svg").string();
  bad(o, "cannot write");
}

// The paper's segregation FSM with one change late in its runs: BLUE_STOP
// stops red at once on R instead of moving off.
std::string late_variant(const std::filesystem::path& dir) {
  std::string text = read(example("fsm/segregation.toml"));
  const std::string old = "from = [\"GREEN_STOP\", \"BLUE_STOP\"]\non = \"RECV_RED\"\nto = \"WHITE_MOVE_RAND\"\n";
  const auto at = text.find(old);
  EXPECT_NE(at, std::string::npos) << "examples/fsm/segregation.toml changed";
  if (at != std::string::npos) {
    text.replace(at, old.size(),
                 "from = [\"GREEN_STOP\"]\non = \"RECV_RED\"\nto = \"WHITE_MOVE_RAND\"\n\n"
                 "[[transition]]\nfrom = [\"BLUE_STOP\"]\non = \"RECV_RED\"\nto = \"RED_STOP\"\n");
  }
  return xpmc::testing::write(dir, "variant.toml", text);
}

TEST(Render, DrawsTheQuotientAndDiffViews) {
  const auto dir = temp_dir("render_lts");
  const std::string variant = late_variant(dir);
  struct Case {
    std::string file, view, scenario, against, equivalence;
    bool reduced = false;
    bool different = false;  // diff: a distinguishing trace is drawn
  };
  const Case cases[] = {
      {example("segregation.lulu"), "quotient", example("scenarios/only_red.toml"), "", ""},
      {"fsm:segregation", "quotient", "", "", "strong"},
      {"fsm:segregation", "quotient", example("scenarios/only_red.toml"), "", "trace"},
      // the colony under free inputs: 650 blocks, past --max-nodes
      {example("segregation.lulu"), "quotient", "", "", "branching", true},
      {example("segregation.lulu"), "diff", example("scenarios/only_red.toml"), "fsm:segregation", "", false, true},
      {"fsm:segregation", "diff", "", example("fsm/segregation.toml"), ""},
      // 35 pairs and 7 mismatches, past --max-nodes
      {"fsm:segregation", "diff", "", variant, "", true, true},
  };
  int n = 0;
  for (const auto& c : cases) {
    xpmc::cli::RenderOptions o;
    o.file = c.file;
    o.view = c.view;
    o.scenario = c.scenario;
    o.against = c.against;
    o.equivalence = c.equivalence;
    o.max_nodes = 40;
    o.max_edges = 250;
    o.output = (dir / fmt::format("{}.svg", n++)).string();
    o.json = true;
    const std::string what = fmt::format("{} {} {} {}", c.file, c.view, c.scenario, c.against);
    const auto r = render(o);
    ASSERT_EQ(r.code, 0) << what << r.out << r.err;
    const auto summary = nlohmann::json::parse(r.out);
    const Svg svg(read(o.output));
    ASSERT_TRUE(svg.valid()) << o.output;
    EXPECT_EQ(svg.nodes(), summary.at("nodes").get<std::size_t>()) << what;
    EXPECT_EQ(svg.edges(), summary.at("edges").get<std::size_t>()) << what;
    EXPECT_EQ(summary.at("reduced").get<bool>(), c.reduced) << what;
    if (c.view == "quotient") {
      EXPECT_EQ(summary.at("equivalence"), c.equivalence.empty() ? "branching" : c.equivalence) << what;
      EXPECT_LE(summary.at("quotient_states").get<std::size_t>(), summary.at("lts_states").get<std::size_t>());
      if (c.reduced) {
        EXPECT_LE(svg.nodes(), o.max_nodes + 1) << what;
      } else {
        EXPECT_EQ(svg.nodes(), summary.at("quotient_states").get<std::size_t>() + 1) << what << ": and the start";
      }
    } else {
      EXPECT_EQ(summary.at("against"), c.against);
      const auto pairs = summary.at("product_states").get<std::size_t>();
      const auto mismatches = summary.at("mismatches").get<std::size_t>();
      if (c.reduced) {
        EXPECT_LE(svg.nodes(), o.max_nodes + 1) << what;
        EXPECT_GT(pairs + mismatches, o.max_nodes) << what;
      } else {
        EXPECT_EQ(svg.nodes(), pairs + mismatches + 1) << what << ": pairs, mismatches and the start";
      }
      EXPECT_EQ(summary.at("trace").is_array(), c.different) << what;
      EXPECT_EQ(mismatches > 0, c.different) << what;
      const auto& verdicts = summary.at("verdicts");
      const auto trace = std::find_if(verdicts.begin(), verdicts.end(), [](const auto& v) { return v.at("equivalence") == "trace"; });
      ASSERT_NE(trace, verdicts.end()) << what;
      EXPECT_EQ(trace->at("verdict"), c.different ? "not equivalent" : "equivalent") << what;
      if (c.different) {
        EXPECT_EQ(svg.count("//s:g[@class='edge'][s:path[@stroke='#d62728']]"), summary.at("trace").size())
            << what << ": one red edge per action of the trace";
      }
    }
  }
  // the text output says what a reduced picture leaves out
  xpmc::cli::RenderOptions o;
  o.file = variant;
  o.view = "diff";
  o.against = "fsm:segregation";
  o.max_nodes = 20;
  o.output = (dir / "text.svg").string();
  const auto r = render(o);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "more than --max-nodes 20")) << r.out;
  EXPECT_TRUE(contains(r.out, "only the distinguishing path")) << r.out;
}

TEST(Render, RefusesBadQuotientAndDiffInputWithAMessage) {
  const auto dir = temp_dir("render_lts_bad");
  const auto bad = [&](xpmc::cli::RenderOptions o, const std::string& message) {
    const auto r = render(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << o.file << " " << o.view << r.out;
    EXPECT_TRUE(contains(r.err, message)) << r.err;
    EXPECT_FALSE(std::filesystem::exists(o.output)) << "nothing is written";
  };
  xpmc::cli::RenderOptions o;
  o.file = example("segregation.lulu");
  o.output = (dir / "x.svg").string();
  o.view = "diff";
  bad(o, "--view diff needs --against");
  o.against = (dir / "no_such.lulu").string();
  bad(o, "no_such.lulu");
  o.against = "fsm:nosuch";
  bad(o, "no built-in FSM 'nosuch'");
  o.against = "fsm:segregation";
  o.scenario = example("scenarios/two_leaders.toml");
  bad(o, "this scenario is a swarm");
  o.equivalence = "strong";
  o.scenario.clear();
  bad(o, "--equivalence is for --view quotient");
  o.equivalence.clear();
  o.observe = "led,colour";
  bad(o, "not a comma list of led, motion, sent");
  o.observe.clear();
  o.view = "quotient";
  bad(o, "--against is for --view diff");
  o.against.clear();
  o.equivalence = "weak";
  bad(o, "unknown equivalence 'weak'");
  o.equivalence = "trace";
  o.scenario = example("scenarios/two_leaders.toml");
  bad(o, "the quotient view draws one robot's controller; this scenario is a swarm");
  o.scenario = (dir / "missing.toml").string();
  bad(o, "missing.toml");
  o.scenario.clear();
  o.view = "states";
  o.equivalence.clear();
  o.observe = "led";
  bad(o, "--observe is for --view quotient or diff");
}

}  // namespace
