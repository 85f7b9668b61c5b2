// What RobotSystem and SwarmSystem share: successors from a loop of the
// caller's own (its copy in the caller's Workspace), a whole label read
// back, and a tick's inputs as a few words.
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "xpmc/explorer/system.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/swarm.hpp"  // append_label of a swarm record, seen where the template is

namespace xpmc::explorer::detail {

// A loop (RobotLoop, SwarmLoop) of the caller's own: the loop keeps its successors.
template <class Loop>
struct LoopSpace final : Workspace {
  explicit LoopSpace(const Loop& loop) : loop(loop) {}
  Loop loop;
};

template <class Loop>
model::StepStatus loop_successors(const void* owner, const Loop& loop, std::span<const std::uint32_t> state,
                                  Successors& out) {
  auto& own = out.workspace<LoopSpace<Loop>>(owner, [&] { return std::make_unique<LoopSpace<Loop>>(loop); }).loop;
  out.clear(own.word_count());
  const auto status = own.expand(state);
  if (status != model::StepStatus::finished) return status;
  for (std::size_t k = 0; k < own.successor_count(); ++k) {
    if (out.labels) kilobot::append_label(own.successor_record(k), out.label_words());
    out.add(own.successor(k), 0);
  }
  return status;
}

// `read` (kilobot::read_tick_label, read_swarm_label) on the whole label.
template <class Read>
auto whole_label(std::span<const std::uint32_t> label, Read read) {
  std::size_t at = 0;
  auto record = read(label, at);
  if (at != label.size()) throw std::invalid_argument("a label has words past its end");
  return record;
}

// "in R G, S_all": the messages a tick heard, then the answers it got.
inline std::string input_text(const std::vector<std::string>& names, const kilobot::TickInput& input) {
  std::string out;
  for (auto o : input.received) out += (out.empty() ? "in " : " ") + names[o];
  for (const auto& answer : input.answers) out += (out.empty() ? "" : ", ") + names[answer.second];
  return out;
}

}  // namespace xpmc::explorer::detail
