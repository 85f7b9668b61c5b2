/* A kilolib for the host (kilolib.h of the export): what the glue
 * (xpmc_kilobot.c) calls, recorded, and what it reads, set by the test
 * (firmware_glue_test.cpp) through the fake_* functions. kilo_start keeps
 * the glue's setup and loop for the test to call one at a time. A received
 * message's distance reading carries the distance itself: both gains hold
 * the millimetres, which estimate_distance returns. */
#include "kilolib.h"

volatile uint32_t kilo_ticks;
uint16_t kilo_uid;
uint8_t kilo_turn_left = 70;
uint8_t kilo_turn_right = 71;
uint8_t kilo_straight_left = 72;
uint8_t kilo_straight_right = 73;
message_rx_t kilo_message_rx;
message_tx_t kilo_message_tx;
message_tx_success_t kilo_message_tx_success;

static void (*glue_setup)(void);
static void (*glue_loop)(void);
static int16_t light;
static uint8_t left = 0xff, right = 0xff, colour = 0xff, spun_up;
static uint8_t random_state = 1;

void kilo_init(void) {}
void kilo_start(void (*setup)(void), void (*loop)(void)) {
  glue_setup = setup;
  glue_loop = loop;
}
uint8_t estimate_distance(const distance_measurement_t *d) { return (uint8_t)d->low_gain; }
uint16_t message_crc(const message_t *msg) {
  uint16_t crc = 0xffffu;
  uint8_t i, b;
  for (i = 0; i < 10; ++i) {
    crc ^= (uint16_t)(i < 9 ? msg->data[i] : msg->type);
    for (b = 0; b < 8; ++b) crc = (uint16_t)(crc & 1u ? (crc >> 1) ^ 0xa001u : crc >> 1);
  }
  return crc;
}
void set_motors(uint8_t l, uint8_t r) {
  left = l;
  right = r;
}
void spinup_motors(void) { spun_up = 1; }
void set_color(uint8_t c) { colour = c; }
int16_t get_ambientlight(void) { return light; }
uint8_t rand_hard(void) { return 0x5a; }
uint8_t rand_soft(void) { /* xorshift, never 0 */
  random_state ^= (uint8_t)(random_state << 3);
  random_state ^= (uint8_t)(random_state >> 5);
  random_state ^= (uint8_t)(random_state << 1);
  return random_state;
}
void rand_seed(uint8_t seed) { random_state = seed ? seed : 1; }
void delay(uint16_t ms) { (void)ms; }

/* The test's side. */
void fake_setup(void) { glue_setup(); }
void fake_loop(void) { glue_loop(); }
void fake_set_ticks(uint32_t ticks) { kilo_ticks = ticks; }
void fake_set_uid(uint16_t uid) { kilo_uid = uid; }
void fake_set_light(int16_t l) { light = l; }
void fake_receive(const uint8_t *data, int16_t millimetres) {
  message_t m;
  distance_measurement_t d;
  uint8_t i;
  for (i = 0; i < 9; ++i) m.data[i] = data[i];
  m.type = NORMAL;
  m.crc = message_crc(&m);
  d.low_gain = millimetres;
  d.high_gain = millimetres;
  kilo_message_rx(&m, &d);
}
const message_t *fake_tx(void) { return kilo_message_tx(); }
uint8_t fake_left(void) { return left; }
uint8_t fake_right(void) { return right; }
uint8_t fake_colour(void) { return colour; }
uint8_t fake_spun_up(void) { return spun_up; }
