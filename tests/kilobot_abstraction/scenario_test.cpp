// Scenarios (scenario.hpp): a scenario file is read into the expected
// Scenario and every bad value is a located error; then the restrictions
// it puts on one robot's control loop (robot.hpp), on small colonies whose
// reachable states are worked out by hand: which message sets may arrive,
// which answers the input module may give, a fixed sequence of ticks and
// what follows it, a rate limit, a slow environment, and the message id
// limit of the profile. (The cross-check of these counts with the
// explorer is in tests/explorer/swarm_system_test.cpp, which links it.)
#include <algorithm>
#include <bit>
#include <map>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "workload.hpp"
#include "xpmc/kilobot_abstraction/robot.hpp"
#include "xpmc/kilobot_abstraction/scenario.hpp"

namespace {

namespace kb = xpmc::kilobot;
using xpmc::model::Diagnostics;
using xpmc::model::Mode;
using xpmc::model::SourceFile;
using xpmc::model::StepStatus;
using Words = std::vector<std::uint32_t>;

// A scenario that must parse.
kb::Scenario scenario_of(const std::string& text) {
  Diagnostics d;
  const SourceFile file("test.toml", text);
  auto s = kb::parse_scenario(file, d);
  EXPECT_TRUE(s) << xpmc::model::render(d, file);
  EXPECT_EQ(d.all().size(), 0u) << xpmc::model::render(d, file);
  return s ? *s : kb::Scenario{};
}

// ---------------------------------------------------------------------------
// Reading scenario files

TEST(Scenario, AFullOneRobotScenarioRoundTrips) {
  const std::string text = R"(name = "two colours"
messages = [[], ["R"], ["G", "R"]]
rate = { at_most = 1, per = 3 }
slow = true
delivery = "changed-only"
then = "repeat"

[answers]
d_all = ["S_all"]
d_next = ["B_all", "S_*"]

[[tick]]
messages = ["R"]
answers = { d_all = "B_all" }

[[tick]]

[[tick]]
messages = ["G", "R"]
)";
  Diagnostics d;
  const SourceFile file("two.toml", text);
  const auto s = kb::parse_scenario(file, d);
  ASSERT_TRUE(s) << xpmc::model::render(d, file);
  EXPECT_EQ(d.all().size(), 0u);

  kb::Scenario want;
  want.name = "two colours";
  want.message_sets = std::vector<std::vector<std::string>>{{}, {"R"}, {"G", "R"}};
  kb::TickSpec t1, t2, t3;
  t1.messages = {"R"};
  t1.answers = {{"d_all", "B_all"}};
  t3.messages = {"G", "R"};
  want.sequence = {t1, t2, t3};
  want.after = kb::AfterSequence::repeat;
  want.answers = {{"d_all", {"S_all"}}, {"d_next", {"B_all", "S_*"}}};
  want.rate = kb::RateLimit{1, 3};
  want.slow = true;
  want.delivery = kb::Delivery::changed_only;
  EXPECT_EQ(*s, want);
  EXPECT_FALSE(s->swarm());
  // the fields operator== leaves out: where things are in the file
  EXPECT_EQ(s->where_messages.begin.line, 2u);
  EXPECT_EQ(s->where_messages.begin.column, 12u);
  EXPECT_EQ(s->where_answers.begin.line, 8u);
  ASSERT_EQ(s->sequence.size(), 3u);
  EXPECT_EQ(s->sequence[0].where.begin.line, 12u);
  EXPECT_EQ(s->sequence[1].where.begin.line, 16u);
  EXPECT_EQ(s->sequence[2].where.begin.line, 18u);
}

TEST(Scenario, AFullSwarmScenarioRoundTrips) {
  const std::string text = R"(name = "line"
hearing = "always"
links = [[0, 1], [1, 2]]
movable_links = [[0, 2]]
delivery = "every-reception"
rate = { at_most = 2, per = 4 }

[answers]
d_all = ["B_all"]

[[robot]]
role = "leader"
sends = ["R", "G"]
led = "red"

[[robot]]
role = "follower"

[[robot]]
role = "follower"
)";
  const kb::Scenario s = scenario_of(text);
  kb::Scenario want;
  want.name = "line";
  want.hearing = kb::Hearing::always;
  want.delivery = kb::Delivery::every_reception;
  want.rate = kb::RateLimit{2, 4};
  want.answers = {{"d_all", {"B_all"}}};
  kb::SwarmRobot leader;
  leader.leader = true;
  leader.sends = {"R", "G"};
  leader.led = kb::Colour::red;
  want.robots = {leader, kb::SwarmRobot{}, kb::SwarmRobot{}};
  want.links = {kb::Link{0, 1, false, {}}, kb::Link{1, 2, false, {}}, kb::Link{0, 2, true, {}}};
  EXPECT_EQ(s, want);
  EXPECT_TRUE(s.swarm());
  EXPECT_FALSE(s.message_sets.has_value());
  ASSERT_EQ(s.robots.size(), 3u);
  EXPECT_EQ(s.robots[0].where.begin.line, 11u);
  EXPECT_EQ(s.robots[2].where.begin.line, 19u);
  ASSERT_EQ(s.links.size(), 3u);
  EXPECT_EQ(s.links[1].where.begin.line, 3u);
  EXPECT_EQ(s.links[1].where.begin.column, 18u);
  EXPECT_EQ(s.links[2].where.begin.line, 4u);
}

