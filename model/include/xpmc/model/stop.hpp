// Stopping a long read cooperatively: a reader polls a check now and then
// and gives up, by throwing Stopped, when it says so (how `--time-limit`
// covers loading a model or an FSM as well as the search).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>

namespace xpmc::model {

/// Whether to give up now; an empty check never stops.
using StopCheck = std::function<bool()>;

/// A check that stops once `seconds` have passed from now; none for 0.
inline StopCheck stop_after(double seconds) {
  if (!(seconds > 0)) return {};
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(seconds));
  return [deadline] { return std::chrono::steady_clock::now() >= deadline; };
}

/// What a reader throws when its StopCheck said to stop; what it had read
/// is dropped.
class Stopped : public std::runtime_error {
 public:
  Stopped() : std::runtime_error("stopped before the input was read") {}
};

/// Calls a StopCheck on every `every`-th poll (so that polling in a tight
/// loop costs a counter) and throws Stopped when it says to stop.
class StopPoll {
 public:
  explicit StopPoll(StopCheck check, std::uint32_t every = 1024) : check_(std::move(check)), every_(every) {}
  void poll() {
    if (check_ && ++count_ % every_ == 0 && check_()) throw Stopped();
  }
  /// Calls the check now (between the phases of a read).
  void now() const {
    if (check_ && check_()) throw Stopped();
  }

 private:
  StopCheck check_;
  std::uint32_t every_;
  std::uint32_t count_ = 0;
};

}  // namespace xpmc::model
