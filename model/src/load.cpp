#include "xpmc/model/load.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>

#include <fmt/format.h>

#include "xpmc/model/parser.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::model {

LoadResult load(const SourceFile& file, const LoadOptions& options) {
  LoadResult result;
  result.model = parse(file, result.diagnostics, options.stop);
  if (result.model) {
    ValidateOptions validate_options = options.validate;
    if (options.stop) validate_options.stop = options.stop;
    validate(*result.model, result.diagnostics, validate_options);
  }
  if (options.strict) result.diagnostics.promote_warnings("lenient-");
  return result;
}

std::optional<SourceFile> read_source_file(const std::filesystem::path& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = fmt::format("cannot read '{}': it is a directory", path.string());
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = fmt::format("cannot read '{}': {}", path.string(), std::strerror(errno));
    return std::nullopt;
  }
  // Read in chunks up to the limit, so a device or pipe that never ends
  // (/dev/zero, a FIFO) is refused instead of exhausting memory.
  std::string s;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    s.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (s.size() > kMaxSourceBytes) {
      error = fmt::format("cannot read '{}': larger than the {} MiB limit", path.string(), kMaxSourceBytes >> 20);
      return std::nullopt;
    }
  }
  if (in.bad()) {
    error = fmt::format("cannot read '{}': read error", path.string());
    return std::nullopt;
  }
  InputLog::note(path);
  return SourceFile(path.string(), std::move(s));
}

namespace {

struct Log {
  std::mutex mutex;
  std::size_t depth = 0;  // InputLogs alive
  std::vector<FileIdentity> files;
};

Log& the_log() {
  static Log log;
  return log;
}

}  // namespace

InputLog::InputLog() {
  Log& log = the_log();
  const std::lock_guard<std::mutex> lock(log.mutex);
  if (log.depth++ == 0) log.files.clear();
}

InputLog::~InputLog() {
  Log& log = the_log();
  const std::lock_guard<std::mutex> lock(log.mutex);
  if (--log.depth == 0) log.files.clear();
}

void InputLog::note(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  Log& log = the_log();
  const std::lock_guard<std::mutex> lock(log.mutex);
  if (log.depth == 0) return;
  log.files.push_back({static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino), path.string()});
}

std::vector<FileIdentity> InputLog::files() {
  Log& log = the_log();
  const std::lock_guard<std::mutex> lock(log.mutex);
  return log.files;
}

}  // namespace xpmc::model
