/*
 * The board's "flash": five pages of PSRAM (the parameter store's two, the key slot's two,
 * the provisioning page: firmware/key_slot.h) at __flash_start (mps2_an386.ld), outside every
 * segment QEMU loads, so a system reset (the watchdog's, SYSRESETREQ, QEMU's
 * system_reset) leaves them as they were; only quitting QEMU loses them. Flash rules are
 * kept: erase sets a page to 0xFF, programming can only clear bits (a byte programmed
 * twice is the AND of both), and what was programmed is read back; and those of the flash
 * it stands for: programming in whole units of FLASH_EMUL_PROGRAM_UNIT bytes, each once
 * after its erase, and an erase that takes FLASH_EMUL_ERASE_US, longer than the watchdog
 * lets the loop stall (main.c), so the store must serve the watchdog while it runs.
 * Both are build-time constants: `make firmware FW_FLASH_UNIT=16` builds an H7-like flash.
 */
#ifndef LANDD_FW_FLASH_EMUL_H
#define LANDD_FW_FLASH_EMUL_H

#include <stdint.h>

#include "flash_store.h"

/* Program granularity: 1 (STM32F4), 8 (L4/G4, the default) or 16 (H7). */
#ifndef FLASH_EMUL_PROGRAM_UNIT
#define FLASH_EMUL_PROGRAM_UNIT 8u
#endif
/* One page's erase time: beyond the watchdog period (main.c's WDOG_TIMEOUT_US, 0.5 s), whose NMI
 * stops the board until the reset: an erase that did not serve it resets the board. */
#define FLASH_EMUL_ERASE_US 600000u
/* The largest page the driver keeps unit marks for (the linker script's page is 2 KiB). */
#define FLASH_EMUL_PAGE_MAX 2048u

/* The drivers for flash_store.c; wait is called between polls of an erase (the watchdog).
 * The parameter store's two pages, the key slot's two (key_slot.h), and the provisioning
 * page (its page 0 only: a programmer writes a key store blob there, key_slot.h). */
const flash_dev_t *flash_emul_dev(void (*wait)(void *ctx));
const flash_dev_t *flash_emul_key_dev(void (*wait)(void *ctx));
const flash_dev_t *flash_emul_provision_dev(void (*wait)(void *ctx));

#if LANDD_FW_TEST_HOOKS
/* A test's power cut: after ops more byte operations (erase or program) the board resets,
 * leaving the page as far as it got (vendor line "!T", tests/firmware/test_qemu_node.py).
 * The test image only. */
void flash_emul_tear_after(uint32_t ops);
#endif

#endif
