// The limits of a comparison's work (`xpmc diff`): time, memory and an
// interrupt, checked while the loops are explored into LTSs, while trace
// equivalence determinises them and while the latency graphs are searched.
// A limit reached throws LimitExceeded (equivalence.hpp) with a message that
// names it; what was being computed then has no figure (inconclusive,
// "unknown"), never a guessed one. The count of robot states per side is
// DiffOptions::max_states (controller_diff.hpp).
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace xpmc::fsm_export {

/// What a comparison is doing, for a progress line.
struct DiffProgress {
  std::string_view phase;  // "exploring A", "latency of B under R every tick", ...
  std::size_t states = 0;  // states of the phase so far
  double seconds = 0;      // since the budget started
  std::size_t memory_bytes = 0;
};

struct BudgetLimits {
  double time_limit = 0;        // seconds from the budget's start; 0: none
  std::size_t max_memory = 0;   // bytes of the process's heap when it is counted (model/heap.hpp), else of
                                // the comparison's own structures; 0: none
  const std::atomic<bool>* interrupt = nullptr;  // set from elsewhere to stop
  std::function<void(const DiffProgress&)> progress;  // about every progress_interval seconds
  double progress_interval = 0.5;
};

/// One clock and one memory account for a whole comparison. Phases report
/// the bytes of the structures they are growing; results kept for later
/// phases (the LTSs) are added with retain().
class Budget {
 public:
  explicit Budget(BudgetLimits limits = {});

  /// Throws LimitExceeded when the time limit has passed, the memory in use
  /// (`phase_bytes` plus what is retained) passes the limit, or the
  /// interrupt is set; prints progress now and then. Cheap enough to call
  /// per state: the clock is read every 256 calls.
  void check(std::string_view phase, std::size_t states, std::size_t phase_bytes);
  /// The same, reading the clock now (between phases).
  void check_now(std::string_view phase);

  void retain(std::size_t bytes) noexcept { retained_ += bytes; }
  std::size_t retained() const noexcept { return retained_; }
  std::size_t peak_bytes() const noexcept { return peak_; }
  double seconds() const;
  const BudgetLimits& limits() const noexcept { return limits_; }

 private:
  void check_clock(std::string_view phase, std::size_t states, std::size_t bytes);

  BudgetLimits limits_;
  std::chrono::steady_clock::time_point start_;
  double next_progress_ = 0;
  std::size_t retained_ = 0;
  std::size_t peak_ = 0;
  std::uint32_t calls_ = 0;
};

}  // namespace xpmc::fsm_export
