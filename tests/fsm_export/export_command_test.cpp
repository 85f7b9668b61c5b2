// `xpmc export promela` through its library entry points: the text on
// stdout or in a file, the options, wildcard expansion, and exit code 2 with
// a diagnostic on bad input or a model the export refuses.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"

namespace {

using xpmc::cli::ExportOptions;
using xpmc::cli::ExportPromelaOptions;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome run(const ExportPromelaOptions& options) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_export_promela(options, out, err);
  return {code, out.str(), err.str()};
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("xpmc_export_test_" + name);
  std::ofstream(path) << text;
  return path;
}

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

const char* const kColony =
    "pi = {\n"
    "    A = {a};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {a};\n"
    "    B = {g};\n"
    "    g = ({e}; < e<->a >, < a<->e >);\n"
    "}\n";

const char* const kWildcards =
    "pi = {\n"
    "    A = {m_*};\n"
    "    e = e;\n"
    "    f = f;\n"
    "    n = 1;\n"
    "    env = {m_*};\n"
    "    B = {g};\n"
    "    g = ({e}; < e<->m_* >, < m_%id<->e >);\n"
    "}\n";

TEST(ExportCommand, PromelaOnStdout) {
  const auto file = write_temp("colony.lulu", kColony);
  const Outcome r = run({.file = file.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "Promela model of the P colony 'pi' of " + file.string())) << r.out;
  EXPECT_TRUE(contains(r.out, "active proctype lulu()")) << r.out;
  EXPECT_TRUE(contains(r.out, "assert(status != ERROR);")) << r.out;
  EXPECT_FALSE(contains(r.out, "end:")) << r.out;
  EXPECT_FALSE(contains(r.out, "printf(")) << r.out;
}

TEST(ExportCommand, PromelaToAFileWithOptions) {
  const auto file = write_temp("colony2.lulu", kColony);
  const auto out_path = std::filesystem::temp_directory_path() / "xpmc_export_test_colony2.pml";
  std::filesystem::remove(out_path);
  const Outcome r = run({.file = file.string(), .output = out_path.string(), .no_assert = true, .end_label = true,
                         .print_states = true});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "wrote " + out_path.string())) << r.out;
  const std::string text = xpmc::testing::read_text(out_path);
  EXPECT_TRUE(contains(text, "active proctype lulu()")) << text;
  EXPECT_FALSE(contains(text, "assert(")) << text;
  EXPECT_TRUE(contains(text, "end:\n  do")) << text;
  EXPECT_TRUE(contains(text, "printf(\"xpmc-state\");")) << text;
}

TEST(ExportCommand, WildcardsNeedRobots) {
  const auto file = write_temp("wild.lulu", kWildcards);
  const Outcome missing = run({.file = file.string()});
  EXPECT_EQ(missing.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(missing.err, "--robots")) << missing.err;
  EXPECT_TRUE(missing.out.empty()) << missing.out;
  ExportPromelaOptions options{.file = file.string()};
  options.expansion = {.robots = 2, .id = 1, .wildcards = "every-id", .robots_given = true};
  const Outcome ok = run(options);
  EXPECT_EQ(ok.code, xpmc::cli::kExitHolds) << ok.err;
  EXPECT_TRUE(contains(ok.out, "Wildcards expanded every-id over robots 0..1 (own id 1).")) << ok.out;
  EXPECT_TRUE(contains(ok.out, "byte env0_m_0 = 1;")) << ok.out;
  EXPECT_TRUE(contains(ok.out, "byte env0_m_1 = 1;")) << ok.out;
  EXPECT_TRUE(contains(ok.out, "< m_1<->e >")) << ok.out;
}

TEST(ExportCommand, BadInputExits2) {
  const Outcome absent = run({.file = "/nonexistent/file.lulu"});
  EXPECT_EQ(absent.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(absent.err, "xpmc: error:")) << absent.err;

  const auto invalid = write_temp("invalid.lulu", "pi = { n = 1; B = {g}; g = ({e}; < e->a, e->a >); }\n");
  const Outcome bad = run({.file = invalid.string()});
  EXPECT_EQ(bad.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(bad.err, "error")) << bad.err;
  EXPECT_TRUE(bad.out.empty()) << bad.out;

  const auto file = write_temp("colony3.lulu", kColony);
  const Outcome unwritable = run({.file = file.string(), .output = "/nonexistent/dir/model.pml"});
  EXPECT_EQ(unwritable.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(unwritable.err, "cannot write '/nonexistent/dir/model.pml'")) << unwritable.err;
}

// A program whose checking rules could select in 2^13 ways is refused with
// the reason, not written.
TEST(ExportCommand, RefusedModelExits2) {
  std::string objects, rules;
  for (int i = 0; i < 13; ++i) {
    objects += i ? ", e" : "e";
    rules += i ? ", e<->x / e->e" : "e<->x / e->e";
  }
  const auto file = write_temp("refused.lulu", "pi = {\n    A = {x};\n    e = e;\n    f = f;\n    n = 13;\n    env = {x};\n"
                                               "    B = {g};\n    g = ({" + objects + "}; < " + rules + " >);\n}\n");
  const Outcome r = run({.file = file.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "cannot be exported to Promela: program 1 of agent 'g'")) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(ExportCommand, CommandLine) {
  CLI::App app;
  ExportOptions options;
  add_export_command(app, options);
  app.parse("export promela in.lulu -o out.pml --end-label --robots 3 --id 1", false);
  EXPECT_EQ(options.format, "promela");
  EXPECT_EQ(options.promela.file, "in.lulu");
  EXPECT_EQ(options.promela.output, "out.pml");
  EXPECT_TRUE(options.promela.end_label);
  EXPECT_FALSE(options.promela.no_assert);
  EXPECT_EQ(options.promela.expansion.robots, 3u);
  EXPECT_TRUE(options.promela.expansion.robots_given);
  EXPECT_EQ(options.promela.expansion.id, 1u);
  EXPECT_EQ(xpmc::cli::run_export(ExportOptions{.format = "firmware", .promela = {}}, std::cout, std::cerr),
            xpmc::cli::kExitBadInput);
}

}  // namespace
