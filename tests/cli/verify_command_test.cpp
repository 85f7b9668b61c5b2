// `xpmc verify` through its library entry point: verdicts and exit codes,
// every limit giving exit code 3, the count bound's findings, located
// errors in properties, and every trace it writes replaying through
// `xpmc simulate --replay`.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus.hpp"
#include "diff_command.hpp"
#include "json_errors.hpp"
#include "export_command.hpp"
#include "render_command.hpp"
#include "exit_codes.hpp"
#include "simulate_command.hpp"
#include "verify_command.hpp"
#include "verify_testing.hpp"

namespace {

using xpmc::cli::SimulateOptions;
using xpmc::cli::VerifyOptions;

using xpmc::testing::contains;
using xpmc::testing::Outcome;
using xpmc::testing::replay;
using xpmc::testing::verify;
using xpmc::testing::write;

std::filesystem::path temp_dir(const std::string& name) { return xpmc::testing::temp_dir("" + name); }

// s0 -> s1 | s2 -> ... as in tests/explorer: latency s0 ~> s3 is 2..3 steps.
const char* const kChain =
    "pi = {\n"
    "    A = {s0, s1, s2, s3, s4};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {};\n"
    "    B = {ag};\n"
    "    ag = ({s0}; < s0->s1 >, < s0->s2 >, < s1->s3 >, < s2->s4 >, < s4->s3 >, < s3->s0 >);\n"
    "}\n";

// An environment that grows by one x every two steps.
const char* const kGrowth =
    "pi = {\n"
    "    A = {x};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {};\n"
    "    B = {ag};\n"
    "    ag = ({e}; < e->x >, < x<->e >);\n"
    "}\n";

// Two agents both taking the only x: error at step 1.
const char* const kRace =
    "pi = {\n"
    "    A = {a, x};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {x};\n"
    "    B = {p, q};\n"
    "    p = ({a}; < a<->x >);\n"
    "    q = ({a}; < a<->x >);\n"
    "}\n";

TEST(Verify, DefaultPropertiesHoldOnTheExample) {
  VerifyOptions o;
  o.file = (xpmc::testing::source_dir() / "examples" / "light_follower.lulu").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "no property given: checking no_error and counts_fit(255)"));
  EXPECT_TRUE(contains(r.out, "complete"));
}

TEST(Verify, LatencyAndCtlVerdictsWithReplayableTraces) {
  const auto dir = temp_dir("chain");
  const auto model = write(dir, "chain.lulu", kChain);
  const auto props = write(dir, "chain.props",
                           "# the chain's latencies\n"
                           "up: latency ag[s0] > 0 ~> ag[s3] > 0;\n"
                           "never_s4: latency ag[s0] ~> ag[s4];\n"
                           "AG EF ag[s0];\n"
                           "AF ag[s4];\n"
                           "reachable ag[s4];\n"
                           "deadlock_free;\n");
  VerifyOptions o;
  o.file = model;
  o.property_files = {props};
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "min 2 max 3 steps over 1 P-state")) << r.out;
  EXPECT_TRUE(contains(r.out, "Q can be avoided forever")) << r.out;
  EXPECT_TRUE(contains(r.out, "violated: 4 hold, 2 violated, 0 inconclusive")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(model, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << rr.out << rr.err;
    EXPECT_TRUE(contains(rr.out, "every step applies")) << rr.out << rr.err;
    ++traces;
  }
  // up: longest + shortest; never_s4: a lasso; AF ag[s4]: a lasso; reachable: a path
  EXPECT_EQ(traces, 5u);
}

