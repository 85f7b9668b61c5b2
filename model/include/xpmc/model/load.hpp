// Reading a Lulu file: parse, validate, apply --strict.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/model.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/stop.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::model {

struct LoadOptions {
  /// Turn every Lulu leniency (warning code "lenient-*") into an error.
  bool strict = false;
  /// What validation assumes about the world outside the colony; by default
  /// the Lulu Kilobot firmware's input layer.
  ValidateOptions validate{kilobot_input_layer(), {}};
  /// Polled now and then while parsing and validating; when it says to
  /// stop, load throws Stopped (a time limit that covers loading).
  StopCheck stop = {};
};

struct LoadResult {
  std::optional<Model> model;  // absent when a syntax error stopped the parse
  Diagnostics diagnostics;
  bool ok() const noexcept { return model.has_value() && !diagnostics.has_errors(); }
};

/// Parses and validates `file`, in about linear time in its size.
LoadResult load(const SourceFile& file, const LoadOptions& options = {});

/// Largest input read, in bytes: positions are 32-bit.
inline constexpr std::uintmax_t kMaxSourceBytes = 64u << 20;

/// Reads a file into a SourceFile named `path` as given. On failure returns
/// nothing and sets `error` to a one-line reason. The file is noted in the
/// InputLog.
std::optional<SourceFile> read_source_file(const std::filesystem::path& path, std::string& error);

/// A file as the system knows it: two names of one file (a link, a
/// symbolic link, `./x` and `x`) give the same identity.
struct FileIdentity {
  std::uint64_t device = 0, inode = 0;
  std::string path;  // the name it was read by
};

/// The files a command has read, so that none of its outputs replaces one
/// of them (cli/src/output_file.hpp). A command that writes files keeps an
/// InputLog for as long as it runs; a command it runs inside (export
/// firmware's and report's verification) adds to the same log. Outside
/// every InputLog nothing is noted.
class InputLog {
 public:
  InputLog();  // the outermost one begins an empty log
  ~InputLog();
  InputLog(const InputLog&) = delete;
  InputLog& operator=(const InputLog&) = delete;

  /// Notes a file read by `path` (a file that is not there is left out).
  static void note(const std::filesystem::path& path);
  /// The files noted since the outermost InputLog began.
  static std::vector<FileIdentity> files();
};

}  // namespace xpmc::model
