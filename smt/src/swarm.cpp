// A swarm of robots in their control loops, encoded tick by tick as
// kilobot::SwarmLoop runs it: in a tick, each follower hears the messages
// broadcast in the state before it on the links that are up (all of them,
// or any subset: `hearing`), a message equal to the last one heard on its
// link not counting under changed-only delivery; then every follower runs
// its own tick (RobotSymbolic::tick) with what it heard; a movable link may
// drop or come back when either end moves. Leaders are constants.
#include <algorithm>
#include <charconv>

#include <fmt/format.h>

#include "system.hpp"
#include "xpmc/explorer/property.hpp"

namespace xpmc::smt::detail {

using kilobot::Link;
using kilobot::RobotLoop;
using kilobot::SwarmLoop;
using model::ObjectId;

namespace {

// What link l may carry, as objects of the receiver's model: each with the
// index of the sender's sendable object that carries it (none: a leader's).
struct Carried {
  std::optional<std::size_t> sendable;
  ObjectId object;
};

std::vector<Carried> link_carries(const SwarmLoop& swarm, std::size_t l) {
  const Link& link = swarm.scenario().links[l];
  const auto to = swarm.follower_of(link.to);
  std::vector<Carried> out;
  if (to < 0) return out;
  const RobotLoop& receiver = swarm.loop(static_cast<std::size_t>(to));
  const auto from = swarm.follower_of(link.from);
  if (from < 0) {
    for (const auto& name : swarm.scenario().robots[link.from].sends) {
      if (auto o = receiver.find_object(name)) out.push_back({std::nullopt, *o});
    }
    return out;
  }
  const RobotLoop& sender = swarm.loop(static_cast<std::size_t>(from));
  for (std::size_t i = 0; i < sender.sendable().size(); ++i) {
    if (auto o = receiver.find_object(sender.object_names()[sender.sendable()[i]])) out.push_back({i, *o});
  }
  return out;
}

std::uint32_t links_base(const SwarmLoop& swarm) {
  const std::size_t n = swarm.follower_count();
  return n == 0 ? 0 : swarm.offset(n - 1) + swarm.loop(n - 1).word_count();
}

}  // namespace

Arrivals swarm_arrivals(const SwarmLoop& swarm, std::size_t follower) {
  const RobotLoop& loop = swarm.loop(follower);
  Arrivals a;
  if (loop.is_fsm()) return a;
  for (const auto& i : loop.injections()) {
    if (i.agent != kilobot::Injection::kMessage) a.agent_objects.emplace_back(i.agent, i.object);
  }
  const model::EnvId env = loop.model().in_global_env();
  for (std::size_t l = 0; l < swarm.scenario().links.size(); ++l) {
    if (swarm.follower_of(swarm.scenario().links[l].to) != static_cast<std::int32_t>(follower)) continue;
    for (const auto& c : link_carries(swarm, l)) a.env_objects.emplace_back(env, c.object);
  }
  return a;
}

std::optional<std::string> swarm_unsupported(const SwarmLoop& swarm, Theory theory) {
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) {
    if (auto why = detail::robot_unsupported(swarm.loop(k), theory)) {
      return fmt::format("{} (robot {})", *why, swarm.robot_of(k));
    }
  }
  if (theory == Theory::bitvector) {
    for (std::size_t l = 0; l < swarm.scenario().links.size(); ++l) {
      if (swarm.last_word(l) != RobotLoop::kNoWord && swarm.last_word_max(l) > 255) {
        const Link& link = swarm.scenario().links[l];
        return fmt::format("the last message heard on link [{}, {}] does not fit 8 bits (the sender can send more "
                           "than 7 objects): use --theory int",
                           link.from, link.to);
      }
    }
  }
  return std::nullopt;
}

SwarmSymbolic::SwarmSymbolic(z3::context& ctx, Theory theory, const std::vector<const Encoding*>& encodings,
                             SwarmLoop& swarm)
    : Symbolic(ctx, theory), swarm_(swarm) {
  for (std::size_t k = 0; k < swarm.follower_count(); ++k) parts_.emplace_back(ctx, theory, encodings.at(k), swarm.loop(k));
}

Sym SwarmSymbolic::fresh(const std::string& prefix) const {
  Sym s(ctx());
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    s.parts.push_back(parts_[k].fresh(fmt::format("{}r{}_", prefix, k)));
    s.vars.insert(s.vars.end(), s.parts.back().vars.begin(), s.parts.back().vars.end());
  }
  const std::uint32_t base = links_base(swarm_);
  s.extra.assign(swarm_.word_count() - base, counts().lit(0));
  for (std::size_t l = 0; l < swarm_.scenario().links.size(); ++l) {
    if (swarm_.up_word(l) != RobotLoop::kNoWord) {
      const z3::expr b = ctx().bool_const(fmt::format("{}up{}", prefix, l).c_str());
      s.vars.push_back(b);
      s.extra[swarm_.up_word(l) - base] = z3::ite(b, counts().lit(1), counts().lit(0));
    }
    if (swarm_.last_word(l) != RobotLoop::kNoWord) {
      const z3::expr v = counts().var(fmt::format("{}last{}", prefix, l));
      s.vars.push_back(v);
      s.extra[swarm_.last_word(l) - base] = v;
    }
  }
  return s;
}

