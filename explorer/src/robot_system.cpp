#include "xpmc/explorer/robot_system.hpp"

#include <array>
#include <stdexcept>

#include <fmt/format.h>

#include "loop_labels.hpp"

#include "xpmc/model/suggest.hpp"

namespace xpmc::explorer {

namespace {

// The names a robot knows besides its counts (the checker's own, status, and the loop's).
constexpr std::array<std::string_view, 10> kRobotNames{"halted",  "error",   "deadlock", "terminal", "running",
                                                       "initial", "status",  "led",      "motion",   "quiet"};

Injections injections_of(const kilobot::RobotLoop& loop) {
  Injections in;
  for (const auto& i : loop.injections()) {
    if (i.agent == kilobot::Injection::kMessage) {
      in.env_objects.emplace_back(loop.model().in_global_env(), i.object);
    } else {
      in.agent_objects.emplace_back(i.agent, i.object);
    }
  }
  return in;
}

// An observable with named values: led, motion.
template <typename E, std::size_t N>
class Enumerated final : public Term {
 public:
  Enumerated(std::uint32_t word, std::array<E, N> values) : word_(word), values_(values) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override { return state[word_]; }
  std::optional<std::int64_t> symbol(std::string_view name) const override {
    for (E v : values_) {
      if (kilobot::to_string(v) == name) return static_cast<std::int64_t>(v);
    }
    return std::nullopt;
  }
  std::vector<std::string> symbols() const override {
    std::vector<std::string> out;
    for (E v : values_) out.emplace_back(kilobot::to_string(v));
    return out;
  }

 private:
  std::uint32_t word_;
  std::array<E, N> values_;
};

// An FSM's state or event: a word whose values have names.
class Named final : public Term {
 public:
  Named(std::uint32_t word, std::int64_t first, std::vector<std::string> names)
      : word_(word), first_(first), names_(std::move(names)) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override { return state[word_]; }
  std::optional<std::int64_t> symbol(std::string_view name) const override {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return first_ + static_cast<std::int64_t>(i);
    }
    return std::nullopt;
  }
  std::vector<std::string> symbols() const override { return names_; }

 private:
  std::uint32_t word_;
  std::int64_t first_;
  std::vector<std::string> names_;
};

class Word final : public Term {
 public:
  explicit Word(std::vector<std::uint32_t> words) : words_(std::move(words)) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override {
    std::int64_t n = 0;
    for (auto w : words_) n += state[w];
    return n;
  }

 private:
  std::vector<std::uint32_t> words_;
};


}  // namespace

namespace {
// `quiet`: whether a tick without messages would change nothing.
class Quiet final : public Term {
 public:
  explicit Quiet(kilobot::RobotLoop& loop) : loop_(loop) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override { return loop_.quiet(state) ? 1 : 0; }

 private:
  kilobot::RobotLoop& loop_;
};
}  // namespace

RobotSystem::RobotSystem(const model::CompiledModel& model, const kilobot::Profile& profile, model::Mode mode)
    : loop_(model, profile, mode),
      probe_(std::make_unique<kilobot::RobotLoop>(model, profile, mode)),
      colony_(std::make_unique<ColonySystem>(model, mode, injections_of(loop_))) {}

RobotSystem::RobotSystem(const model::CompiledModel& model, const kilobot::Profile& profile, model::Mode mode,
                         const kilobot::Scenario& scenario, model::Diagnostics& diagnostics)
    : RobotSystem(kilobot::Controller{&model, nullptr}, profile, mode, scenario, diagnostics) {}

RobotSystem::RobotSystem(const kilobot::Controller& controller, const kilobot::Profile& profile, model::Mode mode,
                         const kilobot::Scenario& scenario, model::Diagnostics& diagnostics)
    : loop_(controller, profile, mode, scenario, diagnostics) {
  if (controller.colony) colony_ = std::make_unique<ColonySystem>(*controller.colony, mode, injections_of(loop_));
  model::Diagnostics again;  // the same problems, already reported
  probe_ = std::make_unique<kilobot::RobotLoop>(controller, profile, mode, scenario, again);
}

