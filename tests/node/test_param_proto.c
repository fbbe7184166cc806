/*
 * The CAN parameter protocol, node side (runtime/node/param_proto.c): requests packed as
 * landparam packs them, every refusal, get by index and by name, and the disarmed
 * gate built from the node's own vehicle_status input.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "landd_gen.h"
#include "param_proto.h"

static landd_t det;

static void put_u32(uint8_t *p, uint32_t u)
{
    for (unsigned i = 0; i < 4u; i++) {
        p[i] = (uint8_t)(u >> (8u * i));
    }
}

static float reply_value(const uint8_t *r)
{
    const uint32_t u = (uint32_t)r[4] | ((uint32_t)r[5] << 8) | ((uint32_t)r[6] << 16) | ((uint32_t)r[7] << 24);
    float f;
    memcpy(&f, &u, sizeof(f));
    return f;
}

static void request(uint8_t *req, uint8_t op, uint8_t seq, unsigned index, float value)
{
    memset(req, 0, LANDD_PP_DLC);
    req[0] = op;
    req[1] = seq;
    req[2] = (uint8_t)index;
    req[3] = (uint8_t)(param_proto_name_crc(index) & 0xFFu);
    uint32_t u;
    memcpy(&u, &value, sizeof(u));
    put_u32(req + 4, u);
}

static int setup(void **st)
{
    (void)st;
    return (landd_init(&det, &landd_spec, landd_spec.vehicles[0]) == LANDD_OK) ? 0 : -1;
}

/* Sends a set and returns the reply status (an accepted set is committed, as main.c does). */
static uint8_t set(unsigned index, float value, bool disarmed, bool store)
{
    uint8_t req[LANDD_PP_DLC], rep[LANDD_PP_DLC];
    param_proto_set_t s = {0};
    request(req, LANDD_PP_OP_SET, 9, index, value);
    if (param_proto_handle(&det, 0u, disarmed, store, req, LANDD_PP_DLC, rep, &s) == PARAM_PROTO_SET) {
        assert_int_equal(s.index, index);
        assert_true(param_proto_commit(&det, &s));
        assert_true(reply_value(rep) == landd_get_param(&det, index)); /* the value now in effect */
    }
    assert_int_equal(rep[0], LANDD_PP_OP_SET);
    assert_int_equal(rep[1], 9);
    return rep[3];
}