z3::expr SwarmSymbolic::is_words(const Sym& s, const std::vector<std::uint32_t>& words) const {
  z3::expr out = ctx().bool_val(true);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const auto begin = words.begin() + swarm_.offset(k);
    out = out && parts_[k].is_words(s.parts[k], {begin, begin + swarm_.loop(k).word_count()});
  }
  const std::uint32_t base = links_base(swarm_);
  for (std::size_t i = 0; i < s.extra.size(); ++i) out = out && s.extra[i] == counts().lit(words[base + i]);
  return out;
}

std::vector<std::uint32_t> SwarmSymbolic::words(const z3::model& m, const Sym& s) const {
  std::vector<std::uint32_t> w(swarm_.word_count(), 0);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const auto part = parts_[k].words(m, s.parts[k]);
    std::copy(part.begin(), part.end(), w.begin() + swarm_.offset(k));
  }
  const std::uint32_t base = links_base(swarm_);
  for (std::size_t i = 0; i < s.extra.size(); ++i) w[base + i] = static_cast<std::uint32_t>(counts().value(m, s.extra[i]));
  return w;
}

z3::expr SwarmSymbolic::initial(const Sym& s) const { return is_words(s, swarm_.initial()); }

z3::expr SwarmSymbolic::well_formed(const Sym& s) const {
  z3::expr out = ctx().bool_val(true);
  for (std::size_t k = 0; k < parts_.size(); ++k) out = out && parts_[k].well_formed(s.parts[k]);
  const std::uint32_t base = links_base(swarm_);
  for (std::size_t l = 0; l < swarm_.scenario().links.size(); ++l) {
    if (swarm_.last_word(l) == RobotLoop::kNoWord) continue;
    const z3::expr& v = s.extra[swarm_.last_word(l) - base];
    out = out && counts().le(v, counts().lit(swarm_.last_word_max(l)));
    if (!counts().bv()) out = out && v >= 0;
  }
  return out;
}

z3::expr SwarmSymbolic::halted(const Sym& s) const {
  z3::expr out = ctx().bool_val(true);
  for (std::size_t k = 0; k < parts_.size(); ++k) out = out && parts_[k].halted(s.parts[k]);
  return out;
}

z3::expr SwarmSymbolic::error(const Sym& s) const {
  z3::expr out = ctx().bool_val(false);
  for (std::size_t k = 0; k < parts_.size(); ++k) out = out || parts_[k].error(s.parts[k]);
  return out;
}

z3::expr SwarmSymbolic::wrapped(const Sym& s) const {
  z3::expr out = ctx().bool_val(false);
  for (std::size_t k = 0; k < parts_.size(); ++k) out = out || parts_[k].wrapped(s.parts[k]);
  return out;
}

z3::expr SwarmSymbolic::terminal(const Sym& s) const {
  z3::expr all_stopped = ctx().bool_val(true);
  for (const auto& p : s.parts) all_stopped = all_stopped && p.stopped;
  return all_stopped || error(s) || wrapped(s);
}

z3::expr SwarmSymbolic::count_above(const Sym& s, std::uint64_t limit) const {
  z3::expr out = ctx().bool_val(false);
  for (std::size_t k = 0; k < parts_.size(); ++k) out = out || parts_[k].count_above(s.parts[k], limit);
  return out;
}

std::uint64_t SwarmSymbolic::max_growth() const {
  std::uint64_t g = 0;
  for (const auto& p : parts_) g = std::max(g, p.max_growth());
  return g;
}

std::uint64_t SwarmSymbolic::max_initial_count() const {
  std::uint64_t g = 0;
  for (const auto& p : parts_) g = std::max(g, p.max_initial_count());
  return g;
}

std::string SwarmSymbolic::count_past_255(const Trace& t) const {
  if (t.robot_states.empty()) return {};
  const auto& last = t.robot_states.back();
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    if (swarm_.loop(k).is_fsm()) continue;
    const auto part = std::span<const std::uint32_t>(last).subspan(swarm_.offset(k), swarm_.loop(k).word_count());
    auto where = count_past(swarm_.loop(k).model(), part);
    if (!where.empty()) return fmt::format("robot {}: {}", swarm_.robot_of(k), where);
  }
  return {};
}

