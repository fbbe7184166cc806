/* Inputs: range checks, NaN/Inf, validity flags, group timeouts and time going backwards. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "scenario.h"

#define VEL(i) (LANDD_BIT(LANDD_SIG_VX + (i)))

static void write_velocity(landd_inputs_t *in, uint64_t now, float vx, float vy, float vz, float zd,
                           float xy_ok, float z_ok, float zd_ok, uint64_t *rejected)
{
    const float v[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {vx, vy, vz, zd, xy_ok, z_ok, zd_ok};
    (void)landd_inputs_write(in, &landd_spec, LANDD_GROUP_LOCAL_VELOCITY, now, v,
                             LANDD_GROUP_LOCAL_VELOCITY_COUNT, rejected);
}

static void test_good_values_accepted(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    uint64_t rej = 1;
    write_velocity(&in, 1, 1.0f, -2.0f, 0.5f, 0.4f, 1, 1, 1, &rej);
    assert_int_equal(rej, 0);
    assert_true((in.good & LANDD_BIT(LANDD_SIG_VZ)) != 0u);
    assert_float_equal(in.value[LANDD_SIG_VY], -2.0f, 0.0f);
}

static void test_nan_inf_and_range_rejected(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    uint64_t rej = 0;
    write_velocity(&in, 1, NAN, INFINITY, 100.5f, 0.0f, 1, 1, 1, &rej);
    assert_int_equal(rej, LANDD_BIT(LANDD_SIG_VX) | LANDD_BIT(LANDD_SIG_VY) | LANDD_BIT(LANDD_SIG_VZ));
    assert_int_equal(in.good & rej, 0);
    assert_true((in.good & LANDD_BIT(LANDD_SIG_Z_DERIV)) != 0u);
    /* A bool must be 0 or 1 */
    write_velocity(&in, 2, 0, 0, 0, 0, 0.5f, 2.0f, 1, &rej);
    assert_true((rej & LANDD_BIT(LANDD_SIG_V_XY_VALID)) && (rej & LANDD_BIT(LANDD_SIG_V_Z_VALID)));
    /* ...and a flag that is rejected takes the signals it validates with it. */
    assert_int_equal(in.good & (LANDD_BIT(LANDD_SIG_VX) | LANDD_BIT(LANDD_SIG_VY) | LANDD_BIT(LANDD_SIG_VZ)), 0);
}

static void test_validity_flag_false_makes_signal_lost(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    write_velocity(&in, 1, 0, 0, 0, 0, 1, 0, 1, NULL);
    assert_true((in.good & LANDD_BIT(LANDD_SIG_VX)) != 0u);
    assert_int_equal(in.good & LANDD_BIT(LANDD_SIG_VZ), 0);
}

static void test_wrong_count_or_group_rejected(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    const float v[8] = {0};
    assert_int_equal(landd_inputs_write(&in, &landd_spec, LANDD_GROUP_LOCAL_VELOCITY, 1, v, 3, NULL), LANDD_ERR_ARG);
    assert_int_equal(landd_inputs_write(&in, &landd_spec, LANDD_N_GROUPS, 1, v, 1, NULL), LANDD_ERR_ARG);
    assert_int_equal(in.received, 0);
}

/* A whole write checks every value before it stores any: a refused sample changes nothing,
 * not even the values that were good; a rejected value allowed to be lost is stored as lost. */
