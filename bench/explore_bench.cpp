// The explorer's figures, in one run, side by side:
//   store/<impl>/<bytes>: inserting a stream of packed states (a quarter of
//       them already stored, as a search meets them) into the explorer's
//       StateStore, std::unordered_set<std::string> and
//       boost::unordered_set<std::string>; items_per_second is insertions,
//       bytes_per_state what the container holds per stored state (the
//       standard containers through a counting allocator);
//   explore/swarm/<k>: a whole BFS of the swarm family (workload.hpp) with
//       the edges kept or not; states_per_second and bytes_per_state of the
//       search's structures.
// `--print_family=K` prints the family's model for K copies (the text
// bench/compare_spin.py gives SPIN and xpmc). See README.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <algorithm>
#include <cstring>
#include <string_view>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include <boost/unordered_set.hpp>

#include "workload.hpp"
#include "xpmc/explorer/colony_system.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/state_store.hpp"

namespace {

using namespace xpmc;

std::size_t g_allocated = 0;

template <typename T>
struct Counting {
  using value_type = T;
  Counting() = default;
  template <typename U>
  Counting(const Counting<U>&) noexcept {}
  T* allocate(std::size_t n) {
    g_allocated += n * sizeof(T);
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    g_allocated -= n * sizeof(T);
    std::allocator<T>().deallocate(p, n);
  }
  friend bool operator==(const Counting&, const Counting&) { return true; }
  friend bool operator!=(const Counting&, const Counting&) { return false; }
};
using CString = std::basic_string<char, std::char_traits<char>, Counting<char>>;

// Packed states of `bytes` bytes: `distinct` of them, each met once and a
// third of them met again, shuffled.
std::vector<std::vector<std::byte>> state_stream(std::uint32_t bytes, std::size_t distinct) {
  std::mt19937_64 rng(bytes);
  std::vector<std::vector<std::byte>> out;
  for (std::size_t i = 0; i < distinct; ++i) {
    std::vector<std::byte> s(bytes + 8);
    for (std::uint32_t b = 0; b < bytes; ++b) s[b] = static_cast<std::byte>(rng());
    std::memcpy(s.data(), &i, std::min<std::size_t>(bytes, sizeof i));  // distinct
    out.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < distinct / 3; ++i) out.push_back(out[rng() % distinct]);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

constexpr std::size_t kDistinct = 1 << 20;

void BM_StoreXpmc(benchmark::State& state) {
  const auto bytes = static_cast<std::uint32_t>(state.range(0));
  const auto stream = state_stream(bytes, kDistinct);
  std::size_t memory = 0, stored = 0;
  for (auto _ : state) {
    explorer::StateStore store(bytes);
    for (const auto& s : stream) benchmark::DoNotOptimize(store.insert(s.data()));
    memory = store.memory_bytes();
    stored = store.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.counters["bytes_per_state"] = static_cast<double>(memory) / static_cast<double>(stored);
}

template <typename Set>
void BM_StoreSet(benchmark::State& state) {
  const auto bytes = static_cast<std::uint32_t>(state.range(0));
  const auto stream = state_stream(bytes, kDistinct);
  double per_state = 0;
  for (auto _ : state) {
    const std::size_t before = g_allocated;
    {
      Set set;
      for (const auto& s : stream) {
        benchmark::DoNotOptimize(set.insert(CString(reinterpret_cast<const char*>(s.data()), bytes)));
      }
      per_state = static_cast<double>(g_allocated - before) / static_cast<double>(set.size());
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.counters["bytes_per_state"] = per_state;
}

// Both sets hash with the standard library's string hash.
struct StringHash {
  std::size_t operator()(const CString& s) const noexcept {
    return std::hash<std::string_view>{}(std::string_view(s.data(), s.size()));
  }
};
using StdSet = std::unordered_set<CString, StringHash, std::equal_to<CString>, Counting<CString>>;
using BoostSet = boost::unordered_set<CString, StringHash, std::equal_to<CString>, Counting<CString>>;

void BM_Explore(benchmark::State& state) {
  const auto k = static_cast<std::uint32_t>(state.range(0));
  const bool edges = state.range(1) != 0;  // 1: the edges, 2: the edges and their labels
  auto r = workload::load_text("swarm.lulu", workload::swarm_family_text(k));
  explorer::ColonySystem system(*r->compiled, model::Mode::lulu);
  explorer::ExploreOptions o;
  o.keep_edges = edges;
  o.keep_labels = state.range(1) == 2;
  explorer::Statistics st;
  std::uint32_t labels = 0;
  for (auto _ : state) {
    const auto result = explorer::explore(system, o);
    st = result.statistics;
    labels = result.graph->labels().size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * st.states));
  state.counters["states"] = static_cast<double>(st.states);
  state.counters["transitions"] = static_cast<double>(st.transitions);
  state.counters["bytes_per_state"] = st.bytes_per_state();
  state.counters["state_bytes"] = st.state_bytes;
  if (o.keep_labels) state.counters["labels"] = labels;  // distinct (label, probability) pairs
}

}  // namespace

BENCHMARK(BM_StoreXpmc)->Name("store/xpmc")->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoreSet<StdSet>)->Name("store/std_unordered_set")->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoreSet<BoostSet>)->Name("store/boost_unordered_set")->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Explore)
    ->Name("explore/swarm")
    ->ArgNames({"k", "edges"})
    ->Args({4, 0})
    ->Args({6, 0})
    ->Args({6, 1})
    ->Args({6, 2})
    ->Args({7, 0})
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--print_family=", 15) == 0) {
      std::fputs(workload::swarm_family_text(static_cast<std::uint32_t>(std::stoul(argv[i] + 15))).c_str(), stdout);
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