z3::expr SwarmSymbolic::code(const Sym& s, std::size_t link) const {
  const Link& l = swarm_.scenario().links[link];
  const auto from = swarm_.follower_of(l.from);
  if (from < 0) return counts().lit(0);
  const auto f = static_cast<std::size_t>(from);
  const RobotLoop& sender = swarm_.loop(f);
  z3::expr out = counts().lit(0);
  for (std::size_t i = 0; i < sender.sendable().size(); ++i) {
    const z3::expr& sent = s.parts[f].extra[sender.sent_word(i) - sender.controller_words()];
    out = out + z3::ite(sent == counts().lit(1), counts().lit(1ull << i), counts().lit(0));
  }
  return out;
}

z3::expr SwarmSymbolic::moves(const Sym& s, std::size_t robot) const {
  const auto f = swarm_.follower_of(robot);
  if (f < 0) return ctx().bool_val(false);
  const RobotLoop& loop = swarm_.loop(static_cast<std::size_t>(f));
  const z3::expr& motion = s.parts[static_cast<std::size_t>(f)].extra[loop.motion_word() - loop.controller_words()];
  return motion != counts().lit(static_cast<std::uint64_t>(kilobot::Motion::stop));
}

Step SwarmSymbolic::step(const Sym& from, const Sym& to, const std::string& prefix,
                         z3::expr_vector& constraints) const {
  const Counts& c = counts();
  z3::context& cx = ctx();
  Step st(cx);
  const z3::expr real = !terminal(from);
  st.real = real;
  const auto& links = swarm_.scenario().links;
  const std::uint32_t base = links_base(swarm_);
  const bool always = swarm_.scenario().hearing == kilobot::Hearing::always;

  // per follower what arrives; in a slow environment, whether it is quiet (once)
  std::vector<RobotSymbolic::Incoming> incoming;
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const auto objects = swarm_.loop(k).object_names().size();
    std::optional<z3::expr> calm;
    if (swarm_.loop(k).scenario().slow) calm = parts_[k].quiet(from.parts[k]);
    incoming.push_back({std::vector<z3::expr>(objects, c.lit(0)), cx.bool_val(false), calm});
  }
  for (std::size_t l = 0; l < links.size(); ++l) {
    const auto to_follower = swarm_.follower_of(links[l].to);
    if (to_follower < 0) continue;
    const auto k = static_cast<std::size_t>(to_follower);
    const auto carries = link_carries(swarm_, l);
    // a message on the link now: it is up, and the sender sends something
    z3::expr live = swarm_.up_word(l) != RobotLoop::kNoWord ? from.extra[swarm_.up_word(l) - base] == c.lit(1)
                                                            : cx.bool_val(true);
    const auto sender = swarm_.follower_of(links[l].from);
    if (sender < 0) {
      live = live && cx.bool_val(!carries.empty());
    } else {
      const RobotLoop& s = swarm_.loop(static_cast<std::size_t>(sender));
      z3::expr any = cx.bool_val(false);
      for (std::size_t i = 0; i < s.sendable().size(); ++i) {
        any = any || from.parts[static_cast<std::size_t>(sender)].extra[s.sent_word(i) - s.controller_words()] ==
                         c.lit(1);
      }
      live = live && any;
    }
    z3::expr can = live && !from.parts[k].stopped && parts_[k].window_allows(from.parts[k]);
    if (incoming[k].calm) can = can && *incoming[k].calm;
    const z3::expr heard = cx.bool_const(fmt::format("{}hear{}", prefix, l).c_str());
    constraints.push_back(always ? heard == can : z3::implies(heard, can));
    z3::expr counted = heard;
    if (swarm_.last_word(l) != RobotLoop::kNoWord) {
      const z3::expr& last = from.extra[swarm_.last_word(l) - base];
      const z3::expr now = code(from, l) + c.lit(1);
      counted = heard && last != now;
      constraints.push_back(to.extra[swarm_.last_word(l) - base] == z3::ite(real && counted, now, last));
    }
    for (const auto& [i, o] : carries) {
      z3::expr carried = counted;
      if (i) {
        const RobotLoop& s = swarm_.loop(static_cast<std::size_t>(sender));
        carried = carried &&
                  from.parts[static_cast<std::size_t>(sender)].extra[s.sent_word(*i) - s.controller_words()] == c.lit(1);
      }
      incoming[k].added[o] = incoming[k].added[o] + z3::ite(carried, c.lit(1), c.lit(0));
      incoming[k].any = incoming[k].any || carried;
    }
  }
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    for (auto& a : incoming[k].added) a = a.simplify();
    parts_[k].tick(from.parts[k], to.parts[k], fmt::format("{}r{}_", prefix, k), constraints,
                   real && !parts_[k].terminal(from.parts[k]), &incoming[k]);
  }
  // movable links: free when either end moves this tick, else as they were
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (swarm_.up_word(l) == RobotLoop::kNoWord) continue;
    const z3::expr changeable = real && (moves(from, links[l].from) || moves(from, links[l].to));
    const std::uint32_t w = swarm_.up_word(l) - base;
    constraints.push_back(z3::implies(!changeable, to.extra[w] == from.extra[w]));
  }
  return st;
}

