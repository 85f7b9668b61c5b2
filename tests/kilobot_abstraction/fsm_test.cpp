// Event-driven FSMs (fsm.hpp, docs/fsm.md): an FSM file with every feature
// reads into the expected machine; every bad file gives its located error
// (code, line, column); the warnings for transitions and states that can
// never be used; the built-ins and their example files; and one tick
// (react) of the segregation FSM pinned against semantics.md section 8 by
// hand, of the dispersion FSM against the paper's firmware, and of small
// machines for the weights, the sensors and the latch.
#include "xpmc/kilobot_abstraction/fsm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "scale_workload.hpp"

namespace {

namespace kb = xpmc::kilobot;
using kb::Colour;
using kb::Motion;
using xpmc::model::Diagnostics;
using xpmc::model::Severity;
using xpmc::model::SourceFile;

// ---------------------------------------------------------------------------
// Helpers

// A file that must read without any diagnostic.
kb::Fsm fsm_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("test.toml", text);
  auto fsm = kb::parse_fsm(file, d);
  EXPECT_TRUE(fsm) << xpmc::model::render(d, file);
  EXPECT_EQ(d.all().size(), 0u) << xpmc::model::render(d, file);
  return fsm ? *fsm : kb::Fsm{};
}

// The meaningful fields of two machines (not where they were written).
void expect_same_action(const kb::FsmAction& a, const kb::FsmAction& b, const std::string& what) {
  EXPECT_EQ(a.led, b.led) << what;
  ASSERT_EQ(a.motion.size(), b.motion.size()) << what;
  for (std::size_t i = 0; i < a.motion.size(); ++i) {
    EXPECT_EQ(a.motion[i].value, b.motion[i].value) << what;
    EXPECT_EQ(a.motion[i].weight, b.motion[i].weight) << what;
  }
  EXPECT_EQ(a.broadcast, b.broadcast) << what;
}

void expect_same_weighted(const std::vector<kb::FsmWeighted>& a, const std::vector<kb::FsmWeighted>& b,
                          const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].value, b[i].value) << what;
    EXPECT_EQ(a[i].weight, b[i].weight) << what;
  }
}

void expect_same_machine(const kb::Fsm& a, const kb::Fsm& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.objects, b.objects);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.states[i].name, b.states[i].name);
    expect_same_action(a.states[i].action, b.states[i].action, "state " + a.states[i].name);
  }
  EXPECT_EQ(a.initial, b.initial);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].name, b.events[i].name);
    EXPECT_EQ(a.events[i].kind, b.events[i].kind) << a.events[i].name;
    EXPECT_EQ(a.events[i].object, b.events[i].object) << a.events[i].name;
    if (a.events[i].kind == kb::FsmEvent::Kind::answer) {
      EXPECT_EQ(a.events[i].sensor, b.events[i].sensor);
    }
  }
  EXPECT_EQ(a.initial_event, b.initial_event);
  EXPECT_EQ(a.latch, b.latch);
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t i = 0; i < a.sensors.size(); ++i) {
    EXPECT_EQ(a.sensors[i].request, b.sensors[i].request);
    EXPECT_EQ(a.sensors[i].responses, b.sensors[i].responses);
  }
  ASSERT_EQ(a.transitions.size(), b.transitions.size());
  for (std::size_t i = 0; i < a.transitions.size(); ++i) {
    const std::string what = "transition " + std::to_string(i);
    const auto &x = a.transitions[i], &y = b.transitions[i];
    EXPECT_EQ(x.from, y.from) << what;
    EXPECT_EQ(x.event, y.event) << what;
    ASSERT_EQ(x.guards.size(), y.guards.size()) << what;
    for (std::size_t g = 0; g < x.guards.size(); ++g) {
      EXPECT_EQ(x.guards[g].sensor, y.guards[g].sensor) << what;
      EXPECT_EQ(x.guards[g].response, y.guards[g].response) << what;
    }
    expect_same_weighted(x.to, y.to, what);
    expect_same_action(x.action, y.action, what);
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

kb::Fsm builtin(std::string_view name) {
  auto fsm = kb::builtin_fsm(name);
  EXPECT_TRUE(fsm) << name;
  return fsm ? *fsm : kb::Fsm{};
}

std::uint32_t state(const kb::Fsm& fsm, std::string_view name) {
  auto s = fsm.find_state(name);
  EXPECT_TRUE(s) << name;
  return s.value_or(0);
}
std::uint32_t event(const kb::Fsm& fsm, std::string_view name) {
  auto e = fsm.find_event(name);
  EXPECT_TRUE(e) << name;
  return e.value_or(0);
}
kb::FsmObject object(const kb::Fsm& fsm, std::string_view name) {
  auto o = fsm.find_object(name);
  EXPECT_TRUE(o) << name;
  return o.value_or(0);
}
std::vector<kb::FsmObject> objects(const kb::Fsm& fsm, std::initializer_list<std::string_view> names) {
  std::vector<kb::FsmObject> out;
  for (auto n : names) out.push_back(object(fsm, n));
  return out;
}

// ---------------------------------------------------------------------------
// Reading FSM files

TEST(FsmFile, EveryFeatureReadsIntoTheExpectedMachine) {
  const std::string text = R"(name = "everything"
initial = "IDLE"
latch = true
initial_event = "FAR"

[sensors]
d_all = ["S_all", "B_all"]
l = ["l_S", "l_B"]

[[event]]
name = "PING"
message = "P"
[[event]]
name = "NEAR"
sensor = "d_all"
answer = "S_all"
[[event]]
name = "FAR"
sensor = "d_all"
answer = "B_all"

[[state]]
name = "IDLE"
led = "off"
motion = "stop"
broadcast = []
[[state]]
name = "WANDER"
led = "white"
motion = { right = 1, straight = 2, left = 1 }
[[state]]
name = "SIGNAL"
broadcast = ["Y", "X"]

[[transition]]
from = "*"
on = "NEAR"
guard = { l = "l_B" }
to = { SIGNAL = 3, WANDER = 1 }
led = "red"
[[transition]]
from = ["WANDER", "IDLE"]
on = "NEAR"
to = "WANDER"
motion = "left"
broadcast = ["P"]
[[transition]]
from = "SIGNAL"
on = "PING"
to = "IDLE"
motion = { stop = 1, straight = 1 }
)";
  const kb::Fsm f = fsm_of(text);

  kb::Fsm want;
  want.name = "everything";
  // objects in the order the reader meets them: sensors, events, states, transitions
  want.objects = {"d_all", "S_all", "B_all", "l", "l_S", "l_B", "P", "Y", "X"};
  want.sensors = {{0, {1, 2}, {}}, {3, {4, 5}, {}}};
  want.events = {{"PING", kb::FsmEvent::Kind::message, 6, 0, {}},
                 {"NEAR", kb::FsmEvent::Kind::answer, 1, 0, {}},
                 {"FAR", kb::FsmEvent::Kind::answer, 2, 0, {}}};
  want.initial = 0;
  want.initial_event = 2;
  want.latch = true;
  kb::FsmState idle{
      "IDLE", {Colour::off, {{static_cast<std::uint32_t>(Motion::stop), 1}}, std::vector<kb::FsmObject>{}}, {}};
  // weighted choices are sorted by value: straight (1), left (2), right (3)
  kb::FsmState wander{"WANDER",
                      {Colour::white,
                       {{static_cast<std::uint32_t>(Motion::straight), 2},
                        {static_cast<std::uint32_t>(Motion::left), 1},
                        {static_cast<std::uint32_t>(Motion::right), 1}},
                       std::nullopt},
                      {}};
  kb::FsmState signal{"SIGNAL", {std::nullopt, {}, std::vector<kb::FsmObject>{7, 8}}, {}};
  want.states = {idle, wander, signal};
  kb::FsmTransition t0;
  t0.from = {0, 1, 2};
  t0.event = 1;
  t0.guards = {{1, 5}};
  t0.to = {{1, 1}, {2, 3}};  // sorted by state index
  t0.action.led = Colour::red;
  kb::FsmTransition t1;
  t1.from = {0, 1};  // sorted
  t1.event = 1;
  t1.to = {{1, 1}};
  t1.action.motion = {{static_cast<std::uint32_t>(Motion::left), 1}};
  t1.action.broadcast = std::vector<kb::FsmObject>{6};
  kb::FsmTransition t2;
  t2.from = {2};
  t2.event = 0;
  t2.to = {{0, 1}};
  t2.action.motion = {{static_cast<std::uint32_t>(Motion::stop), 1}, {static_cast<std::uint32_t>(Motion::straight), 1}};
  want.transitions = {t0, t1, t2};
  expect_same_machine(f, want);

  // locations: a state and an event at their names, a transition at its header
  EXPECT_EQ(f.states[1].where.begin.line, 28u);
  EXPECT_EQ(f.states[1].where.begin.column, 8u);
  EXPECT_EQ(f.states[1].where.length, 8u);  // "WANDER" with its quotes
  EXPECT_EQ(f.events[2].where.begin.line, 18u);
  EXPECT_EQ(f.transitions[2].where.begin.line, 47u);
  EXPECT_EQ(f.sensors[1].where.begin.line, 8u);

  EXPECT_EQ(f.receivable(), (std::vector<kb::FsmObject>{6}));
  EXPECT_EQ(f.sendable(), (std::vector<kb::FsmObject>{6, 7, 8}));
  EXPECT_EQ(f.find_object("X"), 8u);
  EXPECT_EQ(f.find_object("Z"), std::nullopt);
  EXPECT_EQ(f.find_state("SIGNAL"), 2u);
  EXPECT_EQ(f.find_state("signal"), std::nullopt);
  EXPECT_EQ(f.find_event("FAR"), 2u);
  EXPECT_EQ(kb::initial_status(f), (kb::FsmStatus{0, 2}));
}

