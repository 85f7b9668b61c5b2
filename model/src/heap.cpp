#include "xpmc/model/heap.hpp"

#include <atomic>
#include <limits>

namespace xpmc::model::heap {
namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};
std::atomic<std::size_t> g_limit{0};
std::atomic<std::size_t> g_cap{kNone};  // what an allocation may take the count to: limit + reserve
std::atomic<bool> g_reached{false};

void raise_peak(std::size_t now) noexcept {
  std::size_t peak = g_peak.load(std::memory_order_relaxed);
  while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
  }
}

}  // namespace

bool counting() noexcept { return g_counting.load(std::memory_order_relaxed); }
std::size_t live() noexcept { return g_live.load(std::memory_order_relaxed); }
std::size_t peak() noexcept { return g_peak.load(std::memory_order_relaxed); }
std::size_t limit() noexcept { return g_limit.load(std::memory_order_relaxed); }

void set_limit(std::size_t bytes) noexcept {
  g_limit.store(bytes, std::memory_order_relaxed);
  g_reached.store(false, std::memory_order_relaxed);
  g_cap.store(bytes == 0 ? kNone : bytes > kNone - kReserve ? kNone : bytes + kReserve, std::memory_order_relaxed);
  g_peak.store(live(), std::memory_order_relaxed);
}

bool reached() noexcept { return g_reached.load(std::memory_order_relaxed); }

bool over() noexcept {
  const std::size_t l = limit();
  return l != 0 && (reached() || live() > l);
}

LimitScope::LimitScope(std::size_t bytes) noexcept : previous_(limit()) { set_limit(bytes); }
LimitScope::~LimitScope() { set_limit(previous_); }

namespace detail {

bool allocated(std::size_t bytes) noexcept {
  if (!g_counting.load(std::memory_order_relaxed)) g_counting.store(true, std::memory_order_relaxed);
  const std::size_t before = g_live.fetch_add(bytes, std::memory_order_relaxed);
  const std::size_t now = before + bytes;
  if (now < before || now > g_cap.load(std::memory_order_relaxed)) {
    g_live.fetch_sub(bytes, std::memory_order_relaxed);
    g_reached.store(true, std::memory_order_relaxed);  // refused: the work that asked stops
    return false;
  }
  raise_peak(now);
  return true;
}

void released(std::size_t bytes) noexcept { g_live.fetch_sub(bytes, std::memory_order_relaxed); }

}  // namespace detail
}  // namespace xpmc::model::heap