static void test_whole_write_is_all_or_nothing(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    write_velocity(&in, 1, 1.0f, 2.0f, 0.5f, 0.4f, 1, 1, 1, NULL);
    landd_inputs_t before;
    memcpy(&before, &in, sizeof(in));
    const float bad[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {3.0f, 4.0f, 100.5f, NAN, 1, 1, 1};
    uint64_t rej = 0;
    assert_int_equal(landd_inputs_write_whole(&in, &landd_spec, LANDD_GROUP_LOCAL_VELOCITY, 2, bad,
                                              LANDD_GROUP_LOCAL_VELOCITY_COUNT, 0u, &rej),
                     LANDD_ERR_REJECTED);
    assert_int_equal(rej, LANDD_BIT(LANDD_SIG_VZ) | LANDD_BIT(LANDD_SIG_Z_DERIV));
    assert_memory_equal(&in, &before, sizeof(in)); /* nothing stored, not even vx, vy, the stamp */
    /* z_deriv (NaN) may be lost: still refused, for vz */
    const uint64_t zd = LANDD_BIT(LANDD_SIG_Z_DERIV - LANDD_SIG_VX);
    assert_int_equal(landd_inputs_write_whole(&in, &landd_spec, LANDD_GROUP_LOCAL_VELOCITY, 2, bad,
                                              LANDD_GROUP_LOCAL_VELOCITY_COUNT, zd, &rej),
                     LANDD_ERR_REJECTED);
    assert_int_equal(rej, LANDD_BIT(LANDD_SIG_VZ));
    assert_memory_equal(&in, &before, sizeof(in));
    /* vz good: taken, z_deriv stored as lost */
    const float ok[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {3.0f, 4.0f, 0.5f, NAN, 1, 1, 1};
    assert_int_equal(landd_inputs_write_whole(&in, &landd_spec, LANDD_GROUP_LOCAL_VELOCITY, 2, ok,
                                              LANDD_GROUP_LOCAL_VELOCITY_COUNT, zd, &rej),
                     LANDD_OK);
    assert_int_equal(rej, 0u);
    float v = 0.0f;
    assert_true(landd_input_good(&in, LANDD_SIG_VX, &v));
    assert_float_equal(v, 3.0f, 0.0f);
    assert_false(landd_input_good(&in, LANDD_SIG_Z_DERIV, &v));
    assert_float_equal(v, 3.0f, 0.0f); /* left as it was */
    assert_int_equal(landd_inputs_write_whole(&in, &landd_spec, LANDD_N_GROUPS, 2, ok, 1u, 0u, NULL), LANDD_ERR_ARG);
}

/* The groups received and fresh, as the step judges them: written, not in the future, and
 * younger than the group's timeout. */
static void test_fresh_and_received_groups(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    const uint32_t vel = 1u << LANDD_GROUP_LOCAL_VELOCITY;
    assert_int_equal(landd_received_groups(&in), 0u);
    assert_int_equal(landd_fresh_groups(&landd_spec, &in, 0u), 0u);
    const uint64_t t = 5000000u;
    write_velocity(&in, t, 0, 0, 0, 0, 1, 1, 1, NULL);
    const uint64_t timeout = landd_spec.groups[LANDD_GROUP_LOCAL_VELOCITY].timeout_us;
    assert_int_equal(landd_received_groups(&in), vel);
    assert_int_equal(landd_fresh_groups(&landd_spec, &in, t), vel);
    assert_int_equal(landd_fresh_groups(&landd_spec, &in, t + timeout - 1u), vel);
    assert_int_equal(landd_fresh_groups(&landd_spec, &in, t + timeout), 0u);
    assert_int_equal(landd_fresh_groups(&landd_spec, &in, t - 1u), 0u); /* stamped after now */
    assert_int_equal(landd_received_groups(&in), vel); /* received stays */
}

/* A group not refreshed within its timeout is lost, and the output says so. */
static void test_group_timeout(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_run(&s, 0.1);
    assert_int_equal(s.out.lost & LANDD_BIT(LANDD_SIG_VZ), 0);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, true);
    scen_run(&s, 0.98);
    assert_int_equal(s.out.lost & LANDD_BIT(LANDD_SIG_VZ), 0);
    scen_run(&s, 0.03);
    assert_true((s.out.lost & LANDD_BIT(LANDD_SIG_VZ)) != 0u);
    assert_true((s.out.lost & LANDD_BIT(LANDD_SIG_VX)) != 0u);
    assert_int_equal(s.out.lost & LANDD_BIT(LANDD_SIG_THRUST), 0);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, false);
    scen_step(&s);
    assert_int_equal(s.out.lost & LANDD_BIT(LANDD_SIG_VZ), 0);
}

static void test_nothing_received_is_all_lost(void **st)
{
    (void)st;
    landd_t d;
    landd_inputs_t in;
    landd_output_t out;
    landd_init(&d, &landd_spec, &landd_vehicle_mc);
    landd_inputs_clear(&in);
    assert_int_equal(landd_step(&d, 1000, &in, &out), LANDD_OK);
    assert_int_equal(out.lost, LANDD_BIT(LANDD_N_SIGNALS) - 1u);
    /* Arming and thrust unknown: nothing backs a claim of being on the ground. */
    assert_false((out.states & LANDD_STATE_LANDED) != 0u);
    assert_false((out.states & LANDD_STATE_DISARM_REQUEST) != 0u);
}

/* Time going backwards: that step reports it, sees every input lost, and no timer fires
 * early: the waits restart. */
static void test_time_backwards_never_fires_a_timer_early(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_step(&s);
    scen_touchdown(&s);
    scen_run(&s, 0.3); /* ground contact almost due */
    landd_output_t out;
    assert_int_equal(landd_step(&s.d, s.now_us - 200000u, &s.in, &out), LANDD_ERR_TIME);
    assert_int_equal(out.lost, LANDD_BIT(LANDD_N_SIGNALS) - 1u);
    assert_false((out.states & LANDD_STATE_GROUND_CONTACT) != 0u);
    s.now_us -= 200000u;
    const double t = scen_until(&s, LANDD_STATE_GROUND_CONTACT, true, 2.0);
    assert_true(t >= 0.33);
}