TEST(Scenario, AnEmptyFileLeavesEverythingFree) {
  const kb::Scenario s = scenario_of("# nothing\n");
  EXPECT_EQ(s.name, "test.toml");  // the file's name
  EXPECT_FALSE(s.message_sets);
  EXPECT_TRUE(s.sequence.empty());
  EXPECT_EQ(s.after, kb::AfterSequence::free);
  EXPECT_TRUE(s.answers.empty());
  EXPECT_FALSE(s.rate);
  EXPECT_FALSE(s.slow);
  EXPECT_FALSE(s.delivery);
  EXPECT_FALSE(s.swarm());
  EXPECT_EQ(s.hearing, kb::Hearing::sometimes);
  // then = "free" needs no sequence, and an empty set is a set
  const kb::Scenario f = scenario_of("then = \"free\"\nmessages = [[]]\n");
  EXPECT_EQ(f.message_sets, (std::vector<std::vector<std::string>>{{}}));
}

struct BadCase {
  std::string text;
  const char* code;
  std::uint32_t line, column;
  const char* says;
};

constexpr const char* kSwarmTail = "[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\n[[robot]]\nrole = \"follower\"\n";

TEST(Scenario, BadValuesAreLocatedErrors) {
  const std::string two = kSwarmTail;  // robot 0 a leader, robot 1 a follower
  const std::vector<BadCase> cases = {
      {"name = \n", "scenario-syntax", 1, 8, ""},  // a TOML syntax error, located by toml++
      {"messages = [[\"R\"]\n", "scenario-syntax", 1, 0, ""},  // unclosed array (column: toml++'s)
      {"colour = 3\n", "scenario-value", 1, 10, "unknown key 'colour'"},
      {"\nslow = \"yes\"\n", "scenario-value", 2, 8, "'slow' must be true or false"},
      {"name = 5\n", "scenario-value", 1, 8, "'name' must be a non-empty string"},
      {"messages = \"R\"\n", "scenario-value", 1, 12, "'messages' must be a non-empty array of sets"},
      {"messages = []\n", "scenario-value", 1, 12, "'messages' must be a non-empty array of sets"},
      {"messages = [\"R\"]\n", "scenario-value", 1, 13, "must be an array of object names"},
      {"messages = [[\"R\", 3]]\n", "scenario-value", 1, 19, "must be a non-empty string"},
      {"messages = [[\"R\", \"R\"]]\n", "scenario-value", 1, 19, "'R' is twice in the same set"},
      {"[[tick]]\nmessages = [\"G\", \"G\"]\n", "scenario-value", 2, 18, "'G' is twice in the same set"},
      // columns count bytes: the second "中" (3 bytes each) begins at byte 21 (code point 19)
      {"messages = [[\"\xe4\xb8\xad\", \"\xe4\xb8\xad\"]]\n", "scenario-value", 1, 21, "is twice in the same set"},
      // a character that toml++ 3.3 cannot read safely (toml_text.hpp): refused where it is
      {"messages = [[\"\xc3\xa9\"]]\n", "scenario-syntax", 1, 15, "write it as \\u00E9"},
      {"rate = 3\n", "scenario-value", 1, 8, "'rate' must be a table"},
      {"rate = { at_most = 1 }\n", "scenario-value", 1, 8, "'rate' must be a table"},
      {"rate = { at_most = 3, per = 2 }\n", "scenario-value", 1, 8, "'at_most' (3) is more than 'per' (2)"},
      {"rate = { at_most = 1, per = 25 }\n", "scenario-value", 1, 29, "'per' must be an integer from 1 to 24"},
      {"rate = { at_most = 1, per = 0 }\n", "scenario-value", 1, 29, "'per' must be an integer from 1 to 24"},
      {"rate = { at_most = -1, per = 2 }\n", "scenario-value", 1, 20, "'at_most' must be an integer from 0 to 24"},
      {"rate = { at_most = 1, per = \"2\" }\n", "scenario-value", 1, 29, "'per' must be an integer"},
      {"rate = { at_most = 1, per = 2, every = 3 }\n", "scenario-value", 1, 40, "unknown key 'every' in 'rate'"},
      {"then = \"repeat\"\n", "scenario-value", 1, 8, "'then' needs a sequence"},
      {"then = \"silent\"\n", "scenario-value", 1, 8, "'then' needs a sequence"},
      {"then = \"later\"\n", "scenario-value", 1, 8, "'then' is \"free\", \"repeat\" or \"silent\""},
      {"hearing = \"never\"\n", "scenario-value", 1, 11, "'hearing' is \"sometimes\" or \"always\""},
      {"delivery = \"once\"\n", "scenario-value", 1, 12, "'delivery' is \"every-reception\" or \"changed-only\""},
      {"answers = 3\n", "scenario-value", 1, 11, "'answers' must be a table"},
      {"[answers]\nd_all = \"S_all\"\n", "scenario-value", 2, 9, "the answers to a request"},
      {"[answers]\nd_all = []\n", "scenario-value", 2, 9, "the answers to a request"},
      {"tick = 3\n", "scenario-value", 1, 8, "'tick' must be an array of tables"},
      {"[[tick]]\nmessages = [\"R\"]\ncolour = 1\n", "scenario-value", 3, 10, "unknown key 'colour' in [[tick]]"},
      {"[[tick]]\nanswers = 3\n", "scenario-value", 2, 11, "'answers' of a tick must be a table"},
      {"[[tick]]\nanswers = { d_all = 3 }\n", "scenario-value", 2, 21, "'an answer' must be a non-empty string"},
      // swarms
      {"robot = 3\n", "scenario-value", 1, 9, "'robot' must be an array of tables"},
      {"[[robot]]\nrole = \"boss\"\n", "scenario-value", 2, 8, "each [[robot]] needs role = \"follower\""},
      {"[[robot]]\nrole = 3\n", "scenario-value", 2, 8, "each [[robot]] needs role = \"follower\""},
      {"[[robot]]\nsends = [\"R\"]\n", "scenario-value", 1, 1, "each [[robot]] needs role = \"follower\""},
      {"[[robot]]\nrole = \"follower\"\nsends = [\"R\"]\n",
       "scenario-value", 3, 9, "unknown key 'sends' in a follower [[robot]]"},
      {"[[robot]]\nrole = \"follower\"\n[[robot]]\nrole = \"leader\"\nled = \"purple\"\n",
       "scenario-value", 5, 7, "'led' is one of off, red, green, blue, white"},
      {"links = [[0, 1], [0, 2]]\n" + two, "scenario-value", 1, 18, "link [0, 2] names a robot past the last one (1)"},
      {"links = [[2, 1]]\n" + two, "scenario-value", 1, 10, "link [2, 1] names a robot past the last one (1)"},
      {"links = [[1, 0]]\n" + two, "scenario-value", 1, 10, "robot 0 is a leader: it listens to nobody"},
      {"links = [[1, 1]]\n" + two, "scenario-value", 1, 10, "robot 1 cannot hear itself"},
      {"links = [[0, 1], [0, 1]]\n" + two, "scenario-value", 1, 18, "link [0, 1] is given twice"},
      {"links = [[0, 1]]\nmovable_links = [[0, 1]]\n" + two, "scenario-value", 2, 18, "link [0, 1] is given twice"},
      {"links = [[0]]\n" + two, "scenario-value", 1, 10, "a link is a pair [FROM, TO]"},
      {"links = [[0, \"1\"]]\n" + two, "scenario-value", 1, 10, "a link is a pair [FROM, TO]"},
      {"links = [[0, -1]]\n" + two, "scenario-value", 1, 10, "robot indices run from 0 to 255"},
      {"links = 3\n" + two, "scenario-value", 1, 9, "links are an array of [FROM, TO] pairs"},
      {"links = [[0, 1]]\n", "scenario-value", 1, 9, "links need [[robot]]s"},
      {"messages = [[\"R\"]]\n" + two, "scenario-value", 1, 12, "'messages' is for one robot"},
      {"then = \"free\"\n" + two, "scenario-value", 1, 8, "'then' is for one robot"},
      {two + "[[tick]]\nmessages = [\"R\"]\n", "scenario-value", 6, 1, "'tick' is for one robot"},
      {"[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\n", "scenario-value", 1, 1,
       "a swarm needs at least one follower"},
  };
  for (const auto& c : cases) {
    const std::string& text = c.text;
    Diagnostics d;
    const SourceFile file("test.toml", text);
    EXPECT_FALSE(kb::parse_scenario(file, d)) << text;
    ASSERT_GE(d.error_count(), 1u) << text;
    EXPECT_EQ(d.error_count(), 1u) << text << xpmc::model::render(d, file);
    const auto& e = d.all().front();
    EXPECT_EQ(e.code, c.code) << text;
    EXPECT_EQ(e.range.begin.line, c.line) << text << xpmc::model::render(d, file);
    if (c.column != 0) {
      EXPECT_EQ(e.range.begin.column, c.column) << text << xpmc::model::render(d, file);
    }
    EXPECT_NE(e.message.find(c.says), std::string::npos) << text << e.message;
  }
}

