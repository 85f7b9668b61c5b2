// What the searching commands (verify, diff, export firmware, report) share
// about their limits: memory sizes on the command line, the Ctrl-C flag that
// stops a search cooperatively, and the figures of a progress line.
#pragma once

#include <atomic>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace xpmc::cli {

/// A size such as 512M, 2G, 100k or 4096 (bytes); nothing when it is not one
/// or does not fit.
std::optional<std::size_t> parse_memory_size(const std::string& text);
/// The value of a --max-memory option: 0 when it is empty (no limit), the
/// bytes of a size, or nothing (with the message on `err`) when it is not a
/// size or is 0.
std::optional<std::size_t> max_memory_option(const std::string& text, std::ostream& err);

/// A validator for a whole-number option: decimal digits only (no sign,
/// no blank, no exponent), at most `max`. "-1" or a number past the type's
/// range is refused with a message instead of wrapping.
CLI::Validator whole_number(std::uint64_t max);
/// The same for the option's own integer type.
template <class T>
CLI::Validator whole_number() {
  return whole_number(static_cast<std::uint64_t>(std::numeric_limits<T>::max()));
}
/// A validator for seconds: a finite number, 0 or more (nan and inf are
/// refused: they would mean "no limit" by accident).
CLI::Validator seconds();

/// 1.5 MiB, 12 B, ...
std::string human_bytes(double bytes);
/// 1.20 M, 3.4 k, 12 (per second, for a progress line).
std::string human_rate(double per_second);
/// The process's peak resident set so far, in bytes.
std::size_t peak_rss_bytes();

/// Set by SIGINT while an InterruptScope is alive.
const std::atomic<bool>& interrupted() noexcept;

/// While alive, Ctrl-C sets interrupted() instead of ending the process;
/// the flag starts cleared.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  void (*previous_)(int);
};

}  // namespace xpmc::cli