RobotSystem::RobotSystem(const kilobot::RobotLoop& loop)
    : loop_(loop), probe_(std::make_unique<kilobot::RobotLoop>(loop)) {
  if (!loop_.is_fsm()) colony_ = std::make_unique<ColonySystem>(loop_.model(), loop_.mode(), injections_of(loop_));
}

void RobotSystem::add_arriving(model::ObjectId object) {
  loop_.add_arriving(object);
  probe_->add_arriving(object);
  if (colony_) colony_ = std::make_unique<ColonySystem>(loop_.model(), colony_->mode(), injections_of(loop_));
}

model::StepStatus RobotSystem::successors(std::span<const std::uint32_t> state, Successors& out) const {
  return detail::loop_successors(this, loop_, state, out);
}

kilobot::TickRecord RobotSystem::tick_record(std::span<const std::uint32_t> label) const {
  return detail::whole_label(label, kilobot::read_tick_label);
}

std::string RobotSystem::label_text(std::span<const std::uint32_t> label) const {
  return detail::input_text(loop_.object_names(), tick_record(label).input);
}

std::vector<WordDomain> RobotSystem::domains() const {
  std::vector<WordDomain> d;
  if (colony_) {
    d = colony_->domains();
  } else {  // an FSM: its state and its latched event plus one
    d.resize(2);
    d[0].max = static_cast<std::uint32_t>(loop_.fsm().states.size() - 1);
    d[1].max = static_cast<std::uint32_t>(loop_.fsm().events.size());
  }
  const std::uint32_t base = loop_.controller_words();
  d.resize(loop_.word_count());
  const auto max = loop_.extra_word_maxima();
  for (std::size_t i = 0; i < max.size(); ++i) d[base + i].max = max[i];
  return d;
}

std::string RobotSystem::word_text(std::uint32_t word) const {
  if (!colony_ && word == 0) return "the FSM's state";
  if (!colony_ && word == 1) return "the FSM's latched event";
  if (word < loop_.controller_words()) return colony_->word_text(word);
  if (word == loop_.led_word()) return "the LED";
  if (word == loop_.motion_word()) return "the motion";
  if (word == loop_.halted_word()) return "the robot's halted flag";
  const auto& objects = loop_.object_names();
  for (std::size_t i = 0; i < loop_.receivable().size(); ++i) {
    if (word == loop_.received_word(i)) return fmt::format("whether {} arrived", objects[loop_.receivable()[i]]);
  }
  for (std::size_t i = 0; i < loop_.sendable().size(); ++i) {
    if (word == loop_.sent_word(i)) return fmt::format("whether {} is sent", objects[loop_.sendable()[i]]);
  }
  if (word == loop_.sequence_word()) return "the position in the scenario's sequence";
  if (word == loop_.window_word()) return "the scenario's recent ticks with messages";
  return fmt::format("the scenario's memory (word {})", word);
}

