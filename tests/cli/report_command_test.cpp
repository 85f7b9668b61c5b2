// `xpmc report`: the page read back with libxml2's HTML parser and held
// against the xpmc-verify and xpmc-diff documents of the same run.
#include <gtest/gtest.h>

#include <libxml/HTMLparser.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../reports/svg_testing.hpp"
#include "diff_command.hpp"
#include "exit_codes.hpp"
#include "report_command.hpp"
#include "report_spec.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::testing::contains;
using xpmc::testing::temp_dir;
using xpmc::testing::write;

std::string data(const std::string& name) { return std::string(XPMC_SOURCE_DIR) + "/tests/reports/data/" + name; }

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Run {
  int code;
  std::string out, err;
};

Run report(const xpmc::cli::ReportOptions& o) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_report(o, out, err);
  return {code, out.str(), err.str()};
}

// An HTML page parsed by libxml2 (HTML 4 rules: inline <svg> elements are
// kept as elements, their names lower-cased, without namespaces).
class Html : public xpmc::testing::XmlQuery {
 public:
  explicit Html(const std::string& text)
      : XmlQuery(htmlReadMemory(text.data(), static_cast<int>(text.size()), "report.html", "utf-8",
                                HTML_PARSE_NONET | HTML_PARSE_NOERROR | HTML_PARSE_NOWARNING)) {}
  bool valid() const { return doc_ && ctx_; }
};

