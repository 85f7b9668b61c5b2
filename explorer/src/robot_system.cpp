#include "xpmc/explorer/robot_system.hpp"

#include <array>

#include <fmt/format.h>

namespace xpmc::explorer {

namespace {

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

 private:
  std::uint32_t word_;
  std::array<E, N> values_;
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
    : loop_(model, profile, mode, scenario, diagnostics),
      colony_(std::make_unique<ColonySystem>(model, mode, injections_of(loop_))) {
  model::Diagnostics again;  // the same problems, already reported
  probe_ = std::make_unique<kilobot::RobotLoop>(model, profile, mode, scenario, again);
}

void RobotSystem::add_arriving(model::ObjectId object) {
  loop_.add_arriving(object);
  probe_->add_arriving(object);
  colony_ = std::make_unique<ColonySystem>(loop_.model(), colony_->mode(), injections_of(loop_));
}

std::vector<WordDomain> RobotSystem::domains() const {
  std::vector<WordDomain> d = colony_->domains();
  const std::uint32_t base = loop_.model().word_count();
  d.resize(loop_.word_count());
  const auto max = loop_.extra_word_maxima();
  for (std::size_t i = 0; i < max.size(); ++i) d[base + i].max = max[i];
  return d;
}

std::string RobotSystem::word_text(std::uint32_t word) const {
  if (word < loop_.model().word_count()) return colony_->word_text(word);
  if (word == loop_.led_word()) return "the LED";
  if (word == loop_.motion_word()) return "the motion";
  if (word == loop_.halted_word()) return "the robot's halted flag";
  const auto& objects = loop_.model().objects();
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
  if (atom.op == Op::name && atom.text == "led") {
    return std::make_unique<Enumerated<Colour, 5>>(
        loop_.led_word(), std::array{Colour::off, Colour::red, Colour::green, Colour::blue, Colour::white});
  }
  if (atom.op == Op::name && atom.text == "motion") {
    return std::make_unique<Enumerated<Motion, 4>>(
        loop_.motion_word(), std::array{Motion::stop, Motion::straight, Motion::left, Motion::right});
  }
  if (atom.op == Op::name && atom.text == "quiet") return std::make_unique<Quiet>(*probe_);
  if (atom.op == Op::count && (atom.text == "recv" || atom.text == "sent")) {
    const bool recv = atom.text == "recv";
    const auto& objects = recv ? loop_.receivable() : loop_.sendable();
    std::vector<std::uint32_t> words;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (pattern_matches(atom.pattern, loop_.model().objects()[objects[i]])) {
        words.push_back(recv ? loop_.received_word(i) : loop_.sent_word(i));
      }
    }
    if (words.empty()) {
      diagnostics.error("property-unknown-object", atom.range,
                        fmt::format("no object that can be {} matches '{}'", recv ? "received" : "sent", atom.pattern));
      return nullptr;
    }
    return std::make_unique<Word>(std::move(words));
  }
  return colony_->resolve(atom, diagnostics);
}

}  // namespace xpmc::explorer