TEST(FsmFile, DefaultsAndLatchOff) {
  const kb::Fsm f = fsm_of("initial = \"A\"\nlatch = false\n[[state]]\nname = \"A\"\n");
  EXPECT_EQ(f.name, "test.toml");  // no name: the file's
  EXPECT_FALSE(f.latch);
  EXPECT_EQ(f.initial_event, std::nullopt);
  ASSERT_EQ(f.states.size(), 1u);
  EXPECT_EQ(f.states[0].action.led, std::nullopt);
  EXPECT_TRUE(f.states[0].action.motion.empty());
  EXPECT_EQ(f.states[0].action.broadcast, std::nullopt);
  EXPECT_TRUE(f.latch == false && f.transitions.empty() && f.events.empty());
  EXPECT_TRUE(fsm_of("initial = \"A\"\n[[state]]\nname = \"A\"\n").latch);  // on by default
}

struct BadCase {
  const char* text;
  const char* code;
  std::uint32_t line, column;
  const char* says;
};

// One state A (lines 1-3), for cases that need a valid machine around them.
#define BASE "initial = \"A\"\n[[state]]\nname = \"A\"\n"
// A sensor d (lines 2-3), an event E on a message M (lines 4-6) and a
// state A (lines 7-8), whose table is open at the end.
#define BASE_E                                                                                            \
  "initial = \"A\"\n[sensors]\nd = [\"S\", \"B\"]\n[[event]]\nname = \"E\"\nmessage = \"M\"\n[[state]]\n" \
  "name = \"A\"\n"

