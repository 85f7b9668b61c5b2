// A small swarm of robots in their control loops, ticking together
// (docs/kilobot.md): followers run the colony, each with its own `%id`;
// leaders broadcast a fixed message; a follower hears the robots it is
// linked to. In a tick, each follower hears the messages broadcast in the
// state before it on each link that is up (on every such link, or on any
// subset of them: `hearing`), then every robot runs its tick (robot.hpp).
// A movable link may drop or come back in a tick in which either end
// moves. The state is the followers' robot states, then the links' memory.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"

namespace xpmc::kilobot {

/// How a swarm successor came about: per follower its tick, and which
/// links carried a message that counted.
struct SwarmRecord {
  std::vector<TickRecord> ticks;     // one per follower, in follower order
  std::vector<std::uint32_t> heard;  // indices into Scenario::links
};

/// A swarm record in words: the count of followers, each one's tick
/// (append_label of robot.hpp), then the links heard after their count.
void append_label(const SwarmRecord& record, std::vector<std::uint32_t>& out);
SwarmRecord read_swarm_label(std::span<const std::uint32_t> words, std::size_t& at);

class SwarmLoop {
 public:
  /// `models[k]` is follower k's colony (compiled with its own id), and must
  /// outlive the loop. Problems go to `diagnostics`.
  SwarmLoop(std::vector<const model::CompiledModel*> models, const Profile& profile, model::Mode mode,
            const Scenario& scenario, model::Diagnostics& diagnostics);
  /// Followers running colonies or FSMs (one controller each, in follower
  /// order); a colony follower and an FSM follower hear each other's
  /// messages by object name.
  SwarmLoop(std::vector<Controller> controllers, const Profile& profile, model::Mode mode, const Scenario& scenario,
            model::Diagnostics& diagnostics);
  /// A copy with its own followers' loops (and scratch space), the same
  /// controllers.
  SwarmLoop(const SwarmLoop& other);
  SwarmLoop& operator=(const SwarmLoop&) = delete;
  SwarmLoop(SwarmLoop&&) noexcept = default;

  const Scenario& scenario() const noexcept { return scenario_; }
  std::size_t robot_count() const noexcept { return scenario_.robots.size(); }
  std::size_t follower_count() const noexcept { return loops_.size(); }
  /// The follower index of robot `robot`, or -1 for a leader.
  std::int32_t follower_of(std::size_t robot) const noexcept { return follower_of_[robot]; }
  std::size_t robot_of(std::size_t follower) const noexcept { return robot_of_[follower]; }
  RobotLoop& loop(std::size_t follower) noexcept { return *loops_[follower]; }
  const RobotLoop& loop(std::size_t follower) const noexcept { return *loops_[follower]; }
  std::uint32_t offset(std::size_t follower) const noexcept { return offsets_[follower]; }

  std::uint32_t word_count() const noexcept { return words_; }
  /// Per link: whether it is up (movable links only) and the last message
  /// heard on it, plus one (delivery changed-only only); else kNoWord.
  std::uint32_t up_word(std::size_t link) const noexcept { return up_word_[link]; }
  std::uint32_t last_word(std::size_t link) const noexcept { return last_word_[link]; }
  std::uint32_t last_word_max(std::size_t link) const noexcept;

  std::vector<std::uint32_t> initial() const;
  /// Every combination of the followers' ticks, for every way the links
  /// may carry messages and change; distinct successors. halted when every
  /// follower is halted, error when one is in error (terminal states).
  model::StepStatus expand(std::span<const std::uint32_t> state);
  std::size_t successor_count() const noexcept { return successors_.size(); }
  std::span<const std::uint32_t> successor(std::size_t i) const noexcept { return successors_[i]; }
  const SwarmRecord& successor_record(std::size_t i) const noexcept { return records_[i]; }

  bool error_state(std::span<const std::uint32_t> state) const;
  std::span<const std::uint32_t> robot_state(std::span<const std::uint32_t> state, std::size_t follower) const {
    return state.subspan(offsets_[follower], loops_[follower]->word_count());
  }
  std::string state_text(std::span<const std::uint32_t> state) const;

 private:
  // What a link carries now: objects of the receiver's model, and the
  // message as a bitmask over the sender's sendable objects (or 1 for a leader).
  bool message(std::span<const std::uint32_t> state, std::size_t link, std::vector<model::ObjectId>& objects,
               std::uint32_t& code) const;

  Scenario scenario_;
  std::vector<std::unique_ptr<RobotLoop>> loops_;
  std::vector<std::int32_t> follower_of_;
  std::vector<std::size_t> robot_of_;
  std::vector<std::uint32_t> offsets_;
  std::vector<std::uint32_t> up_word_, last_word_;
  std::vector<std::vector<model::ObjectId>> leader_objects_;  // per link from a leader: in the receiver's model
  Delivery delivery_ = Delivery::every_reception;
  std::uint32_t words_ = 0;
  std::vector<std::vector<std::uint32_t>> successors_;
  std::vector<SwarmRecord> records_;
};

}  // namespace xpmc::kilobot
