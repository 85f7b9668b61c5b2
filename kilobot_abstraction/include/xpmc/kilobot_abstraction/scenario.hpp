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
  model::SourceRange where_messages, where_answers;
  friend bool operator==(const Scenario& a, const Scenario& b) {
    return a.name == b.name && a.message_sets == b.message_sets && a.sequence == b.sequence && a.after == b.after &&
           a.answers == b.answers && a.rate == b.rate && a.slow == b.slow && a.delivery == b.delivery;
  }
};

/// Reads a scenario file; errors at their line and column (`scenario-syntax`,
/// `scenario-value`), and nothing is returned then.
std::optional<Scenario> parse_scenario(const model::SourceFile& file, model::Diagnostics& diagnostics);

}  // namespace xpmc::kilobot