TEST(Scenario, EveryBadValueIsReportedNotJustTheFirst) {
  Diagnostics d;
  const SourceFile file("test.toml", "slow = 1\nhearing = 2\nlinks = [[0, 1]]\n");
  EXPECT_FALSE(kb::parse_scenario(file, d));
  ASSERT_EQ(d.error_count(), 3u) << xpmc::model::render(d, file);
  std::set<std::uint32_t> lines;
  for (const auto& e : d.all()) {
    EXPECT_EQ(e.code, "scenario-value");
    lines.insert(e.range.begin.line);
  }
  EXPECT_EQ(lines, (std::set<std::uint32_t>{1, 2, 3}));
}

// ---------------------------------------------------------------------------
// The scenario in one robot's loop

// r takes an R whenever one is in in_global_env and drops the R it holds
// in the same step; g does the same with G. Each tick at most one R and
// one G arrive, and they are taken in that tick's colony step, so
// in_global_env is always empty after a tick, r holds {e, R} exactly when R
// arrived in that tick (else {e, e}), and g likewise. Program by program:
//   {e, e}: < e<I=>R / e->e, e->e > is the only one whose left sides fit
//   {e, R}: < e<I=>R / e->e, R->e > is the only one
// so the colony is deterministic and never halts: a robot state is fixed by
// the set of objects that arrived in the last tick. Free inputs: 4 states
// (nothing, R, G, R and G arrived; the initial state is the "nothing" one).
// Object ids (e, then the order of the alphabet A): e 0, R 1, G 2.
constexpr const char* kTwo = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, G};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r, g};
        r = ({e, e}; < e<I=>R / e->e, e->e >, < e<I=>R / e->e, R->e >);
        g = ({e, e}; < e<I=>G / e->e, e->e >, < e<I=>G / e->e, G->e >);
    };
}
)";

// msg_distance holds the request d_all; the input module answers it at the
// start of a tick (S_all or B_all), in that tick's step the agent notes the
// answer as s or b, and in the next tick it asks again. Free answers: the
// agent holds d_all, s or b: 3 states, 4 transitions.
constexpr const char* kSense = R"(pi = {
    A = {d_all, S_all, B_all, s, b};
    e = e;
    f = f;
    n = 1;
    env = {};
    B = {msg_distance};
        msg_distance = ({d_all}; < S_all->s >, < B_all->b >, < s->d_all >, < b->d_all >);
}
)";

