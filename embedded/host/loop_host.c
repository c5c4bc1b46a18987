/* The closed-loop firmware's protocol (../loop.c) built for the host in float: stdin and stdout
 * instead of semihosting, the same C API, for the float-on-host column of the comparison. */
#include <stdio.h>
#include <string.h>

#include "loop.h"

void loop_write(const char* text) {
  fputs(text, stdout);
  fflush(stdout);
}

int loop_read_line(char* buf, int size) {
  if (!fgets(buf, size, stdin)) return -1;
  buf[strcspn(buf, "\r\n")] = 0;
  return (int)strlen(buf);
}

uint32_t platform_ticks(void) { return 0; }
void platform_stack_paint(void) {}
uint32_t platform_stack_used(void) { return 0; }
unsigned long platform_heap_bytes(void) { return 0; }

int main(void) { return loop_serve(); }
