// One robot running an XP colony in its control loop (semantics.md section
// 7), one transition per tick: messages received, the input module's
// answers, the message sent, one colony step, the motors and the LED set.
// What arrives and what the sensors answer are the tick's inputs, free
// within their domain unless a scenario restricts them (scenario.hpp), so a
// state has one successor per input and colony choice that lead to
// different states.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "xpmc/kilobot_abstraction/fsm.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"
#include "xpmc/model/compiled.hpp"
#include "xpmc/model/diagnostic.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::kilobot {

/// A hash of a state's words (robot and swarm states in hash containers).
struct StateWordsHash {
  std::size_t operator()(const std::vector<std::uint32_t>& w) const noexcept {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (auto x : w) h = (h ^ x) * 0x100000001b3ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

/// What runs in a robot's loop: an XP colony (a colony or a swarm of one
/// colony, the robot's own) or an event-driven FSM (fsm.hpp). Exactly one
/// is set; it must outlive the loop.
struct Controller {
  const model::CompiledModel* colony = nullptr;
  const Fsm* fsm = nullptr;
};

/// An input the robot's loop puts into the colony: a response the input
/// module may leave in `agent`, or a message object that may arrive in
/// in_global_env (agent == kMessage). For an FSM, `agent` is the index of
/// the sensor (Fsm::sensors) and objects are the FSM's.
struct Injection {
  static constexpr std::uint32_t kMessage = 0xffffffffu;
  std::uint32_t agent = kMessage;
  model::ObjectId object = 0;
};

/// The inputs of one tick: which message objects arrived and what each
/// input agent's request was answered with.
struct TickInput {
  std::vector<model::ObjectId> received;                           // once per message that carried it
  std::vector<std::pair<std::uint32_t, model::ObjectId>> answers;  // (agent, response)
};

/// How a successor came about: the tick's inputs and the colony's step
/// (or the FSM's reaction).
struct TickRecord {
  TickInput input;
  model::StepStatus status = model::StepStatus::finished;  // halted: the colony halted this tick
  std::vector<model::AgentChoice> choice;                  // empty when halted, and for an FSM
  model::StepError error;
  // An FSM: the transition that fired (none: nothing changed) and the
  // received object taken as the last message.
  std::optional<std::uint32_t> fsm_transition;
  std::optional<model::ObjectId> fsm_last_message;
};

/// A tick record in words (the label of a robot's transition, as the
/// explorer keeps it): the received objects and the answers, each list
/// after its length, the FSM's transition and last message plus one (0:
/// none), then the colony's step (model::append_label, `agents` choices;
/// none for an FSM).
void append_label(const TickRecord& record, std::vector<std::uint32_t>& out);
/// Reads a record written by append_label from `words` at `at`, moving `at`
/// past it; std::invalid_argument when the words are not one.
TickRecord read_tick_label(std::span<const std::uint32_t> words, std::size_t& at);

class RobotLoop {
 public:
  /// `model` (a colony or swarm of one colony: the robot's own) must
  /// outlive the loop. Agents the built-in profile names but the model
  /// lacks are simply not there (a colony without a LED agent has an LED
  /// that stays off); an agent a profile file names must be the colony's
  /// (an error otherwise) and its objects should be (a warning), located in
  /// the profile's file (Diagnostic::file). Problems (a scenario naming
  /// objects the colony cannot receive, an object that must travel but has
  /// an id past the message limit) go to `diagnostics`, located in the
  /// scenario's file where they come from it.
  RobotLoop(const model::CompiledModel& model, const Profile& profile, model::Mode mode,
            const Scenario& scenario, model::Diagnostics& diagnostics);
  /// Free inputs; problems throw std::invalid_argument.
  RobotLoop(const model::CompiledModel& model, const Profile& profile, model::Mode mode);
  /// A colony or an FSM in the loop (`mode` matters only for a colony).
  RobotLoop(const Controller& controller, const Profile& profile, model::Mode mode, const Scenario& scenario,
            model::Diagnostics& diagnostics);

  bool is_fsm() const noexcept { return fsm_ != nullptr; }
  /// The colony's mode (lulu for an FSM, where it does not matter).
  model::Mode mode() const noexcept { return stepper_ ? stepper_->mode() : model::Mode::lulu; }
  /// The colony (only when !is_fsm()).
  const model::CompiledModel& model() const noexcept { return *model_; }
  /// The FSM (only when is_fsm()).
  const Fsm& fsm() const noexcept { return *fsm_; }
  Controller controller() const noexcept { return {model_, fsm_}; }
  /// The names of the controller's objects, by ObjectId (the colony's
  /// alphabet, or the FSM's objects), and the id of a name.
  const std::vector<std::string>& object_names() const noexcept;
  std::optional<model::ObjectId> find_object(std::string_view name) const;
  /// The words the controller itself keeps, before the loop's: the colony's
  /// configuration, or the FSM's state and latched event (plus one; 0: none).
  std::uint32_t controller_words() const noexcept { return base_; }
  const Profile& profile() const noexcept { return profile_; }
  const Scenario& scenario() const noexcept { return scenario_; }

  // State layout: the colony's configuration words, then these.
  std::uint32_t word_count() const noexcept { return words_; }
  std::uint32_t led_word() const noexcept { return base_; }
  std::uint32_t motion_word() const noexcept { return base_ + 1; }
  std::uint32_t halted_word() const noexcept { return base_ + 2; }  // 1: the colony halted, the robot stopped
  std::uint32_t received_word(std::size_t i) const noexcept { return base_ + 3 + static_cast<std::uint32_t>(i); }
  std::uint32_t sent_word(std::size_t i) const noexcept {
    return base_ + 3 + static_cast<std::uint32_t>(receivable_.size() + i);
  }
  /// Where the scenario keeps its memory: the position in its fixed
  /// sequence, the last ticks with messages (a rate limit), the last answer
  /// to each request (a slow environment). Absent words are kNoWord.
  static constexpr std::uint32_t kNoWord = 0xffffffffu;
  std::uint32_t sequence_word() const noexcept { return sequence_word_; }
  std::uint32_t window_word() const noexcept { return window_word_; }
  std::uint32_t last_answer_word(std::size_t answerable) const noexcept {
    return last_answer_word_ == kNoWord ? kNoWord : last_answer_word_ + static_cast<std::uint32_t>(answerable);
  }
  /// The largest value each word past the colony's can hold.
  std::vector<std::uint32_t> extra_word_maxima() const;

  /// Objects that can arrive in a message (what `<I=>` rules take from
  /// in_global_env), and that can be sent (what `<=O>` rules put into
  /// out_global_env, but `e` and END), in id order.
  const std::vector<model::ObjectId>& receivable() const noexcept { return receivable_; }
  const std::vector<model::ObjectId>& sendable() const noexcept { return sendable_; }
  const std::vector<Injection>& injections() const noexcept { return injections_; }
  std::int32_t motion_agent() const noexcept { return motion_agent_; }
  std::int32_t led_agent() const noexcept { return led_agent_; }

  std::vector<std::uint32_t> initial() const;

  /// The successors of `state` for every input the scenario allows:
  /// finished (with successors), halted (a halted robot has none) or error
  /// (an error state has none). A tick whose colony step halts leads to the
  /// halted robot (motors stopped, LED green); one that errs to the error
  /// state (motors stopped, LED red). Successors are distinct; each keeps
  /// the first input and choice that led to it.
  model::StepStatus expand(std::span<const std::uint32_t> state);
  /// The same for a robot in a swarm: `heard` (a multiset of objects, one
  /// per message that carried it) arrives instead of the scenario's message
  /// sets and sequence; the sensor answers, the rate limit and the slow
  /// environment still apply (see may_hear).
  model::StepStatus expand_heard(std::span<const std::uint32_t> state, const std::vector<model::ObjectId>& heard);
  /// Whether messages may arrive this tick (the rate limit and a slow
  /// environment allow it).
  bool may_hear(std::span<const std::uint32_t> state);
  /// An object that neighbours may send although no `<I=>` rule takes it:
  /// it still lands in in_global_env (for the explorer's domain analysis).
  void add_arriving(model::ObjectId object);
  std::size_t successor_count() const noexcept { return successors_.size(); }
  std::span<const std::uint32_t> successor(std::size_t i) const noexcept { return successors_[i]; }
  const TickRecord& successor_record(std::size_t i) const noexcept { return records_[i]; }

  /// One tick of a colony's loop for `input`, the colony's step drawn from
  /// `random` as model::Stepper::random_step draws it (the simulator's
  /// tick, and the reference the exported firmware is tested against).
  /// `next` gets the state after it, `record` how it came about. A halted
  /// or error state stays as it is. Only for a loop with free inputs (no
  /// scenario memory); throws std::logic_error otherwise or for an FSM.
  model::StepStatus random_tick(std::span<const std::uint32_t> state, const TickInput& input, model::Random& random,
                                std::vector<std::uint32_t>& next, TickRecord& record);

  /// Quiet: a tick without messages (and with the last answers, where a
  /// request was answered before) would change nothing the robot has or
  /// shows, whatever the colony chooses. A halted robot is quiet; an
  /// error state is not.
  bool quiet(std::span<const std::uint32_t> state);

  bool error_state(std::span<const std::uint32_t> state) const {
    return model_ && state[model_->status_word()] == static_cast<std::uint32_t>(model::RunStatus::error);
  }
  /// The controller's part of a state as text: the colony's configuration,
  /// or the FSM's state and latched event.
  std::string controller_text(std::span<const std::uint32_t> state) const;
  std::string state_text(std::span<const std::uint32_t> state) const;
  std::string input_text(const TickInput& input) const;

  /// The loop's tables as resolved against the controller and the scenario,
  /// for engines that encode the same tick (the SMT encoding).
  /// A request an input agent may hold, and the answers it may get.
  struct Answerable {
    std::uint32_t agent;
    model::ObjectId request;
    std::vector<model::ObjectId> responses;
  };
  struct SequenceTick {
    std::uint32_t mask = 0;                                    // over receivable_
    std::vector<std::pair<std::size_t, model::ObjectId>> answers;  // (answerable index, response)
  };
  const std::vector<Answerable>& answerables() const noexcept { return answerable_; }
  /// The message sets a free tick allows, as masks over receivable().
  const std::vector<std::uint32_t>& message_masks() const noexcept { return message_masks_; }
  const std::vector<SequenceTick>& sequence() const noexcept { return sequence_; }
  /// The END object (the colony's id), if the colony has one.
  std::optional<model::ObjectId> end_object() const noexcept {
    return end_ >= 0 ? std::optional<model::ObjectId>(static_cast<model::ObjectId>(end_)) : std::nullopt;
  }
  const std::vector<std::pair<model::ObjectId, Motion>>& motion_objects() const noexcept { return motion_objects_; }
  const std::vector<std::pair<model::ObjectId, Colour>>& led_objects() const noexcept { return led_objects_; }

 private:
  struct Out {
    std::vector<std::vector<std::uint32_t>>* states;
    std::vector<TickRecord>* records;
  };
  void resolve(const Scenario& scenario, model::Diagnostics& d);
  bool resolve_colony(model::Diagnostics& d);
  void check_profile_names(model::Diagnostics& d) const;
  bool few_enough_messages(model::Diagnostics& d) const;
  void resolve_fsm(model::Diagnostics& d);
  void resolve_scenario(const Scenario& scenario, model::Diagnostics& d);
  void react(std::span<const std::uint32_t> state, const TickInput& input, std::span<const std::uint32_t> sent,
             std::span<const std::uint32_t> memory, Out out);
  void tick(std::span<const std::uint32_t> state, const TickInput& input, std::span<const std::uint32_t> memory,
            Out out);
  std::vector<std::uint32_t> prepare(std::span<const std::uint32_t> state, const TickInput& input);
  void outputs(std::span<const std::uint32_t> words, std::uint32_t& led, std::uint32_t& motion) const;
  void inputs(std::span<const std::uint32_t> state, const std::vector<model::ObjectId>& received,
              const SequenceTick* fixed, bool answers_free, std::span<const std::uint32_t> memory, Out out);
  std::vector<model::ObjectId> objects_of(std::uint32_t mask) const;
  std::uint32_t mask_of(const TickInput& input) const;

  const model::CompiledModel* model_ = nullptr;
  const Fsm* fsm_ = nullptr;
  Profile profile_;
  Scenario scenario_;
  std::optional<model::Stepper> stepper_;
  std::uint32_t base_ = 0, words_ = 0;
  std::uint32_t sequence_word_ = kNoWord, window_word_ = kNoWord, last_answer_word_ = kNoWord;
  std::vector<model::ObjectId> receivable_, sendable_;
  std::vector<Answerable> answerable_;
  std::vector<Injection> injections_;
  std::vector<std::uint32_t> message_masks_;  // the sets allowed in a free tick
  std::vector<SequenceTick> sequence_;
  std::int32_t motion_agent_ = -1, led_agent_ = -1;
  std::vector<std::pair<model::ObjectId, Motion>> motion_objects_;
  std::vector<std::pair<model::ObjectId, Colour>> led_objects_;
  std::int64_t end_ = -1;
  model::Configuration scratch_;
  std::vector<std::vector<std::uint32_t>> successors_, quiet_states_;
  std::vector<TickRecord> records_, quiet_records_;
};

}  // namespace xpmc::kilobot
