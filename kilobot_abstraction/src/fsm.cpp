// Event-driven FSMs (fsm.hpp): the queries on a machine, one tick of it
// (react), and the reader of the file format of docs/fsm.md.
#include "xpmc/kilobot_abstraction/fsm.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "toml_reader.hpp"
#include "xpmc/model/suggest.hpp"

namespace xpmc::kilobot {

// ---------------------------------------------------------------------------
// Queries

std::optional<FsmObject> Fsm::find_object(std::string_view name) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i] == name) return static_cast<FsmObject>(i);
  }
  return std::nullopt;
}

std::optional<std::uint32_t> Fsm::find_state(std::string_view name) const {
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].name == name) return static_cast<std::uint32_t>(i);
  }
  return std::nullopt;
}

std::optional<std::uint32_t> Fsm::find_event(std::string_view name) const {
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].name == name) return static_cast<std::uint32_t>(i);
  }
  return std::nullopt;
}

namespace {

void sort_unique(std::vector<FsmObject>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

}  // namespace

std::vector<FsmObject> Fsm::receivable() const {
  std::vector<FsmObject> out;
  for (const auto& e : events) {
    if (e.kind == FsmEvent::Kind::message) out.push_back(e.object);
  }
  sort_unique(out);
  return out;
}

std::vector<FsmObject> Fsm::sendable() const {
  std::vector<FsmObject> out;
  const auto add = [&out](const FsmAction& a) {
    if (a.broadcast) out.insert(out.end(), a.broadcast->begin(), a.broadcast->end());
  };
  for (const auto& s : states) add(s.action);
  for (const auto& t : transitions) add(t.action);
  sort_unique(out);
  return out;
}

FsmAction effective_action(const Fsm& fsm, const FsmTransition& transition, std::uint32_t target) {
  FsmAction a = fsm.states.at(target).action;
  if (transition.action.led) a.led = transition.action.led;
  if (!transition.action.motion.empty()) a.motion = transition.action.motion;
  if (transition.action.broadcast) a.broadcast = transition.action.broadcast;
  return a;
}

// ---------------------------------------------------------------------------
// One tick

namespace {

constexpr std::uint64_t kMaxWeight = std::numeric_limits<std::uint32_t>::max();

std::uint64_t total_of(const std::vector<FsmWeighted>& choices) {
  std::uint64_t sum = 0;
  for (const auto& c : choices) sum += c.weight;
  return sum;
}

// The common denominator of a transition's outcomes: the targets' total
// times the least common multiple of the motion totals of the targets'
// actions (a target with a fixed or kept motion counts 1), so every outcome
// weight is an integer over it. Zero when a total is zero (a machine built
// by hand with zero weights); more than kMaxWeight when it does not fit.
std::uint64_t common_total(const Fsm& fsm, const FsmTransition& t) {
  const std::uint64_t targets = total_of(t.to);
  if (targets == 0 || targets > kMaxWeight) return targets > kMaxWeight ? kMaxWeight + 1 : 0;
  std::uint64_t motions = 1;
  for (const auto& target : t.to) {
    const auto& m = t.action.motion.empty() ? fsm.states.at(target.value).action.motion : t.action.motion;
    if (m.empty()) continue;
    const std::uint64_t mt = total_of(m);
    if (mt == 0) return 0;
    if (mt > kMaxWeight) return kMaxWeight + 1;
    motions = std::lcm(motions, mt);  // both at most 2^32 - 1: no overflow in lcm's a / gcd * b
    if (motions > kMaxWeight) return kMaxWeight + 1;
  }
  return targets * motions;  // both below 2^32: fits in 64 bits
}

bool same_outcome(const FsmReaction& a, const FsmReaction& b) {
  return a.next.state == b.next.state && a.next.event == b.next.event && a.transition == b.transition &&
         a.last_message == b.last_message && a.led == b.led && a.motion == b.motion && a.broadcast == b.broadcast;
}

bool guards_hold(const FsmTransition& t, std::span<const FsmObject> answers) {
  return std::all_of(t.guards.begin(), t.guards.end(),
                     [&](const FsmGuard& g) { return g.sensor < answers.size() && answers[g.sensor] == g.response; });
}

// The outcomes of a tick whose event is `event` and whose last message is
// `last`, appended to `out`.
void outcomes(const Fsm& fsm, const FsmStatus& now, std::optional<std::uint32_t> event, std::optional<FsmObject> last,
              std::span<const FsmObject> answers, std::vector<FsmReaction>& out) {
  FsmReaction base;
  base.next.state = now.state;
  base.next.event = fsm.latch ? event : std::nullopt;
  base.last_message = last;
  const FsmTransition* fired = nullptr;
  // The first transition in file order from this state on this event
  // whose guards hold.
  const auto fires = [&](std::size_t i) {
    const FsmTransition& t = fsm.transitions[i];
    if (t.event != *event || !guards_hold(t, answers)) return false;
    if (std::find(t.from.begin(), t.from.end(), now.state) == t.from.end()) return false;
    fired = &t;
    base.transition = static_cast<std::uint32_t>(i);
    return true;
  };
  if (event) {
    if (fsm.transitions_from.size() == fsm.states.size() && now.state < fsm.states.size()) {
      for (const std::uint32_t i : fsm.transitions_from[now.state]) {
        if (fires(i)) break;
      }
    } else {
      for (std::size_t i = 0; i < fsm.transitions.size(); ++i) {
        if (fires(i)) break;
      }
    }
  }
  if (!fired) {
    out.push_back(base);  // nothing changes: the state stays, the outputs are kept
    return;
  }
  const std::uint64_t total = common_total(fsm, *fired);
  if (total == 0 || total > kMaxWeight) {
    throw std::invalid_argument(
        fmt::format("the weights of FSM transition {} are zero or do not fit in 32 bits", *base.transition));
  }
  const std::uint64_t per_target = total / total_of(fired->to);
  std::vector<FsmReaction> family;
  std::vector<std::uint64_t> weights;
  const auto add = [&](FsmReaction r, std::uint64_t weight) {
    for (std::size_t i = 0; i < family.size(); ++i) {
      if (same_outcome(family[i], r)) {
        weights[i] += weight;
        return;
      }
    }
    family.push_back(std::move(r));
    weights.push_back(weight);
  };
  for (const FsmWeighted& target : fired->to) {
    const FsmAction a = effective_action(fsm, *fired, target.value);
    FsmReaction r = base;
    r.next.state = target.value;
    r.led = a.led;
    r.broadcast = a.broadcast;
    if (a.motion.empty()) {
      add(r, target.weight * per_target);
      continue;
    }
    const std::uint64_t per_motion = per_target / total_of(a.motion);
    for (const FsmWeighted& m : a.motion) {
      r.motion = static_cast<Motion>(m.value);
      add(r, std::uint64_t{target.weight} * m.weight * per_motion);
    }
  }
  // The smallest common total: 2, 1, 1 of 4 stays so, 2 of 2 becomes 1 of 1.
  std::uint64_t g = total;
  for (std::uint64_t w : weights) g = std::gcd(g, w);
  for (std::size_t i = 0; i < family.size(); ++i) {
    if (weights[i] == 0) continue;
    family[i].weight = static_cast<std::uint32_t>(weights[i] / g);
    family[i].total = static_cast<std::uint32_t>(total / g);
    out.push_back(std::move(family[i]));
  }
}

}  // namespace

std::vector<FsmReaction> react(const Fsm& fsm, const FsmStatus& now, std::span<const FsmObject> received,
                               std::span<const FsmObject> answers) {
  // The sensors are read after the messages are drained, so an event a
  // sensor raises replaces any message's; of several sensors, the last one
  // in Fsm::sensors order whose answer raises an event sets it.
  std::optional<std::uint32_t> sensed;
  for (std::uint32_t s = 0; s < fsm.sensors.size() && s < answers.size(); ++s) {
    for (std::size_t e = 0; e < fsm.events.size(); ++e) {
      const FsmEvent& ev = fsm.events[e];
      if (ev.kind == FsmEvent::Kind::answer && ev.sensor == s && ev.object == answers[s]) {
        sensed = static_cast<std::uint32_t>(e);
      }
    }
  }
  // Which received message was drained last is unknown: each one that
  // raises an event may be. Candidates are kept per resulting event (two
  // candidates leading to the same event lead to the same outcomes), with
  // the smallest such object as the last message, so the result does not
  // depend on the order of `received`.
  struct Candidate {
    std::optional<std::uint32_t> event;
    std::optional<FsmObject> last;
  };
  std::vector<Candidate> candidates;
  for (FsmObject object : received) {
    for (std::size_t e = 0; e < fsm.events.size(); ++e) {
      const FsmEvent& ev = fsm.events[e];
      if (ev.kind != FsmEvent::Kind::message || ev.object != object) continue;
      const std::optional<std::uint32_t> event = sensed ? sensed : std::optional(static_cast<std::uint32_t>(e));
      auto same =
          std::find_if(candidates.begin(), candidates.end(), [&](const Candidate& c) { return c.event == event; });
      if (same == candidates.end()) {
        candidates.push_back({event, object});
      } else if (object < *same->last) {
        same->last = object;
      }
    }
  }
  if (candidates.empty()) {
    candidates.push_back({sensed ? sensed : (fsm.latch ? now.event : std::nullopt), std::nullopt});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.last < b.last; });
  std::vector<FsmReaction> out;
  for (const Candidate& c : candidates) outcomes(fsm, now, c.event, c.last, answers, out);
  return out;
}