struct Loaded {
  std::unique_ptr<xpmc::workload::Runnable> runnable;
  std::unique_ptr<kb::RobotLoop> loop;
  Diagnostics diagnostics;
};

std::unique_ptr<Loaded> load(const char* colony, const kb::Scenario& scenario,
                             const kb::Profile& profile = kb::builtin_profile()) {
  auto l = std::make_unique<Loaded>();
  l->runnable = xpmc::workload::load_text("robot.lulu", colony);
  l->loop = std::make_unique<kb::RobotLoop>(*l->runnable->compiled, profile, Mode::lulu, scenario, l->diagnostics);
  return l;
}

// The reachable states of a loop by a plain breadth-first search over
// RobotLoop::expand, with every state's successors and how they came about.
struct Edge {
  Words to;
  kb::TickRecord record;
};
struct Reach {
  std::vector<Words> states;               // in the order found, [0] the initial state
  std::vector<std::vector<Edge>> edges;    // per state
  std::vector<StepStatus> status;          // what expand said
  std::size_t transitions = 0;
};
Reach reach(kb::RobotLoop& loop, std::size_t cap = 10000) {
  Reach r;
  std::map<Words, std::size_t> index{{loop.initial(), 0}};
  r.states.push_back(loop.initial());
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const Words state = r.states[i];
    r.status.push_back(loop.expand(state));
    std::vector<Edge> out;
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      out.push_back({Words(loop.successor(k).begin(), loop.successor(k).end()), loop.successor_record(k)});
    }
    r.transitions += out.size();
    for (const auto& e : out) {
      if (index.emplace(e.to, r.states.size()).second) r.states.push_back(e.to);
    }
    r.edges.push_back(std::move(out));
    if (r.states.size() > cap) {
      ADD_FAILURE() << "more than " << cap << " states";
      break;
    }
  }
  return r;
}

std::uint32_t id(const kb::RobotLoop& loop, const char* name) { return *loop.model().find_object(name); }

std::vector<std::string> names(const kb::RobotLoop& loop, std::vector<std::uint32_t> objects) {
  std::sort(objects.begin(), objects.end());
  std::vector<std::string> out;
  for (auto o : objects) out.push_back(loop.model().objects()[o]);
  return out;
}

// What arrived in a tick, by name and in id order.
std::vector<std::string> arrived(const kb::RobotLoop& loop, const kb::TickRecord& record) {
  return names(loop, record.input.received);
}

// The same read from a state's received words.
std::vector<std::string> received_in(const kb::RobotLoop& loop, const Words& state) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < loop.receivable().size(); ++i) {
    if (state[loop.received_word(i)] != 0) out.push_back(loop.receivable()[i]);
  }
  return names(loop, out);
}

std::uint32_t count_in(const kb::RobotLoop& loop, const Words& state, std::uint32_t agent, const char* object) {
  const auto& a = loop.model().agents()[agent];
  return static_cast<std::uint32_t>(
      std::count(state.begin() + a.first_slot, state.begin() + a.first_slot + a.capacity, id(loop, object)));
}

TEST(ScenarioLoop, WithoutAScenarioEveryMessageSetArrives) {
  auto l = load(kTwo, kb::Scenario{});
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  EXPECT_EQ(names(loop, loop.receivable()), (std::vector<std::string>{"R", "G"}));
  EXPECT_EQ(loop.sequence_word(), kb::RobotLoop::kNoWord);
  EXPECT_EQ(loop.window_word(), kb::RobotLoop::kNoWord);
  EXPECT_EQ(loop.last_answer_word(0), kb::RobotLoop::kNoWord);
  const Reach r = reach(loop);
  // 4 states, each with 4 successors (one per arrival set)
  EXPECT_EQ(r.states.size(), 4u);
  EXPECT_EQ(r.transitions, 16u);
  const auto& m = loop.model();
  for (const auto& s : r.states) {
    // in_global_env is empty after every tick; r holds R iff R arrived
    EXPECT_EQ(s[m.env_word(m.in_global_env(), id(loop, "R"))], 0u);
    EXPECT_EQ(s[m.env_word(m.in_global_env(), id(loop, "G"))], 0u);
    EXPECT_EQ(count_in(loop, s, 0, "R"), s[loop.received_word(0)]) << loop.state_text(s);
  }
}

TEST(ScenarioLoop, MessagesRestrictWhatArrives) {
  const kb::Scenario s = scenario_of("messages = [[], [\"R\"]]\n");
  auto l = load(kTwo, s);
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  // G can never arrive: the robot is either in the nothing-arrived state or
  // in the R-arrived one, each with 2 successors.
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 2u);
  EXPECT_EQ(r.transitions, 4u);
  const auto& m = loop.model();
  const auto G = id(loop, "G");
  std::set<std::vector<std::string>> seen;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const auto& st = r.states[i];
    EXPECT_EQ(st[m.env_word(m.in_global_env(), G)], 0u);
    EXPECT_EQ(count_in(loop, st, 1, "G"), 0u);
    for (const auto& e : r.edges[i]) {
      EXPECT_EQ(std::count(e.record.input.received.begin(), e.record.input.received.end(), G), 0);
      EXPECT_EQ(e.to[loop.received_word(1)], 0u);
      seen.insert(arrived(loop, e.record));
    }
  }
  EXPECT_EQ(seen, (std::set<std::vector<std::string>>{{}, {"R"}}));
  // G is never injected: the explorer's domain analysis sees only R arrive
  for (const auto& inj : loop.injections()) EXPECT_NE(inj.object, G);

  // sets without [] : a message arrives in every tick
  auto always = load(kTwo, scenario_of("messages = [[\"R\"], [\"G\", \"R\"]]\n"));
  const Reach a = reach(*always->loop);
  EXPECT_EQ(a.states.size(), 3u);  // the initial one, R, R and G
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.edges[i].size(), 2u);
    for (const auto& e : a.edges[i]) EXPECT_FALSE(e.record.input.received.empty());
  }
}

