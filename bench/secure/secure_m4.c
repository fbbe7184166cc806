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
#include "systick.h"

__attribute__((noipa)) static bool empty_case(void)
{
    return true;
}

/* One case timed (systick.h), its failure counted in ok. */
#define TIMED(acc, ok, call)                                                                                           \
    do {                                                                                                               \
        bool r_ = false;                                                                                               \
        BM4_TIMED(acc, r_ = call);                                                                                     \
        (ok) += r_ ? 0u : 1u;                                                                                          \
    } while (0)


int main(void)
{
    bm4_systick_calibrate("m4");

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
    bm4_put("calls", SB_SETS);
    bm4_put("failed", failed);
    bm4_put("ticks_sb_verify", t_verify);
    bm4_put("ticks_sb_sign_reply", t_sign);
    bm4_put("ticks_sb_replay", t_replay);
    bm4_put("ticks_sb_cmac", t_cmac);
    bm4_put("ticks_sb_key", t_key);
    bm4_put("ticks_empty", t_empty);
    sh_write0("\n");
    sh_exit((failed == 0u) ? 0 : 1);
}
