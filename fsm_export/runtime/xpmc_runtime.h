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
#define XPMC_READ_SIZED(p) (sizeof(*(p)) == 1 ? pgm_read_byte(p) : pgm_read_word(p))
#define XPMC_READ_LE16(p) pgm_read_word(p) /* at any byte address, low byte first */
/* The byte at q, and q moves on (lpm Z+). */
#define XPMC_NEXT8(q)                                                     \
  (__extension__({                                                        \
    uint8_t next8_;                                                       \
    __asm__ __volatile__("lpm %0, Z+" : "=r"(next8_), "=z"(q) : "1"(q)); \
    next8_;                                                               \
  }))
#else
#define XPMC_FLASH
#define XPMC_READ8(p) (*(const uint8_t *)(p))
#define XPMC_READ16(p) (*(const uint16_t *)(p))
#define XPMC_READ_SIZED(p) (*(p))
#define XPMC_READ_LE16(p) ((uint16_t)((p)[0] | (uint16_t)(p)[1] << 8))
#define XPMC_NEXT8(q) (*(q)++)
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* A count cell that does not exist (the object never gets into that
 * environment) and the environment's own `e` (always there, never counted). */
#define XPMC_NO_CELL 0xffu
#define XPMC_E_CELL 0xfeu
/* A choice's result when its selection does not fit the agent's content. */
#define XPMC_NO_CONTENT 0xffffu

/* Step and tick results. */
#define XPMC_FINISHED 0u
#define XPMC_HALTED 1u
#define XPMC_ERROR 2u
#define XPMC_OVERFLOW 3u /* a count would pass 255: the uint8_t cannot hold it */

/* xpmc_config_t.status */
#define XPMC_RUNNING 0u
#define XPMC_STATUS_ERROR 1u
#define XPMC_STATUS_OVERFLOW 2u

/* An agent. Its contents (the multisets of objects it can hold, sorted,
 * over-approximated at export: docs/firmware.md) are numbered from 0; the
 * configuration keeps the number. */
typedef struct {
  uint16_t first_content; /* content i: xpmc_contents[(first_content + i) * XPMC_MAX_CAPACITY], capacity bytes */
  uint8_t content_count;
  uint8_t first_slot;     /* its objects among a configuration's words (model/compiled.hpp) */
  uint8_t capacity;
} xpmc_agent_t;

typedef struct {
  uint8_t first_agent;
  uint8_t agent_count;
} xpmc_colony_t;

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

/* (object, count cell) pairs: what messages bring into in_global_env and
 * what END sends from out_global_env. */
typedef struct {
  uint8_t object;
  uint8_t cell;
} xpmc_travel_t;

/* A configuration (semantics.md section 5): each agent's content, as where
 * its entry is in xpmc_choices (its number is the entry's first byte:
 * xpmc_agent_objects() gives the objects); the counts of the objects that
 * can be in each environment; the halted flag of each colony of a swarm;
 * the status. */
typedef struct {
  uint8_t counts[XPMC_CELLS_ALLOC];
  XPMC_CHOICE_INDEX_T content[XPMC_AGENTS];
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

/* The tables (xpmc_model.c).
 *
 * The choices: per content of an agent, its entry in xpmc_choices (at
 * xpmc_content_choices[first_content + number]): its number, how many
 * programs can be applicable there, the gate (g, then g cells: when they
 * are all empty, none is), then each of them in program order, as
 *   p, m, m selector cells, then 2^m pairs (result, operations), each a
 *   16-bit offset, low byte first;
 * with m = 0, the only variant's check (t and its pairs, as at its
 * operations) comes before its pair instead, for speed.
 * Selector j is the first rule of a checking rule that is a swap: its
 * alternative is selected when selector cell j is empty (bit j of the
 * variant). The variant's pair gives the entry of the agent's content after
 * the program (XPMC_NO_CONTENT: the selected left sides are not all in this
 * content) and the offset of its operations in xpmc_ops, which are
 *   n, then n triples (rule, take cell, give cell), one per swap that
 *      counts, in rule order (XPMC_E_CELL: nothing taken or given);
 * just before them, its check: t pairs (need - 1, cell), then t: the
 * program is applicable when each cell it takes from holds what it takes
 * there. */
extern const xpmc_agent_t xpmc_agents[] XPMC_FLASH;
extern const xpmc_colony_t xpmc_colonies[] XPMC_FLASH;
extern const uint8_t xpmc_contents[] XPMC_FLASH;          /* every agent's contents, XPMC_MAX_CAPACITY bytes each */
extern const XPMC_CHOICE_INDEX_T xpmc_content_choices[] XPMC_FLASH; /* per content, its entry in xpmc_choices */
extern const uint8_t xpmc_choices[] XPMC_FLASH;
extern const uint8_t xpmc_ops[] XPMC_FLASH;
extern const XPMC_CHOICE_INDEX_T xpmc_initial_choices[] XPMC_FLASH; /* per agent, its initial content's entry */
extern const uint8_t xpmc_initial_counts[] XPMC_FLASH;
extern const uint8_t xpmc_cell_object[] XPMC_FLASH; /* the object of each count cell */
extern const uint8_t xpmc_cell_env[] XPMC_FLASH;    /* its environment */
extern const xpmc_travel_t xpmc_receivable[] XPMC_FLASH;
extern const xpmc_travel_t xpmc_sendable[] XPMC_FLASH;
extern const xpmc_answerable_t xpmc_answerables[] XPMC_FLASH;
extern const uint8_t xpmc_responses[] XPMC_FLASH;
/* The output module, per content of the motion agent and of the LED agent:
 * its meaning (as xpmc's Motion: stop, straight, left, right; Colour: off,
 * red, green, blue, white), or 0xff: the value stays. */
extern const uint8_t xpmc_motion_of[] XPMC_FLASH;
extern const uint8_t xpmc_led_of[] XPMC_FLASH;
extern const uint8_t xpmc_next_close[] XPMC_FLASH; /* d_next: S_<id> by robot id (0xff: unknown) */
extern const uint8_t xpmc_next_far[] XPMC_FLASH;   /* d_next: B_<id> */
extern const xpmc_stamp_t xpmc_stamp XPMC_FLASH;
extern const char xpmc_stamp_text[] XPMC_FLASH; /* the header comment's lines */

extern xpmc_error_t xpmc_last_error;

void xpmc_config_init(xpmc_config_t *config);
/* Agent a's objects in `config`, sorted, into out[0 .. capacity - 1]. */
void xpmc_agent_objects(const xpmc_config_t *config, uint8_t a, uint8_t *out);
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