TEST(FsmFile, BadFilesGiveLocatedErrors) {
  const BadCase cases[] = {
      // the TOML itself
      {"initial = \n", "fsm-syntax", 1, 11, ""},
      {BASE "[[state]\n", "fsm-syntax", 4, 0, ""},
      // the top level
      {"intial = \"A\"\n" BASE, "fsm-key", 1, 1, "did you mean 'initial'?"},
      {"states = 3\n" BASE, "fsm-key", 1, 1, "did you mean 'state'?"},
      {"colour = 3\n" BASE, "fsm-key", 1, 1, "unknown key 'colour' in an FSM file (it has name, initial"},
      {"initial = \"A\"\n", "fsm-missing", 1, 1, "no states"},
      {"[[state]]\nname = \"A\"\n", "fsm-missing", 1, 1, "no 'initial' state"},
      {"initial = \"B\"\n[[state]]\nname = \"A\"\n", "fsm-unknown-state", 1, 11, "no state 'B'"},
      {"initial = \"INTI\"\n[[state]]\nname = \"INIT\"\n", "fsm-unknown-state", 1, 11, "did you mean 'INIT'?"},
      {"latch = \"yes\"\n" BASE, "fsm-value", 1, 9, "'latch' must be true"},
      {"name = 5\n" BASE, "fsm-value", 1, 8, "'name' must be a non-empty string"},
      {"initial_event = \"NOPE\"\n" BASE, "fsm-unknown-event", 1, 17, "no event 'NOPE'"},
      {"initial = \"A\"\nstate = 3\n", "fsm-value", 2, 9, "array of tables: write each as [[state]]"},
      // states
      {BASE "[[state]]\nname = \"A\"\n", "fsm-duplicate", 5, 8, "state 'A' is defined twice"},
      {BASE "[[state]]\nled = \"red\"\n", "fsm-missing", 4, 1, "needs a name"},
      {BASE "[[state]]\nname = \"*\"\n", "fsm-value", 5, 8, "'*' cannot name a state"},
      {BASE "[[state]]\nname = \"B C\"\n", "fsm-value", 5, 8, "has a blank"},
      {BASE "led = \"pink\"\n", "fsm-value", 4, 7, "'led' is one of off, red, green, blue, white, not \"pink\""},
      {BASE "led = 1\n", "fsm-value", 4, 7, "'led' must be a string"},
      {BASE "motion = \"fly\"\n", "fsm-value", 4, 10, "'motion' is one of stop, straight, left, right"},
      {BASE "motion = 2\n", "fsm-value", 4, 10, "a random choice"},
      {BASE "motion = { stop = 1, fly = 1 }\n", "fsm-value", 4, 22, "'fly' is not a motion"},
      {BASE "motion = {}\n", "fsm-value", 4, 10, "at least one choice"},
      {BASE "moton = \"stop\"\n", "fsm-key", 4, 1, "did you mean 'motion'?"},
      {BASE "broadcast = \"R\"\n", "fsm-value", 4, 13, "'broadcast' must be an array"},
      {BASE "broadcast = [\"R\", \"R\"]\n", "fsm-duplicate", 4, 19, "'R' is twice in 'broadcast'"},
      {BASE "broadcast = [\"\"]\n", "fsm-value", 4, 14, "non-empty string"},
      // weights
      {BASE "motion = { stop = 0 }\n", "fsm-weight", 4, 19, "positive integer"},
      {BASE "motion = { stop = -1 }\n", "fsm-weight", 4, 19, "positive integer"},
      {BASE "motion = { stop = 1.5 }\n", "fsm-weight", 4, 19, "positive integer"},
      {BASE "motion = { stop = 4294967296 }\n", "fsm-weight", 4, 19, "at most 4294967295"},
      {BASE "motion = { stop = 4294967295, left = 1 }\n", "fsm-weight", 4, 10, "add up to 4294967296"},
      {BASE "[[state]]\nname = \"B\"\n[[event]]\nname = \"E\"\nmessage = \"M\"\n"
            "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = { A = 1, B = 0 }\n",
       "fsm-weight", 12, 19, "the weight of 'B'"},
      // a common total of 2 x 65537 x 65539: past 32 bits
      {BASE
       "motion = { stop = 1, left = 65536 }\n[[state]]\nname = \"B\"\nmotion = { stop = 1, left = 65538 }\n"
       "[[event]]\nname = \"E\"\nmessage = \"M\"\n[[transition]]\nfrom = \"A\"\non = \"E\"\nto = { A = 1, B = 1 }\n",
       "fsm-weight", 14, 6, "does not fit in 32 bits"},
      // sensors
      {"sensors = 3\n" BASE, "fsm-value", 1, 11, "'sensors' must be a table"},
      {BASE "[sensors]\nd = []\n", "fsm-value", 5, 5, "non-empty array"},
      {BASE "[sensors]\nd = [\"S\", \"S\"]\n", "fsm-duplicate", 5, 11, "'S' is twice among the answers of 'd'"},
      // events
      {BASE "[[event]]\nmessage = \"M\"\n", "fsm-missing", 4, 1, "needs a name"},
      {BASE "[[event]]\nname = \"E\"\n", "fsm-missing", 4, 1, "needs message = OBJECT"},
      {BASE_E "[[event]]\nname = \"F\"\nmessage = \"N\"\nsensor = \"d\"\n", "fsm-value", 12, 10, "not both"},
      {BASE "[[event]]\nname = \"E\"\nsensor = \"d\"\nanswer = \"S\"\n", "fsm-unknown-sensor", 6, 10,
       "no sensor 'd': declare it under [sensors]"},
      {BASE_E "[[event]]\nname = \"F\"\nsensor = \"d\"\nanswer = \"X\"\n", "fsm-answer", 12, 10,
       "sensor 'd' does not answer 'X' (it answers S, B)"},
      {BASE_E "[[event]]\nname = \"F\"\nsensor = \"d\"\n", "fsm-missing", 11, 10, "needs both 'sensor'"},
      {BASE_E "[[event]]\nname = \"E\"\nmessage = \"N\"\n", "fsm-duplicate", 10, 8, "event 'E' is defined twice"},
      {BASE_E "[[event]]\nname = \"F\"\nmessage = \"M\"\n", "fsm-duplicate", 11, 11,
       "a message carrying 'M' already raises event 'E'"},
      {BASE_E "[[event]]\nname = \"F\"\nsensor = \"d\"\nanswer = \"S\"\n[[event]]\nname = \"G\"\nsensor = \"d\"\n"
              "answer = \"S\"\n",
       "fsm-duplicate", 16, 10, "answer 'S' of 'd' already raises event 'F'"},
      {BASE_E "[[event]]\nname = \"F\"\nmesage = \"N\"\n", "fsm-key", 11, 1, "did you mean 'message'?"},
      // transitions
      {BASE_E "[[transition]]\nfrom = [\"A\", \"Q\"]\non = \"E\"\nto = \"A\"\n", "fsm-unknown-state", 10, 14,
       "no state 'Q'"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"EE\"\nto = \"A\"\n", "fsm-unknown-event", 11, 6,
       "no event 'EE': did you mean 'E'?"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"Q\"\n", "fsm-unknown-state", 12, 6, "no state 'Q'"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = { A = 1, Q = 2 }\n", "fsm-unknown-state", 12, 15,
       "no state 'Q'"},
      {BASE_E "[[transition]]\nfrom = \"A\"\nto = \"A\"\n", "fsm-missing", 9, 1, "needs 'on'"},
      {BASE_E "[[transition]]\non = \"E\"\nto = \"A\"\n", "fsm-missing", 9, 1, "needs 'from'"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\n", "fsm-missing", 9, 1, "needs 'to'"},
      {BASE_E "[[transition]]\nfrom = [\"A\", \"*\"]\non = \"E\"\nto = \"A\"\n", "fsm-value", 10, 14,
       "write from = \"*\" on its own"},
      {BASE_E "[[transition]]\nfrom = [\"A\", \"A\"]\non = \"E\"\nto = \"A\"\n", "fsm-duplicate", 10, 14,
       "state 'A' is twice in 'from'"},
      {BASE_E "[[transition]]\nfrom = []\non = \"E\"\nto = \"A\"\n", "fsm-value", 10, 8, "non-empty array of states"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = [\"A\"]\n", "fsm-value", 12, 6,
       "random choice of states"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\nguard = { q = \"S\" }\n", "fsm-unknown-sensor", 13,
       11, "no sensor 'q' under [sensors]"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\nguard = { d = \"X\" }\n", "fsm-answer", 13, 15,
       "sensor 'd' does not answer 'X'"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\nguard = {}\n", "fsm-value", 13, 9,
       "a table of sensor answers"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\nguards = { d = \"S\" }\n", "fsm-key", 13, 1,
       "did you mean 'guard'?"},
      {BASE_E "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\nled = \"violet\"\n", "fsm-value", 13, 7,
       "'led' is one of"},
  };
  std::size_t checked = 0;
  for (const auto& c : cases) {
    Diagnostics d;
    const SourceFile file("bad.toml", c.text);
    EXPECT_FALSE(kb::parse_fsm(file, d)) << c.text;
    ASSERT_GE(d.error_count(), 1u) << c.text;
    const auto& e = *std::find_if(d.all().begin(), d.all().end(),
                                  [](const xpmc::model::Diagnostic& x) { return x.severity == Severity::error; });
    EXPECT_EQ(e.code, c.code) << c.text << xpmc::model::render(d, file);
    EXPECT_EQ(e.range.begin.line, c.line) << c.text << xpmc::model::render(d, file);
    if (c.column != 0) {
      EXPECT_EQ(e.range.begin.column, c.column) << c.text << xpmc::model::render(d, file);
    }
    EXPECT_NE(e.message.find(c.says), std::string::npos) << e.message;
    // the rendering names the file, line and column
    EXPECT_NE(xpmc::model::render(e, file).find("bad.toml:" + std::to_string(c.line) + ":"), std::string::npos);
    ++checked;
  }
  EXPECT_GE(checked, 30u);
}

TEST(FsmFile, SeveralErrorsInOneRunComeInFileOrder) {
  const std::string text = R"(initial = "A"
[[state]]
name = "A"
led = "pink"
[[state]]
name = "B"
motion = { stop = 0 }
[[transition]]
from = "A"
on = "NOPE"
to = "C"
)";
  Diagnostics d;
  const SourceFile file("many.toml", text);
  EXPECT_FALSE(kb::parse_fsm(file, d));
  ASSERT_EQ(d.all().size(), 4u) << xpmc::model::render(d, file);
  const std::pair<const char*, std::uint32_t> want[] = {
      {"fsm-value", 4}, {"fsm-weight", 7}, {"fsm-unknown-event", 10}, {"fsm-unknown-state", 11}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(d.all()[i].code, want[i].first);
    EXPECT_EQ(d.all()[i].range.begin.line, want[i].second);
  }
}

TEST(FsmFile, NoInputCrashesTheReader) {
  // Every prefix of a full file, and the file without each of its lines:
  // each either reads or gives errors, never a crash or an error without
  // a place.
  const std::string text(*kb::builtin_fsm_text("dispersion"));
  std::vector<std::string> inputs;
  for (std::size_t n = 0; n <= text.size(); n += 7) inputs.push_back(text.substr(0, n));
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  for (std::size_t skip = 0; skip < lines.size(); ++skip) {
    std::string t;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (i != skip) t += lines[i] + "\n";
    }
    inputs.push_back(t);
  }
  std::size_t read = 0, refused = 0;
  for (const auto& t : inputs) {
    Diagnostics d;
    const SourceFile file("cut.toml", t);
    const auto fsm = kb::parse_fsm(file, d);
    EXPECT_EQ(fsm.has_value(), !d.has_errors()) << t;
    for (const auto& e : d.all()) EXPECT_GE(e.range.begin.line, 1u) << t;
    if (fsm) {
      ++read;
      // a machine that reads can run a tick from every state
      for (std::uint32_t s = 0; s < fsm->states.size(); ++s) {
        EXPECT_FALSE(kb::react(*fsm, {s, std::nullopt}, {}, {}).empty());
      }
    } else {
      ++refused;
    }
  }
  EXPECT_GT(read, 0u);
  EXPECT_GT(refused, 0u);
}

// ---------------------------------------------------------------------------
// Warnings

std::vector<xpmc::model::Diagnostic> warnings_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("warn.toml", text);
  EXPECT_TRUE(kb::parse_fsm(file, d)) << xpmc::model::render(d, file);
  EXPECT_EQ(d.error_count(), 0u);
  return d.all();
}

TEST(FsmFile, ATransitionThatNeverFiresIsAWarningAtItsState) {
  const auto w = warnings_of(BASE_E R"([[state]]
name = "B"
[[transition]]
from = ["A", "B"]
on = "E"
to = "B"
[[transition]]
from = ["B", "A"]
on = "E"
guard = { d = "S" }
to = "A"
)");
  // lines 9-10 state B; the second transition (line 15) never fires, from A (col 18) nor from B (col 9)
  ASSERT_EQ(w.size(), 2u);
  for (const auto& d : w) {
    EXPECT_EQ(d.severity, Severity::warning);
    EXPECT_EQ(d.code, "fsm-unreachable-transition");
    EXPECT_EQ(d.range.begin.line, 16u);
    EXPECT_NE(d.message.find("the transition at line 11"), std::string::npos) << d.message;
    ASSERT_EQ(d.notes.size(), 1u);
    EXPECT_EQ(d.notes[0].range.begin.line, 11u);
  }
  EXPECT_EQ(w[0].range.begin.column, 9u);
  EXPECT_NE(w[0].message.find("never fires from 'B'"), std::string::npos);
  EXPECT_EQ(w[1].range.begin.column, 14u);
  EXPECT_NE(w[1].message.find("never fires from 'A'"), std::string::npos);
}

TEST(FsmFile, AGuardedEarlierTransitionShadowsOnlyWhenItsGuardsAreAmongTheLaterOnes) {
  // earlier guarded on d = S, later unguarded: the later fires when d = B
  EXPECT_TRUE(warnings_of(BASE_E R"([[transition]]
from = "A"
on = "E"
guard = { d = "S" }
to = "A"
[[transition]]
from = "A"
on = "E"
to = "A"
)")
                  .empty());
  // the same guard twice: the second never fires
  const auto w = warnings_of(BASE_E R"([[transition]]
from = "A"
on = "E"
guard = { d = "S" }
to = "A"
[[transition]]
from = "A"
on = "E"
guard = { d = "S" }
to = "A"
)");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, "fsm-unreachable-transition");
  EXPECT_EQ(w[0].range.begin.line, 15u);
  EXPECT_NE(w[0].message.find("with fewer guards"), std::string::npos);
}

TEST(FsmFile, AStarTransitionIsReportedOnlyWhenNoStateIsLeftToIt) {
  // a default after a specific one: fine
  EXPECT_TRUE(warnings_of(BASE_E R"([[state]]
name = "B"
[[transition]]
from = "A"
on = "E"
to = "B"
[[transition]]
from = "*"
on = "E"
to = "A"
)")
                  .empty());
  const auto w = warnings_of(BASE_E R"([[transition]]
from = "*"
on = "E"
to = "A"
[[transition]]
from = "*"
on = "E"
to = "A"
)");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, "fsm-unreachable-transition");
  EXPECT_EQ(w[0].range.begin.line, 14u);
  EXPECT_EQ(w[0].range.begin.column, 8u);
}

TEST(FsmFile, AStateNoChainOfTransitionsReachesIsAWarning) {
  // C and D only lead to each other: neither is reached from A; B is
  const auto w = warnings_of(BASE_E R"([[state]]
name = "B"
[[state]]
name = "C"
[[state]]
name = "D"
[[transition]]
from = "A"
on = "E"
to = "B"
[[transition]]
from = "C"
on = "E"
to = "D"
[[transition]]
from = "D"
on = "E"
to = { C = 1, B = 1 }
)");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].code, "fsm-unreachable-state");
  EXPECT_EQ(w[0].range.begin.line, 12u);
  EXPECT_NE(w[0].message.find("state 'C' is never entered"), std::string::npos);
  EXPECT_EQ(w[1].range.begin.line, 14u);
  EXPECT_NE(w[1].message.find("'D'"), std::string::npos);

  // a transition that never fires does not make its target reachable
  const auto lost = warnings_of(BASE_E R"([[state]]
name = "LOST"
[[transition]]
from = "A"
on = "E"
to = "A"
[[transition]]
from = ["A"]
on = "E"
to = "LOST"
)");
  ASSERT_EQ(lost.size(), 2u);
  EXPECT_EQ(lost[0].code, "fsm-unreachable-state");
  EXPECT_EQ(lost[0].range.begin.line, 10u);
  EXPECT_EQ(lost[1].code, "fsm-unreachable-transition");
}

TEST(FsmFile, AnInitialEventWithoutLatchIsAWarning) {
  const auto w = warnings_of("latch = false\ninitial_event = \"E\"\n" BASE_E
                             "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"A\"\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, "fsm-unused-initial-event");
  EXPECT_EQ(w[0].range.begin.line, 2u);
}

// ---------------------------------------------------------------------------
// The built-ins

TEST(FsmBuiltin, NamesAndTexts) {
  EXPECT_EQ(kb::builtin_fsm_names(), (std::vector<std::string_view>{"segregation", "dispersion"}));
  for (auto name : kb::builtin_fsm_names()) {
    const auto text = kb::builtin_fsm_text(name);
    ASSERT_TRUE(text) << name;
    Diagnostics d;
    const SourceFile file("builtin.toml", std::string(*text));
    const auto fsm = kb::parse_fsm(file, d);
    ASSERT_TRUE(fsm) << xpmc::model::render(d, file);
    EXPECT_TRUE(d.all().empty()) << xpmc::model::render(d, file);  // not even a warning
    EXPECT_EQ(fsm->name, name);
    expect_same_machine(*fsm, builtin(name));
  }
  EXPECT_EQ(kb::builtin_fsm("flocking"), std::nullopt);
  EXPECT_EQ(kb::builtin_fsm_text("flocking"), std::nullopt);
}

TEST(FsmBuiltin, TheExampleFilesAreTheBuiltins) {
  for (auto name : kb::builtin_fsm_names()) {
    const std::string path = std::string(XPMC_SOURCE_DIR) + "/examples/fsm/" + std::string(name) + ".toml";
    const SourceFile file(path, read_text(path));
    Diagnostics d;
    const auto fsm = kb::parse_fsm(file, d);
    ASSERT_TRUE(fsm) << xpmc::model::render(d, file);
    EXPECT_TRUE(d.all().empty()) << xpmc::model::render(d, file);
    expect_same_machine(*fsm, builtin(name));
  }
}

TEST(FsmBuiltin, SegregationIsSection8) {
  const kb::Fsm f = builtin("segregation");
  EXPECT_EQ(f.objects, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_TRUE(f.latch);
  EXPECT_EQ(f.initial_event, std::nullopt);
  EXPECT_TRUE(f.sensors.empty());
  EXPECT_EQ(f.states[f.initial].name, "INIT");
  std::vector<std::string> names;
  for (const auto& s : f.states) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"INIT", "RED_STOP", "GREEN_STOP", "BLUE_STOP", "WHITE_MOVE_RAND"}));
  const auto& init = f.states[state(f, "INIT")].action;
  EXPECT_EQ(init.led, Colour::off);
  ASSERT_EQ(init.motion.size(), 1u);
  EXPECT_EQ(init.motion[0].value, static_cast<std::uint32_t>(Motion::stop));
  EXPECT_EQ(init.broadcast, std::vector<kb::FsmObject>{});  // sends nothing
  const std::pair<const char*, Colour> stops[] = {
      {"RED_STOP", Colour::red}, {"GREEN_STOP", Colour::green}, {"BLUE_STOP", Colour::blue}};
  const char* objs[] = {"R", "G", "B"};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& a = f.states[state(f, stops[i].first)].action;
    EXPECT_EQ(a.led, stops[i].second);
    ASSERT_EQ(a.motion.size(), 1u);
    EXPECT_EQ(a.motion[0].value, static_cast<std::uint32_t>(Motion::stop));
    EXPECT_EQ(a.broadcast, objects(f, {objs[i]}));
  }
  const auto& white = f.states[state(f, "WHITE_MOVE_RAND")].action;
  EXPECT_EQ(white.led, Colour::white);
  EXPECT_EQ(white.broadcast, std::nullopt);  // keeps the old colour
  ASSERT_EQ(white.motion.size(), 3u);
  EXPECT_EQ(white.motion[0].value, static_cast<std::uint32_t>(Motion::straight));
  EXPECT_EQ(white.motion[0].weight, 2u);
  EXPECT_EQ(white.motion[1].weight, 1u);
  EXPECT_EQ(white.motion[2].weight, 1u);
  EXPECT_EQ(f.receivable(), objects(f, {"R", "G", "B"}));
  EXPECT_EQ(f.sendable(), objects(f, {"R", "G", "B"}));
  for (const auto& e : f.events) EXPECT_EQ(e.kind, kb::FsmEvent::Kind::message);
  EXPECT_EQ(f.events[event(f, "RECV_RED")].object, object(f, "R"));
  EXPECT_EQ(f.events[event(f, "RECV_GREEN")].object, object(f, "G"));
  EXPECT_EQ(f.events[event(f, "RECV_BLUE")].object, object(f, "B"));
}

