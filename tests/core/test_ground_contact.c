/* Reference page, "Ground contact": each condition on both sides of its threshold,
 * the stage dwell (LNDMC_TRIG_TIME / 3, x3 without a range reading) and immediate exit. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "scenario.h"

#define GC LANDD_STATE_GROUND_CONTACT
#define STAGE 0.3333 /* LNDMC_TRIG_TIME / 3 with the default 1 s */
#define NEVER 3.0    /* long enough for any stage at default parameters */

static double gc_after(scen_t *s) { return scen_until(s, GC, true, NEVER); }

static void touch(scen_t *s)
{
    scen_init(s, "mc");
    scen_step(s); /* in flight: every stage left at once */
    assert_false(scen_has(s, GC));
    scen_touchdown(s);
    scen_set(s, "thrust", 0.2f); /* low, but above maybe-landed's minimum: ground contact only */
}

static void test_ground_contact_after_a_third_of_trigger_time(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    const double t = gc_after(&s);
    assert_true(t >= STAGE && t < STAGE + 0.02);
    assert_false(scen_has(&s, LANDD_STATE_MAYBE_LANDED));
}

static void test_trigger_time_parameter_sets_the_dwell(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_param(&s, "LNDMC_TRIG_TIME", 3.0f);
    const double t = gc_after(&s);
    assert_true(t >= 1.0 && t < 1.02);
}

/* thrust <= MPC_THR_MIN + (hover - MPC_THR_MIN) * 0.3 = 0.12 + 0.38 * 0.3 = 0.234 */
static void test_low_thrust_threshold_without_estimate(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "thrust", 0.233f);
    assert_true(gc_after(&s) > 0.0);
    assert_true(scen_cond(&s, LANDD_COND_LOW_THRUST));
    touch(&s);
    scen_set(&s, "thrust", 0.236f);
    assert_true(gc_after(&s) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_LOW_THRUST));
}

/* With a valid estimate of 0.6 in use: 0.12 + (0.6 - 0.12) * 0.6 = 0.408 */
static void test_low_thrust_threshold_with_hover_estimate(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "hover_thrust", 0.6f);
    scen_set(&s, "hte_valid", 1.0f);
    scen_set(&s, "thrust", 0.405f);
    assert_true(gc_after(&s) > 0.0);
    touch(&s);
    scen_set(&s, "hover_thrust", 0.6f);
    scen_set(&s, "hte_valid", 1.0f);
    scen_set(&s, "thrust", 0.411f);
    assert_true(gc_after(&s) < 0.0);
}

static void test_vertical_speed_threshold(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "vz", 0.24f);
    scen_set(&s, "z_deriv", 0.24f);
    assert_true(gc_after(&s) > 0.0);
    assert_true(scen_cond(&s, LANDD_COND_NO_VERTICAL_MOVEMENT));
    touch(&s);
    scen_set(&s, "vz", -0.26f);
    scen_set(&s, "z_deriv", -0.26f);
    assert_true(gc_after(&s) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_NO_VERTICAL_MOVEMENT));
}

/* PX4 1.14+: with the velocity invalid, the position derivative decides. */
static void test_vertical_movement_falls_back_to_position_derivative(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "v_z_valid", 0.0f);
    scen_set(&s, "vz", 3.0f); /* garbage behind an invalid flag */
    scen_set(&s, "z_deriv", 0.1f);
    assert_true(gc_after(&s) > 0.0);
    touch(&s);
    scen_set(&s, "v_z_valid", 0.0f);
    scen_set(&s, "z_deriv", 0.4f);
    assert_true(gc_after(&s) < 0.0);
}

/* Neither vertical estimate usable: vertical movement is assumed (PX4), no ground contact. */
static void test_no_vertical_estimate_means_no_ground_contact(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "v_z_valid", 0.0f);
    scen_set(&s, "z_valid", 0.0f);
    assert_true(gc_after(&s) < 0.0);
}

static void test_horizontal_speed_threshold(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "vx", 1.0f);
    scen_set(&s, "vy", 1.1f); /* |v| = 1.487 <= 1.5 */
    assert_true(gc_after(&s) > 0.0);
    touch(&s);
    scen_set(&s, "vx", 1.1f);
    scen_set(&s, "vy", 1.1f); /* |v| = 1.556 */
    assert_true(gc_after(&s) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_NO_HORIZONTAL_MOVEMENT));
}

/* Reference page: a condition that cannot be evaluated for a lost sensor is true. */
static void test_lost_horizontal_velocity_counts_as_not_moving(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "v_xy_valid", 0.0f);
    scen_set(&s, "vx", 5.0f);
    assert_true(gc_after(&s) > 0.0);
    assert_true(scen_cond(&s, LANDD_COND_NO_HORIZONTAL_MOVEMENT));
}

