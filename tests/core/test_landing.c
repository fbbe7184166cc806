/* Reference page, "Maybe landed" and "Landed", plus freefall, ground effect and the
 * hover thrust in use. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "scenario.h"

#define GC LANDD_STATE_GROUND_CONTACT
#define ML LANDD_STATE_MAYBE_LANDED
#define LD LANDD_STATE_LANDED
#define STAGE 0.3333

static void fly_then_touch(scen_t *s)
{
    scen_init(s, "mc");
    scen_step(s);
    assert_false(scen_has(s, LD));
    scen_touchdown(s);
}

static void test_full_landing_takes_trigger_time(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    const double t = scen_until(&s, LD, true, 5.0);
    assert_true(t >= 3 * STAGE && t < 3 * STAGE + 0.05);
    assert_true(scen_has(&s, GC) && scen_has(&s, ML));
}

static void test_stages_follow_each_other(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    const double gc = scen_until(&s, GC, true, 5.0);
    assert_false(scen_has(&s, ML));
    const double ml = scen_until(&s, ML, true, 5.0);
    assert_false(scen_has(&s, LD));
    const double ld = scen_until(&s, LD, true, 5.0);
    assert_true(gc > 0.3 && ml > 0.3 && ld > 0.3);
    assert_true(ml < STAGE + 0.03 && ld < STAGE + 0.03);
}

/* Maybe landed: thrust <= MPC_THR_MIN + (MPC_THR_HOVER - MPC_THR_MIN) * 0.1 = 0.158 */
static void test_minimum_thrust_threshold(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_set(&s, "thrust", 0.157f);
    assert_true(scen_until(&s, ML, true, 3.0) > 0.0);
    fly_then_touch(&s);
    scen_set(&s, "thrust", 0.160f);
    assert_true(scen_until(&s, GC, true, 3.0) > 0.0);
    assert_true(scen_until(&s, ML, true, 3.0) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_MINIMUM_THRUST));
}

/* Outside height-rate control the limit is MPC_MANTHR_MIN + 0.01 = 0.09. */
static void test_minimum_thrust_in_manual_mode(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_set(&s, "climb_rate_control", 0.0f);
    scen_set(&s, "thrust", 0.085f);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    fly_then_touch(&s);
    scen_set(&s, "climb_rate_control", 0.0f);
    scen_set(&s, "thrust", 0.095f);
    assert_true(scen_until(&s, ML, true, 3.0) < 0.0);
}

/* Not rotating: |(wx, wy)| <= LNDMC_ROT_MAX = 20 deg/s = 0.349 rad/s; yaw is ignored. */
static void test_rotation_threshold(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_set(&s, "wx", 0.34f);
    scen_set(&s, "wz", 3.0f);
    assert_true(scen_until(&s, ML, true, 3.0) > 0.0);
    fly_then_touch(&s);
    scen_set(&s, "wx", 0.36f);
    assert_true(scen_until(&s, GC, true, 3.0) > 0.0);
    assert_true(scen_until(&s, ML, true, 3.0) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_NO_ROTATION));
}

/* PX4 1.14+: while landed, the vertical-speed and rotation limits are 2.5x wider. */
static void test_limits_widened_while_landed(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    scen_set(&s, "wx", 0.8f);   /* < 0.873 */
    scen_set(&s, "vz", 0.6f);   /* < 0.625 */
    scen_set(&s, "z_deriv", 0.6f);
    scen_run(&s, 2.0);
    assert_true(scen_has(&s, LD));
    scen_set(&s, "wx", 0.9f);
    scen_step(&s);
    assert_false(scen_has(&s, LD));
    assert_false(scen_has(&s, ML));
}

static void test_limits_not_widened_while_only_maybe_landed(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    assert_true(scen_until(&s, ML, true, 3.0) > 0.0);
    assert_false(scen_has(&s, LD));
    scen_set(&s, "wx", 0.5f); /* would pass the widened limit */
    scen_step(&s);
    assert_false(scen_has(&s, ML));
}

