/* The xpmc firmware runtime (xpmc_runtime.h): choice then execution, as
 * semantics.md sections 4 to 7 fix them for mode lulu. */
#include "xpmc_runtime.h"

#include <string.h>

xpmc_error_t xpmc_last_error;

/* The configuration a step works on; the caller's stays as it was until
 * the step has finished, so that an error step can leave it untouched. */
static xpmc_config_t work;
/* Table sizes as variables: a loop over an empty table stays free of
 * always-false comparison warnings. */
static const uint8_t receivable_count = XPMC_RECEIVABLE;
static const uint8_t answerable_count = XPMC_ANSWERABLE;
static const uint8_t cell_count = XPMC_CELLS;
#if XPMC_QUICK_TEST
static const uint8_t tracked_count = XPMC_TRACKED_CELLS;
#endif
/* Each agent's choice: its program (0xff: none) and which rules take their
 * alternative (bit r). */
static uint8_t chosen_program[XPMC_AGENTS];
static uint16_t chosen_alternatives[XPMC_AGENTS];
/* The first applicable programs of the agent choosing now, kept so that
 * the drawn one need not be searched for again. */
#ifndef XPMC_CANDIDATES
#define XPMC_CANDIDATES 8u
#endif
static uint8_t candidate_program[XPMC_CANDIDATES];
static uint16_t candidate_alternatives[XPMC_CANDIDATES];

#define RULE_FLAGS(r) XPMC_READ8(&xpmc_rules[r].flags)
#define AGENT_FIRST_RULE(a) XPMC_READ16(&xpmc_agents[a].first_rule)
#define AGENT_PROGRAMS(a) XPMC_READ8(&xpmc_agents[a].program_count)
#define AGENT_FIRST_SLOT(a) XPMC_READ8(&xpmc_agents[a].first_slot)
#define AGENT_CAPACITY(a) XPMC_READ8(&xpmc_agents[a].capacity)

void xpmc_config_init(xpmc_config_t *config) {
  uint8_t i;
  for (i = 0; i < XPMC_SLOTS; ++i) config->slots[i] = XPMC_READ8(&xpmc_initial_slots[i]);
  for (i = 0; i < cell_count; ++i) config->counts[i] = XPMC_READ8(&xpmc_initial_counts[i]);
  for (i = 0; i < XPMC_COLONIES; ++i) config->halted[i] = 0;
  config->status = XPMC_RUNNING;
}

static uint8_t holds(const uint8_t *slots, uint8_t capacity, uint8_t object) {
  uint8_t i;
  for (i = 0; i < capacity; ++i) {
    if (slots[i] == object) return 1;
  }
  return 0;
}

static uint8_t count_in(const uint8_t *items, uint8_t n, uint8_t object) {
  uint8_t i, k = 0;
  for (i = 0; i < n; ++i) k += items[i] == object;
  return k;
}

/* Whether a swap's right side is in its environment (always, for e). */
static uint8_t present(uint8_t take, const xpmc_config_t *c) {
  return take == XPMC_E_CELL || (take != XPMC_NO_CELL && c->counts[take] != 0);
}

/* Section 4, mode lulu: selects every rule of program p of agent a on the
 * snapshot `c` (a checking rule's alternative when its first rule is a
 * swap whose right side is absent), then checks the aggregate. Sets
 * *alternatives; returns whether the program is applicable. */