/* Height-rate mode: the vertical-velocity setpoint must be >= 1.1 * LNDMC_Z_VEL_MAX = 0.275 down. */
static void test_descend_intent_required_in_height_rate_mode(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "vz_setpoint", 0.28f);
    assert_true(gc_after(&s) > 0.0);
    assert_true(scen_cond(&s, LANDD_COND_IN_DESCEND));
    touch(&s);
    scen_set(&s, "vz_setpoint", 0.27f);
    assert_true(gc_after(&s) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_IN_DESCEND));
}

static void test_descend_intent_not_required_outside_height_rate_mode(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "climb_rate_control", 0.0f);
    scen_set(&s, "vz_setpoint", 0.0f);
    assert_true(gc_after(&s) > 0.0);
}

/* With a distance sensor: the ground must be closer than 1 m. */
static void test_distance_sensor_requires_ground_below_one_metre(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "dist_sensor_fitted", 1.0f);
    scen_set(&s, "dist_bottom_valid", 1.0f);
    scen_set(&s, "dist_bottom", 0.9f);
    const double t = gc_after(&s);
    assert_true(t >= STAGE && t < STAGE + 0.02);
    assert_true(scen_cond(&s, LANDD_COND_CLOSE_TO_GROUND_OR_SKIPPED));
    touch(&s);
    scen_set(&s, "dist_sensor_fitted", 1.0f);
    scen_set(&s, "dist_bottom_valid", 1.0f);
    scen_set(&s, "dist_bottom", 1.1f);
    assert_true(gc_after(&s) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_CLOSE_TO_GROUND_OR_SKIPPED));
}

/* A fitted sensor with no reading skips the 1 m check but triples every stage's dwell. */
static void test_distance_sensor_without_reading_triples_dwell(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "dist_sensor_fitted", 1.0f);
    scen_set(&s, "dist_bottom_valid", 0.0f);
    scen_set(&s, "dist_bottom", 50.0f);
    const double t = gc_after(&s);
    assert_true(t >= 3 * STAGE && t < 3 * STAGE + 0.02);
}

/* No sensor fitted: no check and no x3. */
static void test_no_distance_sensor_no_check(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_set(&s, "dist_bottom", 50.0f);
    const double t = gc_after(&s);
    assert_true(t >= STAGE && t < STAGE + 0.02);
}

/* Reference page: if any one condition is not met, the state is left immediately. */
static void test_ground_contact_left_immediately(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    assert_true(gc_after(&s) > 0.0);
    scen_set(&s, "thrust", 0.4f);
    scen_step(&s);
    assert_false(scen_has(&s, GC));
    touch(&s);
    assert_true(gc_after(&s) > 0.0);
    scen_set(&s, "vx", 2.0f);
    scen_step(&s);
    assert_false(scen_has(&s, GC));
}

/* A condition failing for one step restarts the whole wait. */
static void test_interrupted_condition_restarts_dwell(void **st)
{
    (void)st;
    scen_t s;
    touch(&s);
    scen_run(&s, 0.3);
    assert_false(scen_has(&s, GC));
    scen_set(&s, "vx", 2.0f);
    scen_step(&s);
    scen_set(&s, "vx", 0.0f);
    const double t = gc_after(&s);
    assert_true(t >= STAGE && t < STAGE + 0.02);
}

/* Disarmed: ground contact, maybe landed and landed are all requested at once, so all
 * three follow after one stage (PX4 does the same). */
static void test_disarmed_is_on_the_ground(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_step(&s);
    scen_set(&s, "armed", 0.0f);
    scen_set(&s, "thrust", 0.0f);
    const double t = scen_until(&s, LANDD_STATE_LANDED, true, 5.0);
    assert_true(t >= STAGE && t < STAGE + 0.02);
    assert_true(scen_has(&s, GC));
    assert_true(scen_has(&s, LANDD_STATE_MAYBE_LANDED));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ground_contact_after_a_third_of_trigger_time),
        cmocka_unit_test(test_trigger_time_parameter_sets_the_dwell),
        cmocka_unit_test(test_low_thrust_threshold_without_estimate),
        cmocka_unit_test(test_low_thrust_threshold_with_hover_estimate),
        cmocka_unit_test(test_vertical_speed_threshold),
        cmocka_unit_test(test_vertical_movement_falls_back_to_position_derivative),
        cmocka_unit_test(test_no_vertical_estimate_means_no_ground_contact),
        cmocka_unit_test(test_horizontal_speed_threshold),
        cmocka_unit_test(test_lost_horizontal_velocity_counts_as_not_moving),
        cmocka_unit_test(test_descend_intent_required_in_height_rate_mode),
        cmocka_unit_test(test_descend_intent_not_required_outside_height_rate_mode),
        cmocka_unit_test(test_distance_sensor_requires_ground_below_one_metre),
        cmocka_unit_test(test_distance_sensor_without_reading_triples_dwell),
        cmocka_unit_test(test_no_distance_sensor_no_check),
        cmocka_unit_test(test_ground_contact_left_immediately),
        cmocka_unit_test(test_interrupted_condition_restarts_dwell),
        cmocka_unit_test(test_disarmed_is_on_the_ground),
    };
    return cmocka_run_group_tests_name("ground_contact", tests, NULL, NULL);
}
