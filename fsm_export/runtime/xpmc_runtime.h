/* The xpmc firmware runtime: one step of a P colony or P swarm in mode lulu
 * (semantics.md sections 4 to 6) and one tick of a robot's control loop
 * (section 7, steps 1 to 5) over the tables `xpmc export firmware` writes
 * (xpmc_model.h, xpmc_model.c). C99, static memory only, uint8_t counts.
 *
 * The step draws its random choices through a function the caller gives:
 * for each colony in order that is not halted, for each of its agents in
 * order that has k >= 1 applicable programs, one draw below(k), the index
 * of the chosen program among the agent's applicable ones in program
 * order. xpmc's own simulator draws the same way, which is how the tests
 * run both side by side on the same draws (docs/firmware.md). */
#ifndef XPMC_RUNTIME_H
#define XPMC_RUNTIME_H

#include <stdint.h>

#include "xpmc_model.h"

#ifdef __AVR__
#include <avr/pgmspace.h>
#define XPMC_FLASH PROGMEM
#define XPMC_READ8(p) pgm_read_byte(p)
#define XPMC_READ16(p) pgm_read_word(p)
#define XPMC_READ_INDEX(p) (sizeof(xpmc_rule_index_t) == 1 ? pgm_read_byte(p) : pgm_read_word(p))
#define XPMC_READ_MASK(p) \
  (sizeof(*(p)) == 1 ? pgm_read_byte(p) : sizeof(*(p)) == 2 ? pgm_read_word(p) : pgm_read_dword(p))
#else
#define XPMC_FLASH
#define XPMC_READ8(p) (*(const uint8_t *)(p))
#define XPMC_READ16(p) (*(const uint16_t *)(p))
#define XPMC_READ_INDEX(p) (*(p))
#define XPMC_READ_MASK(p) (*(p))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* A count cell that does not exist (the object never gets into that
 * environment) and the environment's own `e` (always there, never counted). */
#define XPMC_NO_CELL 0xffu
#define XPMC_E_CELL 0xfeu

/* Step and tick results. */
#define XPMC_FINISHED 0u
#define XPMC_HALTED 1u
#define XPMC_ERROR 2u
#define XPMC_OVERFLOW 3u /* a count would pass 255: the uint8_t cannot hold it */

/* xpmc_config_t.status */
#define XPMC_RUNNING 0u
#define XPMC_STATUS_ERROR 1u
#define XPMC_STATUS_OVERFLOW 2u

/* xpmc_rule_t.flags */
#define XPMC_RULE_SWAP 1u        /* the first rule exchanges with an environment */
#define XPMC_RULE_CHECKING 2u    /* first / alternative */
#define XPMC_RULE_ALT_SWAP 4u    /* the alternative exchanges with an environment */

typedef struct {
  uint8_t lhs;  /* the agent's object */
  uint8_t rhs;  /* what it becomes (evolution) or is swapped for */
  uint8_t env;  /* swap: the environment (colonies, then global, IN, OUT) */
  uint8_t take; /* swap: the count cell of rhs in env, XPMC_E_CELL or XPMC_NO_CELL */
  uint8_t give; /* swap: the count cell of lhs in env, or XPMC_E_CELL */
} xpmc_simple_rule_t;

typedef struct {
  uint8_t flags;
  xpmc_simple_rule_t first;
  xpmc_simple_rule_t alternative;
} xpmc_rule_t;

typedef XPMC_RULE_INDEX_T xpmc_rule_index_t;

typedef XPMC_MASK_T xpmc_mask_t;
typedef XPMC_CELL_MASK_T xpmc_cell_mask_t;

typedef struct {
  uint16_t first_rule;   /* program p's rules: xpmc_program_rules[first_rule + p * capacity], capacity of them */
  uint16_t first_program; /* program p's needed objects: xpmc_program_need[first_program + p] */
  uint8_t program_count;
  uint8_t first_slot;    /* its objects in xpmc_config_t.slots */
  uint8_t capacity;
} xpmc_agent_t;

typedef struct {
  uint8_t first_agent;
  uint8_t agent_count;
} xpmc_colony_t;