TEST(Verify, JsonReportAndErrorTraces) {
  const auto dir = temp_dir("race");
  const auto model = write(dir, "race.lulu", kRace);
  VerifyOptions o;
  o.file = model;
  o.properties = {"no_error", "deadlock_free", "invariant env[x] <= 1"};
  o.json = true;
  const auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["format"], "xpmc-verify");
  EXPECT_EQ(doc["runs"][0]["exploration"]["states"], 2);
  EXPECT_EQ(doc["runs"][0]["exploration"]["complete"], true);
  EXPECT_EQ(doc["result"], "violated");
  ASSERT_EQ(doc["properties"].size(), 3u);
  EXPECT_EQ(doc["properties"][0]["verdict"], "violated");
  EXPECT_EQ(doc["properties"][0]["source"], "<property 1>:1:1");
  EXPECT_EQ(doc["properties"][1]["verdict"], "holds");
  EXPECT_EQ(doc["properties"][2]["verdict"], "holds");
  const auto& trace = doc["properties"][0]["evidence"][0]["trace"];
  EXPECT_EQ(trace["result"], "error");
  ASSERT_EQ(trace["steps"].size(), 1u);
  EXPECT_EQ(trace["steps"][0]["status"], "error");
  EXPECT_EQ(trace["steps"][0]["error"]["agent"], "q");
  const auto path = write(dir, "trace.json", trace.dump());
  const auto rr = replay(model, path);
  EXPECT_EQ(rr.code, xpmc::cli::kExitViolated) << rr.out << rr.err;  // the replay ends in the error state
  EXPECT_TRUE(contains(rr.out, "every step applies")) << rr.out << rr.err;
}

TEST(Verify, EveryLimitIsInconclusiveWithExitCode3) {
  const auto dir = temp_dir("limits");
  const auto model = write(dir, "growth.lulu", kGrowth);
  auto base = [&] {
    VerifyOptions o;
    o.file = model;
    o.properties = {"invariant env[x] >= 0"};
    o.count_bound = 100000000;
    return o;
  };
  {
    auto o = base();
    o.max_states = 10;
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out;
    EXPECT_TRUE(contains(r.out, "stopped at max-states")) << r.out;
  }
  {
    auto o = base();
    o.max_depth = 7;
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out;
    EXPECT_TRUE(contains(r.out, "stopped at max-depth")) << r.out;
  }
  {
    auto o = base();
    o.max_memory = "1M";
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out;
    EXPECT_TRUE(contains(r.out, "stopped at max-memory")) << r.out;
  }
  {
    auto o = base();
    o.time_limit = 0.2;
    const auto r = verify(o);
    EXPECT_EQ(r.code, xpmc::cli::kExitInconclusive) << r.out;
    EXPECT_TRUE(contains(r.out, "stopped at time-limit")) << r.out;
  }
  {
    // a violation found before the limit still decides: exit 1
    auto o = base();
    o.max_states = 10;
    o.properties = {"invariant env[x] <= 2"};
    EXPECT_EQ(verify(o).code, xpmc::cli::kExitViolated);
  }
}

TEST(Verify, CountBoundFindingsAndFirmwareOverflow) {
  const auto dir = temp_dir("bound");
  const auto model = write(dir, "growth.lulu", kGrowth);
  VerifyOptions o;
  o.file = model;
  o.trace_dir = (dir / "traces").string();
  const auto r = verify(o);  // the defaults: no_error, counts_fit(255)
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated) << r.out;
  EXPECT_TRUE(contains(r.out, "bound-exceeded: the count of x in the env of colony pi reaches 256 at depth 512"))
      << r.out;
  EXPECT_TRUE(contains(r.out, "firmware-overflow")) << r.out;
  EXPECT_TRUE(contains(r.out, "INCOMPLETE (bound exceeded)")) << r.out;
  std::size_t traces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.trace_dir)) {
    const auto rr = replay(model, entry.path().string());
    EXPECT_EQ(rr.code, xpmc::cli::kExitHolds) << entry.path() << rr.out << rr.err;
    EXPECT_TRUE(contains(rr.out, "replayed 512 steps")) << rr.out;
    ++traces;
  }
  EXPECT_EQ(traces, 3u);  // bound-exceeded, firmware-overflow, counts_fit(255)
  // a higher bound: no bound exceeded below it, and no_error is inconclusive
  o.count_bound = 300;
  o.trace_dir.clear();
  o.properties = {"no_error"};
  const auto r2 = verify(o);
  EXPECT_EQ(r2.code, xpmc::cli::kExitInconclusive) << r2.out;
  EXPECT_TRUE(contains(r2.out, "reaches 301 at depth 602")) << r2.out;
}

