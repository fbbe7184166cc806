/* The PX4 1.10, 1.11 and 1.12-1.13 replay profiles (spec/vehicles/mc_px4v1_10.yaml,
 * mc_px4v1_11.yaml, mc_px4v1_12.yaml, vtol_px4v1_11.yaml): what each does differently from mc (PX4 1.14+),
 * against mc where the two must differ. docs/semantics.md, "PX4 generations". */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "scenario.h"

#define GC LANDD_STATE_GROUND_CONTACT
#define ML LANDD_STATE_MAYBE_LANDED
#define LD LANDD_STATE_LANDED

static void touch(scen_t *s, const char *vehicle)
{
    scen_init(s, vehicle);
    scen_step(s);
    assert_false(scen_has(s, LD));
    scen_touchdown(s);
}

static void set_vz(scen_t *s, float vz)
{
    scen_set(s, "vz", vz);
    scen_set(s, "z_deriv", vz);
}

/* 1.12-1.13 and 1.11: descent intent is a down setpoint of 0.9 * MPC_LAND_SPEED (0.63 m/s);
 * mc's is 1.1 * LNDMC_Z_VEL_MAX (0.275 m/s). */
static void test_descend_threshold_from_land_speed(void **st)
{
    (void)st;
    static const char *const vehicles[] = {"mc_px4v1_12", "mc_px4v1_11"};
    scen_t s;
    for (size_t i = 0; i < 2; i++) {
        touch(&s, vehicles[i]);
        scen_set(&s, "vz_setpoint", 0.62f);
        assert_true(scen_until(&s, GC, true, 3.0) < 0.0);
        touch(&s, vehicles[i]);
        scen_set(&s, "vz_setpoint", 0.64f);
        assert_true(scen_until(&s, GC, true, 3.0) > 0.0);
    }
    touch(&s, "mc");
    scen_set(&s, "vz_setpoint", 0.3f);
    assert_true(scen_until(&s, GC, true, 3.0) > 0.0);
}

/* Landed, then a vertical speed of 0.4 m/s (above LNDMC_Z_VEL_MAX 0.25, below 2.5 x): mc widens
 * while landed and stays landed; 1.12 widens only during the 2 s after maybe landed began. */
static void test_widening_is_a_land_phase_after_maybe_landed(void **st)
{
    (void)st;
    scen_t s;
    touch(&s, "mc_px4v1_12");
    scen_set(&s, "vz_setpoint", 0.7f);
    assert_true(scen_until(&s, ML, true, 3.0) > 0.0);
    set_vz(&s, 0.4f); /* inside the land phase: still no vertical movement */
    const double left = scen_until(&s, GC, false, 5.0);
    assert_true(left > 1.9 && left < 2.05);
    assert_false(scen_has(&s, ML) || scen_has(&s, LD));

    touch(&s, "mc");
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    set_vz(&s, 0.4f);
    assert_true(scen_until(&s, LD, false, 5.0) < 0.0);
}

/* 1.12: outside the land phase the limit is min(0.5 * 0.9 * MPC_LAND_SPEED, LNDMC_Z_VEL_MAX) on
 * |vz| alone; z_deriv is not read, and without a vertical velocity the vehicle is moving. */
static void test_vertical_limit_and_lost_velocity(void **st)
{
    (void)st;
    scen_t s;
    touch(&s, "mc_px4v1_12");
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_param(&s, "MPC_LAND_CRWL", 0.5f);
    scen_param(&s, "LNDMC_Z_VEL_MAX", 0.4f); /* min(0.315, 0.4) = 0.315 */
    set_vz(&s, 0.33f);
    assert_true(scen_until(&s, GC, true, 3.0) < 0.0);
    set_vz(&s, 0.30f);
    assert_true(scen_until(&s, GC, true, 3.0) > 0.0);

    touch(&s, "mc_px4v1_12");
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_set(&s, "v_z_valid", 0.0f); /* z_deriv 0 and valid: mc would judge by it */
    assert_true(scen_until(&s, GC, true, 3.0) < 0.0);
    assert_false(scen_cond(&s, LANDD_COND_NO_VERTICAL_MOVEMENT));
}

/* 1.12: stages of LNDMC_TRIG_TIME / 3, as in mc. */
static void test_stage_times_follow_trig_time(void **st)
{
    (void)st;
    scen_t s;
    touch(&s, "mc_px4v1_12");
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_param(&s, "LNDMC_TRIG_TIME", 1.5f);
    const double t = scen_until(&s, LD, true, 5.0);
    assert_true(t >= 1.5 && t < 1.55);
}