TEST(ScenarioLoop, ObjectsTheColonyCannotReceiveAreLocatedErrors) {
  // B and Z are no objects of the colony
  const std::string text = "name = \"bad\"\nmessages = [[], [\"B\"], [\"R\", \"Z\"]]\n";
  const kb::Scenario s = scenario_of(text);
  auto l = load(kTwo, s);
  const auto& all = l->diagnostics.all();
  ASSERT_EQ(l->diagnostics.error_count(), 2u);
  for (const auto& e : all) {
    EXPECT_EQ(e.code, "scenario-object");
    EXPECT_EQ(e.range.begin.line, 2u);  // at `messages`
    EXPECT_EQ(e.range.begin.column, 12u);
    EXPECT_NE(e.message.find("it can receive R, G"), std::string::npos) << e.message;
  }
  EXPECT_NE(all[0].message.find("'B' cannot arrive"), std::string::npos) << all[0].message;
  EXPECT_NE(all[1].message.find("'Z' cannot arrive"), std::string::npos) << all[1].message;

  // an object the colony has, but no <I=> rule takes
  auto ls = load(kSense, scenario_of("messages = [[\"s\"]]\n"));
  ASSERT_EQ(ls->diagnostics.error_count(), 1u);
  EXPECT_EQ(ls->diagnostics.all()[0].code, "scenario-object");
  EXPECT_EQ(ls->diagnostics.all()[0].range.begin.column, 12u);
  EXPECT_NE(ls->diagnostics.all()[0].message.find("'s' cannot arrive: no <I=> rule of the colony takes it from "
                                                 "in_global_env (it can receive nothing)"),
            std::string::npos)
      << ls->diagnostics.all()[0].message;

  // in a [[tick]]: at the tick
  const kb::Scenario t = scenario_of("[[tick]]\nmessages = [\"R\"]\n\n[[tick]]\nmessages = [\"Q\"]\n");
  auto lt = load(kTwo, t);
  ASSERT_EQ(lt->diagnostics.error_count(), 1u);
  EXPECT_EQ(lt->diagnostics.all()[0].code, "scenario-object");
  EXPECT_EQ(lt->diagnostics.all()[0].range.begin.line, 4u);
  EXPECT_NE(lt->diagnostics.all()[0].message.find("'Q' cannot arrive"), std::string::npos);
}

TEST(ScenarioLoop, AnswersRestrictTheInputModule) {
  {
    auto free = load(kSense, kb::Scenario{});
    const Reach r = reach(*free->loop);
    EXPECT_EQ(r.states.size(), 3u);  // d_all, s, b
    EXPECT_EQ(r.transitions, 4u);    // d_all -> s | b, s -> d_all, b -> d_all
  }
  const kb::Scenario s = scenario_of("[answers]\nd_all = [\"S_all\"]\n");
  auto l = load(kSense, s);
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  // d_all is only ever answered S_all: d_all -> s -> d_all -> ...
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 2u);
  EXPECT_EQ(r.transitions, 2u);
  const auto S_all = id(loop, "S_all");
  std::size_t answered = 0;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    EXPECT_EQ(count_in(loop, r.states[i], 0, "b"), 0u) << loop.state_text(r.states[i]);
    for (const auto& e : r.edges[i]) {
      for (const auto& [agent, response] : e.record.input.answers) {
        EXPECT_EQ(agent, 0u);
        EXPECT_EQ(response, S_all);
        ++answered;
      }
    }
  }
  EXPECT_EQ(answered, 1u);  // only the d_all state is asked
  // the injections follow: the explorer sees only S_all come in
  for (const auto& inj : loop.injections()) EXPECT_NE(inj.object, id(loop, "B_all"));
}

TEST(ScenarioLoop, UnknownRequestsAndResponsesAreLocatedErrors) {
  struct Case {
    const char* text;
    std::uint32_t line;
    const char* says;
  };
  const Case cases[] = {
      // d_x is no object; l is one of the profile's requests, but the colony has no light_sensor
      {"name = \"x\"\n[answers]\nd_x = [\"S_all\"]\n", 2, "no input agent of the colony asks 'd_x'"},
      {"[answers]\nl = [\"l_S\"]\n", 1, "no input agent of the colony asks 'l'"},
      // S_3 is no object; s is one, but not an answer of the module
      {"\n[answers]\nd_all = [\"S_all\", \"S_3\"]\n", 2,
       "does not answer 'd_all' with 'S_3' (its answers: S_all, B_all)"},
      {"[answers]\nd_all = [\"s\"]\n", 1, "does not answer 'd_all' with 's'"},
      // in a tick: at the tick
      {"[[tick]]\n\n[[tick]]\nanswers = { d_all = \"b\" }\n", 3, "does not answer 'd_all' with 'b'"},
      {"[[tick]]\nanswers = { d_next = \"B_all\" }\n", 1, "no input agent of the colony asks 'd_next'"},
  };
  for (const auto& c : cases) {
    const kb::Scenario s = scenario_of(c.text);
    auto l = load(kSense, s);
    ASSERT_EQ(l->diagnostics.error_count(), 1u) << c.text;
    const auto& e = l->diagnostics.all()[0];
    EXPECT_EQ(e.code, "scenario-answer") << c.text;
    EXPECT_EQ(e.range.begin.line, c.line) << c.text;
    EXPECT_NE(e.message.find(c.says), std::string::npos) << c.text << ": " << e.message;
  }
}

