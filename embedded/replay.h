/* The firmware's work, shared by the target and the host builds: every law of the C API over
 * the recorded input sequence of inputs.h, printing each command and the cost of each update. */
#ifndef QUADSMC_REPLAY_H
#define QUADSMC_REPLAY_H

#include <stdint.h>

/* What each platform provides. */
void platform_print(const char* text);
uint32_t platform_ticks(void);           /* a free-running counter, counting up, modulo 2^24 */
void platform_stack_paint(void);         /* fill the unused stack with a pattern */
uint32_t platform_stack_used(void);      /* bytes of stack below the painting point ever written */
unsigned long platform_heap_bytes(void); /* bytes the heap has handed out so far */

/* Writes v in decimal at out (no terminator); returns the end. */
char* replay_put_uint(char* out, unsigned long v);

/* Runs the four laws; returns the number of failed updates (0 on success). */
int replay_all(void);

#endif