/* 1.11: 350 + 250 + 300 ms whatever LNDMC_TRIG_TIME says. */
static void test_fixed_stage_times(void **st)
{
    (void)st;
    scen_t s;
    touch(&s, "mc_px4v1_11");
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_param(&s, "LNDMC_TRIG_TIME", 3.0f);
    const double gc = scen_until(&s, GC, true, 5.0);
    const double ml = scen_until(&s, ML, true, 5.0);
    assert_false(scen_has(&s, LD));
    const double ld = scen_until(&s, LD, true, 5.0);
    assert_true(gc >= 0.35 && gc < 0.37);
    assert_true(ml >= 0.25 - 0.011 && ml < 0.27);
    assert_true(ld >= 0.30 - 0.011 && ld < 0.32);
    assert_true(gc + ml + ld >= 0.9 && gc + ml + ld < 0.93);
}

/* 1.11: no range-sensor rules: a fitted sensor without a reading does not triple the dwell,
 * and a valid reading far from the ground does not hold ground contact back (1.12 and mc do). */
static void test_no_range_sensor_rules(void **st)
{
    (void)st;
    scen_t s;
    touch(&s, "mc_px4v1_11");
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_set(&s, "dist_sensor_fitted", 1.0f);
    scen_set(&s, "dist_bottom_valid", 0.0f);
    const double t = scen_until(&s, LD, true, 5.0);
    assert_true(t > 0.0 && t < 0.93);

    static const char *const vehicles[] = {"mc_px4v1_11", "mc_px4v1_12"};
    for (size_t i = 0; i < 2; i++) {
        touch(&s, vehicles[i]);
        scen_set(&s, "vz_setpoint", 0.7f);
        scen_set(&s, "dist_sensor_fitted", 1.0f);
        scen_set(&s, "dist_bottom_valid", 1.0f);
        scen_set(&s, "dist_bottom", 5.0f);
        const bool lands = scen_until(&s, GC, true, 3.0) > 0.0;
        assert_int_equal(lands, i == 0);
    }
}

/* 1.11: landed comes only with maybe landed (the spec's landed_h and maybe_landed), also when
 * disarming restarts maybe landed's wait: landed 300 ms after the disarm, maybe landed before. */
static void test_disarm_lands_after_300_ms_with_maybe_landed(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc_px4v1_11");
    scen_run(&s, 0.5);
    assert_false(scen_has(&s, LD) || scen_has(&s, ML));
    scen_set(&s, "armed", 0.0f);
    const double ml = scen_until(&s, ML, true, 2.0);
    assert_false(scen_has(&s, LD));
    const double ld = scen_until(&s, LD, true, 2.0);
    assert_true(ml >= 0.25 - 0.011 && ml < 0.27);
    assert_true(ml + ld >= 0.3 && ml + ld < 0.32);
}

/* 1.11 VTOL in hover: step for step the 1.11 multicopter detector (not mc's 1.14 rules). */
static void test_vtol_1_11_hover_is_the_1_11_multicopter(void **st)
{
    (void)st;
    scen_t mc, vt;
    scen_init(&mc, "mc_px4v1_11");
    scen_init(&vt, "vtol_px4v1_11");
    struct { double until; const char *sig; float v; } script[] = {
        {1.0, "thrust", 0.5f}, {2.0, "vz_setpoint", 0.7f}, {2.5, "thrust", 0.05f},
        {3.0, "wx", 0.5f}, {3.2, "wx", 0.0f}, {5.0, "vx", 2.0f}, {5.1, "vx", 0.0f},
        {6.0, "vz", 0.4f}, {6.5, "vz", 0.0f}, {7.0, "dist_sensor_fitted", 1.0f},
        {9.0, "armed", 0.0f}, {10.0, "armed", 1.0f}, {11.0, "thrust", 0.6f}, {13.0, "thrust", 0.0f},
    };
    double t = 0.0;
    int landed_steps = 0;
    for (size_t i = 0; i < sizeof(script) / sizeof(script[0]); i++) {
        scen_set(&mc, script[i].sig, script[i].v);
        scen_set(&vt, script[i].sig, script[i].v);
        for (; t < script[i].until; t += SCEN_STEP_US / 1e6) {
            scen_step(&mc);
            scen_step(&vt);
            assert_int_equal(mc.out.states, vt.out.states);
            assert_int_equal(mc.out.conditions, vt.out.conditions);
            landed_steps += scen_has(&vt, LD);
        }
    }
    assert_true(landed_steps > 0 && scen_has(&vt, LD)); /* the script did land */
}

