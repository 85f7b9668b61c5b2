// Helpers of the fsm_export tests: read a Lulu model as the CLI does
// (load, expand, compile), explore its configurations naively with
// model::Stepper, and run SPIN's pan on a Promela text.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "xpmc/model/compiled.hpp"
#include "xpmc/model/expand.hpp"
#include "xpmc/model/load.hpp"
#include "xpmc/model/runnable.hpp"
#include "xpmc/model/step.hpp"
#include "xpmc/model/summary.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::testing {

/// A model read, expanded and compiled; the parts point into each other.
using CompiledFile = model::Runnable;

/// Loads Lulu text as `xpmc export promela` does; wildcards range over
/// robots 0 and 1 (own id 0, flavour every-id). Returns nothing, with the
/// diagnostics in `error`, when the text is not a runnable model.
inline std::unique_ptr<CompiledFile> compile_text(const std::string& name, std::string text, std::string& error) {
  model::RunnableOptions options;
  options.expansion = model::ExpandOptions{2, 0, model::WildcardFlavour::every_id};
  auto loaded = model::load_runnable(std::make_unique<model::SourceFile>(name, std::move(text)), options);
  if (!loaded.ok()) {
    error = loaded.rendered();
    return nullptr;
  }
  return std::move(loaded.runnable);
}

/// What a breadth-first search with model::Stepper (mode lulu) finds.
struct Reference {
  std::size_t states = 0;  // distinct configurations reached, error-marked ones included
  bool over_cap = false;   // stopped at the cap: the count is a lower bound
  bool any_error = false;  // some reachable configuration is error-marked
  bool any_halted = false; // some reachable configuration has no successor and is not an error
  std::set<std::vector<std::uint32_t>> configurations;  // their words
};

/// The reference state count, written as plainly as possible: a set of
/// configuration words and a queue, stopping once more than `cap` are known.
inline Reference explore(const model::CompiledModel& m, std::size_t cap) {
  Reference r;
  model::Stepper stepper(m, model::Mode::lulu);
  std::set<std::vector<std::uint32_t>> seen{m.initial().words};
  std::deque<model::Configuration> queue{m.initial()};
  while (!queue.empty()) {
    if (seen.size() > cap) {
      r.over_cap = true;
      break;
    }
    const model::Configuration c = std::move(queue.front());
    queue.pop_front();
    const model::StepStatus status = stepper.enumerate(c);
    if (status == model::StepStatus::error) {
      r.any_error = true;
      continue;
    }
    if (status == model::StepStatus::halted) {
      r.any_halted = true;
      continue;
    }
    for (const auto& s : stepper.successors()) {
      std::vector<std::uint32_t> words(s.words.begin(), s.words.end());
      if (seen.insert(words).second) queue.push_back(model::Configuration{std::move(words)});
    }
  }
  r.states = seen.size();
  r.configurations = std::move(seen);
  return r;
}

/// A program on PATH, or nothing.
inline std::optional<std::filesystem::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && std::filesystem::is_regular_file(candidate)) return candidate;
  }
  return std::nullopt;
}

/// True when the environment says this is a CI run (CI=true, as CI
/// services set it), where a missing tool must fail the test.
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  if (ci == nullptr) return false;
  const std::string v = ci;
  return !v.empty() && v != "0" && v != "false";
}

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// What pan said about one model.
struct PanRun {
  std::string failure;              // set when spin, cc or pan could not run
  std::uint64_t stored = 0;         // "N states, stored"
  bool assertion_violated = false;  // some "assertion violated" (no_error fails)
  bool invalid_end_state = false;   // some "invalid end state" (deadlock_free fails)
  std::string output;               // pan's whole output
  std::set<std::string> printed;    // the `xpmc-state ...` lines (a -DPRINTF build of a print_states export)
};

/// A fresh directory for one SPIN run, removed when it goes out of scope
/// unless keep() was called (to look at a failure).
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("xpmc_spin_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
    keep_ = std::getenv("XPMC_KEEP_TEST_DIRS") != nullptr;  // for looking at what a test built
  }
  ~TempDir() {
    if (!keep_) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  void keep() { keep_ = true; }

 private:
  std::filesystem::path path_;
  bool keep_ = false;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Generates pan from model.pml in `dir` (spin -a) once; see run_pan.
inline std::string spin_generate(const std::filesystem::path& spin, const std::filesystem::path& dir,
                                 const std::string& promela) {
  std::ofstream(dir / "model.pml") << promela;
  const std::string cmd =
      "cd " + shell_quote(dir.string()) + " && " + shell_quote(spin.string()) + " -a model.pml > spin.log 2>&1";
  if (std::system(cmd.c_str()) != 0) return "spin -a failed:\n" + read_file(dir / "spin.log");
  return {};
}

/// Compiles pan.c in `dir` with `cc <flags>` (e.g. -O2 -DSAFETY
/// -DCOLLAPSE) and runs it over the whole state space: -c0 goes on past
/// every error, -m is raised until the search depth suffices, -w sizes the
/// hash table (which with full state storage changes no count).
inline PanRun run_pan(const std::filesystem::path& cc, const std::filesystem::path& dir, const std::string& flags,
                      std::size_t expected_states) {
  PanRun run;
  const std::string exe = "pan" + std::regex_replace(flags, std::regex("[^A-Za-z0-9]"), "_");
  const std::string q = shell_quote(dir.string());
  const std::string compile = "cd " + q + " && " + shell_quote(cc.string()) + " " + flags + " -o " + exe +
                              " pan.c > " + exe + ".cc.log 2>&1";
  if (std::system(compile.c_str()) != 0) {
    run.failure = "cc failed:\n" + read_file(dir / (exe + ".cc.log"));
    return run;
  }
  int w = 16;
  while (w < 24 && (std::size_t{1} << w) < 2 * expected_states) ++w;
  for (std::uint64_t depth = 100000;; depth *= 10) {
    const std::string cmd = "cd " + q + " && ./" + exe + " -c0 -w" + std::to_string(w) + " -m" +
                            std::to_string(depth) + " > " + exe + ".out 2>&1";
    const int rc = std::system(cmd.c_str());
    run.output = read_file(dir / (exe + ".out"));
    if (run.output.find("max search depth too small") != std::string::npos && depth < 100000000) continue;
    std::smatch match;
    if (!std::regex_search(run.output, match, std::regex(R"((\d+) states, stored)"))) {
      run.failure = "pan printed no state count (exit status " + std::to_string(rc) + "):\n" + run.output;
      return run;
    }
    run.stored = std::stoull(match[1].str());
    // pan prints an error again only when its text differs from the last
    // one, so the presence of each kind is what counts, not the number.
    run.assertion_violated = std::regex_search(run.output, std::regex(R"(pan:\d+: assertion violated)"));
    run.invalid_end_state = std::regex_search(run.output, std::regex(R"(pan:\d+: invalid end state)"));
    std::istringstream lines(run.output);
    for (std::string l; std::getline(lines, l);) {
      if (l.rfind("xpmc-state", 0) == 0) run.printed.insert(l);
    }
    if (run.output.find("max search depth too small") != std::string::npos) {
      run.failure = "pan's search depth stayed too small at -m" + std::to_string(depth);
    }
    return run;
  }
}

}  // namespace xpmc::testing