static void test_get_by_index_and_by_name(void **st)
{
    (void)st;
    uint8_t req[LANDD_PP_DLC], rep[LANDD_PP_DLC];
    param_proto_set_t s;
    request(req, LANDD_PP_OP_GET, 42, LANDD_PARAM_COM_DISARM_LAND, 0.0f);
    assert_int_equal(param_proto_handle(&det, 0u, false, false, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
    assert_int_equal(rep[1], 42);
    assert_int_equal(rep[2], LANDD_PARAM_COM_DISARM_LAND);
    assert_int_equal(rep[3], LANDD_PP_OK);
    assert_true(reply_value(rep) == 2.0f);

    memset(req, 0, sizeof(req));
    req[0] = LANDD_PP_OP_GET_BY_NAME;
    put_u32(req + 4, landd_pp_name_crc[LANDD_PARAM_MPC_THR_HOVER]);
    (void)param_proto_handle(&det, 0u, false, false, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_OK);
    assert_int_equal(rep[2], LANDD_PARAM_MPC_THR_HOVER);
    assert_true(reply_value(rep) == 0.5f);

    put_u32(req + 4, 0x12345678u);
    (void)param_proto_handle(&det, 0u, false, false, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_UNKNOWN_NAME);
}

static void test_malformed_requests_are_refused(void **st)
{
    (void)st;
    uint8_t req[LANDD_PP_DLC], rep[LANDD_PP_DLC];
    param_proto_set_t s;
    request(req, LANDD_PP_OP_GET, 1, LANDD_N_PARAMS + 1u, 0.0f); /* past CANNODE_NODE_ID, the last */
    (void)param_proto_handle(&det, 0u, true, true, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_UNKNOWN_INDEX);
    request(req, LANDD_PP_OP_SET, 1, LANDD_PARAM_COM_DISARM_LAND, 3.0f);
    req[3] ^= 0x01u; /* a tool built from another spec */
    assert_int_equal(param_proto_handle(&det, 0u, true, true, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_NAME_CHECK);
    request(req, 0x77, 1, 0, 0.0f);
    (void)param_proto_handle(&det, 0u, true, true, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_BAD_REQUEST);
    request(req, LANDD_PP_OP_GET, 1, 0, 0.0f);
    (void)param_proto_handle(&det, 0u, true, true, req, 7, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_BAD_REQUEST);
    assert_true(landd_get_param(&det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
}

static void test_set_goes_through_the_cores_validation(void **st)
{
    (void)st;
    const landd_t before = det;
    assert_int_equal(set(LANDD_PARAM_COM_DISARM_LAND, 50.0f, true, true), LANDD_PP_REFUSED_OUT_OF_RANGE);
    assert_int_equal(set(LANDD_PARAM_COM_DISARM_LAND, NAN, true, true), LANDD_PP_REFUSED_NOT_FINITE);
    assert_int_equal(set(LANDD_PARAM_MPC_USE_HTE, 0.5f, true, true), LANDD_PP_REFUSED_NOT_INTEGER);
    unsigned rule = 0;
    while (strcmp(landd_spec.rules[rule].name, "thr_min_below_hover") != 0) {
        rule++;
    }
    assert_int_equal(set(LANDD_PARAM_MPC_THR_MIN, 0.6f, true, true), LANDD_PP_RULE_BASE + rule);
    assert_memory_equal(&det, &before, sizeof(det)); /* nothing refused changed anything */
    assert_int_equal(set(LANDD_PARAM_COM_DISARM_LAND, 3.5f, true, true), LANDD_PP_OK);
    assert_true(landd_get_param(&det, LANDD_PARAM_COM_DISARM_LAND) == 3.5f);
}

static void test_set_needs_a_disarmed_vehicle_and_a_store(void **st)
{
    (void)st;
    assert_int_equal(set(LANDD_PARAM_COM_DISARM_LAND, 0.5f, false, true), LANDD_PP_REFUSED_NOT_DISARMED);
    assert_int_equal(set(LANDD_PARAM_COM_DISARM_LAND, 0.5f, true, false), LANDD_PP_REFUSED_NO_STORE);
    assert_true(landd_get_param(&det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
    uint8_t rep[LANDD_PP_DLC] = {LANDD_PP_OP_SET, 1, LANDD_PARAM_COM_DISARM_LAND, LANDD_PP_OK, 0, 0, 0, 0};
    param_proto_refuse(&det, 0u, rep, LANDD_PP_REFUSED_STORE_FAILED);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_STORE_FAILED);
    assert_true(reply_value(rep) == 2.0f); /* the value still in effect */
}

static void write_status(landd_inputs_t *in, uint64_t t, float armed)
{
    float v[LANDD_GROUP_VEHICLE_STATUS_COUNT] = {0};
    v[LANDD_SIG_ARMED - landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS].first] = armed;
    v[LANDD_SIG_VEHICLE_TYPE - landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS].first] = 1.0f;
    assert_int_equal(landd_inputs_write(in, &landd_spec, LANDD_GROUP_VEHICLE_STATUS, t, v,
                                        LANDD_GROUP_VEHICLE_STATUS_COUNT, NULL),
                     LANDD_OK);
}

static void test_disarmed_means_a_fresh_status_saying_so(void **st)
{
    (void)st;
    landd_inputs_t in;
    landd_inputs_clear(&in);
    assert_false(param_proto_disarmed(&in, 1000000u)); /* never heard: unknown */
    write_status(&in, 1000000u, 0.0f);
    assert_true(param_proto_disarmed(&in, 1500000u));
    assert_false(param_proto_disarmed(&in, 2000000u)); /* 1 s old: the group's timeout */
    write_status(&in, 2000000u, 1.0f);
    assert_false(param_proto_disarmed(&in, 2100000u)); /* armed */
}

/* CANNODE_NODE_ID, the node-level setting after the detector's parameters: read as the
 * stored value, by index (its name's check byte) and by name; a set judged by its own range
 * (0..127, whole, finite) and by the same gates as a parameter; never applied to the
 * detector (param_proto_commit refuses it: the node loop keeps it). */
static void test_node_id_is_the_setting_after_the_parameters(void **st)
{
    (void)st;
    uint8_t req[LANDD_PP_DLC], rep[LANDD_PP_DLC];
    param_proto_set_t s = {0};
    assert_int_equal(PARAM_BLOB_NODE_ID_INDEX, LANDD_N_PARAMS);
    /* its name's CRC, as landparam computes it (zlib.crc32), distinct from every parameter's */
    assert_int_equal(param_proto_name_crc(PARAM_BLOB_NODE_ID_INDEX), 0x5851E813u);
    for (unsigned i = 0; i < LANDD_N_PARAMS; i++) {
        assert_int_not_equal(param_proto_name_crc(i), param_proto_name_crc(PARAM_BLOB_NODE_ID_INDEX));
    }
    request(req, LANDD_PP_OP_GET, 5, PARAM_BLOB_NODE_ID_INDEX, 0.0f);
    assert_int_equal(param_proto_handle(&det, 42u, false, false, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
    assert_int_equal(rep[3], LANDD_PP_OK);
    assert_int_equal(rep[2], PARAM_BLOB_NODE_ID_INDEX);
    assert_true(reply_value(rep) == 42.0f);
    req[3] ^= 0x01u;
    (void)param_proto_handle(&det, 42u, false, false, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_NAME_CHECK);
    memset(req, 0, sizeof(req));
    req[0] = LANDD_PP_OP_GET_BY_NAME;
    put_u32(req + 4, param_proto_name_crc(PARAM_BLOB_NODE_ID_INDEX));
    (void)param_proto_handle(&det, 7u, false, false, req, LANDD_PP_DLC, rep, &s);
    assert_int_equal(rep[3], LANDD_PP_OK);
    assert_int_equal(rep[2], PARAM_BLOB_NODE_ID_INDEX);
    assert_true(reply_value(rep) == 7.0f);

    const struct {
        float v;
        uint8_t status;
    } bad[] = {{128.0f, LANDD_PP_REFUSED_OUT_OF_RANGE}, {-1.0f, LANDD_PP_REFUSED_OUT_OF_RANGE},
               {1.5f, LANDD_PP_REFUSED_NOT_INTEGER},   {NAN, LANDD_PP_REFUSED_NOT_FINITE},
               {INFINITY, LANDD_PP_REFUSED_NOT_FINITE}, {1e9f, LANDD_PP_REFUSED_OUT_OF_RANGE}};
    for (size_t k = 0; k < sizeof(bad) / sizeof(bad[0]); k++) {
        request(req, LANDD_PP_OP_SET, 9, PARAM_BLOB_NODE_ID_INDEX, bad[k].v);
        assert_int_equal(param_proto_handle(&det, 42u, true, true, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
        assert_int_equal(rep[3], bad[k].status);
        assert_true(reply_value(rep) == 42.0f); /* the stored value, unchanged */
    }
    request(req, LANDD_PP_OP_SET, 9, PARAM_BLOB_NODE_ID_INDEX, 77.0f);
    assert_int_equal(param_proto_handle(&det, 42u, false, true, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_NOT_DISARMED);
    assert_int_equal(param_proto_handle(&det, 42u, true, false, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_REPLY);
    assert_int_equal(rep[3], LANDD_PP_REFUSED_NO_STORE);
    for (unsigned v = 0; v <= 127u; v += 127u) { /* both ends: 0 is the classic node */
        request(req, LANDD_PP_OP_SET, 9, PARAM_BLOB_NODE_ID_INDEX, (float)v);
        assert_int_equal(param_proto_handle(&det, 42u, true, true, req, LANDD_PP_DLC, rep, &s), PARAM_PROTO_SET);
        assert_int_equal(s.index, PARAM_BLOB_NODE_ID_INDEX);
        assert_true(s.value == (float)v);
        assert_true(reply_value(rep) == (float)v);
    }
    static landd_t before;
    before = det;
    assert_false(param_proto_commit(&det, &s)); /* not the detector's */
    assert_memory_equal(&before, &det, sizeof(det));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_get_by_index_and_by_name, setup),
        cmocka_unit_test_setup(test_malformed_requests_are_refused, setup),
        cmocka_unit_test_setup(test_set_goes_through_the_cores_validation, setup),
        cmocka_unit_test_setup(test_set_needs_a_disarmed_vehicle_and_a_store, setup),
        cmocka_unit_test_setup(test_disarmed_means_a_fresh_status_saying_so, setup),
        cmocka_unit_test_setup(test_node_id_is_the_setting_after_the_parameters, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
