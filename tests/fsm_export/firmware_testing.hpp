// The exported firmware runtime built for the host: the tables of one
// model, the runtime's C files and a small shim compiled with `cc` into a
// shared library and loaded, so that a test can drive the very C code the
// robot runs, step by step, beside model::Stepper and kilobot::RobotLoop.
#pragma once

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "corpus.hpp"
#include "fsm_export_testing.hpp"
#include "xpmc/fsm_export/firmware.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/model/step.hpp"

namespace xpmc::testing {

// Reads the runtime's state and calls it through plain functions, whatever
// the model's sizes are.
inline constexpr const char* kFirmwareShim = R"(#include "xpmc_runtime.h"
#ifdef XPMC_GLUE_TEST
extern xpmc_robot_t xpmc_glue_robot; /* the Kilobot glue's own */
#define robot xpmc_glue_robot
#else
static xpmc_robot_t robot;
#endif
void shim_init(void) { xpmc_robot_init(&robot); }
uint8_t shim_step(xpmc_below_fn below, void *context) { return xpmc_step(&robot.config, below, context); }
uint8_t shim_receive(const uint8_t *bits) { return xpmc_robot_receive(&robot, bits); }
uint8_t shim_requested(uint8_t k) { return xpmc_robot_requested(&robot, k); }
void shim_answer(uint8_t agent, uint8_t response) { xpmc_robot_answer(&robot, agent, response); }
uint8_t shim_tick(xpmc_below_fn below, void *context) { return xpmc_robot_tick(&robot, below, context); }
const xpmc_robot_t *shim_robot(void) { return &robot; }
static uint8_t slots[XPMC_SLOTS + 1];
const uint8_t *shim_slots(void) {
  uint8_t a;
  for (a = 0; a < XPMC_AGENTS; ++a) xpmc_agent_objects(&robot.config, a, slots + XPMC_READ8(&xpmc_agents[a].first_slot));
  return slots;
}
const uint8_t *shim_counts(void) { return robot.config.counts; }
const uint8_t *shim_halted(void) { return robot.config.halted; }
uint8_t shim_status(void) { return robot.config.status; }
uint8_t shim_led(void) { return robot.led; }
uint8_t shim_motion(void) { return robot.motion; }
uint8_t shim_stopped(void) { return robot.stopped; }
const uint8_t *shim_message(void) { return robot.message; }
const xpmc_error_t *shim_error(void) { return &xpmc_last_error; }
)";

/// The C runtime of one model, loaded.
class HostFirmware {
 public:
  using Below = std::uint8_t (*)(void*, std::uint8_t);

  /// Writes `files` (the tables) and the runtime into a fresh directory,
  /// compiles them with `cc` (with the sanitizers when this test binary
  /// has them) and loads the library. failure() says why when it could not.
  /// `sources` are further C files of the directory to compile with them,
  /// `flags` further compiler flags.
  HostFirmware(const std::filesystem::path& cc, const std::vector<fsm_export::FirmwareFile>& tables,
               const std::string& tag, const std::vector<std::string>& sources = {}, const std::string& flags_more = "")
      : dir_(tag) {
    for (const auto& f : tables) std::ofstream(dir_.path() / f.name, std::ios::binary) << f.text;
    for (const auto& f : fsm_export::firmware_runtime()) std::ofstream(dir_.path() / f.name, std::ios::binary) << f.text;
    std::ofstream(dir_.path() / "shim.c") << kFirmwareShim;
    std::string flags = "-std=c99 -O1 -g -Wall -Wextra -Wpedantic -Werror -fPIC -shared " + flags_more;
#ifdef XPMC_TEST_SANITIZED
    flags += " -fsanitize=address,undefined -fno-sanitize-recover=undefined";
#endif
    const std::string q = shell_quote(dir_.path().string());
    std::string files = "xpmc_runtime.c xpmc_model.c shim.c";
    for (const auto& s : sources) files += " " + shell_quote(s);
    const std::string cmd = "cd " + q + " && " + shell_quote(cc.string()) + " " + flags + " -o runtime.so " + files +
                            " > cc.log 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      failure_ = "cc failed:\n" + read_file(dir_.path() / "cc.log");
      dir_.keep();
      return;
    }
    handle_ = ::dlopen((dir_.path() / "runtime.so").c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) {
      failure_ = std::string("dlopen failed: ") + ::dlerror();
      return;
    }
    load(init, "shim_init");
    load(step, "shim_step");
    load(receive, "shim_receive");
    load(requested, "shim_requested");
    load(answer, "shim_answer");
    load(tick, "shim_tick");
    load(slots, "shim_slots");
    load(counts, "shim_counts");
    load(halted, "shim_halted");
    load(status, "shim_status");
    load(led, "shim_led");
    load(motion, "shim_motion");
    load(stopped, "shim_stopped");
    load(message, "shim_message");
    load(error, "shim_error");
  }
  ~HostFirmware() {
    if (handle_) ::dlclose(handle_);
  }
  HostFirmware(const HostFirmware&) = delete;
  HostFirmware& operator=(const HostFirmware&) = delete;

  const std::string& failure() const { return failure_; }
  /// A function or variable of the library, or nullptr (failure() says so).
  template <typename T>
  T symbol(const char* name) {
    T p = nullptr;
    load(p, name);
    return p;
  }
  const std::filesystem::path& dir() const { return dir_.path(); }
  void keep() { dir_.keep(); }

  struct Error {
    std::uint8_t agent, program, rule, object, env, in_agent;
  };

  void (*init)() = nullptr;
  std::uint8_t (*step)(Below, void*) = nullptr;
  std::uint8_t (*receive)(const std::uint8_t*) = nullptr;
  std::uint8_t (*requested)(std::uint8_t) = nullptr;
  void (*answer)(std::uint8_t, std::uint8_t) = nullptr;
  std::uint8_t (*tick)(Below, void*) = nullptr;
  const std::uint8_t* (*slots)() = nullptr;
  const std::uint8_t* (*counts)() = nullptr;
  const std::uint8_t* (*halted)() = nullptr;
  std::uint8_t (*status)() = nullptr;
  std::uint8_t (*led)() = nullptr;
  std::uint8_t (*motion)() = nullptr;
  std::uint8_t (*stopped)() = nullptr;
  const std::uint8_t* (*message)() = nullptr;
  const Error* (*error)() = nullptr;

  /// The runtime's configuration as model words (model/compiled.hpp).
  std::vector<std::uint32_t> words(const model::CompiledModel& m, const fsm_export::FirmwareLayout& l) const {
    std::vector<std::uint32_t> w(m.word_count(), 0);
    const std::uint8_t* s = slots();
    for (std::uint32_t i = 0; i < l.slots; ++i) w[i] = s[i];
    const std::uint8_t* c = counts();
    for (std::size_t i = 0; i < l.cells.size(); ++i) w[m.env_word(l.cells[i].env, l.cells[i].object)] = c[i];
    for (std::uint32_t col = 0; col < m.colonies().size(); ++col) w[m.halted_word(col)] = halted()[col];
    w[m.status_word()] = status() == 0 ? 0 : 1;  // error and overflow are both "not running"
    return w;
  }

 private:
  template <typename F>
  void load(F& f, const char* name) {
    void* p = ::dlsym(handle_, name);
    if (!p) {
      failure_ += std::string("no symbol ") + name + "\n";
      return;
    }
    f = reinterpret_cast<F>(p);
  }

  TempDir dir_;
  void* handle_ = nullptr;
  std::string failure_;
};

