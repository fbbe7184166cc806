/* The M4 bench images' one timing method (bench/README.md, figure 6): SysTick's 24-bit
 * down-counter read around each call in QEMU's mps2-an386 under -icount shift=0, where it
 * runs at 25 MHz, one tick per 40 instructions. The per-call reading is coarse; the images
 * sum the ticks over every call and print the sums, with the sum of an empty call of the same
 * signature timed the same way beside each (the timer reads, the argument set-up, the call),
 * and bench/m4/run (bench/secure/run) subtracts it and converts ticks to instructions by
 * the calibration line: the ticks of a loop of exactly 2 * BM4_CAL_N + 1 instructions.
 * Used by step_m4.c, dc_m4.c and bench/secure/secure_m4.c. */
#ifndef BENCH_M4_SYSTICK_H
#define BENCH_M4_SYSTICK_H

#include <stdint.h>

#define BM4_SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define BM4_SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define BM4_SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define BM4_TICK_MASK 0xFFFFFFu
#define BM4_CAL_N 100000u

/* Adds the SysTick ticks `call` (a statement) took to the uint64_t acc. The counter counts
 * down and wraps at 24 bits: one call must take less than 2^24 ticks (0.67 s virtual). */
#define BM4_TIMED(acc, call)                                                                                           \
    do {                                                                                                               \
        const uint32_t a_ = BM4_SYST_CVR;                                                                              \
        call;                                                                                                          \
        const uint32_t b_ = BM4_SYST_CVR;                                                                              \
        (acc) += (uint64_t)((a_ - b_) & BM4_TICK_MASK);                                                                \
    } while (0)

/* Starts SysTick free-running from the processor clock (no interrupt), runs the calibration
 * loop and prints "<prefix>: calibration loop_instr=N loop_ticks=T" over semihosting. */
void bm4_systick_calibrate(const char *prefix);

/* " key=value" over semihosting, the images' output format. */
void bm4_put(const char *key, uint64_t v);

#endif