static void test_vertical_widening_bounds(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    scen_set(&s, "vz", 0.65f);
    scen_set(&s, "z_deriv", 0.65f);
    scen_step(&s);
    assert_false(scen_has(&s, LD));
    assert_false(scen_has(&s, GC));
}

/* Reference page: landed is left as soon as maybe landed is; any failing condition
 * takes all three stages down in the same step. */
static void test_landed_left_immediately(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    scen_set(&s, "thrust", 0.6f);
    scen_step(&s);
    assert_false(scen_has(&s, LD) || scen_has(&s, ML) || scen_has(&s, GC));
}

/* Only thrust and angular rate known: low thrust and no rotation for 8 s. */
static void test_eight_second_rule(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, true);
    scen_silence(&s, LANDD_GROUP_ACCELERATION, true);
    scen_run(&s, 1.1); /* the velocity times out after 1 s */
    const double t = scen_until(&s, ML, true, 12.0);
    assert_true(t > 6.8 && t < 8.05); /* 8 s of minimum thrust, of which 1.1 s already ran */
    assert_true(scen_until(&s, LD, true, 2.0) > 0.3);
    assert_false(scen_has(&s, GC));
}

static void test_eight_second_rule_restarts_on_thrust(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, true);
    scen_run(&s, 6.0);
    scen_set(&s, "thrust", 0.3f);
    scen_step(&s);
    scen_set(&s, "thrust", 0.05f);
    assert_true(scen_until(&s, ML, true, 7.5) < 0.0);
    assert_true(scen_until(&s, ML, true, 1.0) > 0.0);
}

/* Freefall: specific force below 2 m/s^2 for 0.3 s; it blocks maybe landed. */
static void test_freefall(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_set(&s, "az", -1.0f);
    scen_set(&s, "ax", 1.0f);
    const double t = scen_until(&s, LANDD_STATE_FREEFALL, true, 2.0);
    assert_true(t >= 0.3 && t < 0.32);
    scen_set(&s, "az", -2.1f);
    scen_set(&s, "ax", 0.0f);
    scen_step(&s);
    assert_false(scen_has(&s, LANDD_STATE_FREEFALL));
    scen_run(&s, 1.0);
    assert_false(scen_has(&s, LANDD_STATE_FREEFALL));
}

static void test_freefall_blocks_maybe_landed(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_set(&s, "az", 0.0f);
    assert_true(scen_until(&s, GC, true, 3.0) > 0.0);
    assert_true(scen_until(&s, ML, true, 3.0) < 0.0);
    assert_true(scen_has(&s, LANDD_STATE_FREEFALL));
}

/* Hover thrust: MPC_THR_HOVER until a valid estimate, then the last valid estimate. */
static void test_hover_estimate_kept_after_it_goes_invalid(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_set(&s, "hover_thrust", 0.6f);
    scen_set(&s, "hte_valid", 1.0f);
    scen_run(&s, 0.5);
    scen_set(&s, "hte_valid", 0.0f);
    scen_set(&s, "hover_thrust", 0.2f); /* ignored: not valid */
    scen_run(&s, 1.5);                   /* estimate no longer "available": factor 0.3 */
    scen_touchdown(&s);
    scen_set(&s, "vz_setpoint", 0.0f);
    scen_set(&s, "climb_rate_control", 0.0f);
    scen_set(&s, "hte_valid", 0.0f);
    scen_set(&s, "thrust", 0.26f); /* 0.12 + (0.6 - 0.12) * 0.3 = 0.264; with 0.5 it would be 0.234 */
    assert_true(scen_until(&s, GC, true, 2.0) > 0.0);
}

static void test_hover_param_until_an_estimate(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_param(&s, "MPC_THR_HOVER", 0.7f);
    scen_set(&s, "climb_rate_control", 0.0f);
    scen_set(&s, "thrust", 0.29f); /* 0.12 + 0.58 * 0.3 = 0.294 */
    assert_true(scen_until(&s, GC, true, 2.0) > 0.0);
}

