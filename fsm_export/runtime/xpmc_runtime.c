/* The xpmc firmware runtime (xpmc_runtime.h): choice then execution, as
 * semantics.md sections 4 to 7 fix them for mode lulu.
 *
 * An agent's content is a number, and the tables give, per content, the
 * programs that can be applicable there with what each leaves behind, so
 * a step never looks at an agent's objects: the choice reads a few
 * environment counts per candidate program, the execution applies the
 * chosen program's count changes and sets the agent's new content. */
#include "xpmc_runtime.h"

xpmc_error_t xpmc_last_error;

/* Table sizes as variables: a loop over an empty table stays free of
 * always-false comparison warnings. */
static const uint8_t receivable_count = XPMC_RECEIVABLE;
static const uint8_t answerable_count = XPMC_ANSWERABLE;
static const uint8_t cell_count = XPMC_CELLS;
/* The step's choices, in the order made (agent order, colony by colony):
 * the agent, its program, where its variant's (result, operations) pair is
 * in xpmc_choices, and, once it has run, the content it had before: what a
 * failing step takes back. */
static uint8_t chosen_agent[XPMC_AGENTS];
static uint8_t chosen_program[XPMC_AGENTS];
static const uint8_t *chosen_pair[XPMC_AGENTS];
static XPMC_CHOICE_INDEX_T chosen_from[XPMC_AGENTS];
/* The first applicable programs of the agent choosing now, kept so that
 * the drawn one need not be searched for again. */
#ifndef XPMC_CANDIDATES
#define XPMC_CANDIDATES 8u
#endif
static uint8_t candidate_program[XPMC_CANDIDATES];
static const uint8_t *candidate_pair[XPMC_CANDIDATES];

#define AGENT_FIRST_CONTENT(a) XPMC_READ16(&xpmc_agents[a].first_content)
#define AGENT_CAPACITY(a) XPMC_READ8(&xpmc_agents[a].capacity)

/* The bytes of agent a's content number k. */
static const uint8_t *content_bytes(uint8_t a, uint8_t k) {
  return xpmc_contents + (uint16_t)(AGENT_FIRST_CONTENT(a) + k) * XPMC_MAX_CAPACITY;
}

/* The number of agent a's content in `config`. */
#define CONTENT_NUMBER(config, a) XPMC_READ8(xpmc_choices + (config)->content[a])

void xpmc_config_init(xpmc_config_t *config) {
  uint8_t i;
  for (i = 0; i < cell_count; ++i) config->counts[i] = XPMC_READ8(&xpmc_initial_counts[i]);
  for (i = 0; i < XPMC_AGENTS; ++i) config->content[i] = XPMC_READ_SIZED(&xpmc_initial_choices[i]);
  for (i = 0; i < XPMC_COLONIES; ++i) config->halted[i] = 0;
  config->status = XPMC_RUNNING;
}

void xpmc_agent_objects(const xpmc_config_t *config, uint8_t a, uint8_t *out) {
  const uint8_t *bytes = content_bytes(a, CONTENT_NUMBER(config, a));
  uint8_t i;
  for (i = 0; i < AGENT_CAPACITY(a); ++i) out[i] = XPMC_READ8(&bytes[i]);
}

/* A variant's operations: the offset in xpmc_ops at pair + 2. */
#define OPS_OF(pair) (xpmc_ops + XPMC_READ_LE16((pair) + 2))

/* Whether every cell the operations at ops take from holds what they need
 * there (the aggregate check of section 4 on the environments' side): the
 * t pairs before t, just before ops. */
static uint8_t takes_fit(const xpmc_config_t *c, const uint8_t *ops) {
  uint8_t t = XPMC_READ8(ops - 1);
  const uint8_t *q = ops - 1 - 2 * t;
  while (t-- != 0) {
    const uint8_t need = XPMC_NEXT8(q); /* minus one */
    if (c->counts[XPMC_NEXT8(q)] <= need) return 0;
  }
  return 1;
}

static uint8_t fail(uint8_t a, uint8_t p, uint8_t r, uint8_t object, uint8_t env, uint8_t in_agent, uint8_t result) {
  xpmc_last_error.agent = a;
  xpmc_last_error.program = p;
  xpmc_last_error.rule = r;
  xpmc_last_error.object = object;
  xpmc_last_error.env = env;
  xpmc_last_error.in_agent = in_agent;
  return result;
}

/* Takes back the operations from q (a count, then the operations) up to
 * `done`: what an agent did before its step failed. Counts wrap as
 * uint8_t, so the order of taking back does not matter. */