// ---------------------------------------------------------------------------
// The file format

namespace {

using Entry = std::pair<const toml::key*, const toml::node*>;

// toml++ keeps a table's keys sorted by name; the reader walks them in the
// order of the file so that choices, sensors and diagnostics keep it.
std::vector<Entry> in_file_order(const toml::table& t) {
  std::vector<Entry> out;
  for (const auto& [k, v] : t) out.emplace_back(&k, &v);
  std::stable_sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) {
    const auto& pa = a.first->source().begin;
    const auto& pb = b.first->source().begin;
    return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
  });
  return out;
}

constexpr std::array<std::string_view, 8> kRootKeys{"name",    "initial", "latch", "initial_event",
                                                    "sensors", "state",   "event", "transition"};
constexpr std::array<std::string_view, 4> kStateKeys{"name", "led", "motion", "broadcast"};
constexpr std::array<std::string_view, 4> kEventKeys{"name", "message", "sensor", "answer"};
constexpr std::array<std::string_view, 7> kTransitionKeys{"from", "on", "to", "guard", "led", "motion", "broadcast"};
constexpr std::string_view kColours = "off, red, green, blue, white";
constexpr std::string_view kMotions = "stop, straight, left, right";

class FsmReader : TomlReader {
 public:
  FsmReader(const model::SourceFile& file, model::Diagnostics& d, const model::StopCheck& stop)
      : TomlReader(file, d, "fsm-value"), stop_(stop) {}

