/* The firmwares' text output without printf (no float formatting, no heap): decimal unsigned
 * integers, strings, and 32-bit words as 8 hex digits (a float's IEEE-754 bits, exact). */
#ifndef QUADSMC_TEXT_H
#define QUADSMC_TEXT_H

#include <stdint.h>

/* Each writes at out (no terminator) and returns the end. */
static inline char* text_uint(char* out, unsigned long v) {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  while (n) *out++ = tmp[--n];
  return out;
}

static inline char* text_str(char* out, const char* s) {
  while (*s) *out++ = *s++;
  return out;
}

static inline char* text_hex32(char* out, uint32_t v) {
  static const char digits[] = "0123456789abcdef";
  for (int i = 0; i < 8; ++i) *out++ = digits[(v >> (28 - 4 * i)) & 0xF];
  return out;
}

#endif
