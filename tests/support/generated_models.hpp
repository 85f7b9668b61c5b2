// Random small colonies and P swarms, kept in a structure of their own (a
// reference can run on it) and printed as Lulu text. A fixed seed gives the
// same models on every platform that has std::mt19937 (the standard fixes
// it); the distributions used are the library's, so the shapes may differ
// between standard libraries, never between runs.
#pragma once

#include <algorithm>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace xpmc::testing {

// Rule kinds by index: 0 ->, 1 <->, 2 <=>, 3 <I=>, 4 <=O>.
inline constexpr const char* kOps[] = {"->", "<->", "<=>", "<I=>", "<=O>"};

struct GSimple {
  int kind = 0;
  std::string lhs, rhs;
};
struct GRule {
  GSimple first;
  std::optional<GSimple> alternative;
};
using GProgram = std::vector<GRule>;
struct GAgent {
  std::string name;
  std::vector<std::string> objects;
  std::vector<GProgram> programs;
};
struct GColony {
  std::string name;
  int n = 1;
  std::vector<std::string> env;
  std::vector<GAgent> agents;        // in the order of B
  std::vector<std::size_t> defined;  // the order the agents are defined in
};
struct GModel {
  bool swarm = false;
  std::vector<GColony> colonies;     // in the order of C
  std::vector<std::size_t> defined;  // the order the colonies are defined in
  std::vector<std::string> global, in, out;
};

inline std::string braces(const std::vector<std::string>& items) {
  std::string out = "{";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "}";
}

inline std::string text_of(const GSimple& s) { return s.lhs + kOps[s.kind] + s.rhs; }

inline std::string text_of(const GColony& c) {
  std::vector<std::string> b;
  for (const auto& a : c.agents) b.push_back(a.name);
  std::string out = c.name + " = {\n  A = {a, b, c, f};\n  e = e;\n  f = f;\n  n = " + std::to_string(c.n) +
                    ";\n  env = " + braces(c.env) + ";\n  B = " + braces(b) + ";\n";
  for (std::size_t i : c.defined) {
    const GAgent& a = c.agents[i];
    out += "  " + a.name + " = (" + braces(a.objects) + ";";
    for (std::size_t p = 0; p < a.programs.size(); ++p) {
      out += p ? ",\n    < " : "\n    < ";
      for (std::size_t r = 0; r < a.programs[p].size(); ++r) {
        const GRule& rule = a.programs[p][r];
        out += (r ? ", " : "") + text_of(rule.first);
        if (rule.alternative) out += " / " + text_of(*rule.alternative);
      }
      out += " >";
    }
    out += ");\n";
  }
  return out + "}";
}

inline std::string text_of(const GModel& g) {
  if (!g.swarm) return text_of(g.colonies[0]) + "\n";
  std::vector<std::string> c;
  for (const auto& col : g.colonies) c.push_back(col.name);
  std::string out = "pswarm = {\n global_env = " + braces(g.global) + ";\n in_global_env = " + braces(g.in) +
                    ";\n out_global_env = " + braces(g.out) + ";\n C = " + braces(c) + ";\n";
  for (std::size_t i : g.defined) out += text_of(g.colonies[i]) + ";\n";
  return out + "}\n";
}

class Generator {
 public:
  explicit Generator(std::uint32_t seed) : rng_(seed) {}

  GModel model(int index) {
    GModel g;
    const int colonies = pick(1, 2);
    g.swarm = colonies == 2 || pick(0, 1) == 1;
    if (g.swarm) {
      g.global = multiset(0, 3);
      g.in = multiset(0, 3);
      g.out = multiset(0, 3);
    }
    for (int c = 0; c < colonies; ++c) {
      g.colonies.push_back(colony("k" + std::to_string(index) + "_" + std::to_string(c), g));
    }
    g.defined = permutation(g.colonies.size());
    return g;
  }

 private:
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  std::string object() {
    static const char* const pool[] = {"e", "e", "e", "e", "a", "a", "b", "c", "f"};
    return pool[pick(0, 8)];
  }
  std::vector<std::string> multiset(int lo, int hi) {
    std::vector<std::string> out(static_cast<std::size_t>(pick(lo, hi)));
    for (auto& o : out) o = object();
    return out;
  }
  std::vector<std::size_t> permutation(std::size_t n) {
    std::vector<std::size_t> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = i;
    std::shuffle(out.begin(), out.end(), rng_);
    return out;
  }
  // Left sides often from the agent, right sides of swaps often from the
  // environment they exchange with, so that programs apply and agents race.
  GSimple simple(const GModel& g, const std::vector<std::string>& agent, const std::vector<std::string>& env) {
    GSimple s;
    if (g.swarm) {
      static const int kinds[] = {0, 0, 0, 1, 1, 1, 2, 3, 4};  // evolution and communication more often
      s.kind = kinds[pick(0, 8)];
    } else {
      s.kind = pick(0, 1);
    }
    s.lhs = pick(0, 1) == 0 ? agent[static_cast<std::size_t>(pick(0, static_cast<int>(agent.size()) - 1))] : object();
    const std::vector<std::string>* from = s.kind == 1 ? &env : s.kind == 2 ? &g.global : s.kind == 3 ? &g.in
                                         : s.kind == 4 ? &g.out : nullptr;
    s.rhs = from && !from->empty() && pick(0, 1) == 0
                ? (*from)[static_cast<std::size_t>(pick(0, static_cast<int>(from->size()) - 1))]
                : object();
    return s;
  }
  GColony colony(const std::string& name, const GModel& g) {
    GColony c;
    c.name = name;
    c.n = pick(1, 3);
    c.env = multiset(0, 4);
    const int agents = std::min(3, pick(1, 4));  // two or three agents more often than one
    for (int a = 0; a < agents; ++a) {
      GAgent agent;
      agent.name = name + "x" + std::to_string(a);
      for (int i = 0; i < c.n; ++i) agent.objects.push_back(object());
      const int programs = pick(1, 4);
      for (int p = 0; p < programs; ++p) {
        if (p > 0 && pick(0, 6) == 0) {  // a program listed twice
          agent.programs.push_back(agent.programs[static_cast<std::size_t>(pick(0, p - 1))]);
          continue;
        }
        if (a > 0 && pick(0, 4) == 0) {  // another agent's program: the two may race
          const auto& other = c.agents[static_cast<std::size_t>(pick(0, a - 1))].programs;
          agent.programs.push_back(other[static_cast<std::size_t>(pick(0, static_cast<int>(other.size()) - 1))]);
          continue;
        }
        GProgram program;
        for (int r = 0; r < c.n; ++r) {
          GRule rule;
          rule.first = simple(g, agent.objects, c.env);
          if (pick(0, 9) < 3) rule.alternative = simple(g, agent.objects, c.env);
          program.push_back(rule);
        }
        agent.programs.push_back(program);
      }
      c.agents.push_back(agent);
    }
    c.defined = permutation(c.agents.size());
    return c;
  }

  std::mt19937 rng_;
};

}  // namespace xpmc::testing
