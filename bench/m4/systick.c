/* See systick.h. */
#include "systick.h"

#include "semihost.h"

void bm4_put(const char *key, uint64_t v)
{
    char buf[24];
    sh_write0(" ");
    sh_write0(key);
    sh_write0("=");
    sh_write0(sh_utoa(v, buf));
}

void bm4_systick_calibrate(const char *prefix)
{
    BM4_SYST_RVR = BM4_TICK_MASK;
    BM4_SYST_CVR = 0u;
    BM4_SYST_CSR = 0x5u; /* enabled, processor clock, no interrupt */
    uint32_t cal = 0u;
    {
        const uint32_t a = BM4_SYST_CVR;
        __asm volatile("   mov r0, %0\n"
                       "1: subs r0, r0, #1\n"
                       "   bne 1b\n" ::"r"(BM4_CAL_N)
                       : "r0", "cc");
        const uint32_t b = BM4_SYST_CVR;
        cal = (a - b) & BM4_TICK_MASK;
    }
    sh_write0(prefix);
    sh_write0(": calibration");
    bm4_put("loop_instr", (2u * BM4_CAL_N) + 1u);
    bm4_put("loop_ticks", cal);
    sh_write0("\n");
}
