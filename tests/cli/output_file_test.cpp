// What xpmc writes (issue 20, "Files", items 7 to 10 and 12): an output is
// written whole or not at all, a directory too, a temporary never follows
// a symbolic link, no output replaces an input, a failed write to stdout is
// an error, and names from the inputs reach a terminal escaped. The faults
// are injected through output_file.hpp's hook at every step of a write; the
// stdout cases run the xpmc binary itself.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <functional>
#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "binary_run.hpp"
#include "corpus.hpp"
#include "exit_codes.hpp"
#include "export_command.hpp"
#include "output_file.hpp"
#include "render_command.hpp"
#include "report_command.hpp"
#include "verify_testing.hpp"

namespace {

namespace fs = std::filesystem;
namespace cli = xpmc::cli;
using xpmc::testing::BinaryRun;
using xpmc::testing::contains;
using xpmc::testing::xpmc_binary;
using xpmc::testing::Outcome;
using xpmc::testing::temp_dir;
using xpmc::testing::write;

std::string example(const std::string& name) { return (xpmc::testing::source_dir() / "examples" / name).string(); }

std::string read(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every file under `dir`, relative name to contents.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[e.path().lexically_relative(dir).generic_string()] = read(e.path());
  }
  return out;
}

// A fresh folder for the tests that write a directory many times over: in
// memory (/dev/shm) where there is one, since every write syncs each file
// and directory and a disk makes that slow. Removed when the test ends.
class Scratch {
 public:
  explicit Scratch(const std::string& name) {
    std::error_code ec;
    const fs::path shm = "/dev/shm";
    if (!fs::is_directory(shm, ec) || ::access(shm.c_str(), W_OK) != 0) {
      dir_ = temp_dir(name);
    } else {
      dir_ = shm / fmt::format("xpmc_output_file_test_{}_{}", name, ::getpid());
      fs::remove_all(dir_, ec);
      fs::create_directories(dir_);
    }
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

// What a write may leave behind: the hidden temporaries beside its output.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".xpmc-") != std::string::npos) out.push_back(e.path().filename().string());
  }
  return out;
}

// The fault hook for one test: counts the steps and fails the one given.
class Faults {
 public:
  Faults() {
    cli::set_output_fault_hook([this](std::string_view step) {
      steps_.emplace_back(step);
      if (const auto it = always_.find(std::string(step)); it != always_.end()) return it->second;
      return steps_.size() == fail_at_ ? error_ : 0;
    });
  }
  ~Faults() { cli::set_output_fault_hook(nullptr); }
  Faults(const Faults&) = delete;
  Faults& operator=(const Faults&) = delete;

  /// The next write fails its `k`-th step (1-based; 0: none) with `error`.
  void fail(std::size_t k, int error = EIO) {
    steps_.clear();
    fail_at_ = k;
    error_ = error;
  }
  /// Every `step` fails with `error` (0: no longer).
  void always(const std::string& step, int error) { always_[step] = error; }
  const std::vector<std::string>& steps() const { return steps_; }
  std::string failed_step() const { return fail_at_ && fail_at_ <= steps_.size() ? steps_[fail_at_ - 1] : ""; }

 private:
  std::vector<std::string> steps_;
  std::size_t fail_at_ = 0;
  int error_ = EIO;
  std::map<std::string, int> always_;
};

Outcome promela(const std::string& file, const std::string& output, bool no_assert = false) {
  cli::ExportPromelaOptions o;
  o.file = file;
  o.output = output;
  o.no_assert = no_assert;
  std::ostringstream out, err;
  const int code = cli::run_export_promela(o, out, err);
  return {code, out.str(), err.str()};
}

Outcome firmware(const std::string& file, const std::string& output) {
  cli::ExportFirmwareOptions o;
  o.file = file;
  o.output = output;
  o.unverified = true;
  std::ostringstream out, err;
  const int code = cli::run_export_firmware(o, out, err);
  return {code, out.str(), err.str()};
}

Outcome report(const std::string& spec, const std::string& output, const std::string& verify_json = "") {
  cli::ReportOptions o;
  o.spec = spec;
  o.output = output;
  o.verify_json = verify_json;
  o.no_date = true;
  std::ostringstream out, err;
  const int code = cli::run_report(o, out, err);
  return {code, out.str(), err.str()};
}