TEST(Verify, BadPropertiesAreLocatedErrorsWithExitCode2) {
  const auto dir = temp_dir("bad");
  const auto model = write(dir, "race.lulu", kRace);
  VerifyOptions o;
  o.file = model;
  o.properties = {"AG nosuch[x] > 0"};
  auto r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "<property 1>:1:4: error: the model has no agent 'nosuch'")) << r.err;
  o.properties = {"AG p[nosuch] > 0"};
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "no object of the model matches 'nosuch'")) << r.err;
  o.properties = {"AG (p[x] > "};
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "<property 1>:1:")) << r.err;
  o.properties = {"no_error"};
  o.max_memory = "lots";
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  o.max_memory.clear();
  o.property_files = {(dir / "missing.props").string()};
  r = verify(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_FALSE(r.err.empty());
}

TEST(Verify, MemorySizes) {
  EXPECT_EQ(xpmc::cli::parse_memory_size("512M"), std::size_t{512} << 20);
  EXPECT_EQ(xpmc::cli::parse_memory_size("2G"), std::size_t{2} << 30);
  EXPECT_EQ(xpmc::cli::parse_memory_size("64KiB"), std::size_t{64} << 10);
  EXPECT_EQ(xpmc::cli::parse_memory_size("1000"), std::size_t{1000});
  EXPECT_FALSE(xpmc::cli::parse_memory_size("12X"));
  EXPECT_FALSE(xpmc::cli::parse_memory_size("-5M"));
  EXPECT_FALSE(xpmc::cli::parse_memory_size("99999999999999999999G"));
}

// Issue 20, item 16: every --json run writes a JSON document, also when it
// stops on bad input: the error document of its format, with the located
// diagnostics it printed on stderr.
TEST(Hardening, Item16_AJsonRunWritesAnErrorDocumentOnBadInput) {
  xpmc::cli::VerifyOptions o;
  o.file = XPMC_SOURCE_DIR "/examples/light_follower.lulu";
  o.properties = {"invariant nosuch[x] == 0"};
  o.json = true;
  std::ostringstream out, err;
  const int code = xpmc::cli::run_with_json_errors(
      true, "xpmc-verify", 2, [&](std::ostream& so, std::ostream& se) { return xpmc::cli::run_verify(o, so, se); },
      out, err);
  EXPECT_EQ(code, xpmc::cli::kExitBadInput);
  EXPECT_FALSE(err.str().empty());  // the diagnostics still go to stderr
  const auto doc = nlohmann::json::parse(out.str());
  EXPECT_EQ(doc.at("format"), "xpmc-verify");
  EXPECT_EQ(doc.at("version"), 2);
  EXPECT_EQ(doc.at("result"), "error");
  ASSERT_FALSE(doc.at("diagnostics").empty());
  const auto& d = doc.at("diagnostics")[0];
  EXPECT_EQ(d.at("severity"), "error");
  EXPECT_EQ(d.at("line"), 1);
  EXPECT_TRUE(d.at("column").is_number());
  EXPECT_TRUE(contains(d.at("message").get<std::string>(), "matches 'x'")) << d.dump();
  // a run that writes its document keeps it
  o.properties = {"no_error"};
  std::ostringstream out2, err2;
  EXPECT_EQ(xpmc::cli::run_with_json_errors(
                true, "xpmc-verify", 2,
                [&](std::ostream& so, std::ostream& se) { return xpmc::cli::run_verify(o, so, se); }, out2, err2),
            0);
  EXPECT_EQ(nlohmann::json::parse(out2.str()).at("result"), "holds");
  // a diagnostic without a place, and the lines under a located one
  const auto ds = xpmc::cli::diagnostics_of("xpmc: error: no such file 'x'\nf.props:3:7: error: bad\n  x\n  ^\n");
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_TRUE(ds[0].at("file").is_null());
  EXPECT_EQ(ds[1].at("file"), "f.props");
  EXPECT_EQ(ds[1].at("column"), 7);
}