/* A run of entries in another table. */
typedef struct {
  uint16_t first;
  uint8_t count;
} xpmc_span_t;

/* A request an input agent may hold and the answers it may get. */
typedef struct {
  uint8_t agent;
  uint8_t request;
  uint8_t first_response; /* into xpmc_responses */
  uint8_t response_count;
  uint8_t sensor;         /* XPMC_SENSOR_*: how the Kilobot glue answers it */
} xpmc_answerable_t;

#define XPMC_SENSOR_CUSTOM 0u        /* a profile's own input: xpmc_custom_answer() */
#define XPMC_SENSOR_DISTANCE_ALL 1u  /* d_all: S_all when a neighbour is close, else B_all */
#define XPMC_SENSOR_DISTANCE_NEXT 2u /* d_next: S_i or B_i for the next neighbour i, B_all with none */
#define XPMC_SENSOR_LIGHT 3u         /* l: l_S below the threshold, else l_B */
#define XPMC_SENSOR_TIMER_START 4u   /* t_start: T_ON */
#define XPMC_SENSOR_TIMER_FIRE 5u    /* T_ON: T_I */

/* (object, meaning) pairs of the output module; meanings as xpmc's Motion
 * (stop, straight, left, right) and Colour (off, red, green, blue, white). */
typedef struct {
  uint8_t object;
  uint8_t meaning;
} xpmc_output_t;

/* (object, count cell) pairs: what messages bring into in_global_env and
 * what END sends from out_global_env. */
typedef struct {
  uint8_t object;
  uint8_t cell;
} xpmc_travel_t;

/* A configuration (semantics.md section 5): every agent's objects, sorted;
 * the counts of the objects that can be in each environment; the halted
 * flag of each colony of a swarm; the status. */
typedef struct {
  uint8_t slots[XPMC_SLOTS_ALLOC];
  uint8_t counts[XPMC_CELLS_ALLOC];
  uint8_t halted[XPMC_COLONIES];
  uint8_t status;
} xpmc_config_t;

/* Where the last error step failed (semantics.md section 5, step 2). */
typedef struct {
  uint8_t agent;
  uint8_t program;
  uint8_t rule;
  uint8_t object;
  uint8_t env;
  uint8_t in_agent; /* 1: the object was missing from the agent; 0: from env */
} xpmc_error_t;

/* What the exported files say was verified (xpmc_model.c). */
typedef struct {
  uint8_t model_hash[8]; /* XXH3-64 of the expanded model's canonical text, most significant byte first */
  uint8_t verified;      /* 1: every property held; 0: exported with --unverified */
  uint16_t properties;
  uint16_t holds;
  uint16_t violated;
  uint16_t inconclusive;
} xpmc_stamp_t;

/* Uniform in [0, bound), bound >= 1. */
typedef uint8_t (*xpmc_below_fn)(void *context, uint8_t bound);

/* The tables (xpmc_model.c). */
extern const xpmc_rule_t xpmc_rules[] XPMC_FLASH;            /* each distinct rule once */
extern const xpmc_rule_index_t xpmc_program_rules[] XPMC_FLASH; /* every program's rules, as indices */
extern const xpmc_agent_t xpmc_agents[] XPMC_FLASH;
extern const xpmc_colony_t xpmc_colonies[] XPMC_FLASH;
extern const uint8_t xpmc_agent_bits[] XPMC_FLASH;        /* [agent * XPMC_OBJECTS + object]: its bit, or 0xff */
extern const xpmc_mask_t xpmc_program_need[] XPMC_FLASH;   /* the bits of the objects a program's plain rules need */
extern const xpmc_cell_mask_t xpmc_program_cells[] XPMC_FLASH; /* the bits of the cells its plain swaps take from */
extern const uint8_t xpmc_tracked_cells[] XPMC_FLASH;      /* the cell of each such bit */
/* The content index: per agent its possible contents (xpmc_contents, capacity
 * bytes each, sorted; count 0: not indexed), per content the programs that
 * can be applicable there, and per program without checking rules the
 * (cell, count) pairs it takes (count 0xff: it has checking rules). */