static void undo(xpmc_config_t *c, const uint8_t *q, const uint8_t *done) {
  ++q;
  while (q < done) {
    const uint8_t take = XPMC_READ8(q + 1);
    const uint8_t give = XPMC_READ8(q + 2);
    if (take != XPMC_E_CELL) ++c->counts[take];
    if (give != XPMC_E_CELL) --c->counts[give];
    q += 3;
  }
}

/* Section 5, step 2: choice i's agent runs its chosen program rule by rule against
 * the environments as earlier agents left them. Its own objects were
 * checked at the choice, and only it changes them. On failure, what it
 * did is taken back. */
static uint8_t execute(xpmc_config_t *c, uint8_t i) {
  const uint8_t a = chosen_agent[i];
  const uint8_t *pair = chosen_pair[i];
  const uint8_t *const first = OPS_OF(pair);
  const uint8_t *q = first;
  uint8_t n = XPMC_NEXT8(q);
  while (n-- != 0) {
    const uint8_t *const op = q;
    const uint8_t rule = XPMC_NEXT8(q);
    const uint8_t take = XPMC_NEXT8(q);
    const uint8_t give = XPMC_NEXT8(q);
    uint8_t cell = 0xffu, result = XPMC_FINISHED;
    if (take != XPMC_E_CELL) {
      if (c->counts[take] == 0) {
        cell = take;
        result = XPMC_ERROR;
      } else {
        --c->counts[take];
      }
    }
    if (result == XPMC_FINISHED && give != XPMC_E_CELL) {
      if (c->counts[give] == 0xffu) {
        if (take != XPMC_E_CELL) ++c->counts[take];
        cell = give;
        result = XPMC_OVERFLOW;
      } else {
        ++c->counts[give];
      }
    }
    if (result != XPMC_FINISHED) {
      undo(c, first, op);
      return fail(a, chosen_program[i], rule, XPMC_READ8(&xpmc_cell_object[cell]), XPMC_READ8(&xpmc_cell_env[cell]),
                  0, result);
    }
  }
  chosen_from[i] = c->content[a];
  c->content[a] = (XPMC_CHOICE_INDEX_T)XPMC_READ_LE16(pair);
  return XPMC_FINISHED;
}

/* A colony's halted flag while a step runs: 2 marks "halted by this step",
 * which becomes 1 when the step finishes and 0 when it does not. */
static void settle_halted(xpmc_config_t *c, uint8_t finished) {
  uint8_t col;
  for (col = 0; col < XPMC_COLONIES; ++col) {
    if (c->halted[col] == 2) c->halted[col] = finished;
  }
}

