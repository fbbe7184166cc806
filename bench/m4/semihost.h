/* ARM semihosting (bkpt 0xAB), as QEMU's -semihosting serves it: text to QEMU's stdout and
 * the exit status of the run. The bench images' only I/O. */
#ifndef BENCH_M4_SEMIHOST_H
#define BENCH_M4_SEMIHOST_H

#include <stdint.h>

void sh_write0(const char *s);
/* Ends the QEMU run: status 0 -> qemu exits 0, anything else -> qemu exits 1. */
__attribute__((noreturn)) void sh_exit(int status);
/* Decimal text of v into buf (at least 21 bytes); returns buf. */
char *sh_utoa(uint64_t v, char *buf);

#endif
