// Large generated inputs for the reader benchmark (bench/load_bench.cpp)
// and the scale tests (tests/model/load_scale_test.cpp,
// tests/kilobot_abstraction/fsm_test.cpp, tests/cli/verify_command_test.cpp):
// a colony of many agents that all wait for the same objects, and an FSM of
// many states.
//
// Header-only, so the tests build without the benchmarks.
#pragma once

#include <cstddef>
#include <string>

namespace xpmc::workload {

/// A valid colony of `agents` agents of capacity 1, every one with the
/// same three programs `e->x`, `x<->e` and `e<->x`: every agent waits for
/// `e` and `x` in itself and in the shared env, which is what made the
/// validator's flow analysis quadratic (issue 20, item 14). With
/// `own_objects`, each agent also has a program `e->t<i>` with an object
/// of its own (in the alphabet), so that the model has as many objects as
/// agents. About 45 bytes per agent (70 with own objects): a million agents
/// fit the reader's 64 MiB limit.
inline std::string colony_of_agents(std::size_t agents, bool own_objects = false) {
  std::string out = "pi = {\n  A = {x";
  for (std::size_t i = 0; own_objects && i < agents; ++i) {
    out += ",t";
    out += std::to_string(i);
  }
  out += "};\n  e = e;\n  f = f;\n  n = 1;\n  env = {};\n  B = {";
  for (std::size_t i = 0; i < agents; ++i) {
    out += i == 0 ? "a" : ",a";
    out += std::to_string(i);
  }
  out += "};\n";
  for (std::size_t i = 0; i < agents; ++i) {
    const std::string id = std::to_string(i);
    out += "  a";
    out += id;
    out += "=({e};<e->x>,<x<->e>,<e<->x>";
    if (own_objects) {
      out += ",<e->t";
      out += id;
      out += ">";
    }
    out += ");\n";
  }
  out += "};\n";
  return out;
}

/// A valid FSM of `states` states in a ring: on `tick` (a message carrying
/// R) state S<i> goes to S<i+1> (every other state shows red), and a last
/// transition from "*" on tick, which the ring always shadows (one
/// warning). Arrays of inline tables: about 55 bytes per state, so a
/// million states fit the 64 MiB limit.
inline std::string fsm_ring(std::size_t states) {
  std::string out = "initial = \"S0\"\nevent = [{name = \"tick\", message = \"R\"}]\nstate = [\n";
  for (std::size_t i = 0; i < states; ++i) {
    out += "{name=\"S";
    out += std::to_string(i);
    out += i % 2 ? "\",led=\"red\"},\n" : "\"},\n";
  }
  out += "]\ntransition = [\n";
  for (std::size_t i = 0; i < states; ++i) {
    out += "{from=\"S";
    out += std::to_string(i);
    out += "\",on=\"tick\",to=\"S";
    out += std::to_string((i + 1) % states);
    out += "\"},\n";
  }
  out += "{from=\"*\",on=\"tick\",to=\"S0\"},\n]\n";
  return out;
}

}  // namespace xpmc::workload