std::unique_ptr<Term> RobotSystem::resolve(const Expr& atom, model::Diagnostics& diagnostics) const {
  using kilobot::Colour;
  using kilobot::Motion;
  // led and motion of a colony without the agent the profile names for
  // them never change: say so, as a property about them holds vacuously
  auto missing_agent = [&](std::int32_t agent, const std::string& name, std::string_view what,
                           std::string_view stays) {
    if (!colony_ || agent >= 0) return;
    model::NearestName near(name);
    for (const auto& a : loop_.model().agents()) near.consider(a.name);
    diagnostics.warning("property-no-agent", atom.range,
                        name.empty() ? fmt::format("the profile '{}' names no agent for the {}, so {} is always {}",
                                                   loop_.profile().name, what, atom.text, stays)
                                     : fmt::format("the colony has no agent '{}', which the profile '{}' says "
                                                   "drives the {}, so {} is always {}{}",
                                                   name, loop_.profile().name, what, atom.text, stays,
                                                   near.did_you_mean()));
  };
  if (atom.op == Op::name && atom.text == "led") {
    missing_agent(loop_.led_agent(), loop_.profile().led_agent, "LED", "off");
    return std::make_unique<Enumerated<Colour, 5>>(
        loop_.led_word(), std::array{Colour::off, Colour::red, Colour::green, Colour::blue, Colour::white});
  }
  if (atom.op == Op::name && atom.text == "motion") {
    missing_agent(loop_.motion_agent(), loop_.profile().motion_agent, "motors", "stop");
    return std::make_unique<Enumerated<Motion, 4>>(
        loop_.motion_word(), std::array{Motion::stop, Motion::straight, Motion::left, Motion::right});
  }
  if (atom.op == Op::name && atom.text == "quiet") return std::make_unique<Quiet>(*probe_);
  if (atom.op == Op::count && (atom.text == "recv" || atom.text == "sent")) {
    const bool recv = atom.text == "recv";
    const auto& objects = recv ? loop_.receivable() : loop_.sendable();
    std::vector<std::uint32_t> words;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (pattern_matches(atom.pattern, loop_.object_names()[objects[i]])) {
        words.push_back(recv ? loop_.received_word(i) : loop_.sent_word(i));
      }
    }
    if (words.empty()) {
      model::NearestName near(atom.pattern);
      for (auto o : objects) near.consider(loop_.object_names()[o]);
      diagnostics.error("property-unknown-object", atom.range,
                        fmt::format("no object that can be {} matches '{}'{}", recv ? "received" : "sent",
                                    atom.pattern, near.did_you_mean()));
      return nullptr;
    }
    return std::make_unique<Word>(std::move(words));
  }
  if (colony_ && atom.op == Op::name && atom.text.find('.') == std::string::npos) {
    model::NearestName near(atom.text);
    near.consider_all(kRobotNames);
    diagnostics.error("property-unknown-name", atom.range,
                      fmt::format("unknown name '{}'{}", atom.text,
                                  near.did_you_mean_or("a robot knows led, motion, quiet, recv[X] and sent[X], the "
                                                       "names halted, error, deadlock, terminal, running and status, "
                                                       "and the colony's counts such as AGENT[object] and "
                                                       "COLONY.halted")));
    return nullptr;
  }
  if (colony_) return colony_->resolve(atom, diagnostics);
  const kilobot::Fsm& fsm = loop_.fsm();
  if (atom.op == Op::name && atom.text == "state") {
    std::vector<std::string> names;
    for (const auto& st : fsm.states) names.push_back(st.name);
    return std::make_unique<Named>(0, 0, std::move(names));
  }
  if (atom.op == Op::name && atom.text == "event") {
    std::vector<std::string> names{"none"};
    for (const auto& ev : fsm.events) names.push_back(ev.name);
    return std::make_unique<Named>(1, 0, std::move(names));
  }
  model::NearestName near(atom.text);
  if (atom.op == Op::count) {
    near.consider_all(std::array<std::string_view, 2>{"recv", "sent"});
  } else {
    near.consider_all(kRobotNames);
    near.consider_all(std::array<std::string_view, 2>{"state", "event"});
  }
  diagnostics.error("property-unknown-name", atom.range,
                    fmt::format("unknown {} '{}'{}", atom.op == Op::count ? "count" : "name",
                                atom.op == Op::count ? fmt::format("{}[{}]", atom.text, atom.pattern) : atom.text,
                                near.did_you_mean_or("an FSM robot knows state and event (compared with their "
                                                     "names), led, motion, quiet, recv[X] and sent[X]")));
  return nullptr;
}

}  // namespace xpmc::explorer
