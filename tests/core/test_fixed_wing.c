/* Reference page, "Fixed-wing configuration": filtered airspeed, ground speed, vertical
 * speed and horizontal acceleration below their limits for LNDFW_TRIG_TIME; launch
 * detection; and what happens when the position input is lost. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "scenario.h"

#define LD LANDD_STATE_LANDED

static float filter_value(const scen_t *s, const char *name)
{
    for (unsigned i = 0; i < s->d.vehicle->n_elements; i++) {
        const landd_element_t *e = &s->d.vehicle->elements[i];
        if (strcmp(e->name, name) == 0) {
            return s->d.hold[e->slot];
        }
    }
    fail_msg("no filter %s", name);
    return NAN;
}

/* Armed, rolling out: airspeed and ground speed still high. */
static void rolling(scen_t *s)
{
    scen_init(s, "fw");
    scen_set(s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_FIXED_WING);
    scen_set(s, "airspeed_valid", 1.0f);
    scen_set(s, "airspeed", 15.0f);
    scen_set(s, "vx", 15.0f);
    scen_set(s, "thrust", 0.0f);
    scen_run(s, 5.0);
    assert_false(scen_has(s, LD));
}

static void stopped(scen_t *s)
{
    scen_set(s, "airspeed", 0.0f);
    scen_set(s, "vx", 0.0f);
    scen_set(s, "vy", 0.0f);
    scen_set(s, "vz", 0.0f);
}

static void test_landing_rollout(void **st)
{
    (void)st;
    scen_t s;
    rolling(&s);
    stopped(&s);
    const double t = scen_until(&s, LD, true, 20.0);
    /* the airspeed filter must first fall below 6 m/s: 15 * 0.95^n < 6 takes ~18 steps,
     * the ground speed 15 * 0.97^n < 5 ~36 steps; then LNDFW_TRIG_TIME = 2 s */
    assert_true(t > 2.3 && t < 2.5);
    assert_false(scen_has(&s, LANDD_STATE_MAYBE_LANDED) || scen_has(&s, LANDD_STATE_GROUND_CONTACT));
}

/* Filters' steady state: gain / (1 - decay) times the input (0.9 for the leaky
 * acceleration filter, 1 for the others). Each limit from both sides. */
static bool landed_with(const char *signal, float value, bool airspeed_valid)
{
    scen_t s;
    rolling(&s);
    stopped(&s);
    scen_set(&s, "airspeed_valid", airspeed_valid ? 1.0f : 0.0f);
    scen_set(&s, signal, value);
    scen_run(&s, 15.0);
    return scen_has(&s, LD);
}

static void test_airspeed_limit(void **st)
{
    (void)st;
    assert_true(landed_with("airspeed", 5.9f, true));
    assert_false(landed_with("airspeed", 6.1f, true));
}

static void test_ground_speed_limit(void **st)
{
    (void)st;
    assert_true(landed_with("vx", 4.9f, true));
    assert_false(landed_with("vx", 5.1f, true));
}

/* Airspeed not usable: the ground-speed limit tightens to 0.7 x 5 = 3.5 m/s. */
static void test_ground_speed_limit_tightened_without_airspeed(void **st)
{
    (void)st;
    assert_true(landed_with("vx", 3.4f, false));
    assert_false(landed_with("vx", 3.6f, false));
    assert_true(landed_with("vx", 3.6f, true));
}

static void test_vertical_speed_limit(void **st)
{
    (void)st;
    assert_true(landed_with("vz", -0.9f, true));
    assert_false(landed_with("vz", 1.1f, true));
}

/* 0.18 / (1 - 0.8) = 0.9: an input of 8.8 settles at 7.92 < 8, 9.0 at 8.1. */
static void test_horizontal_acceleration_limit(void **st)
{
    (void)st;
    assert_true(landed_with("ax", 8.8f, true));
    assert_false(landed_with("ax", 9.0f, true));
}

/* The rotation limit (0.5 deg/s = 0.00873 rad/s) applies only with neither airspeed nor
 * ground speed usable. */
static void test_rotation_limit_only_without_speeds(void **st)
{
    (void)st;
    scen_t s;
    rolling(&s);
    stopped(&s);
    scen_set(&s, "airspeed_valid", 0.0f);
    scen_set(&s, "v_xy_valid", 0.0f);
    scen_set(&s, "wz", 0.008f);
    scen_run(&s, 15.0);
    assert_true(scen_has(&s, LD));
    scen_set(&s, "wz", 0.0095f);
    scen_run(&s, 15.0);
    assert_false(scen_has(&s, LD));
    scen_set(&s, "v_xy_valid", 1.0f); /* ground speed usable again: rotation ignored */
    scen_run(&s, 15.0);
    assert_true(scen_has(&s, LD));
}