TEST(Report, ThePageShowsWhatTheVerifyDocumentSays) {
  const auto dir = temp_dir("report_page");
  xpmc::cli::ReportOptions o;
  o.spec = data("segregation_small.report.toml");
  o.output = (dir / "report.html").string();
  o.verify_json = (dir / "verify.json").string();
  o.no_date = true;
  o.json = true;
  const auto r = report(o);
  ASSERT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto verify = nlohmann::json::parse(read(o.verify_json));
  const std::string text = read(o.output);
  EXPECT_EQ(summary.at("bytes").get<std::size_t>(), text.size());
  const Html page(text);
  ASSERT_TRUE(page.valid());

  // one row per property, in the document's order, with its verdict
  std::vector<nlohmann::json> properties;
  for (const auto& run : verify.at("runs")) {
    for (const auto& p : run.at("properties")) properties.push_back(p);
  }
  ASSERT_EQ(properties.size(), 8u);
  const auto names = page.strings("//table[@id='properties']//tr[td]/td[2]");
  const auto verdicts = page.strings("//table[@id='properties']//tr[td]/td[5]/span");
  ASSERT_EQ(names.size(), properties.size());
  ASSERT_EQ(verdicts.size(), properties.size());
  std::size_t violated = 0;
  for (std::size_t i = 0; i < properties.size(); ++i) {
    EXPECT_EQ(names[i], properties[i].at("name").get<std::string>());
    EXPECT_EQ(verdicts[i], properties[i].at("verdict").get<std::string>()) << names[i];
    violated += properties[i].at("verdict") == "violated";
  }
  EXPECT_EQ(summary.at("violated").get<std::size_t>(), violated);
  EXPECT_EQ(violated, 3u);  // stopped_red_naive, recv_red, crowd_overflows: on purpose

  // each violated property with evidence has its counterexample: a picture
  // with a node per state (a lasso's last state is its loop's start; the
  // start marker is one more node) and a table row per step
  std::size_t articles = 0;
  for (std::size_t i = 0; i < properties.size(); ++i) {
    const auto& p = properties[i];
    if (p.at("verdict") != "violated" || p.at("evidence").empty()) continue;
    ++articles;
    const std::string at = fmt::format("//article[@id='cx-p{}']", i + 1);
    const auto& trace = p.at("evidence").at(0).at("trace");
    const std::size_t steps = trace.at("steps").size();
    EXPECT_EQ(page.count(at + "//figure"), p.at("evidence").size()) << p.at("name");
    if (trace.at("format") != "xpmc-robot-trace" || steps + 1 > 41) continue;  // drawn in full, a row per tick
    const bool lasso = trace.at("result") == "lasso";
    EXPECT_EQ(page.count(at + "//figure[1]//svg//g[@class='node']"), steps + 1 - (lasso ? 1 : 0) + 1) << p.at("name");
    EXPECT_EQ(page.count(at + "//figure[1]//svg//g[@class='edge']"), steps + 1) << p.at("name");
    EXPECT_EQ(page.count(at + "//table[1]//tr[td]"), steps + 1) << p.at("name");  // the initial row too
  }
  EXPECT_EQ(page.count("//section[@id='counterexamples']/article"), articles);
  EXPECT_GE(articles, 2u);
  // the crowd's overflow is a finding with its 384-tick trace, drawn with
  // its middle left out
  std::size_t findings = 0;
  for (const auto& run : verify.at("runs")) {
    for (const auto& f : run.at("findings")) findings += f.contains("trace");
  }
  EXPECT_GE(findings, 1u);  // the count bound, the firmware overflow
  EXPECT_EQ(page.count("//section[@id='findings']//figure"), findings);
  EXPECT_GE(page.count("//section[@id='findings']//svg//g[@class='node']//text[contains(., 'left out')]"), 1u);

  // latencies: one row per latency property, min and max as in the document
  std::size_t latencies = 0;
  const auto mins = page.strings("//table[@id='latency']//tr[td]/td[5]");
  for (const auto& p : properties) {
    if (!p.contains("latency")) continue;
    ASSERT_LT(latencies, mins.size());
    EXPECT_EQ(mins[latencies++], p.at("latency").at("min").dump()) << p.at("name");
  }
  EXPECT_EQ(mins.size(), latencies);
  EXPECT_EQ(latencies, 3u);

  // explorations: one row per run, its states as in the document
  const auto states = page.strings("//table[@id='explorations']//tr[td]/td[4]");
  ASSERT_EQ(states.size(), verify.at("runs").size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(states[k], verify.at("runs")[k].at("exploration").at("states").dump());
  }

  // the diff against the FSM: a verdict per equivalence as the summary
  // gives them, and the trace verdict as xpmc diff finds it on its own
  const auto& summarised = summary.at("compare").at("verdicts");
  const auto equivalences = page.strings("//section[@id='diff']//table[@class='equivalences']//tr[td]/td[2]");
  ASSERT_EQ(equivalences.size(), summarised.size());
  ASSERT_EQ(equivalences.size(), 3u);
  for (std::size_t k = 0; k < equivalences.size(); ++k) {
    EXPECT_EQ(equivalences[k], summarised[k].at("verdict").get<std::string>());
  }
  xpmc::cli::DiffOptions d;
  d.a = std::string(XPMC_SOURCE_DIR) + "/examples/segregation.lulu";
  d.b = "fsm:segregation";
  d.equivalences = {"trace"};
  d.no_latency = true;
  d.json = true;
  std::ostringstream dout, derr;
  ASSERT_EQ(xpmc::cli::run_diff(d, dout, derr), xpmc::cli::kExitViolated) << derr.str();
  const auto diff = nlohmann::json::parse(dout.str());
  EXPECT_EQ(summarised[2].at("verdict"), diff.at("parts")[0].at("verdicts")[0].at("verdict"));
  // the product with the shortest distinguishing trace in red, one edge per
  // action, and the FSM (5 states and the start marker)
  ASSERT_EQ(page.count("//section[@id='diff']//figure"), 2u);
  std::size_t trace_length = 0;
  for (const auto& v : diff.at("parts")[0].at("verdicts")) {
    if (v.at("equivalence") == "trace") trace_length = v.at("trace").size();
  }
  EXPECT_GT(trace_length, 0u);
  EXPECT_EQ(page.count("(//section[@id='diff']//figure)[1]//svg//g[@class='edge'][path[@stroke='#d62728']]"),
            trace_length);
  EXPECT_EQ(page.count("(//section[@id='diff']//figure)[2]//svg//g[@class='node']"), 5u + 1u);

  // self-contained: nothing to load, no script; ids unique although
  // Graphviz numbers each picture's from 1
  EXPECT_EQ(page.count("//script"), 0u);
  EXPECT_EQ(page.count("//link"), 0u);
  EXPECT_EQ(page.count("//*[@src]"), 0u);
  EXPECT_EQ(page.count("//a[starts-with(@href, 'http')]"), 0u);
  std::map<std::string, int> ids;
  for (const auto& id : page.strings("//@id")) ++ids[id];
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << "id '" << id << "' appears " << n << " times";
  EXPECT_GE(page.count("//figure//svg"), 7u);  // the structure, 4+ counterexamples, the product, the FSM

  // --no-date: no date
  EXPECT_EQ(page.count("//footer[contains(., 'made ')]"), 0u);
}

