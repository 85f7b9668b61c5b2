// BMC depth over time: the SMT engine checks `no_error` on the segregation
// colony in its Kilobot loop (one robot, free inputs), on a 3-robot swarm
// (a red leader and two followers in a chain: 0 -> 1 -> 2), and
// `deadlock_free` on the paper's segregation FSM in the same loop, with
// integer counts and with 8-bit vectors, each for a solver-time budget
// (default 60 s), and prints the time at which each depth was finished and
// the depth reached. The explorer's figures for the same systems are
// printed beside them.
//
//   xpmc_smt_bench [SECONDS] [int|bv|both] [robot|swarm|fsm|both|all]
// (both: robot and swarm; all, the default: the three)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>

#include "workload.hpp"
#include "xpmc/explorer/check.hpp"
#include "xpmc/explorer/explore.hpp"
#include "xpmc/explorer/robot_system.hpp"
#include "xpmc/explorer/swarm_system.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"
#include "xpmc/smt/bmc.hpp"

namespace {

std::string example(const char* name) { return std::string(XPMC_SOURCE_DIR) + "/examples/" + name; }

}  // namespace

namespace {

void explicit_figures(const char* what, xpmc::explorer::TransitionSystem& system) {
  xpmc::explorer::ExploreOptions eo;
  eo.keep_edges = false;
  const auto t0 = std::chrono::steady_clock::now();
  const auto result = xpmc::explorer::explore(system, eo);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("explicit, %s: %llu states, depth %u, complete %s, %.3f s\n", what,
              static_cast<unsigned long long>(result.statistics.states), result.statistics.depth,
              result.complete() ? "yes" : "no", s);
}

void print_report(const char* what, xpmc::smt::Theory theory, const xpmc::smt::Report& report) {
  const auto& res = report.results.front();
  std::printf("smt %s, %s: depth %u reached in %.1f s of solver time for %s (%s); %llu solver calls\n",
              std::string(xpmc::smt::to_string(theory)).c_str(), what, res.depth, res.seconds,
              res.property->text.c_str(),
              std::string(xpmc::explorer::to_string(res.verdict)).c_str(),
              static_cast<unsigned long long>(report.solver_calls));
  std::printf("  depth  finished at (s)  this depth (s)\n");
  double before = 0;
  for (std::size_t j = 0; j < report.depth_seconds.size(); ++j) {
    std::printf("  %5zu  %15.3f  %14.3f\n", j, report.depth_seconds[j], report.depth_seconds[j] - before);
    before = report.depth_seconds[j];
  }
}

// A red leader (robot 0) and two followers: 1 hears 0, 2 hears 1.
xpmc::kilobot::Scenario chain() {
  xpmc::kilobot::Scenario s;
  s.name = "a red leader and two followers in a chain";
  xpmc::kilobot::SwarmRobot leader;
  leader.leader = true;
  leader.sends = {"R"};
  leader.led = xpmc::kilobot::Colour::red;
  s.robots = {leader, {}, {}};
  for (const auto& [from, to] : {std::pair{0u, 1u}, {1u, 2u}}) {
    xpmc::kilobot::Link l;
    l.from = from;
    l.to = to;
    s.links.push_back(l);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 60.0;
  const std::string which = argc > 2 ? argv[2] : "both";
  const std::string systems = argc > 3 ? argv[3] : "all";
  auto r = xpmc::workload::load_file(example("segregation.lulu"));
  const auto& profile = xpmc::kilobot::builtin_profile();
  xpmc::model::Diagnostics d;
  const xpmc::kilobot::Scenario free_inputs;
  const xpmc::kilobot::Controller colony{r->compiled.get(), nullptr};
  const xpmc::kilobot::Scenario swarm_scenario = chain();
  const std::vector<const xpmc::model::CompiledModel*> followers{r->compiled.get(), r->compiled.get()};
  const bool robot = systems == "robot" || systems == "both" || systems == "all";
  const bool swarm = systems == "swarm" || systems == "both" || systems == "all";
  const bool fsm = systems == "fsm" || systems == "all";
  const auto machine = *xpmc::kilobot::builtin_fsm("segregation");
  const xpmc::kilobot::Controller paper_fsm{nullptr, &machine};

  if (robot) {  // the explorer on the same systems, for scale
    xpmc::explorer::RobotSystem system(colony, profile, xpmc::model::Mode::lulu, free_inputs, d);
    explicit_figures("one robot", system);
  }
  if (swarm) {
    xpmc::explorer::SwarmSystem system(followers, profile, xpmc::model::Mode::lulu, swarm_scenario, d);
    if (d.has_errors()) return 2;
    explicit_figures("3-robot swarm", system);
  }
  if (fsm) {
    xpmc::explorer::RobotSystem system(paper_fsm, profile, xpmc::model::Mode::lulu, free_inputs, d);
    explicit_figures("the segregation FSM", system);
  }

  xpmc::model::SourceFile props_file("bench.props", "no_error;"), fsm_props_file("bench.props", "deadlock_free;");
  auto props = xpmc::explorer::parse_properties(props_file, d);
  auto fsm_props = xpmc::explorer::parse_properties(fsm_props_file, d);
  for (const auto theory : {xpmc::smt::Theory::integer, xpmc::smt::Theory::bitvector}) {
    if (which != "both" && which != xpmc::smt::to_string(theory)) continue;
    xpmc::smt::Options o;
    o.theory = theory;
    o.depth = 100000;
    o.query_time_limit = budget;
    if (robot) {
      xpmc::kilobot::RobotLoop loop(colony, profile, xpmc::model::Mode::lulu, free_inputs, d);
      auto report = xpmc::smt::check_robot(loop, xpmc::model::Mode::lulu, props, o, d);
      if (!report) return 2;
      print_report("one robot", theory, *report);
    }
    if (swarm) {
      xpmc::kilobot::SwarmLoop loop(followers, profile, xpmc::model::Mode::lulu, swarm_scenario, d);
      auto report = xpmc::smt::check_swarm(loop, xpmc::model::Mode::lulu, props, o, d);
      if (!report) return 2;
      print_report("3-robot swarm", theory, *report);
    }
    if (fsm) {
      xpmc::kilobot::RobotLoop loop(paper_fsm, profile, xpmc::model::Mode::lulu, free_inputs, d);
      auto report = xpmc::smt::check_robot(loop, xpmc::model::Mode::lulu, fsm_props, o, d);
      if (!report) return 2;
      print_report("the segregation FSM", theory, *report);
    }
  }
  return 0;
}