/* Step responses, computed here independently: y_n = x (1 - a^n) from y_0 = 0. */
static void test_filter_step_responses(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "fw");
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "vz", 2.0f);
    scen_set(&s, "airspeed", 10.0f);
    scen_set(&s, "ax", 3.0f);
    scen_set(&s, "ay", 4.0f);
    for (int n = 1; n <= 300; n++) {
        scen_step(&s);
        assert_float_equal(filter_value(&s, "vertical_speed_f"), 2.0 * (1.0 - pow(0.99, n)), 1e-4);
        assert_float_equal(filter_value(&s, "airspeed_f"), 10.0 * (1.0 - pow(0.95, n)), 1e-3);
        assert_float_equal(filter_value(&s, "horizontal_acc_f"), 5.0 * 0.18 * (1.0 - pow(0.8, n)) / 0.2, 1e-4);
    }
    scen_set(&s, "airspeed_valid", 0.0f); /* reset to zero while airspeed is not usable */
    scen_step(&s);
    assert_float_equal(filter_value(&s, "airspeed_f"), 0.0, 0.0);
    scen_set(&s, "v_xy_valid", 0.0f);
    scen_step(&s);
    assert_float_equal(filter_value(&s, "ground_speed_f"), 0.0, 0.0);
}

/* Launch detection on: stays landed through a run-up carried by hand, until the forward
 * specific force exceeds FW_LAUN_AC_THLD (30) for FW_LAUN_AC_T (0.05 s). */
static void on_ground_waiting_for_launch(scen_t *s)
{
    scen_init(s, "fw");
    scen_param(s, "FW_LAUN_DETCN_ON", 1.0f);
    scen_set(s, "thrust", 0.0f);
    scen_set(s, "armed", 0.0f);
    scen_run(s, 3.0);
    scen_set(s, "armed", 1.0f);
    scen_run(s, 3.0);
    assert_true(scen_has(s, LD));
    scen_set(s, "vx", 8.0f); /* carried at a run */
    scen_set(s, "airspeed_valid", 1.0f);
    scen_set(s, "airspeed", 9.0f);
    scen_run(s, 5.0);
    assert_true(scen_has(s, LD));
}

static void test_launch_detection_holds_landed_until_launch(void **st)
{
    (void)st;
    scen_t s;
    on_ground_waiting_for_launch(&s);
    scen_set(&s, "ax", 35.0f);
    scen_run(&s, 0.06);
    scen_set(&s, "ax", 2.0f);
    scen_step(&s);
    assert_false(scen_has(&s, LD));
}

static void test_launch_needs_the_acceleration_long_enough(void **st)
{
    (void)st;
    scen_t s;
    on_ground_waiting_for_launch(&s);
    scen_set(&s, "ax", 35.0f);
    scen_run(&s, 0.03);
    scen_set(&s, "ax", 2.0f);
    scen_run(&s, 2.0);
    assert_true(scen_has(&s, LD));
    scen_set(&s, "ax", 29.0f); /* below the threshold, however long */
    scen_run(&s, 1.0);
    scen_set(&s, "ax", 2.0f);
    scen_run(&s, 1.0);
    assert_true(scen_has(&s, LD));
}

static void test_launch_detection_off_speed_ends_landed(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "fw");
    scen_set(&s, "armed", 1.0f);
    scen_run(&s, 3.0);
    assert_true(scen_has(&s, LD));
    scen_set(&s, "vx", 8.0f);
    scen_run(&s, 1.0);
    assert_false(scen_has(&s, LD));
}

/* Position lost while armed: the last decision is kept, in the air and on the ground. */
static void test_position_lost_in_flight_keeps_flying(void **st)
{
    (void)st;
    scen_t s;
    rolling(&s);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, true);
    scen_run(&s, 30.0);
    assert_false(scen_has(&s, LD));
    assert_false(scen_has(&s, LANDD_STATE_DISARM_REQUEST));
}

static void test_position_lost_on_ground_keeps_landed(void **st)
{
    (void)st;
    scen_t s;
    rolling(&s);
    stopped(&s);
    assert_true(scen_until(&s, LD, true, 20.0) > 0.0);
    scen_silence(&s, LANDD_GROUP_LOCAL_VELOCITY, true);
    scen_run(&s, 10.0);
    assert_true(scen_has(&s, LD));
}

static void test_disarm_after_fixed_wing_landing(void **st)
{
    (void)st;
    scen_t s;
    rolling(&s);
    stopped(&s);
    assert_true(scen_until(&s, LD, true, 20.0) > 0.0);
    const double t = scen_until(&s, LANDD_STATE_DISARM_REQUEST, true, 10.0);
    assert_true(t >= 2.0 && t < 2.02);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_landing_rollout),
        cmocka_unit_test(test_airspeed_limit),
        cmocka_unit_test(test_ground_speed_limit),
        cmocka_unit_test(test_ground_speed_limit_tightened_without_airspeed),
        cmocka_unit_test(test_vertical_speed_limit),
        cmocka_unit_test(test_horizontal_acceleration_limit),
        cmocka_unit_test(test_rotation_limit_only_without_speeds),
        cmocka_unit_test(test_filter_step_responses),
        cmocka_unit_test(test_launch_detection_holds_landed_until_launch),
        cmocka_unit_test(test_launch_needs_the_acceleration_long_enough),
        cmocka_unit_test(test_launch_detection_off_speed_ends_landed),
        cmocka_unit_test(test_position_lost_in_flight_keeps_flying),
        cmocka_unit_test(test_position_lost_on_ground_keeps_landed),
        cmocka_unit_test(test_disarm_after_fixed_wing_landing),
    };
    return cmocka_run_group_tests_name("fixed_wing", tests, NULL, NULL);
}