// The sequence R, G, nothing on kTwo: the robot goes through
//   tick 0/3 (nothing arrived) -R-> 1/3 (R) -G-> 2/3 (G) -{}-> 3/3 (nothing)
// and then: silent, nothing arrives any more (3/3 is its own successor, 4
// states); repeat, the position goes back to 0 (3/3 is never reached, the
// nothing-arrived state at 0/3 is the initial one: 3 states in a cycle);
// free, every set may arrive at 3/3 (the 3 states before it, and 4 at 3/3:
// 7 states).
constexpr const char* kSequence = R"([[tick]]
messages = ["R"]
[[tick]]
messages = ["G"]
[[tick]]
)";

TEST(ScenarioLoop, AFixedSequenceIsFollowedThenFree) {
  auto l = load(kTwo, scenario_of("then = \"free\"\n" + std::string(kSequence)));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  ASSERT_NE(loop.sequence_word(), kb::RobotLoop::kNoWord);  // (then comes before the first [[tick]])
  const std::vector<std::vector<std::string>> fixed = {{"R"}, {"G"}, {}};
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 7u);
  EXPECT_EQ(r.transitions, 3u + 4u * 4u);
  std::set<std::vector<std::string>> after;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const auto pos = r.states[i][loop.sequence_word()];
    ASSERT_LE(pos, 3u);
    if (pos < 3) {
      ASSERT_EQ(r.edges[i].size(), 1u) << loop.state_text(r.states[i]);  // exactly the tick given
      EXPECT_EQ(arrived(loop, r.edges[i][0].record), fixed[pos]);
      EXPECT_EQ(received_in(loop, r.edges[i][0].to), fixed[pos]);
      EXPECT_EQ(r.edges[i][0].to[loop.sequence_word()], pos + 1);
    } else {
      EXPECT_EQ(r.edges[i].size(), 4u);
      for (const auto& e : r.edges[i]) {
        EXPECT_EQ(e.to[loop.sequence_word()], 3u);
        after.insert(arrived(loop, e.record));
      }
    }
  }
  EXPECT_EQ(after, (std::set<std::vector<std::string>>{{}, {"R"}, {"G"}, {"R", "G"}}));
  EXPECT_NE(loop.state_text(r.states[0]).find("tick 0/3"), std::string::npos) << loop.state_text(r.states[0]);
}

TEST(ScenarioLoop, AFixedSequenceRepeats) {
  auto l = load(kTwo, scenario_of("then = \"repeat\"\n" + std::string(kSequence)));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  ASSERT_NE(loop.sequence_word(), kb::RobotLoop::kNoWord);
  const Reach r = reach(loop);
  ASSERT_EQ(r.states.size(), 3u);
  EXPECT_EQ(r.transitions, 3u);
  // a single cycle: 0 -> 1 -> 2 -> 0, with R, G, nothing
  std::size_t at = 0;
  const std::vector<std::vector<std::string>> fixed = {{"R"}, {"G"}, {}};
  for (std::size_t k = 0; k < 6; ++k) {
    ASSERT_EQ(r.edges[at].size(), 1u);
    const auto pos = r.states[at][loop.sequence_word()];
    EXPECT_EQ(pos, k % 3);
    EXPECT_EQ(arrived(loop, r.edges[at][0].record), fixed[pos]);
    at = static_cast<std::size_t>(std::find(r.states.begin(), r.states.end(), r.edges[at][0].to) - r.states.begin());
    ASSERT_LT(at, r.states.size());
  }
  EXPECT_EQ(at, 0u);  // back at the start after 6 ticks
}

TEST(ScenarioLoop, AFixedSequenceThenSilence) {
  auto l = load(kTwo, scenario_of("then = \"silent\"\n" + std::string(kSequence)));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  ASSERT_NE(loop.sequence_word(), kb::RobotLoop::kNoWord);
  const Reach r = reach(loop);
  ASSERT_EQ(r.states.size(), 4u);
  EXPECT_EQ(r.transitions, 4u);
  const auto& last = r.states.back();
  EXPECT_EQ(last[loop.sequence_word()], 3u);
  ASSERT_EQ(r.edges.back().size(), 1u);
  EXPECT_EQ(r.edges.back()[0].to, last);  // nothing arrives: the robot stays as it is
  EXPECT_TRUE(r.edges.back()[0].record.input.received.empty());
  EXPECT_EQ(loop.extra_word_maxima()[loop.sequence_word() - loop.model().word_count()], 3u);
}

TEST(ScenarioLoop, ASequenceFixesAnswersForItsTicks) {
  // tick 1: d_all is answered B_all; tick 2: s/b -> d_all (no request held,
  // the tick's answer for d_all would not apply anyway); then free:
  //   d_all@0 -> b@1 -> d_all@2 -> s@2 | b@2 -> d_all@2: 5 states.
  auto l = load(kSense, scenario_of("[[tick]]\nanswers = { d_all = \"B_all\" }\n[[tick]]\n"));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 5u);
  ASSERT_EQ(r.edges[0].size(), 1u);
  ASSERT_EQ(r.edges[0][0].record.input.answers.size(), 1u);
  EXPECT_EQ(r.edges[0][0].record.input.answers[0].second, id(loop, "B_all"));
  EXPECT_EQ(count_in(loop, r.edges[0][0].to, 0, "b"), 1u);
}

