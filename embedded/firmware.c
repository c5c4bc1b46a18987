/* The replay firmware for QEMU's mps2-an386 (Cortex-M4F): the replay of replay.c on the platform
 * of platform_m4.c. Run under `qemu-system-arm -machine mps2-an386 -icount shift=0 -semihosting
 * -nographic -kernel`. */
#include "replay.h"

void semihost_write(const char* text);
void platform_start_counter(void);
void platform_calibrate(void);

int main(void) {
  platform_start_counter();
  platform_calibrate();
  const int failed = replay_all();
  semihost_write(failed == 0 ? "DONE ok\n" : "DONE failed\n");
  return failed == 0 ? 0 : 1;
}
