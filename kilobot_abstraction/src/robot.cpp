#include "xpmc/kilobot_abstraction/robot.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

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

}  // namespace

RobotLoop::RobotLoop(const model::CompiledModel& model, const Profile& profile, model::Mode mode)
    : model_(model), profile_(profile), stepper_(model, mode) {
  const auto& m = model_;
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
  if (receivable_.size() > kMaxReceivable) {
    throw std::invalid_argument(fmt::format("{} objects can arrive in messages; at most {} are supported",
                                            receivable_.size(), kMaxReceivable));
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
      for (ObjectId o : ans.responses) injections_.push_back({a, o});
      answerable_.push_back(std::move(ans));
    }
    if (motion_agent_ < 0 && agent.name == profile_.motion_agent) motion_agent_ = static_cast<std::int32_t>(a);
    if (led_agent_ < 0 && agent.name == profile_.led_agent) led_agent_ = static_cast<std::int32_t>(a);
  }
  for (ObjectId r : receivable_) injections_.push_back({Injection::kMessage, r});
  for (const auto& o : profile_.motion_objects) {
    if (auto id = m.find_object(o.object)) motion_objects_.emplace_back(*id, o.meaning);
  }
  for (const auto& o : profile_.led_objects) {
    if (auto id = m.find_object(o.object)) led_objects_.emplace_back(*id, o.meaning);
  }
  words_ = base_ + 3 + static_cast<std::uint32_t>(receivable_.size() + sendable_.size());
  scratch_.words.resize(base_);
}

std::vector<std::uint32_t> RobotLoop::initial() const {
  std::vector<std::uint32_t> w(model_.initial().words);
  w.resize(words_, 0);  // LED off, motors stopped, running, nothing received or sent
  return w;
}

void RobotLoop::add(std::vector<std::uint32_t> words, const TickInput& input) {
  for (const auto& s : successors_) {
    if (s == words) return;
  }
  successors_.push_back(std::move(words));
  inputs_.push_back(input);
}

// One tick for one input (semantics.md section 7, steps 1 to 5).
void RobotLoop::tick(std::span<const std::uint32_t> state, const TickInput& input) {
  const auto& m = model_;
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
  std::vector<std::uint32_t> sent(state.begin() + sent_word(0), state.begin() + words_);
  if (end_ >= 0 && scratch_.words[m.env_word(m.out_global_env(), static_cast<ObjectId>(end_))] != 0) {
    for (std::size_t i = 0; i < sendable_.size(); ++i) {
      sent[i] = scratch_.words[m.env_word(m.out_global_env(), sendable_[i])] != 0 ? 1 : 0;
    }
    for (ObjectId o = 0; o < m.objects().size(); ++o) scratch_.words[m.env_word(m.out_global_env(), o)] = 0;
  }
  auto extras = [&](std::vector<std::uint32_t>& w, std::uint32_t led, std::uint32_t motion, bool halted) {
    w.resize(words_, 0);
    w[led_word()] = led;
    w[motion_word()] = motion;
    w[halted_word()] = halted ? 1 : 0;
    for (std::size_t i = 0; i < receivable_.size(); ++i) {
      w[received_word(i)] = std::find(input.received.begin(), input.received.end(), receivable_[i]) !=
                                    input.received.end()
                                ? 1
                                : 0;
    }
    std::copy(sent.begin(), sent.end(), w.begin() + sent_word(0));
  };
  // 4. one colony step; after halted or error the robot stops for good
  const auto status = stepper_.enumerate(scratch_);
  if (status == model::StepStatus::halted) {
    std::vector<std::uint32_t> w(scratch_.words);
    extras(w, static_cast<std::uint32_t>(Colour::green), static_cast<std::uint32_t>(Motion::stop), true);
    add(std::move(w), input);
    return;
  }
  for (const auto& s : stepper_.successors()) {
    std::vector<std::uint32_t> w(s.words.begin(), s.words.end());
    if (s.status == model::StepStatus::error) {
      extras(w, static_cast<std::uint32_t>(Colour::red), static_cast<std::uint32_t>(Motion::stop), false);
      add(std::move(w), input);
      continue;
    }
    // 5. the output module: the objects of the motion and LED agents, in
    //    slot order, the last one that means something winning; without
    //    one the motors and the LED keep what they had
    std::uint32_t motion = state[motion_word()], led = state[led_word()];
    auto scan = [&](std::int32_t agent, const auto& table, std::uint32_t& value) {
      if (agent < 0) return;
      const auto& a = m.agents()[static_cast<std::uint32_t>(agent)];
      for (std::uint32_t k = 0; k < a.capacity; ++k) {
        for (const auto& [object, meaning] : table) {
          if (w[a.first_slot + k] == object) value = static_cast<std::uint32_t>(meaning);
        }
      }
    };
    scan(motion_agent_, motion_objects_, motion);
    scan(led_agent_, led_objects_, led);
    extras(w, led, motion, false);
    add(std::move(w), input);
  }
}

model::StepStatus RobotLoop::expand(std::span<const std::uint32_t> state) {
  successors_.clear();
  inputs_.clear();
  if (error_state(state)) return model::StepStatus::error;
  if (state[halted_word()] != 0) return model::StepStatus::halted;
  // the requests held now, and their possible answers
  std::vector<const Answerable*> asked;
  for (const auto& ans : answerable_) {
    const auto& agent = model_.agents()[ans.agent];
    const auto* slots = state.data() + agent.first_slot;
    if (std::find(slots, slots + agent.capacity, ans.request) != slots + agent.capacity) asked.push_back(&ans);
  }
  std::vector<std::size_t> pick(asked.size(), 0);
  TickInput input;
  for (std::uint32_t mask = 0; mask < (1u << receivable_.size()); ++mask) {
    input.received.clear();
    for (std::size_t i = 0; i < receivable_.size(); ++i) {
      if ((mask >> i) & 1) input.received.push_back(receivable_[i]);
    }
    std::fill(pick.begin(), pick.end(), 0);
    for (;;) {
      input.answers.clear();
      for (std::size_t i = 0; i < asked.size(); ++i) input.answers.emplace_back(asked[i]->agent, asked[i]->responses[pick[i]]);
      tick(state, input);
      std::size_t i = 0;
      for (; i < asked.size(); ++i) {
        if (++pick[i] < asked[i]->responses.size()) break;
        pick[i] = 0;
      }
      if (i == asked.size()) break;
    }
  }
  return model::StepStatus::finished;
}

std::string RobotLoop::state_text(std::span<const std::uint32_t> state) const {
  model::Configuration c{{state.begin(), state.begin() + base_}};
  std::string out = model_.to_text(c);
  out += fmt::format(" | led {} motion {}", to_string(static_cast<Colour>(state[led_word()])),
                     to_string(static_cast<Motion>(state[motion_word()])));
  auto list = [&](const std::vector<ObjectId>& objects, std::uint32_t first) {
    std::string s;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (state[first + i] != 0) s += (s.empty() ? "" : " ") + model_.objects()[objects[i]];
    }
    return s;
  };
  out += fmt::format(" received {{{}}} sent {{{}}}", list(receivable_, received_word(0)), list(sendable_, sent_word(0)));
  if (state[halted_word()] != 0) out += " (robot stopped: halted)";
  return out;
}

}  // namespace xpmc::kilobot
