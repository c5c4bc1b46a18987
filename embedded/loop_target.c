/* The closed-loop firmware for QEMU's mps2-an386 (Cortex-M4F): loop.c's protocol over UART0 (the
 * CMSDK APB UART at 0x40004000, QEMU's first -serial), on the platform of platform_m4.c;
 * semihosting carries only the CALIBRATION line and the exit code. Run under
 * `qemu-system-arm -machine mps2-an386 -icount shift=0 -display none -monitor none -serial stdio
 *  -semihosting-config enable=on,target=native,chardev=<a file> -kernel loop.elf`.
 * A UART is what a flight controller's link to a companion computer is; polled here, byte by
 * byte, in lock-step: the firmware waits for each request and the host for each answer, so the
 * result cannot depend on how fast either runs. */
#include <stdint.h>

#include "loop.h"

void platform_start_counter(void);
void platform_calibrate(void);

#define UART0_DATA (*(volatile uint32_t*)0x40004000)
#define UART0_STATE (*(volatile uint32_t*)0x40004004)
#define UART0_CTRL (*(volatile uint32_t*)0x40004008)
#define UART0_BAUDDIV (*(volatile uint32_t*)0x40004010)

static void uart_put(char c) {
  while (UART0_STATE & 1u) { /* TX full */
  }
  UART0_DATA = (uint32_t)(unsigned char)c;
}

void loop_write(const char* text) {
  while (*text) uart_put(*text++);
}

int loop_read_line(char* buf, int size) {
  int n = 0;
  for (;;) {
    while (!(UART0_STATE & 2u)) { /* RX empty: wait for the host */
    }
    const char c = (char)(UART0_DATA & 0xFFu);
    if (c == '\n') break;
    if (c != '\r' && n < size - 1) buf[n++] = c;
  }
  buf[n] = 0;
  return n;
}

int main(void) {
  UART0_BAUDDIV = 16u;
  UART0_CTRL = 3u; /* TX and RX on */
  platform_start_counter();
  platform_calibrate();
  return loop_serve();
}
