/*
 * The Cortex-M4 half of the secured-set cost figures (bench/secure/run): every case of
 * secure_cases.h over SB_SETS sets in QEMU's mps2-an386 under -icount shift=0, each call
 * between two reads of SysTick as bench/m4/step_m4.c times the step (25 MHz: one tick per
 * 40 instructions, calibrated here against a loop of known length), and an empty call of the
 * same signature to subtract. Output over semihosting, one line:
 *   "m4: secure calls=N failed=F ticks_<case>=T ... ticks_empty=T"; exit status 1 on a failure.
 */
#include <stdbool.h>
#include <stdint.h>

#include "secure_cases.h"
#include "semihost.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define TICK_MASK 0xFFFFFFu
#define CAL_N 100000u

__attribute__((noipa)) static bool empty_case(void)
{
    return true;
}

#define TIMED(acc, ok, call)                                                                                           \
    do {                                                                                                               \
        const uint32_t a_ = SYST_CVR;                                                                                  \
        const bool r_ = call;                                                                                          \
        const uint32_t b_ = SYST_CVR;                                                                                  \
        (acc) += (uint64_t)((a_ - b_) & TICK_MASK);                                                                    \
        (ok) += r_ ? 0u : 1u;                                                                                          \
    } while (0)

static void put(const char *key, uint64_t v)
{
    char buf[24];
    sh_write0(" ");
    sh_write0(key);
    sh_write0("=");
    sh_write0(sh_utoa(v, buf));
}

int main(void)
{
    SYST_RVR = TICK_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 0x5u; /* enabled, processor clock, no interrupt */
    uint32_t cal = 0;
    {
        const uint32_t a = SYST_CVR;
        __asm volatile("   mov r0, %0\n"
                       "1: subs r0, r0, #1\n"
                       "   bne 1b\n" ::"r"(CAL_N)
                       : "r0", "cc");
        const uint32_t b = SYST_CVR;
        cal = (a - b) & TICK_MASK;
    }
    sh_write0("m4: calibration");
    put("loop_instr", 2u * CAL_N + 1u);
    put("loop_ticks", cal);
    sh_write0("\n");

    uint64_t t_verify = 0, t_sign = 0, t_replay = 0, t_cmac = 0, t_key = 0, t_empty = 0;
    unsigned failed = sb_init() ? 0u : 1u;
    for (unsigned i = 0u; i < SB_SETS; i++) {
        sb_prepare(i);
        TIMED(t_verify, failed, sb_verify());
        TIMED(t_sign, failed, sb_sign_reply());
        TIMED(t_replay, failed, sb_replay());
        TIMED(t_cmac, failed, sb_cmac());
        TIMED(t_key, failed, sb_key());
        TIMED(t_empty, failed, empty_case());
    }
    sh_write0("m4: secure");
    put("calls", SB_SETS);
    put("failed", failed);
    put("ticks_sb_verify", t_verify);
    put("ticks_sb_sign_reply", t_sign);
    put("ticks_sb_replay", t_replay);
    put("ticks_sb_cmac", t_cmac);
    put("ticks_sb_key", t_key);
    put("ticks_empty", t_empty);
    sh_write0("\n");
    sh_exit((failed == 0u) ? 0 : 1);
}