// The steps (1-based) to fail: each kind of step at its first and at its
// last time (the first file's write and the last one's, the first rename
// and the second, ...).
std::vector<std::size_t> first_and_last_of_each(const std::vector<std::string>& steps) {
  std::vector<std::size_t> out;
  for (std::size_t k = 1; k <= steps.size(); ++k) {
    const auto at = steps.begin() + static_cast<std::ptrdiff_t>(k - 1);
    const bool first = std::find(steps.begin(), at, *at) == at;
    const bool last = std::find(at + 1, steps.end(), *at) == steps.end();
    if (first || last) out.push_back(k);
  }
  return out;
}

// A small report spec: the light follower, one property file.
std::string small_spec(const fs::path& dir, const std::string& model, const std::string& props) {
  return write(dir, "spec.toml",
               fmt::format("title = \"small\"\nmodel = \"{}\"\nproperties = [\"{}\"]\n", model, props));
}

// --- item 8: whole or not at all ---------------------------------------------

TEST(Hardening, Item8_AFailedWriteAtAnyStepLeavesTheOldFileAsItWas) {
  const auto dir = temp_dir("item8_file");
  const fs::path path = dir / "out.pml";
  Faults faults;
  write(dir, "out.pml", "the old model\n");
  ASSERT_EQ(cli::write_file(path, "the new model\n"), "");
  const std::size_t steps = faults.steps().size();
  ASSERT_GE(steps, 5u);  // open, write, fsync, close, rename, sync-dir
  for (std::size_t k = 1; k <= steps; ++k) {
    write(dir, "out.pml", "the old model\n");
    faults.fail(k);
    const std::string error = cli::write_file(path, "the new model\n");
    const std::string step = faults.failed_step();
    EXPECT_TRUE(contains(error, "Input/output error")) << step << ": " << error;
    // after the rename only the directory's sync can fail: the new file is in place, and it says so
    EXPECT_EQ(read(path), step == "sync-dir" ? "the new model\n" : "the old model\n") << step;
    EXPECT_EQ(leftovers(dir), std::vector<std::string>{}) << step;
  }
}

TEST(Hardening, Item8_ExportPromelaOnAFullDiskKeepsThePreviousModel) {
  // the reproduction: an injected ENOSPC left the previous .pml at 0 bytes
  const auto dir = temp_dir("item8_enospc");
  const std::string out = (dir / "lf.pml").string();
  ASSERT_EQ(promela(example("light_follower.lulu"), out).code, cli::kExitHolds);
  const std::string before = read(out);
  ASSERT_FALSE(before.empty());
  Faults faults;
  faults.always("write", ENOSPC);
  const Outcome r = promela(example("light_follower.lulu"), out, true);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "cannot write '" + out + "': No space left on device")) << r.err;
  EXPECT_EQ(read(out), before);
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
}

TEST(Hardening, Item8_ADirectoryIsReplacedWholeOrNotAtAll) {
  const std::vector<cli::OutputFile> old_files{{"a.txt", "old a"}, {"sub/b.txt", "old b"}};
  const std::vector<cli::OutputFile> new_files{{"a.txt", "new a"}, {"sub/b.txt", "new b"}, {"c.txt", "new c"}};
  const auto as_map = [](const std::vector<cli::OutputFile>& files) {
    std::map<std::string, std::string> m;
    for (const auto& f : files) m[f.name] = f.bytes;
    return m;
  };
  const auto any = [](std::string_view) { return true; };
  for (const bool exchange : {true, false}) {
    const Scratch scratch(exchange ? "item8_dir_exchange" : "item8_dir_aside");
    const fs::path& dir = scratch.path();
    const fs::path target = dir / "out";
    Faults faults;
    if (!exchange) faults.always("exchange", EINVAL);  // a file system without RENAME_EXCHANGE
    ASSERT_EQ(cli::write_directory(target, old_files, any), "");
    faults.fail(0);
    ASSERT_EQ(cli::write_directory(target, new_files, any), "");
    ASSERT_EQ(tree(target), as_map(new_files));
    for (const std::size_t k : first_and_last_of_each(faults.steps())) {
      faults.fail(0);
      ASSERT_EQ(cli::write_directory(target, old_files, any), "");
      faults.fail(k);
      std::string warning;
      const std::string error = cli::write_directory(target, new_files, any, &warning);
      const std::string step = faults.failed_step();
      const auto now = tree(target);
      if (step == "exchange" && !exchange) continue;  // the fallback's own "exchange" always fails
      if (step == "sync-dir" && contains(error, "wrote")) {  // the parent's sync, after the swap
        EXPECT_EQ(now, as_map(new_files)) << step;
      } else if (step == "remove-old") {  // done; the old one is left beside it, and a warning says where
        EXPECT_EQ(error, "") << step;
        EXPECT_EQ(now, as_map(new_files)) << step;
        EXPECT_TRUE(contains(warning, "is left at")) << warning;
        for (const auto& l : leftovers(dir)) fs::remove_all(dir / l);
      } else {
        EXPECT_FALSE(error.empty()) << step;
        EXPECT_EQ(now, as_map(old_files)) << k << ": " << step << ": " << error;
      }
      EXPECT_EQ(leftovers(dir), std::vector<std::string>{}) << step;
    }
  }
}

