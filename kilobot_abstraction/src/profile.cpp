#include "xpmc/kilobot_abstraction/profile.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include <fmt/format.h>

#include "toml_reader.hpp"

namespace xpmc::kilobot {

namespace {

template <typename E, std::size_t N>
using Names = std::array<std::pair<E, std::string_view>, N>;

constexpr Names<Motion, 4> kMotions{{{Motion::stop, "stop"},
                                     {Motion::straight, "straight"},
                                     {Motion::left, "left"},
                                     {Motion::right, "right"}}};
constexpr Names<Colour, 5> kColours{{{Colour::off, "off"},
                                     {Colour::red, "red"},
                                     {Colour::green, "green"},
                                     {Colour::blue, "blue"},
                                     {Colour::white, "white"}}};
constexpr Names<Delivery, 2> kDeliveries{{{Delivery::every_reception, "every-reception"},
                                          {Delivery::changed_only, "changed-only"}}};

template <typename E, std::size_t N>
std::string_view name_of(const Names<E, N>& names, E value) noexcept {
  for (const auto& [v, n] : names) {
    if (v == value) return n;
  }
  return "?";
}

template <typename E, std::size_t N>
std::optional<E> value_of(const Names<E, N>& names, std::string_view text) noexcept {
  for (const auto& [v, n] : names) {
    if (n == text) return v;
  }
  return std::nullopt;
}

template <typename E, std::size_t N>
std::string all_names(const Names<E, N>& names) {
  std::string out;
  for (const auto& [v, n] : names) out += fmt::format("{}{}", out.empty() ? "" : ", ", n);
  return out;
}

}  // namespace

std::string_view to_string(Motion m) noexcept { return name_of(kMotions, m); }
std::string_view to_string(Colour c) noexcept { return name_of(kColours, c); }
std::string_view to_string(Delivery d) noexcept { return name_of(kDeliveries, d); }
std::optional<Motion> parse_motion(std::string_view text) noexcept { return value_of(kMotions, text); }
std::optional<Colour> parse_colour(std::string_view text) noexcept { return value_of(kColours, text); }
std::optional<Delivery> parse_delivery(std::string_view text) noexcept { return value_of(kDeliveries, text); }

std::vector<model::ExternalInput> Profile::external_inputs() const {
  std::vector<model::ExternalInput> out;
  for (const auto& in : inputs) out.push_back({in.agent, in.request, in.responses});
  return out;
}

const InputAnswer* Profile::input_for(std::string_view agent, std::string_view request) const {
  for (const auto& in : inputs) {
    if (in.agent == agent && in.request == request) return &in;
  }
  return nullptr;
}

std::optional<Motion> Profile::motion_of(std::string_view object) const {
  for (const auto& o : motion_objects) {
    if (o.object == object) return o.meaning;
  }
  return std::nullopt;
}

std::optional<Colour> Profile::colour_of(std::string_view object) const {
  for (const auto& o : led_objects) {
    if (o.object == object) return o.meaning;
  }
  return std::nullopt;
}

const Profile& builtin_profile() {
  static const Profile profile = [] {
    Profile p;
    p.name = "kilobot";
    // The same input module the validator assumes (model/validate.hpp).
    for (const auto& in : model::kilobot_input_layer()) p.inputs.push_back({in.agent, in.request, in.responses});
    p.motion_agent = "motion";
    p.motion_objects = {{"m_0", Motion::stop}, {"m_S", Motion::straight}, {"m_L", Motion::left}, {"m_R", Motion::right}};
    p.led_agent = "led_rgb";
    p.led_objects = {{"c_0", Colour::off},
                     {"c_R", Colour::red},
                     {"c_G", Colour::green},
                     {"c_B", Colour::blue},
                     {"c_W", Colour::white}};
    return p;
  }();
  return profile;
}

namespace {

// Reading a profile file: every value is checked for its type, and every
// problem reported at the value's position in the file.
class ProfileReader : TomlReader {
 public:
  ProfileReader(const model::SourceFile& file, model::Diagnostics& d) : TomlReader(file, d, "profile-value") {}

  std::optional<Profile> read() {
    if (!text_ok("profile-syntax")) return std::nullopt;
    auto parsed = toml::parse(std::string_view(file_.text()), file_.name());
    if (!parsed) {
      const auto& e = parsed.error();
      d_.error("profile-syntax", at(e.source().begin), std::string(e.description()));
      return std::nullopt;
    }
    const toml::table& t = parsed.table();
    Profile p;
    const std::string extends = string_or(t, "extends", "kilobot");
    if (extends == "kilobot") {
      p = builtin_profile();
    } else if (extends != "none") {
      error(t.get("extends"), fmt::format("'extends' is \"kilobot\" or \"none\", not \"{}\"", extends));
    }
    p.name = file_.name();
    p.file = std::make_shared<const model::SourceFile>(file_);
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "extends") continue;
      if (k == "delivery") {
        if (auto s = string_value(value, k)) {
          if (auto dv = parse_delivery(*s)) {
            p.delivery = *dv;
          } else {
            error(&value, fmt::format("'delivery' is one of {}, not \"{}\"", all_names(kDeliveries), *s));
          }
        }
      } else if (k == "end") {
        if (auto s = string_value(value, k)) {
          p.end_object = *s;
          wrote(p, ProfileName::Role::end_object, *s, value);
        }
      } else if (k == "message_id_limit") {
        if (auto n = integer_value(value, k, 1, 256)) p.message_id_limit = static_cast<std::uint32_t>(*n);
      } else if (k == "count_limit") {
        if (auto n = integer_value(value, k, 1, 0x7fffffff)) p.count_limit = static_cast<std::uint32_t>(*n);
      } else if (k == "input") {
        read_inputs(value, p);
      } else if (k == "motion") {
        read_output(value, "motion", p, ProfileName::Role::motion_agent, ProfileName::Role::motion_object,
                    p.motion_agent, p.motion_objects, kMotions);
      } else if (k == "led") {
        read_output(value, "led", p, ProfileName::Role::led_agent, ProfileName::Role::led_object, p.led_agent,
                    p.led_objects, kColours);
      } else {
        error(&value, fmt::format("unknown key '{}' (a profile has extends, delivery, end, message_id_limit, "
                                  "count_limit, [[input]], [motion] and [led])",
                                  k));
      }
    }
    if (d_.has_errors()) return std::nullopt;
    // in the order of the file (toml++ keeps a table's keys sorted)
    std::stable_sort(p.written.begin(), p.written.end(), [](const ProfileName& a, const ProfileName& b) {
      return a.where.begin.offset < b.where.begin.offset;
    });
    return p;
  }