TEST(FsmBuiltin, DispersionAsksTheProfilesDistanceSensor) {
  const kb::Fsm f = builtin("dispersion");
  ASSERT_EQ(f.sensors.size(), 1u);
  EXPECT_EQ(f.objects[f.sensors[0].request], "d_all");
  EXPECT_EQ(f.sensors[0].responses, objects(f, {"S_all", "B_all"}));
  EXPECT_EQ(f.initial_event, event(f, "ALL_NEIGHBORS_DISTANT"));
  EXPECT_TRUE(f.receivable().empty());
  EXPECT_TRUE(f.sendable().empty());
}

// ---------------------------------------------------------------------------
// One tick: the segregation FSM against semantics.md section 8

struct Outcome {
  std::string state;
  std::optional<Colour> led;
  std::optional<Motion> motion;
  std::optional<std::vector<std::string>> broadcast;
  std::uint32_t weight, total;
};

std::vector<Outcome> outcomes_of(const kb::Fsm& f, const std::vector<kb::FsmReaction>& rs) {
  std::vector<Outcome> out;
  for (const auto& r : rs) {
    Outcome o{f.states[r.next.state].name, r.led, r.motion, std::nullopt, r.weight, r.total};
    if (r.broadcast) {
      o.broadcast.emplace();
      for (auto x : *r.broadcast) o.broadcast->push_back(f.objects[x]);
    }
    out.push_back(o);
  }
  return out;
}

