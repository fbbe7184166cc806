/*
 * The board's "flash": two pages of PSRAM at __flash_start (mps2_an386.ld), outside every
 * segment QEMU loads, so a system reset (the watchdog's, SYSRESETREQ, QEMU's
 * system_reset) leaves them as they were; only quitting QEMU loses them. Flash rules are
 * kept: erase sets a page to 0xFF, programming can only clear bits (a byte programmed
 * twice is the AND of both), and what was programmed is read back.
 */
#ifndef LANDD_FW_FLASH_EMUL_H
#define LANDD_FW_FLASH_EMUL_H

#include <stdint.h>

#include "flash_store.h"

/* The driver for flash_store.c. */
const flash_dev_t *flash_emul_dev(void);

#if LANDD_FW_TEST_HOOKS
/* A test's power cut: after ops more byte operations (erase or program) the board resets,
 * leaving the page as far as it got (vendor line "!T", tests/firmware/test_qemu_node.py).
 * The test image only. */
void flash_emul_tear_after(uint32_t ops);
#endif

#endif
