// Running the xpmc binary itself from a test (XPMC_BINARY): its exit code,
// stdout and stderr, and the resources it used (wait4), for what only the
// whole process shows: a write to stdout that fails, the process's heap
// under --max-memory.
#pragma once

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace xpmc::testing {

struct BinaryRun {
  int code;  // the exit code, or 128 + the signal that ended it
  std::string out, err;
  long max_rss_kib = 0;  // ru_maxrss of the process
};

inline std::string file_text(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs the binary with stdout into `stdout_path` (nothing: a file read back).
inline BinaryRun xpmc_binary(const std::vector<std::string>& args, const std::string& stdout_path = "") {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path();
  static int count = 0;
  const std::string tag = fmt::format("xpmc_binary_run_{}_{}", ::getpid(), ++count);
  const fs::path out = stdout_path.empty() ? dir / (tag + ".out") : fs::path(stdout_path);
  const fs::path err = dir / (tag + ".err");
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(127);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(XPMC_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(XPMC_BINARY, argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  BinaryRun r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), "", file_text(err),
              usage.ru_maxrss};
  if (stdout_path.empty()) r.out = file_text(out);
  fs::remove(err);
  if (stdout_path.empty()) fs::remove(out);
  return r;
}

}  // namespace xpmc::testing
