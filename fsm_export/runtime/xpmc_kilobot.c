/* The Kilobot glue: the control loop of semantics.md section 7 on kilolib,
 * around the xpmc runtime and the exported tables (docs/firmware.md).
 *
 * Every tick: forget neighbours silent for 2 s; drain the receive ring (8
 * slots, one kept free, the oldest dropped when full), each message's
 * objects adding to in_global_env; answer the input agents' requests from
 * the sensors; END sends out_global_env; one colony step; the motors and
 * the LED. After halted the robot shows green and stops, after an error
 * (or a count past 255) red, for good.
 *
 * A message: data[0] the sender's kilo_uid (low byte), data[1] a counter
 * that changes whenever the sender's message does, data[2..8] the objects
 * as a bitmask (object o: bit o % 8 of data[2 + o / 8], so ids below 56).
 *
 * Settings (define before building): XPMC_DISTANCE_THRESHOLD (mm, 60),
 * XPMC_LIGHT_THRESHOLD (0..1023, 512), XPMC_SMALLEST_UID (the kilo_uid of
 * robot id 0, 0), XPMC_FORGET_TICKS (64, 2 s). */
#include <kilolib.h> /* kilolib's own, or kilolib/kilolib.h of the export (-Ikilolib) */
#include "xpmc_runtime.h"

#if !XPMC_ROBOT
#error "xpmc_kilobot.c needs a robot's tables: export them with xpmc export firmware"
#endif

#ifndef XPMC_DISTANCE_THRESHOLD
#define XPMC_DISTANCE_THRESHOLD 60
#endif
#ifndef XPMC_LIGHT_THRESHOLD
#define XPMC_LIGHT_THRESHOLD 512
#endif
#ifndef XPMC_SMALLEST_UID
#define XPMC_SMALLEST_UID 0
#endif
#ifndef XPMC_FORGET_TICKS
#define XPMC_FORGET_TICKS 64
#endif
#define XPMC_NEIGHBOURS 8
#define XPMC_RING 8
#define XPMC_NO_UID 0xffu

#if XPMC_HAS_CUSTOM_SENSOR
/* The answer to answerable k (xpmc_answerables) of a profile's own input
 * agent: one of its responses. Written by whoever uses such a profile. */
uint8_t xpmc_custom_answer(uint8_t k);
#endif

typedef struct {
  uint8_t uid;
  uint8_t distance;
  uint8_t counter; /* the last message's counter */
  uint32_t forget_at;
} neighbour_t;

typedef struct {
  message_t msg;
  distance_measurement_t dist;
} received_t;

#ifdef XPMC_GLUE_TEST /* the host tests read the robot and the answers (tests/fsm_export/glue/) */
xpmc_robot_t xpmc_glue_robot;
uint8_t xpmc_glue_answers[XPMC_ANSWERABLE > 0 ? XPMC_ANSWERABLE : 1];
#define robot xpmc_glue_robot
#define answers xpmc_glue_answers
#else
static xpmc_robot_t robot;
static uint8_t answers[XPMC_ANSWERABLE > 0 ? XPMC_ANSWERABLE : 1];
#endif
static neighbour_t neighbours[XPMC_NEIGHBOURS];
static const uint8_t answerable_count = XPMC_ANSWERABLE; /* a variable: no always-false comparison warnings */
static uint8_t next_neighbour; /* where d_next goes on looking */
static volatile received_t ring[XPMC_RING];
static volatile uint8_t ring_head, ring_tail;
static message_t tx;
static uint8_t tx_counter;
static uint8_t motion_now;

static const uint8_t colours[5] = {RGB(0, 0, 0), RGB(2, 0, 0), RGB(0, 2, 0), RGB(0, 0, 2), RGB(2, 2, 2)};

static uint8_t below(void *context, uint8_t bound) {
  /* unbiased: reject the top of the byte range that does not divide */
  const uint16_t limit = (uint16_t)(256u - 256u % bound);
  uint8_t r;
  (void)context;
  if (bound == 1) return 0;
  do {
    r = rand_soft();
  } while (r >= limit);
  return (uint8_t)(r % bound);
}

