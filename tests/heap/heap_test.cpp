// The counted heap (model/heap.hpp) and what --max-memory does with it
// (issue 20, item 13): every block is counted while it is held; an
// allocation past the limit and its reserve is refused; the search stops at the process's limit, leaving room
// for the checks it estimated; a check that the limit refuses is
// inconclusive, and the properties after it are still checked.
#include <gtest/gtest.h>

#include <memory>
#include <new>
#include <vector>

#include "explorer_testing.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/model/heap.hpp"

namespace {

namespace heap = xpmc::model::heap;
namespace ex = xpmc::explorer;

constexpr std::size_t kMiB = std::size_t{1} << 20;

// A ring of n nodes, each with successors i+1 and i+2 (mod n), label "a"
// on node 0: large enough to take many MiB to explore and check.
xpmc::testing::GraphSystem ring(std::uint32_t n) {
  std::vector<std::vector<std::uint32_t>> succ(n);
  std::vector<std::set<std::string>> labels(n);
  for (std::uint32_t i = 0; i < n; ++i) succ[i] = {(i + 1) % n, (i + 2) % n};
  labels[0] = {"a"};
  return xpmc::testing::GraphSystem(std::move(succ), std::move(labels));
}

TEST(Heap, CountsEveryBlockWhileItIsHeld) {
  ASSERT_TRUE(heap::counting());
  const std::size_t before = heap::live();
  auto block = std::make_unique<char[]>(3 * kMiB);
  block[0] = 1;
  EXPECT_GE(heap::live(), before + 3 * kMiB);
  EXPECT_LE(heap::live(), before + 3 * kMiB + 64 * 1024);
  block.reset();
  EXPECT_LE(heap::live(), before + 64 * 1024);
  std::vector<std::unique_ptr<int>> many;
  for (int i = 0; i < 10000; ++i) many.push_back(std::make_unique<int>(i));
  EXPECT_GE(heap::live(), before + 10000 * sizeof(int));
  many.clear();
  many.shrink_to_fit();
  EXPECT_LE(heap::live(), before + 64 * 1024);
}

TEST(Heap, RefusesPastTheLimitAndItsReserve) {
  {
    const heap::LimitScope limit(heap::live() + 4 * kMiB);
    EXPECT_FALSE(heap::over());
    auto fits = std::make_unique<char[]>(2 * kMiB);
    EXPECT_FALSE(heap::over());
    // past the limit, within the reserve: granted, and the loops stop
    auto report = std::make_unique<char[]>(heap::kReserve / 2);
    EXPECT_TRUE(heap::over());
    EXPECT_FALSE(heap::reached());
    EXPECT_THROW((void)std::make_unique<char[]>(heap::kReserve), heap::LimitReached);
    EXPECT_TRUE(heap::reached());
    EXPECT_LE(heap::peak(), heap::limit() + heap::kReserve);
  }
  {
    const heap::LimitScope limit(heap::live() + 4 * kMiB);
    EXPECT_EQ(::operator new(heap::kReserve + 8 * kMiB, std::nothrow), nullptr);  // the nothrow form says so
    EXPECT_TRUE(heap::reached());
  }
}

TEST(Heap, ALimitScopeRestoresThePreviousLimit) {
  {
    const heap::LimitScope outer(heap::live() + 64 * kMiB);
    {
      const heap::LimitScope inner(heap::live() + kMiB);
      EXPECT_THROW((void)std::make_unique<char[]>(heap::kReserve + 2 * kMiB), std::bad_alloc);
    }
    EXPECT_FALSE(heap::reached());
    EXPECT_NO_THROW((void)std::make_unique<char[]>(heap::kReserve + 2 * kMiB));
  }
  EXPECT_EQ(heap::limit(), 0u);
  EXPECT_NO_THROW((void)std::make_unique<char[]>(64 * kMiB));
}

// The search, limited to the process's heap, stops at the limit (saying
// so) and its graph is consistent; the heap never passed the limit by more
// than the reserve.
TEST(Hardening, Item13_TheSearchStopsAtTheProcessLimit) {
  auto system = ring(1u << 19);
  const std::size_t limit = heap::live() + 6 * kMiB;
  const heap::LimitScope scope(limit);
  ex::ExploreOptions eo;
  eo.max_memory = limit;
  const ex::ExploreResult r = ex::explore(system, eo);
  EXPECT_EQ(r.limit, ex::Limit::memory);
  EXPECT_GT(r.statistics.states, 1000u);
  EXPECT_LT(r.statistics.states, 1u << 19);
  EXPECT_LE(heap::peak(), limit + heap::kReserve);
  EXPECT_EQ(r.graph->size(), r.statistics.states);
}

// Room for the checks: with their working set estimated, the search stops
// earlier, and then the checks fit.
TEST(Hardening, Item13_TheSearchLeavesRoomForTheChecks) {
  auto system = ring(1u << 18);
  const auto props = xpmc::testing::parse_props("latency LABEL[a] > 0 ~> LABEL[a] == 0; AG EF LABEL[a] > 0;");
  xpmc::model::Diagnostics d;
  auto checker = ex::PropertyChecker::bind(props.properties, system, d);
  ASSERT_TRUE(checker) << d.all().size();
  EXPECT_GT(checker->working_set(1000, 2000), 40u * 1000);
  const std::size_t limit = heap::live() + 8 * kMiB;
  const heap::LimitScope scope(limit);
  ex::ExploreOptions eo;
  eo.max_memory = limit;
  eo.after_search = [&](std::uint64_t n, std::uint64_t e) { return checker->working_set(n, e); };
  const ex::ExploreResult r = ex::explore(system, eo);
  EXPECT_EQ(r.limit, ex::Limit::memory);
  const auto results = checker->check(r);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_FALSE(heap::reached()) << "a check was refused: the estimate left too little room";
  for (const auto& res : results) {
    EXPECT_EQ(res.verdict, ex::Verdict::inconclusive) << res.message;  // the graph is incomplete
    EXPECT_EQ(res.message.find("--max-memory"), std::string::npos) << res.message;
  }
  EXPECT_LE(heap::peak(), limit);
}

// A check the limit refuses is inconclusive and says why; the others are
// still checked (the refused one's working sets are freed).
TEST(Hardening, Item13_ARefusedCheckIsInconclusiveAndTheOthersGoOn) {
  auto system = ring(1u << 20);  // a latency's working set here is far past the reserve
  const ex::ExploreResult r = ex::explore(system, {});
  ASSERT_TRUE(r.complete());
  const auto props = xpmc::testing::parse_props(
      "latency LABEL[a] > 0 ~> LABEL[a] == 0; AG EF LABEL[a] > 0; invariant LABEL[*] <= 1; deadlock_free;");
  xpmc::model::Diagnostics d;
  auto checker = ex::PropertyChecker::bind(props.properties, system, d);
  ASSERT_TRUE(checker);
  const heap::LimitScope scope(heap::live() + 256 * 1024);
  const auto results = checker->check(r);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_TRUE(heap::reached());
  EXPECT_EQ(results[0].verdict, ex::Verdict::inconclusive);
  EXPECT_NE(results[0].message.find("--max-memory"), std::string::npos) << results[0].message;
  EXPECT_EQ(results[2].verdict, ex::Verdict::holds) << results[2].message;
  EXPECT_EQ(results[3].verdict, ex::Verdict::holds) << results[3].message;
}

}  // namespace