/// The models a robot runs, which the AVR and glue tests take: the Kilobot
/// corpus and the examples written for the Kilobot.
inline std::vector<std::filesystem::path> kilobot_models() {
  std::vector<std::filesystem::path> out;
  for (const auto& p : corpus_files()) {
    if (p.filename().string().rfind("lulu_kilobot_c__", 0) == 0) out.push_back(p);
  }
  for (const char* name : {"segregation.lulu", "light_follower.lulu"}) out.push_back(source_dir() / "examples" / name);
  return out;
}

/// A parameterised test's name from its model's file name.
inline std::string stem_test_name(const ::testing::TestParamInfo<std::filesystem::path>& info) {
  std::string name = info.param.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

/// A seed from a model's file name (FNV-1a), the same wherever it runs.
inline std::uint64_t seed_of(const std::filesystem::path& p) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : p.filename().string()) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

/// The C runtime's random source, fed from a model::Random so that both
/// sides draw the same numbers in the same order.
inline std::uint8_t below_from(void* context, std::uint8_t bound) {
  return static_cast<std::uint8_t>(static_cast<model::Random*>(context)->below(bound));
}

/// The stamp the tests export with (robot ids 0 and 1, as compile_text expands).
inline fsm_export::FirmwareStamp test_stamp(const std::string& source) {
  fsm_export::FirmwareStamp s;
  s.xpmc_version = "xpmc test";
  s.source = source;
  s.robots = 2;
  return s;
}

/// Whether the agent of `ans` holds its request in `state`.
inline bool holds_request(const model::CompiledModel& m, const kilobot::RobotLoop::Answerable& ans,
                          const std::vector<std::uint32_t>& state) {
  const auto& agent = m.agents()[ans.agent];
  const auto begin = state.begin() + agent.first_slot, end = begin + agent.capacity;
  return std::find(begin, end, ans.request) != end;
}

/// One tick's random inputs for a loop with free inputs: a message set the
/// loop allows (drawn first), then an answer to every request held (in
/// answerable order), and the message as the runtime's bitmask.
struct RandomTickInput {
  kilobot::TickInput input;
  std::array<std::uint8_t, 7> bits{};
  bool any_message() const {
    return std::any_of(bits.begin(), bits.end(), [](std::uint8_t b) { return b != 0; });
  }
};
inline RandomTickInput random_tick_input(const kilobot::RobotLoop& loop, const model::CompiledModel& m,
                                         const std::vector<std::uint32_t>& state, std::mt19937_64& rng) {
  RandomTickInput r;
  const auto& masks = loop.message_masks();
  const std::uint32_t mask = masks[std::uniform_int_distribution<std::size_t>(0, masks.size() - 1)(rng)];
  for (std::size_t k = 0; k < loop.receivable().size(); ++k) {
    if ((mask >> k) & 1) {
      const auto o = loop.receivable()[k];
      r.input.received.push_back(o);
      r.bits[o / 8] |= static_cast<std::uint8_t>(1u << (o % 8));
    }
  }
  for (const auto& ans : loop.answerables()) {
    if (!holds_request(m, ans, state)) continue;
    const auto pick = std::uniform_int_distribution<std::size_t>(0, ans.responses.size() - 1)(rng);
    r.input.answers.emplace_back(ans.agent, ans.responses[pick]);
  }
  return r;
}

}  // namespace xpmc::testing