kb::FsmStatus at(const kb::Fsm& f, std::string_view s, std::optional<std::string_view> e = std::nullopt) {
  return {state(f, s), e ? std::optional(event(f, *e)) : std::nullopt};
}

TEST(FsmReact, SegregationInitOnRedStopsRed) {
  const kb::Fsm f = builtin("segregation");
  const auto rs = kb::react(f, at(f, "INIT"), objects(f, {"R"}), {});
  ASSERT_EQ(rs.size(), 1u);
  const auto& r = rs[0];
  EXPECT_EQ(r.next, at(f, "RED_STOP", "RECV_RED"));
  EXPECT_EQ(r.transition, 0u);
  EXPECT_EQ(r.last_message, object(f, "R"));
  EXPECT_EQ(r.led, Colour::red);
  EXPECT_EQ(r.motion, Motion::stop);
  EXPECT_EQ(r.broadcast, objects(f, {"R"}));
  EXPECT_EQ(r.weight, 1u);
  EXPECT_EQ(r.total, 1u);
}

TEST(FsmReact, SegregationGreenOnRedMovesWhiteForOneTickThenStopsRed) {
  const kb::Fsm f = builtin("segregation");
  const auto rs = kb::react(f, at(f, "GREEN_STOP", "RECV_GREEN"), objects(f, {"R"}), {});
  ASSERT_EQ(rs.size(), 3u);
  const std::pair<Motion, std::uint32_t> want[] = {{Motion::straight, 2}, {Motion::left, 1}, {Motion::right, 1}};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(rs[i].next, at(f, "WHITE_MOVE_RAND", "RECV_RED"));
    EXPECT_EQ(rs[i].transition, 1u);
    EXPECT_EQ(rs[i].last_message, object(f, "R"));
    EXPECT_EQ(rs[i].led, Colour::white);
    EXPECT_EQ(rs[i].motion, want[i].first);
    EXPECT_EQ(rs[i].weight, want[i].second);
    EXPECT_EQ(rs[i].total, 4u);
    EXPECT_EQ(rs[i].broadcast, std::nullopt);  // still G: the robot keeps broadcasting its old colour
  }
  // The next tick, nothing arrives: the latched RECV_RED fires again from
  // WHITE_MOVE_RAND, so the robot was white for one tick only (the quirk).
  const auto next = kb::react(f, rs[0].next, {}, {});
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].next, at(f, "RED_STOP", "RECV_RED"));
  EXPECT_EQ(next[0].last_message, std::nullopt);
  EXPECT_EQ(next[0].led, Colour::red);
  EXPECT_EQ(next[0].motion, Motion::stop);
  EXPECT_EQ(next[0].broadcast, objects(f, {"R"}));
  // and then it stays red: the same event re-enters RED_STOP, with the same outputs
  const auto again = kb::react(f, next[0].next, {}, {});
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].next, next[0].next);
  EXPECT_EQ(again[0].led, Colour::red);
}

