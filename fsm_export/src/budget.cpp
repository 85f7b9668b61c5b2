#include "xpmc/fsm_export/budget.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "xpmc/fsm_export/equivalence.hpp"
#include "xpmc/model/heap.hpp"

namespace xpmc::fsm_export {

Budget::Budget(BudgetLimits limits)
    : limits_(std::move(limits)), start_(std::chrono::steady_clock::now()),
      next_progress_(limits_.progress_interval) {}

double Budget::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Budget::check(std::string_view phase, std::size_t states, std::size_t phase_bytes) {
  // The process's heap when it is counted (heap.hpp), less a sixteenth
  // of the limit kept for the report; else the comparison's own count.
  const bool counted = model::heap::counting();
  const std::size_t bytes = counted ? model::heap::live() : phase_bytes + retained_;
  const std::size_t limit = counted ? limits_.max_memory - limits_.max_memory / 16 : limits_.max_memory;
  peak_ = std::max(peak_, bytes);
  if (limits_.max_memory != 0 && (bytes > limit || (counted && model::heap::reached()))) {
    throw LimitExceeded(fmt::format("the memory limit ({} bytes) was reached while {}, with {} bytes in use",
                                    limits_.max_memory, phase, bytes));
  }
  if ((++calls_ & 255u) != 0) return;
  check_clock(phase, states, bytes);
}

void Budget::check_now(std::string_view phase) { check_clock(phase, 0, retained_); }

void Budget::check_clock(std::string_view phase, std::size_t states, std::size_t bytes) {
  if (limits_.interrupt != nullptr && limits_.interrupt->load(std::memory_order_relaxed)) {
    throw LimitExceeded(fmt::format("interrupted while {}", phase));
  }
  const double now = seconds();
  if (limits_.time_limit > 0 && now >= limits_.time_limit) {
    throw LimitExceeded(fmt::format("the time limit ({} s) was reached while {}", limits_.time_limit, phase));
  }
  if (limits_.progress && now >= next_progress_) {
    next_progress_ = now + limits_.progress_interval;
    limits_.progress(DiffProgress{phase, states, now, bytes});
  }
}

}  // namespace xpmc::fsm_export
