// Replays every input the fuzzer ever found interesting enough to keep
// (tests/fuzz/regressions/) and the whole Lulu corpus through the fuzz
// oracle, so a fixed crash stays fixed in every build, sanitizers on in CI.
#include <filesystem>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "fuzz_oracle.hpp"

namespace {

using xpmc::testing::read_text;

TEST(FuzzReplay, RegressionInputsPassTheOracle) {
  const auto dir = xpmc::testing::tests_dir() / "regressions";
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
    ++count;
    EXPECT_EQ(xpmc::testing::check_parser_input(read_text(entry.path())), "") << entry.path();
  }
  EXPECT_GT(count, 0u) << "no regression inputs in " << dir;
}

TEST(FuzzReplay, CorpusPassesTheOracle) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& path : xpmc::testing::corpus_files()) {
    EXPECT_EQ(xpmc::testing::check_parser_input(read_text(path)), "") << path;
  }
}

}  // namespace
