// Event-driven finite state machines for a Kilobot (semantics.md section 8
// and docs/fsm.md): the controller the paper compares XP colonies with.
// An FSM reads the same abstract inputs as a colony in its loop (the
// message objects that arrive in a tick, the input module's answers) and
// drives the same outputs (LED, motion, the broadcast message), so it runs
// in the same closed loop, scenarios and swarms (robot.hpp).
//
// Per tick (docs/fsm.md gives the file format):
//   1. the event: the last event, when `latch` is on (the paper's code never
//      clears it), else none; then each message drained this tick that
//      carries an event's object sets that event, the last message
//      winning; messages arrive in no known order, so every received
//      event object may be the last one; then each sensor event whose
//      answer the sensor gives this tick sets its event (the sensors are
//      read after the messages are drained);
//   2. the first transition (in file order) from the current state on that
//      event whose guards (sensor answers) hold fires: the machine enters
//      its target (or one of its weighted targets) and does the target's
//      action, with the fields the transition sets itself replacing the
//      state's: LED, motion (possibly a weighted random choice), broadcast
//      (a set of objects; unset keeps what is sent, as the paper's
//      WHITE_MOVE_RAND keeps broadcasting the old colour);
//   3. no transition: nothing changes (the event is still kept).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/source.hpp"
#include "xpmc/model/stop.hpp"

namespace xpmc::kilobot {

/// Objects of an FSM (message objects, broadcast objects, sensor requests
/// and answers) are indices into Fsm::objects.
using FsmObject = std::uint32_t;

struct FsmWeighted {
  std::uint32_t value = 0;   // a Motion, or a state index
  std::uint32_t weight = 1;  // relative: weights 2, 1, 1 are 50 %, 25 %, 25 %
};

/// What entering a state does; unset fields keep what the robot has.
struct FsmAction {
  std::optional<Colour> led;
  std::vector<FsmWeighted> motion;                  // values are Motion; empty: keep; several: random
  std::optional<std::vector<FsmObject>> broadcast;  // sorted; empty: send nothing from now on
};

struct FsmState {
  std::string name;
  FsmAction action;
  model::SourceRange where;
};

struct FsmEvent {
  enum class Kind : std::uint8_t { message, answer };
  std::string name;
  Kind kind = Kind::message;
  FsmObject object = 0;   // message: the object a message carries; answer: the response
  std::uint32_t sensor = 0;  // answer: index into Fsm::sensors
  model::SourceRange where;
};

/// A sensor the FSM reads every tick: the input module's request and its
/// possible answers (the same objects a colony's input agent gets).
struct FsmSensor {
  FsmObject request = 0;
  std::vector<FsmObject> responses;
  model::SourceRange where;
};

/// A guard: sensor `sensor` answers `response` this tick.
struct FsmGuard {
  std::uint32_t sensor = 0;
  FsmObject response = 0;
};

struct FsmTransition {
  std::vector<std::uint32_t> from;  // state indices
  std::uint32_t event = 0;          // index into Fsm::events
  std::vector<FsmGuard> guards;     // all must hold
  std::vector<FsmWeighted> to;      // state indices; several: a weighted random choice
  FsmAction action;                 // set fields replace the target state's
  model::SourceRange where;
};

struct Fsm {
  std::string name;
  std::vector<std::string> objects;
  std::vector<FsmState> states;
  std::uint32_t initial = 0;
  std::vector<FsmEvent> events;
  std::optional<std::uint32_t> initial_event;  // the event before any message (the paper's code starts with one)
  bool latch = true;  // the event is kept until another replaces it
  std::vector<FsmSensor> sensors;
  std::vector<FsmTransition> transitions;
  /// Per state, the indices of the transitions from it in file order: what
  /// a tick searches (react). parse_fsm builds it; a machine built by hand
  /// without it (or with another count of states) is searched whole.
  std::vector<std::vector<std::uint32_t>> transitions_from;

  /// Builds transitions_from from the transitions.
  void index_transitions();
  std::optional<FsmObject> find_object(std::string_view name) const;
  std::optional<std::uint32_t> find_state(std::string_view name) const;
  std::optional<std::uint32_t> find_event(std::string_view name) const;
  /// The objects that raise message events, and the objects the FSM can
  /// broadcast, each sorted by index.
  std::vector<FsmObject> receivable() const;
  std::vector<FsmObject> sendable() const;
};

/// Where the machine is between ticks.
struct FsmStatus {
  std::uint32_t state = 0;
  std::optional<std::uint32_t> event;  // the latched event (always none when latch is off)
  friend bool operator==(const FsmStatus&, const FsmStatus&) = default;
};

/// The status before the first tick: the initial state and initial event.
/// (The robot starts with the initial state's action: fsm.states[fsm.initial].action.)
inline FsmStatus initial_status(const Fsm& fsm) { return FsmStatus{fsm.initial, fsm.initial_event}; }

/// What entering `target` through `transition` does: the target state's
/// action with the fields the transition sets replacing it.
FsmAction effective_action(const Fsm& fsm, const FsmTransition& transition, std::uint32_t target);

/// One outcome of a tick.
struct FsmReaction {
  FsmStatus next;
  std::optional<std::uint32_t> transition;     // the transition that fired; none: nothing changed
  std::optional<FsmObject> last_message;       // the received object taken as the last message, if any
  std::optional<Colour> led;                   // set by the action; unset: keep
  std::optional<Motion> motion;                // likewise
  std::optional<std::vector<FsmObject>> broadcast;
  /// The probability of this outcome given the inputs, as a fraction of the
  /// product of the weights involved (the random target, the random
  /// motion); which message was last is not random but unknown, so
  /// reactions for different last messages each carry their own weights.
  std::uint32_t weight = 1, total = 1;
};

/// Every outcome of one tick from `now`, given the objects received this
/// tick (each once per message that carried it; each may be the last) and
/// `answers[i]`, the answer of sensors[i] (the FSM's object index).
/// Outcomes that agree in everything but the weight are merged.
/// Received objects that raise no event are ignored. A sensor past the end
/// of `answers` gives no answer this tick (its events are not raised, its
/// guards do not hold). Outcomes come grouped by last message (none first,
/// then by object index); within one, weight/total is reduced to lowest
/// terms. A machine from parse_fsm always has totals that fit; one built by
/// hand with zero weights or a total past 32 bits throws
/// std::invalid_argument.
std::vector<FsmReaction> react(const Fsm& fsm, const FsmStatus& now, std::span<const FsmObject> received,
                               std::span<const FsmObject> answers);

/// Reads an FSM file (TOML, docs/fsm.md). Errors are located at their line
/// and column; nothing is returned then. Reading takes about linear time in
/// the size of the file; it polls `stop` now and then and throws
/// model::Stopped when it says to stop.
std::optional<Fsm> parse_fsm(const model::SourceFile& file, model::Diagnostics& diagnostics,
                             const model::StopCheck& stop = {});

/// The built-in FSMs by name: "segregation" (semantics.md section 8, with
/// its quirks) and "dispersion" (the paper's FSM firmware for dispersion:
/// a close neighbour makes the robot move at random, all neighbours far
/// make it stop). Nothing for another name.
std::optional<Fsm> builtin_fsm(std::string_view name);
std::vector<std::string_view> builtin_fsm_names();
/// The built-in FSM's text in the file format (what builtin_fsm parses).
std::optional<std::string_view> builtin_fsm_text(std::string_view name);

}  // namespace xpmc::kilobot