/* 1.11 VTOL in fixed-wing mode: no landing while armed, no freefall; after flight, a
 * filtered airspeed above LNDFW_AIRSPD_MAX keeps it not landed. */
static void test_vtol_1_11_fixed_wing_mode_and_airspeed(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "vtol_px4v1_11");
    scen_set(&s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_FIXED_WING);
    scen_run(&s, 1.0);
    scen_touchdown(&s);
    scen_set(&s, "vehicle_type", (float)LANDD_VEHICLE_TYPE_FIXED_WING);
    scen_set(&s, "az", 0.0f);
    scen_run(&s, 5.0);
    assert_false(scen_has(&s, LD) || scen_has(&s, ML) || scen_has(&s, LANDD_STATE_FREEFALL));

    scen_init(&s, "vtol_px4v1_11");
    scen_run(&s, 1.0); /* in the air, hover */
    scen_touchdown(&s);
    scen_set(&s, "vz_setpoint", 0.7f);
    scen_set(&s, "airspeed_valid", 1.0f);
    scen_set(&s, "airspeed", 9.0f); /* LNDFW_AIRSPD_MAX 6 */
    scen_run(&s, 5.0);
    assert_true(scen_has(&s, ML));
    assert_false(scen_has(&s, LD));
    scen_set(&s, "airspeed", 3.0f);
    assert_true(scen_until(&s, LD, true, 5.0) > 0.0);
}

/* 1.9-1.10 read each stage one (100 Hz scenario) step late: in the air after a few steps. */
static void touch_late(scen_t *s, const char *vehicle)
{
    scen_init(s, vehicle);
    scen_run(s, 0.2);
    assert_false(scen_has(s, LD));
    scen_touchdown(s);
}

/* 1.10: vertical movement outside the land phase is |vz| against min(0.45 * MPC_LAND_SPEED,
 * LNDMC_Z_VEL_MAX) = 0.25 here; 1.9 judged z_deriv. A vz of 0.3 with z_deriv 0 (an estimator
 * whose position has settled, its velocity not yet) holds 1.10 back, not 1.9. */
static void test_1_10_vertical_movement_on_vz(void **st)
{
    (void)st;
    static const char *const vehicles[] = {"mc_px4v1_10", "mc_px4v1_9"};
    scen_t s;
    for (size_t i = 0; i < 2; i++) {
        touch_late(&s, vehicles[i]);
        scen_set(&s, "vz", 0.3f);
        scen_set(&s, "z_deriv", 0.0f);
        const bool lands = scen_until(&s, LD, true, 3.0) > 0.0;
        assert_int_equal(lands, i == 1);
        scen_set(&s, "vz", 0.2f);
        assert_true(scen_has(&s, LD) || scen_until(&s, LD, true, 3.0) > 0.0);
    }
}

/* 1.10 published every stage's flag (its logs show all three true together); 1.9 one state. */
static void test_1_10_publishes_every_flag(void **st)
{
    (void)st;
    scen_t s;
    touch_late(&s, "mc_px4v1_10");
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    scen_run(&s, 0.5);
    assert_true(scen_has(&s, GC) && scen_has(&s, ML) && scen_has(&s, LD));
    touch_late(&s, "mc_px4v1_9");
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    scen_run(&s, 0.5);
    assert_true(scen_has(&s, LD) && !scen_has(&s, GC) && !scen_has(&s, ML));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_descend_threshold_from_land_speed),
        cmocka_unit_test(test_widening_is_a_land_phase_after_maybe_landed),
        cmocka_unit_test(test_vertical_limit_and_lost_velocity),
        cmocka_unit_test(test_stage_times_follow_trig_time),
        cmocka_unit_test(test_fixed_stage_times),
        cmocka_unit_test(test_no_range_sensor_rules),
        cmocka_unit_test(test_disarm_lands_after_300_ms_with_maybe_landed),
        cmocka_unit_test(test_vtol_1_11_hover_is_the_1_11_multicopter),
        cmocka_unit_test(test_vtol_1_11_fixed_wing_mode_and_airspeed),
        cmocka_unit_test(test_1_10_vertical_movement_on_vz),
        cmocka_unit_test(test_1_10_publishes_every_flag),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