static uint8_t applicable(uint8_t a, uint8_t p, const xpmc_config_t *c, uint16_t *alternatives) {
  uint8_t lhs[XPMC_MAX_CAPACITY];
  uint8_t cells[XPMC_MAX_CAPACITY];
  const uint8_t capacity = AGENT_CAPACITY(a);
  const uint8_t *slots = c->slots + AGENT_FIRST_SLOT(a);
  const uint16_t first = (uint16_t)(AGENT_FIRST_RULE(a) + (uint16_t)p * capacity);
  uint8_t r, nl = 0, nc = 0;
  *alternatives = 0;
  for (r = 0; r < capacity; ++r) {
    const uint16_t index = XPMC_READ_INDEX(&xpmc_program_rules[first + r]);
    const xpmc_rule_t *rule = &xpmc_rules[index];
    const uint8_t flags = RULE_FLAGS(index);
    const xpmc_simple_rule_t *selected = &rule->first;
    uint8_t swap = flags & XPMC_RULE_SWAP;
    const uint8_t lhs1 = XPMC_READ8(&rule->first.lhs);
    const uint8_t take1 = XPMC_READ8(&rule->first.take);
    if (!(flags & XPMC_RULE_CHECKING)) {
      if (!holds(slots, capacity, lhs1)) return 0;
      if (swap && !present(take1, c)) return 0;
    } else {
      const uint8_t lhs2 = XPMC_READ8(&rule->alternative.lhs);
      if (!holds(slots, capacity, lhs1) && !holds(slots, capacity, lhs2)) return 0;
      /* Lulu's quirk: the first rule stays selected unless it is a swap
       * whose right side is absent, even when its left side is missing. */
      if (swap && !present(take1, c)) {
        const uint8_t swap2 = flags & XPMC_RULE_ALT_SWAP;
        if (swap2 && !present(XPMC_READ8(&rule->alternative.take), c)) return 0;
        selected = &rule->alternative;
        swap = swap2;
        *alternatives |= (uint16_t)(1u << r);
      }
    }
    lhs[nl++] = XPMC_READ8(&selected->lhs);
    if (swap) {
      const uint8_t take = XPMC_READ8(&selected->take);
      if (take != XPMC_E_CELL) cells[nc++] = take;
    }
  }
  /* the selected left sides, with multiplicity, fit the agent ... */
  for (r = 0; r < nl; ++r) {
    if (count_in(lhs, r, lhs[r]) != 0) continue;
    if (count_in(slots, capacity, lhs[r]) < count_in(lhs + r, (uint8_t)(nl - r), lhs[r])) return 0;
  }
  /* ... and the right sides they take fit their environments */
  for (r = 0; r < nc; ++r) {
    if (count_in(cells, r, cells[r]) != 0) continue;
    if (cells[r] == XPMC_NO_CELL || c->counts[cells[r]] < count_in(cells + r, (uint8_t)(nc - r), cells[r])) return 0;
  }
  return 1;
}

#if XPMC_QUICK_TEST
/* The bits (xpmc_agent_bits) of the objects agent a holds. */
static xpmc_mask_t held_bits(uint8_t a, const xpmc_config_t *c) {
  const uint8_t capacity = AGENT_CAPACITY(a);
  const uint8_t *slots = c->slots + AGENT_FIRST_SLOT(a);
  const uint8_t *bits = xpmc_agent_bits + (uint16_t)a * XPMC_OBJECTS;
  xpmc_mask_t have = 0;
  uint8_t k;
  for (k = 0; k < capacity; ++k) {
    const uint8_t b = XPMC_READ8(&bits[slots[k]]);
    if (b != 0xffu) have |= (xpmc_mask_t)((xpmc_mask_t)1 << b);
  }
  return have;
}

/* The bits (xpmc_tracked_cells) of the cells that are not empty. */
static xpmc_cell_mask_t cell_bits(const xpmc_config_t *c) {
  xpmc_cell_mask_t present = 0, bit = 1;
  uint8_t i;
  for (i = 0; i < tracked_count; ++i, bit = (xpmc_cell_mask_t)(bit << 1)) {
    if (c->counts[XPMC_READ8(&xpmc_tracked_cells[i])] != 0) present |= bit;
  }
  return present;
}

/* The quick test: program g's plain rules' objects are in the agent and the
 * objects its plain swaps take are in their environments. */
static uint8_t may_apply(uint16_t g, xpmc_mask_t have, xpmc_cell_mask_t present) {
  if ((xpmc_mask_t)(XPMC_READ_MASK(&xpmc_program_need[g]) & ~have) != 0) return 0;
  return (xpmc_cell_mask_t)(XPMC_READ_MASK(&xpmc_program_cells[g]) & ~present) == 0;
}

#endif

/* Whether program p of agent a, which has no checking rule and whose left
 * sides the agent holds, finds what it takes in the environments. */
static uint8_t takes_fit(uint16_t g, const xpmc_config_t *c) {
  const uint16_t first = XPMC_READ16(&xpmc_program_takes[g].first);
  const uint8_t n = XPMC_READ8(&xpmc_program_takes[g].count);
  uint8_t i;
  for (i = 0; i < n; ++i) {
    const uint8_t cell = XPMC_READ8(&xpmc_take_pairs[2 * (first + i)]);
    if (cell == XPMC_NO_CELL || c->counts[cell] < XPMC_READ8(&xpmc_take_pairs[2 * (first + i) + 1])) return 0;
  }
  return 1;
}

/* The index of agent a's content among its indexed ones (binary search),
 * or -1: not indexed or not there. */
static int16_t find_content(uint8_t a, const uint8_t *slots, uint8_t capacity) {
  const uint16_t base = XPMC_READ16(&xpmc_agent_contents[a].first);
  int16_t lo = 0, hi = (int16_t)XPMC_READ8(&xpmc_agent_contents[a].count) - 1;
  while (lo <= hi) {
    const int16_t mid = (int16_t)((lo + hi) / 2);
    const uint8_t *content = xpmc_contents + (uint16_t)(base + (uint16_t)mid) * XPMC_MAX_CAPACITY;
    int8_t order = 0;
    uint8_t i;
    for (i = 0; i < capacity && order == 0; ++i) {
      const uint8_t x = XPMC_READ8(&content[i]);
      order = slots[i] < x ? -1 : slots[i] > x ? 1 : 0;
    }
    if (order == 0) return (int16_t)(base + (uint16_t)mid);
    if (order < 0) {
      hi = (int16_t)(mid - 1);
    } else {
      lo = (int16_t)(mid + 1);
    }
  }
  return -1;
}

