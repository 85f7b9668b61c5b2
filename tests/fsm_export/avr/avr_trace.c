/* A test firmware for the ATmega328P (run in simavr by xpmc_run_avr): the
 * exported runtime and tables driven by a scripted input sequence
 * (script.h, written by firmware_avr_test.cpp), each tick's configuration
 * reported over USART0 with the cycles the tick took (Timer1 at the CPU
 * clock), so that the host compares the robot's run with xpmc's model.
 *
 * script.h: XPMC_SCRIPT_TICKS, and xpmc_script[] in flash, per tick:
 * a flags byte (1: start again from the initial configuration first), the
 * 7 message bytes (all 0: no message), the number of answers and that many
 * (agent, response) pairs, the number of random draws and the draws (those with a bound above 1).
 *
 * Each tick prints one line:
 *   T <tick> <result> <cycles of the tick> <cycles of the step> <configuration bytes> <led> <motion> <stopped> <message>
 * all in hex, then `D <tick>` if the runtime drew other than scripted, and
 * `E` at the end. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>

#include "script.h"
#include "xpmc_runtime.h"

static xpmc_robot_t robot;
static uint16_t at;          /* where the script is read */
static uint8_t draws_left;   /* this tick's scripted draws not used yet */
static uint8_t draw_wrong;   /* the runtime drew more, or with a bound the draw does not fit */
static uint16_t step_cycles; /* of xpmc_step, measured inside the tick's below() calls' absence */

static void put(char c) {
  while (!(UCSR0A & (1 << UDRE0))) {
  }
  UDR0 = c;
}

static void hex8(uint8_t x) {
  static const char digits[] = "0123456789abcdef";
  put(digits[x >> 4]);
  put(digits[x & 15]);
}

static void hex16(uint16_t x) {
  hex8((uint8_t)(x >> 8));
  hex8((uint8_t)x);
}

static uint8_t next_byte(void) { return pgm_read_byte(&xpmc_script[at++]); }

static uint8_t below(void *context, uint8_t bound) {
  uint8_t d;
  (void)context;
  if (bound == 1) return 0; /* no draw to make: the script leaves it out */
  if (draws_left == 0) {
    draw_wrong = 1;
    return 0;
  }
  --draws_left;
  d = next_byte();
  if (d >= bound) {
    draw_wrong = 1;
    return 0;
  }
  return d;
}

int main(void) {
  uint16_t tick;
  uint8_t i;
  UBRR0 = 0;
  UCSR0B = (1 << TXEN0);
  UCSR0C = (3 << UCSZ00);
  TCCR1A = 0;
  TCCR1B = (1 << CS10); /* Timer1 counts CPU cycles */
  xpmc_robot_init(&robot);
  for (tick = 0; tick < XPMC_SCRIPT_TICKS; ++tick) {
    uint8_t bits[XPMC_MESSAGE_BYTES], any = 0, answers, result;
    uint16_t t0, t1, t2;
    const uint8_t flags = next_byte();
    if (flags & 1) xpmc_robot_init(&robot);
    for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) {
      bits[i] = next_byte();
      any |= bits[i];
    }
    answers = next_byte();
    t0 = TCNT1;
    if (any) xpmc_robot_receive(&robot, bits);
    for (i = 0; i < answers; ++i) {
      const uint8_t agent = next_byte();
      xpmc_robot_answer(&robot, agent, next_byte());
    }
    draws_left = next_byte();
    draw_wrong = 0;
    t1 = TCNT1;
    result = xpmc_robot_tick(&robot, below, 0);
    t2 = TCNT1;
    step_cycles = (uint16_t)(t2 - t1);
    while (draws_left) { /* skip what the runtime did not draw */
      --draws_left;
      draw_wrong = 1;
      ++at;
    }
    put('T');
    put(' ');
    hex16(tick);
    put(' ');
    hex8(result);
    put(' ');
    hex16((uint16_t)(t2 - t0));
    put(' ');
    hex16(step_cycles);
    put(' ');
    for (i = 0; i < XPMC_AGENTS; ++i) {
      uint8_t objects[XPMC_MAX_CAPACITY], k;
      xpmc_agent_objects(&robot.config, i, objects);
      for (k = 0; k < pgm_read_byte(&xpmc_agents[i].capacity); ++k) hex8(objects[k]);
    }
    for (i = 0; i < XPMC_CELLS; ++i) hex8(robot.config.counts[i]);
    for (i = 0; i < XPMC_COLONIES; ++i) hex8(robot.config.halted[i]);
    hex8(robot.config.status);
    put(' ');
    hex8(robot.led);
    put(' ');
    hex8(robot.motion);
    put(' ');
    hex8(robot.stopped);
    put(' ');
    for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) hex8(robot.message[i]);
    put('\n');
    if (draw_wrong) {
      put('D');
      put(' ');
      hex16(tick);
      put('\n');
    }
  }
  put('E');
  put('\n');
  while (!(UCSR0A & (1 << TXC0))) {
  }
  cli();
  sleep_mode(); /* simavr ends the run here */
  return 0;
}
