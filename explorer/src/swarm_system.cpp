#include "xpmc/explorer/swarm_system.hpp"

#include <array>
#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

#include "loop_labels.hpp"

#include "xpmc/model/suggest.hpp"

namespace xpmc::explorer {

namespace {

// A follower's atom, read from its part of the swarm's state.
class Shifted final : public Term {
 public:
  Shifted(std::unique_ptr<Term> inner, std::uint32_t offset, std::uint32_t words)
      : inner_(std::move(inner)), offset_(offset), words_(words) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override {
    return inner_->value(state.subspan(offset_, words_));
  }
  std::optional<std::int64_t> symbol(std::string_view name) const override { return inner_->symbol(name); }
  std::vector<std::string> symbols() const override { return inner_->symbols(); }

 private:
  std::unique_ptr<Term> inner_;
  std::uint32_t offset_, words_;
};

class Constant final : public Term {
 public:
  Constant(std::int64_t v, std::unique_ptr<Term> symbols) : v_(v), symbols_(std::move(symbols)) {}
  std::int64_t value(std::span<const std::uint32_t>) const override { return v_; }
  std::optional<std::int64_t> symbol(std::string_view name) const override {
    return symbols_ ? symbols_->symbol(name) : std::nullopt;
  }
  std::vector<std::string> symbols() const override { return symbols_ ? symbols_->symbols() : std::vector<std::string>{}; }

 private:
  std::int64_t v_;
  std::unique_ptr<Term> symbols_;
};

class AllQuiet final : public Term {
 public:
  AllQuiet(std::vector<std::unique_ptr<Term>> parts) : parts_(std::move(parts)) {}
  std::int64_t value(std::span<const std::uint32_t> state) const override {
    for (const auto& p : parts_) {
      if (p->value(state) == 0) return 0;
    }
    return 1;
  }

