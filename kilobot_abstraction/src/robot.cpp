#include "xpmc/kilobot_abstraction/robot.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include <fmt/format.h>

#include "xpmc/model/suggest.hpp"

namespace xpmc::kilobot {

namespace {

using model::ObjectId;

// `*` at the end of a response stands for any suffix (one object per robot id).
bool matches(std::string_view pattern, std::string_view name) {
  if (!pattern.empty() && pattern.back() == '*') {
    pattern.remove_suffix(1);
    return name.size() > pattern.size() && name.substr(0, pattern.size()) == pattern;
  }
  return pattern == name;
}

constexpr std::size_t kMaxReceivable = 16;  // 2^16 message inputs per tick at most

std::string names(const std::vector<std::string>& table, const std::vector<ObjectId>& objects) {
  std::string out;
  for (ObjectId o : objects) out += (out.empty() ? "" : ", ") + table[o];
  return out.empty() ? "nothing" : out;
}

}  // namespace

RobotLoop::RobotLoop(const model::CompiledModel& model, const Profile& profile, model::Mode mode)
    : model_(&model), profile_(profile) {
  stepper_.emplace(model, mode);
  model::Diagnostics d;
  resolve(Scenario{}, d);
  if (d.has_errors()) throw std::invalid_argument(d.all()[0].message);
}

RobotLoop::RobotLoop(const model::CompiledModel& model, const Profile& profile, model::Mode mode,
                     const Scenario& scenario, model::Diagnostics& diagnostics)
    : model_(&model), profile_(profile) {
  stepper_.emplace(model, mode);
  resolve(scenario, diagnostics);
}

RobotLoop::RobotLoop(const Controller& controller, const Profile& profile, model::Mode mode,
                     const Scenario& scenario, model::Diagnostics& diagnostics)
    : model_(controller.colony), fsm_(controller.fsm), profile_(profile) {
  if ((model_ == nullptr) == (fsm_ == nullptr)) {
    throw std::invalid_argument("a robot's loop runs either a colony or an FSM");
  }
  if (model_) stepper_.emplace(*model_, mode);
  resolve(scenario, diagnostics);
}

bool RobotLoop::few_enough_messages(model::Diagnostics& d) const {
  if (receivable_.size() <= kMaxReceivable) return true;
  d.error("robot-too-many-messages", {},
          fmt::format("{} objects can arrive in messages; at most {} are supported", receivable_.size(),
                      kMaxReceivable));
  return false;
}

const std::vector<std::string>& RobotLoop::object_names() const noexcept {
  return fsm_ ? fsm_->objects : model_->objects();
}

std::optional<ObjectId> RobotLoop::find_object(std::string_view name) const {
  if (!fsm_) return model_->find_object(name);
  if (auto o = fsm_->find_object(name)) return static_cast<ObjectId>(*o);
  return std::nullopt;
}

// What an FSM receives, sends and is answered (semantics.md section 8): the
// objects of its message events, of its broadcasts, and its sensors, read
// every tick. Its own words: the state and the latched event plus one.
void RobotLoop::resolve_fsm(model::Diagnostics& d) {
  const Fsm& f = *fsm_;
  base_ = 2;
  for (FsmObject o : f.receivable()) receivable_.push_back(static_cast<ObjectId>(o));
  for (FsmObject o : f.sendable()) sendable_.push_back(static_cast<ObjectId>(o));
  // A sensor reads what the profile's input module answers: the same
  // request and answers a colony's input agent would get.
  for (std::uint32_t i = 0; i < f.sensors.size(); ++i) {
    const FsmSensor& sensor = f.sensors[i];
    const std::string& request = f.objects[sensor.request];
    const auto known = std::find_if(profile_.inputs.begin(), profile_.inputs.end(),
                                    [&](const InputAnswer& in) { return in.request == request; });
    if (known == profile_.inputs.end()) {
      d.error("fsm-sensor", sensor.where,
              fmt::format("the profile '{}' has no input module that answers '{}'", profile_.name, request));
      continue;
    }
    Answerable ans{i, static_cast<ObjectId>(sensor.request), {}};
    for (FsmObject o : sensor.responses) {
      const std::string& response = f.objects[o];
      const bool answered = std::any_of(known->responses.begin(), known->responses.end(),
                                        [&](const std::string& p) { return matches(p, response); });
      if (!answered) {
        d.error("fsm-sensor", sensor.where,
                fmt::format("the profile's input module never answers '{}' with '{}'", request, response));
      }
      ans.responses.push_back(static_cast<ObjectId>(o));
    }
    answerable_.push_back(std::move(ans));
  }
}

void RobotLoop::resolve(const Scenario& scenario, model::Diagnostics& d) {
  scenario_ = scenario;
  if (scenario.delivery) profile_.delivery = *scenario.delivery;
  if (fsm_) {
    resolve_fsm(d);
    if (!few_enough_messages(d)) return;
  } else if (!resolve_colony(d)) {
    return;
  }
  resolve_scenario(scenario, d);
}

// What a colony receives (the rhs of its `<I=>` rules), sends (the lhs of
// its `<=O>` rules but e and END), is answered (its input agents' requests)
// and shows (its motion and LED agents).
bool RobotLoop::resolve_colony(model::Diagnostics& d) {
  const auto& m = *model_;
  base_ = m.word_count();
  if (auto end = m.find_object(profile_.end_object)) end_ = *end;
  for (const auto& agent : m.agents()) {
    for (std::uint32_t p = agent.first_program; p < agent.first_program + agent.program_count; ++p) {
      const auto& program = m.programs()[p];
      for (std::uint32_t r = program.first_rule; r < program.first_rule + program.rule_count; ++r) {
        const auto& rule = m.rules()[r];
        for (const auto* s : {&rule.first, rule.checking ? &rule.alternative : nullptr}) {
          if (!s || !s->is_swap()) continue;
          const ObjectId e = m.elementary_of(s->env);
          if (s->env == m.in_global_env() && s->rhs != e) receivable_.push_back(s->rhs);
          if (s->env == m.out_global_env() && s->lhs != e && static_cast<std::int64_t>(s->lhs) != end_) {
            sendable_.push_back(s->lhs);
          }
        }
      }
    }
  }
  for (auto* v : {&receivable_, &sendable_}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  if (!few_enough_messages(d)) return false;
  // A message is a bitmask over object ids: an object that travels needs an id below the limit.
  for (const auto* v : {&receivable_, &sendable_}) {
    for (ObjectId o : *v) {
      if (o >= profile_.message_id_limit) {
        d.error("message-id-limit", {},
                fmt::format("'{}' {} in messages, but its id {} does not fit: a Kilobot message carries only ids "
                            "below {} (7 payload bytes as a bitmask); list it earlier in the alphabet",
                            m.objects()[o], v == &receivable_ ? "arrives" : "is sent", o,
                            profile_.message_id_limit));
      }
    }
  }
  for (std::uint32_t a = 0; a < m.agents().size(); ++a) {
    const auto& agent = m.agents()[a];
    for (const auto& in : profile_.inputs) {
      if (in.agent != agent.name) continue;
      const auto request = m.find_object(in.request);
      if (!request) continue;
      Answerable ans{a, *request, {}};
      for (const auto& pattern : in.responses) {
        for (ObjectId o = 0; o < m.objects().size(); ++o) {
          if (matches(pattern, m.objects()[o]) &&
              std::find(ans.responses.begin(), ans.responses.end(), o) == ans.responses.end()) {
            ans.responses.push_back(o);
          }
        }
      }
      if (ans.responses.empty()) continue;  // nothing the colony knows can answer it
      answerable_.push_back(std::move(ans));
    }
    if (motion_agent_ < 0 && agent.name == profile_.motion_agent) motion_agent_ = static_cast<std::int32_t>(a);
    if (led_agent_ < 0 && agent.name == profile_.led_agent) led_agent_ = static_cast<std::int32_t>(a);
  }
  for (const auto& o : profile_.motion_objects) {
    if (auto id = m.find_object(o.object)) motion_objects_.emplace_back(*id, o.meaning);
  }
  for (const auto& o : profile_.led_objects) {
    if (auto id = m.find_object(o.object)) led_objects_.emplace_back(*id, o.meaning);
  }
  check_profile_names(d);
  return true;
}

// The names the profile's file wrote, against the colony (docs/kilobot.md).
// An agent the colony lacks is an error: the motors, the LED or the input
// it names would never do anything, and a property about them would hold
// vacuously. An object the colony never mentions is a warning: that entry
// can never apply, which is fine for a profile that serves several
// colonies, and a typo otherwise. Both are located in the profile's file,
// with the colony's nearest name.
void RobotLoop::check_profile_names(model::Diagnostics& d) const {
  const auto& m = *model_;
  std::unordered_set<std::string_view> agents;
  for (const auto& a : m.agents()) agents.insert(a.name);
  auto nearest_agent = [&](const std::string& name) {
    model::NearestName near(name);
    for (const auto& a : m.agents()) near.consider(a.name);
    return near.did_you_mean();
  };
  auto report = [&](model::Severity severity, std::string code, const ProfileName& n, std::string message) {
    d.report(severity, std::move(code), n.where, std::move(message)).file = profile_.file;
  };
  auto unknown_object = [&](const ProfileName& n, std::string_view what, std::string_view consequence) {
    report(model::Severity::warning, "profile-unknown-object", n,
           fmt::format("the colony has no object '{}' ({}), so {}{}", n.name, what, consequence,
                       model::did_you_mean(n.name, m.objects())));
  };
  using Role = ProfileName::Role;
  for (const ProfileName& n : profile_.written) {
    switch (n.role) {
      case Role::motion_agent:
      case Role::led_agent:
      case Role::input_agent: {
        if (agents.contains(n.name)) break;
        const std::string_view what = n.role == Role::motion_agent ? "[motion] agent"
                                      : n.role == Role::led_agent  ? "[led] agent"
                                                                   : "[[input]] agent";
        const std::string_view consequence = n.role == Role::motion_agent ? "the robot would never move"
                                             : n.role == Role::led_agent  ? "the LED would stay off"
                                                                          : "nothing would answer its request";
        report(model::Severity::error, "profile-unknown-agent", n,
               fmt::format("the colony has no agent '{}' ({}), so {}{}", n.name, what, consequence,
                           nearest_agent(n.name)));
        break;
      }
      case Role::input_request:
        if (agents.contains(n.agent) && !m.find_object(n.name)) {
          unknown_object(n, fmt::format("the request of agent '{}'", n.agent), "this input never answers");
        }
        break;
      case Role::input_response: {
        if (!agents.contains(n.agent)) break;
        const bool any = std::any_of(m.objects().begin(), m.objects().end(),
                                     [&](const std::string& o) { return matches(n.name, o); });
        if (!any) unknown_object(n, fmt::format("a response for agent '{}'", n.agent), "it is never given");
        break;
      }
      case Role::motion_object:
        if (motion_agent_ >= 0 && !m.find_object(n.name)) {
          unknown_object(n, "[motion] objects", "the motion agent never holds it");
        }
        break;
      case Role::led_object:
        if (led_agent_ >= 0 && !m.find_object(n.name)) unknown_object(n, "[led] objects", "the LED agent never holds it");
        break;
      case Role::end_object:
        if (!sendable_.empty() && end_ < 0) unknown_object(n, "end", "the colony's message is never sent");
        break;
    }
  }
}

// The scenario, against what the controller can receive and be answered.
void RobotLoop::resolve_scenario(const Scenario& scenario, model::Diagnostics& d) {
  const std::vector<std::string>& objects = object_names();
  // the nearest of `ids` to a name the scenario wrote
  auto near_of = [&](const std::string& name, const auto& ids) {
    model::NearestName near(name);
    for (ObjectId o : ids) near.consider(objects[o]);
    return near;
  };
  auto nearest = [&](const std::string& name, const auto& ids) { return near_of(name, ids).did_you_mean(); };
  auto receivable_bit = [&](const std::string& name, model::SourceRange where) -> std::optional<std::uint32_t> {
    if (auto o = find_object(name)) {
      auto it = std::find(receivable_.begin(), receivable_.end(), *o);
      if (it != receivable_.end()) return 1u << (it - receivable_.begin());
    }
    const std::string why = fsm_ ? "no event of the FSM is raised by it"
                                 : "no <I=> rule of the colony takes it from in_global_env";
    const auto near = near_of(name, receivable_);
    d.error("scenario-object", where,
            near.found() ? fmt::format("'{}' cannot arrive{} ({}; it can receive {})", name, near.did_you_mean(), why,
                                       names(objects, receivable_))
                         : fmt::format("'{}' cannot arrive: {} (it can receive {})", name, why,
                                       names(objects, receivable_)));
    return std::nullopt;
  };
  auto answer_of = [&](const std::string& request, const std::string& response, model::SourceRange where,
                       std::vector<std::pair<std::size_t, ObjectId>>& out) {
    const auto r = find_object(request);
    const auto s = find_object(response);
    bool any = false;
    for (std::size_t i = 0; i < answerable_.size(); ++i) {
      if (!r || answerable_[i].request != *r) continue;
      any = true;
      const auto& rs = answerable_[i].responses;
      if (!s || std::find(rs.begin(), rs.end(), *s) == rs.end()) {
        d.error("scenario-answer", where,
                fmt::format("the input module does not answer '{}' with '{}'{} (its answers: {})", request, response,
                            nearest(response, rs), names(objects, rs)));
        return;
      }
      out.emplace_back(i, *s);
    }
    if (!any) {
      std::vector<ObjectId> requests;
      for (const auto& ans : answerable_) requests.push_back(ans.request);
      d.error("scenario-answer", where,
              fsm_ ? fmt::format("no sensor of the FSM reads '{}'{}", request, nearest(request, requests))
                   : fmt::format("no input agent of the colony asks '{}'{} (what the profile's input module answers)",
                                 request, nearest(request, requests)));
    }
  };
  if (scenario.message_sets) {
    for (const auto& set : *scenario.message_sets) {
      std::uint32_t mask = 0;
      for (const auto& name : set) {
        if (auto bit = receivable_bit(name, scenario.where_messages)) mask |= *bit;
      }
      if (std::find(message_masks_.begin(), message_masks_.end(), mask) == message_masks_.end()) {
        message_masks_.push_back(mask);
      }
    }
  } else {
    for (std::uint32_t mask = 0; mask < (1u << receivable_.size()); ++mask) message_masks_.push_back(mask);
  }
  for (const auto& [request, allowed] : scenario.answers) {
    std::vector<std::pair<std::size_t, ObjectId>> kept;
    for (const auto& response : allowed) answer_of(request, response, scenario.where_answers, kept);
    for (auto& ans : answerable_) {
      if (objects[ans.request] != request) continue;
      std::vector<ObjectId> restricted;
      for (ObjectId o : ans.responses) {
        if (std::any_of(kept.begin(), kept.end(), [&](const auto& k) { return k.second == o; })) restricted.push_back(o);
      }
      ans.responses = std::move(restricted);
    }
  }
  for (const auto& t : scenario.sequence) {
    SequenceTick st;
    for (const auto& name : t.messages) {
      if (auto bit = receivable_bit(name, t.where)) st.mask |= *bit;
    }
    for (const auto& [request, response] : t.answers) answer_of(request, response, t.where, st.answers);
    sequence_.push_back(std::move(st));
  }

  // What the loop may bring into the colony (for the explorer's domain analysis).
  std::uint32_t arriving = 0;
  for (std::uint32_t mask : message_masks_) arriving |= mask;
  for (const auto& st : sequence_) arriving |= st.mask;
  for (const auto& ans : answerable_) {
    for (ObjectId o : ans.responses) injections_.push_back({ans.agent, o});
  }
  for (std::size_t i = 0; i < receivable_.size(); ++i) {
    if ((arriving >> i) & 1) injections_.push_back({Injection::kMessage, receivable_[i]});
  }
  words_ = base_ + 3 + static_cast<std::uint32_t>(receivable_.size() + sendable_.size());
  if (!sequence_.empty()) sequence_word_ = words_++;
  if (scenario.rate) window_word_ = words_++;
  if (scenario.slow) {
    last_answer_word_ = words_;
    words_ += static_cast<std::uint32_t>(answerable_.size());
  }
  scratch_.words.resize(base_);
}

std::vector<std::uint32_t> RobotLoop::extra_word_maxima() const {
  std::vector<std::uint32_t> max(words_ - base_, 1);  // flags
  max[led_word() - base_] = static_cast<std::uint32_t>(Colour::white);
  max[motion_word() - base_] = static_cast<std::uint32_t>(Motion::right);
  if (sequence_word_ != kNoWord) max[sequence_word_ - base_] = static_cast<std::uint32_t>(sequence_.size());
  if (window_word_ != kNoWord) {
    max[window_word_ - base_] = scenario_.rate->per > 1 ? (1u << (scenario_.rate->per - 1)) - 1 : 0;
  }
  for (std::size_t i = 0; i < answerable_.size() && last_answer_word_ != kNoWord; ++i) {
    max[last_answer_word(i) - base_] = static_cast<std::uint32_t>(object_names().size());
  }
  return max;
}

std::vector<std::uint32_t> RobotLoop::initial() const {
  if (fsm_) {
    // The initial state, and the event the machine starts with; the LED, the
    // motors and the message are what the initial state shows (a random
    // motion of its is chosen only when a transition enters it).
    std::vector<std::uint32_t> w(words_, 0);
    w[0] = fsm_->initial;
    w[1] = fsm_->initial_event ? *fsm_->initial_event + 1 : 0;
    const FsmAction& a = fsm_->states[fsm_->initial].action;
    if (a.led) w[led_word()] = static_cast<std::uint32_t>(*a.led);
    if (a.motion.size() == 1) w[motion_word()] = a.motion[0].value;
    if (a.broadcast) {
      for (FsmObject o : *a.broadcast) {
        auto it = std::find(sendable_.begin(), sendable_.end(), static_cast<ObjectId>(o));
        if (it != sendable_.end()) w[sent_word(static_cast<std::size_t>(it - sendable_.begin()))] = 1;
      }
    }
    return w;
  }
  std::vector<std::uint32_t> w(model_->initial().words);
  w.resize(words_, 0);  // LED off, motors stopped, running, nothing received or sent, the scenario at its start
  return w;
}

std::uint32_t RobotLoop::mask_of(const TickInput& input) const {
  std::uint32_t mask = 0;
  for (ObjectId o : input.received) {
    auto it = std::find(receivable_.begin(), receivable_.end(), o);
    if (it != receivable_.end()) mask |= 1u << (it - receivable_.begin());
  }
  return mask;
}

std::vector<ObjectId> RobotLoop::objects_of(std::uint32_t mask) const {
  std::vector<ObjectId> out;
  for (std::size_t i = 0; i < receivable_.size(); ++i) {
    if ((mask >> i) & 1) out.push_back(receivable_[i]);
  }
  return out;
}

void RobotLoop::add_arriving(ObjectId object) {
  for (const auto& i : injections_) {
    if (i.agent == Injection::kMessage && i.object == object) return;
  }
  injections_.push_back({Injection::kMessage, object});
}

// Steps 1 to 3 of a tick into scratch_: the messages, the input module's
// answers, END. Returns the message sent after the tick, per sendable object.
std::vector<std::uint32_t> RobotLoop::prepare(std::span<const std::uint32_t> state, const TickInput& input) {
  const auto& m = *model_;
  std::copy(state.begin(), state.begin() + base_, scratch_.words.begin());
  // 1. messages: each object received increments in_global_env
  for (ObjectId r : input.received) ++scratch_.words[m.env_word(m.in_global_env(), r)];
  // 2. the input module: the request becomes the answer, wherever the agent holds it
  for (const auto& [a, response] : input.answers) {
    const auto& agent = m.agents()[a];
    auto* slots = scratch_.words.data() + agent.first_slot;
    for (const auto& ans : answerable_) {
      if (ans.agent != a || std::find(ans.responses.begin(), ans.responses.end(), response) == ans.responses.end()) {
        continue;
      }
      std::replace(slots, slots + agent.capacity, ans.request, response);
    }
    std::sort(slots, slots + agent.capacity);
  }
  // 3. END in out_global_env: what is there becomes the message sent, and
  //    out_global_env is emptied; otherwise the last message is sent again
  const std::uint32_t sent_end = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  std::vector<std::uint32_t> sent(state.begin() + sent_word(0), state.begin() + sent_end);
  if (end_ >= 0 && scratch_.words[m.env_word(m.out_global_env(), static_cast<ObjectId>(end_))] != 0) {
    for (std::size_t i = 0; i < sendable_.size(); ++i) {
      sent[i] = scratch_.words[m.env_word(m.out_global_env(), sendable_[i])] != 0 ? 1 : 0;
    }
    for (ObjectId o = 0; o < m.objects().size(); ++o) scratch_.words[m.env_word(m.out_global_env(), o)] = 0;
  }
  return sent;
}

// Step 5, the output module: the objects of the motion and LED agents, in
// slot order, the last one that means something winning; without one the
// motors and the LED keep what they had.
void RobotLoop::outputs(std::span<const std::uint32_t> words, std::uint32_t& led, std::uint32_t& motion) const {
  const auto& m = *model_;
  auto scan = [&](std::int32_t agent, const auto& table, std::uint32_t& value) {
    if (agent < 0) return;
    const auto& a = m.agents()[static_cast<std::uint32_t>(agent)];
    for (std::uint32_t k = 0; k < a.capacity; ++k) {
      for (const auto& [object, meaning] : table) {
        if (words[a.first_slot + k] == object) value = static_cast<std::uint32_t>(meaning);
      }
    }
  };
  scan(motion_agent_, motion_objects_, motion);
  scan(led_agent_, led_objects_, led);
}

model::StepStatus RobotLoop::random_tick(std::span<const std::uint32_t> state, const TickInput& input,
                                         model::Random& random, std::vector<std::uint32_t>& next,
                                         TickRecord& record) {
  if (fsm_) throw std::logic_error("random_tick runs a colony's loop, not an FSM's");
  if (words_ != sent_word(0) + sendable_.size()) {
    throw std::logic_error("random_tick runs a loop with free inputs (no scenario memory)");
  }
  record = TickRecord{};
  record.input = input;
  next.assign(state.begin(), state.end());
  if (error_state(state)) return record.status = model::StepStatus::error;
  if (state[halted_word()] != 0) return record.status = model::StepStatus::halted;
  const std::vector<std::uint32_t> sent = prepare(state, input);
  model::Configuration to;
  const auto status = stepper_->random_step(scratch_, random, to, record.choice, record.error);
  record.status = status;
  std::uint32_t led = state[led_word()], motion = state[motion_word()];
  if (status == model::StepStatus::halted) {
    to.words = scratch_.words;
    led = static_cast<std::uint32_t>(Colour::green);
    motion = static_cast<std::uint32_t>(Motion::stop);
    record.choice.clear();
  } else if (status == model::StepStatus::error) {
    led = static_cast<std::uint32_t>(Colour::red);
    motion = static_cast<std::uint32_t>(Motion::stop);
  } else {
    outputs(to.words, led, motion);
  }
  std::copy(to.words.begin(), to.words.end(), next.begin());
  next[led_word()] = led;
  next[motion_word()] = motion;
  next[halted_word()] = status == model::StepStatus::halted ? 1 : 0;
  const std::uint32_t received = mask_of(input);
  for (std::size_t i = 0; i < receivable_.size(); ++i) next[received_word(i)] = (received >> i) & 1;
  std::copy(sent.begin(), sent.end(), next.begin() + sent_word(0));
  return status;
}

// One tick for one input (semantics.md section 7, steps 1 to 5); `memory`
// is the scenario's memory after this tick.
void RobotLoop::tick(std::span<const std::uint32_t> state, const TickInput& input,
                     std::span<const std::uint32_t> memory, Out out) {
  if (fsm_) {
    const std::uint32_t sent_begin = sent_word(0);
    react(state, input, state.subspan(sent_begin, sendable_.size()), memory, out);
    return;
  }
  const std::vector<std::uint32_t> sent = prepare(state, input);
  const std::uint32_t sent_end = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  const std::uint32_t received = mask_of(input);
  auto add = [&](std::vector<std::uint32_t> w, std::uint32_t led, std::uint32_t motion, bool halted,
                 const model::Successor* s) {
    w.resize(words_, 0);
    w[led_word()] = led;
    w[motion_word()] = motion;
    w[halted_word()] = halted ? 1 : 0;
    for (std::size_t i = 0; i < receivable_.size(); ++i) w[received_word(i)] = (received >> i) & 1;
    std::copy(sent.begin(), sent.end(), w.begin() + sent_word(0));
    std::copy(memory.begin(), memory.end(), w.begin() + sent_end);
    for (const auto& other : *out.states) {
      if (other == w) return;
    }
    out.states->push_back(std::move(w));
    TickRecord rec;
    rec.input = input;
    if (s) {
      rec.status = s->status;
      rec.choice.assign(s->choice.begin(), s->choice.end());
      rec.error = s->error;
    } else {
      rec.status = model::StepStatus::halted;
    }
    out.records->push_back(std::move(rec));
  };
  // 4. one colony step; after halted or error the robot stops for good
  const auto status = stepper_->enumerate(scratch_);
  if (status == model::StepStatus::halted) {
    add(scratch_.words, static_cast<std::uint32_t>(Colour::green), static_cast<std::uint32_t>(Motion::stop), true,
        nullptr);
    return;
  }
  for (const auto& s : stepper_->successors()) {
    std::vector<std::uint32_t> w(s.words.begin(), s.words.end());
    if (s.status == model::StepStatus::error) {
      add(std::move(w), static_cast<std::uint32_t>(Colour::red), static_cast<std::uint32_t>(Motion::stop), false, &s);
      continue;
    }
    // 5. the output module: the objects of the motion and LED agents, in
    //    slot order, the last one that means something winning; without
    //    one the motors and the LED keep what they had
    std::uint32_t motion = state[motion_word()], led = state[led_word()];
    outputs(w, led, motion);
    add(std::move(w), led, motion, false, &s);
  }
}

// One tick of an FSM (semantics.md section 8, fsm.hpp) in the loop: the
// messages and the sensors' answers of `input` go to the machine, whose
// reactions set the LED, the motors and the message (unset: kept).
void RobotLoop::react(std::span<const std::uint32_t> state, const TickInput& input,
                      std::span<const std::uint32_t> sent, std::span<const std::uint32_t> memory, Out out) {
  FsmStatus now{state[0], state[1] == 0 ? std::nullopt : std::optional<std::uint32_t>(state[1] - 1)};
  std::vector<FsmObject> received(input.received.begin(), input.received.end());
  std::vector<FsmObject> answers(fsm_->sensors.size(), 0);
  for (const auto& [sensor, response] : input.answers) answers[sensor] = response;
  const std::uint32_t received_mask = mask_of(input);
  for (const FsmReaction& r : kilobot::react(*fsm_, now, received, answers)) {
    std::vector<std::uint32_t> w(words_, 0);
    w[0] = r.next.state;
    w[1] = r.next.event ? *r.next.event + 1 : 0;
    w[led_word()] = r.led ? static_cast<std::uint32_t>(*r.led) : state[led_word()];
    w[motion_word()] = r.motion ? static_cast<std::uint32_t>(*r.motion) : state[motion_word()];
    for (std::size_t i = 0; i < receivable_.size(); ++i) w[received_word(i)] = (received_mask >> i) & 1;
    for (std::size_t i = 0; i < sendable_.size(); ++i) {
      w[sent_word(i)] = r.broadcast ? (std::binary_search(r.broadcast->begin(), r.broadcast->end(),
                                                          static_cast<FsmObject>(sendable_[i]))
                                           ? 1
                                           : 0)
                                    : sent[i];
    }
    std::copy(memory.begin(), memory.end(), w.begin() + sent_word(0) + static_cast<std::uint32_t>(sendable_.size()));
    if (std::find(out.states->begin(), out.states->end(), w) != out.states->end()) continue;
    out.states->push_back(std::move(w));
    TickRecord rec;
    rec.input = input;
    rec.fsm_transition = r.transition;
    if (r.last_message) rec.fsm_last_message = static_cast<ObjectId>(*r.last_message);
    out.records->push_back(std::move(rec));
  }
}

// Every answer combination for one set of arriving messages. `fixed` gives
// a sequence tick's answers; unless `answers_free`, a request answered
// before gets its last answer again (a slow environment while the robot is
// busy).
void RobotLoop::inputs(std::span<const std::uint32_t> state, const std::vector<ObjectId>& received,
                       const SequenceTick* fixed, bool answers_free, std::span<const std::uint32_t> memory_now,
                       Out out) {
  std::vector<std::size_t> asked;  // indices into answerable_ of the requests held now
  std::vector<std::vector<ObjectId>> options;
  for (std::size_t i = 0; i < answerable_.size(); ++i) {
    const auto& ans = answerable_[i];
    if (model_) {  // an FSM reads its sensors every tick; a colony's input agent must hold the request
      const auto& agent = model_->agents()[ans.agent];
      const auto* slots = state.data() + agent.first_slot;
      if (std::find(slots, slots + agent.capacity, ans.request) == slots + agent.capacity) continue;
    }
    std::vector<ObjectId> opts = ans.responses;
    if (fixed) {
      for (const auto& [k, response] : fixed->answers) {
        if (k == i) opts = {response};
      }
    }
    if (!answers_free && last_answer_word_ != kNoWord) {
      const std::uint32_t last = state[last_answer_word(i)];
      if (last != 0) opts = {last - 1};
    }
    if (opts.empty()) return;  // the scenario leaves this request no answer: no tick
    asked.push_back(i);
    options.push_back(std::move(opts));
  }
  TickInput input;
  input.received = received;
  const bool any = !received.empty();
  // the scenario's memory after this tick, but the last answers
  std::vector<std::uint32_t> memory(memory_now.begin(), memory_now.end());
  const std::uint32_t first = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  if (sequence_word_ != kNoWord && fixed) {
    std::uint32_t& pos = memory[sequence_word_ - first];
    pos = pos + 1 == sequence_.size() && scenario_.after == AfterSequence::repeat ? 0 : pos + 1;
  }
  if (window_word_ != kNoWord) {
    std::uint32_t& window = memory[window_word_ - first];
    const std::uint32_t keep = scenario_.rate->per > 1 ? (1u << (scenario_.rate->per - 1)) - 1 : 0;
    window = ((window << 1) | (any ? 1u : 0u)) & keep;
  }
  std::vector<std::size_t> pick(asked.size(), 0);
  for (;;) {
    input.answers.clear();
    for (std::size_t i = 0; i < asked.size(); ++i) {
      const ObjectId response = options[i][pick[i]];
      input.answers.emplace_back(answerable_[asked[i]].agent, response);
      if (last_answer_word_ != kNoWord) memory[last_answer_word(asked[i]) - first] = response + 1;
    }
    tick(state, input, memory, out);
    std::size_t i = 0;
    for (; i < asked.size(); ++i) {
      if (++pick[i] < options[i].size()) break;
      pick[i] = 0;
    }
    if (i == asked.size()) break;
  }
}

model::StepStatus RobotLoop::expand(std::span<const std::uint32_t> state) {
  successors_.clear();
  records_.clear();
  if (error_state(state)) return model::StepStatus::error;
  if (state[halted_word()] != 0) return model::StepStatus::halted;
  const std::uint32_t first = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  const std::span<const std::uint32_t> memory(state.begin() + first, state.begin() + words_);
  const Out out{&successors_, &records_};
  const std::uint32_t pos = sequence_word_ != kNoWord ? state[sequence_word_] : 0;
  if (pos < sequence_.size()) {
    inputs(state, objects_of(sequence_[pos].mask), &sequence_[pos], true, memory, out);
    return model::StepStatus::finished;
  }
  const bool silent = !sequence_.empty() && scenario_.after == AfterSequence::silent;
  bool may_arrive = !silent;
  if (may_arrive && window_word_ != kNoWord) {
    may_arrive = static_cast<std::uint32_t>(std::popcount(state[window_word_])) < scenario_.rate->at_most;
  }
  const bool calm = !scenario_.slow || quiet(state);
  bool nothing_done = false;
  for (std::uint32_t mask : silent ? std::vector<std::uint32_t>{0} : message_masks_) {
    if (mask != 0 && !(may_arrive && calm)) mask = 0;  // nothing may arrive now
    if (mask == 0 && std::exchange(nothing_done, true)) continue;
    inputs(state, objects_of(mask), nullptr, calm, memory, out);
  }
  return model::StepStatus::finished;
}

bool RobotLoop::may_hear(std::span<const std::uint32_t> state) {
  if (window_word_ != kNoWord &&
      static_cast<std::uint32_t>(std::popcount(state[window_word_])) >= scenario_.rate->at_most) {
    return false;
  }
  return !scenario_.slow || quiet(state);
}

model::StepStatus RobotLoop::expand_heard(std::span<const std::uint32_t> state, const std::vector<ObjectId>& heard) {
  successors_.clear();
  records_.clear();
  if (error_state(state)) return model::StepStatus::error;
  if (state[halted_word()] != 0) return model::StepStatus::halted;
  const std::uint32_t first = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  const std::span<const std::uint32_t> memory(state.begin() + first, state.begin() + words_);
  const bool calm = !scenario_.slow || quiet(state);
  inputs(state, may_hear(state) ? heard : std::vector<ObjectId>{}, nullptr, calm, memory, {&successors_, &records_});
  return model::StepStatus::finished;
}

bool RobotLoop::quiet(std::span<const std::uint32_t> state) {
  if (error_state(state)) return false;
  if (state[halted_word()] != 0) return true;
  quiet_states_.clear();
  quiet_records_.clear();
  const std::uint32_t first = sent_word(0) + static_cast<std::uint32_t>(sendable_.size());
  inputs(state, {}, nullptr, false, std::span<const std::uint32_t>(state.begin() + first, state.begin() + words_),
         Out{&quiet_states_, &quiet_records_});
  for (const auto& s : quiet_states_) {
    for (std::uint32_t w = 0; w < first; ++w) {
      if (w >= received_word(0) && w < sent_word(0)) continue;  // what arrived is the tick's, not the robot's
      if (s[w] != state[w]) return false;
    }
  }
  return true;
}

std::string RobotLoop::input_text(const TickInput& input) const {
  const auto& objects = object_names();
  std::string out = fmt::format("received {{{}}}", names(objects, input.received));
  if (input.received.empty()) out = "nothing received";
  for (const auto& [a, response] : input.answers) {
    for (const auto& ans : answerable_) {
      if (ans.agent == a && std::find(ans.responses.begin(), ans.responses.end(), response) != ans.responses.end()) {
        if (fsm_) {
          out += fmt::format(", sensor {} -> {}", objects[ans.request], objects[response]);
        } else {
          out += fmt::format(", {} answered {} -> {}", model_->agents()[a].name, objects[ans.request],
                             objects[response]);
        }
        break;
      }
    }
  }
  return out;
}

std::string RobotLoop::controller_text(std::span<const std::uint32_t> state) const {
  if (fsm_) {
    std::string out = fmt::format("state {}", fsm_->states[state[0]].name);
    out += state[1] == 0 ? ", no event" : fmt::format(", event {}", fsm_->events[state[1] - 1].name);
    return out;
  }
  model::Configuration c{{state.begin(), state.begin() + base_}};
  return model_->to_text(c);
}

std::string RobotLoop::state_text(std::span<const std::uint32_t> state) const {
  const auto& objects = object_names();
  std::string out = controller_text(state);
  out += fmt::format(" | led {} motion {}", to_string(static_cast<Colour>(state[led_word()])),
                     to_string(static_cast<Motion>(state[motion_word()])));
  auto list = [&](const std::vector<ObjectId>& list_objects, std::uint32_t first) {
    std::string s;
    for (std::size_t i = 0; i < list_objects.size(); ++i) {
      if (state[first + i] != 0) s += (s.empty() ? "" : " ") + objects[list_objects[i]];
    }
    return s;
  };
  out += fmt::format(" received {{{}}} sent {{{}}}", list(receivable_, received_word(0)), list(sendable_, sent_word(0)));
  if (sequence_word_ != kNoWord) out += fmt::format(" tick {}/{}", state[sequence_word_], sequence_.size());
  if (window_word_ != kNoWord) {
    out += fmt::format(" messages in the last {} ticks: {}", scenario_.rate->per - 1, std::popcount(state[window_word_]));
  }
  if (state[halted_word()] != 0) out += " (robot stopped: halted)";
  return out;
}

}  // namespace xpmc::kilobot

namespace xpmc::kilobot {

namespace {
std::uint32_t read_word(std::span<const std::uint32_t> words, std::size_t& at) {
  if (at >= words.size()) throw std::invalid_argument("a tick label ends early");
  return words[at++];
}
}  // namespace

void append_label(const TickRecord& record, std::vector<std::uint32_t>& out) {
  out.push_back(static_cast<std::uint32_t>(record.input.received.size()));
  out.insert(out.end(), record.input.received.begin(), record.input.received.end());
  out.push_back(static_cast<std::uint32_t>(record.input.answers.size()));
  for (const auto& [agent, object] : record.input.answers) out.insert(out.end(), {agent, object});
  out.push_back(record.fsm_transition ? *record.fsm_transition + 1 : 0);
  out.push_back(record.fsm_last_message ? *record.fsm_last_message + 1 : 0);
  out.push_back(static_cast<std::uint32_t>(record.choice.size()));
  model::append_label(record.status, record.choice, record.error, out);
}

TickRecord read_tick_label(std::span<const std::uint32_t> words, std::size_t& at) {
  TickRecord r;
  const std::uint32_t received = read_word(words, at);
  if (received > words.size() - at) throw std::invalid_argument("a tick label's messages");
  r.input.received.assign(words.begin() + static_cast<std::ptrdiff_t>(at),
                          words.begin() + static_cast<std::ptrdiff_t>(at + received));
  at += received;
  const std::uint32_t answers = read_word(words, at);
  if (answers > (words.size() - at) / 2) throw std::invalid_argument("a tick label's answers");
  for (std::uint32_t i = 0; i < answers; ++i) {
    const std::uint32_t agent = read_word(words, at);
    r.input.answers.emplace_back(agent, read_word(words, at));
  }
  if (const std::uint32_t t = read_word(words, at); t != 0) r.fsm_transition = t - 1;
  if (const std::uint32_t m = read_word(words, at); m != 0) r.fsm_last_message = m - 1;
  const std::uint32_t agents = read_word(words, at);
  if (agents > words.size() - at) throw std::invalid_argument("a tick label's choices");
  auto step = model::read_step_label(words, at, agents);
  r.status = step.status;
  r.choice = std::move(step.choice);
  r.error = step.error;
  return r;
}

}  // namespace xpmc::kilobot
