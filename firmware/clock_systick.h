/*
 * The port's microsecond clock: the CMSDK APB timer 0 free-running at 25 MHz, widened to
 * 64 bits on every read, so it never wraps (clock_systick.c says why not SysTick's count).
 * SysTick interrupts every millisecond only to wake the main loop (backup steps, the
 * watchdog kick).
 */
#ifndef LANDD_FW_CLOCK_SYSTICK_H
#define LANDD_FW_CLOCK_SYSTICK_H

#include <stdint.h>

void clock_init(void);
uint64_t clock_now_us(void);

#endif