static void message_rx(message_t *m, distance_measurement_t *d) {
  uint8_t i, next = (uint8_t)((ring_tail + 1) % XPMC_RING);
  if (next == ring_head) ring_head = (uint8_t)((ring_head + 1) % XPMC_RING); /* full: drop the oldest */
  for (i = 0; i < 9; ++i) ring[ring_tail].msg.data[i] = m->data[i];
  ring[ring_tail].msg.type = m->type;
  ring[ring_tail].msg.crc = m->crc;
  ring[ring_tail].dist.low_gain = d->low_gain;
  ring[ring_tail].dist.high_gain = d->high_gain;
  ring_tail = next;
}

static message_t *message_tx(void) { return &tx; }

static void set_motion(uint8_t motion) {
  if (motion == motion_now) return;
  motion_now = motion;
  switch (motion) {
    case 1: spinup_motors(); set_motors(kilo_straight_left, kilo_straight_right); break;
    case 2: spinup_motors(); set_motors(kilo_turn_left, 0); break;
    case 3: spinup_motors(); set_motors(0, kilo_turn_right); break;
    default: set_motors(0, 0); break;
  }
}

static void compose_message(void) {
  uint8_t i, changed = 0;
  for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) {
    changed = changed || tx.data[2 + i] != robot.message[i];
    tx.data[2 + i] = robot.message[i];
  }
  if (!changed) return;
  tx.data[1] = ++tx_counter;
  tx.crc = message_crc(&tx);
}

/* One received message: its sender becomes (or stays) a neighbour, and its
 * objects arrive unless the profile counts only changed messages and this
 * one is the sender's last again. */
static void process(const received_t *r) {
  uint8_t i, slot = XPMC_NEIGHBOURS, fresh = 1;
  const uint8_t uid = r->msg.data[0];
  for (i = 0; i < XPMC_NEIGHBOURS; ++i) {
    if (neighbours[i].uid == uid) slot = i;
  }
  if (slot == XPMC_NEIGHBOURS) {
    for (i = 0; i < XPMC_NEIGHBOURS && slot == XPMC_NEIGHBOURS; ++i) {
      if (neighbours[i].uid == XPMC_NO_UID) slot = i;
    }
  } else if (XPMC_CHANGED_ONLY && neighbours[slot].counter == r->msg.data[1]) {
    fresh = 0;
  }
  if (slot < XPMC_NEIGHBOURS) {
    neighbours[slot].uid = uid;
    neighbours[slot].distance = estimate_distance(&r->dist);
    neighbours[slot].counter = r->msg.data[1];
    neighbours[slot].forget_at = kilo_ticks + XPMC_FORGET_TICKS;
  }
  if (fresh) xpmc_robot_receive(&robot, &r->msg.data[2]);
}

static uint8_t allowed(uint8_t k, uint8_t response) {
  const uint8_t first = XPMC_READ8(&xpmc_answerables[k].first_response);
  const uint8_t n = XPMC_READ8(&xpmc_answerables[k].response_count);
  uint8_t i;
  if (response == 0xffu) return 0;
  for (i = 0; i < n; ++i) {
    if (XPMC_READ8(&xpmc_responses[first + i]) == response) return 1;
  }
  return 0;
}

static uint8_t close_neighbour(void) {
  uint8_t i;
  for (i = 0; i < XPMC_NEIGHBOURS; ++i) {
    if (neighbours[i].uid != XPMC_NO_UID && neighbours[i].distance < XPMC_DISTANCE_THRESHOLD) return 1;
  }
  return 0;
}

/* What the sensors say to request k; always one of its responses, so the
 * robot stays inside the inputs the verifier allowed. */
