// Small models the test suites share: tiny swarm followers whose state
// spaces are counted by hand (tests/explorer/swarm_system_test.cpp), and a
// colony whose environment grows without bound.
#pragma once

namespace xpmc::testing {

// r takes an R whenever one is in in_global_env and drops the one it
// holds: robot states A (r holds {e, e}) and B ({e, R}, R just arrived).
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

// The receiver with motors that alternate stop / straight.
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

// Keeps every R that arrives in in_global_env.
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

// Sends R from its second tick on.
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

}  // namespace xpmc::testing