// Issue 20, item 15: numbers on the command line that are not what the
// option holds are refused at parsing, with a message, instead of wrapping
// (-1), saturating (2^64) or meaning "no limit" (nan).
TEST(Hardening, Item15_BadNumbersOnTheCommandLineAreRefused) {
  const std::string model = XPMC_SOURCE_DIR "/examples/light_follower.lulu";
  auto parse = [&](std::vector<std::string> args) -> std::string {
    CLI::App app{"xpmc"};
    app.require_subcommand(1);
    xpmc::cli::VerifyOptions verify;
    xpmc::cli::add_verify_command(app, verify);
    xpmc::cli::SimulateOptions simulate;
    xpmc::cli::add_simulate_command(app, simulate);
    xpmc::cli::DiffOptions diff;
    xpmc::cli::add_diff_command(app, diff);
    xpmc::cli::RenderOptions render;
    xpmc::cli::add_render_command(app, render);
    xpmc::cli::ExportOptions exports;
    xpmc::cli::add_export_command(app, exports);
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    try {
      app.parse(reversed);
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    return {};
  };
  struct Case {
    std::vector<std::string> args;
    std::string why;
  };
  const std::vector<Case> refused = {
      {{"verify", model, "--max-states", "-1"}, "'-1' is not a whole number"},
      {{"verify", model, "--max-depth", "4294967296"}, "4294967296 is more than the largest allowed, 4294967295"},
      {{"verify", model, "--time-limit", "nan"}, "'nan' is not a number of seconds"},
      {{"verify", model, "--time-limit", "inf"}, "'inf' is not a number of seconds"},
      {{"verify", model, "--time-limit", "-2"}, "'-2' is not a number of seconds"},
      {{"verify", model, "--time-limit", "1e999"}, "'1e999' is not a number of seconds"},
      {{"verify", model, "--count-bound", "-1"}, "'-1' is not a whole number"},
      {{"verify", model, "--depth", "1e3"}, "'1e3' is not a whole number"},
      {{"verify", model, "--query-time-limit", "nan"}, "'nan' is not a number of seconds"},
      {{"verify", model, "--robots", "-1"}, "'-1' is not a whole number"},
      {{"verify", model, "--id", "4294967296"}, "more than the largest allowed"},
      {{"simulate", model, "--steps", "-1"}, "'-1' is not a whole number"},
      {{"simulate", model, "--steps", "18446744073709551616"},
       "18446744073709551616 is more than the largest allowed, 18446744073709551615"},
      {{"simulate", model, "--steps", " 5"}, "' 5' is not a whole number"},
      {{"simulate", model, "--seed", "0x10"}, "'0x10' is not a whole number"},
      {{"diff", model, "fsm:segregation", "--max-states", "-1"}, "'-1' is not a whole number"},
      {{"diff", model, "fsm:segregation", "--time-limit", "nan"}, "'nan' is not a number of seconds"},
      {{"render", model, "-o", "x.svg", "--max-nodes", "-5"}, "'-5' is not a whole number"},
      {{"export", "firmware", model, "-o", "out", "--time-limit", "nan"}, "'nan' is not a number of seconds"},
      {{"export", "firmware", model, "-o", "out", "--max-states", "-1"}, "'-1' is not a whole number"},
  };
  for (const auto& c : refused) {
    const std::string why = parse(c.args);
    EXPECT_TRUE(contains(why, c.why)) << c.args[0] << " " << c.args[2] << " " << c.args.back() << ": " << why;
  }
  for (const auto& ok : std::vector<std::vector<std::string>>{
           {"simulate", model, "--steps", "18446744073709551615"},
           {"verify", model, "--time-limit", "2.5", "--max-states", "0"},
           {"diff", model, "fsm:segregation", "--time-limit", "0"}}) {
    EXPECT_EQ(parse(ok), "") << ok[2];
  }
}

}  // namespace
