// Scenarios: what a robot's environment may do, as restrictions on the
// inputs of each tick (docs/kilobot.md). Without one, any set of the
// objects the colony can receive may arrive in a tick and every sensor
// request may get any of its answers. A scenario is read from a TOML file;
// its object names are resolved against a model by RobotLoop.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"

namespace xpmc::kilobot {

/// At most `at_most` ticks with a message in any `per` consecutive ticks.
struct RateLimit {
  std::uint32_t at_most = 1;
  std::uint32_t per = 1;
  friend bool operator==(const RateLimit&, const RateLimit&) = default;
};

/// One tick of a fixed sequence: exactly these objects arrive, and a
/// request held that tick gets the answer given for it (others stay free).
struct TickSpec {
  std::vector<std::string> messages;
  std::vector<std::pair<std::string, std::string>> answers;  // (request, response)
  model::SourceRange where;
  friend bool operator==(const TickSpec& a, const TickSpec& b) {
    return a.messages == b.messages && a.answers == b.answers;
  }
};

/// What follows a fixed sequence: free inputs (within the rest of the
/// scenario), the sequence again from its start, or no message any more.
enum class AfterSequence : std::uint8_t { free, repeat, silent };

/// A robot of a swarm: a follower runs the colony (with its index as its
/// `%id`); a leader runs nothing and broadcasts `sends` forever.
struct SwarmRobot {
  bool leader = false;
  std::vector<std::string> sends;
  Colour led = Colour::off;
  model::SourceRange where;
  friend bool operator==(const SwarmRobot& a, const SwarmRobot& b) {
    return a.leader == b.leader && a.sends == b.sends && a.led == b.led;
  }
};

/// `to` hears `from`. A movable link may drop, and come back, in a tick
/// in which either end moves (its motion is not stop).
struct Link {
  std::uint32_t from = 0, to = 0;
  bool movable = false;
  model::SourceRange where;
  friend bool operator==(const Link& a, const Link& b) {
    return a.from == b.from && a.to == b.to && a.movable == b.movable;
  }
};

/// Whether a message on a link arrives in a tick: maybe (robots send about
/// twice a second, the loop runs far more often) or in every tick.
enum class Hearing : std::uint8_t { sometimes, always };

struct Scenario {
  std::string name;
  /// The sets of objects that may arrive in one (free) tick; none given:
  /// every subset of what the colony can receive.
  std::optional<std::vector<std::vector<std::string>>> message_sets;
  std::vector<TickSpec> sequence;
  AfterSequence after = AfterSequence::free;
  /// Per request object, the answers the input module may give.
  std::vector<std::pair<std::string, std::vector<std::string>>> answers;
  std::optional<RateLimit> rate;
  /// Messages arrive, and sensor answers change, only while the robot is
  /// quiet (a tick without messages would change nothing).
  bool slow = false;
  std::optional<Delivery> delivery;  // replaces the profile's
  /// A swarm: its robots (robot i has id i) and who hears whom. Empty: one
  /// robot, whose messages come from `message_sets` / `sequence`.
  std::vector<SwarmRobot> robots;
  std::vector<Link> links;
  Hearing hearing = Hearing::sometimes;
  model::SourceRange where_messages, where_answers;
  bool swarm() const noexcept { return !robots.empty(); }
  /// What each follower's own loop keeps of a swarm scenario: the answers,
  /// the rate limit, the slow environment, the delivery (its messages come
  /// from the links, not from message sets or a sequence).
  Scenario follower_part() const {
    Scenario own = *this;
    own.robots.clear();
    own.links.clear();
    own.message_sets.reset();
    own.sequence.clear();
    return own;
  }
  friend bool operator==(const Scenario& a, const Scenario& b) {
    return a.name == b.name && a.message_sets == b.message_sets && a.sequence == b.sequence && a.after == b.after &&
           a.answers == b.answers && a.rate == b.rate && a.slow == b.slow && a.delivery == b.delivery &&
           a.robots == b.robots && a.links == b.links && a.hearing == b.hearing;
  }
};

/// Reads a scenario file; errors at their line and column (`scenario-syntax`,
/// `scenario-value`), and nothing is returned then.
std::optional<Scenario> parse_scenario(const model::SourceFile& file, model::Diagnostics& diagnostics);

}  // namespace xpmc::kilobot
