#include "xpmc/kilobot_abstraction/scenario.hpp"

#include "toml_reader.hpp"

namespace xpmc::kilobot {

namespace {

class ScenarioReader : TomlReader {
 public:
  ScenarioReader(const model::SourceFile& file, model::Diagnostics& d) : TomlReader(file, d, "scenario-value") {}

  std::optional<Scenario> read() {
    if (!text_ok("scenario-syntax")) return std::nullopt;
    auto parsed = toml::parse(std::string_view(file_.text()), file_.name());
    if (!parsed) {
      const auto& e = parsed.error();
      d_.error("scenario-syntax", at(e.source().begin), std::string(e.description()));
      return std::nullopt;
    }
    const toml::table& t = parsed.table();
    Scenario s;
    s.name = file_.name();
    for (const auto& [key, value] : t) {
      const std::string_view k = key.str();
      if (k == "name") {
        if (auto v = string_value(value, k)) s.name = *v;
      } else if (k == "messages") {
        s.where_messages = at(value.source().begin);
        const toml::array* a = value.as_array();
        if (!a || a->empty()) {
          error(&value, "'messages' must be a non-empty array of sets, e.g. [[], [\"R\"], [\"G\"]]");
          continue;
        }
        std::vector<std::vector<std::string>> sets;
        for (const auto& item : *a) {
          if (auto set = object_set(item, "each set in 'messages'")) sets.push_back(std::move(*set));
        }
        s.message_sets = std::move(sets);
      } else if (k == "then") {
        if (auto v = string_value(value, k)) {
          if (*v == "free") {
            s.after = AfterSequence::free;
          } else if (*v == "repeat") {
            s.after = AfterSequence::repeat;
          } else if (*v == "silent") {
            s.after = AfterSequence::silent;
          } else {
            error(&value, fmt::format("'then' is \"free\", \"repeat\" or \"silent\", not \"{}\"", *v));
          }
        }
      } else if (k == "rate") {
        read_rate(value, s);
      } else if (k == "slow") {
        if (auto b = value.value_exact<bool>()) {
          s.slow = *b;
        } else {
          error(&value, "'slow' must be true or false");
        }
      } else if (k == "delivery") {
        if (auto v = string_value(value, k)) {
          if (auto dv = parse_delivery(*v)) {
            s.delivery = *dv;
          } else {
            error(&value, fmt::format("'delivery' is \"every-reception\" or \"changed-only\", not \"{}\"", *v));
          }
        }
      } else if (k == "answers") {
        s.where_answers = at(value.source().begin);
        const toml::table* a = value.as_table();
        if (!a) {
          error(&value, "'answers' must be a table: write it as [answers] with REQUEST = [\"RESPONSE\", ...]");
          continue;
        }
        for (const auto& [request, responses] : *a) {
          auto list = strings(responses, "the answers to a request");
          if (!list.empty()) s.answers.emplace_back(std::string(request.str()), std::move(list));
        }
      } else if (k == "tick") {
        read_ticks(value, s);
      } else if (k == "robot") {
        read_robots(value, s);
      } else if (k == "links" || k == "movable_links") {
        read_links(value, s, k == "movable_links");
      } else if (k == "hearing") {
        if (auto v = string_value(value, k)) {
          if (*v == "sometimes") {
            s.hearing = Hearing::sometimes;
          } else if (*v == "always") {
            s.hearing = Hearing::always;
          } else {
            error(&value, fmt::format("'hearing' is \"sometimes\" or \"always\", not \"{}\"", *v));
          }
        }
      } else {
        error(&value, fmt::format("unknown key '{}' (a scenario has name, messages, rate, slow, delivery, then, "
                                  "hearing, links, movable_links, [answers], [[tick]] and [[robot]])",
                                  k));
      }
    }
    if (s.after != AfterSequence::free && s.sequence.empty()) {
      error(t.get("then"), "'then' needs a sequence: give the ticks as [[tick]] tables");
    }
    check_swarm(t, s);
    if (d_.has_errors()) return std::nullopt;
    return s;
  }

 private:
  // A set of objects: an array of distinct names, possibly empty.
  std::optional<std::vector<std::string>> object_set(const toml::node& n, std::string_view what) {
    const toml::array* a = n.as_array();
    if (!a) {
      error(&n, fmt::format("{} must be an array of object names", what));
      return std::nullopt;
    }
    std::vector<std::string> out;
    for (const auto& item : *a) {
      auto s = string_value(item, what);
      if (!s) return std::nullopt;
      if (std::find(out.begin(), out.end(), *s) != out.end()) {
        error(&item, fmt::format("'{}' is twice in the same set", *s));
        return std::nullopt;
      }
      out.push_back(*s);
    }
    return out;
  }

  void read_rate(const toml::node& value, Scenario& s) {
    const toml::table* t = value.as_table();
    if (!t || !t->get("at_most") || !t->get("per")) {
      error(&value, "'rate' must be a table { at_most = M, per = W }: at most M ticks with messages in W ticks");
      return;
    }
    RateLimit r;
    bool ok = true;
    for (const auto& [key, v] : *t) {
      if (key.str() == "at_most") {
        if (auto n = integer_value(v, "at_most", 0, 24)) r.at_most = static_cast<std::uint32_t>(*n); else ok = false;
      } else if (key.str() == "per") {
        if (auto n = integer_value(v, "per", 1, 24)) r.per = static_cast<std::uint32_t>(*n); else ok = false;
      } else {
        error(&v, fmt::format("unknown key '{}' in 'rate' (at_most, per)", key.str()));
        ok = false;
      }
    }
    if (ok && r.at_most > r.per) {
      error(&value, fmt::format("'at_most' ({}) is more than 'per' ({}): the limit would allow everything",
                                r.at_most, r.per));
      ok = false;
    }
    if (ok) s.rate = r;
  }

