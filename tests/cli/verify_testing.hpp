// What the tests of `xpmc verify` share: running verify and a replay
// through the library entry points, and files in a fresh temporary folder.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "simulate_command.hpp"
#include "verify_command.hpp"

namespace xpmc::testing {

struct Outcome {
  int code;
  std::string out, err;
};

inline Outcome verify(cli::VerifyOptions options) {
  options.no_progress = true;
  std::ostringstream out, err;
  const int code = cli::run_verify(options, out, err);
  return {code, out.str(), err.str()};
}

inline Outcome replay(const std::string& model, const std::string& trace) {
  cli::SimulateOptions o;
  o.file = model;
  o.replay = trace;
  std::ostringstream out, err;
  const int code = cli::run_simulate(o, out, err);
  return {code, out.str(), err.str()};
}

/// An empty folder of its own for one test (`name` must be unique).
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("xpmc_verify_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace xpmc::testing
