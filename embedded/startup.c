/* Bare-metal start-up for the Cortex-M4 firmware: vector table, .data copy, .bss clear, FPU on,
 * C/C++ constructors, main, and a semihosting exit with main's result. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void __libc_init_array(void);
extern int main(void);
__attribute__((noreturn)) void semihost_exit(int code);

void Reset_Handler(void);
void Fault_Handler(void);

__attribute__((section(".isr_vector"), used)) static const void* const vectors[16] = {
    &_estack, (const void*)Reset_Handler, (const void*)Fault_Handler, (const void*)Fault_Handler,
    (const void*)Fault_Handler, (const void*)Fault_Handler, (const void*)Fault_Handler, 0, 0, 0, 0,
    (const void*)Fault_Handler, (const void*)Fault_Handler, 0, (const void*)Fault_Handler, (const void*)Fault_Handler};

void Reset_Handler(void) {
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  /* CPACR: full access to coprocessors 10 and 11, the single-precision FPU */
  *(volatile uint32_t*)0xE000ED88 |= (0xFu << 20);
  __asm volatile("dsb\n isb");
  __libc_init_array();
  semihost_exit(main());
}

void Fault_Handler(void) { semihost_exit(99); }