uint8_t xpmc_step(xpmc_config_t *config, xpmc_below_fn below, void *context) {
  uint8_t col, a, i, chosen = 0, acted = 0;
  if (config->status == XPMC_STATUS_ERROR) return XPMC_ERROR;
  if (config->status == XPMC_STATUS_OVERFLOW) return XPMC_OVERFLOW;
  for (col = 0; col < XPMC_COLONIES; ++col) {
    const uint8_t first = XPMC_READ8(&xpmc_colonies[col].first_agent);
    const uint8_t end = (uint8_t)(first + XPMC_READ8(&xpmc_colonies[col].agent_count));
    const uint8_t start = chosen;
    if (config->halted[col]) continue; /* Lulu skips a halted colony for good */
    /* 1. choice, on one snapshot: each agent among its applicable programs,
     *    in program order; the drawn one is among the first XPMC_CANDIDATES
     *    kept, or the walk goes again to find it */
    for (a = first; a < end; ++a) {
      const uint8_t *from = xpmc_choices + config->content[a] + 1;
      const uint8_t n_candidates = XPMC_NEXT8(from);
      uint8_t pick = 0xffu, k, g = XPMC_NEXT8(from);
      if (g != 0) { /* the gate: with all these cells empty, no candidate applies */
        uint8_t open = 0;
        while (g-- != 0) open |= config->counts[XPMC_NEXT8(from)];
        if (!open) continue;
      }
    walk:
      {
        const uint8_t *q = from;
        uint8_t n = n_candidates;
        k = 0;
        while (n-- != 0) {
          const uint8_t p = XPMC_NEXT8(q);
          const uint8_t m = XPMC_NEXT8(q);
          const uint8_t *pair;
          if (m == 0) { /* one variant, its check first */
            uint8_t t = XPMC_NEXT8(q), fits = 1;
            while (t-- != 0) {
              const uint8_t need = XPMC_NEXT8(q); /* minus one */
              if (config->counts[XPMC_NEXT8(q)] <= need) fits = 0;
            }
            pair = q;
            q += 4;
            if (!fits) continue;
          } else {
            /* the selection: a checking rule's alternative where its first
             * rule's swap finds nothing; variant v's pair is at 4 v */
            uint8_t j;
            uint16_t step = 4, offset = 0;
            for (j = 0; j < m; ++j, step = (uint16_t)(step << 1)) {
              if (config->counts[XPMC_NEXT8(q)] == 0) offset = (uint16_t)(offset + step);
            }
            pair = q + offset;
            q += step; /* 4 << m */
            if (XPMC_READ_LE16(pair) == XPMC_NO_CONTENT || !takes_fit(config, OPS_OF(pair))) continue;
          }
          if (pick == 0xffu) {
            if (k < XPMC_CANDIDATES) {
              candidate_program[k] = p;
              candidate_pair[k] = pair;
            }
          } else if (k == pick) {
            chosen_program[chosen] = p;
            chosen_pair[chosen] = pair;
            break;
          }
          ++k;
        }
      }
      if (pick != 0xffu) {
        chosen_agent[chosen++] = a;
        continue;
      }
      if (k == 0) continue;
      pick = below(context, k);
      if (pick >= XPMC_CANDIDATES) goto walk; /* past the ones kept */
      chosen_agent[chosen] = a;
      chosen_program[chosen] = candidate_program[pick];
      chosen_pair[chosen++] = candidate_pair[pick];
    }
    if (chosen == start) {
      if (XPMC_COLONIES > 1) config->halted[col] = 2;
      continue;
    }
    acted = 1;
    /* 2. execution, agents in order */
    for (i = start; i < chosen; ++i) {
      const uint8_t result = execute(config, i);
      if (result != XPMC_FINISHED) {
        /* the configuration as it was: what earlier agents did is taken back */
        while (i-- != 0) {
          const uint8_t *const ops = OPS_OF(chosen_pair[i]);
          undo(config, ops, ops + 1 + 3 * XPMC_READ8(ops));
          config->content[chosen_agent[i]] = chosen_from[i];
        }
        if (XPMC_COLONIES > 1) settle_halted(config, 0);
        config->status = result == XPMC_OVERFLOW ? XPMC_STATUS_OVERFLOW : XPMC_STATUS_ERROR;
        return result;
      }
    }
  }
  if (XPMC_COLONIES > 1) settle_halted(config, acted);
  return acted ? XPMC_FINISHED : XPMC_HALTED; /* halted: nothing changed */
}

/* --- the robot's loop (section 7) ----------------------------------------- */

void xpmc_robot_init(xpmc_robot_t *robot) {
  uint8_t i;
  xpmc_config_init(&robot->config);
  robot->led = 0;
  robot->motion = 0;
  robot->stopped = 0;
  for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) robot->message[i] = 0;
}

uint8_t xpmc_robot_done(const xpmc_robot_t *robot) {
  return robot->stopped || robot->config.status != XPMC_RUNNING;
}

uint8_t xpmc_robot_receive(xpmc_robot_t *robot, const uint8_t bits[XPMC_MESSAGE_BYTES]) {
  uint8_t i;
  for (i = 0; i < receivable_count; ++i) {
    const uint8_t o = XPMC_READ8(&xpmc_receivable[i].object);
    const uint8_t cell = XPMC_READ8(&xpmc_receivable[i].cell);
    if (!((bits[o >> 3] >> (o & 7u)) & 1u)) continue;
    if (robot->config.counts[cell] == 0xffu) {
      robot->config.status = XPMC_STATUS_OVERFLOW;
      return fail(0xffu, 0xffu, 0xffu, o, XPMC_IN_ENV, 0, XPMC_OVERFLOW);
    }
    ++robot->config.counts[cell];
  }
  return XPMC_FINISHED;
}

uint8_t xpmc_robot_requested(const xpmc_robot_t *robot, uint8_t k) {
  const uint8_t a = XPMC_READ8(&xpmc_answerables[k].agent);
  const uint8_t request = XPMC_READ8(&xpmc_answerables[k].request);
  const uint8_t *bytes = content_bytes(a, CONTENT_NUMBER(&robot->config, a));
  uint8_t i;
  for (i = 0; i < AGENT_CAPACITY(a); ++i) {
    if (XPMC_READ8(&bytes[i]) == request) return 1;
  }
  return 0;
}