TEST(Hardening, Item8_ExportFirmwareNeverMixesTheFilesOfTwoModels) {
  // the issue: an EIO on the second rename left xpmc_model.h of one model
  // beside xpmc_model.c of another; now any failed step leaves the first export whole
  const Scratch scratch("item8_firmware");
  const fs::path& dir = scratch.path();
  const std::string out = (dir / "fw").string();
  ASSERT_EQ(firmware(example("light_follower.lulu"), out).code, cli::kExitHolds);
  const auto first = tree(out);
  ASSERT_TRUE(first.count("xpmc_model.h") && first.count("kilolib/kilolib.h"));
  Faults faults;
  faults.fail(0);
  ASSERT_EQ(firmware(example("segregation.lulu"), out).code, cli::kExitHolds);
  const auto second = tree(out);
  ASSERT_NE(first.at("xpmc_model.c"), second.at("xpmc_model.c"));
  const std::vector<std::size_t> chosen = first_and_last_of_each(faults.steps());
  faults.fail(0);
  ASSERT_EQ(firmware(example("light_follower.lulu"), out).code, cli::kExitHolds);
  for (const std::size_t k : chosen) {
    if (tree(out) != first) {
      faults.fail(0);
      ASSERT_EQ(firmware(example("light_follower.lulu"), out).code, cli::kExitHolds);
    }
    faults.fail(k);
    const Outcome r = firmware(example("segregation.lulu"), out);
    const std::string step = faults.failed_step();
    const auto now = tree(out);
    EXPECT_TRUE(now == first || now == second) << step;
    if (step != "remove-old" && !(step == "sync-dir" && contains(r.err, "wrote"))) {
      EXPECT_EQ(r.code, cli::kExitBadInput) << step;
      EXPECT_TRUE(now == first) << step;
    }
    for (const auto& l : leftovers(dir)) {
      EXPECT_EQ(step, "remove-old") << l;
      fs::remove_all(dir / l);
    }
  }
}

TEST(Hardening, Item8_ADirectoryWithFilesTheCommandDoesNotWriteIsNotReplaced) {
  const auto dir = temp_dir("item8_foreign");
  const std::string out = (dir / "fw").string();
  ASSERT_EQ(firmware(example("light_follower.lulu"), out).code, cli::kExitHolds);
  write(out, "xpmc.o", "built");  // what make builds there may go
  ASSERT_EQ(firmware(example("light_follower.lulu"), out).code, cli::kExitHolds);
  EXPECT_FALSE(fs::exists(fs::path(out) / "xpmc.o"));
  write(out, "notes.txt", "mine");
  const Outcome r = firmware(example("light_follower.lulu"), out);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "it holds 'notes.txt'")) << r.err;
  EXPECT_EQ(read(fs::path(out) / "notes.txt"), "mine");
  // nor the directory the command runs in, nor one above it
  const Outcome here = firmware(example("light_follower.lulu"), fs::current_path().string());
  EXPECT_EQ(here.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(here.err, "refusing to replace")) << here.err;
}

