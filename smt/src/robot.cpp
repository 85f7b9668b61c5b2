// A robot running its controller in the Kilobot control loop, encoded tick
// by tick as kilobot::RobotLoop runs it (semantics.md section 7). A colony:
// messages arrive into in_global_env, the input module answers the
// requests held, END sends out_global_env, one colony step, the motion and
// LED agents set the outputs. An FSM (semantics.md section 8, docs/fsm.md):
// the messages and the sensors' answers raise the tick's event, the first
// transition that leaves the state on it fires, its target's action sets
// the outputs. The scenario restricts the inputs and keeps its memory.
#include <algorithm>
#include <bit>
#include <unordered_set>

#include <fmt/format.h>

#include "system.hpp"
#include "xpmc/explorer/property.hpp"

namespace xpmc::smt::detail {

std::optional<z3::expr> colony_atom(const Encoding& enc, const explorer::Expr& e, const State& s,
                                    model::Diagnostics* d);

using kilobot::Colour;
using kilobot::Motion;
using kilobot::RobotLoop;
using model::ObjectId;

Arrivals loop_arrivals(const RobotLoop& loop) {
  Arrivals a;
  for (const auto& i : loop.injections()) {
    if (i.agent == kilobot::Injection::kMessage) {
      a.env_objects.emplace_back(loop.model().in_global_env(), i.object);
    } else {
      a.agent_objects.emplace_back(i.agent, i.object);
    }
  }
  return a;
}

std::optional<std::string> robot_unsupported(const RobotLoop& loop, Theory theory) {
  if (loop.is_fsm() && theory == Theory::bitvector) {
    // the state and the latched event plus one are 8-bit words
    if (loop.fsm().states.size() > 256 || loop.fsm().events.size() > 254) {
      return "the FSM's states or events do not fit 8 bits: use --theory int";
    }
  }
  if (theory == Theory::bitvector && loop.scenario().slow) {
    for (const auto& a : loop.answerables()) {
      for (ObjectId o : a.responses) {
        if (o >= 255) {
          return fmt::format("a slow environment remembers the last answer, and the id of '{}' does not fit 8 bits: "
                             "use --theory int",
                             loop.object_names()[o]);
        }
      }
    }
  }
  if (loop.scenario().rate && loop.scenario().rate->per > 8) {
    return "a rate limit over more than 8 ticks does not fit the SMT encoding's window";
  }
  return std::nullopt;
}

RobotSymbolic::RobotSymbolic(z3::context& ctx, Theory theory, const Encoding* enc, RobotLoop& loop)
    : Symbolic(ctx, theory), enc_(enc), loop_(loop) {
  if ((enc == nullptr) != loop.is_fsm()) throw std::logic_error("RobotSymbolic: an encoding exactly for a colony");
}

Sym RobotSymbolic::fresh(const std::string& prefix) const {
  Sym s(ctx());
  if (enc_) {
    s.colony = enc_->fresh(prefix);
    s.vars = s.colony.vars;
  } else {
    for (const char* name : {"state", "event"}) {
      s.own.push_back(counts().var(prefix + name));
      s.vars.push_back(s.own.back());
    }
  }
  const std::uint32_t n = loop_.word_count() - loop_.controller_words();
  for (std::uint32_t i = 0; i < n; ++i) s.extra.push_back(counts().lit(0));
  const auto var = [&](std::uint32_t word, const std::string& name) {
    z3::expr v = counts().var(prefix + name);
    s.vars.push_back(v);
    s.extra[extra_index(word)] = v;
  };
  const auto flag = [&](std::uint32_t word, const std::string& name) {
    z3::expr b = ctx().bool_const((prefix + name).c_str());
    s.vars.push_back(b);
    s.extra[extra_index(word)] = bit(b);
    return b;
  };
  var(loop_.led_word(), "led");
  var(loop_.motion_word(), "motion");
  if (enc_) s.stopped = flag(loop_.halted_word(), "stopped");  // an FSM never halts: the word stays 0
  for (std::size_t i = 0; i < loop_.receivable().size(); ++i) flag(loop_.received_word(i), fmt::format("rx{}", i));
  for (std::size_t i = 0; i < loop_.sendable().size(); ++i) flag(loop_.sent_word(i), fmt::format("tx{}", i));
  if (loop_.sequence_word() != RobotLoop::kNoWord) var(loop_.sequence_word(), "seq");
  if (loop_.window_word() != RobotLoop::kNoWord) var(loop_.window_word(), "window");
  for (std::size_t j = 0; j < loop_.answerables().size() && loop_.scenario().slow; ++j) {
    var(loop_.last_answer_word(j), fmt::format("last{}", j));
  }
  return s;
}

z3::expr RobotSymbolic::initial(const Sym& s) const { return is_words(s, loop_.initial()); }

z3::expr RobotSymbolic::is_words(const Sym& s, const std::vector<std::uint32_t>& words) const {
  const std::uint32_t base = loop_.controller_words();
  z3::expr out = ctx().bool_val(true);
  if (enc_) {
    out = enc_->is(s.colony, model::Configuration{{words.begin(), words.begin() + base}});
  } else {
    for (std::uint32_t w = 0; w < base; ++w) out = out && s.own[w] == counts().lit(words[w]);
  }
  for (std::uint32_t w = base; w < loop_.word_count(); ++w) {
    out = out && s.extra[extra_index(w)] == counts().lit(words[w]);
  }
  return out;
}

std::vector<std::uint32_t> RobotSymbolic::words(const z3::model& m, const Sym& s) const {
  std::vector<std::uint32_t> w;
  if (enc_) {
    w = enc_->decode(m, s.colony).words;
  } else {
    for (const auto& e : s.own) w.push_back(static_cast<std::uint32_t>(counts().value(m, e)));
  }
  for (const auto& e : s.extra) w.push_back(static_cast<std::uint32_t>(counts().value(m, e)));
  return w;
}

z3::expr RobotSymbolic::count_above(const Sym& s, std::uint64_t limit) const {
  return enc_ ? enc_->count_above(s.colony, limit) : ctx().bool_val(false);
}

std::string RobotSymbolic::count_past_255(const Trace& t) const {
  return t.robot_states.empty() || !enc_ ? std::string() : count_past(enc_->model(), t.robot_states.back());
}

z3::expr RobotSymbolic::well_formed(const Sym& s) const {
  const Counts& c = counts();
  z3::expr out = ctx().bool_val(true);
  if (enc_) {
    out = enc_->well_formed(s.colony);
  } else {
    // a state, and an event or none (always none without the latch)
    const kilobot::Fsm& f = loop_.fsm();
    out = c.gt(c.lit(f.states.size()), s.own[0]) &&
          (f.latch ? c.le(s.own[1], c.lit(f.events.size())) : s.own[1] == c.lit(0));
    if (!c.bv()) out = out && s.own[0] >= 0 && s.own[1] >= 0;
  }
  const auto max = loop_.extra_word_maxima();
  for (std::size_t i = 0; i < max.size(); ++i) out = out && c.le(s.extra[i], c.lit(max[i]));
  if (!c.bv()) {
    for (std::size_t i = 0; i < max.size(); ++i) out = out && s.extra[i] >= 0;
  }
  return out;
}

z3::expr RobotSymbolic::window_allows(const Sym& s) const {
  if (loop_.window_word() == RobotLoop::kNoWord) return ctx().bool_val(true);
  const auto rate = *loop_.scenario().rate;
  const std::uint32_t keep = rate.per > 1 ? (1u << (rate.per - 1)) - 1 : 0;
  // popcount of the window below at_most: a table over its values
  z3::expr below = ctx().bool_val(false);
  for (std::uint32_t w = 0; w <= keep; ++w) {
    if (static_cast<std::uint32_t>(std::popcount(w)) < rate.at_most) {
      below = below || s.extra[extra_index(loop_.window_word())] == counts().lit(w);
    }
  }
  return below;
}

z3::expr RobotSymbolic::answer_is(const Inputs& in, std::size_t j, ObjectId o) const {
  const auto& rs = loop_.answerables()[j].responses;
  const auto it = std::find(rs.begin(), rs.end(), o);
  return it == rs.end() ? ctx().bool_val(false)
                        : in.answer[j] == counts().lit(static_cast<std::uint64_t>(it - rs.begin()));
}

Step RobotSymbolic::tick(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints,
                         const z3::expr& real, const Incoming* incoming, bool quiet_check) const {
  const Counts& c = counts();
  z3::context& cx = ctx();
  Step st(cx);
  st.real = real;
  const auto x = [&](std::uint32_t word) -> const z3::expr& { return from.extra[extra_index(word)]; };

  // The scenario's position: in its fixed sequence, or free (or silent after it).
  const auto& sequence = loop_.sequence();
  const bool has_sequence = !sequence.empty();
  const z3::expr pos = has_sequence ? x(loop_.sequence_word()) : c.lit(0);
  const z3::expr in_sequence = has_sequence ? c.gt(c.lit(sequence.size()), pos) : cx.bool_val(false);
  const auto at = [&](std::size_t k) { return in_sequence && pos == c.lit(k); };
  const bool silent = has_sequence && loop_.scenario().after == kilobot::AfterSequence::silent;
  // A slow environment: messages and new answers only while the robot is
  // quiet (a sequence tick brings its own); otherwise a request answered
  // before gets its last answer again. The quiet check itself repeats them.
  const bool slow = loop_.scenario().slow;
  z3::expr calm = cx.bool_val(true);
  if (slow && !quiet_check) calm = incoming && incoming->calm ? *incoming->calm : quiet(from);
  const z3::expr repeat_answers = !slow ? cx.bool_val(false) : quiet_check ? cx.bool_val(true) : !in_sequence && !calm;

  // 1. messages: free, a set over receivable() within the scenario, one
  //    arrival each; or what the swarm's links bring
  const auto& receivable = loop_.receivable();
  Inputs in{{}, cx.bool_val(false), {}, {}};
  std::uint32_t keep = 0;
  if (loop_.window_word() != RobotLoop::kNoWord) {
    const auto rate = *loop_.scenario().rate;
    keep = rate.per > 1 ? (1u << (rate.per - 1)) - 1 : 0;
  }
  if (incoming) {
    for (ObjectId r : receivable) in.rx.push_back(c.gt(incoming->added[r], c.lit(0)));
    in.any = incoming->any;
  } else {
    for (std::size_t i = 0; i < receivable.size(); ++i) {
      in.rx.push_back(cx.bool_const(fmt::format("{}in{}", prefix, i).c_str()));
    }
    const auto mask_is = [&](std::uint32_t mask) {
      z3::expr e = cx.bool_val(true);
      for (std::size_t i = 0; i < in.rx.size(); ++i) e = e && ((mask >> i) & 1 ? in.rx[i] : !in.rx[i]);
      return e;
    };
    for (const auto& r : in.rx) in.any = in.any || r;
    const z3::expr may_arrive = cx.bool_val(!silent) && window_allows(from) && calm;
    z3::expr sequenced = cx.bool_val(false);
    for (std::size_t k = 0; k < sequence.size(); ++k) sequenced = sequenced || (at(k) && mask_is(sequence[k].mask));
    z3::expr free_set = cx.bool_val(false);
    for (std::uint32_t mask : loop_.message_masks()) free_set = free_set || mask_is(mask);
    const z3::expr free_tick = z3::ite(may_arrive, free_set, mask_is(0));
    constraints.push_back(z3::implies(real, z3::ite(in_sequence, sequenced, free_tick)));
  }

  // 2. the input module: each request held (an FSM reads every sensor)
  //    gets one of its answers, as its index among the request's responses
  //    (ids may not fit 8 bits)
  const auto& answerables = loop_.answerables();
  // the answer's object id plus one, as the slow environment remembers it
  const auto answer_word = [&](std::size_t j) {
    const auto& rs = answerables[j].responses;
    z3::expr v = c.lit(0);
    for (std::size_t k = 0; k < rs.size(); ++k) v = z3::ite(in.answer[j] == c.lit(k), c.lit(rs[k] + 1ull), v);
    return v;
  };
  for (std::size_t j = 0; j < answerables.size(); ++j) {
    const auto& a = answerables[j];
    in.held.push_back(enc_ ? c.ge(from.colony.agent[a.agent][a.request], c.lit(1)) : cx.bool_val(true));
    in.answer.push_back(c.var(fmt::format("{}ans{}", prefix, j)));
    z3::expr allowed = c.le(c.lit(0), in.answer[j]) && c.gt(c.lit(a.responses.size()), in.answer[j]);
    for (std::size_t k = 0; k < sequence.size() && !quiet_check; ++k) {
      for (const auto& [index, response] : sequence[k].answers) {
        if (index == j) allowed = z3::ite(at(k), answer_is(in, j, response), allowed);
      }
    }
    if (slow) {
      const z3::expr last = x(loop_.last_answer_word(j));
      allowed = allowed && z3::implies(repeat_answers && last != c.lit(0), answer_word(j) == last);
    }
    constraints.push_back(z3::implies(real && in.held[j], allowed));
  }

  // 3.-5. the controller's reaction
  const Outputs out = enc_ ? colony_tick(from, to, prefix, constraints, real, incoming, in, st)
                           : fsm_tick(from, to, prefix, constraints, real, in);

  // The loop's words after the tick; a terminal state repeats.
  const auto set = [&](std::uint32_t word, const z3::expr& value) {
    constraints.push_back(to.extra[extra_index(word)] == z3::ite(real, value, x(word)));
  };
  set(loop_.led_word(), out.led);
  set(loop_.motion_word(), out.motion);
  if (enc_) constraints.push_back(to.stopped == z3::ite(real, out.stopped, from.stopped));
  for (std::size_t i = 0; i < receivable.size(); ++i) set(loop_.received_word(i), bit(in.rx[i]));
  for (std::size_t i = 0; i < loop_.sendable().size(); ++i) set(loop_.sent_word(i), bit(out.sent[i]));
  if (has_sequence) {
    const bool repeat = loop_.scenario().after == kilobot::AfterSequence::repeat;
    const z3::expr last = pos == c.lit(sequence.size() - 1);
    set(loop_.sequence_word(),
        z3::ite(in_sequence, repeat ? z3::ite(last, c.lit(0), pos + c.lit(1)) : pos + c.lit(1), pos));
  }
  if (loop_.window_word() != RobotLoop::kNoWord) {
    // ((window << 1) | any) & keep, over the window's few values
    const z3::expr w = x(loop_.window_word());
    z3::expr shifted = c.lit(0);
    for (std::uint32_t v = 0; v <= keep; ++v) {
      shifted = z3::ite(w == c.lit(v), c.lit((v << 1) & keep), shifted);
    }
    set(loop_.window_word(), keep != 0 ? z3::ite(in.any, shifted + c.lit(1), shifted) : shifted);
  }
  for (std::size_t j = 0; j < answerables.size() && slow; ++j) {
    set(loop_.last_answer_word(j), z3::ite(in.held[j], answer_word(j), x(loop_.last_answer_word(j))));
  }
  return st;
}

// A colony's part of the tick (semantics.md section 7, steps 1 to 5): the
// messages into in_global_env, the answers into the input agents, END, one
// colony step, the output agents read.
RobotSymbolic::Outputs RobotSymbolic::colony_tick(const Sym& from, const Sym& to, const std::string& prefix,
                                                  z3::expr_vector& constraints, const z3::expr& real,
                                                  const Incoming* incoming, const Inputs& in, Step& st) const {
  const Encoding& enc = *enc_;
  const auto& m = enc.model();
  const Counts& c = counts();
  z3::context& cx = ctx();
  const auto x = [&](std::uint32_t word) -> const z3::expr& { return from.extra[extra_index(word)]; };
  State scratch = from.colony;
  z3::expr wrap = cx.bool_val(false);
  // 1. each message arrival increments in_global_env
  auto& env = scratch.env[m.in_global_env()];
  if (incoming) {
    for (ObjectId o = 0; o < incoming->added.size(); ++o) {
      const z3::expr& n = incoming->added[o];
      if (z3::eq(n, c.lit(0))) continue;
      if (c.bv()) wrap = wrap || z3::ugt(c.wide(env[o]) + c.wide(n), c.wide_lit(255));
      env[o] = env[o] + n;
    }
  } else {
    const auto& receivable = loop_.receivable();
    for (std::size_t i = 0; i < receivable.size(); ++i) {
      z3::expr& v = env[receivable[i]];
      if (c.bv()) wrap = wrap || (in.rx[i] && v == c.lit(255));
      v = v + bit(in.rx[i]);
    }
  }
  // 2. the answers in order: each replaces, in its agent, every request
  //    whose answers include it (RobotLoop::tick)
  const auto& answerables = loop_.answerables();
  for (std::size_t i = 0; i < answerables.size(); ++i) {
    const auto& ai = answerables[i];
    for (std::size_t j = 0; j < answerables.size(); ++j) {
      const auto& aj = answerables[j];
      if (aj.agent != ai.agent) continue;
      for (ObjectId o : ai.responses) {
        if (std::find(aj.responses.begin(), aj.responses.end(), o) == aj.responses.end() || o == aj.request) continue;
        const z3::expr when = in.held[i] && answer_is(in, i, o);
        auto& counts_of = scratch.agent[ai.agent];
        const z3::expr moved = counts_of[aj.request];
        counts_of[o] = z3::ite(when, counts_of[o] + moved, counts_of[o]);
        counts_of[aj.request] = z3::ite(when, c.lit(0), moved);
      }
    }
  }
  // 3. END in out_global_env: what is there is sent, and out_global_env empties
  const auto& sendable = loop_.sendable();
  Outputs out{cx.bool_val(false), cx.bool_val(false), cx.bool_val(false), {}};
  for (std::size_t i = 0; i < sendable.size(); ++i) out.sent.push_back(x(loop_.sent_word(i)) == c.lit(1));
  if (auto end = loop_.end_object()) {
    auto& out_env = scratch.env[m.out_global_env()];
    const z3::expr end_now = c.ge(out_env[*end], c.lit(1));
    for (std::size_t i = 0; i < sendable.size(); ++i) {
      out.sent[i] = z3::ite(end_now, c.ge(out_env[sendable[i]], c.lit(1)), out.sent[i]);
    }
    for (auto& v : out_env) v = z3::ite(end_now, c.lit(0), v);
  }

  // 4. one colony step (a halted colony stops the robot; an error too)
  State mid = enc.fresh(prefix + "mid_");
  st.colony = enc.step(scratch, mid, prefix, constraints);
  out.stopped = enc.halted(scratch);

  // 5. the outputs: the meaningful object of the highest id the agent holds, else as before
  const auto scan = [&](std::int32_t agent, const auto& table, const z3::expr& before) {
    if (agent < 0) return before;
    auto sorted = table;
    std::sort(sorted.begin(), sorted.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    z3::expr value = before;
    for (const auto& [object, meaning] : sorted) {  // later (higher) ids override
      value = z3::ite(c.ge(mid.agent[static_cast<std::uint32_t>(agent)][object], c.lit(1)),
                      c.lit(static_cast<std::uint64_t>(meaning)), value);
    }
    return value;
  };
  const z3::expr led_after = scan(loop_.led_agent(), loop_.led_objects(), x(loop_.led_word()));
  const z3::expr motion_after = scan(loop_.motion_agent(), loop_.motion_objects(), x(loop_.motion_word()));
  out.led = z3::ite(out.stopped, c.lit(static_cast<std::uint64_t>(Colour::green)),
                    z3::ite(mid.error, c.lit(static_cast<std::uint64_t>(Colour::red)), led_after));
  out.motion = z3::ite(out.stopped || mid.error, c.lit(static_cast<std::uint64_t>(Motion::stop)), motion_after);

  // the configuration after (a count of in_global_env that wrapped as a
  // message arrived: the state is wrapped); a terminal state repeats
  for (std::size_t i = 0; i < to.colony.vars.size(); ++i) {
    if (c.bv() && z3::eq(to.colony.vars[i], to.colony.wrapped)) continue;
    constraints.push_back(to.colony.vars[i] == z3::ite(real, mid.vars[i], from.colony.vars[i]));
  }
  if (c.bv()) constraints.push_back(to.colony.wrapped == z3::ite(real, mid.wrapped || wrap, from.colony.wrapped));
  return out;
}

// An FSM's part of the tick (semantics.md section 8, docs/fsm.md "One
// tick"), written from the document rather than from kilobot::react so that
// the two can be checked against each other.
RobotSymbolic::Outputs RobotSymbolic::fsm_tick(const Sym& from, const Sym& to, const std::string& prefix,
                                               z3::expr_vector& constraints, const z3::expr& real,
                                               const Inputs& in) const {
  const kilobot::Fsm& f = loop_.fsm();
  const Counts& c = counts();
  z3::context& cx = ctx();
  const auto x = [&](std::uint32_t word) -> const z3::expr& { return from.extra[extra_index(word)]; };
  const z3::expr& state = from.own[0];
  const z3::expr& latched = from.own[1];  // event + 1; 0: none
  // which answerable request a sensor is (the loop lists them in sensor order)
  const auto& answerables = loop_.answerables();
  const auto answered = [&](std::uint32_t sensor, kilobot::FsmObject response) {
    for (std::size_t j = 0; j < answerables.size(); ++j) {
      if (answerables[j].agent == sensor) return answer_is(in, j, static_cast<ObjectId>(response));
    }
    return cx.bool_val(false);  // a sensor the loop does not read gives no answer
  };

  // 1. the event. A sensor's answer raises its event, the last sensor in
  //    order winning, and it replaces every message's event. Otherwise each
  //    event object received may be the last message (a free choice among
  //    those that arrived); with none, the latched event (or none).
  z3::expr sensed = c.lit(0);
  for (std::uint32_t sensor = 0; sensor < f.sensors.size(); ++sensor) {
    for (std::size_t e = 0; e < f.events.size(); ++e) {
      const auto& ev = f.events[e];
      if (ev.kind != kilobot::FsmEvent::Kind::answer || ev.sensor != sensor) continue;
      sensed = z3::ite(answered(sensor, ev.object), c.lit(e + 1), sensed);
    }
  }
  const auto& receivable = loop_.receivable();
  const z3::expr last = c.var(prefix + "last");  // the index in receivable() of the last message
  z3::expr any_event = cx.bool_val(false), last_arrived = cx.bool_val(false), message_event = c.lit(0);
  for (std::size_t i = 0; i < receivable.size(); ++i) {
    std::size_t event = f.events.size();
    for (std::size_t e = 0; e < f.events.size(); ++e) {
      if (f.events[e].kind == kilobot::FsmEvent::Kind::message && f.events[e].object == receivable[i]) event = e;
    }
    if (event == f.events.size()) continue;  // (every receivable object raises one)
    any_event = any_event || in.rx[i];
    last_arrived = last_arrived || (last == c.lit(i) && in.rx[i]);
    message_event = z3::ite(last == c.lit(i), c.lit(event + 1), message_event);
  }
  constraints.push_back(z3::implies(real && any_event, last_arrived));
  const z3::expr event =
      z3::ite(sensed != c.lit(0), sensed, z3::ite(any_event, message_event, f.latch ? latched : c.lit(0)));

  // 2. the first transition in file order that leaves the state on the
  //    event with all its guards holding fires
  Outputs out{x(loop_.led_word()), x(loop_.motion_word()), cx.bool_val(false), {}};
  for (std::size_t i = 0; i < loop_.sendable().size(); ++i) out.sent.push_back(x(loop_.sent_word(i)) == c.lit(1));
  z3::expr next = state;
  z3::expr earlier = cx.bool_val(false);
  const z3::expr target = c.var(prefix + "target"), motion = c.var(prefix + "move");
  for (const auto& t : f.transitions) {
    z3::expr leaves = cx.bool_val(false);
    for (std::uint32_t s : t.from) leaves = leaves || state == c.lit(s);
    z3::expr cond = event == c.lit(t.event + 1ull) && leaves;
    for (const auto& g : t.guards) cond = cond && answered(g.sensor, g.response);
    const z3::expr fires = cond && !earlier;
    earlier = earlier || cond;
    // it enters one of its targets (a free choice among positive weights),
    // and does that target's action with the transition's fields replacing it
    if (t.to.size() > 1) {
      z3::expr among = cx.bool_val(false);
      for (const auto& v : t.to) among = among || target == c.lit(v.value);
      constraints.push_back(z3::implies(real && fires, among));
    }
    for (const auto& v : t.to) {
      const z3::expr chosen = t.to.size() > 1 ? fires && target == c.lit(v.value) : fires;
      const kilobot::FsmAction a = kilobot::effective_action(f, t, v.value);
      next = z3::ite(chosen, c.lit(v.value), next);
      if (a.led) out.led = z3::ite(chosen, c.lit(static_cast<std::uint64_t>(*a.led)), out.led);
      if (a.motion.size() == 1) {
        out.motion = z3::ite(chosen, c.lit(a.motion[0].value), out.motion);
      } else if (a.motion.size() > 1) {
        z3::expr among = cx.bool_val(false);
        for (const auto& mv : a.motion) among = among || motion == c.lit(mv.value);
        constraints.push_back(z3::implies(real && chosen, among));
        out.motion = z3::ite(chosen, motion, out.motion);
      }
      if (a.broadcast) {
        for (std::size_t k = 0; k < loop_.sendable().size(); ++k) {
          const bool sends = std::binary_search(a.broadcast->begin(), a.broadcast->end(),
                                                static_cast<kilobot::FsmObject>(loop_.sendable()[k]));
          out.sent[k] = z3::ite(chosen, cx.bool_val(sends), out.sent[k]);
        }
      }
    }
  }
  // 3. no transition: the state stays and the outputs are kept; the event
  //    is latched (when the latch is on) either way
  constraints.push_back(to.own[0] == z3::ite(real, next, state));
  constraints.push_back(to.own[1] == z3::ite(real, f.latch ? event : c.lit(0), latched));
  return out;
}

namespace {
// The uninterpreted constants of `e` (every variable it mentions).
void constants_of(const z3::expr& e, std::unordered_set<unsigned>& seen, std::vector<z3::expr>& out) {
  std::vector<z3::expr> todo{e};
  while (!todo.empty()) {
    z3::expr x = todo.back();
    todo.pop_back();
    if (!seen.insert(x.id()).second) continue;
    if (x.is_app()) {
      if (x.num_args() == 0 && x.decl().decl_kind() == Z3_OP_UNINTERPRETED) {
        out.push_back(x);
        continue;
      }
      for (unsigned i = 0; i < x.num_args(); ++i) todo.push_back(x.arg(i));
    }
  }
}
}  // namespace

z3::expr RobotSymbolic::quiet(const Sym& s) const {
  z3::context& cx = ctx();
  const std::string prefix = fmt::format("quiet{}_", quiet_checks_++);
  const Sym to = fresh(prefix + "to_");
  z3::expr_vector c(cx);
  Incoming none{std::vector<z3::expr>(loop_.object_names().size(), counts().lit(0)), cx.bool_val(false),
                std::nullopt};
  tick(s, to, prefix, c, cx.bool_val(true), &none, true);
  // what the robot has or shows: its configuration (or the FSM's state and
  // event), LED, motors, halted flag and message
  z3::expr same = enc_ ? enc_->equal(s.colony, to.colony) : s.own[0] == to.own[0] && s.own[1] == to.own[1];
  const auto word_same = [&](std::uint32_t w) { same = same && to.extra[extra_index(w)] == s.extra[extra_index(w)]; };
  word_same(loop_.led_word());
  word_same(loop_.motion_word());
  word_same(loop_.halted_word());
  for (std::size_t i = 0; i < loop_.sendable().size(); ++i) word_same(loop_.sent_word(i));
  // The tick's states (in between, and after) are defined by equalities
  // `v == t`: substituted away, so that only the choices and the answers
  // are quantified (much cheaper for Z3, with bit-vectors above all).
  std::unordered_set<unsigned> state_ids;
  for (const auto& v : s.vars) state_ids.insert(v.id());
  for (const auto& e : s.extra) state_ids.insert(e.id());
  for (const auto& e : s.own) state_ids.insert(e.id());
  std::unordered_set<unsigned> defined;
  z3::expr_vector vars(cx), terms(cx), rest(cx);
  for (unsigned i = 0; i < c.size(); ++i) {
    const z3::expr k = c[i];
    if (k.is_app() && k.decl().decl_kind() == Z3_OP_EQ && k.arg(0).is_const() &&
        k.arg(0).decl().decl_kind() == Z3_OP_UNINTERPRETED && !state_ids.count(k.arg(0).id()) &&
        defined.insert(k.arg(0).id()).second) {
      vars.push_back(k.arg(0));
      terms.push_back(k.arg(1));
      continue;
    }
    rest.push_back(k);
  }
  z3::expr body = z3::implies(z3::mk_and(rest), same);
  for (int round = 0; round < 16; ++round) {  // definitions refer to one another: until none is left
    const z3::expr next = body.substitute(vars, terms);
    if (z3::eq(next, body)) break;
    body = next;
  }
  // every variable left of the tick is bound; the state's stay free
  std::vector<z3::expr> found;
  std::unordered_set<unsigned> seen = state_ids;
  constants_of(body, seen, found);
  z3::expr_vector bound(cx);
  for (const auto& v : found) bound.push_back(v);
  const z3::expr all = bound.empty() ? body : z3::forall(bound, body);
  return !s.colony.error && (s.stopped || all);
}

std::optional<z3::expr> RobotSymbolic::atom(const explorer::Expr& e, const Sym& s, model::Diagnostics* d) const {
  using explorer::Op;
  const Counts& c = counts();
  if (e.op == Op::name && e.text == "quiet") return z3::ite(quiet(s), c.term_lit(1), c.term_lit(0));
  if (e.op == Op::name && (e.text == "led" || e.text == "motion")) {
    return c.term(s.extra[extra_index(e.text == "led" ? loop_.led_word() : loop_.motion_word())]);
  }
  if (e.op == Op::count && (e.text == "recv" || e.text == "sent")) {
    const bool recv = e.text == "recv";
    const auto& objects = recv ? loop_.receivable() : loop_.sendable();
    z3::expr sum = c.term_lit(0);
    bool any = false;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (!explorer::pattern_matches(e.pattern, loop_.object_names()[objects[i]])) continue;
      any = true;
      sum = sum + c.term(s.extra[extra_index(recv ? loop_.received_word(i) : loop_.sent_word(i))]);
    }
    if (!any) {
      if (d) {
        d->error("property-unknown-object", e.range,
                 fmt::format("no object that can be {} matches '{}'", recv ? "received" : "sent", e.pattern));
      }
      return std::nullopt;
    }
    return sum;
  }
  if (enc_) return colony_atom(*enc_, e, s.colony, d);
  if (e.op == Op::name && (e.text == "state" || e.text == "event")) return c.term(s.own[e.text == "state" ? 0 : 1]);
  if (d) {
    d->error("property-unknown-name", e.range,
             fmt::format("unknown {} '{}': an FSM robot knows state and event (compared with their names), "
                         "led, motion, quiet, recv[X] and sent[X]",
                         e.op == Op::count ? "count" : "name",
                         e.op == Op::count ? fmt::format("{}[{}]", e.text, e.pattern) : e.text));
  }
  return std::nullopt;
}

std::optional<std::int64_t> RobotSymbolic::symbol(const explorer::Expr& term, std::string_view name) const {
  if (term.op != explorer::Op::name) return std::nullopt;
  if (term.text == "led") {
    for (Colour v : {Colour::off, Colour::red, Colour::green, Colour::blue, Colour::white}) {
      if (kilobot::to_string(v) == name) return static_cast<std::int64_t>(v);
    }
  }
  if (term.text == "motion") {
    for (Motion v : {Motion::stop, Motion::straight, Motion::left, Motion::right}) {
      if (kilobot::to_string(v) == name) return static_cast<std::int64_t>(v);
    }
  }
  if (!loop_.is_fsm()) return std::nullopt;
  const kilobot::Fsm& f = loop_.fsm();
  if (term.text == "state") {
    if (auto i = f.find_state(name)) return static_cast<std::int64_t>(*i);
  }
  if (term.text == "event") {
    if (name == "none") return 0;
    if (auto i = f.find_event(name)) return static_cast<std::int64_t>(*i) + 1;
  }
  return std::nullopt;
}


void RobotSymbolic::replay(Trace& trace) const {
  std::vector<bool> count_word(loop_.word_count(), false);
  if (enc_) {
    const auto& m = enc_->model();
    for (model::EnvId env = 0; env < m.environment_count(); ++env) {
      for (ObjectId o = 0; o < m.objects().size(); ++o) count_word[m.env_word(env, o)] = true;
    }
  }
  replay_words(loop_, trace, count_word, counts().bv(), "robot", trace.ticks,
               [&](std::span<const std::uint32_t> from, const kilobot::TickRecord& record) {
                 return count_past_in_tick(loop_, from, record);
               });
}

}  // namespace xpmc::smt::detail
