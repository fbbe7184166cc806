/* Reference page, "VTOL land detector": the multicopter detector one to one in hover,
 * disabled in fixed-wing mode; plus PX4's airspeed rule after having been in the air. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "scenario.h"

#define LD LANDD_STATE_LANDED
#define ML LANDD_STATE_MAYBE_LANDED

static void set_both(scen_t *a, scen_t *b, const char *sig, float v)
{
    scen_set(a, sig, v);
    scen_set(b, sig, v);
}

/* In hover mode, step for step, every output equals the multicopter detector's. */
static void test_hover_mode_is_the_multicopter_detector(void **st)
{
    (void)st;
    scen_t mc, vt;
    scen_init(&mc, "mc");
    scen_init(&vt, "vtol");
    struct { double until; const char *sig; float v; } script[] = {
        {1.0, "thrust", 0.5f}, {2.0, "vz_setpoint", 0.6f}, {2.5, "thrust", 0.05f},
        {3.0, "wx", 0.5f}, {3.2, "wx", 0.0f}, {5.0, "vx", 2.0f}, {5.1, "vx", 0.0f},
        {6.0, "v_z_valid", 0.0f}, {7.0, "z_valid", 0.0f}, {17.0, "v_z_valid", 1.0f},
        {18.0, "az", -1.0f}, {18.5, "az", -9.81f}, {19.0, "dist_sensor_fitted", 1.0f},
        {21.0, "dist_bottom_valid", 1.0f}, {22.0, "dist_bottom", 0.3f}, {25.0, "armed", 0.0f},
        {27.0, "armed", 1.0f}, {28.0, "thrust", 0.6f}, {30.0, "thrust", 0.0f},
    };
    double t = 0.0;
    for (size_t i = 0; i < sizeof(script) / sizeof(script[0]); i++) {
        set_both(&mc, &vt, script[i].sig, script[i].v);
        for (; t < script[i].until; t += SCEN_STEP_US / 1e6) {
            scen_step(&mc);
            scen_step(&vt);
            assert_int_equal(mc.out.states, vt.out.states);
            assert_int_equal(mc.out.conditions, vt.out.conditions);
        }
    }
    assert_true(scen_has(&vt, LD)); /* the script did land */
}

static void fixed_wing_flight(scen_t *s)
{
    scen_init(s, "vtol");
    scen_set(s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_FIXED_WING);
    scen_set(s, "airspeed_valid", 1.0f);
    scen_set(s, "airspeed", 18.0f);
    scen_set(s, "vx", 18.0f);
    scen_run(s, 2.0);
}

/* Fixed-wing mode: maybe landed and landed stay false while armed, whatever the inputs. */
static void test_fixed_wing_mode_disables_detection(void **st)
{
    (void)st;
    scen_t s;
    fixed_wing_flight(&s);
    scen_touchdown(&s); /* every multicopter landing condition true ... */
    scen_set(&s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_FIXED_WING);
    scen_run(&s, 10.0);
    assert_false(scen_has(&s, LD) || scen_has(&s, ML));
    assert_false(scen_has(&s, LANDD_STATE_DISARM_REQUEST));
    scen_set(&s, "az", 0.0f); /* ... and freefall is not reported in fixed-wing mode */
    scen_run(&s, 1.0);
    assert_false(scen_has(&s, LANDD_STATE_FREEFALL));
    scen_set(&s, "armed", 0.0f); /* disarmed: landed */
    assert_true(scen_until(&s, LD, true, 2.0) > 0.0);
}

/* Back-transition to hover, then a vertical landing. */
static void test_back_transition_then_vertical_landing(void **st)
{
    (void)st;
    scen_t s;
    fixed_wing_flight(&s);
    scen_set(&s, "in_transition", 1.0f);
    scen_set(&s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_ROTARY_WING);
    scen_set(&s, "airspeed", 8.0f);
    scen_set(&s, "vx", 6.0f);
    scen_run(&s, 2.0);
    scen_set(&s, "in_transition", 0.0f);
    scen_set(&s, "airspeed", 1.0f);
    scen_set(&s, "vx", 0.0f);
    scen_set(&s, "vz_setpoint", 1.0f);
    scen_run(&s, 5.0); /* descending in hover */
    assert_false(scen_has(&s, LD));
    scen_touchdown(&s);
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "airspeed", 1.0f);
    const double t = scen_until(&s, LD, true, 5.0);
    assert_true(t >= 1.0 && t < 1.05);
    assert_true(scen_until(&s, LANDD_STATE_DISARM_REQUEST, true, 5.0) > 0.0);
}

/* After flight, a filtered airspeed above LNDFW_AIRSPD_MAX (6 m/s) keeps it not landed. */
static void test_airspeed_after_flight_prevents_landing(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "vtol");
    scen_run(&s, 1.0); /* in the air */
    scen_touchdown(&s);
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "airspeed", 7.0f);
    scen_run(&s, 5.0);
    assert_true(scen_has(&s, ML));
    assert_false(scen_has(&s, LD));
    scen_set(&s, "airspeed", 5.0f);
    assert_true(scen_until(&s, LD, true, 5.0) > 0.0);
}

/* Landed from the start: wind on the ground does not fake a take-off. */
static void test_wind_on_the_ground_keeps_landed(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "vtol");
    scen_touchdown(&s);
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "airspeed", 12.0f);
    scen_run(&s, 10.0);
    assert_true(scen_has(&s, LD));
}

static void test_lost_airspeed_falls_back_to_multicopter(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "vtol");
    scen_run(&s, 1.0);
    scen_touchdown(&s);
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "airspeed", 9.0f);
    scen_run(&s, 3.0);
    assert_false(scen_has(&s, LD));
    scen_set(&s, "airspeed_valid", 0.0f); /* PX4: the filter is zeroed */
    assert_true(scen_until(&s, LD, true, 2.0) > 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hover_mode_is_the_multicopter_detector),
        cmocka_unit_test(test_fixed_wing_mode_disables_detection),
        cmocka_unit_test(test_back_transition_then_vertical_landing),
        cmocka_unit_test(test_airspeed_after_flight_prevents_landing),
        cmocka_unit_test(test_wind_on_the_ground_keeps_landed),
        cmocka_unit_test(test_lost_airspeed_falls_back_to_multicopter),
    };
    return cmocka_run_group_tests_name("vtol", tests, NULL, NULL);
}
