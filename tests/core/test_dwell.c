/* landd_dwell_us() against the double formula it replaced, for every float bit pattern.
 *
 * The core must not use double (a Cortex-M4F would call software helpers for it), so the
 * dwell is computed from the float's mantissa and exponent with integers. This test is the
 * proof that nothing changed: the reference below is the former implementation, and the
 * two are compared on all 2^32 patterns (every float in [0, LANDD_MAX_DWELL_S) and also
 * negatives, zeros, subnormals, the limit and beyond, infinities and every NaN), a few
 * seconds on a host. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "landd.h"

/* The former landd_dwell_us(), verbatim in its arithmetic. */
static uint64_t dwell_us_double(float s)
{
    uint64_t us = LANDD_MAX_DWELL_US;
    if (s <= 0.0f) {
        us = 0u;
    } else if (s < (float)LANDD_MAX_DWELL_S) {
        us = (uint64_t)((double)s * 1e6);
    }
    return us;
}

static float from_bits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof(f));
    return f;
}

static void test_known_values(void **st)
{
    (void)st;
    assert_int_equal(landd_dwell_us(1.0f), 1000000u);
    assert_int_equal(landd_dwell_us(0.3f), 300000u);     /* 0.3f is 0.30000001192... */
    assert_int_equal(landd_dwell_us(0.1f), 100000u);     /* 0.1f is 0.10000000149... */
    assert_int_equal(landd_dwell_us(0.7f), 699999u);     /* 0.7f is 0.69999998807...: truncated */
    assert_int_equal(landd_dwell_us(1e-6f), 0u);         /* 9.99999997e-7 s */
    assert_int_equal(landd_dwell_us(2e-6f), 1u);
    assert_int_equal(landd_dwell_us(nextafterf(3600.0f, 0.0f)), 3599999755u);
    assert_int_equal(landd_dwell_us(3600.0f), LANDD_MAX_DWELL_US);
    assert_int_equal(landd_dwell_us(INFINITY), LANDD_MAX_DWELL_US);
    assert_int_equal(landd_dwell_us(NAN), LANDD_MAX_DWELL_US);
    assert_int_equal(landd_dwell_us(-NAN), LANDD_MAX_DWELL_US);
    assert_int_equal(landd_dwell_us(-INFINITY), 0u);
    assert_int_equal(landd_dwell_us(-0.0f), 0u);
    assert_int_equal(landd_dwell_us(from_bits(1u)), 0u); /* the smallest subnormal */
}

/* Every one of the 2^32 patterns; stops at the first difference and names it. */
static void test_every_float_matches_double(void **st)
{
    (void)st;
    uint32_t b = 0u;
    uint64_t checked = 0u;
    do {
        const float s = from_bits(b);
        const uint64_t got = landd_dwell_us(s);
        const uint64_t want = dwell_us_double(s);
        if (got != want) {
            fail_msg("bits 0x%08x (%.9g s): %llu us, double gives %llu", (unsigned)b, (double)s,
                     (unsigned long long)got, (unsigned long long)want);
        }
        checked++;
        b++;
    } while (b != 0u);
    assert_int_equal(checked, 1ull << 32);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_values),
        cmocka_unit_test(test_every_float_matches_double),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
