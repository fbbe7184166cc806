/*
 * The parameter store's blob (runtime/node/param_blob.c): a round trip keeps every value
 * bit for bit, every truncation and every damaged byte is refused, and a refused blob
 * changes nothing - the store is all or nothing.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "landd_gen.h"
#include "param_blob.h"

#define ALL_PARAMS ((uint32_t)((1ULL << LANDD_N_PARAMS) - 1u))


static void init(landd_t *d) { assert_int_equal(landd_init(d, &landd_spec, landd_spec.vehicles[0]), LANDD_OK); }

/* A valid set far from the defaults: several parameters moved, the rules still hold. */
static void tuned(landd_t *d)
{
    init(d);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_COM_DISARM_LAND, 7.25f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_THR_HOVER, 0.7f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_THR_MIN, 0.55f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_MPC_USE_HTE, 0.0f, NULL), LANDD_OK);
    assert_int_equal(landd_set_param(d, LANDD_PARAM_LNDMC_Z_VEL_MAX, 0.1f, NULL), LANDD_OK);
}

static void test_round_trip_keeps_every_value(void **st)
{
    (void)st;
    static landd_t a, b;
    uint8_t blob[PARAM_BLOB_MAX];
    tuned(&a);
    const size_t n = param_blob_encode(&a, ALL_PARAMS, blob, sizeof(blob));
    assert_int_equal(n, PARAM_BLOB_MAX);
    init(&b);
    uint32_t mask = 0;
    /* MPC_THR_MIN 0.55 is above the default hover 0.5: only a set-wise apply takes it */
    assert_int_equal(param_blob_apply(blob, n, &b, &mask), PARAM_BLOB_OK);
    assert_int_equal(mask, ALL_PARAMS);
    for (unsigned i = 0; i < LANDD_N_PARAMS; i++) {
        assert_true(landd_get_param(&a, i) == landd_get_param(&b, i));
    }
    assert_int_equal(param_blob_encode(&a, ALL_PARAMS, blob, PARAM_BLOB_MAX - 1u), 0); /* too small */
}

static void test_only_the_masked_parameters_are_kept(void **st)
{
    (void)st;
    static landd_t a, b;
    uint8_t blob[PARAM_BLOB_MAX];
    tuned(&a);
    const uint32_t some = (1u << LANDD_PARAM_COM_DISARM_LAND) | (1u << LANDD_PARAM_LNDMC_Z_VEL_MAX);
    const size_t n = param_blob_encode(&a, some, blob, sizeof(blob));
    assert_int_equal(n, PARAM_BLOB_HEADER_LEN + 2u * PARAM_BLOB_ENTRY_LEN + PARAM_BLOB_CRC_LEN);
    init(&b);
    uint32_t mask = 0;
    assert_int_equal(param_blob_apply(blob, n, &b, &mask), PARAM_BLOB_OK);
    assert_int_equal(mask, some);
    assert_true(landd_get_param(&b, LANDD_PARAM_COM_DISARM_LAND) == 7.25f);
    assert_true(landd_get_param(&b, LANDD_PARAM_MPC_THR_HOVER) == 0.5f); /* not in the blob: default */
}

static void test_every_truncation_and_every_damaged_bit_is_refused(void **st)
{
    (void)st;
    static landd_t a, d, before;
    uint8_t blob[PARAM_BLOB_MAX];
    tuned(&a);
    const size_t n = param_blob_encode(&a, ALL_PARAMS, blob, sizeof(blob));
    init(&d);
    before = d;
    uint32_t mask = 0xDEADu;
    for (size_t cut = 0; cut < n; cut++) {
        if (param_blob_apply(blob, cut, &d, &mask) == PARAM_BLOB_OK) {
            fail_msg("a blob cut to %zu of %zu bytes was taken", cut, n);
        }
    }
    for (size_t i = 0; i < n; i++) {
        for (unsigned bit = 0; bit < 8u; bit++) {
            blob[i] ^= (uint8_t)(1u << bit);
            if (param_blob_apply(blob, n, &d, &mask) == PARAM_BLOB_OK) {
                fail_msg("byte %zu bit %u damaged was taken", i, bit);
            }
            blob[i] ^= (uint8_t)(1u << bit);
        }
    }
    assert_memory_equal(&d, &before, sizeof(d));
    assert_int_equal(mask, 0xDEADu);
    assert_int_equal(param_blob_apply(blob, n, &d, &mask), PARAM_BLOB_OK);
}