  std::optional<Fsm> read() {
    if (!text_ok("fsm-syntax")) return std::nullopt;
    auto parsed = toml::parse(std::string_view(file_.text()), file_.name());
    if (!parsed) {
      const auto& e = parsed.error();
      d_.error("fsm-syntax", at(e.source().begin), std::string(e.description()));
      return std::nullopt;
    }
    stop_.now();
    const toml::table& root = parsed.table();
    fsm_.name = file_.name();
    const bool root_ok = known_keys(root, kRootKeys, "an FSM file");
    if (const toml::node* n = root.get("sensors")) read_sensors(*n);
    for_each_table(root, "event", [this](const toml::table& t) { read_event(t); });
    for_each_table(root, "state", [this](const toml::table& t) { read_state(t); });
    if (!root.get("state")) {
      typo_ = !root_ok;
      missing(file_start(), "the FSM has no states: give each as a [[state]] table");
    }
    if (const toml::node* n = root.get("name")) {
      if (auto s = string_value(*n, "name")) fsm_.name = *s;
    }
    if (const toml::node* n = root.get("latch")) {
      if (auto b = n->value_exact<bool>()) {
        fsm_.latch = *b;
      } else {
        d_.error("fsm-value", range_of(*n),
                 "'latch' must be true (the event is kept until another replaces it) "
                 "or false (a tick without a new event has none)");
      }
    }
    if (const toml::node* n = root.get("initial"); n && !fsm_.states.empty()) {
      if (auto s = state_ref(*n)) fsm_.initial = *s;
    } else if (!root.get("initial") && !fsm_.states.empty()) {
      typo_ = !root_ok;
      missing(file_start(), "the FSM has no 'initial' state: write e.g. initial = \"INIT\"");
    }
    if (const toml::node* n = root.get("initial_event")) {
      fsm_.initial_event = event_ref(*n);
      if (fsm_.initial_event && !fsm_.latch) {
        d_.warning("fsm-unused-initial-event", range_of(*n),
                   "the initial event is never used: with latch = false every tick starts without an event");
      }
    }
    for_each_table(root, "transition", [this](const toml::table& t) { read_transition(t); });
    if (d_.has_errors()) return std::nullopt;
    warn_unreachable_transitions();
    warn_unreachable_states();
    return std::move(fsm_);
  }

 private:
  // What the reader keeps about a transition for the warnings: where each
  // of its source states was named (nullptr: through "*"), and its `from`.
  struct TransitionSource {
    std::vector<std::pair<std::uint32_t, const toml::node*>> from;
    const toml::node* from_node = nullptr;
    bool star = false;
  };

  static model::SourceRange file_start() { return {}; }

  // Whether every key of `t` is one of `known`; each other one is an error
  // that suggests the nearest known key. A table with a typo gets no
  // "missing" errors (set typo_), which would only repeat it.
  bool known_keys(const toml::table& t, std::span<const std::string_view> known, std::string_view where) {
    bool ok = true;
    for (const auto& [k, v] : in_file_order(t)) ok = check_key(*k, known, where) && ok;
    typo_ = !ok;
    return ok;
  }
  void missing(model::SourceRange where, std::string message) {
    if (!typo_) d_.error("fsm-missing", where, std::move(message));
  }

  bool check_key(const toml::key& key, std::span<const std::string_view> known, std::string_view where) {
    const std::string_view k = key.str();
    if (std::find(known.begin(), known.end(), k) != known.end()) return true;
    const std::string hint = model::did_you_mean(k, known);
    std::string all;
    for (std::size_t i = 0; i < known.size(); ++i) {
      all += fmt::format("{}{}", i == 0 ? "" : i + 1 == known.size() ? " and " : ", ", known[i]);
    }
    d_.error("fsm-key", range_of(key),
             fmt::format("unknown key '{}' in {}{} (it has {})", k, where, hint, all));
    return false;
  }

  template <typename F>
  void for_each_table(const toml::table& root, std::string_view key, F&& read) {
    const toml::node* n = root.get(key);
    if (!n) return;
    const toml::array* list = n->as_array();
    if (!list || !list->is_array_of_tables()) {
      d_.error("fsm-value", range_of(*n),
               fmt::format("'{}' must be an array of tables: write each as [[{}]]", key, key));
      return;
    }
    for (const auto& item : *list) read(*item.as_table());
  }

