/* The PX4 1.11 and 1.12-1.13 replay profiles (spec/vehicles/mc_px4v1_11.yaml,
 * mc_px4v1_12.yaml): what each does differently from mc (PX4 1.14+), against mc where
 * the two must differ. docs/semantics.md, "PX4 generations". */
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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
