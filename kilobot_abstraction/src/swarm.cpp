#include "xpmc/kilobot_abstraction/swarm.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_set>

#include <fmt/format.h>

#include "xpmc/model/suggest.hpp"

namespace xpmc::kilobot {

namespace {

using model::ObjectId;

constexpr std::size_t kMaxIncoming = 8;  // 2^8 ways to hear the links into one follower

}  // namespace

namespace {
std::vector<Controller> colonies(const std::vector<const model::CompiledModel*>& models) {
  std::vector<Controller> out;
  for (const auto* m : models) out.push_back({m, nullptr});
  return out;
}
}  // namespace

SwarmLoop::SwarmLoop(std::vector<const model::CompiledModel*> models, const Profile& profile, model::Mode mode,
                     const Scenario& scenario, model::Diagnostics& diagnostics)
    : SwarmLoop(colonies(models), profile, mode, scenario, diagnostics) {}

SwarmLoop::SwarmLoop(std::vector<Controller> models, const Profile& profile, model::Mode mode,
                     const Scenario& scenario, model::Diagnostics& diagnostics)
    : scenario_(scenario) {
  delivery_ = scenario.delivery.value_or(profile.delivery);
  const Scenario own = scenario.follower_part();
  for (std::size_t r = 0; r < scenario.robots.size(); ++r) {
    if (scenario.robots[r].leader) {
      follower_of_.push_back(-1);
      continue;
    }
    follower_of_.push_back(static_cast<std::int32_t>(robot_of_.size()));
    robot_of_.push_back(r);
  }
  if (models.size() != robot_of_.size()) {
    diagnostics.error("swarm-models", {},
                      fmt::format("the swarm has {} followers but {} colonies were given", robot_of_.size(),
                                  models.size()));
    return;
  }
  for (std::size_t k = 0; k < models.size(); ++k) {
    model::Diagnostics again;  // the same problems for every follower: reported once
    loops_.push_back(std::make_unique<RobotLoop>(models[k], profile, mode, own, k == 0 ? diagnostics : again));
    offsets_.push_back(words_);
    words_ += loops_.back()->word_count();
  }
  for (std::size_t l = 0; l < scenario.links.size(); ++l) {
    const Link& link = scenario.links[l];
    up_word_.push_back(link.movable ? words_++ : RobotLoop::kNoWord);
    last_word_.push_back(delivery_ == Delivery::changed_only ? words_++ : RobotLoop::kNoWord);
    const auto to = static_cast<std::size_t>(follower_of_[link.to]);
    RobotLoop& receiver = *loops_[to];
    std::vector<ObjectId> objects;
    if (scenario.robots[link.from].leader) {
      for (const auto& name : scenario.robots[link.from].sends) {
        if (auto o = receiver.find_object(name)) {
          objects.push_back(*o);
        } else {
          diagnostics.error("swarm-message", scenario.robots[link.from].where,
                            fmt::format("leader {} sends '{}', which the {} of robot {} does not know{}", link.from,
                                        name, receiver.is_fsm() ? "FSM" : "colony", link.to,
                                        model::did_you_mean(name, receiver.object_names())));
        }
      }
    } else {
      const RobotLoop& sender = *loops_[static_cast<std::size_t>(follower_of_[link.from])];
      for (ObjectId s : sender.sendable()) {
        const std::string& name = sender.object_names()[s];
        if (auto o = receiver.find_object(name)) {
          objects.push_back(*o);
        } else {
          // what the firmware does with a message of an object its colony
          // lacks: nothing; said, not silently dropped
          diagnostics.warning("swarm-message-ignored", scenario.robots[link.to].where,
                              fmt::format("robot {} may send '{}', which the {} of robot {} does not know: robot {} "
                                          "ignores it",
                                          link.from, name, receiver.is_fsm() ? "FSM" : "colony", link.to, link.to));
        }
      }
    }
    for (ObjectId o : objects) receiver.add_arriving(o);
    leader_objects_.push_back(scenario.robots[link.from].leader ? objects : std::vector<ObjectId>{});
  }
  for (std::size_t k = 0; k < loops_.size(); ++k) {
    std::size_t incoming = 0;
    for (const auto& link : scenario.links) incoming += link.to == robot_of_[k] ? 1 : 0;
    if (incoming > kMaxIncoming) {
      diagnostics.error("swarm-links", {},
                        fmt::format("robot {} hears {} robots; at most {} are supported", robot_of_[k], incoming,
                                    kMaxIncoming));
    }
  }
}

std::uint32_t SwarmLoop::last_word_max(std::size_t link) const noexcept {
  const Link& l = scenario_.links[link];
  if (scenario_.robots[l.from].leader) return 2;  // never heard, or heard (a leader's message never changes)
  const auto n = loops_[static_cast<std::size_t>(follower_of_[l.from])]->sendable().size();
  return (1u << n);  // the message's bitmask plus one
}

std::vector<std::uint32_t> SwarmLoop::initial() const {
  std::vector<std::uint32_t> w;
  for (const auto& loop : loops_) {
    auto i = loop->initial();
    w.insert(w.end(), i.begin(), i.end());
  }
  w.resize(words_, 0);
  for (auto u : up_word_) {
    if (u != RobotLoop::kNoWord) w[u] = 1;  // every link is up at the start
  }
  return w;
}

bool SwarmLoop::error_state(std::span<const std::uint32_t> state) const {
  for (std::size_t k = 0; k < loops_.size(); ++k) {
    if (loops_[k]->error_state(robot_state(state, k))) return true;
  }
  return false;
}

bool SwarmLoop::message(std::span<const std::uint32_t> state, std::size_t link, std::vector<ObjectId>& objects,
                        std::uint32_t& code) const {
  const Link& l = scenario_.links[link];
  objects.clear();
  code = 0;
  if (up_word_[link] != RobotLoop::kNoWord && state[up_word_[link]] == 0) return false;
  if (scenario_.robots[l.from].leader) {
    objects = leader_objects_[link];
    code = 0;
    return !objects.empty();
  }
  const auto from = static_cast<std::size_t>(follower_of_[l.from]);
  const RobotLoop& sender = *loops_[from];
  const RobotLoop& receiver = *loops_[static_cast<std::size_t>(follower_of_[l.to])];
  const auto s = robot_state(state, from);
  for (std::size_t i = 0; i < sender.sendable().size(); ++i) {
    if (s[sender.sent_word(i)] == 0) continue;
    code |= 1u << i;
    if (auto o = receiver.find_object(sender.object_names()[sender.sendable()[i]])) objects.push_back(*o);
  }
  return code != 0;
}

model::StepStatus SwarmLoop::expand(std::span<const std::uint32_t> state) {
  successors_.clear();
  records_.clear();
  if (error_state(state)) return model::StepStatus::error;
  bool all_halted = true;
  for (std::size_t k = 0; k < loops_.size(); ++k) {
    all_halted = all_halted && robot_state(state, k)[loops_[k]->halted_word()] != 0;
  }
  if (all_halted) return model::StepStatus::halted;

  // Per follower, its possible ticks: the robot state after, how, and the
  // links whose message counted.
  struct Option {
    std::vector<std::uint32_t> words;
    TickRecord record;
    std::vector<std::uint32_t> counted;                              // links
    std::vector<std::pair<std::uint32_t, std::uint32_t>> remembered;  // (word, value)
  };
  std::vector<std::vector<Option>> options(loops_.size());
  std::vector<ObjectId> objects, heard;
  for (std::size_t k = 0; k < loops_.size(); ++k) {
    RobotLoop& loop = *loops_[k];
    const auto own = robot_state(state, k);
    std::vector<std::uint32_t> live;  // links into k with a message now
    std::vector<std::vector<ObjectId>> carried;
    std::vector<std::uint32_t> codes;
    if (own[loop.halted_word()] == 0 && !loop.error_state(own) && loop.may_hear(own)) {
      for (std::uint32_t l = 0; l < scenario_.links.size(); ++l) {
        std::uint32_t code = 0;
        if (scenario_.links[l].to != robot_of_[k] || !message(state, l, objects, code)) continue;
        live.push_back(l);
        carried.push_back(objects);
        codes.push_back(code);
      }
    }
    const std::uint32_t all = (1u << live.size()) - 1;
    for (std::uint32_t subset = 0; subset <= all; ++subset) {
      if (scenario_.hearing == Hearing::always && subset != all) continue;
      heard.clear();
      std::vector<std::uint32_t> counted;
      std::vector<std::pair<std::uint32_t, std::uint32_t>> remembered;
      for (std::size_t i = 0; i < live.size(); ++i) {
        if (!((subset >> i) & 1)) continue;
        const std::uint32_t l = live[i];
        if (last_word_[l] != RobotLoop::kNoWord) {
          // changed-only: a message equal to the last one heard on the link does not count
          if (state[last_word_[l]] == codes[i] + 1) continue;
          remembered.emplace_back(last_word_[l], codes[i] + 1);
        }
        counted.push_back(l);
        heard.insert(heard.end(), carried[i].begin(), carried[i].end());
      }
      const auto status = loop.expand_heard(own, heard);
      if (status != model::StepStatus::finished) {  // halted or error: the robot stays as it is
        Option o{{own.begin(), own.end()}, {}, {}, {}};
        o.record.status = model::StepStatus::halted;
        options[k].push_back(std::move(o));
        break;
      }
      for (std::size_t i = 0; i < loop.successor_count(); ++i) {
        const auto s = loop.successor(i);
        options[k].push_back({{s.begin(), s.end()}, loop.successor_record(i), counted, remembered});
      }
    }
  }
  // Movable links that may change this tick: either end moves.
  std::vector<std::uint32_t> changeable;
  auto moves = [&](std::uint32_t robot) {
    const auto f = follower_of_[robot];
    if (f < 0) return false;
    const auto s = robot_state(state, static_cast<std::size_t>(f));
    return s[loops_[static_cast<std::size_t>(f)]->motion_word()] != static_cast<std::uint32_t>(Motion::stop);
  };
  for (std::uint32_t l = 0; l < scenario_.links.size(); ++l) {
    if (up_word_[l] != RobotLoop::kNoWord && (moves(scenario_.links[l].from) || moves(scenario_.links[l].to))) {
      changeable.push_back(l);
    }
  }
  // The product.
  std::unordered_set<std::vector<std::uint32_t>, StateWordsHash> seen;
  std::vector<std::size_t> pick(loops_.size(), 0);
  std::vector<std::uint32_t> next(words_);
  for (;;) {
    for (std::uint32_t flips = 0; flips < (1u << changeable.size()); ++flips) {
      std::copy(state.begin(), state.end(), next.begin());
      SwarmRecord rec;
      for (std::size_t k = 0; k < loops_.size(); ++k) {
        const Option& o = options[k][pick[k]];
        std::copy(o.words.begin(), o.words.end(), next.begin() + offsets_[k]);
        rec.ticks.push_back(o.record);
        rec.heard.insert(rec.heard.end(), o.counted.begin(), o.counted.end());
        for (const auto& [w, v] : o.remembered) next[w] = v;
      }
      for (std::size_t i = 0; i < changeable.size(); ++i) {
        if ((flips >> i) & 1) next[up_word_[changeable[i]]] ^= 1;
      }
      if (seen.insert(next).second) {
        successors_.push_back(next);
        records_.push_back(std::move(rec));
      }
    }
    std::size_t k = 0;
    for (; k < loops_.size(); ++k) {
      if (++pick[k] < options[k].size()) break;
      pick[k] = 0;
    }
    if (k == loops_.size()) break;
  }
  return model::StepStatus::finished;
}

std::string SwarmLoop::state_text(std::span<const std::uint32_t> state) const {
  std::string out;
  for (std::size_t k = 0; k < loops_.size(); ++k) {
    out += fmt::format("{}robot {}: {}", k ? "\n" : "", robot_of_[k], loops_[k]->state_text(robot_state(state, k)));
  }
  std::string down;
  for (std::size_t l = 0; l < scenario_.links.size(); ++l) {
    if (up_word_[l] != RobotLoop::kNoWord && state[up_word_[l]] == 0) {
      down += fmt::format(" [{}, {}]", scenario_.links[l].from, scenario_.links[l].to);
    }
  }
  if (!down.empty()) out += "\nlinks down:" + down;
  return out;
}

}  // namespace xpmc::kilobot