  // A name: a non-empty string without blanks or control characters.
  std::optional<std::string> name_value(const toml::node& n, std::string_view what) {
    auto s = n.value<std::string>();
    if (!s || s->empty()) {
      d_.error("fsm-value", range_of(n), fmt::format("{} must be a non-empty string", what));
      return std::nullopt;
    }
    if (!valid_name(*s)) {
      d_.error("fsm-value", range_of(n), fmt::format("{} \"{}\" has a blank or a control character", what, *s));
      return std::nullopt;
    }
    return s;
  }
  static bool valid_name(std::string_view s) {
    return !s.empty() &&
           std::none_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) <= ' ' || c == '\x7f'; });
  }

  // Names are looked up in hash tables, never by a scan: a machine of a
  // million states reads in about linear time.
  FsmObject intern(const std::string& name) {
    const auto [it, inserted] = object_ids_.try_emplace(name, static_cast<FsmObject>(fsm_.objects.size()));
    if (inserted) fsm_.objects.push_back(name);
    return it->second;
  }
  std::optional<FsmObject> find_object(const std::string& name) const { return lookup(object_ids_, name); }
  std::optional<std::uint32_t> find_state(const std::string& name) const { return lookup(state_ids_, name); }
  std::optional<std::uint32_t> find_event(const std::string& name) const { return lookup(event_ids_, name); }
  std::optional<std::uint32_t> find_sensor(const std::string& request) const {
    const auto o = find_object(request);
    if (!o) return std::nullopt;
    const auto it = sensor_of_request_.find(*o);
    if (it == sensor_of_request_.end()) return std::nullopt;
    return it->second;
  }
  static std::optional<std::uint32_t> lookup(const std::unordered_map<std::string, std::uint32_t>& ids,
                                             const std::string& name) {
    const auto it = ids.find(name);
    if (it == ids.end()) return std::nullopt;
    return it->second;
  }
  void poll() { stop_.poll(); }

  std::string responses_of(std::uint32_t sensor) const {
    std::string out;
    for (FsmObject r : fsm_.sensors[sensor].responses)
      out += fmt::format("{}{}", out.empty() ? "" : ", ", fsm_.objects[r]);
    return out;
  }

  // [sensors]: REQUEST = ["RESPONSE", ...], in the order of the file.
  void read_sensors(const toml::node& n) {
    const toml::table* t = n.as_table();
    if (!t) {
      d_.error("fsm-value", range_of(n),
               "'sensors' must be a table: write it as [sensors] with "
               "REQUEST = [\"RESPONSE\", ...]");
      return;
    }
    for (const auto& [key, value] : in_file_order(*t)) {
      const std::string request(key->str());
      if (!valid_name(request)) {
        d_.error("fsm-value", range_of(*key),
                 fmt::format("the sensor request \"{}\" has a blank or a control "
                             "character",
                             request));
        continue;
      }
      const toml::array* a = value->as_array();
      if (!a || a->empty()) {
        d_.error("fsm-value", range_of(*value),
                 fmt::format("the answers of sensor '{}' must be a non-empty array of object names", request));
        continue;
      }
      FsmSensor s;
      s.where = range_of(*key);
      s.request = intern(request);
      std::unordered_set<FsmObject> answers;
      for (const auto& item : *a) {
        poll();
        auto r = name_value(item, "an answer");
        if (!r) continue;
        const FsmObject o = intern(*r);
        if (!answers.insert(o).second) {
          d_.error("fsm-duplicate", range_of(item),
                   fmt::format("'{}' is twice among the answers of '{}'", *r, request));
          continue;
        }
        s.responses.push_back(o);
      }
      // kept even when an answer was wrong, so that events and guards naming the sensor do not cascade
      sensor_of_request_.try_emplace(s.request, static_cast<std::uint32_t>(fsm_.sensors.size()));
      answers_.push_back(std::move(answers));
      fsm_.sensors.push_back(std::move(s));
    }
  }

  // [[event]]: name, and message = OBJECT or sensor = REQUEST with answer = RESPONSE.
  void read_event(const toml::table& t) {
    poll();
    known_keys(t, kEventKeys, "an [[event]]");
    const toml::node* name = t.get("name");
    if (!name) {
      missing(range_of(t), "an [[event]] needs a name, e.g. name = \"RECV_RED\"");
      return;
    }
    auto n = name_value(*name, "an event's name");
    if (!n) return;
    FsmEvent e;
    e.name = *n;
    e.where = range_of(*name);
    if (auto previous = find_event(e.name)) {
      d_.error("fsm-duplicate", e.where, fmt::format("event '{}' is defined twice", e.name))
          .notes.push_back({fsm_.events[*previous].where, "first defined here"});
      return;
    }
    const toml::node* message = t.get("message");
    const toml::node* sensor = t.get("sensor");
    const toml::node* answer = t.get("answer");
    bool ok = true;
    if (message) {
      if (sensor || answer) {
        d_.error("fsm-value", range_of(sensor ? *sensor : *answer),
                 fmt::format("event '{}' is raised by a message or by a sensor's answer, not both", e.name));
        ok = false;
      }
      if (auto o = name_value(*message, "'message'")) {
        e.kind = FsmEvent::Kind::message;
        e.object = intern(*o);
      } else {
        ok = false;
      }
    } else if (sensor || answer) {
      e.kind = FsmEvent::Kind::answer;
      if (!sensor || !answer) {
        missing(range_of(sensor ? *sensor : *answer),
                fmt::format("event '{}' needs both 'sensor' (the request) and 'answer' (the response that raises "
                            "it)",
                            e.name));
        ok = false;
      } else {
        ok = sensor_answer(*sensor, *answer, e.sensor, e.object) && ok;
      }
    } else {
      missing(range_of(t), fmt::format("event '{}' needs message = OBJECT (a message carrying it raises the event) or "
                                       "sensor = REQUEST with answer = RESPONSE",
                                       e.name));
      ok = false;
    }
    if (ok) {
      // what raises the event: a message's object, or a sensor's answer
      const std::uint64_t raiser = e.kind == FsmEvent::Kind::message
                                       ? e.object
                                       : (std::uint64_t{e.sensor} + 1) << 32 | e.object;
      const auto [it, fresh] = raised_by_.try_emplace(raiser, static_cast<std::uint32_t>(fsm_.events.size()));
      if (!fresh) {
        const FsmEvent& other = fsm_.events[it->second];
        d_.error(
              "fsm-duplicate", range_of(message ? *message : *answer),
              e.kind == FsmEvent::Kind::message
                  ? fmt::format("a message carrying '{}' already raises event '{}'", fsm_.objects[e.object], other.name)
                  : fmt::format("answer '{}' of '{}' already raises event '{}'", fsm_.objects[e.object],
                                fsm_.objects[fsm_.sensors[e.sensor].request], other.name))
            .notes.push_back({other.where, "that event is defined here"});
      }
    }
    event_ids_.try_emplace(e.name, static_cast<std::uint32_t>(fsm_.events.size()));
    fsm_.events.push_back(std::move(e));  // even when wrong: transitions naming it do not cascade
  }

  // A sensor request and one of its answers (an event's, or a guard's).
  bool sensor_answer(const toml::node& request_node, const toml::node& answer_node, std::uint32_t& sensor,
                     FsmObject& response) {
    auto request = name_value(request_node, "'sensor'");
    auto answer = name_value(answer_node, "'answer'");
    if (!request || !answer) return false;
    return sensor_answer(*request, range_of(request_node), answer_node, *answer, sensor, response);
  }
  bool sensor_answer(const std::string& request, model::SourceRange request_at, const toml::node& answer_node,
                     const std::string& answer, std::uint32_t& sensor, FsmObject& response) {
    auto s = find_sensor(request);
    if (!s) {
      model::NearestName near(request);
      for (const FsmSensor& other : fsm_.sensors) near.consider(fsm_.objects[other.request]);
      d_.error(
          "fsm-unknown-sensor", request_at,
          fsm_.sensors.empty()
              ? fmt::format("no sensor '{}': declare it under [sensors] as {} = [\"ANSWER\", ...]", request, request)
              : fmt::format("no sensor '{}' under [sensors]{}", request, near.did_you_mean()));
      return false;
    }
    const auto o = find_object(answer);
    if (!o || !answers_[*s].contains(*o)) {
      model::NearestName near(answer);
      for (FsmObject r : fsm_.sensors[*s].responses) near.consider(fsm_.objects[r]);
      d_.error("fsm-answer", range_of(answer_node),
               fmt::format("sensor '{}' does not answer '{}'{} (it answers {})", request, answer, near.did_you_mean(),
                           responses_of(*s)));
      return false;
    }
    sensor = *s;
    response = *o;
    return true;
  }

  // [[state]]: name, led, motion, broadcast.
  void read_state(const toml::table& t) {
    poll();
    known_keys(t, kStateKeys, "a [[state]]");
    const toml::node* name = t.get("name");
    if (!name) {
      missing(range_of(t), "a [[state]] needs a name, e.g. name = \"RED_STOP\"");
      return;
    }
    auto n = name_value(*name, "a state's name");
    if (!n) return;
    if (*n == "*") {
      d_.error("fsm-value", range_of(*name), "'*' cannot name a state: in a transition's 'from' it means every state");
      return;
    }
    FsmState s;
    s.name = *n;
    s.where = range_of(*name);
    if (auto previous = find_state(s.name)) {
      d_.error("fsm-duplicate", s.where, fmt::format("state '{}' is defined twice", s.name))
          .notes.push_back({fsm_.states[*previous].where, "first defined here"});
      return;
    }
    read_action(t, s.action);
    state_ids_.try_emplace(s.name, static_cast<std::uint32_t>(fsm_.states.size()));
    fsm_.states.push_back(std::move(s));
  }

  // The led, motion and broadcast of a state or of a transition.
  void read_action(const toml::table& t, FsmAction& a) {
    if (const toml::node* led = t.get("led")) {
      auto text = led->value<std::string>();
      if (auto c = text ? parse_colour(*text) : std::nullopt) {
        a.led = *c;
      } else {
        d_.error("fsm-value", range_of(*led),
                 text ? fmt::format("'led' is one of {}, not \"{}\"", kColours, *text)
                      : fmt::format("'led' must be a string: one of {}", kColours));
      }
    }
    if (const toml::node* motion = t.get("motion")) {
      if (auto text = motion->value<std::string>()) {
        if (auto m = parse_motion(*text)) {
          a.motion = {{static_cast<std::uint32_t>(*m), 1}};
        } else {
          d_.error("fsm-value", range_of(*motion), fmt::format("'motion' is one of {}, not \"{}\"", kMotions, *text));
        }
      } else if (const toml::table* choices = motion->as_table()) {
        a.motion = weighted(*choices, "motion", [this](const toml::key& key) -> std::optional<std::uint32_t> {
          if (auto m = parse_motion(key.str())) return static_cast<std::uint32_t>(*m);
          d_.error("fsm-value", range_of(key), fmt::format("'{}' is not a motion: one of {}", key.str(), kMotions));
          return std::nullopt;
        });
      } else {
        d_.error(
            "fsm-value", range_of(*motion),
            fmt::format("'motion' is one of {}, or a random choice such as {{ straight = 2, left = 1, right = 1 }}",
                        kMotions));
      }
    }
    if (const toml::node* broadcast = t.get("broadcast")) {
      const toml::array* list = broadcast->as_array();
      if (!list) {
        d_.error("fsm-value", range_of(*broadcast),
                 "'broadcast' must be an array of object names (an empty one sends nothing)");
        return;
      }
      std::vector<FsmObject> objects;
      std::unordered_set<FsmObject> seen;
      for (const auto& item : *list) {
        auto name = name_value(item, "an object in 'broadcast'");
        if (!name) continue;
        const FsmObject o = intern(*name);
        if (!seen.insert(o).second) {
          d_.error("fsm-duplicate", range_of(item), fmt::format("'{}' is twice in 'broadcast'", *name));
          continue;
        }
        objects.push_back(o);
      }
      std::sort(objects.begin(), objects.end());
      a.broadcast = std::move(objects);
    }
  }

  // A weighted choice { NAME = WEIGHT, ... }, sorted by value: weights are
  // positive integers whose total fits in 32 bits.
  template <typename Resolve>
  std::vector<FsmWeighted> weighted(const toml::table& t, std::string_view what, Resolve&& resolve) {
    std::vector<FsmWeighted> out;
    if (t.empty()) {
      d_.error("fsm-value", range_of(t), fmt::format("a random '{}' needs at least one choice", what));
      return out;
    }
    std::uint64_t total = 0;
    bool ok = true;
    for (const Entry& entry : in_file_order(t)) {
      const toml::key* key = entry.first;
      const toml::node* value = entry.second;
      const std::optional<std::uint32_t> v = resolve(*key);
      const std::optional<std::int64_t> w = value->value_exact<std::int64_t>();
      if (!w || *w < 1 || static_cast<std::uint64_t>(*w) > kMaxWeight) {
        d_.error("fsm-weight", range_of(*value),
                 fmt::format("the weight of '{}' must be a positive integer (at most {})", key->str(), kMaxWeight));
        ok = false;
        continue;
      }
      total += static_cast<std::uint64_t>(*w);
      if (v)
        out.push_back({*v, static_cast<std::uint32_t>(*w)});
      else
        ok = false;
    }
    if (ok && total > kMaxWeight) {
      d_.error("fsm-weight", range_of(t),
               fmt::format("the weights of '{}' add up to {}, more than {} (they are relative: scale them down)", what,
                           total, kMaxWeight));
    }
    std::sort(out.begin(), out.end(), [](const FsmWeighted& a, const FsmWeighted& b) { return a.value < b.value; });
    return out;
  }

  std::optional<std::uint32_t> state_ref(const toml::node& n) {
    auto name = name_value(n, "a state");
    if (!name) return std::nullopt;
    return state_named(*name, range_of(n));
  }
  std::optional<std::uint32_t> state_named(std::string_view name, model::SourceRange where) {
    if (auto s = find_state(std::string(name))) return s;
    d_.error("fsm-unknown-state", where, fmt::format("no state '{}'{}", name, suggestion(name, states_names())));
    return std::nullopt;
  }
  std::optional<std::uint32_t> event_ref(const toml::node& n) {
    auto name = name_value(n, "an event");
    if (!name) return std::nullopt;
    if (auto e = find_event(*name)) return e;
    std::vector<std::string_view> names;
    for (const auto& e : fsm_.events) names.push_back(e.name);
    d_.error("fsm-unknown-event", range_of(n), fmt::format("no event '{}'{}", *name, suggestion(*name, names)));
    return std::nullopt;
  }
  std::vector<std::string_view> states_names() const {
    std::vector<std::string_view> names;
    for (const auto& s : fsm_.states) names.push_back(s.name);
    return names;
  }
  static std::string suggestion(std::string_view name, const std::vector<std::string_view>& names) {
    return model::did_you_mean(name, names);
  }

  // [[transition]]: from, on, to, guard, and led / motion / broadcast overrides.
  void read_transition(const toml::table& t) {
    poll();
    known_keys(t, kTransitionKeys, "a [[transition]]");
    FsmTransition tr;
    TransitionSource src;
    tr.where = range_of(t);
    bool ok = true;
    for (const char* key : {"from", "on", "to"}) {
      if (!t.get(key)) {
        missing(tr.where, fmt::format("a [[transition]] needs '{}' ({})", key,
                                      key == std::string_view("from") ? "the states it leaves, or \"*\" for every state"
                                      : key == std::string_view("on")
                                          ? "the event that fires it"
                                          : "the state it enters, or weighted states { A = 1, B = 3 }"));
        ok = false;
      }
    }
    if (const toml::node* from = t.get("from")) ok = read_from(*from, tr, src) && ok;
    if (const toml::node* on = t.get("on")) {
      if (auto e = event_ref(*on))
        tr.event = *e;
      else
        ok = false;
    }
    if (const toml::node* to = t.get("to")) {
      if (to->is_string()) {
        if (auto s = state_ref(*to))
          tr.to = {{*s, 1}};
        else
          ok = false;
      } else if (const toml::table* choices = to->as_table()) {
        const std::size_t errors = d_.error_count();
        tr.to =
            weighted(*choices, "to", [this](const toml::key& key) { return state_named(key.str(), range_of(key)); });
        ok = ok && d_.error_count() == errors;
      } else {
        d_.error("fsm-value", range_of(*to), "'to' is a state, or a random choice of states such as { A = 1, B = 3 }");
        ok = false;
      }
    }
    if (const toml::node* guard = t.get("guard")) ok = read_guards(*guard, tr) && ok;
    const std::size_t errors = d_.error_count();
    read_action(t, tr.action);
    ok = ok && d_.error_count() == errors;
    if (!ok) return;
    if (common_total(fsm_, tr) > kMaxWeight) {
      d_.error("fsm-weight", range_of(*t.get("to")),
               fmt::format("the probabilities of this transition need a common total of {} or more, which does not fit "
                           "in 32 bits (the targets' weights times those of their random motions)",
                           kMaxWeight + 1));
      return;
    }
    fsm_.transitions.push_back(std::move(tr));
    sources_.push_back(std::move(src));
  }

  bool read_from(const toml::node& from, FsmTransition& tr, TransitionSource& src) {
    src.from_node = &from;
    if (from.value<std::string>() == "*") {
      src.star = true;
      for (std::uint32_t s = 0; s < fsm_.states.size(); ++s) {
        tr.from.push_back(s);
        src.from.emplace_back(s, nullptr);
      }
      return true;
    }
    if (from.is_string()) {
      auto s = state_ref(from);
      if (!s) return false;
      tr.from = {*s};
      src.from.emplace_back(*s, &from);
      return true;
    }
    const toml::array* list = from.as_array();
    if (!list || list->empty()) {
      d_.error("fsm-value", range_of(from), "'from' is a state, a non-empty array of states, or \"*\" for every state");
      return false;
    }
    bool ok = true;
    std::unordered_set<std::uint32_t> named;
    for (const auto& item : *list) {
      poll();
      if (item.value<std::string>() == "*") {
        d_.error("fsm-value", range_of(item), "write from = \"*\" on its own: it already means every state");
        ok = false;
        continue;
      }
      auto s = state_ref(item);
      if (!s) {
        ok = false;
        continue;
      }
      if (!named.insert(*s).second) {
        d_.error("fsm-duplicate", range_of(item), fmt::format("state '{}' is twice in 'from'", fsm_.states[*s].name));
        ok = false;
        continue;
      }
      tr.from.push_back(*s);
      src.from.emplace_back(*s, &item);
    }
    std::sort(tr.from.begin(), tr.from.end());
    return ok;
  }

  // guard = { REQUEST = "RESPONSE", ... }: every sensor answers so this tick.
  bool read_guards(const toml::node& n, FsmTransition& tr) {
    const toml::table* t = n.as_table();
    if (!t || t->empty()) {
      d_.error("fsm-value", range_of(n), "'guard' is a table of sensor answers, e.g. { d_all = \"S_all\" }");
      return false;
    }
    bool ok = true;
    for (const auto& [key, value] : in_file_order(*t)) {
      auto answer = name_value(*value, "a guard's answer");
      FsmGuard g;
      if (!answer || !sensor_answer(std::string(key->str()), range_of(*key), *value, *answer, g.sensor, g.response)) {
        ok = false;
        continue;
      }
      tr.guards.push_back(g);
    }
    std::sort(tr.guards.begin(), tr.guards.end(),
              [](const FsmGuard& a, const FsmGuard& b) { return a.sensor < b.sensor; });
    return ok;
  }

  // An earlier transition from the same state on the same event whose
  // guards are among this one's fires whenever this one could: from that
  // state this one never fires. The earlier transitions are kept per
  // (event, state), so each is compared only with those it competes with.
  void warn_unreachable_transitions() {
    struct Earlier {
      std::optional<std::size_t> unguarded;  // the first one without guards
      std::vector<std::size_t> guarded;      // those with guards, before it
    };
    std::unordered_map<std::uint64_t, Earlier> earlier_of;  // (event, state)
    const auto key = [](std::uint32_t event, std::uint32_t state) { return std::uint64_t{event} << 32 | state; };
    for (std::size_t j = 0; j < fsm_.transitions.size(); ++j) {
      const FsmTransition& later = fsm_.transitions[j];
      const auto weaker = [&](std::size_t i) {
        return std::all_of(fsm_.transitions[i].guards.begin(), fsm_.transitions[i].guards.end(),
                           [&](const FsmGuard& g) {
                             return std::any_of(later.guards.begin(), later.guards.end(), [&](const FsmGuard& h) {
                               return g.sensor == h.sensor && g.response == h.response;
                             });
                           });
      };
      std::vector<std::pair<std::uint32_t, std::size_t>> shadowed;  // (from entry, earlier transition)
      for (std::size_t f = 0; f < sources_[j].from.size(); ++f) {
        poll();
        const std::uint32_t state = sources_[j].from[f].first;
        const auto it = earlier_of.find(key(later.event, state));
        if (it == earlier_of.end()) continue;
        // the first earlier one that shadows it, in file order
        std::optional<std::size_t> first;
        for (std::size_t i : it->second.guarded) {
          poll();
          if (weaker(i)) {
            first = i;
            break;
          }
        }
        if (!first) first = it->second.unguarded;
        if (!first) continue;
        shadowed.emplace_back(static_cast<std::uint32_t>(f), *first);
        never_.insert(key(static_cast<std::uint32_t>(j), state));
      }
      for (const auto& [state, node] : sources_[j].from) {
        Earlier& e = earlier_of[key(later.event, state)];
        if (e.unguarded) continue;  // it shadows everything after it
        if (later.guards.empty()) {
          e.unguarded = j;
        } else {
          e.guarded.push_back(j);
        }
      }
      const std::string& event = fsm_.events[later.event].name;
      if (sources_[j].star) {
        if (!shadowed.empty() && shadowed.size() == sources_[j].from.size()) {
          d_.warning("fsm-unreachable-transition", range_of(*sources_[j].from_node),
                     fmt::format("this transition never fires: from every state, an earlier transition on '{}' "
                                 "always fires first",
                                 event));
        }
        continue;
      }
      for (const auto& [f, i] : shadowed) {
        const auto& [state, node] = sources_[j].from[f];
        d_.warning("fsm-unreachable-transition", range_of(*node),
                   fmt::format("this transition never fires from '{}': the transition at line {} leaves '{}' on '{}'{} "
                               "and always fires first",
                               fsm_.states[state].name, fsm_.transitions[i].where.begin.line, fsm_.states[state].name,
                               event, fsm_.transitions[i].guards.empty() ? " without guards" : " with fewer guards"))
            .notes.push_back({fsm_.transitions[i].where, "the earlier transition"});
      }
    }
  }

  // States no chain of transitions leads to from the initial state (events
  // and guards aside, but not the transitions that never fire from a state).
  void warn_unreachable_states() {
    std::vector<std::vector<std::uint32_t>> leaving(fsm_.states.size());  // per state, its transitions
    for (std::uint32_t t = 0; t < fsm_.transitions.size(); ++t) {
      for (std::uint32_t s : fsm_.transitions[t].from) {
        poll();
        if (!never_.contains(std::uint64_t{t} << 32 | s)) leaving[s].push_back(t);
      }
    }
    std::vector<bool> seen(fsm_.states.size(), false);
    std::vector<std::uint32_t> todo{fsm_.initial};
    seen[fsm_.initial] = true;
    while (!todo.empty()) {
      const std::uint32_t s = todo.back();
      todo.pop_back();
      for (std::uint32_t t : leaving[s]) {
        for (const FsmWeighted& target : fsm_.transitions[t].to) {
          if (!seen[target.value]) {
            seen[target.value] = true;
            todo.push_back(target.value);
          }
        }
      }
    }
    for (std::size_t s = 0; s < fsm_.states.size(); ++s) {
      if (seen[s]) continue;
      d_.warning("fsm-unreachable-state", fsm_.states[s].where,
                 fmt::format("state '{}' is never entered: no chain of transitions leads to it from the initial "
                             "state '{}'",
                             fsm_.states[s].name, fsm_.states[fsm_.initial].name));
    }
  }

  Fsm fsm_;
  bool typo_ = false;                                         // the table being read has an unknown key
  std::vector<TransitionSource> sources_;                     // parallel to fsm_.transitions
  std::unordered_set<std::uint64_t> never_;                   // (transition, state): never fires from there
  std::unordered_map<std::string, std::uint32_t> object_ids_, state_ids_, event_ids_;
  std::unordered_map<FsmObject, std::uint32_t> sensor_of_request_;  // request object -> sensor
  std::vector<std::unordered_set<FsmObject>> answers_;              // per sensor, its answers
  std::unordered_map<std::uint64_t, std::uint32_t> raised_by_;      // what raises an event -> the event
  model::StopPoll stop_;
};

}  // namespace