TEST(Hardening, Item8_ATraceDirIsWrittenWhole) {
  const auto dir = temp_dir("item8_trace_dir");
  cli::VerifyOptions o;
  o.file = example("light_follower.lulu");
  o.property_files = {example("light_follower.props")};
  o.robot = true;  // in its loop, the light follower violates two of them: two traces
  o.trace_dir = (dir / "traces").string();
  Faults faults;
  faults.always("rename", EIO);
  faults.always("exchange", EIO);
  Outcome r = xpmc::testing::verify(o);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "--trace-dir: cannot write")) << r.err;
  EXPECT_FALSE(fs::exists(o.trace_dir));
  faults.always("rename", 0);
  faults.always("exchange", 0);
  r = xpmc::testing::verify(o);
  EXPECT_EQ(r.code, cli::kExitViolated) << r.err;
  EXPECT_FALSE(tree(o.trace_dir).empty());
  write(o.trace_dir, "keep.txt", "mine");
  r = xpmc::testing::verify(o);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "it holds 'keep.txt'")) << r.err;
}

// --- item 9: the temporary follows no symbolic link --------------------------

TEST(Hardening, Item9_ATemporaryNeverWritesThroughASymbolicLink) {
  // exactly as the issue: ln -s victim.txt lf.html.partial; xpmc report ... -o lf.html
  const auto dir = temp_dir("item9");
  write(dir, "victim.txt", "the victim\n");
  fs::create_symlink("victim.txt", dir / "lf.html.partial");
  const std::string spec = small_spec(dir, example("light_follower.lulu"), example("light_follower.props"));
  const Outcome r = report(spec, (dir / "lf.html").string());
  EXPECT_EQ(r.code, cli::kExitHolds) << r.err;
  EXPECT_EQ(read(dir / "victim.txt"), "the victim\n");
  EXPECT_TRUE(read(dir / "lf.html").starts_with("<!DOCTYPE html>"));
  EXPECT_TRUE(fs::is_symlink(dir / "lf.html.partial"));
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
  // an output path that is a symbolic link: the file it names gets the output, whole
  write(dir, "real.pml", "old");
  fs::create_symlink("real.pml", dir / "link.pml");
  ASSERT_EQ(promela(example("light_follower.lulu"), (dir / "link.pml").string()).code, cli::kExitHolds);
  EXPECT_TRUE(fs::is_symlink(dir / "link.pml"));
  EXPECT_TRUE(contains(read(dir / "real.pml"), "active proctype lulu()"));
}

// --- item 7: no output over an input -----------------------------------------

TEST(Hardening, Item7_AnOutputThatIsAnInputIsRefused) {
  const auto dir = temp_dir("item7");
  const std::string model = read(example("light_follower.lulu"));
  const std::string m = write(dir, "M.lulu", model);
  // export promela M.lulu -o M.lulu, and the same file by other names
  fs::create_hard_link(m, dir / "hard.pml");
  fs::create_symlink("M.lulu", dir / "soft.pml");
  for (const std::string& output : {m, (dir / "hard.pml").string(), (dir / "soft.pml").string(),
                                    (dir / "." / "M.lulu").string()}) {
    const Outcome r = promela(m, output);
    EXPECT_EQ(r.code, cli::kExitBadInput) << output;
    EXPECT_TRUE(contains(r.err, "is the same file as the input '" + m + "'")) << r.err;
    EXPECT_EQ(read(m), model);
  }
  // render -o naming the model
  const std::string dot = write(dir, "model.dot", model);
  cli::RenderOptions ro;
  ro.file = dot;
  ro.view = "structure";
  ro.output = dot;
  std::ostringstream out, err;
  EXPECT_EQ(cli::run_render(ro, out, err), cli::kExitBadInput);
  EXPECT_TRUE(contains(err.str(), "same file as the input")) << err.str();
  EXPECT_EQ(read(dot), model);
  // report spec.toml -o r.html --verify-json segregation.props
  const std::string props_text = read(example("light_follower.props"));
  const std::string props = write(dir, "lf.props", props_text);
  const std::string spec = small_spec(dir, m, props);
  Outcome r = report(spec, (dir / "r.html").string(), props);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "refusing to write '" + props + "'")) << r.err;
  EXPECT_EQ(read(props), props_text);
  EXPECT_FALSE(fs::exists(dir / "r.html"));  // neither output is written
  // report -o naming the model (a model whose name ends in .html)
  const std::string html_model = write(dir, "m.html", model);
  r = report(small_spec(dir, html_model, props), html_model);
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_EQ(read(html_model), model);
  // the page and --verify-json as one file
  r = report(spec, (dir / "r.html").string(), (dir / "." / "r.html").string());
  EXPECT_EQ(r.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(r.err, "are both")) << r.err;
  // a directory output holding an input
  const Outcome f = firmware(m, dir.string());
  EXPECT_EQ(f.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(f.err, "holds the input")) << f.err;
  EXPECT_EQ(read(m), model);
}

