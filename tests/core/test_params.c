/* Parameters: defaults from the spec, and every change checked (range, NaN/Inf, integer,
 * cross-parameter rules) with the detector left exactly as it was on refusal. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "scenario.h"

static landd_t fresh(void)
{
    landd_t d;
    assert_int_equal(landd_init(&d, &landd_spec, &landd_vehicle_mc), LANDD_OK);
    return d;
}

static void test_defaults_are_px4s(void **st)
{
    (void)st;
    landd_t d = fresh();
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_LNDMC_TRIG_TIME), 1.0f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_LNDMC_Z_VEL_MAX), 0.25f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_LNDMC_XY_VEL_MAX), 1.5f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_LNDMC_ROT_MAX), 20.0f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_LNDMC_ALT_GND), 2.0f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_MPC_THR_HOVER), 0.5f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_MPC_THR_MIN), 0.12f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_MPC_MANTHR_MIN), 0.08f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_MPC_USE_HTE), 1.0f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_MPC_LAND_CRWL), 0.3f, 0.0f);
    assert_float_equal(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND), 2.0f, 0.0f);
}

static void test_ranges_from_the_spec(void **st)
{
    (void)st;
    landd_t d = fresh();
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_TRIG_TIME, 0.1f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_TRIG_TIME, 10.0f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_TRIG_TIME, 0.09f, NULL), LANDD_ERR_RANGE);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_TRIG_TIME, 10.01f, NULL), LANDD_ERR_RANGE);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, -1.0f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, -1.5f, NULL), LANDD_ERR_RANGE);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_ALT_GND, -1.0f, NULL), LANDD_OK);
}

static void test_refusals_leave_the_detector_untouched(void **st)
{
    (void)st;
    scen_t s;
    scen_init(&s, "mc");
    scen_run(&s, 0.5);
    landd_t before;
    memcpy(&before, &s.d, sizeof(before));
    unsigned rule = 99;
    assert_int_equal(landd_set_param(&s.d, LANDD_PARAM_LNDMC_Z_VEL_MAX, NAN, &rule), LANDD_ERR_NOT_FINITE);
    assert_int_equal(landd_set_param(&s.d, LANDD_PARAM_LNDMC_Z_VEL_MAX, INFINITY, &rule), LANDD_ERR_NOT_FINITE);
    assert_int_equal(landd_set_param(&s.d, LANDD_PARAM_LNDMC_Z_VEL_MAX, -INFINITY, &rule), LANDD_ERR_NOT_FINITE);
    assert_int_equal(landd_set_param(&s.d, LANDD_PARAM_MPC_USE_HTE, 0.5f, &rule), LANDD_ERR_NOT_INTEGER);
    assert_int_equal(landd_set_param(&s.d, LANDD_PARAM_MPC_USE_HTE, 2.0f, &rule), LANDD_ERR_RANGE);
    assert_int_equal(landd_set_param(&s.d, LANDD_N_PARAMS, 1.0f, &rule), LANDD_ERR_ARG);
    assert_int_equal(rule, 99);
    assert_memory_equal(&before, &s.d, sizeof(before));
}

/* Rules: MPC_LAND_CRWL > LNDMC_Z_VEL_MAX and MPC_THR_MIN < MPC_THR_HOVER, from either side. */
static void test_cross_rules_rejected_with_the_rule(void **st)
{
    (void)st;
    landd_t d = fresh();
    landd_t before;
    memcpy(&before, &d, sizeof(before));
    unsigned rule = 99;
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.3f, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_CRAWL_FASTER_THAN_ZVEL);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_MPC_LAND_CRWL, 0.2f, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_CRAWL_FASTER_THAN_ZVEL);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_MPC_THR_MIN, 0.5f, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_THR_MIN_BELOW_HOVER);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_MPC_THR_HOVER, 0.12f, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_THR_MIN_BELOW_HOVER);
    assert_memory_equal(&before, &d, sizeof(before));
    assert_non_null(landd_spec.rules[rule].reason);
    assert_true(strstr(landd_spec.rules[rule].reason, "MPC_THR_MIN") != NULL);
    /* In the order that keeps every rule true, both changes pass. */
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_MPC_LAND_CRWL, 0.6f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.5f, NULL), LANDD_OK);
}

