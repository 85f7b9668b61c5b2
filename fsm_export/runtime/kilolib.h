/* The part of the Kilobot library's API (kilolib, github.com/acornejo/kilolib,
 * documented at https://www.kilobotics.com/docs/) that the xpmc glue
 * xpmc_kilobot.c uses, declared from that documentation so that the glue
 * builds and is tested where kilolib is not installed. Build real firmware
 * against kilolib's own headers instead: these declarations are meant to
 * match them, and the tests compile the glue against this file only. */
#ifndef XPMC_KILOLIB_H
#define XPMC_KILOLIB_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A message: 9 bytes of payload, a type and a CRC over both. */
typedef struct {
  uint8_t data[9];
  uint8_t type;
  uint16_t crc;
} message_t;

/* The raw infrared readings of a received message (for estimate_distance). */
typedef struct {
  int16_t low_gain;
  int16_t high_gain;
} distance_measurement_t;

#define NORMAL 0

typedef message_t *(*message_tx_t)(void);
typedef void (*message_tx_success_t)(void);
typedef void (*message_rx_t)(message_t *m, distance_measurement_t *d);

extern volatile uint32_t kilo_ticks; /* about 32 per second */
extern uint16_t kilo_uid;
extern uint8_t kilo_turn_left;
extern uint8_t kilo_turn_right;
extern uint8_t kilo_straight_left;
extern uint8_t kilo_straight_right;
extern message_rx_t kilo_message_rx;
extern message_tx_t kilo_message_tx;
extern message_tx_success_t kilo_message_tx_success;

void kilo_init(void);
void kilo_start(void (*setup)(void), void (*loop)(void));
uint8_t estimate_distance(const distance_measurement_t *d); /* millimetres */
uint16_t message_crc(const message_t *msg);
void set_motors(uint8_t left, uint8_t right);
void spinup_motors(void);
void set_color(uint8_t color);
int16_t get_ambientlight(void); /* 0 .. 1023, or -1 when the reading failed */
uint8_t rand_hard(void);
uint8_t rand_soft(void);
void rand_seed(uint8_t seed);
void delay(uint16_t ms);

/* An LED colour from 2-bit channels. */
#define RGB(r, g, b) ((uint8_t)(((r)&3) | (((g)&3) << 2) | (((b)&3) << 4)))

#ifdef __cplusplus
}
#endif

#endif /* XPMC_KILOLIB_H */
