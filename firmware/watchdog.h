/*
 * The CMSDK APB watchdog of the MPS2 (0x40008000) and why the board last reset.
 *
 * The watchdog counts down from its load value; at zero it raises its interrupt (the NMI
 * on MPS2) and reloads; at zero again with the interrupt still set it resets the system.
 * main() kicks it once a loop iteration, and the loop wakes at least every millisecond
 * (SysTick), so only a stalled loop lets it fire. The NMI records "watchdog" in a word
 * that no reset clears (mps2_an386.ld: __noinit_start) and waits for the reset; the next
 * boot reports it (main.c's boot line) so a test sees a watchdog reset for what it is.
 */
#ifndef LANDD_FW_WATCHDOG_H
#define LANDD_FW_WATCHDOG_H

#include <stdint.h>

typedef enum {
    WDOG_RESET_POWER_ON = 0, /* first boot: the no-init word held no record */
    WDOG_RESET_SOFT,         /* a reset without a record: SYSRESETREQ, QEMU's system_reset */
    WDOG_RESET_WATCHDOG,     /* the watchdog fired: the loop stalled */
    WDOG_RESET_FAULT         /* a fault or an unexpected interrupt, then the watchdog */
} wdog_reset_t;

/* Reads and re-arms the reset record: call once at boot, before wdog_start. */
wdog_reset_t wdog_reset_reason(void);
const char *wdog_reset_name(wdog_reset_t r);

/* Starts the watchdog: the NMI after timeout_us without a kick, the reset after twice that. */
void wdog_start(uint32_t timeout_us);
void wdog_kick(void);

/* From a fault handler: records a fault, so the watchdog reset that follows says so. */
void wdog_note_fault(void);

/* How many boots since power-on (kept in the no-init block). */
uint32_t wdog_boot_count(void);

#endif