TEST(FsmReact, SegregationEveryStateOnEveryColourIsSection8) {
  // Written out by hand from semantics.md section 8: on RECV_c, c_STOP,
  // WHITE_MOVE_RAND and INIT go to c_STOP; the other two STOPs move.
  const kb::Fsm f = builtin("segregation");
  struct Row {
    const char* from;
    const char* colour;  // the message object
    const char* to;
  };
  const Row rows[] = {
      {"INIT", "R", "RED_STOP"},
      {"INIT", "G", "GREEN_STOP"},
      {"INIT", "B", "BLUE_STOP"},
      {"RED_STOP", "R", "RED_STOP"},
      {"RED_STOP", "G", "WHITE_MOVE_RAND"},
      {"RED_STOP", "B", "WHITE_MOVE_RAND"},
      {"GREEN_STOP", "R", "WHITE_MOVE_RAND"},
      {"GREEN_STOP", "G", "GREEN_STOP"},
      {"GREEN_STOP", "B", "WHITE_MOVE_RAND"},
      {"BLUE_STOP", "R", "WHITE_MOVE_RAND"},
      {"BLUE_STOP", "G", "WHITE_MOVE_RAND"},
      {"BLUE_STOP", "B", "BLUE_STOP"},
      {"WHITE_MOVE_RAND", "R", "RED_STOP"},
      {"WHITE_MOVE_RAND", "G", "GREEN_STOP"},
      {"WHITE_MOVE_RAND", "B", "BLUE_STOP"},
  };
  for (const Row& row : rows) {
    const auto rs = outcomes_of(f, kb::react(f, at(f, row.from), objects(f, {row.colour}), {}));
    const std::string what = std::string(row.from) + " + " + row.colour;
    ASSERT_FALSE(rs.empty()) << what;
    for (const auto& o : rs) EXPECT_EQ(o.state, row.to) << what;
    if (std::string_view(row.to) == "WHITE_MOVE_RAND") {
      ASSERT_EQ(rs.size(), 3u) << what;
      EXPECT_EQ(rs[0].broadcast, std::nullopt) << what;
    } else {
      ASSERT_EQ(rs.size(), 1u) << what;
      EXPECT_EQ(rs[0].broadcast, (std::vector<std::string>{row.colour})) << what;
      EXPECT_EQ(rs[0].motion, Motion::stop) << what;
    }
  }
}

TEST(FsmReact, SegregationTwoColoursInOneTickEitherMayBeLast) {
  const kb::Fsm f = builtin("segregation");
  // the order of `received` does not matter
  for (const auto& received : {objects(f, {"R", "G"}), objects(f, {"G", "R"}), objects(f, {"G", "R", "G"})}) {
    const auto rs = kb::react(f, at(f, "INIT"), received, {});
    ASSERT_EQ(rs.size(), 2u);
    EXPECT_EQ(rs[0].last_message, object(f, "R"));
    EXPECT_EQ(rs[0].next, at(f, "RED_STOP", "RECV_RED"));
    EXPECT_EQ(rs[0].led, Colour::red);
    EXPECT_EQ(rs[1].last_message, object(f, "G"));
    EXPECT_EQ(rs[1].next, at(f, "GREEN_STOP", "RECV_GREEN"));
    EXPECT_EQ(rs[1].led, Colour::green);
    for (const auto& r : rs) {
      EXPECT_EQ(r.weight, 1u);  // unknown, not random: each carries its own weights
      EXPECT_EQ(r.total, 1u);
    }
  }
  // the same colour twice is one message event
  EXPECT_EQ(kb::react(f, at(f, "INIT"), objects(f, {"B", "B"}), {}).size(), 1u);
}

TEST(FsmReact, SegregationWithoutAnEventNothingChanges) {
  const kb::Fsm f = builtin("segregation");
  const auto rs = kb::react(f, kb::initial_status(f), {}, {});
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].next, at(f, "INIT"));
  EXPECT_EQ(rs[0].transition, std::nullopt);
  EXPECT_EQ(rs[0].last_message, std::nullopt);
  EXPECT_EQ(rs[0].led, std::nullopt);
  EXPECT_EQ(rs[0].motion, std::nullopt);
  EXPECT_EQ(rs[0].broadcast, std::nullopt);
}

// ---------------------------------------------------------------------------
// One tick: the dispersion FSM against the paper's firmware

TEST(FsmReact, DispersionNearMovesAtRandomFarStopsWhite) {
  const kb::Fsm f = builtin("dispersion");
  const auto near = object(f, "S_all"), far = object(f, "B_all");
  for (const auto& from : {"INIT", "GREEN_STRAIGHT", "WHITE_STOP"}) {
    const std::vector<kb::FsmObject> answers{near};
    const auto rs = outcomes_of(f, kb::react(f, at(f, from), {}, answers));
    ASSERT_EQ(rs.size(), 3u) << from;
    const struct {
      const char* state;
      Colour led;
      Motion motion;
      std::uint32_t weight;
    } want[] = {{"GREEN_STRAIGHT", Colour::green, Motion::straight, 2},
                {"RED_LEFT", Colour::red, Motion::left, 1},
                {"BLUE_RIGHT", Colour::blue, Motion::right, 1}};
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(rs[i].state, want[i].state) << from;
      EXPECT_EQ(rs[i].led, want[i].led) << from;
      EXPECT_EQ(rs[i].motion, want[i].motion) << from;
      EXPECT_EQ(rs[i].weight, want[i].weight) << from;
      EXPECT_EQ(rs[i].total, 4u) << from;
      EXPECT_EQ(rs[i].broadcast, std::nullopt) << from;
    }
    const std::vector<kb::FsmObject> far_answers{far};
    const auto stop = kb::react(f, at(f, from), {}, far_answers);
    ASSERT_EQ(stop.size(), 1u);
    EXPECT_EQ(stop[0].next, at(f, "WHITE_STOP", "ALL_NEIGHBORS_DISTANT"));
    EXPECT_EQ(stop[0].led, Colour::white);
    EXPECT_EQ(stop[0].motion, Motion::stop);
  }
  // the firmware starts with "all neighbours distant": without an answer, that event fires
  const auto first = kb::react(f, kb::initial_status(f), {}, {});
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].next.state, state(f, "WHITE_STOP"));
  // a close neighbour while moving draws again: the event fires every tick
  const std::vector<kb::FsmObject> answers{near};
  const auto again = kb::react(f, at(f, "RED_LEFT", "NEIGHBOR_CLOSE"), {}, answers);
  EXPECT_EQ(again.size(), 3u);
}

// ---------------------------------------------------------------------------
// One tick: small machines

TEST(FsmReact, ASensorEventReplacesTheMessagesOnes) {
  const kb::Fsm f = fsm_of(R"(initial = "A"
[sensors]
d = ["S", "B"]
[[event]]
name = "GOT_R"
message = "R"
[[event]]
name = "GOT_G"
message = "G"
[[event]]
name = "NEAR"
sensor = "d"
answer = "S"
[[state]]
name = "A"
[[state]]
name = "RED"
led = "red"
[[state]]
name = "GREEN"
led = "green"
[[state]]
name = "CLOSE"
led = "blue"
[[transition]]
from = "*"
on = "GOT_R"
to = "RED"
[[transition]]
from = "*"
on = "GOT_G"
to = "GREEN"
[[transition]]
from = "*"
on = "NEAR"
to = "CLOSE"
)");
  const std::vector<kb::FsmObject> near{object(f, "S")}, far{object(f, "B")};
  const auto rg = objects(f, {"R", "G"});
  // S raises NEAR, read after the messages: one outcome whatever came last
  const auto rs = kb::react(f, at(f, "A"), rg, near);
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].next, at(f, "CLOSE", "NEAR"));
  EXPECT_EQ(rs[0].last_message, object(f, "R"));
  // B raises nothing: the messages decide
  const auto two = kb::react(f, at(f, "A"), rg, far);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].next.state, state(f, "RED"));
  EXPECT_EQ(two[1].next.state, state(f, "GREEN"));
  // B raises nothing and nothing arrives: the latched event fires again
  const auto latched = kb::react(f, at(f, "CLOSE", "GOT_G"), {}, far);
  ASSERT_EQ(latched.size(), 1u);
  EXPECT_EQ(latched[0].next, at(f, "GREEN", "GOT_G"));
  EXPECT_EQ(latched[0].last_message, std::nullopt);
}

TEST(FsmReact, ObjectsThatRaiseNoEventAreIgnored) {
  const kb::Fsm f = fsm_of(BASE_E
                           "broadcast = [\"Z\"]\n[[state]]\nname = \"B\"\n"
                           "[[transition]]\nfrom = \"A\"\non = \"E\"\nto = \"B\"\n");
  // Z is an object of the machine (it broadcasts it) but raises no event
  const auto rs = kb::react(f, at(f, "A"), objects(f, {"Z", "S"}), {});
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].next, at(f, "A"));
  EXPECT_EQ(rs[0].transition, std::nullopt);
  EXPECT_EQ(rs[0].last_message, std::nullopt);
  const auto fired = kb::react(f, at(f, "A"), objects(f, {"Z", "M", "S"}), {});
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].next, at(f, "B", "E"));
  EXPECT_EQ(fired[0].last_message, object(f, "M"));
}

