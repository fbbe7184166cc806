/*
 * The host half of the secured-set cost figures (bench/secure/run): every case of
 * secure_cases.h over SB_SETS sets, checked; callgrind --toggle-collect=CASE counts one of
 * them, and the run divides by the calls this prints ("calls=N").
 *
 *   secure_bench    exit 0 when every case did what it should, 1 otherwise
 */
#include <stdio.h>

#include "secure_cases.h"

int main(void)
{
    if (!sb_init()) {
        fprintf(stderr, "secure_bench: the bench key was refused\n");
        return 1;
    }
    unsigned bad = 0u;
    for (unsigned i = 0u; i < SB_SETS; i++) {
        sb_prepare(i);
        bad += sb_verify() ? 0u : 1u;
        bad += sb_sign_reply() ? 0u : 1u;
        bad += sb_replay() ? 0u : 1u;
        bad += sb_cmac() ? 0u : 1u;
        bad += sb_key() ? 0u : 1u;
    }
    printf("secure_bench: calls=%u failed=%u\n", (unsigned)SB_SETS, bad);
    return (bad == 0u) ? 0 : 1;
}
