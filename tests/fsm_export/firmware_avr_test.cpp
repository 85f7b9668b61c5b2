// The exported runtime on the robot's processor: for every Kilobot model
// the host agreement test ticks (the examples and the Kilobot corpus), a
// test firmware (avr/avr_trace.c) with the model's tables is built with
// avr-gcc -std=c99 -mmcu=atmega328p -Os -Wall -Werror and run in simavr
// (avr/run_avr.c) on a scripted input sequence: the messages and the input
// module's answers of each tick, and the random draws xpmc's model made.
// The configuration, LED, motors, halted flag and message the firmware
// reports over the UART after every tick are the model's
// (kilobot::RobotLoop::random_tick) exactly. The firmware also reports the
// cycles each tick and each colony step took, which the test prints (bench/
// README.md records them). Needs avr-gcc and the simavr runner: without them
// the test skips, except under CI (CI=true), where it fails.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "corpus.hpp"
#include "firmware_testing.hpp"
#include "xpmc/kilobot_abstraction/profile.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"

namespace {

namespace fs = std::filesystem;
namespace fw = xpmc::fsm_export;
namespace kb = xpmc::kilobot;
using namespace xpmc::testing;
using xpmc::model::StepStatus;

constexpr int kTicks = 300;

// The host runtime's random source, fed from a model::Random, recording
// what it returned: the draws of the model's own choices, but those below
// 1, which the firmware's random source answers without a draw.
struct Recorder {
  xpmc::model::Random* random;
  std::vector<std::uint8_t> draws;
};
std::uint8_t below_recorded(void* context, std::uint8_t bound) {
  auto* r = static_cast<Recorder*>(context);
  const auto d = static_cast<std::uint8_t>(r->random->below(bound));
  if (bound > 1) r->draws.push_back(d);
  return d;
}

// What the firmware must print after a tick: the model's state as the runtime keeps it.
std::string expected_line(int tick, StepStatus s, const std::vector<std::uint32_t>& next, const kb::RobotLoop& loop,
                          const xpmc::model::CompiledModel& m, const fw::FirmwareLayout& layout) {
  std::string config;
  for (std::uint32_t i = 0; i < layout.slots; ++i) config += fmt::format("{:02x}", next[i]);
  for (const auto& cell : layout.cells) config += fmt::format("{:02x}", next[m.env_word(cell.env, cell.object)]);
  for (std::uint32_t c = 0; c < m.colonies().size(); ++c) config += fmt::format("{:02x}", next[m.halted_word(c)]);
  config += fmt::format("{:02x}", next[m.status_word()]);
  std::uint8_t message[7] = {0, 0, 0, 0, 0, 0, 0};
  for (std::size_t k = 0; k < loop.sendable().size(); ++k) {
    const auto o = loop.sendable()[k];
    if (next[loop.sent_word(k)]) message[o / 8] |= static_cast<std::uint8_t>(1u << (o % 8));
  }
  std::string msg;
  for (auto b : message) msg += fmt::format("{:02x}", b);
  const int result = s == StepStatus::finished ? 0 : s == StepStatus::halted ? 1 : 2;
  return fmt::format("T {:04x} {:02x} {} {:02x} {:02x} {:02x} {}", tick, result, config, next[loop.led_word()],
                     next[loop.motion_word()], next[loop.halted_word()], msg);
}

class FirmwareOnAvr : public ::testing::TestWithParam<fs::path> {};

TEST_P(FirmwareOnAvr, TicksInSimavrAsTheModelDoes) {
  const auto cc = find_on_path("cc");
  const auto avr_gcc = find_on_path("avr-gcc");
  const fs::path runner = XPMC_RUN_AVR;
  if (!cc || !avr_gcc || runner.empty() || !fs::exists(runner)) {
    if (in_ci()) FAIL() << "needs cc, avr-gcc and the simavr runner (gcc-avr, avr-libc, libsimavr-dev)";
    GTEST_SKIP() << "needs cc, avr-gcc and the simavr runner (gcc-avr, avr-libc, libsimavr-dev)";
  }
  XPMC_REQUIRE_CORPUS();
  std::string error;
  auto f = compile_text(GetParam().filename().string(), read_text(GetParam()), error);
  ASSERT_TRUE(f) << error;
  const auto& m = *f->compiled;
  kb::RobotLoop loop(m, kb::builtin_profile(), xpmc::model::Mode::lulu);
  ASSERT_FALSE(fw::firmware_unsupported(m, &loop).has_value());
  const fw::FirmwareLayout layout = fw::firmware_layout(m, &loop);
  const auto tables = fw::firmware_tables(m, &loop, test_stamp(GetParam().filename().string()));
  HostFirmware host(*cc, tables, "fwavr_" + GetParam().stem().string());
  ASSERT_TRUE(host.failure().empty()) << host.failure();

  // The script: random inputs, the model's ticks and draws, what the firmware must print.
  std::mt19937_64 inputs(7);
  xpmc::model::Random model_random(11), c_random(11);
  std::vector<std::uint32_t> state = loop.initial(), next;
  kb::TickRecord record;
  host.init();
  std::vector<std::string> script, expected;
  bool restart = false;
  for (int tick = 0; tick < kTicks; ++tick) {
    const RandomTickInput tick_input = random_tick_input(loop, m, state, inputs);
    const kb::TickInput& input = tick_input.input;
    const auto& bits = tick_input.bits;
    const StepStatus s = loop.random_tick(state, input, model_random, next, record);
    if (tick_input.any_message() && host.receive(bits.data()) == 3) {
      // a count past 255 before the step: the runtime stops; start again
      state = loop.initial();
      host.init();
      model_random = c_random = xpmc::model::Random(100 + tick);
      restart = true;
      --tick;
      continue;
    }
    for (const auto& [agent, response] : input.answers) {
      host.answer(static_cast<std::uint8_t>(agent), static_cast<std::uint8_t>(response));
    }
    Recorder rec{&c_random, {}};
    const std::uint8_t r = host.tick(below_recorded, &rec);
    ASSERT_EQ(r, static_cast<std::uint8_t>(s == StepStatus::finished ? 0 : s == StepStatus::halted ? 1 : 2));
    std::string row = fmt::format("{},", restart ? 1 : 0);
    for (auto b : bits) row += fmt::format("{},", b);
    row += fmt::format("{},", input.answers.size());
    for (const auto& [agent, response] : input.answers) row += fmt::format("{},{},", agent, response);
    row += fmt::format("{},", rec.draws.size());
    for (auto d : rec.draws) row += fmt::format("{},", d);
    script.push_back(std::move(row));
    expected.push_back(expected_line(tick, s, next, loop, m, layout));
    restart = s != StepStatus::finished;
    if (restart) {
      state = loop.initial();
      host.init();
    } else {
      state = next;
    }
  }

  // The firmware: the tables, the runtime and the script, built for the ATmega328P.
  const fs::path dir = host.dir();
  {
    std::ofstream h(dir / "script.h");
    h << "#include <avr/pgmspace.h>\n#include <stdint.h>\n";
    h << fmt::format("#define XPMC_SCRIPT_TICKS {}u\n", script.size());
    h << "static const uint8_t xpmc_script[] PROGMEM = {\n";
    for (const auto& row : script) h << "    " << row << "\n";
    h << "};\n";
  }
  fs::copy_file(fs::path(XPMC_TESTS_DIR) / "avr" / "avr_trace.c", dir / "avr_trace.c",
                fs::copy_options::overwrite_existing);
  const std::string q = shell_quote(dir.string());
  const std::string build = "cd " + q + " && " + shell_quote(avr_gcc->string()) +
                            " -std=c99 -mmcu=atmega328p -DF_CPU=8000000 -Os -Wall -Werror -ffunction-sections "
                            "-fdata-sections -Wl,--gc-sections -o trace.elf avr_trace.c xpmc_runtime.c xpmc_model.c "
                            "> avr-gcc.log 2>&1";
  ASSERT_EQ(std::system(build.c_str()), 0) << read_file(dir / "avr-gcc.log");
  const std::string run = "cd " + q + " && " + shell_quote(runner.string()) + " trace.elf > uart.txt 2> simavr.log";
  ASSERT_EQ(std::system(run.c_str()), 0) << read_file(dir / "simavr.log");

  // The Kilobot glue builds against the kilolib declarations, with the tables.
  fs::create_directories(dir / "kilolib");
  fs::copy_file(dir / "kilolib.h", dir / "kilolib" / "kilolib.h", fs::copy_options::overwrite_existing);
  const std::string glue = "cd " + q + " && " + shell_quote(avr_gcc->string()) +
                           " -std=c99 -mmcu=atmega328p -DF_CPU=8000000 -Os -Wall -Werror -Ikilolib -c -o glue.o "
                           "xpmc_kilobot.c > glue.log 2>&1";
  EXPECT_EQ(std::system(glue.c_str()), 0) << read_file(dir / "glue.log");

  // What the runtime and the tables take, as the exported Makefile's
  // `make size` prints it (a probe that calls every runtime entry point,
  // less an empty program, both linked with --gc-sections): the figure the
  // docs quote is the one a user gets (issue 20, item 18).
  {
    std::ofstream mk(dir / "Makefile");
    mk << fw::firmware_makefile(GetParam().filename().string());
  }
  const std::string size_cmd = "cd " + q + " && make -s size CC=" + shell_quote(avr_gcc->string()) +
                               " > size.txt 2> size.log";
  ASSERT_EQ(std::system(size_cmd.c_str()), 0) << read_file(dir / "size.log");
  long flash = -1, ram = -1;
  const std::string size_line = read_file(dir / "size.txt");
  ASSERT_EQ(std::sscanf(size_line.c_str(), "runtime + tables: %ld bytes of flash, %ld bytes of RAM", &flash, &ram), 2)
      << size_line;
  EXPECT_GT(flash, 0);
  EXPECT_GT(ram, 0);
  RecordProperty("flash_bytes", static_cast<int>(flash));
  RecordProperty("ram_bytes", static_cast<int>(ram));
  std::cout << fmt::format("[ size     ] {}: runtime + tables {} bytes of flash, {} bytes of RAM (the robot's "
                           "state and the step's scratch included; ATmega328P, avr-gcc -Os)\n",
                           GetParam().filename().string(), flash, ram);

  // The robot's run is the model's.
  std::istringstream uart(read_file(dir / "uart.txt"));
  std::string line;
  std::size_t at = 0;
  bool ended = false;
  std::vector<std::uint32_t> tick_cycles, step_cycles;
  while (std::getline(uart, line)) {
    if (line == "E") {
      ended = true;
      break;
    }
    ASSERT_NE(line.rfind("D ", 0), 0u) << "the firmware drew other than the model at tick " << line.substr(2);
    ASSERT_EQ(line.rfind("T ", 0), 0u) << "unexpected UART output: " << line;
    // T tick result cycles step ...: the cycle fields are the firmware's own
    std::istringstream fields(line);
    std::string t, tick, result, cycles, step;
    fields >> t >> tick >> result >> cycles >> step;
    std::string rest;
    std::getline(fields, rest);
    ASSERT_LT(at, expected.size());
    EXPECT_EQ(fmt::format("T {} {}{}", tick, result, rest), expected[at]) << "tick " << at;
    tick_cycles.push_back(static_cast<std::uint32_t>(std::stoul(cycles, nullptr, 16)));
    step_cycles.push_back(static_cast<std::uint32_t>(std::stoul(step, nullptr, 16)));
    ++at;
  }
  EXPECT_TRUE(ended) << "the firmware did not finish its script";
  EXPECT_EQ(at, expected.size());
  if (step_cycles.empty()) return;
  std::sort(step_cycles.begin(), step_cycles.end());
  std::sort(tick_cycles.begin(), tick_cycles.end());
  double mean = 0;
  for (auto c : step_cycles) mean += c;
  mean /= static_cast<double>(step_cycles.size());
  RecordProperty("step_cycles_max", static_cast<int>(step_cycles.back()));
  RecordProperty("step_cycles_median", static_cast<int>(step_cycles[step_cycles.size() / 2]));
  RecordProperty("tick_cycles_max", static_cast<int>(tick_cycles.back()));
  std::cout << fmt::format("[ cycles   ] {}: colony tick (END, step, outputs) mean {:.0f}, median {}, max {}; whole "
                           "tick (messages, answers too) max {} (ATmega328P, simavr, {} ticks)\n",
                           GetParam().filename().string(), mean, step_cycles[step_cycles.size() / 2],
                           step_cycles.back(), tick_cycles.back(), step_cycles.size());
}

INSTANTIATE_TEST_SUITE_P(Robots, FirmwareOnAvr, ::testing::ValuesIn(kilobot_models()), stem_test_name);

}  // namespace
