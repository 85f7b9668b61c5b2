// Reading large inputs: a Lulu colony of 10^4 to 10^6 agents (parse and
// validate, expand, validate again, compile: what `xpmc verify` does before
// its search; the generated colonies have no wildcards, so the expansion
// moves the model and the second validation is skipped, as in the CLI) and an FSM file of 10^4 to 10^6 states (parse_fsm), generated
// by tests/support/scale_workload.hpp. Prints the seconds of each step and the time
// per agent or state, which stays flat while reading is near-linear (a
// quadratic step shows as a time per item growing tenfold per line).
//
//   xpmc_load_bench [agents|objects|fsm|all] [LARGEST]
// (all, the default: the three families; LARGEST, default 1000000: the
// largest size, sizes go up by ten from 10^4)
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>

#include "scale_workload.hpp"
#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/validate.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Minor page faults so far: where a machine makes fresh memory dear (a
// virtual machine can take 25 us a page), they are most of the time.
long faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

double seconds_of(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void colony(std::size_t agents, bool own_objects) {
  const xpmc::model::SourceFile file("generated.lulu", xpmc::workload::colony_of_agents(agents, own_objects));
  const long faults_before = faults();
  xpmc::model::LoadResult loaded;
  const double load = seconds_of([&] { loaded = xpmc::model::load(file); });
  if (!loaded.ok()) throw std::runtime_error("the generated colony does not load");
  // as `xpmc verify` reads a model (cli/src/model_input.cpp): a model
  // without wildcards is moved, not copied, and not validated again
  std::optional<xpmc::model::Model> expanded;
  xpmc::model::Diagnostics d;
  const bool wild = xpmc::model::has_wildcards(*loaded.model);
  const double expand = seconds_of([&] { expanded = xpmc::model::expand(std::move(*loaded.model), {}, d); });
  const double again =
      wild ? seconds_of([&] { xpmc::model::validate(*expanded, d, xpmc::model::LoadOptions{}.validate); }) : 0;
  std::optional<xpmc::model::CompiledModel> compiled;
  const double compile = seconds_of([&] { compiled = xpmc::model::CompiledModel::compile(*expanded, d); });
  if (!compiled || d.has_errors()) throw std::runtime_error("the generated colony does not compile");
  const double total = load + expand + again + compile;
  std::printf("%-8s %9zu %7.1f MB %8.3f %8.3f %8.3f %8.3f %8.3f %8.2f us %9ld\n", own_objects ? "objects" : "agents",
              agents, static_cast<double>(file.text().size()) / 1e6, load, expand, again, compile, total,
              total / static_cast<double>(agents) * 1e6, faults() - faults_before);
}

void fsm(std::size_t states) {
  const xpmc::model::SourceFile file("generated.toml", xpmc::workload::fsm_ring(states));
  const long faults_before = faults();
  xpmc::model::Diagnostics d;
  std::optional<xpmc::kilobot::Fsm> machine;
  const double read = seconds_of([&] { machine = xpmc::kilobot::parse_fsm(file, d); });
  if (!machine || machine->states.size() != states) throw std::runtime_error("the generated FSM does not read");
  std::printf("%-8s %9zu %7.1f MB %8.3f %8s %8s %8s %8.3f %8.2f us %9ld\n", "fsm", states,
              static_cast<double>(file.text().size()) / 1e6, read, "", "", "", read,
              read / static_cast<double>(states) * 1e6, faults() - faults_before);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "all";
  const std::size_t largest = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1000000;
  if (which != "agents" && which != "objects" && which != "fsm" && which != "all") {
    std::fprintf(stderr, "usage: xpmc_load_bench [agents|objects|fsm|all] [LARGEST]\n");
    return 2;
  }
  std::printf("%-8s %9s %10s %8s %8s %8s %8s %8s %11s %9s\n", "input", "size", "text", "load", "expand", "again",
              "compile", "total", "per item", "faults");
  try {
    for (std::size_t n = 10000; n <= largest; n *= 10) {
      if (which == "agents" || which == "all") colony(n, false);
      // own objects: 70 bytes per agent, so 10^6 of them pass the 64 MiB limit
      if ((which == "objects" || which == "all") && n * 70 < (64u << 20)) colony(n, true);
      if (which == "fsm" || which == "all") fsm(n);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xpmc_load_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
