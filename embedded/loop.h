/* The closed-loop firmware's protocol (docs/embedding.md, "In the loop"), shared by the target
 * build (semihosting console under QEMU) and the host build (stdin/stdout): one request line
 * in, one answer line out, so the loop runs in lock-step with the host's plant. */
#ifndef QUADSMC_LOOP_H
#define QUADSMC_LOOP_H

#include <stdint.h>

/* What each platform provides. */
int loop_read_line(char* buf, int size);  /* one line without its newline; < 0 at the end of input */
void loop_write(const char* text);
uint32_t platform_ticks(void);            /* a free-running counter, counting up, modulo 2^24 */
void platform_stack_paint(void);
uint32_t platform_stack_used(void);
unsigned long platform_heap_bytes(void);

/* Serves requests until "Q" or the end of input; returns 0 if every request was understood. */
int loop_serve(void);

#endif
