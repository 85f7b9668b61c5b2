#include "run_limits.hpp"

#include <sys/resource.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ostream>

#include <fmt/format.h>

namespace xpmc::cli {

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }
}  // namespace

const std::atomic<bool>& interrupted() noexcept { return g_interrupted; }

InterruptScope::InterruptScope() {
  g_interrupted.store(false);
  previous_ = std::signal(SIGINT, on_interrupt);
}

InterruptScope::~InterruptScope() { std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_); }

std::optional<std::size_t> parse_memory_size(const std::string& text) {
  std::size_t i = 0;
  unsigned long long value = 0;
  if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0]))) return std::nullopt;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    const unsigned digit = static_cast<unsigned>(text[i] - '0');
    if (value > (~0ull - digit) / 10) return std::nullopt;
    value = value * 10 + digit;
    ++i;
  }
  std::string unit = text.substr(i);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  unsigned shift = 0;
  if (unit.empty() || unit == "B") {
    shift = 0;
  } else if (unit == "K" || unit == "KB" || unit == "KIB") {
    shift = 10;
  } else if (unit == "M" || unit == "MB" || unit == "MIB") {
    shift = 20;
  } else if (unit == "G" || unit == "GB" || unit == "GIB") {
    shift = 30;
  } else if (unit == "T" || unit == "TB" || unit == "TIB") {
    shift = 40;
  } else {
    return std::nullopt;
  }
  if (shift && value > (~0ull >> shift)) return std::nullopt;
  return static_cast<std::size_t>(value << shift);
}

CLI::Validator whole_number(std::uint64_t max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        if (text.empty()) return "a whole number is needed";
        std::uint64_t value = 0;
        for (const char c : text) {
          if (c < '0' || c > '9') return fmt::format("'{}' is not a whole number from 0 to {}", text, max);
          const auto digit = static_cast<std::uint64_t>(c - '0');
          if (value > (max - digit) / 10) return fmt::format("{} is more than the largest allowed, {}", text, max);
          value = value * 10 + digit;
        }
        return {};
      },
      fmt::format("INT in [0 - {}]", max));
}

CLI::Validator seconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(begin, &end);
        if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(value) || value < 0) {
          return fmt::format("'{}' is not a number of seconds (a finite number, 0 or more)", text);
        }
        return {};
      },
      "SECONDS >= 0");
}

std::string human_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024 && u < 4) {
    bytes /= 1024;
    ++u;
  }
  return u == 0 ? fmt::format("{:.0f} B", bytes) : fmt::format("{:.1f} {}", bytes, units[u]);
}

std::optional<std::size_t> max_memory_option(const std::string& text, std::ostream& err) {
  if (text.empty()) return 0;
  const auto size = parse_memory_size(text);
  if (!size || *size == 0) {
    err << fmt::format("xpmc: error: --max-memory '{}' is not a size such as 512M or 2G\n", text);
    return std::nullopt;
  }
  return size;
}

std::string human_rate(double per_second) {
  if (per_second >= 1e6) return fmt::format("{:.2f} M", per_second / 1e6);
  if (per_second >= 1e3) return fmt::format("{:.1f} k", per_second / 1e3);
  return fmt::format("{:.0f} ", per_second);
}

std::size_t peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

}  // namespace xpmc::cli