TEST(FsmReact, GuardsAndTheFirstTransitionThatHolds) {
  const kb::Fsm f = fsm_of(BASE_E R"([[state]]
name = "NEAR"
[[state]]
name = "ELSE"
[[transition]]
from = "*"
on = "E"
guard = { d = "S" }
to = "NEAR"
[[transition]]
from = "*"
on = "E"
to = "ELSE"
)");
  const auto m = objects(f, {"M"});
  const std::vector<kb::FsmObject> s{object(f, "S")}, b{object(f, "B")};
  EXPECT_EQ(kb::react(f, at(f, "A"), m, s).at(0).next.state, state(f, "NEAR"));
  EXPECT_EQ(kb::react(f, at(f, "A"), m, s).at(0).transition, 0u);
  EXPECT_EQ(kb::react(f, at(f, "A"), m, b).at(0).next.state, state(f, "ELSE"));
  EXPECT_EQ(kb::react(f, at(f, "A"), m, b).at(0).transition, 1u);
  // no answer: the guard does not hold
  EXPECT_EQ(kb::react(f, at(f, "A"), m, {}).at(0).next.state, state(f, "ELSE"));
}

TEST(FsmReact, WithoutLatchATickWithoutNewEventsChangesNothing) {
  const kb::Fsm f = fsm_of("latch = false\n" BASE_E
                           "[[state]]\nname = \"B\"\n"
                           "[[transition]]\nfrom = \"*\"\non = \"E\"\nto = \"B\"\n");
  const auto rs = kb::react(f, at(f, "A"), objects(f, {"M"}), {});
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].next, at(f, "B"));  // nothing latched
  // even a status carrying an event (as if latched) fires nothing
  const auto quiet = kb::react(f, at(f, "A", "E"), {}, {});
  ASSERT_EQ(quiet.size(), 1u);
  EXPECT_EQ(quiet[0].next, at(f, "A"));
  EXPECT_EQ(quiet[0].transition, std::nullopt);
}

TEST(FsmReact, TransitionFieldsReplaceTheTargetStates) {
  const kb::Fsm f = fsm_of(BASE_E R"(led = "red"
motion = "stop"
broadcast = ["R"]
[[transition]]
from = "A"
on = "E"
to = "A"
led = "blue"
broadcast = []
)");
  const auto rs = kb::react(f, at(f, "A"), objects(f, {"M"}), {});
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].led, Colour::blue);                        // replaced
  EXPECT_EQ(rs[0].motion, Motion::stop);                     // the state's
  EXPECT_EQ(rs[0].broadcast, std::vector<kb::FsmObject>{});  // replaced: send nothing
  ASSERT_EQ(f.transitions.size(), 1u);
  const auto eff = kb::effective_action(f, f.transitions[0], 0);
  EXPECT_EQ(eff.led, Colour::blue);
  EXPECT_EQ(eff.broadcast, std::vector<kb::FsmObject>{});
}

TEST(FsmReact, WeightsAreTheProductOfTheRandomTargetAndTheRandomMotion) {
  const kb::Fsm f = fsm_of(BASE_E R"(motion = { straight = 2, left = 1, right = 1 }
[[state]]
name = "B"
motion = "stop"
[[transition]]
from = "*"
on = "E"
to = { A = 1, B = 3 }
)");
  // A: 1/4 times 2/4, 1/4, 1/4; B: 3/4 = 12/16
  const auto rs = outcomes_of(f, kb::react(f, at(f, "A"), objects(f, {"M"}), {}));
  ASSERT_EQ(rs.size(), 4u);
  EXPECT_EQ(rs[0].state, "A");
  EXPECT_EQ(rs[0].motion, Motion::straight);
  EXPECT_EQ(rs[0].weight, 2u);
  EXPECT_EQ(rs[1].motion, Motion::left);
  EXPECT_EQ(rs[1].weight, 1u);
  EXPECT_EQ(rs[2].motion, Motion::right);
  EXPECT_EQ(rs[2].weight, 1u);
  EXPECT_EQ(rs[3].state, "B");
  EXPECT_EQ(rs[3].weight, 12u);
  std::uint32_t sum = 0;
  for (const auto& o : rs) {
    EXPECT_EQ(o.total, 16u);
    sum += o.weight;
  }
  EXPECT_EQ(sum, 16u);
}

TEST(FsmReact, DifferentMotionTotalsMeetOverACommonTotal) {
  const kb::Fsm f = fsm_of(BASE_E R"(motion = { straight = 1, left = 1 }
[[state]]
name = "B"
motion = { stop = 1, left = 2 }
[[transition]]
from = "*"
on = "E"
to = { A = 1, B = 1 }
)");
  // A: 1/2 x 1/2 = 3/12 each; B: 1/2 x 1/3 = 2/12 stop, 1/2 x 2/3 = 4/12 left
  const auto rs = outcomes_of(f, kb::react(f, at(f, "A"), objects(f, {"M"}), {}));
  ASSERT_EQ(rs.size(), 4u);
  const std::uint32_t want[] = {3, 3, 2, 4};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rs[i].weight, want[i]);
    EXPECT_EQ(rs[i].total, 12u);
  }
}

