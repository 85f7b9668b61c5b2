// Outputs written whole or not at all (output_file.hpp).
#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>  // renameat2, RENAME_EXCHANGE
#include <cstring>
#include <random>
#include <set>

#include <fmt/format.h>

#include "xpmc/model/load.hpp"

namespace xpmc::cli {

namespace {

namespace fs = std::filesystem;

std::function<int(std::string_view)>& fault_hook() {
  static std::function<int(std::string_view)> hook;
  return hook;
}

// 0, or the errno the tests' hook fails `step` with.
int fault(std::string_view step) {
  const auto& hook = fault_hook();
  return hook ? hook(step) : 0;
}

// A system call that returns -1 and sets errno when it fails, after the
// hook: 0 or the errno. EINTR is tried again.
template <class Call>
int attempt(std::string_view step, Call call) {
  if (const int e = fault(step)) return e;
  for (;;) {
    if (call() != -1) return 0;
    if (errno != EINTR) return errno;
  }
}

std::string why(int e) { return std::strerror(e); }

// close(2), after the hook; on Linux the descriptor is gone even when it
// says EINTR, so it is not closed again.
int close_fd(int fd) {
  if (const int e = fault("close")) {
    ::close(fd);
    return e;
  }
  return ::close(fd) == 0 || errno == EINTR ? 0 : errno;
}

std::string random_suffix() {
  static thread_local std::mt19937_64 rng{std::random_device{}() ^ (static_cast<std::uint64_t>(::getpid()) << 32)};
  static constexpr char kDigits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::string s;
  for (int i = 0; i < 10; ++i) s += kDigits[rng() % 36];
  return s;
}

// A hidden name beside `target` that no one else uses.
fs::path temp_beside(const fs::path& dir, const fs::path& target, std::string_view kind) {
  return dir / fmt::format(".{}.xpmc-{}{}", target.filename().string().substr(0, 200), kind, random_suffix());
}

int write_all(int fd, std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    if (const int e = fault("write")) return e;
    const ssize_t n = ::write(fd, bytes.data() + done, std::min<std::size_t>(bytes.size() - done, std::size_t{1} << 20));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

int sync_directory(const fs::path& dir) {
  if (const int e = fault("sync-dir")) return e;
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int e = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return e == EINVAL ? 0 : e;  // a file system that does not sync directories
}

// Creates `path`, which must not exist yet (O_EXCL: nothing there is
// written through, a symbolic link least of all), with `bytes`, synced.
// 0 or the errno; a file it created and could not finish is removed.
int create_file(const fs::path& path, std::string_view bytes, std::optional<mode_t> mode) {
  int fd = -1;
  if (const int e = attempt("open", [&] {
        fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        return fd;
      })) {
    return e;
  }
  int e = mode ? attempt("chmod", [&] { return ::fchmod(fd, *mode); }) : 0;
  if (!e) e = write_all(fd, bytes);
  if (!e) e = attempt("fsync", [&] { return ::fsync(fd); });
  const int closed = close_fd(fd);
  if (!e) e = closed;
  if (e) ::unlink(path.c_str());
  return e;
}

// A device, a FIFO: written as it is (there is no file to replace).
std::string write_in_place(const fs::path& path, std::string_view bytes) {
  int fd = -1;
  if (const int e = attempt("open", [&] {
        fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
        return fd;
      })) {
    return fmt::format("cannot write '{}': {}", path.string(), why(e));
  }
  int e = write_all(fd, bytes);
  const int closed = close_fd(fd);
  if (!e) e = closed;
  return e ? fmt::format("cannot write '{}': {}", path.string(), why(e)) : std::string();
}

bool same_identity(const struct stat& a, const model::FileIdentity& b) {
  return static_cast<std::uint64_t>(a.st_dev) == b.device && static_cast<std::uint64_t>(a.st_ino) == b.inode;
}

// Whether the directory `st` is the current directory or holds it.
bool holds_current_directory(const struct stat& st) {
  std::string up = ".";
  for (int depth = 0; depth < 4096; ++depth) {
    struct stat here {}, parent {};
    if (::stat(up.c_str(), &here) != 0) return false;
    if (here.st_dev == st.st_dev && here.st_ino == st.st_ino) return true;
    const std::string next = up + "/..";
    if (::stat(next.c_str(), &parent) != 0) return false;
    if (parent.st_dev == here.st_dev && parent.st_ino == here.st_ino) return false;  // the root
    up = next;
  }
  return false;
}

// The directory written: the one a symbolic link names, without a
// trailing separator.
fs::path directory_target(const fs::path& path, bool exists, std::error_code& ec) {
  if (exists) return fs::canonical(path, ec);
  fs::path p = path.lexically_normal();
  if (p.filename().empty() && p.has_parent_path()) p = p.parent_path();
  return p;
}

void remove_tree(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

}  // namespace

std::string json_document(const nlohmann::json& doc) {
  return doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void set_output_fault_hook(std::function<int(std::string_view step)> hook) { fault_hook() = std::move(hook); }

std::optional<std::string> input_at(const fs::path& path) {
  const auto inputs = model::InputLog::files();
  if (inputs.empty()) return std::nullopt;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  const auto find = [&](const struct stat& s) -> std::optional<std::string> {
    for (const auto& in : inputs) {
      if (same_identity(s, in)) return in.path;
    }
    return std::nullopt;
  };
  if (S_ISREG(st.st_mode)) return find(st);
  if (!S_ISDIR(st.st_mode)) return std::nullopt;  // a device or a FIFO: nothing to destroy
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    struct stat entry {};
    if (::lstat(it->path().c_str(), &entry) == 0 && S_ISREG(entry.st_mode)) {
      if (auto hit = find(entry)) return hit;
    }
  }
  return std::nullopt;
}

bool same_output(const fs::path& a, const fs::path& b) {
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(a, ea), cb = fs::weakly_canonical(b, eb);
  if (!ea && !eb && ca == cb) return true;
  struct stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

std::string write_file(const fs::path& path, std::string_view bytes) {
  const std::string shown = path.string();
  if (path.empty()) return "cannot write a file without a name";
  if (auto input = input_at(path)) {
    return fmt::format("refusing to write '{}': it is the same file as the input '{}'", shown, *input);
  }
  fs::path target = path;
  std::optional<mode_t> mode;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return fmt::format("cannot write '{}': it is a directory", shown);
    if (!S_ISREG(st.st_mode)) return write_in_place(path, bytes);
    if (::access(path.c_str(), W_OK) != 0) return fmt::format("cannot write '{}': {}", shown, why(errno));
    std::error_code ec;
    target = fs::canonical(path, ec);  // through symbolic links: the file they name is replaced
    if (ec) return fmt::format("cannot write '{}': {}", shown, ec.message());
    mode = st.st_mode & 07777;  // the old file's permissions
  }
  // Not there (or a symbolic link to nothing, which the file replaces).
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  fs::path temp;
  int e = 0;
  for (int tries = 0; tries < 100; ++tries) {
    temp = temp_beside(dir, target, "");
    e = create_file(temp, bytes, mode);
    if (e != EEXIST) break;
  }
  if (e) return fmt::format("cannot write '{}': {}", shown, why(e));
  if (const int r = attempt("rename", [&] { return ::rename(temp.c_str(), target.c_str()); })) {
    ::unlink(temp.c_str());
    return fmt::format("cannot write '{}': {}", shown, why(r));
  }
  if (const int s = sync_directory(dir)) {
    return fmt::format("wrote '{}', but cannot sync its directory: {}", shown, why(s));
  }
  return {};
}

std::string check_directory(const fs::path& path, const Replaceable& replaceable) {
  const std::string shown = path.string();
  if (path.empty()) return "cannot write a directory without a name";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) return fmt::format("cannot write '{}': {}", shown, why(errno));
    if (::lstat(path.c_str(), &st) == 0) return fmt::format("cannot write '{}': a symbolic link to nothing", shown);
    return {};
  }
  if (!S_ISDIR(st.st_mode)) return fmt::format("cannot write '{}': it is not a directory", shown);
  if (auto input = input_at(path)) {
    return fmt::format("refusing to replace '{}': it holds the input '{}'", shown, *input);
  }
  if (holds_current_directory(st)) {
    return fmt::format("refusing to replace '{}': it is the current directory or holds it (the directory is "
                       "replaced whole)",
                       shown);
  }
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    std::string name = it->path().lexically_relative(path).generic_string();
    std::error_code type_ec;
    if (it->is_directory(type_ec) && !it->is_symlink(type_ec)) name += '/';
    if (!replaceable(name)) {
      return fmt::format("refusing to replace '{}': it holds '{}', which this command does not write (the directory "
                         "is replaced whole); give a new directory, or one it wrote before",
                         shown, name);
    }
  }
  if (ec) return fmt::format("cannot read '{}': {}", shown, ec.message());
  return {};
}