  // [[robot]] tables: role = "follower" | "leader"; a leader's sends and led.
  void read_robots(const toml::node& value, Scenario& s) {
    const toml::array* list = value.as_array();
    if (!list || !list->is_array_of_tables()) {
      error(&value, "'robot' must be an array of tables: write each as [[robot]]");
      return;
    }
    for (const auto& item : *list) {
      const toml::table& t = *item.as_table();
      SwarmRobot r;
      r.where = at(item.source().begin);
      const toml::node* role = t.get("role");
      const auto role_text = role ? role->value<std::string>() : std::nullopt;
      if (!role_text || (*role_text != "follower" && *role_text != "leader")) {
        error(role ? role : &item, "each [[robot]] needs role = \"follower\" (runs the colony) or \"leader\"");
        continue;
      }
      r.leader = *role_text == "leader";
      for (const auto& [key, v] : t) {
        if (key.str() == "role") continue;
        if (key.str() == "sends" && r.leader) {
          if (auto set = object_set(v, "'sends'")) r.sends = std::move(*set);
        } else if (key.str() == "led" && r.leader) {
          auto c = v.value<std::string>();
          auto colour = c ? parse_colour(*c) : std::nullopt;
          if (!colour) {
            error(&v, "'led' is one of off, red, green, blue, white");
          } else {
            r.led = *colour;
          }
        } else {
          error(&v, fmt::format("unknown key '{}' in a {} [[robot]] ({})", key.str(), *role_text,
                                r.leader ? "role, sends, led" : "role"));
        }
      }
      s.robots.push_back(std::move(r));
    }
  }

  // links = [[FROM, TO], ...]: TO hears FROM.
  void read_links(const toml::node& value, Scenario& s, bool movable) {
    const toml::array* list = value.as_array();
    if (!list) {
      error(&value, "links are an array of [FROM, TO] pairs of robot indices: TO hears FROM");
      return;
    }
    for (const auto& item : *list) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2 || !pair->get(0)->value_exact<std::int64_t>() ||
          !pair->get(1)->value_exact<std::int64_t>()) {
        error(&item, "a link is a pair [FROM, TO] of robot indices");
        continue;
      }
      Link l;
      const auto from = *pair->get(0)->value_exact<std::int64_t>(), to = *pair->get(1)->value_exact<std::int64_t>();
      if (from < 0 || to < 0 || from > 255 || to > 255) {
        error(&item, "robot indices run from 0 to 255");
        continue;
      }
      l.from = static_cast<std::uint32_t>(from);
      l.to = static_cast<std::uint32_t>(to);
      l.movable = movable;
      l.where = at(item.source().begin);
      s.links.push_back(l);
    }
  }

  void check_swarm(const toml::table& t, const Scenario& s) {
    if (s.robots.empty()) {
      if (!s.links.empty()) error(t.get("links") ? t.get("links") : t.get("movable_links"), "links need [[robot]]s");
      return;
    }
    for (const char* key : {"messages", "tick", "then"}) {
      if (t.get(key)) {
        error(t.get(key), fmt::format("'{}' is for one robot; in a swarm, messages come from the links", key));
      }
    }
    if (std::none_of(s.robots.begin(), s.robots.end(), [](const SwarmRobot& r) { return !r.leader; })) {
      error(t.get("robot"), "a swarm needs at least one follower");
    }
    for (std::size_t i = 0; i < s.links.size(); ++i) {
      const Link& l = s.links[i];
      if (l.from >= s.robots.size() || l.to >= s.robots.size()) {
        d_.error(code_, l.where,
                 fmt::format("link [{}, {}] names a robot past the last one ({})", l.from, l.to, s.robots.size() - 1));
      } else if (l.from == l.to) {
        d_.error(code_, l.where, fmt::format("robot {} cannot hear itself", l.from));
      } else if (s.robots[l.to].leader) {
        d_.error(code_, l.where, fmt::format("robot {} is a leader: it listens to nobody", l.to));
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (s.links[j].from == l.from && s.links[j].to == l.to) {
          d_.error(code_, l.where, fmt::format("link [{}, {}] is given twice", l.from, l.to));
        }
      }
    }
  }

  void read_ticks(const toml::node& value, Scenario& s) {
    const toml::array* list = value.as_array();
    if (!list || !list->is_array_of_tables()) {
      error(&value, "'tick' must be an array of tables: write each as [[tick]]");
      return;
    }
    for (const auto& item : *list) {
      const toml::table& t = *item.as_table();
      TickSpec tick;
      tick.where = at(item.source().begin);
      for (const auto& [key, v] : t) {
        if (key.str() == "messages") {
          if (auto set = object_set(v, "'messages' of a tick")) tick.messages = std::move(*set);
        } else if (key.str() == "answers") {
          const toml::table* a = v.as_table();
          if (!a) {
            error(&v, "'answers' of a tick must be a table { REQUEST = \"RESPONSE\" }");
            continue;
          }
          for (const auto& [request, response] : *a) {
            if (auto r = string_value(response, "an answer")) tick.answers.emplace_back(std::string(request.str()), *r);
          }
        } else {
          error(&v, fmt::format("unknown key '{}' in [[tick]] (messages, answers)", key.str()));
        }
      }
      s.sequence.push_back(std::move(tick));
    }
  }
};

}  // namespace

std::optional<Scenario> parse_scenario(const model::SourceFile& file, model::Diagnostics& diagnostics) {
  return ScenarioReader(file, diagnostics).read();
}

}  // namespace xpmc::kilobot