/* landd_check_param answers what landd_set_param would, and changes nothing. */
static void test_check_param_judges_without_applying(void **st)
{
    (void)st;
    landd_t d = fresh();
    landd_t before;
    memcpy(&before, &d, sizeof(before));
    unsigned rule = 99;
    assert_int_equal(landd_check_param(&d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.3f, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_CRAWL_FASTER_THAN_ZVEL);
    assert_int_equal(landd_check_param(&d, LANDD_PARAM_MPC_USE_HTE, 0.5f, NULL), LANDD_ERR_NOT_INTEGER);
    assert_int_equal(landd_check_param(&d, LANDD_PARAM_COM_DISARM_LAND, NAN, NULL), LANDD_ERR_NOT_FINITE);
    assert_int_equal(landd_check_param(&d, LANDD_N_PARAMS, 1.0f, NULL), LANDD_ERR_ARG);
    assert_int_equal(landd_check_param(&d, LANDD_PARAM_COM_DISARM_LAND, 4.5f, NULL), LANDD_OK);
    assert_memory_equal(&before, &d, sizeof(before)); /* a pass is not applied either */
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, 4.5f, NULL), LANDD_OK);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 4.5f);
}

/* landd_set_params: one set, its rules checked on the whole result, all or nothing. */
static void test_set_params_is_one_set(void **st)
{
    (void)st;
    landd_t d = fresh();
    landd_t before;
    memcpy(&before, &d, sizeof(before));
    float v[LANDD_N_PARAMS] = {0.0f};
    const uint32_t thr = (1u << LANDD_PARAM_MPC_THR_MIN) | (1u << LANDD_PARAM_MPC_THR_HOVER);
    /* 0.55 min is above the default hover 0.5: alone it breaks the rule, with hover 0.6 not */
    v[LANDD_PARAM_MPC_THR_MIN] = 0.55f;
    v[LANDD_PARAM_MPC_THR_HOVER] = 0.4f;
    unsigned rule = 99;
    assert_int_equal(landd_set_params(&d, v, thr, &rule), LANDD_ERR_RULE);
    assert_int_equal(rule, LANDD_RULE_THR_MIN_BELOW_HOVER);
    assert_memory_equal(&before, &d, sizeof(before));
    v[LANDD_PARAM_MPC_USE_HTE] = 0.5f;
    v[LANDD_PARAM_MPC_THR_HOVER] = 0.6f;
    assert_int_equal(landd_set_params(&d, v, thr | (1u << LANDD_PARAM_MPC_USE_HTE), NULL), LANDD_ERR_NOT_INTEGER);
    assert_memory_equal(&before, &d, sizeof(before));
    assert_int_equal(landd_set_params(&d, v, thr, NULL), LANDD_OK);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_MIN) == 0.55f);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_THR_HOVER) == 0.6f);
    assert_true(landd_get_param(&d, LANDD_PARAM_MPC_USE_HTE) == landd_get_param(&before, LANDD_PARAM_MPC_USE_HTE));
#if LANDD_N_PARAMS < 32
    assert_int_equal(landd_set_params(&d, v, 1u << LANDD_N_PARAMS, NULL), LANDD_ERR_ARG);
#endif
}

static void test_lookups(void **st)
{
    (void)st;
    assert_int_equal(landd_find_param(&landd_spec, "COM_DISARM_LAND"), LANDD_PARAM_COM_DISARM_LAND);
    assert_int_equal(landd_find_param(&landd_spec, "NO_SUCH"), -1);
    assert_int_equal(landd_find_param(&landd_spec, NULL), -1);
    assert_ptr_equal(landd_find_vehicle(&landd_spec, "mc"), &landd_vehicle_mc);
    assert_null(landd_find_vehicle(&landd_spec, "submarine"));
    assert_int_equal(landd_find_signal(&landd_spec, "vz"), LANDD_SIG_VZ);
}

static void test_init_rejects_bad_arguments(void **st)
{
    (void)st;
    landd_t d;
    assert_int_equal(landd_init(NULL, &landd_spec, &landd_vehicle_mc), LANDD_ERR_ARG);
    assert_int_equal(landd_init(&d, NULL, &landd_vehicle_mc), LANDD_ERR_ARG);
    assert_int_equal(landd_init(&d, &landd_spec, NULL), LANDD_ERR_ARG);
    landd_spec_t wrong_abi = landd_spec;
    wrong_abi.abi = LANDD_CORE_ABI + 1u;
    assert_int_equal(landd_init(&d, &wrong_abi, &landd_vehicle_mc), LANDD_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_are_px4s),
        cmocka_unit_test(test_ranges_from_the_spec),
        cmocka_unit_test(test_refusals_leave_the_detector_untouched),
        cmocka_unit_test(test_cross_rules_rejected_with_the_rule),
        cmocka_unit_test(test_check_param_judges_without_applying),
        cmocka_unit_test(test_set_params_is_one_set),
        cmocka_unit_test(test_lookups),
        cmocka_unit_test(test_init_rejects_bad_arguments),
    };
    return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}