std::string write_directory(const fs::path& path, const std::vector<OutputFile>& files, const Replaceable& replaceable,
                            std::string* warning) {
  const std::string shown = path.string();
  if (auto refused = check_directory(path, replaceable); !refused.empty()) return refused;
  struct stat old {};
  const bool exists = ::stat(path.c_str(), &old) == 0;
  std::error_code ec;
  const fs::path target = directory_target(path, exists, ec);
  if (ec) return fmt::format("cannot write '{}': {}", shown, ec.message());
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!exists) {
    fs::create_directories(parent, ec);
    if (ec) return fmt::format("cannot create '{}': {}", parent.string(), ec.message());
  }

  // The new directory, beside the old one.
  fs::path temp;
  int e = 0;
  for (int tries = 0; tries < 100; ++tries) {
    temp = temp_beside(parent, target, "new-");
    e = attempt("mkdir", [&] { return ::mkdir(temp.c_str(), 0777); });
    if (e != EEXIST) break;
  }
  if (e) return fmt::format("cannot write '{}': cannot create a directory beside it: {}", shown, why(e));
  const auto fail = [&](const std::string& message) {
    remove_tree(temp);
    return message;
  };
  if (exists) {
    if (const int c = attempt("chmod", [&] { return ::chmod(temp.c_str(), old.st_mode & 07777); })) {
      return fail(fmt::format("cannot write '{}': {}", shown, why(c)));
    }
  }
  std::set<std::string> made;  // subdirectories, relative
  std::vector<fs::path> to_sync{temp};
  for (const auto& f : files) {
    const fs::path rel = fs::path(f.name).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") {
      return fail(fmt::format("internal error: an output named '{}'", f.name));
    }
    fs::path sub;
    for (auto part = rel.begin(); std::next(part) != rel.end(); ++part) {
      sub /= *part;
      if (!made.insert(sub.generic_string()).second) continue;
      if (const int m = attempt("mkdir", [&] { return ::mkdir((temp / sub).c_str(), 0777); })) {
        return fail(fmt::format("cannot write '{}': {}", (path / sub).string(), why(m)));
      }
      to_sync.push_back(temp / sub);
    }
    if (const int w = create_file(temp / rel, f.bytes, std::nullopt)) {
      return fail(fmt::format("cannot write '{}': {}", (path / rel).string(), why(w)));
    }
  }
  for (auto it = to_sync.rbegin(); it != to_sync.rend(); ++it) {
    if (const int s = sync_directory(*it)) return fail(fmt::format("cannot write '{}': {}", shown, why(s)));
  }

  // The swap.
  fs::path old_tree;  // where the old directory is afterwards
  if (!exists) {
    if (const int r = attempt("rename", [&] { return ::rename(temp.c_str(), target.c_str()); })) {
      return fail(fmt::format("cannot write '{}': {}", shown, why(r)));
    }
  } else {
    int x = attempt("exchange", [&] {
#if defined(RENAME_EXCHANGE)
      return ::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE);
#else
      errno = ENOSYS;
      return -1;
#endif
    });
    if (x == 0) {
      old_tree = temp;
    } else if (x == EINVAL || x == ENOSYS || x == ENOTSUP) {
      // No exchange here: the old one aside (into a directory of our own,
      // so that nothing is there already), the new one in, and the old one
      // back when the new one cannot take its place.
      fs::path holder;
      for (int tries = 0; tries < 100; ++tries) {
        holder = temp_beside(parent, target, "old-");
        x = attempt("mkdir", [&] { return ::mkdir(holder.c_str(), 0700); });
        if (x != EEXIST) break;
      }
      if (x) return fail(fmt::format("cannot write '{}': cannot create a directory beside it: {}", shown, why(x)));
      const fs::path aside = holder / "old";
      if (const int a = attempt("aside", [&] { return ::rename(target.c_str(), aside.c_str()); })) {
        remove_tree(holder);
        return fail(fmt::format("cannot write '{}': {}", shown, why(a)));
      }
      if (const int r = attempt("rename", [&] { return ::rename(temp.c_str(), target.c_str()); })) {
        if (const int back = attempt("restore", [&] { return ::rename(aside.c_str(), target.c_str()); })) {
          return fail(fmt::format("cannot write '{}': {}; and the old directory cannot be put back ({}): it is "
                                  "now '{}'",
                                  shown, why(r), why(back), aside.string()));
        }
        remove_tree(holder);
        return fail(fmt::format("cannot write '{}': {}", shown, why(r)));
      }
      old_tree = holder;
    } else {
      return fail(fmt::format("cannot write '{}': {}", shown, why(x)));
    }
  }
  std::string result;
  if (const int s = sync_directory(parent)) {
    result = fmt::format("wrote '{}', but cannot sync the directory that holds it: {}", shown, why(s));
  }
  if (!old_tree.empty()) {
    int r = fault("remove-old");
    if (!r) {
      fs::remove_all(old_tree, ec);
      r = ec ? ec.value() : 0;
    }
    if (r && warning) {
      *warning = fmt::format("the directory '{}' it replaced is left at '{}': {}", shown, old_tree.string(), why(r));
    }
  }
  return result;
}