/* Timers keep 32-bit start times: a wait pending across a gap between two steps longer than
 * 2^32 us (71 minutes) still sees its whole elapsed time, as it would with 64 bits (the low
 * 32 bits alone would say 0.1 s here, and ground contact would wait on). */
static void test_wait_across_a_step_gap_longer_than_32_bits_fires(void **st)
{
    (void)st;
    static const uint64_t gaps[] = {(1ULL << 32) + 1000u, LANDD_MAX_STEP_GAP_US, LANDD_MAX_STEP_GAP_US + 1u};
    for (size_t i = 0; i < sizeof(gaps) / sizeof(gaps[0]); i++) {
        scen_t s;
        scen_init(&s, "mc");
        scen_step(&s);
        scen_touchdown(&s);
        scen_run(&s, 0.1); /* ground contact pending, due after 0.33 s */
        assert_false(scen_has(&s, LANDD_STATE_GROUND_CONTACT));
        s.now_us += gaps[i] - SCEN_STEP_US;
        scen_step(&s);
        assert_true(scen_has(&s, LANDD_STATE_GROUND_CONTACT));
    }
}

/* After such a gap a wait that starts anew still takes its whole dwell. */
static void test_wait_started_after_a_long_gap_takes_its_dwell(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_step(&s);
    scen_hover(&s);
    scen_run(&s, 1.0);
    s.now_us += (1ULL << 32) + 5000u;
    scen_touchdown(&s);
    const double t = scen_until(&s, LANDD_STATE_GROUND_CONTACT, true, 2.0);
    assert_true(t >= 0.33 && t < 0.4);
}

static void test_step_rejects_null(void **st)
{
    (void)st;
    landd_t d;
    landd_inputs_t in;
    landd_output_t out;
    landd_init(&d, &landd_spec, &landd_vehicle_mc);
    landd_inputs_clear(&in);
    assert_int_equal(landd_step(NULL, 1, &in, &out), LANDD_ERR_ARG);
    assert_int_equal(landd_step(&d, 1, NULL, &out), LANDD_ERR_ARG);
    assert_int_equal(landd_step(&d, 1, &in, NULL), LANDD_ERR_ARG);
}

/* The conditions bitmask shows why it did or did not land. */
static void test_condition_bits_report_each_condition(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_step(&s);
    assert_false(scen_cond(&s, LANDD_COND_LOW_THRUST));
    assert_true(scen_cond(&s, LANDD_COND_NO_VERTICAL_MOVEMENT));
    assert_true(scen_cond(&s, LANDD_COND_NO_HORIZONTAL_MOVEMENT));
    assert_true(scen_cond(&s, LANDD_COND_NO_ROTATION));
    assert_true(scen_cond(&s, LANDD_COND_CLOSE_TO_GROUND_OR_SKIPPED));
    assert_false(scen_cond(&s, LANDD_COND_IN_DESCEND));
    assert_false(scen_cond(&s, LANDD_COND_MINIMUM_THRUST));
    scen_touchdown(&s);
    scen_step(&s);
    assert_true(scen_cond(&s, LANDD_COND_LOW_THRUST));
    assert_true(scen_cond(&s, LANDD_COND_IN_DESCEND));
    assert_true(scen_cond(&s, LANDD_COND_MINIMUM_THRUST));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_values_accepted),
        cmocka_unit_test(test_nan_inf_and_range_rejected),
        cmocka_unit_test(test_validity_flag_false_makes_signal_lost),
        cmocka_unit_test(test_wrong_count_or_group_rejected),
        cmocka_unit_test(test_whole_write_is_all_or_nothing),
        cmocka_unit_test(test_fresh_and_received_groups),
        cmocka_unit_test(test_group_timeout),
        cmocka_unit_test(test_nothing_received_is_all_lost),
        cmocka_unit_test(test_time_backwards_never_fires_a_timer_early),
        cmocka_unit_test(test_wait_across_a_step_gap_longer_than_32_bits_fires),
        cmocka_unit_test(test_wait_started_after_a_long_gap_takes_its_dwell),
        cmocka_unit_test(test_step_rejects_null),
        cmocka_unit_test(test_condition_bits_report_each_condition),
    };
    return cmocka_run_group_tests_name("inputs", tests, NULL, NULL);
}