/* Agent a's applicable programs on `work`, in program order: returns how
 * many there are, keeping the first XPMC_CANDIDATES; with pick != 0xff,
 * stops at the pick-th one instead, into *program and *alternatives. Only
 * the programs its content can run are looked at (the content index); a
 * content not indexed has every program looked at, quickly tested first. */
static uint8_t scan(uint8_t a, uint8_t pick, uint8_t *program, uint16_t *alternatives) {
  const uint8_t capacity = AGENT_CAPACITY(a);
  const uint16_t first_program = XPMC_READ16(&xpmc_agents[a].first_program);
  const int16_t content = find_content(a, work.slots + AGENT_FIRST_SLOT(a), capacity);
  uint8_t i, n, k = 0;
  uint16_t from = 0;
#if XPMC_QUICK_TEST
  xpmc_mask_t have = 0;
  xpmc_cell_mask_t present_cells = 0;
#endif
  if (content >= 0) {
    from = XPMC_READ16(&xpmc_content_candidates[content].first);
    n = XPMC_READ8(&xpmc_content_candidates[content].count);
  } else {
    n = AGENT_PROGRAMS(a);
#if XPMC_QUICK_TEST
    have = held_bits(a, &work);
    present_cells = cell_bits(&work);
#endif
  }
  for (i = 0; i < n; ++i) {
    uint8_t p, ok;
    uint16_t alt = 0;
    if (content >= 0) {
      p = XPMC_READ8(&xpmc_candidate_programs[from + i]);
      ok = XPMC_READ8(&xpmc_program_takes[first_program + p].count) != 0xffu
               ? takes_fit((uint16_t)(first_program + p), &work)
               : applicable(a, p, &work, &alt);
    } else {
      p = i;
#if XPMC_QUICK_TEST
      ok = may_apply((uint16_t)(first_program + p), have, present_cells) && applicable(a, p, &work, &alt);
#else
      ok = applicable(a, p, &work, &alt); /* a content no index has: not reachable, checked all the same */
#endif
    }
    if (!ok) continue;
    if (pick == 0xffu) {
      if (k < XPMC_CANDIDATES) {
        candidate_program[k] = p;
        candidate_alternatives[k] = alt;
      }
    } else if (k == pick) {
      *program = p;
      *alternatives = alt;
      return k;
    }
    ++k;
  }
  return k;
}

