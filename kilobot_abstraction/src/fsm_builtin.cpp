// The built-in FSMs (fsm.hpp), written in the file format of docs/fsm.md
// and read by parse_fsm, so the format is known to express them. The
// commented versions are examples/fsm/segregation.toml and
// examples/fsm/dispersion.toml; the test suite checks that they read as the
// same machines.
#include <fmt/format.h>

#include <array>
#include <stdexcept>
#include <utility>

#include "xpmc/kilobot_abstraction/fsm.hpp"

namespace xpmc::kilobot {

namespace {

// semantics.md section 8: the paper's segregation FSM with its quirks (the
// event is never cleared; WHITE_MOVE_RAND keeps broadcasting the old
// colour). R, G, B are the segregation colony's message objects.
constexpr std::string_view kSegregation = R"(name = "segregation"
initial = "INIT"
latch = true

[[event]]
name = "RECV_RED"
message = "R"
[[event]]
name = "RECV_GREEN"
message = "G"
[[event]]
name = "RECV_BLUE"
message = "B"

[[state]]
name = "INIT"
led = "off"
motion = "stop"
broadcast = []
[[state]]
name = "RED_STOP"
led = "red"
motion = "stop"
broadcast = ["R"]
[[state]]
name = "GREEN_STOP"
led = "green"
motion = "stop"
broadcast = ["G"]
[[state]]
name = "BLUE_STOP"
led = "blue"
motion = "stop"
broadcast = ["B"]
[[state]]
name = "WHITE_MOVE_RAND"
led = "white"
motion = { straight = 2, left = 1, right = 1 }

[[transition]]
from = ["INIT", "RED_STOP", "WHITE_MOVE_RAND"]
on = "RECV_RED"
to = "RED_STOP"
[[transition]]
from = ["GREEN_STOP", "BLUE_STOP"]
on = "RECV_RED"
to = "WHITE_MOVE_RAND"
[[transition]]
from = ["INIT", "GREEN_STOP", "WHITE_MOVE_RAND"]
on = "RECV_GREEN"
to = "GREEN_STOP"
[[transition]]
from = ["RED_STOP", "BLUE_STOP"]
on = "RECV_GREEN"
to = "WHITE_MOVE_RAND"
[[transition]]
from = ["INIT", "BLUE_STOP", "WHITE_MOVE_RAND"]
on = "RECV_BLUE"
to = "BLUE_STOP"
[[transition]]
from = ["RED_STOP", "GREEN_STOP"]
on = "RECV_BLUE"
to = "WHITE_MOVE_RAND"
)";

// The paper's FSM firmware for dispersion: the distance sensor sets the
// event every tick; a close neighbour draws a move and its LED colour
// together (green straight 50 %, red left 25 %, blue right 25 %), all
// neighbours far stop the robot white. d_all, S_all, B_all are what the
// built-in profile's msg_distance agent is asked and answers.
constexpr std::string_view kDispersion = R"(name = "dispersion"
initial = "INIT"
latch = true
initial_event = "ALL_NEIGHBORS_DISTANT"

[sensors]
d_all = ["S_all", "B_all"]

[[event]]
name = "NEIGHBOR_CLOSE"
sensor = "d_all"
answer = "S_all"
[[event]]
name = "ALL_NEIGHBORS_DISTANT"
sensor = "d_all"
answer = "B_all"

[[state]]
name = "INIT"
led = "off"
motion = "stop"
broadcast = []
[[state]]
name = "GREEN_STRAIGHT"
led = "green"
motion = "straight"
[[state]]
name = "RED_LEFT"
led = "red"
motion = "left"
[[state]]
name = "BLUE_RIGHT"
led = "blue"
motion = "right"
[[state]]
name = "WHITE_STOP"
led = "white"
motion = "stop"

[[transition]]
from = "*"
on = "NEIGHBOR_CLOSE"
to = { GREEN_STRAIGHT = 2, RED_LEFT = 1, BLUE_RIGHT = 1 }
[[transition]]
from = "*"
on = "ALL_NEIGHBORS_DISTANT"
to = "WHITE_STOP"
)";

constexpr std::array<std::pair<std::string_view, std::string_view>, 2> kBuiltins{{
    {"segregation", kSegregation},
    {"dispersion", kDispersion},
}};

// Read once; a built-in that does not read is a bug of this file, which the
// test suite catches.
const Fsm& parsed(std::size_t i) {
  static const std::array<Fsm, kBuiltins.size()> machines = [] {
    std::array<Fsm, kBuiltins.size()> out;
    for (std::size_t k = 0; k < kBuiltins.size(); ++k) {
      const model::SourceFile file(fmt::format("<builtin fsm {}>", kBuiltins[k].first),
                                   std::string(kBuiltins[k].second));
      model::Diagnostics d;
      auto fsm = parse_fsm(file, d);
      if (!fsm || d.warning_count() != 0) {
        throw std::logic_error(
            fmt::format("the built-in FSM '{}' does not read:\n{}", kBuiltins[k].first, model::render(d, file)));
      }
      out[k] = std::move(*fsm);
    }
    return out;
  }();
  return machines[i];
}

}  // namespace

std::optional<Fsm> builtin_fsm(std::string_view name) {
  for (std::size_t i = 0; i < kBuiltins.size(); ++i) {
    if (kBuiltins[i].first == name) return parsed(i);
  }
  return std::nullopt;
}

std::vector<std::string_view> builtin_fsm_names() {
  std::vector<std::string_view> out;
  for (const auto& [name, text] : kBuiltins) out.push_back(name);
  return out;
}

std::optional<std::string_view> builtin_fsm_text(std::string_view name) {
  for (const auto& [n, text] : kBuiltins) {
    if (n == name) return text;
  }
  return std::nullopt;
}

}  // namespace xpmc::kilobot
