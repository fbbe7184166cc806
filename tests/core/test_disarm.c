/* Reference page, "Auto-disarming": COM_DISARM_LAND seconds after landing; -1 never. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "scenario.h"

#define LD LANDD_STATE_LANDED
#define DIS LANDD_STATE_DISARM_REQUEST

static void fly_then_land(scen_t *s)
{
    scen_init(s, "mc");
    scen_run(s, 1.0); /* hovering: a take-off since arming */
    assert_false(scen_has(s, LD));
    scen_touchdown(s);
    assert_true(scen_until(s, LD, true, 3.0) > 0.0);
}

static void test_disarm_after_com_disarm_land(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    const double t = scen_until(&s, DIS, true, 10.0);
    assert_true(t >= 2.0 && t < 2.02);
    assert_true(scen_has(&s, LD));
}

static void test_disarm_time_follows_parameter(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    scen_param(&s, "COM_DISARM_LAND", 5.0f);
    const double t = scen_until(&s, DIS, true, 10.0);
    assert_true(t >= 5.0 && t < 5.02);
}

static void test_minus_one_never_disarms(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_param(&s, "COM_DISARM_LAND", -1.0f);
    scen_run(&s, 1.0);
    scen_touchdown(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    assert_true(scen_until(&s, DIS, true, 60.0) < 0.0);
}

/* PX4 disarms on landing only for COM_DISARM_LAND > 0; 0 is off as well. */
static void test_zero_never_disarms(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    scen_param(&s, "COM_DISARM_LAND", 0.0f);
    assert_true(scen_until(&s, DIS, true, 30.0) < 0.0);
}

static void test_landed_lost_before_disarm_cancels_it(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    scen_run(&s, 1.5);
    assert_false(scen_has(&s, DIS));
    scen_set(&s, "thrust", 0.6f); /* a bounce: thrust up again */
    scen_step(&s);
    assert_false(scen_has(&s, LD) || scen_has(&s, DIS));
    scen_touchdown(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    const double t = scen_until(&s, DIS, true, 10.0); /* the full time again */
    assert_true(t >= 2.0 && t < 2.02);
}

static void test_request_ends_when_disarmed(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    assert_true(scen_until(&s, DIS, true, 10.0) > 0.0);
    scen_set(&s, "armed", 0.0f);
    scen_step(&s);
    assert_false(scen_has(&s, DIS));
    scen_run(&s, 10.0);
    assert_false(scen_has(&s, DIS));
}

/* A detector (re)started while armed on the ground has seen no take-off: no disarm. */
static void test_started_armed_on_ground_never_disarms(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_touchdown(&s);
    scen_run(&s, 30.0);
    assert_true(scen_has(&s, LD));
    assert_false(scen_has(&s, DIS));
}

/* Restarted in the air: no disarm until a complete landing; then the normal one. */
static void test_started_armed_in_air_disarms_only_after_landing(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_run(&s, 5.0);
    assert_false(scen_has(&s, DIS) || scen_has(&s, LD));
    scen_touchdown(&s);
    assert_true(scen_until(&s, LD, true, 3.0) > 0.0);
    const double t = scen_until(&s, DIS, true, 10.0);
    assert_true(t >= 2.0 && t < 2.02);
}

/* Arming state unknown (vehicle status lost): never a disarm request. */
static void test_lost_arming_state_blocks_disarm(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    scen_silence(&s, LANDD_GROUP_VEHICLE_STATUS, true);
    scen_run(&s, 10.0);
    assert_false(scen_has(&s, DIS));
}

static void test_disarmed_vehicle_gets_no_request(void **st)
{
    (void)st;
    scen_t s;
    fly_then_land(&s);
    scen_set(&s, "armed", 0.0f);
    scen_run(&s, 10.0);
    assert_true(scen_has(&s, LD));
    assert_false(scen_has(&s, DIS));
    scen_set(&s, "armed", 1.0f); /* re-armed on the ground: a new take-off is needed */
    scen_run(&s, 10.0);
    assert_false(scen_has(&s, DIS));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_disarm_after_com_disarm_land),
        cmocka_unit_test(test_disarm_time_follows_parameter),
        cmocka_unit_test(test_minus_one_never_disarms),
        cmocka_unit_test(test_zero_never_disarms),
        cmocka_unit_test(test_landed_lost_before_disarm_cancels_it),
        cmocka_unit_test(test_request_ends_when_disarmed),
        cmocka_unit_test(test_started_armed_on_ground_never_disarms),
        cmocka_unit_test(test_started_armed_in_air_disarms_only_after_landing),
        cmocka_unit_test(test_lost_arming_state_blocks_disarm),
        cmocka_unit_test(test_disarmed_vehicle_gets_no_request),
    };
    return cmocka_run_group_tests_name("disarm", tests, NULL, NULL);
}
