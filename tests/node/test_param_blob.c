/*
 * The parameter store's blob (runtime/node/param_blob.c): a round trip keeps every value
 * bit for bit, every truncation and every damaged byte is refused, and a refused blob
 * changes nothing - the store is all or nothing.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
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
    assert_int_equal(n, PARAM_BLOB_MAX - PARAM_BLOB_N_NODE * PARAM_BLOB_ENTRY_LEN); /* no node setting given */
    init(&b);
    uint32_t mask = 0;
    /* MPC_THR_MIN 0.55 is above the default hover 0.5: only a set-wise apply takes it */
    assert_int_equal(param_blob_apply(blob, n, &b, &mask), PARAM_BLOB_OK);
    assert_int_equal(mask, ALL_PARAMS);
    for (unsigned i = 0; i < LANDD_N_PARAMS; i++) {
        assert_true(landd_get_param(&a, i) == landd_get_param(&b, i));
    }
    assert_int_equal(param_blob_encode(&a, ALL_PARAMS, blob, n - 1u), 0); /* too small */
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

/* A store written before CANNODE_NODE_ID existed (these bytes: COM_DISARM_LAND = 3 as that
 * build wrote it) loads as it did, with no node setting: the platform's default applies. */
static void test_an_old_blob_loads_without_the_node_setting(void **st)
{
    (void)st;
    static const uint8_t old[] = {0x4C, 0x44, 0x50, 0x53, 0x01, 0x00, 0x01, 0x00, 0x43, 0x4F, 0x4D,
                                  0x5F, 0x44, 0x49, 0x53, 0x41, 0x52, 0x4D, 0x5F, 0x4C, 0x41, 0x4E,
                                  0x44, 0x00, 0x00, 0x00, 0x40, 0x40, 0xE2, 0x7B, 0x4F, 0x79};
    static landd_t d;
    init(&d);
    uint32_t mask = 0;
    param_blob_node_t node = {true, 99u}; /* overwritten: the blob has none */
    assert_int_equal(param_blob_apply_node(old, sizeof(old), &d, &mask, &node), PARAM_BLOB_OK);
    assert_int_equal(mask, 1u << LANDD_PARAM_COM_DISARM_LAND);
    assert_true(landd_get_param(&d, LANDD_PARAM_COM_DISARM_LAND) == 3.0f);
    assert_false(node.has_node_id);
}

/* The node ID round-trips beside the parameters, every value of 0..127, with or without
 * detector parameters; the largest blob is every parameter and the node ID. */
static void test_node_id_round_trips_beside_the_parameters(void **st)
{
    (void)st;
    static landd_t a, b;
    uint8_t blob[PARAM_BLOB_MAX];
    tuned(&a);
    for (unsigned id = 0; id <= PARAM_BLOB_NODE_ID_MAX; id++) {
        const param_blob_node_t node = {true, (uint8_t)id};
        const uint32_t mask = (id % 2u) ? ALL_PARAMS : 0u;
        const size_t n = param_blob_encode_node(&a, mask, &node, LANDD_MAX_PARAMS, 0.0f, blob, sizeof(blob));
        assert_int_equal(n, (id % 2u) ? PARAM_BLOB_MAX : PARAM_BLOB_HEADER_LEN + PARAM_BLOB_ENTRY_LEN + PARAM_BLOB_CRC_LEN);
        init(&b);
        uint32_t got_mask = 0;
        param_blob_node_t got = {false, 0u};
        assert_int_equal(param_blob_apply_node(blob, n, &b, &got_mask, &got), PARAM_BLOB_OK);
        assert_int_equal(got_mask, mask);
        assert_true(got.has_node_id);
        assert_int_equal(got.node_id, id);
        /* the plain apply takes the same blob, its node setting checked and left out */
        init(&b);
        assert_int_equal(param_blob_apply(blob, n, &b, &got_mask), PARAM_BLOB_OK);
    }
    const param_blob_node_t node = {true, 5u};
    assert_int_equal(param_blob_encode_node(&a, ALL_PARAMS, &node, LANDD_MAX_PARAMS, 0.0f, blob, PARAM_BLOB_MAX - 1u),
                     0);
}

