// Small models the test suites share: tiny swarm followers whose state
// spaces are counted by hand (tests/explorer/swarm_system_test.cpp), a
// colony whose environment grows without bound, and FSMs that use every
// feature of the FSM file format (docs/fsm.md).
#pragma once

namespace xpmc::testing {

// r takes an R whenever one is in in_global_env, dropping the R it holds in
// the same step (the only program whose left sides fit {e, e} is the
// first, {e, R} the second). A message heard in a tick is taken in that
// tick, so the robot has two states: A (r holds {e, e}, nothing arrived)
// and B (r holds {e, R}, R arrived), whatever came before.
inline constexpr const char* kReceiver = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r};
        r = ({e, e}; < e<I=>R / e->e, e->e >, < e<I=>R / e->e, R->e >);
    };
}
)";

// The same receiver with a motion agent that alternates m_0 -> m_S -> m_0:
// the motors run straight after odd ticks and stop after even ones.
inline constexpr const char* kMover = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, m_0, m_S};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r, motion};
        r = ({e, e}; < e<I=>R / e->e, e->e >, < e<I=>R / e->e, R->e >);
        motion = ({m_0, e}; < m_0->m_S, e->e >, < m_S->m_0, e->e >);
    };
}
)";

// The receiver with an LED that is red from the first tick on.
inline constexpr const char* kRedReceiver = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, c_R};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r, led_rgb};
        r = ({e, e}; < e<I=>R / e->e, e->e >, < e<I=>R / e->e, R->e >);
        led_rgb = ({c_R, e}; < c_R->c_R, e->e >);
    };
}
)";

// Receives R (an <I=> rule names it) but never takes it: what arrives
// stays in in_global_env. Z is never held, so that program never runs.
inline constexpr const char* kHoarder = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, Z};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {r};
        r = ({e, e}; < e->e, e->e >, < Z<I=>R, e->e >);
    };
}
)";

// A follower that broadcasts R: tick 1 puts R and END into
// out_global_env (S1), tick 2 sends R and empties it (S2), then it idles,
// sending R again for ever.
inline constexpr const char* kBeacon = R"(pswarm = {
    global_env = {};
    in_global_env = {};
    out_global_env = {};
    C = {c};
    c = {
        A = {R, END};
        e = e;
        f = f;
        n = 2;
        env = {};
        B = {command};
        command = ({R, END}; < R<=O>e, END<=O>e >, < e->e, e->e >);
    };
}
)";

inline constexpr const char* kLeaderR = "[[robot]]\nrole = \"leader\"\nsends = [\"R\"]\nled = \"blue\"\n";
inline constexpr const char* kFollower = "[[robot]]\nrole = \"follower\"\n";

// env grows by one x and one y every two steps.
inline constexpr const char* kPairs = R"(pi = {
    A = {x, y};
    e = e;
    f = f;
    n = 2;
    env = {};
    B = {AG_1};
        AG_1 = ({e, e}; < e->x, e->y >, < x<->e, y<->e >);
}
)";

// An FSM with two sensors, a sensed event that overrides the message
// events, guards, weighted targets, random motions, a transition's own LED,
// motion and broadcast, `from = "*"` after a specific transition, and an
// initial event.
inline constexpr const char* kFeaturesFsm = R"(name = "features"
initial = "A"
initial_event = "HEAR_G"

[sensors]
d_all = ["S_all", "B_all"]
l = ["l_S", "l_B"]

[[event]]
name = "HEAR_R"
message = "R"
[[event]]
name = "HEAR_G"
message = "G"
[[event]]
name = "CLOSE"
sensor = "d_all"
answer = "S_all"

[[state]]
name = "A"
led = "off"
motion = "stop"
broadcast = []
[[state]]
name = "B"
led = "red"
motion = { straight = 1, left = 3 }
broadcast = ["R"]
[[state]]
name = "C"
led = "green"
broadcast = ["G", "R"]
[[state]]
name = "D"
motion = "right"

[[transition]]
from = ["A", "C"]
on = "HEAR_R"
guard = { l = "l_B" }
to = { B = 1, C = 2 }
[[transition]]
from = "*"
on = "HEAR_R"
to = "D"
led = "blue"
[[transition]]
from = "B"
on = "HEAR_G"
to = "C"
motion = { stop = 1, right = 1 }
broadcast = []
[[transition]]
from = "*"
on = "CLOSE"
guard = { l = "l_S" }
to = "A"
[[transition]]
from = "D"
on = "CLOSE"
to = { B = 1, D = 1 }
)";

// An FSM without the latch: a tick without a message or sensor event has
// no event.
inline constexpr const char* kUnlatchedFsm = R"(name = "unlatched"
initial = "IDLE"
latch = false

[sensors]
l = ["l_S", "l_B"]

[[event]]
name = "SEE_R"
message = "R"
[[event]]
name = "SEE_B"
message = "B"
[[event]]
name = "BRIGHT"
sensor = "l"
answer = "l_B"

[[state]]
name = "IDLE"
led = "off"
motion = "stop"
broadcast = []
[[state]]
name = "RED"
led = "red"
motion = "straight"
broadcast = ["R"]
[[state]]
name = "BLUE"
led = "blue"
motion = { left = 1, right = 1 }
broadcast = ["B"]

[[transition]]
from = "IDLE"
on = "SEE_R"
to = "RED"
[[transition]]
from = "IDLE"
on = "SEE_B"
to = "BLUE"
[[transition]]
from = ["RED", "BLUE"]
on = "BRIGHT"
to = "IDLE"
[[transition]]
from = "RED"
on = "SEE_B"
to = { BLUE = 3, IDLE = 1 }
)";

}  // namespace xpmc::testing