 private:
  // [[input]] tables: agent, request, responses. One for an (agent, request)
  // pair the profile already has replaces its responses.
  void read_inputs(const toml::node& value, Profile& p) {
    const toml::array* list = value.as_array();
    if (!list || !list->is_array_of_tables()) {
      error(&value, "'input' must be an array of tables: write each as [[input]]");
      return;
    }
    for (const auto& item : *list) {
      const toml::table& t = *item.as_table();
      InputAnswer in;
      bool ok = true;
      for (const char* key : {"agent", "request", "responses"}) {
        if (!t.get(key)) {
          error(&item, fmt::format("this [[input]] has no '{}'", key));
          ok = false;
        }
      }
      for (const auto& [key, v] : t) {
        if (key.str() != "agent" && key.str() != "request" && key.str() != "responses") {
          error(&v, fmt::format("unknown key '{}' in [[input]] (agent, request, responses)", key.str()));
          ok = false;
        }
      }
      if (!ok) continue;
      auto agent = string_value(*t.get("agent"), "agent");
      auto request = string_value(*t.get("request"), "request");
      in.responses = strings(*t.get("responses"), "responses");
      if (!agent || !request || in.responses.empty()) continue;
      in.agent = *agent;
      in.request = *request;
      wrote(p, ProfileName::Role::input_agent, in.agent, *t.get("agent"));
      wrote(p, ProfileName::Role::input_request, in.request, *t.get("request"), in.agent);
      const toml::array* responses = t.get("responses")->as_array();
      for (std::size_t i = 0; i < responses->size(); ++i) {
        if (auto r = responses->get(i)->value<std::string>()) {
          wrote(p, ProfileName::Role::input_response, *r, *responses->get(i), in.agent);
        }
      }
      auto it = std::find_if(p.inputs.begin(), p.inputs.end(),
                             [&](const InputAnswer& x) { return x.agent == in.agent && x.request == in.request; });
      if (it != p.inputs.end()) {
        *it = std::move(in);
      } else {
        p.inputs.push_back(std::move(in));
      }
    }
  }

  // [motion] / [led]: agent, and objects = { OBJECT = "meaning", ... }, which
  // replace the profile's objects for that output when given.
  void wrote(Profile& p, ProfileName::Role role, const std::string& name, const toml::node& where,
             std::string agent = {}) {
    p.written.push_back(ProfileName{role, name, range_of(where), std::move(agent)});
  }
  void wrote(Profile& p, ProfileName::Role role, const std::string& name, const toml::key& where) {
    p.written.push_back(ProfileName{role, name, range_of(where), {}});
  }

  template <typename E, std::size_t N>
  void read_output(const toml::node& value, std::string_view what, Profile& p, ProfileName::Role agent_role,
                   ProfileName::Role object_role, std::string& agent, std::vector<OutputObject<E>>& objects,
                   const Names<E, N>& names) {
    const toml::table* t = value.as_table();
    if (!t) {
      error(&value, fmt::format("'{}' must be a table: write it as [{}]", what, what));
      return;
    }
    for (const auto& [key, v] : *t) {
      if (key.str() == "agent") {
        if (auto s = string_value(v, "agent")) {
          agent = *s;
          wrote(p, agent_role, *s, v);
        }
      } else if (key.str() == "objects") {
        const toml::table* o = v.as_table();
        if (!o || o->empty()) {
          error(&v, "'objects' must be a table of OBJECT = \"meaning\"");
          continue;
        }
        std::vector<OutputObject<E>> read;
        for (const auto& [object, meaning] : *o) {
          auto s = meaning.template value<std::string>();
          auto m = s ? value_of(names, *s) : std::nullopt;
          if (!m) {
            error(&meaning, fmt::format("the meaning of '{}' is one of {}", object.str(), all_names(names)));
            continue;
          }
          read.push_back(OutputObject<E>{std::string(object.str()), *m});
          wrote(p, object_role, std::string(object.str()), object);
        }
        objects = std::move(read);
      } else {
        error(&v, fmt::format("unknown key '{}' in [{}] (agent, objects)", key.str(), what));
      }
    }
  }

};

}  // namespace

std::optional<Profile> parse_profile(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  return ProfileReader(file, diagnostics).read();
}

}  // namespace xpmc::kilobot
