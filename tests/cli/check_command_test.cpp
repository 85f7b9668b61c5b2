// `xpmc check` through its library entry point: exit codes, the summary,
// --print, --strict and the JSON document.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "check_command.hpp"
#include "corpus.hpp"
#include "exit_codes.hpp"

namespace {

using xpmc::cli::CheckOptions;
using xpmc::cli::run_check;

struct CheckRun {
  int code;
  std::string out, err;
};

CheckRun check(CheckOptions options) {
  std::ostringstream out, err;
  const int code = run_check(options, out, err);
  return {code, out.str(), err.str()};
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("xpmc_cli_test_" + name);
  std::ofstream(path) << text;
  return path;
}

const std::string kExample = (xpmc::testing::source_dir() / "examples" / "light_follower.lulu").string();

TEST(CheckCommand, SummarisesTheBundledExample) {
  const CheckRun r = check({.file = kExample});
  EXPECT_EQ(r.code, xpmc::cli::kExitHolds);
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("P swarm 'pswarm' with 1 colony; 0 errors, 0 warnings"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("colony pi_light: capacity n = 3, 4 agents, 16 programs, alphabet of 12 objects"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("light_sensor  {e, e, e}         3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wildcards: none"), std::string::npos) << r.out;
}

TEST(CheckCommand, PrintGivesCanonicalLuluThatChecksAgain) {
  const CheckRun r = check({.file = kExample, .print = true});
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("pswarm = {\n    C = {pi_light};\n", 0), 0u) << r.out;
  const auto again = write_temp("printed.lulu", r.out);
  const CheckRun r2 = check({.file = again.string(), .strict = true, .print = true});
  EXPECT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(r2.out, r.out);
}

TEST(CheckCommand, ErrorsGoToStderrWithLocationAndExit2) {
  const auto path = write_temp("bad.lulu", "pi = {\n    n = 2\n    B = {x};\n}\n");
  const CheckRun r = check({.file = path.string()});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(path.string() + ":2:10: error: expected ';' after the value of 'n', found name 'B'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 error, 0 warnings"), std::string::npos) << r.err;
}

TEST(CheckCommand, StrictTurnsLeniencyIntoErrors) {
  const auto path = write_temp(
      "lenient.lulu", "pi = {\n A = {a b};\n e = e;\n f = f;\n n = 1;\n B = {x};\n x = ({e}; < e->a > < a->e >);\n}\n");
  const CheckRun lenient = check({.file = path.string()});
  EXPECT_EQ(lenient.code, 0) << lenient.err;
  EXPECT_NE(lenient.err.find("warning: missing ',' before 'b'"), std::string::npos) << lenient.err;
  EXPECT_NE(lenient.err.find("[lenient-program-comma]"), std::string::npos) << lenient.err;
  const CheckRun strict = check({.file = path.string(), .strict = true});
  EXPECT_EQ(strict.code, xpmc::cli::kExitBadInput);
  EXPECT_NE(strict.err.find("error: missing ',' before 'b'"), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("2 errors, 0 warnings"), std::string::npos) << strict.err;
}

TEST(CheckCommand, JsonDocumentDescribesModelAndDiagnostics) {
  const auto path = write_temp(
      "json.lulu", "pswarm = {\n C = {p};\n p = {\n A = {a, b_*};\n e = e;\n f = f;\n n = 1;\n B = {x};\n"
                   " x = ({e}; < e->a >, < a<=>b_%id >);\n };\n}\n");
  const CheckRun r = check({.file = path.string(), .json = true});
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["model"]["kind"], "swarm");
  EXPECT_EQ(j["model"]["colonies"][0]["name"], "p");
  EXPECT_EQ(j["model"]["colonies"][0]["capacity"], 1);
  EXPECT_EQ(j["model"]["colonies"][0]["agents"][0]["programs"], 2);
  EXPECT_EQ(j["model"]["colonies"][0]["rules"]["exteroceptive"], 1);
  EXPECT_EQ(j["model"]["wildcards"], nlohmann::json::array({"*", "%id"}));
  // b_%id can never be in global_env: an impossible-program warning, located.
  ASSERT_EQ(j["warnings"], 1);
  EXPECT_EQ(j["diagnostics"][0]["code"], "impossible-program");
  EXPECT_EQ(j["diagnostics"][0]["location"]["line"], 9);
}

TEST(CheckCommand, JsonReportsErrorsWithExit2) {
  const auto path = write_temp("json_bad.lulu", "pi = { n = 1; }\n");
  const CheckRun r = check({.file = path.string(), .json = true});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "error");
  EXPECT_EQ(j["errors"], 1);    // B missing
  EXPECT_EQ(j["warnings"], 3);  // e and f defaulted, no alphabet
  bool found = false;
  for (const auto& d : j["diagnostics"]) {
    EXPECT_TRUE(d.contains("location"));
    found = found || (d["severity"] == "error" && d["code"] == "missing-key");
  }
  EXPECT_TRUE(found) << r.out;
}

TEST(CheckCommand, UnreadableFileIsBadInput) {
  const CheckRun r = check({.file = "/nonexistent/dir/x.lulu"});
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_NE(r.err.find("cannot read '/nonexistent/dir/x.lulu'"), std::string::npos) << r.err;
  const CheckRun d = check({.file = std::filesystem::temp_directory_path().string()});
  EXPECT_EQ(d.code, xpmc::cli::kExitBadInput);
  EXPECT_NE(d.err.find("is a directory"), std::string::npos) << d.err;
  // An endless input is cut off at the size limit, not read until memory runs out.
  const CheckRun z = check({.file = "/dev/zero"});
  EXPECT_EQ(z.code, xpmc::cli::kExitBadInput);
  EXPECT_NE(z.err.find("larger than the 64 MiB limit"), std::string::npos) << z.err;
}

}  // namespace