// {at_most = 1, per = 3} on kTwo: a tick may bring messages only when the
// two ticks before it brought none. The window word keeps those two ticks
// (bit 0 the last). From the initial state (window 00) any set may arrive:
// itself, or R / G / R and G with window 01; then nothing may arrive:
// nothing-arrived with window 10, then nothing again: back to the initial
// state (window 00). 5 states, 4 + 3 x 1 + 1 = 8 transitions.
TEST(ScenarioLoop, ARateLimitSpacesTheTicksWithMessages) {
  auto l = load(kTwo, scenario_of("rate = { at_most = 1, per = 3 }\n"));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  ASSERT_NE(loop.window_word(), kb::RobotLoop::kNoWord);
  EXPECT_EQ(loop.extra_word_maxima()[loop.window_word() - loop.model().word_count()], 3u);
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 5u);
  EXPECT_EQ(r.transitions, 8u);

  // Every path, with its own memory of the last two ticks (from what the
  // records say arrived, not from the window word): a search over (state,
  // history) pairs, which is finite since the history has 4 values.
  std::set<std::pair<Words, unsigned>> seen{{loop.initial(), 0u}};
  std::vector<std::pair<Words, unsigned>> queue{{loop.initial(), 0u}};
  std::size_t message_ticks = 0;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const auto [state, history] = queue[i];  // bit 0: the last tick had messages, bit 1: the one before
    loop.expand(state);
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      const bool any = !loop.successor_record(k).input.received.empty();
      if (any) {
        ++message_ticks;
        EXPECT_EQ(history, 0u) << "messages within 3 ticks of others, after " << loop.state_text(state);
      }
      const unsigned next = ((history << 1) | (any ? 1u : 0u)) & 3u;
      Words to(loop.successor(k).begin(), loop.successor(k).end());
      EXPECT_EQ(to[loop.window_word()], next);  // and the window word agrees
      if (seen.emplace(to, next).second) queue.emplace_back(std::move(to), next);
    }
  }
  EXPECT_GT(message_ticks, 0u);
  EXPECT_EQ(seen.size(), 5u);  // the history is a function of the state
  EXPECT_NE(loop.state_text(r.states[1]).find("messages in the last 2 ticks: 1"), std::string::npos)
      << loop.state_text(r.states[1]);
}

TEST(ScenarioLoop, ARateLimitOfTwoInThree) {
  // {at_most = 2, per = 3} with messages [[], [R]] on kTwo: a tick may bring
  // R unless both of the two ticks before it did. States (R arrived?,
  // window, bit 0 the last tick):
  //   (no, 00) -> itself | (R, 01)
  //   (R, 01)  -> (no, 10) | (R, 11)
  //   (R, 11)  -> (no, 10) only
  //   (no, 10) -> (no, 00) | (R, 01)
  // 4 states, 7 transitions.
  auto l = load(kTwo, scenario_of("messages = [[], [\"R\"]]\nrate = { at_most = 2, per = 3 }\n"));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 4u);
  EXPECT_EQ(r.transitions, 7u);
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const auto window = r.states[i][loop.window_word()];
    for (const auto& e : r.edges[i]) {
      if (!e.record.input.received.empty()) {
        EXPECT_LT(std::popcount(window), 2) << loop.state_text(r.states[i]);
      }
    }
  }
}

TEST(ScenarioLoop, RateLimitsAtTheEdges) {
  // at most 0 in 2: nothing ever arrives, the robot stays in its initial state
  auto never = load(kTwo, scenario_of("rate = { at_most = 0, per = 2 }\n"));
  const Reach n = reach(*never->loop);
  EXPECT_EQ(n.states.size(), 1u);
  EXPECT_EQ(n.transitions, 1u);
  // at most 1 in 1: no limit at all (a window of no ticks): as free, 4 states
  auto any = load(kTwo, scenario_of("rate = { at_most = 1, per = 1 }\n"));
  const Reach a = reach(*any->loop);
  EXPECT_EQ(a.states.size(), 4u);
  EXPECT_EQ(a.transitions, 16u);
  EXPECT_EQ(any->loop->extra_word_maxima()[any->loop->window_word() - any->loop->model().word_count()], 0u);
  // at most 3 in 3: no limit either, every state has its 4 successors; the
  // window (bit 0 the last tick, which the arrived set shows) adds whether
  // the tick before had messages: (nothing, 00) (nothing, 10) and
  // (R | G | R and G, 01 | 11): 8 states
  auto all = load(kTwo, scenario_of("rate = { at_most = 3, per = 3 }\n"));
  const Reach w = reach(*all->loop);
  EXPECT_EQ(w.states.size(), 8u);
  EXPECT_EQ(w.transitions, 32u);
}