TEST(Report, AnFsmIsReportedWithItsPicture) {
  const auto dir = temp_dir("report_fsm");
  const std::string spec = write(dir, "fsm.report.toml",
                                 "model = \"fsm:segregation\"\nproperties = \"fsm.props\"\n[verify]\nengine = \"both\"\n"
                                 "depth = 4\ninduction = true\n");
  write(dir, "fsm.props", "%robot\ndeadlock_free;\nnot_green: invariant led != green;\n");
  xpmc::cli::ReportOptions o;
  o.spec = spec;
  o.output = (dir / "fsm.html").string();
  const auto r = report(o);
  ASSERT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  const Html page(read(o.output));
  ASSERT_TRUE(page.valid());
  EXPECT_EQ(page.count("//section[@id='model']//figure//svg//g[@class='node']"), 5u + 1u);  // 5 states, start
  EXPECT_EQ(page.count("//table[@id='properties']//tr[td]"), 2u);
  // both engines: the SMT verdict is shown beside the explorer's
  EXPECT_EQ(page.count("//table[@id='properties']//tr[td]/td[9][contains(., 'SMT:')]"), 2u);
  EXPECT_EQ(page.count("//section[@id='counterexamples']/article"), 1u);
  EXPECT_EQ(page.count("//section[@id='diff']"), 0u);

  // dated by SOURCE_DATE_EPOCH when it is set; the text summary
  setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
  const auto dated = report(o);
  unsetenv("SOURCE_DATE_EPOCH");
  ASSERT_EQ(dated.code, xpmc::cli::kExitViolated);
  EXPECT_EQ(Html(read(o.output)).count("//footer[contains(., 'made 2023-11-14 22:13 UTC')]"), 1u);
  EXPECT_TRUE(contains(dated.out, "2 properties: 1 hold, 1 violated, 0 inconclusive")) << dated.out;

  // the SMT engine alone: no exploration, said so
  write(dir, "fsm.report.toml",
        "model = \"fsm:segregation\"\nproperties = \"fsm.props\"\n[verify]\nengine = \"smt\"\ndepth = 4\n"
        "induction = true\n");
  const auto smt = report(o);
  ASSERT_EQ(smt.code, xpmc::cli::kExitViolated) << smt.out << smt.err;
  const Html smt_page(read(o.output));
  EXPECT_EQ(smt_page.count("//table[@id='explorations']//tr[td][contains(., 'SMT only')]"), 1u);
  EXPECT_EQ(smt_page.count("//table[@id='properties']//tr[td]/td[6][. = 'smt']"), 2u);
  EXPECT_EQ(smt_page.count("//section[@id='counterexamples']/article//figure"), 1u);
}