static void set_entry_value(uint8_t *blob, size_t n, const char *name, float v)
{
    for (size_t at = PARAM_BLOB_HEADER_LEN; at + PARAM_BLOB_CRC_LEN < n; at += PARAM_BLOB_ENTRY_LEN) {
        if (strncmp((const char *)blob + at, name, PARAM_BLOB_NAME_LEN) == 0) {
            uint32_t bits;
            memcpy(&bits, &v, sizeof(bits));
            for (unsigned i = 0; i < 4u; i++) {
                blob[at + PARAM_BLOB_NAME_LEN + i] = (uint8_t)(bits >> (8u * i));
            }
        }
    }
}

static void reseal(uint8_t *blob, size_t n);

/* A stored node ID out of 0..127, not whole or not finite, though its CRC is good: the
 * whole blob is refused with its own reason, nothing applied (nor the parameters beside it);
 * a node ID given twice is refused as a name given twice. */
static void test_a_bad_stored_node_id_refuses_the_whole_blob(void **st)
{
    (void)st;
    static landd_t a, d, before;
    uint8_t blob[PARAM_BLOB_MAX];
    init(&a);
    assert_int_equal(landd_set_param(&a, LANDD_PARAM_COM_DISARM_LAND, 5.0f, NULL), LANDD_OK);
    const param_blob_node_t node = {true, 42u};
    const float bad[] = {128.0f, -1.0f, 1.5f, 255.0f, NAN, INFINITY, -0.5f};
    for (size_t k = 0; k < sizeof(bad) / sizeof(bad[0]); k++) {
        const size_t n = param_blob_encode_node(&a, 1u << LANDD_PARAM_COM_DISARM_LAND, &node, LANDD_MAX_PARAMS, 0.0f,
                                                blob, sizeof(blob));
        set_entry_value(blob, n, PARAM_BLOB_NODE_ID_NAME, bad[k]);
        reseal(blob, n);
        init(&d);
        before = d;
        uint32_t mask = 0;
        param_blob_node_t got = {false, 0u};
        assert_int_equal(param_blob_apply_node(blob, n, &d, &mask, &got), PARAM_BLOB_NODE_SETTING);
        assert_memory_equal(&d, &before, sizeof(d));
        assert_int_equal(mask, 0u);
        assert_false(got.has_node_id);
        assert_int_equal(param_blob_apply(blob, n, &d, &mask), PARAM_BLOB_NODE_SETTING);
        assert_memory_equal(&d, &before, sizeof(d));
    }
    assert_string_equal(param_blob_status_name(PARAM_BLOB_NODE_SETTING),
                        "CANNODE_NODE_ID out of range (a whole number 0..127)");
    /* twice: both entries CANNODE_NODE_ID */
    size_t n = param_blob_encode_node(&a, 1u << LANDD_PARAM_COM_DISARM_LAND, &node, LANDD_MAX_PARAMS, 0.0f, blob,
                                      sizeof(blob));
    memcpy(blob + PARAM_BLOB_HEADER_LEN, blob + PARAM_BLOB_HEADER_LEN + PARAM_BLOB_ENTRY_LEN, PARAM_BLOB_ENTRY_LEN);
    reseal(blob, n);
    uint32_t mask = 0;
    assert_int_equal(param_blob_apply(blob, n, &d, &mask), PARAM_BLOB_NAME);
    /* the check itself, the one every path uses */
    assert_int_equal(param_blob_check_node_id(0.0f), LANDD_OK);
    assert_int_equal(param_blob_check_node_id(127.0f), LANDD_OK);
    assert_int_equal(param_blob_check_node_id(127.5f), LANDD_ERR_RANGE);
    assert_int_equal(param_blob_check_node_id(126.5f), LANDD_ERR_NOT_INTEGER);
    assert_int_equal(param_blob_check_node_id(-NAN), LANDD_ERR_NOT_FINITE);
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
        cmocka_unit_test(test_an_old_blob_loads_without_the_node_setting),
        cmocka_unit_test(test_node_id_round_trips_beside_the_parameters),
        cmocka_unit_test(test_a_bad_stored_node_id_refuses_the_whole_blob),
        cmocka_unit_test(test_tables_without_names_write_no_blob),
        cmocka_unit_test(test_crc32_is_ieee_and_continues),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
