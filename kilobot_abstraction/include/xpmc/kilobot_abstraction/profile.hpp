// The control alphabet of a robot running an XP colony (semantics.md
// section 7): which agents the input module answers and with what, which
// agents drive the motors and the LED and what each of their objects means,
// how messages travel. The built-in profile is the Lulu Kilobot firmware's;
// a profile file (TOML, docs/kilobot.md) replaces or extends it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/validate.hpp"

namespace xpmc::kilobot {

enum class Motion : std::uint8_t { stop, straight, left, right };
enum class Colour : std::uint8_t { off, red, green, blue, white };
/// Whether a neighbour heard again with the same message adds its objects
/// again (the segregation firmware, built without the per-neighbour CRC
/// filter) or only a changed message counts.
enum class Delivery : std::uint8_t { every_reception, changed_only };

std::string_view to_string(Motion m) noexcept;
std::string_view to_string(Colour c) noexcept;
std::string_view to_string(Delivery d) noexcept;
std::optional<Motion> parse_motion(std::string_view text) noexcept;
std::optional<Colour> parse_colour(std::string_view text) noexcept;
std::optional<Delivery> parse_delivery(std::string_view text) noexcept;

/// The input module replaces `request`, held by `agent`, by one of
/// `responses` (which one is an input of the tick). A response may end in
/// `*`: one object per robot id (`S_*` is S_0, S_1, ...).
struct InputAnswer {
  std::string agent;
  std::string request;
  std::vector<std::string> responses;
  friend bool operator==(const InputAnswer&, const InputAnswer&) = default;
};

template <typename Meaning>
struct OutputObject {
  std::string object;
  Meaning meaning;
  friend bool operator==(const OutputObject&, const OutputObject&) = default;
};

/// A name a profile file wrote, and where: what RobotLoop resolves against
/// the colony in the loop (an agent the colony lacks is an error, an object
/// it never mentions a warning; docs/kilobot.md).
struct ProfileName {
  enum class Role : std::uint8_t {
    motion_agent,    // [motion] agent
    led_agent,       // [led] agent
    input_agent,     // [[input]] agent
    input_request,   // [[input]] request
    input_response,  // one of [[input]] responses (may end in '*')
    motion_object,   // a key of [motion] objects
    led_object,      // a key of [led] objects
    end_object,      // end
  };
  Role role;
  std::string name;
  model::SourceRange where;
  std::string agent;  // input_request and input_response: the [[input]]'s agent
};

struct Profile {
  std::string name;  // "kilobot" for the built-in one, else the file's
  std::vector<InputAnswer> inputs;
  std::string motion_agent;  // empty: the robot has no motion agent
  std::vector<OutputObject<Motion>> motion_objects;
  std::string led_agent;     // empty: no LED agent
  std::vector<OutputObject<Colour>> led_objects;
  std::string end_object = "END";          // in out_global_env: send what is there
  std::uint32_t message_id_limit = 56;     // 7 payload bytes as a bitmask: ids below this travel
  std::uint32_t count_limit = 255;         // the firmware's uint8_t counts
  Delivery delivery = Delivery::every_reception;
  /// The file the profile was read from (none for the built-in one) and the
  /// names it wrote there, so that a name the colony lacks is reported in
  /// the profile's file. Equality ignores both.
  std::shared_ptr<const model::SourceFile> file;
  std::vector<ProfileName> written;
  friend bool operator==(const Profile& a, const Profile& b) {
    return a.name == b.name && a.inputs == b.inputs && a.motion_agent == b.motion_agent &&
           a.motion_objects == b.motion_objects && a.led_agent == b.led_agent && a.led_objects == b.led_objects &&
           a.end_object == b.end_object && a.message_id_limit == b.message_id_limit &&
           a.count_limit == b.count_limit && a.delivery == b.delivery;
  }

  /// What validation must assume the input module brings (model/validate.hpp).
  std::vector<model::ExternalInput> external_inputs() const;
  const InputAnswer* input_for(std::string_view agent, std::string_view request) const;
  std::optional<Motion> motion_of(std::string_view object) const;
  std::optional<Colour> colour_of(std::string_view object) const;
};

/// The Lulu Kilobot firmware (semantics.md section 7): msg_distance answers
/// d_all with S_all or B_all and d_next with S_<id>, B_<id> or B_all;
/// light_sensor answers l with l_S or l_B; timer turns t_start into T_ON and
/// T_ON into T_I; motion holds m_0 m_S m_L m_R (stop, straight, left,
/// right) and led_rgb c_0 c_R c_G c_B c_W (off, red, green, blue, white);
/// END sends out_global_env; ids below 56 travel; counts are uint8_t; every
/// reception counts.
const Profile& builtin_profile();

/// Reads a profile file. `extends = "kilobot"` (the default) starts from
/// the built-in profile, whose entries the file's replace or add to;
/// `extends = "none"` starts empty. Errors are reported at their line and
/// column; nothing is returned then. The names the file writes are checked
/// only once a loop puts the profile beside a colony (RobotLoop).
std::optional<Profile> parse_profile(const model::SourceFile& file, model::Diagnostics& diagnostics);

}  // namespace xpmc::kilobot
