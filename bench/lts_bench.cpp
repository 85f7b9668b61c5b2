// Minimisation of large random LTSs under strong, branching and trace
// equivalence (fsm_export/equivalence.hpp), and strong bisimulation alone:
//   partition/strong/random/n:N      strong_bisimulation() only
//   minimise/<e>/random/n:N          minimise(lts, e), e = strong, branching
//   minimise/trace/det/n:N           minimise(lts, trace) on a family where
//                                    the subset construction stays linear
//   minimise/trace/random/n:N        minimise(lts, trace) on the random
//                                    family, with a limit: it blows up
// The random family: N states, 10 transitions per state on average, state
// 0 initial and every state reachable (a random tree from 0, then random
// transitions), 5 visible actions and tau with probability 1/10, seeded by
// N. The deterministic family: every state has exactly one transition for
// each of 10 visible actions, to random targets (every state reachable).
// Counters: the sizes before and after; peak_heap_MiB, the peak of the heap
// bytes allocated while minimising, above those allocated before (the
// input LTS is not counted), counted by a global operator new; input_MiB,
// the memory of the input graph; limit_hit, 1 when the trace run stopped at
// its SubsetLimits (the label names the limit).
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "xpmc/fsm_export/equivalence.hpp"

namespace {

using namespace xpmc::fsm_export;

Lts random_family(StateId n) {
  std::mt19937_64 rng(n);
  LtsBuilder builder;
  std::vector<ActionId> actions{kTau};
  for (int i = 0; i < 5; ++i) actions.push_back(builder.actions().intern(std::string(1, static_cast<char>('a' + i))));
  const auto label = [&]() { return rng() % 10 == 0 ? kTau : actions[1 + rng() % 5]; };
  builder.reserve_states(n);
  for (StateId s = 1; s < n; ++s) builder.add_transition(static_cast<StateId>(rng() % s), label(), s);
  for (std::uint64_t i = n - 1; i < std::uint64_t{10} * n; ++i) {
    builder.add_transition(static_cast<StateId>(rng() % n), label(), static_cast<StateId>(rng() % n));
  }
  return builder.build();
}

Lts deterministic_family(StateId n) {
  std::mt19937_64 rng(n + 1);
  LtsBuilder builder;
  std::vector<ActionId> actions;
  for (int i = 0; i < 20; ++i) actions.push_back(builder.actions().intern(fmt::format("a{}", i)));
  builder.reserve_states(n);
  // Each state has 10 of the 20 actions, each to a random target, except
  // that along a random order of the states one of them leads to the next
  // state, so that every state is reachable from state 0.
  std::vector<StateId> order(n);
  for (StateId s = 0; s < n; ++s) order[s] = s;
  std::shuffle(order.begin() + 1, order.end(), rng);
  std::vector<ActionId> mine(actions);
  for (StateId k = 0; k < n; ++k) {
    const StateId s = order[k];
    std::shuffle(mine.begin(), mine.end(), rng);
    for (std::size_t i = 0; i < 10; ++i) {
      const StateId target = i == 0 && k + 1 < n ? order[k + 1] : static_cast<StateId>(rng() % n);
      builder.add_transition(s, mine[i], target);
    }
  }
  return builder.build();
}

// Heap bytes in use and their peak, counted by the global operator new
// and delete below: what the algorithms' arrays take, exactly.
std::size_t g_heap = 0, g_peak = 0;

double input_mib(const Lts& lts) {
  return static_cast<double>(lts.transition_count() * (sizeof(StateId) + sizeof(Transition)) +
                             (lts.state_count() + 1) * sizeof(std::uint64_t)) /
         (1 << 20);
}

enum class Family { random, deterministic };

void run(benchmark::State& state, Family family, bool partition_only, Equivalence e, SubsetLimits limits) {
  const auto n = static_cast<StateId>(state.range(0));
  const Lts lts = family == Family::random ? random_family(n) : deterministic_family(n);
  std::size_t states = 0, transitions = 0;
  bool limit_hit = false;
  double peak = 0;
  for (auto _ : state) {
    const std::size_t before = g_heap;
    g_peak = g_heap;
    if (partition_only) {
      const Partition p = strong_bisimulation(lts);
      states = p.count;
      benchmark::DoNotOptimize(p.block.data());
    } else {
      try {
        const Lts m = minimise(lts, e, limits);
        states = m.state_count();
        transitions = m.transition_count();
      } catch (const LimitExceeded& error) {
        limit_hit = true;
        state.SetLabel(error.what());
      }
    }
    peak = std::max(peak, static_cast<double>(g_peak - before) / (1 << 20));
  }
  state.counters["states_in"] = static_cast<double>(lts.state_count());
  state.counters["transitions_in"] = static_cast<double>(lts.transition_count());
  state.counters["states_out"] = static_cast<double>(states);
  if (!partition_only) state.counters["transitions_out"] = static_cast<double>(transitions);
  state.counters["input_MiB"] = input_mib(lts);
  state.counters["peak_heap_MiB"] = peak;
  if (e == Equivalence::trace) state.counters["limit_hit"] = limit_hit ? 1 : 0;
}

void register_all() {
  const std::vector<std::int64_t> sizes{1000, 100'000, 1'000'000};
  const auto add = [&](const std::string& name, auto f) {
    for (const auto n : sizes) {
      benchmark::RegisterBenchmark(name.c_str(), f)->Arg(n)->ArgName("n")->Unit(benchmark::kMillisecond);
    }
  };
  add("partition/strong/random", [](benchmark::State& s) { run(s, Family::random, true, Equivalence::strong, {}); });
  add("minimise/strong/random", [](benchmark::State& s) { run(s, Family::random, false, Equivalence::strong, {}); });
  add("minimise/branching/random", [](benchmark::State& s) { run(s, Family::random, false, Equivalence::branching, {}); });
  add("minimise/trace/det", [](benchmark::State& s) { run(s, Family::deterministic, false, Equivalence::trace, {}); });
  // The random family's subset construction grows without bound: the run
  // measures how long it takes to reach a limit of 10^6 subsets or 256 MiB.
  SubsetLimits limits;
  limits.max_states = 1'000'000;
  limits.max_bytes = std::size_t{256} << 20;
  add("minimise/trace/random", [limits](benchmark::State& s) { run(s, Family::random, false, Equivalence::trace, limits); });
}

}  // namespace

void* operator new(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  g_heap += malloc_usable_size(p);
  g_peak = std::max(g_peak, g_heap);
  return p;
}
void operator delete(void* p) noexcept {
  if (p == nullptr) return;
  g_heap -= malloc_usable_size(p);
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
