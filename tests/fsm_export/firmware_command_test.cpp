// `xpmc export firmware` through its library entry point: it verifies
// first and refuses (exit 1, nothing written) when a property is violated,
// writes the stamped files when every property holds, writes them stamped
// UNVERIFIED with --unverified (the exit code still says what was found),
// and needs --props or --unverified.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"

namespace {

namespace fs = std::filesystem;
using xpmc::cli::ExportFirmwareOptions;
using xpmc::testing::source_dir;

struct Outcome {
  int code;
  std::string out, err;
};

Outcome run(const ExportFirmwareOptions& options) {
  std::ostringstream out, err;
  const int code = xpmc::cli::run_export_firmware(options, out, err);
  return {code, out.str(), err.str()};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("xpmc_firmware_test_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

ExportFirmwareOptions light_follower(const fs::path& dir) {
  ExportFirmwareOptions o;
  o.file = (source_dir() / "examples" / "light_follower.lulu").string();
  o.output = dir.string();
  return o;
}

TEST(ExportFirmware, WritesTheStampedFilesWhenEveryPropertyHolds) {
  const fs::path dir = fresh_dir("holds");
  ExportFirmwareOptions o;
  o.file = (source_dir() / "examples" / "segregation.lulu").string();
  o.property_files = {(source_dir() / "examples" / "segregation.firmware.props").string()};
  o.output = dir.string();
  const Outcome r = run(o);
  ASSERT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "verified: all 20 properties hold")) << r.out;
  for (const char* f : {"xpmc_model.h", "xpmc_model.c", "xpmc_runtime.h", "xpmc_runtime.c", "xpmc_kilobot.c",
                        "kilolib/kilolib.h", "Makefile"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const std::string h = read(dir / "xpmc_model.h");
  EXPECT_TRUE(contains(h, " * verified: all 20 properties hold")) << h.substr(0, 800);
  // issue 20, item 17: each verdict with its run (a scenario's hold only under it)
  EXPECT_TRUE(contains(h, " *   firmware_counts_fit: holds (robot, free inputs)\n")) << h.substr(0, 1600);
  EXPECT_TRUE(contains(h, " *   no_conflict: holds (robot, free inputs)\n"));
  EXPECT_TRUE(contains(h, " *   red_only_stays_red: holds (robot, scenario "));
  EXPECT_TRUE(contains(h, "scenarios/only_red.toml)\n"));
  for (const char* f : {"xpmc_size_probe.c"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(contains(read(dir / "Makefile"), "\nsize: xpmc_probe.elf xpmc_empty.elf\n"));
  EXPECT_TRUE(contains(h, "#define XPMC_VERIFIED            1u"));
  EXPECT_TRUE(contains(h, "#define XPMC_OBJ_END 14u")) << h;
  EXPECT_TRUE(contains(h, "#define XPMC_AGENT_led_rgb 2u")) << h;
  const std::string c = read(dir / "xpmc_model.c");
  EXPECT_TRUE(contains(c, "const xpmc_stamp_t xpmc_stamp XPMC_FLASH"));
  EXPECT_TRUE(contains(c, "1, 20, 20, 0, 0"));  // verified, properties, holds, violated, inconclusive
  EXPECT_FALSE(fs::exists(dir / "xpmc_model.c.partial"));
}

TEST(ExportFirmware, RefusesWhenAPropertyIsViolated) {
  const fs::path dir = fresh_dir("refused");
  ExportFirmwareOptions o = light_follower(dir);
  o.property_files = {(source_dir() / "examples" / "light_follower.props").string()};
  const Outcome r = run(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated);
  EXPECT_TRUE(contains(r.err, "not exported")) << r.err;
  EXPECT_TRUE(contains(r.err, "leds_off: violated (robot, free inputs)")) << r.err;
  EXPECT_TRUE(contains(r.err, "--unverified")) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

// Issue 20, item 16: a refused export shows what verify found (the run, the
// verdict and the counterexample, as verify prints them), and --json writes
// the refusal document with verify's whole document in it.
TEST(Hardening, Item16_ARefusedExportShowsTheVerificationAndItsJson) {
  const fs::path dir = fresh_dir("refused16");
  ExportFirmwareOptions o = light_follower(dir);
  o.property_files = {(source_dir() / "examples" / "light_follower.props").string()};
  const Outcome r = run(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated);
  EXPECT_TRUE(contains(r.err, "not exported")) << r.err;
  EXPECT_TRUE(contains(r.out, "VIOLATED      leds_off")) << r.out;
  EXPECT_TRUE(contains(r.out, "explored ")) << r.out;
  EXPECT_TRUE(contains(r.out, "      tick 1:")) << r.out;  // the counterexample, tick by tick
  EXPECT_TRUE(contains(r.out, "violated: ")) << r.out;
  EXPECT_FALSE(fs::exists(dir));
  o.json = true;
  const Outcome j = run(o);
  EXPECT_EQ(j.code, xpmc::cli::kExitViolated);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc.at("format"), "xpmc-firmware");
  EXPECT_FALSE(doc.at("exported").get<bool>());
  EXPECT_FALSE(doc.at("verified").get<bool>());
  EXPECT_EQ(doc.at("result"), "violated");
  EXPECT_TRUE(doc.at("files").empty());
  EXPECT_EQ(doc.at("verification").at("format"), "xpmc-verify");
  bool found = false;
  for (const auto& p : doc.at("verification").at("properties")) {
    if (p.at("name") == "leds_off") {
      found = true;
      EXPECT_EQ(p.at("verdict"), "violated");
      EXPECT_FALSE(p.at("evidence").empty());
    }
  }
  EXPECT_TRUE(found) << j.out.substr(0, 2000);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(ExportFirmware, UnverifiedExportsAndSaysSo) {
  const fs::path dir = fresh_dir("unverified");
  ExportFirmwareOptions o = light_follower(dir);
  o.property_files = {(source_dir() / "examples" / "light_follower.props").string()};
  o.unverified = true;
  o.json = true;
  const Outcome r = run(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitViolated);  // written, and the exit code still says what verify found
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["format"], "xpmc-firmware");
  EXPECT_EQ(doc["verified"], false);
  EXPECT_EQ(doc["result"], "violated");
  EXPECT_EQ(doc["model_hash"].get<std::string>().size(), 16u);
  const std::string h = read(dir / "xpmc_model.h");
  EXPECT_TRUE(contains(h, "UNVERIFIED: exported with --unverified (5 hold, 2 violated, 0 inconclusive)")) << h;
  EXPECT_TRUE(contains(h, "#define XPMC_VERIFIED            0u"));
}

TEST(ExportFirmware, NeedsPropertiesOrUnverified) {
  const fs::path dir = fresh_dir("no_props");
  const Outcome r = run(light_follower(dir));
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "--props")) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(ExportFirmware, RefusesAnFsmAndAMissingFile) {
  ExportFirmwareOptions o = light_follower(fresh_dir("fsm"));
  o.file = "fsm:segregation";
  o.unverified = true;
  Outcome r = run(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "FSM")) << r.err;
  o.file = "/nonexistent/model.lulu";
  r = run(o);
  EXPECT_EQ(r.code, xpmc::cli::kExitBadInput);
}

TEST(ExportFirmware, TheModelHashFollowsTheExpansion) {
  // the same file for two robot ids is two models, with two hashes
  std::string hashes[2];
  for (std::uint32_t id = 0; id < 2; ++id) {
    ExportFirmwareOptions o;
    o.file = (xpmc::testing::corpus_dir() / "lulu_kilobot_c__test_in_out_pcolony_signal.lulu").string();
    o.output = fresh_dir("hash" + std::to_string(id)).string();
    o.unverified = true;
    o.json = true;
    o.expansion.robots = 2;
    o.expansion.id = id;
    o.expansion.robots_given = true;
    const Outcome r = run(o);
    ASSERT_NE(r.code, xpmc::cli::kExitBadInput) << r.err;
    hashes[id] = nlohmann::json::parse(r.out)["model_hash"];
  }
  EXPECT_NE(hashes[0], hashes[1]);
}

}  // namespace

namespace {

// Issue 20, item 11, through the command: a model whose path holds a
// trigraph, quotes, a comment's end, a newline and backslashes is exported;
// the generated C compiles with -std=c99 -trigraphs -Wall -Werror, a small
// main prints the stamp back with the exact path, and the Makefile's
// comment stays one comment line.
TEST(Hardening, Item11_ExportFirmwareOfAModelWithAHostilePath) {
  const fs::path root = fresh_dir("item11");
  const fs::path dir = root / "we?" "?" / "q\"*" / "\nxyzzy\\back\\slash";
  fs::create_directories(dir);
  const fs::path model = dir / "m.lulu";
  fs::copy_file(source_dir() / "examples" / "light_follower.lulu", model);
  ExportFirmwareOptions o = light_follower(root / "fw");
  o.file = model.string();
  o.unverified = true;
  const Outcome r = run(o);
  ASSERT_EQ(r.code, xpmc::cli::kExitHolds) << r.err;
  std::istringstream makefile(read(root / "fw" / "Makefile"));
  for (std::string line; std::getline(makefile, line);) {
    if (contains(line, "xyzzy")) {
      EXPECT_EQ(line.rfind("# Generated by xpmc export firmware from ", 0), 0u) << line;
    }
  }
  if (std::system("cc --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no cc on PATH";
  std::ofstream(root / "fw" / "main.c") << "#include <stdio.h>\n#include \"xpmc_runtime.h\"\n"
                                           "int main(void) { fputs(xpmc_stamp_text, stdout); return 0; }\n";
  const std::string q = "'" + (root / "fw").string() + "'";
  ASSERT_EQ(std::system(("cd " + q + " && cc -std=c99 -trigraphs -Wall -Wextra -Werror -o stamp main.c xpmc_model.c "
                         "xpmc_runtime.c > cc.log 2>&1 && ./stamp > stamp.txt")
                            .c_str()),
            0)
      << read(root / "fw" / "cc.log");
  EXPECT_TRUE(contains(read(root / "fw" / "stamp.txt"), "\nmodel: " + model.string() + " (")) << read(root / "fw" / "stamp.txt");
}

}  // namespace
