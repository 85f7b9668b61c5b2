#include "xpmc/kilobot_abstraction/scenario.hpp"

#include "toml_reader.hpp"

namespace xpmc::kilobot {

namespace {

class ScenarioReader : TomlReader {
 public:
  ScenarioReader(const model::SourceFile& file, model::Diagnostics& d) : TomlReader(file, d, "scenario-value") {}

  std::optional<Scenario> read() {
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
      } else {
        error(&value, fmt::format("unknown key '{}' (a scenario has name, messages, rate, slow, delivery, then, "
                                  "[answers] and [[tick]])",
                                  k));
      }
    }
    if (s.after != AfterSequence::free && s.sequence.empty()) {
      error(t.get("then"), "'then' needs a sequence: give the ticks as [[tick]] tables");
    }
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