static uint8_t sense(uint8_t k) {
  uint8_t answer = 0xffu, other = 0xffu, i;
  switch (XPMC_READ8(&xpmc_answerables[k].sensor)) {
    case XPMC_SENSOR_DISTANCE_ALL:
      answer = close_neighbour() ? XPMC_ANSWER_S_ALL : XPMC_ANSWER_B_ALL;
      other = answer == XPMC_ANSWER_S_ALL ? XPMC_ANSWER_B_ALL : XPMC_ANSWER_S_ALL;
      break;
    case XPMC_SENSOR_DISTANCE_NEXT:
      answer = XPMC_ANSWER_B_ALL;
      for (i = 0; i < XPMC_NEIGHBOURS; ++i) {
        const neighbour_t *n = &neighbours[(uint8_t)((next_neighbour + i) % XPMC_NEIGHBOURS)];
        const uint8_t id = (uint8_t)(n->uid - XPMC_SMALLEST_UID);
        if (n->uid == XPMC_NO_UID || id >= XPMC_ROBOTS) continue;
        answer = XPMC_READ8(n->distance < XPMC_DISTANCE_THRESHOLD ? &xpmc_next_close[id] : &xpmc_next_far[id]);
        next_neighbour = (uint8_t)((next_neighbour + i + 1) % XPMC_NEIGHBOURS);
        break;
      }
      break;
    case XPMC_SENSOR_LIGHT: {
      const int16_t light = get_ambientlight();
      answer = light >= 0 && light < XPMC_LIGHT_THRESHOLD ? XPMC_ANSWER_LIGHT_SMALL : XPMC_ANSWER_LIGHT_BIG;
      other = answer == XPMC_ANSWER_LIGHT_SMALL ? XPMC_ANSWER_LIGHT_BIG : XPMC_ANSWER_LIGHT_SMALL;
      break;
    }
    case XPMC_SENSOR_TIMER_START: answer = XPMC_ANSWER_TIMER_ON; break;
    case XPMC_SENSOR_TIMER_FIRE: answer = XPMC_ANSWER_TIMER_FIRED; break;
#if XPMC_HAS_CUSTOM_SENSOR
    default: answer = xpmc_custom_answer(k); break;
#endif
  }
  if (allowed(k, answer)) return answer;
  if (allowed(k, other)) return other;
  return XPMC_READ8(&xpmc_responses[XPMC_READ8(&xpmc_answerables[k].first_response)]);
}

static void setup(void) {
  uint8_t i;
  xpmc_robot_init(&robot);
  for (i = 0; i < XPMC_NEIGHBOURS; ++i) neighbours[i].uid = XPMC_NO_UID;
  for (i = 0; i < 9; ++i) tx.data[i] = 0;
  tx.data[0] = (uint8_t)kilo_uid;
  tx.type = NORMAL;
  tx.crc = message_crc(&tx);
  motion_now = 0xffu;
  set_motion(0);
  set_color(colours[0]);
  rand_seed(rand_hard());
}

static void loop(void) {
  uint8_t i;
  if (xpmc_robot_done(&robot)) {
    set_motion(0);
    set_color(colours[robot.led]);
    return;
  }
  /* 1. forget silent neighbours, then drain the ring */
  for (i = 0; i < XPMC_NEIGHBOURS; ++i) {
    if (neighbours[i].uid != XPMC_NO_UID && kilo_ticks >= neighbours[i].forget_at) neighbours[i].uid = XPMC_NO_UID;
  }
  while (ring_head != ring_tail) {
    received_t r;
    uint8_t b;
    for (b = 0; b < 9; ++b) r.msg.data[b] = ring[ring_head].msg.data[b];
    r.dist.low_gain = ring[ring_head].dist.low_gain;
    r.dist.high_gain = ring[ring_head].dist.high_gain;
    ring_head = (uint8_t)((ring_head + 1) % XPMC_RING);
    process(&r);
  }
  /* 2. the input module: every request held now gets its answer */
  for (i = 0; i < answerable_count; ++i) answers[i] = xpmc_robot_requested(&robot, i) ? sense(i) : 0xffu;
  for (i = 0; i < answerable_count; ++i) {
    if (answers[i] != 0xffu) xpmc_robot_answer(&robot, XPMC_READ8(&xpmc_answerables[i].agent), answers[i]);
  }
  /* 3 to 5. END, the colony step, the outputs */
  xpmc_robot_tick(&robot, below, 0);
  set_motion(robot.motion);
  set_color(colours[robot.led < 5 ? robot.led : 0]);
  compose_message();
}

int main(void) {
  kilo_init();
  kilo_message_rx = message_rx;
  kilo_message_tx = message_tx;
  kilo_start(setup, loop);
  return 0;
}