/* A blob with a good CRC whose content this build refuses: nothing of it is applied. */
static void reseal(uint8_t *blob, size_t n)
{
    const uint32_t crc = param_blob_crc32(blob, n - PARAM_BLOB_CRC_LEN);
    for (unsigned i = 0; i < 4u; i++) {
        blob[n - PARAM_BLOB_CRC_LEN + i] = (uint8_t)(crc >> (8u * i));
    }
}

static void test_a_refused_value_or_unknown_name_applies_nothing(void **st)
{
    (void)st;
    static landd_t a, d, before;
    uint8_t blob[PARAM_BLOB_MAX];
    init(&a);
    assert_int_equal(landd_set_param(&a, LANDD_PARAM_COM_DISARM_LAND, 5.0f, NULL), LANDD_OK);
    const uint32_t two = (1u << LANDD_PARAM_COM_DISARM_LAND) | (1u << LANDD_PARAM_MPC_THR_MIN);
    size_t n = param_blob_encode(&a, two, blob, sizeof(blob));
    /* MPC_THR_MIN's value made 0.6, above the hover thrust 0.5: a rule refuses it */
    for (size_t k = 0; k < 2u; k++) {
        uint8_t *e = blob + PARAM_BLOB_HEADER_LEN + k * PARAM_BLOB_ENTRY_LEN;
        if (strcmp((const char *)e, "MPC_THR_MIN") == 0) {
            const float v = 0.6f;
            uint32_t bits;
            memcpy(&bits, &v, sizeof(bits));
            for (unsigned i = 0; i < 4u; i++) {
                e[PARAM_BLOB_NAME_LEN + i] = (uint8_t)(bits >> (8u * i));
            }
        }
    }
    reseal(blob, n);
    init(&d);
    before = d;
    uint32_t mask = 0;
    assert_int_equal(param_blob_apply(blob, n, &d, &mask), PARAM_BLOB_REFUSED);
    assert_memory_equal(&d, &before, sizeof(d));
    assert_int_equal(mask, 0);

    n = param_blob_encode(&a, 1u << LANDD_PARAM_COM_DISARM_LAND, blob, sizeof(blob));
    memcpy(blob + PARAM_BLOB_HEADER_LEN, "COM_DISARM_LANX", 15); /* another build's name */
    reseal(blob, n);
    assert_int_equal(param_blob_apply(blob, n, &d, &mask), PARAM_BLOB_NAME);
    assert_memory_equal(&d, &before, sizeof(d));
    assert_string_equal(param_blob_status_name(PARAM_BLOB_CRC), "CRC mismatch: damaged");
}

/* A build with -DLANDD_NO_NAMES has NULL names in its tables: no blob can be keyed by them,
 * so none is written (and the node refuses the set) rather than strlen(NULL). */
/* The standard check value of CRC-32/IEEE, and a sum continued piece by piece. */
static void test_crc32_is_ieee_and_continues(void **st)
{
    (void)st;
    const uint8_t digits[] = "123456789";
    assert_int_equal(param_blob_crc32(digits, 9), 0xCBF43926u);
    assert_int_equal(param_blob_crc32(digits, 0), 0u);
    for (size_t cut = 0; cut <= 9u; cut++) {
        assert_int_equal(param_blob_crc32_add(param_blob_crc32(digits, cut), digits + cut, 9u - cut), 0xCBF43926u);
    }
}

static void test_tables_without_names_write_no_blob(void **st)
{
    (void)st;
    static landd_param_info_t nameless[LANDD_N_PARAMS];
    (void)memcpy(nameless, landd_spec.params, sizeof(nameless));
    for (unsigned i = 0; i < LANDD_N_PARAMS; i++) {
        nameless[i].name = NULL;
    }
    landd_spec_t spec = landd_spec;
    spec.params = nameless;
    static landd_t d;
    assert_int_equal(landd_init(&d, &spec, spec.vehicles[0]), LANDD_OK);
    uint8_t blob[PARAM_BLOB_MAX];
    assert_int_equal(param_blob_encode(&d, ALL_PARAMS, blob, sizeof(blob)), 0);
    assert_int_equal(param_blob_encode(&d, 0u, blob, sizeof(blob)), PARAM_BLOB_HEADER_LEN + PARAM_BLOB_CRC_LEN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_keeps_every_value),
        cmocka_unit_test(test_only_the_masked_parameters_are_kept),
        cmocka_unit_test(test_every_truncation_and_every_damaged_bit_is_refused),
        cmocka_unit_test(test_a_refused_value_or_unknown_name_applies_nothing),
        cmocka_unit_test(test_tables_without_names_write_no_blob),
        cmocka_unit_test(test_crc32_is_ieee_and_continues),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