TEST(Report, BadInputIsALocatedErrorAndNoPartialPage) {
  const auto dir = temp_dir("report_bad");
  const std::string good_props = write(dir, "ok.props", "%robot\nno_error;\n");
  const std::string model = std::string(XPMC_SOURCE_DIR) + "/examples/light_follower.lulu";
  struct Case {
    std::string spec, output, message;
  };
  const Case cases[] = {
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\ncolour = 3\n", model), "a.html",
       "spec.toml:3:1: error: unknown key 'colour'"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\n[verify]\nengine = \"quantum\"\n", model), "a.html",
       "spec.toml:4:10: error: 'engine' must be one of explicit, smt, both"},
      {fmt::format("model = \"{}\"\nproperties = []\n", model), "a.html", "must be a string or a non-empty array"},
      {fmt::format("model = \"{}\"\n", model), "a.html", "names no 'properties'"},
      {"model = \"nosuch.lulu\"\nproperties = [\"ok.props\"]\n", "a.html", "nosuch.lulu"},
      {fmt::format("model = \"{}\"\nproperties = [\"missing.props\"]\n", model), "a.html", "missing.props"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\n[compare]\nobserve = \"led\"\n", model), "a.html",
       "[compare] names no 'controller'"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\n[compare]\ncontroller = \"fsm:nosuch\"\n", model),
       "a.html", "nosuch"},
      {"model = [\n", "a.html", "spec.toml:1:10: error: Error while parsing array"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\n", model), "a.pdf", "must end in .html"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\"]\n", model), "no/such/dir/a.html", "cannot write"},
  };
  for (const auto& c : cases) {
    const std::string spec = write(dir, "spec.toml", c.spec);
    xpmc::cli::ReportOptions o;
    o.spec = spec;
    o.output = (dir / c.output).string();
    // a page from before stays as it was when the new one cannot be made
    write(dir, "a.html", "previous page");
    const auto r = report(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitBadInput) << c.spec << r.out;
    EXPECT_TRUE(contains(r.err, c.message)) << c.spec << "\n--- got:\n" << r.err;
    EXPECT_EQ(read((dir / "a.html").string()), "previous page") << c.spec;
    EXPECT_FALSE(std::filesystem::exists(dir / "a.html.partial"));
  }
  // the spec itself missing
  xpmc::cli::ReportOptions o;
  o.spec = (dir / "absent.toml").string();
  o.output = (dir / "a.html").string();
  const auto r = report(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "absent.toml")) << r.err;
}

TEST(Hardening, Item3_EveryNameInAReportSpecResolvesOrSuggestsOne) {
  const auto dir = temp_dir("report_names");
  write(dir, "segregation.props", "%robot\nno_error;\n");
  const std::string model = std::string(XPMC_SOURCE_DIR) + "/examples/segregation.lulu";
  const std::string head = fmt::format("model = \"{}\"\nproperties = [\"segregation.props\"]\n", model);
  struct Case {
    std::string spec, says;
  };
  const Case cases[] = {
      {head + "titel = \"x\"\n", "spec.toml:3:1: error: unknown key 'titel': did you mean 'title'?"},
      {head + "[verify]\nengine = \"explict\"\n",
       "spec.toml:4:10: error: 'engine' must be one of explicit, smt, both: did you mean 'explicit'?"},
      {head + "[verify]\nprofil = \"p.toml\"\n", "spec.toml:4:1: error: unknown key 'profil': did you mean 'profile'?"},
      {fmt::format("model = \"{}\"\nproperties = [\"ok.props\", \"segregaton.props\"]\n", model),
       "spec.toml:2:27: error: no file 'segregaton.props'"},
      {fmt::format("model = \"{}\"\nproperties = [\"segregaton.props\"]\n", model), "did you mean 'segregation.props'?"},
      {head + "[verify]\nprofile = \"nosuch.toml\"\n", "spec.toml:4:11: error: no file 'nosuch.toml'"},
      {head + "[compare]\ncontroller = \"fsm:segregaton\"\n",
       "spec.toml:4:14: error: there is no built-in FSM 'segregaton': did you mean 'segregation'?"},
      {head + "[compare]\ncontroller = \"fsm:segregation\"\nobserve = \"led,moton\"\n",
       "spec.toml:5:11: error: 'observe' is a comma list of led, motion and sent; 'moton' is none of them: did you "
       "mean 'motion'?"},
      {head + "[compare]\ncontroller = \"fsm:segregation\"\nassume = [\"slow\", \"scenarios/nosuch.toml\"]\n",
       "spec.toml:5:19: error: no file 'scenarios/nosuch.toml'"},
  };
  for (const auto& c : cases) {
    const xpmc::model::SourceFile file((dir / "spec.toml").string(), c.spec);
    xpmc::model::Diagnostics d;
    EXPECT_FALSE(xpmc::cli::parse_report_spec(file, d)) << c.spec;
    const std::string shown = xpmc::model::render(d, file);
    EXPECT_TRUE(contains(shown, c.says)) << c.spec << "\n--- got:\n" << shown;
  }
}

}  // namespace
