/* The replay of replay.c on the host, in float through the same C API as the firmware. */
#include <stdio.h>

#include "replay.h"

void platform_print(const char* text) { fputs(text, stdout); }
uint32_t platform_ticks(void) { return 0; }
void platform_stack_paint(void) {}
uint32_t platform_stack_used(void) { return 0; }
unsigned long platform_heap_bytes(void) { return 0; }

int main(void) { return replay_all() == 0 ? 0 : 1; }
