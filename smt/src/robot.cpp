// A robot running its colony in the Kilobot control loop, encoded tick by
// tick as kilobot::RobotLoop runs it (semantics.md section 7): messages
// arrive into in_global_env, the input module answers the requests held,
// END sends out_global_env, one colony step, the motion and LED agents set
// the outputs; the scenario restricts the inputs and keeps its memory.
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
  if (loop.is_fsm()) return "the SMT engine encodes a colony in the robot's loop, not an FSM";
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

RobotSymbolic::RobotSymbolic(const Encoding& enc, RobotLoop& loop) : Symbolic(enc), loop_(loop) {}

Sym RobotSymbolic::fresh(const std::string& prefix) const {
  Sym s(ctx());
  s.colony = enc_.fresh(prefix);
  s.vars = s.colony.vars;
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
  s.stopped = flag(loop_.halted_word(), "stopped");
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
  z3::expr out = enc_.is(s.colony, model::Configuration{{words.begin(), words.begin() + base}});
  for (std::uint32_t w = base; w < loop_.word_count(); ++w) {
    out = out && s.extra[extra_index(w)] == counts().lit(words[w]);
  }
  return out;
}

std::vector<std::uint32_t> RobotSymbolic::words(const z3::model& m, const Sym& s) const {
  model::Configuration c = enc_.decode(m, s.colony);
  std::vector<std::uint32_t> w = std::move(c.words);
  for (const auto& e : s.extra) w.push_back(static_cast<std::uint32_t>(counts().value(m, e)));
  return w;
}

std::string RobotSymbolic::count_past_255(const Trace& t) const {
  return t.robot_states.empty() ? std::string() : count_past(enc_.model(), t.robot_states.back());
}