extern const xpmc_span_t xpmc_agent_contents[] XPMC_FLASH;
extern const uint8_t xpmc_contents[] XPMC_FLASH;
extern const xpmc_span_t xpmc_content_candidates[] XPMC_FLASH;
extern const uint8_t xpmc_candidate_programs[] XPMC_FLASH;
extern const xpmc_span_t xpmc_program_takes[] XPMC_FLASH;
extern const uint8_t xpmc_take_pairs[] XPMC_FLASH;
extern const uint8_t xpmc_initial_slots[] XPMC_FLASH;
extern const uint8_t xpmc_initial_counts[] XPMC_FLASH;
extern const uint8_t xpmc_cell_object[] XPMC_FLASH; /* the object of each count cell */
extern const uint8_t xpmc_cell_env[] XPMC_FLASH;    /* its environment */
extern const xpmc_travel_t xpmc_receivable[] XPMC_FLASH;
extern const xpmc_travel_t xpmc_sendable[] XPMC_FLASH;
extern const xpmc_answerable_t xpmc_answerables[] XPMC_FLASH;
extern const uint8_t xpmc_responses[] XPMC_FLASH;
extern const xpmc_output_t xpmc_motion_objects[] XPMC_FLASH;
extern const xpmc_output_t xpmc_led_objects[] XPMC_FLASH;
extern const uint8_t xpmc_next_close[] XPMC_FLASH; /* d_next: S_<id> by robot id (0xff: unknown) */
extern const uint8_t xpmc_next_far[] XPMC_FLASH;   /* d_next: B_<id> */
extern const xpmc_stamp_t xpmc_stamp XPMC_FLASH;
extern const char xpmc_stamp_text[] XPMC_FLASH; /* the header comment's lines */

extern xpmc_error_t xpmc_last_error;

void xpmc_config_init(xpmc_config_t *config);
/* One step: XPMC_FINISHED, XPMC_HALTED (no agent of a running colony could
 * act: `config` is unchanged), XPMC_ERROR (`config` is the configuration
 * before the step, marked error; xpmc_last_error says where) or
 * XPMC_OVERFLOW (likewise, marked overflow). An error or overflow
 * configuration does not step again. */
uint8_t xpmc_step(xpmc_config_t *config, xpmc_below_fn below, void *context);

/* A robot: its colony's configuration and what the loop keeps. */
#define XPMC_MESSAGE_BYTES 7u
typedef struct {
  xpmc_config_t config;
  uint8_t led;     /* Colour */
  uint8_t motion;  /* Motion */
  uint8_t stopped; /* 1: the colony halted, the robot stopped for good */
  uint8_t message[XPMC_MESSAGE_BYTES]; /* what it broadcasts: bit o for object o */
} xpmc_robot_t;

void xpmc_robot_init(xpmc_robot_t *robot);
/* Section 7, step 1, for one message: each object whose bit is set and
 * that the colony can take from in_global_env adds one there. Returns
 * XPMC_OVERFLOW (and marks the configuration) when a count would pass 255. */
uint8_t xpmc_robot_receive(xpmc_robot_t *robot, const uint8_t bits[XPMC_MESSAGE_BYTES]);
/* Step 2: whether the agent of answerable `k` holds its request now. */
uint8_t xpmc_robot_requested(const xpmc_robot_t *robot, uint8_t k);
/* Step 2: `agent` gets `response`: every request of the agent that
 * `response` answers becomes `response`. */
void xpmc_robot_answer(xpmc_robot_t *robot, uint8_t agent, uint8_t response);
/* Steps 3 to 5: END sends out_global_env, one colony step, the motors and
 * the LED. Returns the step's result; after XPMC_HALTED the robot shows
 * green and stops, after an error or overflow red, and ticks no more. */
uint8_t xpmc_robot_tick(xpmc_robot_t *robot, xpmc_below_fn below, void *context);
/* Whether the robot ticks no more (halted, error or overflow). */
uint8_t xpmc_robot_done(const xpmc_robot_t *robot);

#ifdef __cplusplus
}
#endif

#endif /* XPMC_RUNTIME_H */
