/* What the runtime and the tables cost on the ATmega328P: every runtime
 * entry point called with inputs the compiler cannot know, linked with
 * --gc-sections. Built once with XPMC_PROBE_EMPTY (a main that reads and
 * writes the same volatiles, nothing else) to subtract the C start-up. */
#include <avr/io.h>
#include <stdint.h>

volatile uint8_t xpmc_probe_in[9];
volatile uint8_t xpmc_probe_out;

#ifndef XPMC_PROBE_EMPTY
#include "xpmc_runtime.h"

static xpmc_robot_t robot;

static uint8_t below(void *context, uint8_t bound) {
  (void)context;
  return (uint8_t)(xpmc_probe_in[8] % bound);
}

int main(void) {
  xpmc_robot_init(&robot);
  for (;;) {
    uint8_t bits[XPMC_MESSAGE_BYTES], i;
    for (i = 0; i < XPMC_MESSAGE_BYTES; ++i) bits[i] = xpmc_probe_in[i];
    xpmc_robot_receive(&robot, bits);
    if (xpmc_robot_requested(&robot, xpmc_probe_in[7])) xpmc_robot_answer(&robot, xpmc_probe_in[0], xpmc_probe_in[1]);
    xpmc_probe_out = xpmc_robot_tick(&robot, below, 0);
    xpmc_probe_out = (uint8_t)(robot.led + robot.motion + robot.message[0]);
    if (xpmc_robot_done(&robot)) xpmc_robot_init(&robot);
  }
}
#else
int main(void) {
  for (;;) xpmc_probe_out = (uint8_t)(xpmc_probe_in[0] + xpmc_probe_in[8]);
}
#endif
