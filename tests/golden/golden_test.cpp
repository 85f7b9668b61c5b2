// Golden diagnostics tests, Bitwuzla style: every input has a `.expect` file
// beside it holding exactly what loading it prints, followed by the exit code
// `xpmc check` would give (`exit: 0` or `exit: 2`).
//
//  - tests/golden/diagnostics/NAME.lulu: small malformed inputs, one problem
//    each, named for it; compared with diagnostics/NAME.expect. A first line
//    `# xpmc-options: --strict` loads the input with LoadOptions::strict.
//  - every corpus file FILE.lulu: compared with tests/golden/corpus/FILE.expect,
//    which records the leniency and other warnings it produces; every corpus
//    file must load with exit 0.
//
// With XPMC_UPDATE_GOLDEN=1 in the environment the tests write the .expect
// files instead of comparing them, and pass: regenerate, then read the diff.

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "xpmc/model/load.hpp"

namespace {

namespace fs = std::filesystem;
using xpmc::testing::read_text;

constexpr std::size_t kMinDiagnosticInputs = 30;
constexpr std::string_view kOptionsPrefix = "# xpmc-options:";

fs::path golden_dir() { return xpmc::testing::tests_dir(); }
fs::path diagnostics_dir() { return golden_dir() / "diagnostics"; }
fs::path corpus_expect_dir() { return golden_dir() / "corpus"; }

bool updating() {
  const char* v = std::getenv("XPMC_UPDATE_GOLDEN");
  return v != nullptr && std::string_view(v) == "1";
}

struct GoldenCase {
  std::string test_name;     // a valid GoogleTest name, from the file name
  std::string display_name;  // the name diagnostics print: "diagnostics/x.lulu", "corpus/x.lulu"
  fs::path input;
  fs::path expect;
  bool corpus = false;
};

// gtest's PrintTo, so a failing case names its file rather than dumping bytes.
[[maybe_unused]] void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.display_name; }

std::string test_name_of(const fs::path& file) {
  std::string name = file.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

std::vector<fs::path> files_with_extension(const fs::path& dir, std::string_view extension) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<GoldenCase> diagnostic_cases() {
  std::vector<GoldenCase> cases;
  for (const auto& input : files_with_extension(diagnostics_dir(), ".lulu")) {
    fs::path expect = input;
    expect.replace_extension(".expect");
    cases.push_back(GoldenCase{test_name_of(input), "diagnostics/" + input.filename().string(), input, expect, false});
  }
  return cases;
}

std::vector<GoldenCase> corpus_cases() {
  std::vector<GoldenCase> cases;
  for (const auto& input : xpmc::testing::corpus_files()) {
    cases.push_back(GoldenCase{test_name_of(input), "corpus/" + input.filename().string(), input,
                               corpus_expect_dir() / (input.stem().string() + ".expect"), true});
  }
  return cases;
}

// Reads the options line `# xpmc-options: --strict` when it is the first line.
xpmc::model::LoadOptions options_of(const std::string& text, const std::string& display_name) {
  xpmc::model::LoadOptions options;
  const std::string_view first_line = std::string_view(text).substr(0, text.find('\n'));
  if (!first_line.starts_with(kOptionsPrefix)) return options;
  std::istringstream words{std::string(first_line.substr(kOptionsPrefix.size()))};
  for (std::string word; words >> word;) {
    if (word == "--strict") {
      options.strict = true;
    } else {
      ADD_FAILURE() << display_name << ": unknown option '" << word << "' in its '" << kOptionsPrefix << "' line";
    }
  }
  return options;
}

struct Outcome {
  std::string text;  // the rendered diagnostics, then "exit: N"
  bool ok = false;
};

Outcome run(const GoldenCase& c) {
  xpmc::model::SourceFile file(c.display_name, read_text(c.input));
  const auto options = options_of(file.text(), c.display_name);
  const auto result = xpmc::model::load(file, options);
  Outcome outcome;
  outcome.ok = result.ok();
  outcome.text = xpmc::model::render(result.diagnostics, file);
  outcome.text += result.ok() ? "exit: 0\n" : "exit: 2\n";
  return outcome;
}

class GoldenTest : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenTest, MatchesExpectFile) {
  const GoldenCase& c = GetParam();
  if (c.corpus) XPMC_REQUIRE_CORPUS();
  const Outcome outcome = run(c);
  if (c.corpus) {
    EXPECT_TRUE(outcome.ok) << c.display_name << " is a Lulu corpus file and must load (exit 0):\n" << outcome.text;
  }
  if (updating()) {
    std::error_code ec;
    fs::create_directories(c.expect.parent_path(), ec);
    std::ofstream out(c.expect, std::ios::binary | std::ios::trunc);
    out << outcome.text;
    out.close();
    ASSERT_TRUE(out) << "cannot write " << c.expect;
    return;
  }
  ASSERT_TRUE(fs::exists(c.expect)) << c.expect << " is missing; generate it with XPMC_UPDATE_GOLDEN=1, then read it. "
                                    << "Loading " << c.display_name << " gives:\n"
                                    << outcome.text;
  EXPECT_EQ(read_text(c.expect), outcome.text)
      << "the diagnostics of " << c.display_name << " differ from " << c.expect
      << " (if the change is intended, regenerate with XPMC_UPDATE_GOLDEN=1 and read the diff)";
}

std::string name_of(const ::testing::TestParamInfo<GoldenCase>& info) { return info.param.test_name; }

INSTANTIATE_TEST_SUITE_P(Diagnostics, GoldenTest, ::testing::ValuesIn(diagnostic_cases()), name_of);
INSTANTIATE_TEST_SUITE_P(Corpus, GoldenTest, ::testing::ValuesIn(corpus_cases()), name_of);

TEST(GoldenInventory, EnoughDiagnosticInputs) {
  EXPECT_GE(diagnostic_cases().size(), kMinDiagnosticInputs)
      << "tests/golden/diagnostics/ should hold at least " << kMinDiagnosticInputs << " inputs";
}

TEST(GoldenInventory, CorpusIsPresent) {
  XPMC_REQUIRE_CORPUS();
  EXPECT_FALSE(corpus_cases().empty());
}

TEST(GoldenInventory, NoStaleDiagnosticExpectations) {
  for (const auto& expect : files_with_extension(diagnostics_dir(), ".expect")) {
    fs::path input = expect;
    input.replace_extension(".lulu");
    EXPECT_TRUE(fs::exists(input)) << expect << " is stale: there is no " << input.filename() << " beside it";
  }
}

TEST(GoldenInventory, NoStaleCorpusExpectations) {
  XPMC_REQUIRE_CORPUS();
  for (const auto& expect : files_with_extension(corpus_expect_dir(), ".expect")) {
    const fs::path input = xpmc::testing::corpus_dir() / (expect.stem().string() + ".lulu");
    EXPECT_TRUE(fs::exists(input)) << expect << " is stale: the corpus has no " << input.filename();
  }
}

}  // namespace
