/* The Cortex-M4F platform of the firmwares (QEMU mps2-an386): SysTick as an instruction counter
 * (with -icount shift=0 every instruction advances the virtual clock by 1 ns, so the 25 MHz
 * SysTick ticks count instructions in units that the CALIBRATION line measures), stack painting
 * for the stack high-water mark, and semihosting for text. */
#include <stdint.h>

#include "replay.h"
#include "text.h"

void semihost_write(const char* text);
extern volatile unsigned long heap_bytes_requested;

#define SYST_CSR (*(volatile uint32_t*)0xE000E010)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018)

static volatile uint32_t overflows;
void SysTick_Handler(void) { ++overflows; }

void platform_print(const char* text) { semihost_write(text); }

/* SysTick counts down from 2^24 − 1; this turns it into a 24-bit counter that counts up, so
 * differences are taken modulo 2^24 (one update is a few hundred ticks). */
uint32_t platform_ticks(void) { return (0xFFFFFFu - SYST_CVR) & 0xFFFFFFu; }

#define PAINT_BYTES 8192u
#define PAINT 0xA5A5A5A5u
static uint32_t* paint_top;

__attribute__((noinline)) void platform_stack_paint(void) {
  /* 64 bytes below this frame's base: this function's own frame is left alone */
  paint_top = (uint32_t*)((uintptr_t)__builtin_frame_address(0) - 64u);
  for (uint32_t i = 0; i < PAINT_BYTES / 4; ++i) paint_top[-(int32_t)i] = PAINT;
}

uint32_t platform_stack_used(void) {
  uint32_t i = PAINT_BYTES / 4;
  while (i > 0 && paint_top[-(int32_t)(i - 1)] == PAINT) --i;
  return i * 4u + 64u; /* + the 16 words left unpainted above the painting point */
}

unsigned long platform_heap_bytes(void) { return heap_bytes_requested; }

/* A loop of exactly 3 instructions per iteration (subs, nop, bne): instructions per tick. */
void platform_calibrate(void) {
  const uint32_t n = 1000000;
  const uint32_t t0 = platform_ticks();
  __asm volatile(
      "mov r0, %0\n"
      "1: subs r0, r0, #1\n"
      "nop\n"
      "bne 1b\n" ::"r"(n)
      : "r0", "cc");
  const uint32_t ticks = (platform_ticks() - t0) & 0xFFFFFFu;
  char line[96] = "CALIBRATION instructions=";
  char* p = line + 25;
  p = text_uint(p, 3ul * n);
  const char* mid = " ticks=";
  while (*mid) *p++ = *mid++;
  p = text_uint(p, ticks);
  *p++ = '\n';
  *p = 0;
  semihost_write(line);
}

void platform_start_counter(void) {
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 0x5u; /* processor clock, counter on, no interrupt */
}
