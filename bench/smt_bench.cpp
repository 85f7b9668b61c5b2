// BMC depth over time: the SMT engine checks `no_error` on the segregation
// colony in its Kilobot loop (one robot, free inputs) with integer counts
// and with 8-bit vectors, each for a solver-time budget (default 60 s), and
// prints the time at which each depth was finished and the depth reached.
// The explorer's figures for the same loop are printed beside it.
//
//   xpmc_smt_bench [SECONDS] [int|bv|both]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "workload.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

std::string example(const char* name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 60.0;
  const std::string which = argc > 2 ? argv[2] : "both";
  auto r = xpmc::workload::load_file(example("segregation.lulu"));
  const auto& profile = xpmc::kilobot::builtin_profile();
  xpmc::model::Diagnostics d;
  const xpmc::kilobot::Scenario free_inputs;

  {  // the explorer on the same loop, for scale
    xpmc::explorer::RobotSystem system(xpmc::kilobot::Controller{r->compiled.get(), nullptr}, profile,
                                       xpmc::model::Mode::lulu, free_inputs, d);
    xpmc::explorer::ExploreOptions eo;
    eo.keep_edges = false;
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = xpmc::explorer::explore(system, eo);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("explicit: %llu states, depth %u, complete %s, %.3f s\n",
                static_cast<unsigned long long>(result.statistics.states), result.statistics.depth,
                result.complete() ? "yes" : "no", s);
  }

  xpmc::model::SourceFile props_file("bench.props", "no_error;");
  auto props = xpmc::explorer::parse_properties(props_file, d);
  for (const auto theory : {xpmc::smt::Theory::integer, xpmc::smt::Theory::bitvector}) {
    if (which != "both" && which != xpmc::smt::to_string(theory)) continue;
    xpmc::kilobot::RobotLoop loop(xpmc::kilobot::Controller{r->compiled.get(), nullptr}, profile,
                                  xpmc::model::Mode::lulu, free_inputs, d);
    xpmc::smt::Options o;
    o.theory = theory;
    o.depth = 100000;
    o.query_time_limit = budget;
    auto report = xpmc::smt::check_robot(loop, xpmc::model::Mode::lulu, props, o, d);
    if (!report) return 2;
    const auto& res = report->results.front();
    std::printf("smt %s: depth %u reached in %.1f s of solver time for no_error (%s); %llu solver calls\n",
                std::string(xpmc::smt::to_string(theory)).c_str(), res.depth, res.seconds,
                std::string(xpmc::explorer::to_string(res.verdict)).c_str(),
                static_cast<unsigned long long>(report->solver_calls));
    std::printf("  depth  finished at (s)  this depth (s)\n");
    double before = 0;
    for (std::size_t j = 0; j < report->depth_seconds.size(); ++j) {
      std::printf("  %5zu  %15.3f  %14.3f\n", j, report->depth_seconds[j], report->depth_seconds[j] - before);
      before = report->depth_seconds[j];
    }
  }
  return 0;
}
