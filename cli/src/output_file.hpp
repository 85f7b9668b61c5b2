// What xpmc writes, and how (docs/cli.md, "Outputs"): a file whole or not
// at all, a directory whole or not at all, never over one of the command's
// inputs, and the binary's stdout checked.
//
// - A file goes to a fresh temporary beside it (created with O_EXCL and
//   O_NOFOLLOW, so that nothing already there, a symbolic link least of
//   all, is written through), is synced, and renamed over the old one; the
//   directory is synced after. On any failure the old file is untouched
//   and the temporary removed. An output path naming a symbolic link to a
//   file replaces that file (the link stays); a device or a FIFO
//   (/dev/stdout, /dev/null) is written as it is.
// - A directory is built in a temporary directory beside it and exchanged
//   with the old one in one rename (renameat2 RENAME_EXCHANGE; where the
//   file system cannot, the old one is moved aside first and put back when
//   the new one cannot take its place), then the old one is removed. An
//   existing directory is replaced only when everything in it is a file
//   the command writes (or builds from them): anything else is refused.
// - An output that is the same file as an input (device and inode, as
//   model::InputLog noted them) is refused.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "xpmc/model/escape.hpp"
#include "xpmc/model/load.hpp"

namespace xpmc::cli {

/// The input (its path as given) that `path` is the same file as, if any:
/// `path` itself, or for a directory anything in it.
std::optional<std::string> input_at(const std::filesystem::path& path);

/// Whether two output paths name one file (the same name, or the same
/// device and inode).
bool same_output(const std::filesystem::path& a, const std::filesystem::path& b);

/// Writes `bytes` to `path`, whole or not at all. Returns "" on success,
/// else the error (without the "xpmc: error: " in front), e.g.
/// "cannot write 'out.pml': No space left on device".
std::string write_file(const std::filesystem::path& path, std::string_view bytes);

/// One file of a directory output; `name` is relative, '/' between the
/// parts ("kilolib/kilolib.h").
struct OutputFile {
  std::string name;
  std::string bytes;
};

/// Whether an entry already in the directory (relative, '/' between the
/// parts; a directory's name ends in '/') is one the command may replace.
using Replaceable = std::function<bool(std::string_view entry)>;

/// Why the directory `path` cannot be replaced by the command's output,
/// or "" when it can (it is not there, or holds only what `replaceable`
/// allows and no input). Also write_directory() checks this.
std::string check_directory(const std::filesystem::path& path, const Replaceable& replaceable);

/// Writes the directory `path` holding exactly `files`, whole or not at
/// all: the old directory, if any, stays entirely as it was, or is
/// replaced entirely. Missing parent directories are created. Returns ""
/// on success, else the error. `warning`, when given, receives what could
/// not be cleaned up after a success (the old directory's removal).
std::string write_directory(const std::filesystem::path& path, const std::vector<OutputFile>& files,
                            const Replaceable& replaceable, std::string* warning = nullptr);

/// A JSON document as xpmc prints and writes it: indented by 2, a newline
/// at the end; a string that is not valid UTF-8 (a file name, text from
/// an input) has U+FFFD for each invalid byte instead of stopping the run.
std::string json_document(const nlohmann::json& doc);

/// Fault injection for the tests: before each step of a write (its name:
/// "open", "write", "fsync", "close", "rename", "sync-dir", "mkdir",
/// "chmod", "exchange", "aside", "restore", "remove-old") the hook is asked
/// for an errno to fail the step with (0: go on). nullptr: no faults.
void set_output_fault_hook(std::function<int(std::string_view step)> hook);

/// A stream buffer on a file descriptor of the xpmc binary (stdout,
/// stderr): written with write(2), so that no error is lost in a stdio
/// buffer; the first failure is kept. With `escape`, the text goes through
/// model::escape::TerminalFilter on its way (human-readable output).
class DescriptorBuffer : public std::streambuf {
 public:
  DescriptorBuffer(int fd, bool line_buffered);
  ~DescriptorBuffer() override;
  DescriptorBuffer(const DescriptorBuffer&) = delete;
  DescriptorBuffer& operator=(const DescriptorBuffer&) = delete;

  void set_escape(bool on) { escape_ = on; }
  /// Flushes and closes the descriptor; "" or the first write or close
  /// error, e.g. "No space left on device".
  std::string finish();

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;
  int sync() override;

 private:
  void put(std::string_view text);
  bool flush_buffer();

  int fd_;
  bool line_buffered_;
  bool escape_ = false;
  bool closed_ = false;
  int error_ = 0;  // the first errno
  std::string buffer_;
  model::escape::TerminalFilter filter_;
};

/// Makes sure descriptors 0, 1 and 2 are open (on /dev/null, read-only
/// for 1 and 2 so that writing there fails loudly), so that no file the
/// command opens takes the place of stdout.
void reserve_standard_descriptors();

}  // namespace xpmc::cli