z3::expr RobotSymbolic::well_formed(const Sym& s) const {
  z3::expr out = enc_.well_formed(s.colony);
  const auto max = loop_.extra_word_maxima();
  for (std::size_t i = 0; i < max.size(); ++i) out = out && counts().le(s.extra[i], counts().lit(max[i]));
  if (!counts().bv()) {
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

Step RobotSymbolic::tick(const Sym& from, const Sym& to, const std::string& prefix, z3::expr_vector& constraints,
                         const z3::expr& real, const Incoming* incoming, bool quiet_check) const {
  const auto& m = enc_.model();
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
  std::vector<z3::expr> rx;
  z3::expr any_rx = cx.bool_val(false);
  State scratch = from.colony;
  z3::expr wrap = cx.bool_val(false);
  std::uint32_t keep = 0;
  if (loop_.window_word() != RobotLoop::kNoWord) {
    const auto rate = *loop_.scenario().rate;
    keep = rate.per > 1 ? (1u << (rate.per - 1)) - 1 : 0;
  }
  if (incoming) {
    auto& env = scratch.env[m.in_global_env()];
    for (ObjectId o = 0; o < incoming->added.size(); ++o) {
      const z3::expr& n = incoming->added[o];
      if (z3::eq(n, c.lit(0))) continue;
      if (c.bv()) wrap = wrap || z3::ugt(c.wide(env[o]) + c.wide(n), c.wide_lit(255));
      env[o] = env[o] + n;
    }
    for (ObjectId r : receivable) rx.push_back(c.gt(incoming->added[r], c.lit(0)));
    any_rx = incoming->any;
  } else {
    for (std::size_t i = 0; i < receivable.size(); ++i) {
      rx.push_back(cx.bool_const(fmt::format("{}in{}", prefix, i).c_str()));
    }
    const auto mask_is = [&](std::uint32_t mask) {
      z3::expr e = cx.bool_val(true);
      for (std::size_t i = 0; i < rx.size(); ++i) e = e && ((mask >> i) & 1 ? rx[i] : !rx[i]);
      return e;
    };
    for (const auto& r : rx) any_rx = any_rx || r;
    const z3::expr may_arrive = cx.bool_val(!silent) && window_allows(from) && calm;
    z3::expr sequenced = cx.bool_val(false);
    for (std::size_t k = 0; k < sequence.size(); ++k) sequenced = sequenced || (at(k) && mask_is(sequence[k].mask));
    z3::expr free_set = cx.bool_val(false);
    for (std::uint32_t mask : loop_.message_masks()) free_set = free_set || mask_is(mask);
    const z3::expr free_tick = z3::ite(may_arrive, free_set, mask_is(0));
    constraints.push_back(z3::implies(real, z3::ite(in_sequence, sequenced, free_tick)));
    for (std::size_t i = 0; i < receivable.size(); ++i) {
      z3::expr& v = scratch.env[m.in_global_env()][receivable[i]];
      if (c.bv()) wrap = wrap || (rx[i] && v == c.lit(255));
      v = v + bit(rx[i]);
    }
  }

  // 2. the input module: each request held gets one of its answers
  const auto& answerables = loop_.answerables();
  // each answer as its index among the request's responses (ids may not fit 8 bits)
  std::vector<z3::expr> held, answer;
  const auto answer_is = [&](std::size_t j, ObjectId o) {
    const auto& rs = answerables[j].responses;
    const auto it = std::find(rs.begin(), rs.end(), o);
    return it == rs.end() ? cx.bool_val(false) : answer[j] == c.lit(static_cast<std::uint64_t>(it - rs.begin()));
  };
  // the answer's object id plus one, as the slow environment remembers it
  const auto answer_word = [&](std::size_t j) {
    const auto& rs = answerables[j].responses;
    z3::expr v = c.lit(0);
    for (std::size_t k = 0; k < rs.size(); ++k) v = z3::ite(answer[j] == c.lit(k), c.lit(rs[k] + 1ull), v);
    return v;
  };
  for (std::size_t j = 0; j < answerables.size(); ++j) {
    const auto& a = answerables[j];
    held.push_back(c.ge(from.colony.agent[a.agent][a.request], c.lit(1)));
    answer.push_back(c.var(fmt::format("{}ans{}", prefix, j)));
    z3::expr allowed = c.le(c.lit(0), answer[j]) && c.gt(c.lit(a.responses.size()), answer[j]);
    for (std::size_t k = 0; k < sequence.size() && !quiet_check; ++k) {
      for (const auto& [index, response] : sequence[k].answers) {
        if (index == j) allowed = z3::ite(at(k), answer_is(j, response), allowed);
      }
    }
    if (slow) {
      const z3::expr last = x(loop_.last_answer_word(j));
      allowed = allowed && z3::implies(repeat_answers && last != c.lit(0), answer_word(j) == last);
    }
    constraints.push_back(z3::implies(real && held[j], allowed));
  }
  // the answers in order: each replaces, in its agent, every request whose
  // answers include it (RobotLoop::tick)
  for (std::size_t i = 0; i < answerables.size(); ++i) {
    const auto& ai = answerables[i];
    for (std::size_t j = 0; j < answerables.size(); ++j) {
      const auto& aj = answerables[j];
      if (aj.agent != ai.agent) continue;
      for (ObjectId o : ai.responses) {
        if (std::find(aj.responses.begin(), aj.responses.end(), o) == aj.responses.end() || o == aj.request) continue;
        const z3::expr when = held[i] && answer_is(i, o);
        auto& counts_of = scratch.agent[ai.agent];
        const z3::expr moved = counts_of[aj.request];
        counts_of[o] = z3::ite(when, counts_of[o] + moved, counts_of[o]);
        counts_of[aj.request] = z3::ite(when, c.lit(0), moved);
      }
    }
  }
  // 3. END in out_global_env: what is there is sent, and out_global_env empties
  const auto& sendable = loop_.sendable();
  std::vector<z3::expr> sent;
  for (std::size_t i = 0; i < sendable.size(); ++i) sent.push_back(x(loop_.sent_word(i)) == c.lit(1));
  if (auto end = loop_.end_object()) {
    auto& out_env = scratch.env[m.out_global_env()];
    const z3::expr end_now = c.ge(out_env[*end], c.lit(1));
    for (std::size_t i = 0; i < sendable.size(); ++i) {
      sent[i] = z3::ite(end_now, c.ge(out_env[sendable[i]], c.lit(1)), sent[i]);
    }
    for (auto& v : out_env) v = z3::ite(end_now, c.lit(0), v);
  }

  // 4. one colony step (a halted colony stops the robot; an error too)
  State mid = enc_.fresh(prefix + "mid_");
  st.colony = enc_.step(scratch, mid, prefix, constraints);
  const z3::expr colony_halted = enc_.halted(scratch);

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
  const z3::expr led = z3::ite(colony_halted, c.lit(static_cast<std::uint64_t>(Colour::green)),
                               z3::ite(mid.error, c.lit(static_cast<std::uint64_t>(Colour::red)), led_after));
  const z3::expr motion = z3::ite(colony_halted || mid.error, c.lit(static_cast<std::uint64_t>(Motion::stop)),
                                  motion_after);

  // The successor; a terminal state repeats.
  const auto next = [&](const z3::expr& now, const z3::expr& before) { return z3::ite(real, now, before); };
  // (a count of in_global_env that wrapped as a message arrived: the state is wrapped)
  for (std::size_t i = 0; i < to.colony.vars.size(); ++i) {
    if (c.bv() && z3::eq(to.colony.vars[i], to.colony.wrapped)) continue;
    constraints.push_back(to.colony.vars[i] == next(mid.vars[i], from.colony.vars[i]));
  }
  if (c.bv()) constraints.push_back(to.colony.wrapped == next(mid.wrapped || wrap, from.colony.wrapped));
  const auto set = [&](std::uint32_t word, const z3::expr& value) {
    constraints.push_back(to.extra[extra_index(word)] == next(value, x(word)));
  };
  set(loop_.led_word(), led);
  set(loop_.motion_word(), motion);
  constraints.push_back(to.stopped == z3::ite(real, colony_halted, from.stopped));
  for (std::size_t i = 0; i < receivable.size(); ++i) set(loop_.received_word(i), bit(rx[i]));
  for (std::size_t i = 0; i < sendable.size(); ++i) set(loop_.sent_word(i), bit(sent[i]));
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
    set(loop_.window_word(), keep != 0 ? z3::ite(any_rx, shifted + c.lit(1), shifted) : shifted);
  }
  for (std::size_t j = 0; j < answerables.size() && slow; ++j) {
    set(loop_.last_answer_word(j), z3::ite(held[j], answer_word(j), x(loop_.last_answer_word(j))));
  }
  return st;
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
  Incoming none{std::vector<z3::expr>(enc_.model().objects().size(), counts().lit(0)), cx.bool_val(false),
                std::nullopt};
  tick(s, to, prefix, c, cx.bool_val(true), &none, true);
  // what the robot has or shows: its configuration, LED, motors, halted flag and message
  z3::expr same = enc_.equal(s.colony, to.colony);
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
  return colony_atom(enc_, e, s.colony, d);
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
  return std::nullopt;
}


Trace RobotSymbolic::decode(const z3::model& m, const std::vector<Sym>& states, const std::vector<Step>& steps,
                            std::size_t last) const {
  Trace t;
  t.robot_states.push_back(words(m, states[0]));
  for (std::size_t i = 1; i <= last; ++i) {
    if (!m.eval(steps[i - 1].real, true).is_true()) {
      t.terminal = true;
      break;
    }
    t.robot_states.push_back(words(m, states[i]));
  }
  if (!t.terminal && m.eval(terminal(states[t.robot_states.size() - 1]), true).is_true()) t.terminal = true;
  return t;
}

void RobotSymbolic::replay(Trace& trace) const {
  const auto& m = enc_.model();
  const bool bv = counts().bv();
  std::vector<bool> count_word(loop_.word_count(), false);
  for (model::EnvId env = 0; env < m.environment_count(); ++env) {
    for (ObjectId o = 0; o < m.objects().size(); ++o) count_word[m.env_word(env, o)] = true;
  }
  if (trace.robot_states.empty() || trace.robot_states.front() != loop_.initial()) {
    throw InternalError("the robot trace found by Z3 does not start in the loop's initial state");
  }
  trace.ticks.clear();
  for (std::size_t i = 0; i + 1 < trace.robot_states.size(); ++i) {
    const auto& from = trace.robot_states[i];
    auto& claimed = trace.robot_states[i + 1];
    if (loop_.expand(from) != model::StepStatus::finished) {
      throw InternalError(fmt::format("tick {} of the robot trace found by Z3 starts in a state with no successor: {}",
                                      i + 1, loop_.state_text(from)));
    }
    bool found = false;
    for (std::size_t k = 0; k < loop_.successor_count() && !found; ++k) {
      const auto s = loop_.successor(k);
      bool same = s.size() == claimed.size();
      for (std::size_t w = 0; same && w < s.size(); ++w) {
        same = s[w] == claimed[w] || (bv && count_word[w] && (s[w] & 0xffu) == claimed[w]);
      }
      if (!same) continue;
      found = true;
      claimed.assign(s.begin(), s.end());
      trace.ticks.push_back(loop_.successor_record(k));
    }
    if (!found) {
      throw InternalError(fmt::format("tick {} of the robot trace found by Z3 leads to {}, which is no successor of {}",
                                      i + 1, loop_.state_text(claimed), loop_.state_text(from)));
    }
  }
  if (trace.terminal) {
    const auto& last = trace.robot_states.back();
    bool wrapped = false;
    for (std::size_t w = 0; w < last.size(); ++w) wrapped = wrapped || (count_word[w] && last[w] > 255);
    if (!wrapped && loop_.expand(last) == model::StepStatus::finished) {
      throw InternalError("the robot trace found by Z3 ends in " + loop_.state_text(last) +
                          " as a terminal state, but the loop steps from it");
    }
  }
}

}  // namespace xpmc::smt::detail