// slow = true on kTwo: the nothing-arrived state is quiet (a tick without
// messages leaves r and g at {e, e}); a state where R or G arrived is not
// (the agent drops what it took). So messages arrive only in the
// nothing-arrived state: it has 4 successors, every other state exactly
// one, back to it. 4 states, 4 + 3 = 7 transitions (free: 16).
TEST(ScenarioLoop, ASlowEnvironmentWaitsUntilTheRobotIsQuiet) {
  auto l = load(kTwo, scenario_of("slow = true\n"));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 4u);
  EXPECT_EQ(r.transitions, 7u);
  std::size_t quiet = 0, busy = 0;
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    const bool q = loop.quiet(r.states[i]);
    (q ? quiet : busy) += 1;
    EXPECT_EQ(q, received_in(loop, r.states[i]).empty()) << loop.state_text(r.states[i]);
    for (const auto& e : r.edges[i]) {
      if (!e.record.input.received.empty()) {
        EXPECT_TRUE(q) << "a message arrived in " << loop.state_text(r.states[i]);
      }
    }
    if (!q) {
      ASSERT_EQ(r.edges[i].size(), 1u);
      EXPECT_TRUE(r.edges[i][0].record.input.received.empty());
    }
  }
  EXPECT_EQ(quiet, 1u);
  EXPECT_EQ(busy, 3u);
}

// slow = true on kSense: the robot is never quiet (it holds d_all, to be
// answered, or s / b, which it turns back into d_all), so after its first
// answer the input module keeps giving the same one: d_all is answered
// S_all for ever or B_all for ever. The last answer is remembered:
//   d_all (never answered) -> s [S] -> d_all [S] -> s [S] ...
//                          -> b [B] -> d_all [B] -> b [B] ...
// 5 states (free: 3).
TEST(ScenarioLoop, ASlowEnvironmentKeepsTheLastAnswerWhileTheRobotIsBusy) {
  auto l = load(kSense, scenario_of("slow = true\n"));
  ASSERT_FALSE(l->diagnostics.has_errors());
  auto& loop = *l->loop;
  ASSERT_NE(loop.last_answer_word(0), kb::RobotLoop::kNoWord);
  const Reach r = reach(loop);
  EXPECT_EQ(r.states.size(), 5u);
  EXPECT_EQ(r.transitions, 6u);  // 2 from the initial state, 1 from each other
  for (const auto& s : r.states) EXPECT_FALSE(loop.quiet(s)) << loop.state_text(s);
  // per path, every answer is the first one
  std::set<std::pair<Words, std::uint32_t>> seen{{loop.initial(), 0u}};
  std::vector<std::pair<Words, std::uint32_t>> queue{{loop.initial(), 0u}};  // the first answer + 1
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const auto [state, first] = queue[i];
    loop.expand(state);
    for (std::size_t k = 0; k < loop.successor_count(); ++k) {
      std::uint32_t f = first;
      for (const auto& [agent, response] : loop.successor_record(k).input.answers) {
        if (f == 0) f = response + 1;
        EXPECT_EQ(response + 1, f) << "the answer changed after " << loop.state_text(state);
      }
      Words to(loop.successor(k).begin(), loop.successor(k).end());
      if (seen.emplace(to, f).second) queue.emplace_back(std::move(to), f);
    }
  }
}

TEST(ScenarioLoop, TheScenarioDeliveryReplacesTheProfiles) {
  auto l = load(kTwo, scenario_of("delivery = \"changed-only\"\n"));
  EXPECT_EQ(l->loop->profile().delivery, kb::Delivery::changed_only);
  auto k = load(kTwo, kb::Scenario{});
  EXPECT_EQ(k->loop->profile().delivery, kb::Delivery::every_reception);
}

// A message is a bitmask over object ids: with message_id_limit = 2 only
// ids 0 and 1 may travel. In kTwo R (id 1) and G (id 2) arrive: G does not
// fit. The beacon sends R (id 2: END comes first in its alphabet).
constexpr const char* kBeacon = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {END, R};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {command};
        command = ({END, R}; < END<=O>e, R<=O>e >, < e->e, e->e >);
    };
}
)";

TEST(ScenarioLoop, ObjectsPastTheMessageIdLimitAreErrors) {
  Diagnostics pd;
  const SourceFile pf("small.toml", "message_id_limit = 2\n");
  const auto profile = kb::parse_profile(pf, pd);
  ASSERT_TRUE(profile) << xpmc::model::render(pd, pf);
  ASSERT_EQ(profile->message_id_limit, 2u);

  auto l = load(kTwo, kb::Scenario{}, *profile);
  const auto& loop = *l->loop;
  std::vector<std::string> past;  // what must be reported
  for (auto o : loop.receivable()) {
    if (o >= 2) past.push_back(loop.model().objects()[o]);
  }
  ASSERT_EQ(past, std::vector<std::string>{"G"});  // R has id 1
  ASSERT_EQ(l->diagnostics.error_count(), past.size());
  for (std::size_t i = 0; i < past.size(); ++i) {
    const auto& e = l->diagnostics.all()[i];
    EXPECT_EQ(e.code, "message-id-limit");
    EXPECT_NE(e.message.find("'" + past[i] + "' arrives in messages"), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("below 2"), std::string::npos) << e.message;
  }
  // the constructor without a scenario throws instead
  EXPECT_THROW({ kb::RobotLoop plain(*l->runnable->compiled, *profile, Mode::lulu); }, std::invalid_argument);

  // what is sent is checked too
  auto b = load(kBeacon, kb::Scenario{}, *profile);
  ASSERT_GE(b->loop->sendable().size(), 1u);
  ASSERT_GE(b->loop->sendable()[0], 2u);
  ASSERT_EQ(b->diagnostics.error_count(), 1u);
  EXPECT_EQ(b->diagnostics.all()[0].code, "message-id-limit");
  EXPECT_NE(b->diagnostics.all()[0].message.find("'R' is sent in messages"), std::string::npos);

  // the built-in limit (56) lets them all travel
  auto ok = load(kTwo, kb::Scenario{});
  EXPECT_FALSE(ok->diagnostics.has_errors());
}

}  // namespace