static void sort_slots(uint8_t *slots, uint8_t n) {
  uint8_t i, j;
  for (i = 1; i < n; ++i) {
    const uint8_t x = slots[i];
    for (j = i; j > 0 && slots[j - 1] > x; --j) slots[j] = slots[j - 1];
    slots[j] = x;
  }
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

/* Section 5, step 2: agent a runs its chosen program rule by rule against
 * `c` as earlier agents left it. */
static uint8_t execute(uint8_t a, xpmc_config_t *c) {
  const uint8_t p = chosen_program[a];
  const uint8_t capacity = AGENT_CAPACITY(a);
  uint8_t *slots = c->slots + AGENT_FIRST_SLOT(a);
  const uint16_t first = (uint16_t)(AGENT_FIRST_RULE(a) + (uint16_t)p * capacity);
  uint8_t r, k;
  for (r = 0; r < capacity; ++r) {
    const uint16_t index = XPMC_READ_INDEX(&xpmc_program_rules[first + r]);
    const uint8_t flags = RULE_FLAGS(index);
    const uint8_t alt = (uint8_t)((chosen_alternatives[a] >> r) & 1u);
    const xpmc_simple_rule_t *s = alt ? &xpmc_rules[index].alternative : &xpmc_rules[index].first;
    const uint8_t swap = alt ? (flags & XPMC_RULE_ALT_SWAP) : (flags & XPMC_RULE_SWAP);
    const uint8_t lhs = XPMC_READ8(&s->lhs);
    const uint8_t rhs = XPMC_READ8(&s->rhs);
    for (k = 0; k < capacity && slots[k] != lhs; ++k) {
    }
    if (k == capacity) return fail(a, p, r, lhs, XPMC_READ8(&s->env), 1, XPMC_ERROR);
    if (swap) {
      const uint8_t take = XPMC_READ8(&s->take);
      const uint8_t give = XPMC_READ8(&s->give);
      if (take != XPMC_E_CELL) {
        if (take == XPMC_NO_CELL || c->counts[take] == 0) return fail(a, p, r, rhs, XPMC_READ8(&s->env), 0, XPMC_ERROR);
        --c->counts[take];
      }
      if (give != XPMC_E_CELL) {
        if (c->counts[give] == 0xffu) return fail(a, p, r, lhs, XPMC_READ8(&s->env), 0, XPMC_OVERFLOW);
        ++c->counts[give];
      }
    }
    slots[k] = rhs;
  }
  sort_slots(slots, capacity);
  return XPMC_FINISHED;
}

uint8_t xpmc_step(xpmc_config_t *config, xpmc_below_fn below, void *context) {
  uint8_t col, a, acted = 0;
  if (config->status == XPMC_STATUS_ERROR) return XPMC_ERROR;
  if (config->status == XPMC_STATUS_OVERFLOW) return XPMC_OVERFLOW;
  memcpy(&work, config, sizeof work);
  for (col = 0; col < XPMC_COLONIES; ++col) {
    const uint8_t first = XPMC_READ8(&xpmc_colonies[col].first_agent);
    const uint8_t end = (uint8_t)(first + XPMC_READ8(&xpmc_colonies[col].agent_count));
    uint8_t any = 0;
    if (work.halted[col]) continue; /* Lulu skips a halted colony for good */
    /* 1. choice, on one snapshot: each agent among its applicable programs */
    for (a = first; a < end; ++a) {
      uint8_t p, k, pick;
      uint16_t alternatives = 0;
      chosen_program[a] = 0xffu;
      k = scan(a, 0xffu, &p, &alternatives);
      if (k == 0) continue;
      pick = below(context, k);
      if (pick < XPMC_CANDIDATES) {
        p = candidate_program[pick];
        alternatives = candidate_alternatives[pick];
      } else { /* past the ones kept: look again */
        scan(a, pick, &p, &alternatives);
      }
      chosen_program[a] = p;
      chosen_alternatives[a] = alternatives;
      any = 1;
    }
    if (!any) {
      if (XPMC_COLONIES > 1) work.halted[col] = 1;
      continue;
    }
    acted = 1;
    /* 2. execution, agents in order */
    for (a = first; a < end; ++a) {
      uint8_t result;
      if (chosen_program[a] == 0xffu) continue;
      result = execute(a, &work);
      if (result != XPMC_FINISHED) {
        config->status = result == XPMC_OVERFLOW ? XPMC_STATUS_OVERFLOW : XPMC_STATUS_ERROR;
        return result;
      }
    }
  }
  if (!acted) return XPMC_HALTED;
  memcpy(config, &work, sizeof work);
  return XPMC_FINISHED;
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
  return holds(robot->config.slots + AGENT_FIRST_SLOT(a), AGENT_CAPACITY(a), XPMC_READ8(&xpmc_answerables[k].request));
}

void xpmc_robot_answer(xpmc_robot_t *robot, uint8_t agent, uint8_t response) {
  uint8_t k, i;
  uint8_t *slots = robot->config.slots + AGENT_FIRST_SLOT(agent);
  const uint8_t capacity = AGENT_CAPACITY(agent);
  for (k = 0; k < answerable_count; ++k) {
    const uint8_t first = XPMC_READ8(&xpmc_answerables[k].first_response);
    const uint8_t n = XPMC_READ8(&xpmc_answerables[k].response_count);
    uint8_t request, answers = 0;
    if (XPMC_READ8(&xpmc_answerables[k].agent) != agent) continue;
    for (i = 0; i < n; ++i) answers = answers || XPMC_READ8(&xpmc_responses[first + i]) == response;
    if (!answers) continue;
    request = XPMC_READ8(&xpmc_answerables[k].request);
    for (i = 0; i < capacity; ++i) {
      if (slots[i] == request) slots[i] = response;
    }
  }
  sort_slots(slots, capacity);
}

/* The output module: the objects of an output agent, in slot order, the
 * last one that means something winning; without one the value stays. */
static uint8_t output(const xpmc_config_t *c, uint8_t agent, const xpmc_output_t *table, uint8_t entries,
                      uint8_t value) {
  uint8_t k, i;
  const uint8_t *slots;
  if (agent == 0xffu) return value;
  slots = c->slots + AGENT_FIRST_SLOT(agent);
  for (k = 0; k < AGENT_CAPACITY(agent); ++k) {
    for (i = 0; i < entries; ++i) {
      if (slots[k] == XPMC_READ8(&table[i].object)) value = XPMC_READ8(&table[i].meaning);
    }
  }
  return value;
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
  /* 5. the motors and the LED */
  robot->motion = output(c, XPMC_MOTION_AGENT, xpmc_motion_objects, XPMC_MOTION_OBJECTS, robot->motion);
  robot->led = output(c, XPMC_LED_AGENT, xpmc_led_objects, XPMC_LED_OBJECTS, robot->led);
  return result;
}