static void test_hover_estimate_ignored_when_disabled(void **st)
{
    (void)st;
    scen_t s;
    fly_then_touch(&s);
    scen_param(&s, "MPC_USE_HTE", 0.0f);
    scen_set(&s, "hover_thrust", 0.6f);
    scen_set(&s, "hte_valid", 1.0f);
    scen_set(&s, "thrust", 0.30f); /* would be low with the estimate (0.408), not with 0.234 */
    assert_true(scen_until(&s, GC, true, 2.0) < 0.0);
}

/* An estimate lost during a descent stays in use (the 0.6 factor). */
static void test_hover_estimate_stays_in_use_during_descent(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_set(&s, "hover_thrust", 0.6f);
    scen_set(&s, "hte_valid", 1.0f);
    scen_set(&s, "vz_setpoint", 0.5f);
    scen_run(&s, 0.5);
    scen_set(&s, "hte_valid", 0.0f);
    scen_run(&s, 2.0);
    scen_touchdown(&s);
    scen_set(&s, "hte_valid", 0.0f);
    scen_set(&s, "thrust", 0.40f); /* < 0.408 only with the estimate's 0.6 factor */
    assert_true(scen_until(&s, GC, true, 2.0) > 0.0);
}

/* Ground effect: take-off ramp-up, flight below LNDMC_ALT_GND, or descending slowly. */
static void test_ground_effect_during_rampup(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_step(&s);
    assert_false(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
    scen_set(&s, "takeoff_state", (float)LANDD_TAKEOFF_STATE_RAMPUP);
    scen_step(&s);
    assert_true(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
}

static void test_ground_effect_below_alt_gnd(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_set(&s, "dist_bottom_valid", 1.0f);
    scen_set(&s, "dist_bottom", 1.9f);
    scen_step(&s);
    assert_true(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
    scen_set(&s, "dist_bottom", 2.1f);
    scen_step(&s);
    assert_false(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
    scen_set(&s, "dist_bottom", 1.0f);
    scen_param(&s, "LNDMC_ALT_GND", -1.0f);
    scen_step(&s);
    assert_false(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
}

static void test_ground_effect_while_descending(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_set(&s, "vz_setpoint", 0.5f);
    scen_step(&s);
    assert_true(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
    scen_set(&s, "vx", 2.0f);
    scen_step(&s);
    assert_false(scen_has(&s, LANDD_STATE_IN_GROUND_EFFECT));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_landing_takes_trigger_time),
        cmocka_unit_test(test_stages_follow_each_other),
        cmocka_unit_test(test_minimum_thrust_threshold),
        cmocka_unit_test(test_minimum_thrust_in_manual_mode),
        cmocka_unit_test(test_rotation_threshold),
        cmocka_unit_test(test_limits_widened_while_landed),
        cmocka_unit_test(test_limits_not_widened_while_only_maybe_landed),
        cmocka_unit_test(test_vertical_widening_bounds),
        cmocka_unit_test(test_landed_left_immediately),
        cmocka_unit_test(test_eight_second_rule),
        cmocka_unit_test(test_eight_second_rule_restarts_on_thrust),
        cmocka_unit_test(test_freefall),
        cmocka_unit_test(test_freefall_blocks_maybe_landed),
        cmocka_unit_test(test_hover_estimate_kept_after_it_goes_invalid),
        cmocka_unit_test(test_hover_param_until_an_estimate),
        cmocka_unit_test(test_hover_estimate_ignored_when_disabled),
        cmocka_unit_test(test_hover_estimate_stays_in_use_during_descent),
        cmocka_unit_test(test_ground_effect_during_rampup),
        cmocka_unit_test(test_ground_effect_below_alt_gnd),
        cmocka_unit_test(test_ground_effect_while_descending),
    };
    return cmocka_run_group_tests_name("landing", tests, NULL, NULL);
}
