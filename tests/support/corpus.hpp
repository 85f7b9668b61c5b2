// Locating the Lulu corpus and the project's test files from a test.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace xpmc::testing {

inline std::filesystem::path corpus_dir() { return XPMC_CORPUS_DIR; }
inline std::filesystem::path tests_dir() { return XPMC_TESTS_DIR; }
inline std::filesystem::path source_dir() { return XPMC_SOURCE_DIR; }

/// Every *.lulu file of the corpus, sorted; empty when the corpus is absent.
inline std::vector<std::filesystem::path> corpus_files() {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(corpus_dir(), ec)) {
    if (entry.path().extension() == ".lulu") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Skips the calling test when the corpus is missing, except under CI.
#define XPMC_REQUIRE_CORPUS()                                                                   \
  do {                                                                                          \
    if (::xpmc::testing::corpus_files().empty()) {                                              \
      if (std::getenv("CI") != nullptr) FAIL() << "Lulu corpus missing at " << XPMC_CORPUS_DIR; \
      GTEST_SKIP() << "Lulu corpus not found at " << XPMC_CORPUS_DIR;                           \
    }                                                                                           \
  } while (0)

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace xpmc::testing
