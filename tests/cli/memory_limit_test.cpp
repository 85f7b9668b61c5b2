// Issue 20, item 13: --max-memory bounds the process, from the command
// line. The binary's heap is counted (model/heap.hpp): each run's peak, in
// its JSON document, stays under the limit plus the reserve, where the same
// run without the limit goes past it; what the limit stopped is
// inconclusive (exit 3), never "holds"; a --json run stopped before it had
// a document writes the "stopped" one. (The resident set, which the
// sanitizers inflate, is measured on the release build:
// tests/memory/rss_limits.py.)
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "binary_run.hpp"
#include "corpus.hpp"
#include "exit_codes.hpp"
#include "verify_testing.hpp"
#include "xpmc/model/heap.hpp"

namespace {

namespace fs = std::filesystem;
namespace cli = xpmc::cli;
using xpmc::testing::BinaryRun;
using xpmc::testing::contains;
using xpmc::testing::xpmc_binary;

constexpr std::size_t kMiB = std::size_t{1} << 20;

std::string in_examples(const std::string& name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

nlohmann::json exploration_of(const BinaryRun& r) {
  const auto doc = nlohmann::json::parse(r.out);
  return doc.at("runs").at(0).at("exploration");
}

// CTL and latency on a swarm (the whole run holds them all with a peak of
// about 257 MB of heap; release build, bench/README.md): the limited run
// stops within the limit and the reserve, having used most of its share,
// and every verdict is inconclusive.
TEST(Hardening, Item13_CtlAndLatencyStayWithinTheLimit) {
  const std::size_t limit = 24 * kMiB;
  const BinaryRun cut = xpmc_binary({"verify", in_examples("segregation.lulu"), "--scenario",
                                     in_examples("scenarios/segregated.toml"), "-p", "AG EF quiet", "-p",
                                     "latency robot[3].recv(R) ~> robot[3].led == red", "--json", "--no-progress",
                                     "--max-memory", "24M"});
  EXPECT_EQ(cut.code, cli::kExitInconclusive) << cut.err;
  const auto e = exploration_of(cut);
  EXPECT_EQ(e.at("limit"), "max-memory");
  const std::size_t peak = e.at("peak_heap_bytes");
  EXPECT_LE(peak, limit + xpmc::model::heap::kReserve);
  EXPECT_GE(peak, limit / 2);
  const auto doc = nlohmann::json::parse(cut.out);
  for (const auto& p : doc.at("properties")) EXPECT_EQ(p.at("verdict"), "inconclusive");
}

// Wildcards over many robots: the expansion itself is limited (it grows
// with the square of the robots in this file), and a --json run stopped
// while loading writes the "stopped" document.
TEST(Hardening, Item13_WildcardExpansionStopsAtTheLimit) {
  XPMC_REQUIRE_CORPUS();
  const auto started = std::chrono::steady_clock::now();
  const BinaryRun r = xpmc_binary({"verify", (xpmc::testing::corpus_dir() / "lulu_pcol_sim_c__wild_pcol.lulu").string(),
                                   "--robots", "8000", "--max-memory", "24M", "-p", "no_error", "--json",
                                   "--no-progress"});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(r.code, cli::kExitInconclusive) << r.err;
  EXPECT_TRUE(contains(r.err, "--max-memory")) << r.err;
  EXPECT_LT(seconds, 60);
  const auto doc = nlohmann::json::parse(r.out);
  if (doc.at("result") == "stopped") {
    EXPECT_EQ(doc.at("format"), "xpmc-verify");
    const auto& last = doc.at("diagnostics").back();
    EXPECT_EQ(last.at("severity"), "note");
    EXPECT_TRUE(contains(last.at("message").get<std::string>(), "--max-memory")) << last;
  } else {
    EXPECT_EQ(doc.at("result"), "inconclusive");
    EXPECT_LE(exploration_of(r).at("peak_heap_bytes").get<std::size_t>(), 24 * kMiB + xpmc::model::heap::kReserve);
  }
}

// Graphviz's layout (through malloc, in a child process) within the limit
// and the time limit: stopped, exit 3, and no picture written.
TEST(Hardening, Item13_RenderStopsAtItsLimitsAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / ("xpmc_memory_limit_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string picture = (dir / "states.svg").string();
  const std::vector<std::string> base = {"render", in_examples("segregation.lulu"), "--view", "states", "--robot",
                                         "--max-nodes", "100000", "--max-edges", "1000000", "-o", picture};
  auto memory = base;
  memory.insert(memory.end(), {"--layout", "neato", "--max-memory", "48M"});
  const BinaryRun m = xpmc_binary(memory);
  EXPECT_EQ(m.code, cli::kExitInconclusive) << m.err;
  EXPECT_TRUE(contains(m.err, "the --max-memory limit was reached during the layout")) << m.err;
  EXPECT_FALSE(fs::exists(picture));
  auto time = base;
  time.insert(time.end(), {"--time-limit", "2"});
  const auto started = std::chrono::steady_clock::now();
  const BinaryRun t = xpmc_binary(time);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(t.code, cli::kExitInconclusive) << t.err;
  EXPECT_TRUE(contains(t.err, "time limit")) << t.err;
  EXPECT_LT(seconds, 30);
  EXPECT_FALSE(fs::exists(picture));
  // within its limits, the same command draws
  const BinaryRun small = xpmc_binary({"render", in_examples("segregation.lulu"), "--view", "states", "--robot", "-o",
                                       picture, "--max-memory", "256M", "--time-limit", "120"});
  EXPECT_EQ(small.code, cli::kExitHolds) << small.err;
  EXPECT_TRUE(fs::exists(picture));
  fs::remove_all(dir);
}

// diff: the comparison's phases stop at the process's limit.
TEST(Hardening, Item13_DiffStopsAtTheProcessLimit) {
  // the loops' exploration (explorer::explore: A's loop needs about 1.2 MiB of heap, B's more)
  const BinaryRun r = xpmc_binary({"diff", in_examples("segregation.lulu"), "fsm:segregation", "--max-memory",
                                   "1500K", "--no-progress", "--json"});
  EXPECT_EQ(r.code, cli::kExitInconclusive) << r.err << r.out;
  EXPECT_FALSE(contains(r.out, "\"equivalent\"")) << r.out;
  EXPECT_TRUE(contains(r.out, "loop was not explored to the end: the memory limit (1536000 bytes) was reached while "
                              "exploring")) << r.out;
}

}  // namespace

namespace {

// The SMT engine: Z3 counts its own memory; its solvers get what the limit
// leaves beside the counted heap, and a check that reaches it is cut
// (inconclusive, saying so), never decided.
TEST(Hardening, Item13_Z3GetsWhatTheLimitLeaves) {
  const std::string model = in_examples("segregation.lulu");
  const BinaryRun r = xpmc_binary({"verify", model, "--robot", "--engine", "smt", "--depth", "12", "-p",
                                   "no_error", "--max-memory", "2M", "--json", "--no-progress"});
  EXPECT_EQ(r.code, cli::kExitInconclusive) << r.err << r.out;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_TRUE(doc.contains("properties")) << r.out;
  for (const auto& p : doc.at("properties")) {
    EXPECT_EQ(p.at("verdict"), "inconclusive");
    EXPECT_TRUE(contains(p.at("message").get<std::string>(), "--max-memory limit was reached in Z3")) << p;
  }
  // with room, Z3 decides
  const BinaryRun free = xpmc_binary({"verify", in_examples("light_follower.lulu"), "--engine", "smt", "--depth", "10",
                                      "-p", "no_error", "--max-memory", "512M", "--no-progress"});
  EXPECT_EQ(free.code, cli::kExitHolds) << free.err << free.out;
}

}  // namespace
