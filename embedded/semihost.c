/* Semihosting (ARM's debug-trap I/O that QEMU implements with -semihosting): text output, exit,
 * and the newlib system calls the firmware links against. The heap grows from a fixed region
 * and counts what it hands out, so the firmware can show that control updates never ask for it. */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>

static int semihost_call(int op, const void* arg) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void semihost_write(const char* text) { semihost_call(0x04, text); /* SYS_WRITE0 */ }

/* One character from the debug console (SYS_READC); QEMU blocks until the host sends one. */
int semihost_readc(void) { return semihost_call(0x07, 0); }

__attribute__((noreturn)) void semihost_exit(int code) {
  /* SYS_EXIT with ADP_Stopped_ApplicationExit (QEMU exits 0) or RunTimeErrorUnknown (exits 1) */
  semihost_call(0x18, (const void*)(uintptr_t)(code == 0 ? 0x20026 : 0x20023));
  for (;;) {
  }
}

extern char _heap_start, _heap_end;
static char* heap_top = &_heap_start;
volatile unsigned long heap_bytes_requested = 0;

void* _sbrk(ptrdiff_t n) {
  if (heap_top + n > &_heap_end) {
    errno = ENOMEM;
    return (void*)-1;
  }
  char* old = heap_top;
  heap_top += n;
  heap_bytes_requested += (unsigned long)n;
  return old;
}

int _write(int fd, const char* buf, int len) {
  (void)fd;
  char chunk[65];
  for (int i = 0; i < len; i += 64) {
    int n = len - i < 64 ? len - i : 64;
    memcpy(chunk, buf + i, (size_t)n);
    chunk[n] = 0;
    semihost_write(chunk);
  }
  return len;
}
int _close(int fd) { (void)fd; return -1; }
int _fstat(int fd, struct stat* st) { (void)fd; st->st_mode = S_IFCHR; return 0; }
int _isatty(int fd) { (void)fd; return 1; }
int _lseek(int fd, int off, int whence) { (void)fd; (void)off; (void)whence; return 0; }
int _read(int fd, char* buf, int len) { (void)fd; (void)buf; (void)len; return 0; }
void _exit(int code) { semihost_exit(code); }
int _kill(int pid, int sig) { (void)pid; (void)sig; errno = EINVAL; return -1; }
int _getpid(void) { return 1; }