// --- the binary's stdout and stderr -----------------------------------------

DescriptorBuffer::DescriptorBuffer(int fd, bool line_buffered) : fd_(fd), line_buffered_(line_buffered) {}

DescriptorBuffer::~DescriptorBuffer() { flush_buffer(); }

void DescriptorBuffer::put(std::string_view text) {
  if (escape_) {
    filter_.feed(text, buffer_);
  } else {
    buffer_ += text;
  }
  if (buffer_.size() >= (std::size_t{1} << 16) || (line_buffered_ && text.find('\n') != std::string_view::npos)) {
    flush_buffer();
  }
}

bool DescriptorBuffer::flush_buffer() {
  if (error_ || closed_) {
    buffer_.clear();
    return false;
  }
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      error_ = errno;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
  return error_ == 0;
}

DescriptorBuffer::int_type DescriptorBuffer::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  const char ch = traits_type::to_char_type(c);
  put(std::string_view(&ch, 1));
  return c;
}

std::streamsize DescriptorBuffer::xsputn(const char* s, std::streamsize n) {
  put(std::string_view(s, static_cast<std::size_t>(n)));
  return n;
}

int DescriptorBuffer::sync() { return flush_buffer() ? 0 : -1; }

std::string DescriptorBuffer::finish() {
  if (escape_) filter_.finish(buffer_);
  flush_buffer();
  if (!closed_) {
    closed_ = true;
    if (::close(fd_) != 0 && errno != EINTR && error_ == 0) error_ = errno;
  }
  return error_ ? why(error_) : std::string();
}

void reserve_standard_descriptors() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int opened = ::open("/dev/null", O_RDONLY | O_NOCTTY);  // read-only: writing there fails
    if (opened >= 0 && opened != fd) {
      ::dup2(opened, fd);
      ::close(opened);
    }
  }
}

}  // namespace xpmc::cli
