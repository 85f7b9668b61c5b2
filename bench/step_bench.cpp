// Steps per second of Stepper::random_step and Stepper::enumerate, in modes
// lulu and formal, on
//   disperse: the corpus Kilobot dispersion colony, with the distance
//             sensor's answers injected before every step (without them it
//             halts after 2 steps), and
//   gen16x40: a generated colony of 16 agents x 40 programs (workload.hpp).
// Every benchmark steps from a fixed stream of configurations met along
// random trajectories in its mode (restarting from the initial configuration
// after a halt or an error), cycling through it, so it times the step from
// realistic configurations and nothing else. items_per_second is steps (or
// enumerations) per second; `successors` is the average successor count of
// an enumeration, `terminal` the fraction of random steps that halted or
// erred. `--print_generated` prints the generated colony instead. See
// README.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "workload.hpp"

#ifndef XPMC_CORPUS_DIR
#define XPMC_CORPUS_DIR "../shared/corpus/lulu"
#endif

namespace {

using namespace xpmc;

struct Workload {
  std::string name;
  std::unique_ptr<workload::Runnable> runnable;
  std::string error;  // why it could not be loaded
  std::map<model::Mode, std::vector<model::Configuration>> streams;
};

// Configurations per stream: enough to cover many runs; fewer where a step
// costs milliseconds (mode formal on the generated colony), so building the
// stream stays quick.
std::size_t stream_length(const std::string& workload, model::Mode mode) {
  return workload == "gen16x40" && mode == model::Mode::formal ? 256 : 4096;
}

constexpr std::uint64_t kStreamSeed = 7;
constexpr std::uint64_t kStepSeed = 11;

Workload& get_workload(const std::string& name) {
  static std::map<std::string, Workload> cache;
  auto [it, inserted] = cache.try_emplace(name);
  Workload& w = it->second;
  if (!inserted) return w;
  w.name = name;
  try {
    w.runnable = name == "disperse" ? workload::load_file(workload::disperse_path(XPMC_CORPUS_DIR))
                                    : workload::load_generated();
  } catch (const std::exception& e) {
    w.error = e.what();
  }
  return w;
}

const std::vector<model::Configuration>& get_stream(Workload& w, model::Mode mode) {
  auto it = w.streams.find(mode);
  if (it != w.streams.end()) return it->second;
  const model::CompiledModel& m = *w.runnable->compiled;
  workload::StreamStats stats;
  auto stream = workload::trajectory_stream(m, mode, stream_length(w.name, mode), kStreamSeed, &stats);
  std::set<std::vector<std::uint32_t>> distinct;
  for (const auto& c : stream) distinct.insert(c.words);
  std::fprintf(stderr,
               "# stream %s/%s: %zu configurations (%zu distinct) from %zu random steps: %zu halted, %zu erred, "
               "%zu sensor answers injected\n",
               w.name.c_str(), std::string(model::to_string(mode)).c_str(), stream.size(), distinct.size(),
               stats.steps, stats.halts, stats.errors, stats.answers);
  return w.streams.emplace(mode, std::move(stream)).first->second;
}

void random_step(benchmark::State& state, const std::string& name, model::Mode mode) {
  Workload& w = get_workload(name);
  if (!w.runnable) {
    state.SkipWithError(w.error.c_str());
    for (auto _ : state) {
    }
    return;
  }
  const model::CompiledModel& m = *w.runnable->compiled;
  const auto& stream = get_stream(w, mode);
  model::Stepper stepper(m, mode);
  model::Random random(kStepSeed);
  model::Configuration to;
  std::vector<model::AgentChoice> choice;
  model::StepError error;
  std::size_t i = 0;
  std::int64_t terminal = 0;
  for (auto _ : state) {
    const auto status = stepper.random_step(stream[i], random, to, choice, error);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(to.words.data());
    terminal += status != model::StepStatus::finished;
    if (++i == stream.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["terminal"] = benchmark::Counter(static_cast<double>(terminal), benchmark::Counter::kAvgIterations);
}

void enumerate(benchmark::State& state, const std::string& name, model::Mode mode) {
  Workload& w = get_workload(name);
  if (!w.runnable) {
    state.SkipWithError(w.error.c_str());
    for (auto _ : state) {
    }
    return;
  }
  const model::CompiledModel& m = *w.runnable->compiled;
  const auto& stream = get_stream(w, mode);
  model::Stepper stepper(m, mode);
  std::size_t i = 0;
  std::int64_t successors = 0;
  for (auto _ : state) {
    const auto status = stepper.enumerate(stream[i]);
    benchmark::DoNotOptimize(status);
    const auto s = stepper.successors();
    benchmark::DoNotOptimize(s.data());
    successors += static_cast<std::int64_t>(s.size());
    if (++i == stream.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["successors"] =
      benchmark::Counter(static_cast<double>(successors), benchmark::Counter::kAvgIterations);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--print_generated") {
    // the generated colony as Lulu text, e.g. for `xpmc check`
    std::fputs(workload::generated_colony_text().c_str(), stdout);
    return 0;
  }
  for (const char* name : {"disperse", "gen16x40"}) {
    for (const auto mode : {model::Mode::lulu, model::Mode::formal}) {
      const std::string suffix = std::string(name) + "/" + std::string(model::to_string(mode));
      for (auto* b : {benchmark::RegisterBenchmark(("random_step/" + suffix).c_str(), random_step, std::string(name), mode),
                      benchmark::RegisterBenchmark(("enumerate/" + suffix).c_str(), enumerate, std::string(name), mode)}) {
        b->Unit(benchmark::kMicrosecond);
        // Where a step takes milliseconds, time exactly one pass over the
        // stream: a time-based count would only ever see its first configurations.
        if (stream_length(name, mode) < 1000) b->Iterations(static_cast<benchmark::IterationCount>(stream_length(name, mode)));
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