void xpmc_robot_answer(xpmc_robot_t *robot, uint8_t agent, uint8_t response) {
  uint8_t objects[XPMC_MAX_CAPACITY];
  const uint8_t capacity = AGENT_CAPACITY(agent);
  uint8_t k, i, j;
  xpmc_agent_objects(&robot->config, agent, objects);
  for (k = 0; k < answerable_count; ++k) {
    const uint8_t first = XPMC_READ8(&xpmc_answerables[k].first_response);
    const uint8_t n = XPMC_READ8(&xpmc_answerables[k].response_count);
    uint8_t request, answers = 0;
    if (XPMC_READ8(&xpmc_answerables[k].agent) != agent) continue;
    for (i = 0; i < n; ++i) answers = answers || XPMC_READ8(&xpmc_responses[first + i]) == response;
    if (!answers) continue;
    request = XPMC_READ8(&xpmc_answerables[k].request);
    for (i = 0; i < capacity; ++i) {
      if (objects[i] == request) objects[i] = response;
    }
  }
  for (i = 1; i < capacity; ++i) { /* sorted again */
    const uint8_t x = objects[i];
    for (j = i; j > 0 && objects[j - 1] > x; --j) objects[j] = objects[j - 1];
    objects[j] = x;
  }
  /* its number: the export put every answer's content among the agent's */
  for (k = 0; k < XPMC_READ8(&xpmc_agents[agent].content_count); ++k) {
    const uint8_t *bytes = content_bytes(agent, k);
    for (i = 0; i < capacity && XPMC_READ8(&bytes[i]) == objects[i]; ++i) {
    }
    if (i == capacity) {
      robot->config.content[agent] =
          XPMC_READ_SIZED(&xpmc_content_choices[(uint16_t)(AGENT_FIRST_CONTENT(agent) + k)]);
      return;
    }
  }
  robot->config.status = XPMC_STATUS_ERROR; /* tables that do not belong to this runtime */
  fail(agent, 0xffu, 0xffu, response, 0xffu, 1, XPMC_ERROR);
}

uint8_t xpmc_robot_tick(xpmc_robot_t *robot, xpmc_below_fn below, void *context) {
  uint8_t result;
  xpmc_config_t *c = &robot->config;
  if (robot->stopped) return XPMC_HALTED;
  if (c->status != XPMC_RUNNING) return c->status == XPMC_STATUS_OVERFLOW ? XPMC_OVERFLOW : XPMC_ERROR;
  /* 3. END in out_global_env: what is there becomes the message, and
   *    out_global_env is emptied; otherwise the last message goes again */
#if XPMC_END_CELL != XPMC_NO_CELL
  if (c->counts[XPMC_END_CELL] != 0) {
    const uint8_t sendable_count = XPMC_SENDABLE;
    uint8_t i;
    for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) robot->message[i] = 0;
    for (i = 0; i < sendable_count; ++i) {
      const uint8_t o = XPMC_READ8(&xpmc_sendable[i].object);
      if (c->counts[XPMC_READ8(&xpmc_sendable[i].cell)] != 0) robot->message[o >> 3] |= (uint8_t)(1u << (o & 7u));
    }
    for (i = XPMC_OUT_FIRST_CELL; i < cell_count; ++i) c->counts[i] = 0;
  }
#endif
  /* 4. one colony step; after halted or error the robot stops for good */
  result = xpmc_step(c, below, context);
  if (result == XPMC_HALTED) {
    robot->stopped = 1;
    robot->led = 2;    /* green */
    robot->motion = 0; /* stop */
    return result;
  }
  if (result != XPMC_FINISHED) {
    robot->led = 1; /* red */
    robot->motion = 0;
    return result;
  }
  /* 5. the motors and the LED: what the output agents' contents mean */
#if XPMC_MOTION_AGENT != 0xff
  {
    const uint8_t meaning = XPMC_READ8(&xpmc_motion_of[CONTENT_NUMBER(c, XPMC_MOTION_AGENT)]);
    if (meaning != 0xffu) robot->motion = meaning;
  }
#endif
#if XPMC_LED_AGENT != 0xff
  {
    const uint8_t meaning = XPMC_READ8(&xpmc_led_of[CONTENT_NUMBER(c, XPMC_LED_AGENT)]);
    if (meaning != 0xffu) robot->led = meaning;
  }
#endif
  return result;
}
