/*
 * The port's microsecond clock: SysTick on the processor clock (25 MHz), interrupting every
 * millisecond; the interrupt widens it to 64 bits, so it never wraps. The interrupt also
 * wakes the main loop at least once a millisecond (backup steps, the watchdog kick).
 */
#ifndef LANDD_FW_CLOCK_SYSTICK_H
#define LANDD_FW_CLOCK_SYSTICK_H

#include <stdint.h>

void clock_init(void);
uint64_t clock_now_us(void);

#endif