namespace xpmc::kilobot {

void append_label(const SwarmRecord& record, std::vector<std::uint32_t>& out) {
  out.push_back(static_cast<std::uint32_t>(record.ticks.size()));
  for (const TickRecord& tick : record.ticks) append_label(tick, out);
  out.push_back(static_cast<std::uint32_t>(record.heard.size()));
  out.insert(out.end(), record.heard.begin(), record.heard.end());
}

SwarmRecord read_swarm_label(std::span<const std::uint32_t> words, std::size_t& at) {
  auto next = [&] {
    if (at >= words.size()) throw std::invalid_argument("a swarm label ends early");
    return words[at++];
  };
  SwarmRecord r;
  const std::uint32_t ticks = next();
  if (ticks > words.size() - at) throw std::invalid_argument("a swarm label's ticks");
  for (std::uint32_t i = 0; i < ticks; ++i) r.ticks.push_back(read_tick_label(words, at));
  const std::uint32_t heard = next();
  if (heard > words.size() - at) throw std::invalid_argument("a swarm label's links");
  for (std::uint32_t i = 0; i < heard; ++i) r.heard.push_back(next());
  return r;
}

}  // namespace xpmc::kilobot

namespace xpmc::kilobot {

SwarmLoop::SwarmLoop(const SwarmLoop& other)
    : scenario_(other.scenario_),
      follower_of_(other.follower_of_),
      robot_of_(other.robot_of_),
      offsets_(other.offsets_),
      up_word_(other.up_word_),
      last_word_(other.last_word_),
      leader_objects_(other.leader_objects_),
      delivery_(other.delivery_),
      words_(other.words_) {
  for (const auto& loop : other.loops_) loops_.push_back(std::make_unique<RobotLoop>(*loop));
}

}  // namespace xpmc::kilobot
