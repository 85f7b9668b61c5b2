// Replays every input the fuzzer ever found interesting enough to keep
// (tests/fuzz/regressions/) and the whole Lulu corpus through the fuzz
// oracle, so a fixed crash stays fixed in every build, sanitizers on in CI.
#include <filesystem>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "fuzz_oracle.hpp"
#include "reader_oracle.hpp"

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

// The readers' fuzzers (reader_fuzzer.cpp): what they kept
// (regressions/<reader>/) and the project's own files of each kind pass the
// reader oracle.
TEST(FuzzReplay, ReaderRegressionsAndSeedsPassTheOracle) {
  using xpmc::testing::Reader;
  namespace fs = std::filesystem;
  const fs::path source = XPMC_SOURCE_DIR;
  struct Kind {
    Reader reader;
    std::vector<fs::path> seeds;
  };
  auto files = [](const fs::path& dir, const std::string& ext) {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
    }
    return out;
  };
  const std::vector<Kind> kinds = {
      {Reader::props, files(source / "examples", ".props")},
      {Reader::scenario, files(source / "examples" / "scenarios", ".toml")},
      {Reader::profile, files(source / "tests" / "mutation" / "seeds", ".toml")},
      {Reader::fsm, files(source / "examples" / "fsm", ".toml")},
      {Reader::report_spec, {source / "examples" / "segregation.report.toml"}},
      {Reader::trace, {}},
  };
  std::size_t count = 0;
  for (const auto& k : kinds) {
    auto inputs = k.seeds;
    for (const auto& ext : {".toml", ".props", ".json", ".txt"}) {
      for (auto& p : files(xpmc::testing::tests_dir() / "regressions" / xpmc::testing::reader_name(k.reader), ext)) {
        inputs.push_back(p);
      }
    }
    for (const auto& path : inputs) {
      ++count;
      EXPECT_EQ(xpmc::testing::check_reader_input(k.reader, read_text(path)), "")
          << xpmc::testing::reader_name(k.reader) << ": " << path;
    }
  }
  EXPECT_GT(count, 15u);
}

}  // namespace
