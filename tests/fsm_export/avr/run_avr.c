/* Runs an ATmega328P firmware in simavr and copies what it writes to
 * USART0 onto stdout, byte for byte; the firmware ends the run by sleeping
 * with interrupts off. Exit code: 0 when it ended so, 1 when it crashed or
 * ran past the cycle limit, 2 on bad usage or an unreadable ELF.
 *
 *   xpmc_run_avr FIRMWARE.elf [MAX_CYCLES]
 *
 * A last line on stderr gives the cycles simulated. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

/* simavr's own messages go to stderr, so that stdout is the UART alone. */
static void log_to_stderr(struct avr_t *avr, const int level, const char *format, va_list ap) {
  (void)avr;
  if (level <= LOG_WARNING) vfprintf(stderr, format, ap);
}

static void uart_output(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  putchar((int)(value & 0xffu));
}

int main(int argc, char **argv) {
  elf_firmware_t firmware;
  avr_t *avr;
  uint32_t flags = 0;
  unsigned long long limit = 2000000000ull;
  int state;
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: xpmc_run_avr FIRMWARE.elf [MAX_CYCLES]\n");
    return 2;
  }
  avr_global_logger_set(log_to_stderr);
  if (argc == 3) limit = strtoull(argv[2], NULL, 10);
  memset(&firmware, 0, sizeof firmware);
  if (elf_read_firmware(argv[1], &firmware) != 0) {
    fprintf(stderr, "xpmc_run_avr: cannot read %s\n", argv[1]);
    return 2;
  }
  avr = avr_make_mcu_by_name("atmega328p");
  if (!avr) {
    fprintf(stderr, "xpmc_run_avr: simavr has no atmega328p\n");
    return 2;
  }
  avr_init(avr);
  avr->frequency = 8000000;
  avr_load_firmware(avr, &firmware);
  /* the bytes go to stdout as they are, not to simavr's line printer */
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_output, NULL);
  do {
    state = avr_run(avr);
  } while (state != cpu_Done && state != cpu_Crashed && avr->cycle < limit);
  fflush(stdout);
  fprintf(stderr, "xpmc_run_avr: %llu cycles\n", (unsigned long long)avr->cycle);
  if (state == cpu_Done) return 0;
  fprintf(stderr, "xpmc_run_avr: %s\n", state == cpu_Crashed ? "the firmware crashed" : "cycle limit reached");
  return 1;
}