TEST(FsmReact, OutcomesEqualButForTheWeightAreMerged) {
  // A machine built by hand may list the same motion twice; its outcomes
  // meet: straight 1 + 1, left 2 of 4 is straight 1/2, left 1/2.
  kb::Fsm f;
  f.objects = {"M"};
  f.states = {{"A", {Colour::white, {{1, 1}, {1, 1}, {2, 2}}, std::nullopt}, {}}};
  f.events = {{"E", kb::FsmEvent::Kind::message, 0, 0, {}}};
  kb::FsmTransition t;
  t.from = {0};
  t.event = 0;
  t.to = {{0, 1}};
  f.transitions = {t};
  const std::vector<kb::FsmObject> m{0};
  const auto rs = kb::react(f, {0, std::nullopt}, m, {});
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_EQ(rs[0].motion, Motion::straight);
  EXPECT_EQ(rs[0].weight, 1u);
  EXPECT_EQ(rs[0].total, 2u);
  EXPECT_EQ(rs[1].motion, Motion::left);
  EXPECT_EQ(rs[1].weight, 1u);
  EXPECT_EQ(rs[1].total, 2u);
  // zero weights are a programming error, reported, not a division by zero
  f.transitions[0].to[0].weight = 0;
  EXPECT_THROW(kb::react(f, {0, std::nullopt}, m, {}), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Issue 20: names resolve with a "did you mean", and large machines read in
// near-linear time

TEST(Hardening, Item3_FsmNamesSuggestTheNearestKnownOne) {
  const std::string base = "initial = \"RED\"\n[sensors]\nd_all = [\"S_all\", \"B_all\"]\n"
                           "[[state]]\nname = \"RED\"\n[[event]]\nname = \"NEAR\"\nsensor = \"d_all\"\nanswer = \"S_all\"\n";
  struct Case {
    std::string text, code, says;
  };
  const Case cases[] = {
      {base + "[[transition]]\nfrom = \"RED\"\non = \"NAER\"\nto = \"RED\"\n", "fsm-unknown-event",
       "no event 'NAER': did you mean 'NEAR'?"},
      {base + "[[transition]]\nfrom = \"RDE\"\non = \"NEAR\"\nto = \"RED\"\n", "fsm-unknown-state",
       "no state 'RDE': did you mean 'RED'?"},
      {base + "[[transition]]\nfrom = \"RED\"\non = \"NEAR\"\nto = \"RED\"\nguard = { d_al = \"S_all\" }\n",
       "fsm-unknown-sensor", "no sensor 'd_al' under [sensors]: did you mean 'd_all'?"},
      {base + "[[transition]]\nfrom = \"RED\"\non = \"NEAR\"\nto = \"RED\"\nguard = { d_all = \"s_all\" }\n",
       "fsm-answer", "sensor 'd_all' does not answer 's_all': did you mean 'S_all'?"},
  };
  for (const auto& c : cases) {
    Diagnostics d;
    const SourceFile file("names.toml", c.text);
    EXPECT_FALSE(kb::parse_fsm(file, d)) << c.text;
    ASSERT_EQ(d.error_count(), 1u) << xpmc::model::render(d, file);
    EXPECT_EQ(d.all()[0].code, c.code) << xpmc::model::render(d, file);
    EXPECT_NE(d.all()[0].message.find(c.says), std::string::npos) << d.all()[0].message;
  }
}

// How often a stop check that never stops is called while reading a ring
// of `states` states. The reader polls it once per unit of work (a table, a
// name in `from`, an earlier transition compared), so a reading four times
// as large must do about four times as much (a 70 000-state FSM took 60 s
// before: a search per name and per earlier transition). Speed itself is
// bench/load_bench.cpp's (bench/README.md).
std::uint64_t fsm_stop_calls(std::size_t states, kb::Fsm& machine, Diagnostics& d) {
  const SourceFile file("ring.toml", xpmc::workload::fsm_ring(states));
  std::uint64_t calls = 0;
  auto read = kb::parse_fsm(file, d, [&calls] {
    ++calls;
    return false;
  });
  EXPECT_TRUE(read) << xpmc::model::render(d, file);
  if (read) machine = std::move(*read);
  return calls;
}

TEST(Hardening, Item14_TheFsmReaderDoesLinearWork) {
  kb::Fsm small_machine, large_machine;
  Diagnostics small_d, large_d;
  const std::uint64_t small = fsm_stop_calls(1000, small_machine, small_d);
  const std::uint64_t large = fsm_stop_calls(4000, large_machine, large_d);
  ASSERT_GT(small, 2u);
  // linear: 4 times the work (give or take a call: the check is called every
  // 1024 polls); quadratic: 16 times
  EXPECT_LE(large, 5 * small + 2) << small << " then " << large;
  EXPECT_GE(large + 2, 3 * small) << small << " then " << large;
  // and reads what it should: every state, every transition, and the
  // warnings as before: the last transition, from "*", never fires (the
  // ring leaves every state first); every state is entered
  EXPECT_EQ(large_machine.states.size(), 4000u);
  EXPECT_EQ(large_machine.transitions.size(), 4001u);
  EXPECT_EQ(large_machine.find_state("S3999"), 3999u);
  ASSERT_EQ(large_d.all().size(), 1u);
  EXPECT_EQ(large_d.all()[0].code, "fsm-unreachable-transition");
  EXPECT_NE(large_d.all()[0].message.find("from every state"), std::string::npos) << large_d.all()[0].message;
}

TEST(Hardening, Item14_AStopCheckStopsTheFsmReader) {
  const SourceFile file("ring.toml", xpmc::workload::fsm_ring(2000));
  Diagnostics d;
  EXPECT_THROW(kb::parse_fsm(file, d, [] { return true; }), xpmc::model::Stopped);
  int calls = 0;
  EXPECT_THROW(kb::parse_fsm(file, d, [&calls] { return ++calls > 3; }), xpmc::model::Stopped);
  EXPECT_EQ(calls, 4);
}

TEST(Hardening, Item14_ShadowingIsFoundPerStateAndEventInFileOrder) {
  // the per-(event, state) index reports the same earlier transition as a
  // scan of all earlier ones did: the first, in file order, whose guards
  // are among the later one's
  const auto text = std::string(R"(initial = "A"
[sensors]
d = ["S", "B"]
l = ["L", "D"]
[[state]]
name = "A"
[[state]]
name = "B"
[[event]]
name = "E"
message = "R"
[[transition]]
from = "A"
on = "E"
guard = { d = "S", l = "L" }
to = "B"
[[transition]]
from = ["A", "B"]
on = "E"
guard = { d = "S" }
to = "A"
[[transition]]
from = "A"
on = "E"
to = "B"
[[transition]]
from = ["B", "A"]
on = "E"
guard = { d = "S", l = "D" }
to = "B"
)");
  Diagnostics d;
  const SourceFile file("shadow.toml", text);
  ASSERT_TRUE(kb::parse_fsm(file, d)) << xpmc::model::render(d, file);
  std::vector<std::string> got;
  for (const auto& x : d.all()) {
    got.push_back(std::to_string(x.range.begin.line) + " " + x.message.substr(0, x.message.find(':')) + " " +
                  std::to_string(x.notes.empty() ? 0 : x.notes[0].range.begin.line));
  }
  // the fourth transition: from B shadowed by the second (line 17), from A
  // by the second too (it comes before the third, unguarded, one)
  EXPECT_EQ(got, (std::vector<std::string>{"27 this transition never fires from 'B' 17",
                                           "27 this transition never fires from 'A' 17"}))
      << xpmc::model::render(d, file);
}

}  // namespace

namespace {

// A tick looks up the transitions from its state (Fsm::transitions_from)
// instead of scanning all of them: the same reactions as the scan, for
// every state, latched event, received object and sensor answer of the
// built-in machines.
TEST(FsmReact, TheTransitionIndexGivesWhatTheScanGives) {
  for (const auto name : kb::builtin_fsm_names()) {
    const auto indexed = kb::builtin_fsm(name);
    ASSERT_TRUE(indexed) << name;
    ASSERT_EQ(indexed->transitions_from.size(), indexed->states.size()) << name;
    kb::Fsm scanned = *indexed;
    scanned.transitions_from.clear();
    std::vector<std::optional<std::uint32_t>> events{std::nullopt};
    for (std::uint32_t e = 0; e < indexed->events.size(); ++e) events.push_back(e);
    std::vector<std::vector<kb::FsmObject>> answer_sets{{}};
    for (const auto& sensor : indexed->sensors) {
      std::vector<std::vector<kb::FsmObject>> next;
      for (const auto& partial : answer_sets) {
        for (const kb::FsmObject r : sensor.responses) {
          next.push_back(partial);
          next.back().push_back(r);
        }
      }
      answer_sets = std::move(next);
    }
    std::size_t compared = 0;
    for (std::uint32_t s = 0; s < indexed->states.size(); ++s) {
      for (const auto& latched : events) {
        for (std::uint32_t o = 0; o <= indexed->objects.size(); ++o) {
          std::vector<kb::FsmObject> received;
          if (o < indexed->objects.size()) received.push_back(o);
          for (const auto& answers : answer_sets) {
            const kb::FsmStatus now{s, latched};
            const auto a = kb::react(*indexed, now, received, answers);
            const auto b = kb::react(scanned, now, received, answers);
            ASSERT_EQ(a.size(), b.size()) << name << " state " << s;
            for (std::size_t i = 0; i < a.size(); ++i) {
              EXPECT_EQ(a[i].next, b[i].next);
              EXPECT_EQ(a[i].transition, b[i].transition);
              EXPECT_EQ(a[i].weight * b[i].total, b[i].weight * a[i].total);
            }
            ++compared;
          }
        }
      }
    }
    EXPECT_GT(compared, indexed->states.size()) << name;
  }
}

}  // namespace