void Fsm::index_transitions() {
  transitions_from.assign(states.size(), {});
  for (std::size_t i = 0; i < transitions.size(); ++i) {
    for (const std::uint32_t from : transitions[i].from) {
      auto& list = transitions_from.at(from);
      // a state listed twice in one transition's `from` is searched once
      if (list.empty() || list.back() != i) list.push_back(static_cast<std::uint32_t>(i));
    }
  }
}

std::optional<Fsm> parse_fsm(const model::SourceFile& file, model::Diagnostics& diagnostics,
                             const model::StopCheck& stop) {
  // Read into a local list so the diagnostics come out in the order of the
  // file (the reader visits the parts in dependency order: sensors, events,
  // states, transitions).
  model::Diagnostics local;
  auto fsm = FsmReader(file, local, stop).read();
  if (fsm) fsm->index_transitions();
  std::vector<model::Diagnostic> all = local.all();
  std::stable_sort(all.begin(), all.end(), [](const model::Diagnostic& a, const model::Diagnostic& b) {
    return a.range.begin.offset < b.range.begin.offset;
  });
  for (auto& d : all)
    diagnostics.report(d.severity, std::move(d.code), d.range, std::move(d.message)).notes = std::move(d.notes);
  return fsm;
}

}  // namespace xpmc::kilobot