std::optional<SwarmSymbolic::Named> SwarmSymbolic::named(const explorer::Expr& e, model::Diagnostics* d) const {
  const std::string_view text = e.text;
  constexpr std::string_view prefix = "robot[";
  if (text.starts_with(prefix)) {
    const auto close = text.find("].");
    if (close != std::string_view::npos) {
      const auto digits = text.substr(prefix.size(), close - prefix.size());
      std::size_t robot = 0;
      auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), robot);
      if (ec == std::errc{} && p == digits.data() + digits.size()) {
        if (robot < swarm_.robot_count()) return Named{robot, std::string(text.substr(close + 2))};
        if (d) {
          d->error("property-unknown-name", e.range,
                   fmt::format("there is no robot {}: the swarm has robots 0 to {}", robot,
                               swarm_.robot_count() - 1));
        }
        return std::nullopt;
      }
    }
  }
  if (d) {
    d->error("property-unknown-name", e.range,
             fmt::format("in a swarm, name the robot: robot[i].{} (robots 0 to {})", text, swarm_.robot_count() - 1));
  }
  return std::nullopt;
}

std::optional<z3::expr> SwarmSymbolic::atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const {
  using explorer::Op;
  const Counts& c = counts();
  if (e.op == Op::name && e.text == "quiet") {  // every follower is quiet
    z3::expr all = ctx().bool_val(true);
    for (std::size_t k = 0; k < parts_.size(); ++k) all = all && parts_[k].quiet(s.parts[k]);
    return z3::ite(all, c.term_lit(1), c.term_lit(0));
  }
  const auto n = named(e, d);
  if (!n) return std::nullopt;
  explorer::Expr inner = e;
  inner.text = n->rest;
  const auto f = swarm_.follower_of(n->robot);
  if (f >= 0) return parts_[static_cast<std::size_t>(f)].atom(inner, s.parts[static_cast<std::size_t>(f)], d);
  const auto& leader = swarm_.scenario().robots[n->robot];
  if (e.op == Op::name && n->rest == "led") return c.term_lit(static_cast<std::int64_t>(leader.led));
  if (e.op == Op::name && n->rest == "motion") return c.term_lit(static_cast<std::int64_t>(kilobot::Motion::stop));
  if (e.op == Op::name && n->rest == "quiet") return c.term_lit(1);
  if (e.op == Op::count && n->rest == "sent") {
    std::int64_t k = 0;
    for (const auto& name : leader.sends) k += explorer::pattern_matches(e.pattern, name) ? 1 : 0;
    return c.term_lit(k);
  }
  if (d) {
    d->error("property-unknown-name", e.range,
             fmt::format("robot {} is a leader: it has only led, motion, quiet and sent[X]", n->robot));
  }
  return std::nullopt;
}

std::optional<std::int64_t> SwarmSymbolic::symbol(const explorer::Expr& term, std::string_view name) const {
  if (term.op != explorer::Op::name) return std::nullopt;
  const auto n = named(term, nullptr);
  if (!n) return std::nullopt;
  explorer::Expr inner = term;
  inner.text = n->rest;
  // the named follower's symbols (an FSM's states and events are its own);
  // a leader's led and motion have the common ones
  const auto f = swarm_.follower_of(n->robot);
  return parts_.at(f >= 0 ? static_cast<std::size_t>(f) : 0).symbol(inner, name);
}

void SwarmSymbolic::replay(Trace& trace) const {
  std::vector<bool> count_word(swarm_.word_count(), false);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    if (swarm_.loop(k).is_fsm()) continue;
    const auto& m = swarm_.loop(k).model();
    for (model::EnvId env = 0; env < m.environment_count(); ++env) {
      for (ObjectId o = 0; o < m.objects().size(); ++o) count_word[swarm_.offset(k) + m.env_word(env, o)] = true;
    }
  }
  replay_words(swarm_, trace, count_word, counts().bv(), "swarm", trace.swarm_ticks,
               [&](std::span<const std::uint32_t> from, const kilobot::SwarmRecord& record) -> std::string {
                 for (std::size_t k = 0; k < parts_.size() && k < record.ticks.size(); ++k) {
                   const auto part = from.subspan(swarm_.offset(k), swarm_.loop(k).word_count());
                   auto where = count_past_in_tick(swarm_.loop(k), part, record.ticks[k]);
                   if (!where.empty()) return fmt::format("robot {}: {}", swarm_.robot_of(k), where);
                 }
                 return {};
               });
}

}  // namespace xpmc::smt::detail