// --- item 10: stdout ----------------------------------------------------------

TEST(Hardening, Item10_AFailedWriteToStdoutIsAnError) {
  const std::string lf = example("light_follower.lulu");
  for (const auto& args : std::vector<std::vector<std::string>>{{"export", "promela", lf},
                                                                 {"verify", "--json", lf, "-p", "no_error"},
                                                                 {"check", "--print", lf}}) {
    const BinaryRun r = xpmc_binary(args, "/dev/full");
    EXPECT_EQ(r.code, cli::kExitBadInput) << args[0] << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "xpmc: error: cannot write the output to stdout: No space left on device")) << r.err;
  }
  const BinaryRun fine = xpmc_binary({"check", "--print", lf}, "/dev/null");
  EXPECT_EQ(fine.code, cli::kExitHolds) << fine.err;
}

TEST(Hardening, Item10_TheDescriptorBufferKeepsTheFirstError) {
  const int fd = ::open("/dev/full", O_WRONLY);
  ASSERT_GE(fd, 0);
  cli::DescriptorBuffer buffer(fd, false);
  std::ostream out(&buffer);
  out << "more than nothing\n";
  EXPECT_EQ(buffer.finish(), "No space left on device");
}

// --- item 12: names from the inputs, escaped ----------------------------------

TEST(Hardening, Item12_AScenarioNameWithAnEscapeIsPrintedEscaped) {
  const auto dir = temp_dir("item12");
  // a scenario `name` with \u001b (the reproduction)
  std::string scenario = read(example("scenarios/only_red.toml"));
  scenario.replace(scenario.find("name = \"only red arrives\""), std::string("name = \"only red arrives\"").size(),
                   "name = \"red\\u001b[2J\\u001b]0;owned\\u0007\"");
  const std::string path = write(dir, "esc.toml", scenario);
  cli::VerifyOptions o;
  o.file = example("segregation.lulu");
  o.scenario = path;
  o.properties = {"no_error"};
  const Outcome r = xpmc::testing::verify(o);
  ASSERT_EQ(r.code, cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "scenario \"red\\x1b[2J\\x1b]0;owned\\x07\"")) << r.out;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);
  // through the binary: stdout and stderr carry no raw control character
  const BinaryRun b = xpmc_binary({"verify", example("segregation.lulu"), "--scenario", path, "-p", "no_error"});
  EXPECT_EQ(b.code, cli::kExitHolds) << b.err;
  EXPECT_TRUE(contains(b.out, "red\\x1b[2J")) << b.out;
  EXPECT_EQ(b.out.find('\x1b'), std::string::npos);
  const BinaryRun missing = xpmc_binary({"check", (dir / "no\x1b[31msuch\x07.lulu").string()});
  EXPECT_EQ(missing.code, cli::kExitBadInput);
  EXPECT_TRUE(contains(missing.err, "no\\x1b[31msuch\\x07.lulu")) << missing.err;
  EXPECT_EQ(missing.err.find('\x1b'), std::string::npos);
}

TEST(Hardening, Item12_JsonKeepsTheNameExactlyAndSurvivesInvalidUtf8) {
  const auto dir = temp_dir("item12_json");
  // a model path with an escape and a byte that is not UTF-8: the --json run
  // writes its document (before, nlohmann::json threw and the run aborted)
  const std::string path = write(dir, "m\x1b[1m\xff.lulu", read(example("light_follower.lulu")));
  cli::VerifyOptions o;
  o.file = path;
  o.properties = {"no_error"};
  o.json = true;
  const Outcome r = xpmc::testing::verify(o);
  ASSERT_EQ(r.code, cli::kExitHolds) << r.err;
  EXPECT_TRUE(contains(r.out, "m\\u001b[1m\xef\xbf\xbd.lulu")) << r.out;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["file"], (dir / "m\x1b[1m\xef\xbf\xbd.lulu").string());
}

}  // namespace