 private:
  std::vector<std::unique_ptr<Term>> parts_;
};

}  // namespace

namespace {
std::vector<kilobot::Controller> colonies(const std::vector<const model::CompiledModel*>& models) {
  std::vector<kilobot::Controller> out;
  for (const auto* m : models) out.push_back({m, nullptr});
  return out;
}
}  // namespace

SwarmSystem::SwarmSystem(std::vector<const model::CompiledModel*> models, const kilobot::Profile& profile,
                         model::Mode mode, const kilobot::Scenario& scenario, model::Diagnostics& diagnostics)
    : SwarmSystem(colonies(models), profile, mode, scenario, diagnostics) {}

SwarmSystem::SwarmSystem(std::vector<kilobot::Controller> controllers, const kilobot::Profile& profile,
                         model::Mode mode, const kilobot::Scenario& scenario, model::Diagnostics& diagnostics)
    : swarm_(controllers, profile, mode, scenario, diagnostics) {
  if (diagnostics.has_errors()) return;
  const kilobot::Scenario own = scenario.follower_part();
  for (std::size_t k = 0; k < swarm_.follower_count(); ++k) {
    model::Diagnostics again;
    parts_.push_back(std::make_unique<RobotSystem>(controllers[k], profile, mode, own, again));
    for (const auto& i : swarm_.loop(k).injections()) {
      if (i.agent == kilobot::Injection::kMessage) parts_.back()->add_arriving(i.object);
    }
  }
}

model::StepStatus SwarmSystem::successors(std::span<const std::uint32_t> state, Successors& out) const {
  return detail::loop_successors(this, swarm_, state, out);
}

kilobot::SwarmRecord SwarmSystem::swarm_record(std::span<const std::uint32_t> label) const {
  return detail::whole_label(label, kilobot::read_swarm_label);
}

std::string SwarmSystem::label_text(std::span<const std::uint32_t> label) const {
  const auto record = swarm_record(label);
  std::string out;
  for (std::size_t k = 0; k < record.ticks.size() && k < swarm_.follower_count(); ++k) {
    const std::string in = detail::input_text(swarm_.loop(k).object_names(), record.ticks[k].input);
    if (!in.empty()) out += fmt::format("{}robot {}: {}", out.empty() ? "" : "; ", swarm_.robot_of(k), in);
  }
  return out;
}

std::vector<WordDomain> SwarmSystem::domains() const {
  std::vector<WordDomain> d;
  for (const auto& p : parts_) {
    auto part = p->domains();
    d.insert(d.end(), part.begin(), part.end());
  }
  d.resize(swarm_.word_count());
  for (std::size_t l = 0; l < swarm_.scenario().links.size(); ++l) {
    if (swarm_.up_word(l) != kilobot::RobotLoop::kNoWord) d[swarm_.up_word(l)].max = 1;
    if (swarm_.last_word(l) != kilobot::RobotLoop::kNoWord) d[swarm_.last_word(l)].max = swarm_.last_word_max(l);
  }
  return d;
}

std::string SwarmSystem::state_text(std::span<const std::uint32_t> state) const { return swarm_.state_text(state); }

std::string SwarmSystem::word_text(std::uint32_t word) const {
  for (std::size_t k = 0; k < swarm_.follower_count(); ++k) {
    const auto off = swarm_.offset(k);
    if (word >= off && word < off + swarm_.loop(k).word_count()) {
      return fmt::format("robot {}: {}", swarm_.robot_of(k), parts_[k]->word_text(word - off));
    }
  }
  for (std::size_t l = 0; l < swarm_.scenario().links.size(); ++l) {
    const auto& link = swarm_.scenario().links[l];
    if (word == swarm_.up_word(l)) return fmt::format("whether link [{}, {}] is up", link.from, link.to);
    if (word == swarm_.last_word(l)) return fmt::format("the last message heard on link [{}, {}]", link.from, link.to);
  }
  return fmt::format("word {}", word);
}

std::unique_ptr<Term> SwarmSystem::resolve(const Expr& atom, model::Diagnostics& diagnostics) const {
  const std::string_view text = atom.text;
  if (atom.op == Op::name && text == "quiet") {
    std::vector<std::unique_ptr<Term>> parts;
    for (std::size_t k = 0; k < parts_.size(); ++k) {
      Expr q = atom;
      parts.push_back(std::make_unique<Shifted>(parts_[k]->resolve(q, diagnostics), swarm_.offset(k),
                                                swarm_.loop(k).word_count()));
    }
    return std::make_unique<AllQuiet>(std::move(parts));
  }
  constexpr std::string_view prefix = "robot[";
  std::size_t robot = 0;
  std::string_view rest;
  bool named = false;
  if (text.starts_with(prefix)) {
    const auto close = text.find("].");
    if (close != std::string_view::npos) {
      const auto digits = text.substr(prefix.size(), close - prefix.size());
      auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), robot);
      named = ec == std::errc{} && p == digits.data() + digits.size();
      rest = text.substr(close + 2);
    }
  }
  if (!named) {
    diagnostics.error("property-unknown-name", atom.range,
                      fmt::format("in a swarm, name the robot: robot[i].{} (robots 0 to {})", text,
                                  swarm_.robot_count() - 1));
    return nullptr;
  }
  if (robot >= swarm_.robot_count()) {
    diagnostics.error("property-unknown-name", atom.range,
                      fmt::format("there is no robot {}: the swarm has robots 0 to {}", robot,
                                  swarm_.robot_count() - 1));
    return nullptr;
  }
  Expr inner = atom;
  inner.text = std::string(rest);
  const auto f = swarm_.follower_of(robot);
  if (f < 0) {
    const auto& leader = swarm_.scenario().robots[robot];
    if (atom.op == Op::name && rest == "led") {
      // the LED's symbols (red, green, ...) from any follower's atom
      model::Diagnostics ignore;
      return std::make_unique<Constant>(static_cast<std::int64_t>(leader.led), parts_[0]->resolve(inner, ignore));
    }
    if (atom.op == Op::name && (rest == "motion" || rest == "quiet")) {
      model::Diagnostics ignore;
      return std::make_unique<Constant>(rest == "quiet" ? 1 : 0, parts_[0]->resolve(inner, ignore));
    }
    if (atom.op == Op::count && rest == "sent") {
      std::int64_t n = 0;
      for (const auto& s : leader.sends) n += pattern_matches(atom.pattern, s) ? 1 : 0;
      return std::make_unique<Constant>(n, nullptr);
    }
    diagnostics.error("property-unknown-name", atom.range,
                      fmt::format("robot {} is a leader: it has only led, motion, quiet and sent[X]{}", robot,
                                  model::did_you_mean(rest, std::array<std::string_view, 4>{"led", "motion", "quiet",
                                                                                            "sent"})));
    return nullptr;
  }
  const auto k = static_cast<std::size_t>(f);
  auto term = parts_[k]->resolve(inner, diagnostics);
  if (!term) return nullptr;
  return std::make_unique<Shifted>(std::move(term), swarm_.offset(k), swarm_.loop(k).word_count());
}

}  // namespace xpmc::explorer
