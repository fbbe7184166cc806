/*
 * The node's DroneCAN services (runtime/node/node_dc_svc.c through node_loop_frame):
 * GetNodeInfo, param.GetSet by index and by name (get, set, refused set answered with the
 * value unchanged), param.ExecuteOpcode through the store, RestartNode only while disarmed
 * and with the port's hook; requests for other nodes and responses ignored and counted.
 * The byte layout is checked against the dronecan package in tests/dronecan/test_services.py.
 */
#include "dc_rig.h"
#include "param_proto.h"

#define PEER 7u
#define RESP_MAX 200u

static uint8_t resp[RESP_MAX];
static uint8_t target; /* the node ID requests go to: the rig's, until a test restarts it with another */

static int setup(void **st)
{
    (void)st;
    target = RIG_NODE_ID;
    rig_start(RIG_NODE_ID, true);
    rig_set("armed", 0.0f);
    rig_run(1.0);
    return 0;
}

static int param(const char *name)
{
    const int i = landd_find_param(&landd_spec, name);
    assert_true(i >= 0);
    return i;
}

static float f32_at(const uint8_t *p)
{
    const uint32_t u = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
    return landd_f32_from_bits(u);
}

static long get_set(unsigned index, uint8_t tag, const uint8_t *value, size_t vlen, const char *name)
{
    uint8_t q[NODE_DC_GET_SET_REQUEST_MAX];
    size_t k = 0;
    q[k++] = (uint8_t)(index & 0xFFu);
    q[k++] = (uint8_t)(((index >> 8) << 3) | tag);
    if (vlen > 0u) { /* value may be NULL for none: memcpy's pointers must be valid even for 0 */
        memcpy(&q[k], value, vlen);
    }
    k += vlen;
    if (name != NULL) {
        memcpy(&q[k], name, strlen(name));
        k += strlen(name);
    }
    const unsigned from = rig.n_sent;
    rig_request(PEER, target, NODE_DC_SRV_GET_SET, NODE_DC_GET_SET_CRC_SEED, 3u, q, k);
    return rig_response(from, NODE_DC_SRV_GET_SET, PEER, NODE_DC_GET_SET_CRC_SEED, resp, RESP_MAX);
}

/* A float parameter's response: value, default, max, min (real), then the name. */
static void check_float_response(long n, unsigned i, float value)
{
    const landd_param_info_t *pi = &landd_spec.params[i];
    const size_t name_len = strlen(pi->name);
    assert_int_equal(n, 20 + (long)name_len);
    assert_int_equal(resp[0], 2u);
    assert_true(f32_at(&resp[1]) == value);
    assert_int_equal(resp[5], 2u);
    assert_true(f32_at(&resp[6]) == pi->def);
    assert_int_equal(resp[10], 2u);
    assert_true(f32_at(&resp[11]) == pi->max);
    assert_int_equal(resp[15], 2u);
    assert_true(f32_at(&resp[16]) == pi->min);
    assert_memory_equal(&resp[20], pi->name, name_len);
}

static void test_get_node_info(void **st)
{
    (void)st;
    const unsigned from = rig.n_sent;
    rig_request(PEER, RIG_NODE_ID, NODE_DC_SRV_GET_NODE_INFO, NODE_DC_GET_NODE_INFO_CRC_SEED, 9u, NULL, 0u);
    const long n = rig_response(from, NODE_DC_SRV_GET_NODE_INFO, PEER, NODE_DC_GET_NODE_INFO_CRC_SEED, resp, RESP_MAX);
    assert_int_equal(n, 7 + 15 + 2 + 16 + 1 + (long)strlen(NODE_DC_NAME));
    assert_int_equal(resp[4] >> 6, NODE_DC_HEALTH_OK);
    assert_int_equal(resp[7], 0u); /* LANDD_GEN_VERSION 0.1.x */
    assert_int_equal(resp[8], 1u);
    for (unsigned i = 0; i < 16u; i++) {
        assert_int_equal(resp[24 + i], 0xA0u + i);
    }
    assert_int_equal(resp[40], 0u);
    assert_memory_equal(&resp[41], NODE_DC_NAME, strlen(NODE_DC_NAME));
    /* the response: the request's transfer ID and priority */
    for (unsigned i = from; i < rig.n_sent; i++) {
        dronecan_id_t id;
        dronecan_id_parse(rig.sent[i].id, &id);
        if (id.service) {
            assert_int_equal(rig.sent[i].data[rig.sent[i].len - 1u] & DRONECAN_TAIL_TID, 9u);
            assert_int_equal(id.priority, 30u);
        }
    }
    assert_int_equal(loop.dc.counters.requests, 1u);
}

static void test_get_node_info_without_a_unique_id(void **st)
{
    (void)st;
    node_loop_dronecan_port(&loop, NULL);
    const unsigned from = rig.n_sent;
    rig_request(PEER, RIG_NODE_ID, NODE_DC_SRV_GET_NODE_INFO, NODE_DC_GET_NODE_INFO_CRC_SEED, 0u, NULL, 0u);
    assert_true(rig_response(from, NODE_DC_SRV_GET_NODE_INFO, PEER, NODE_DC_GET_NODE_INFO_CRC_SEED, resp, RESP_MAX) > 0);
    for (unsigned i = 0; i < 16u; i++) {
        assert_int_equal(resp[24 + i], 0u);
    }
}

static void test_get_set_reads_by_index_and_by_name(void **st)
{
    (void)st;
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    check_float_response(get_set(i, 0u, NULL, 0u, NULL), i, landd_get_param(&det, i));
    /* by name: the index is ignored */
    check_float_response(get_set(0u, 0u, NULL, 0u, "LNDMC_Z_VEL_MAX"), i, landd_get_param(&det, i));
    /* an int/bool parameter: integer_value */
    const unsigned b = (unsigned)param("MPC_USE_HTE");
    const long n = get_set(b, 0u, NULL, 0u, NULL);
    assert_int_equal(n, 4 * 9 + (long)strlen("MPC_USE_HTE"));
    assert_int_equal(resp[0], 1u);
    assert_int_equal(resp[1], (uint8_t)landd_get_param(&det, b));
    assert_int_equal(resp[18], 1u); /* max: NumericValue integer */
    assert_int_equal(resp[19], 1u);
    assert_int_equal(rig.saves, 0u);
}

static void test_get_set_unknown_is_empty(void **st)
{
    (void)st;
    assert_int_equal(get_set(LANDD_N_PARAMS + 1u, 0u, NULL, 0u, NULL), 4); /* after CANNODE_NODE_ID */
    assert_memory_equal(resp, "\0\0\0\0", 4u);
    assert_int_equal(get_set(0u, 0u, NULL, 0u, "NO_SUCH_PARAM"), 4);
    assert_int_equal(get_set(0u, 0u, NULL, 0u, "LNDMC_Z_VEL_MA"), 4); /* a prefix is no match */
}

static void test_get_set_sets_through_the_store(void **st)
{
    (void)st;
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    uint8_t v[4];
    const uint32_t u = landd_f32_bits(0.2f);
    memcpy(v, &u, 4u);
    check_float_response(get_set(i, 2u, v, 4u, NULL), i, 0.2f);
    assert_true(landd_get_param(&det, i) == 0.2f);
    assert_int_equal(rig.saves, 1u);
    /* the store holds it: a node started from it has it */
    landd_t d2;
    uint32_t mask = 0;
    assert_int_equal(landd_init(&d2, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    assert_int_equal(param_blob_apply(rig.blob, rig.blob_len, &d2, &mask), PARAM_BLOB_OK);
    assert_true(landd_get_param(&d2, i) == 0.2f);
    /* by name, with an integer value */
    uint8_t iv[8] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
    check_float_response(get_set(0u, 1u, iv, 8u, "LNDMC_Z_VEL_MAX"), i, 0.0f);
    assert_int_equal(rig.saves, 2u);
}

static void test_refused_set_is_answered_unchanged(void **st)
{
    (void)st;
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    const float before = landd_get_param(&det, i);
    uint8_t v[4];
    uint32_t u = landd_f32_bits(99.0f); /* above max */
    memcpy(v, &u, 4u);
    check_float_response(get_set(i, 2u, v, 4u, NULL), i, before);
    assert_int_equal(rig.saves, 0u);
    /* armed: refused too */
    rig_set("armed", 1.0f);
    rig_run(0.5);
    u = landd_f32_bits(0.2f);
    memcpy(v, &u, 4u);
    check_float_response(get_set(i, 2u, v, 4u, NULL), i, before);
    assert_true(landd_get_param(&det, i) == before);
    /* the store failing: refused, unchanged */
    rig_set("armed", 0.0f);
    rig_run(0.5);
    rig.save_rc = -1;
    check_float_response(get_set(i, 2u, v, 4u, NULL), i, before);
    assert_true(landd_get_param(&det, i) == before);
}

static long opcode(uint8_t op)
{
    const uint8_t q[7] = {op, 0u, 0u, 0u, 0u, 0u, 0u};
    const unsigned from = rig.n_sent;
    rig_request(PEER, target, NODE_DC_SRV_EXECUTE_OPCODE, NODE_DC_EXECUTE_OPCODE_CRC_SEED, 1u, q, sizeof(q));
    return rig_response(from, NODE_DC_SRV_EXECUTE_OPCODE, PEER, NODE_DC_EXECUTE_OPCODE_CRC_SEED, resp, RESP_MAX);
}

static void test_execute_opcode_save_and_erase(void **st)
{
    (void)st;
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    assert_int_equal(node_loop_param_set(&loop, i, 0.2f, rig.now), LANDD_PP_OK);
    assert_int_equal(rig.saves, 1u);
    assert_int_equal(opcode(0u), 7);
    assert_int_equal(resp[6], 0x80u); /* ok */
    assert_int_equal(rig.saves, 2u);
    landd_t d2;
    uint32_t mask = 0;
    assert_int_equal(landd_init(&d2, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    assert_int_equal(param_blob_apply(rig.blob, rig.blob_len, &d2, &mask), PARAM_BLOB_OK);
    assert_int_equal(mask, 1u << i);
    /* erase: the store then holds nothing; in effect until a restart */
    assert_int_equal(opcode(1u), 7);
    assert_int_equal(resp[6], 0x80u);
    assert_int_equal(param_blob_apply(rig.blob, rig.blob_len, &d2, &mask), PARAM_BLOB_OK);
    assert_int_equal(mask, 0u);
    assert_true(landd_get_param(&det, i) == 0.2f);
    /* an unknown opcode, and a failing store: not ok */
    assert_int_equal(opcode(7u), 7);
    assert_int_equal(resp[6], 0u);
    rig.save_rc = -1;
    assert_int_equal(opcode(0u), 7);
    assert_int_equal(resp[6], 0u);
}

static long restart(uint64_t magic)
{
    uint8_t q[5];
    for (unsigned i = 0; i < 5u; i++) {
        q[i] = (uint8_t)(magic >> (8u * i));
    }
    const unsigned from = rig.n_sent;
    rig_request(PEER, target, NODE_DC_SRV_RESTART_NODE, NODE_DC_RESTART_NODE_CRC_SEED, 2u, q, sizeof(q));
    return rig_response(from, NODE_DC_SRV_RESTART_NODE, PEER, NODE_DC_RESTART_NODE_CRC_SEED, resp, RESP_MAX);
}

static void test_restart_only_while_disarmed(void **st)
{
    (void)st;
    assert_int_equal(restart(NODE_DC_RESTART_MAGIC ^ 1u), 1);
    assert_int_equal(resp[0], 0u);
    assert_int_equal(rig.restarts, 0u);
    rig_set("armed", 1.0f);
    rig_run(0.5);
    assert_int_equal(restart(NODE_DC_RESTART_MAGIC), 1);
    assert_int_equal(resp[0], 0u);
    assert_int_equal(rig.restarts, 0u);
    rig_set("armed", 0.0f);
    rig_run(0.5);
    const unsigned before = rig.n_sent;
    assert_int_equal(restart(NODE_DC_RESTART_MAGIC), 1);
    assert_int_equal(resp[0], 0x80u);
    assert_int_equal(rig.restarts, 1u);
    assert_true(rig.n_sent > before); /* the response went out (before the hook ran) */
    /* no hook: refused */
    node_loop_dronecan_port(&loop, NULL);
    assert_int_equal(restart(NODE_DC_RESTART_MAGIC), 1);
    assert_int_equal(resp[0], 0u);
    assert_int_equal(rig.restarts, 1u);
}

static void test_requests_for_others_and_responses_are_ignored(void **st)
{
    (void)st;
    const unsigned from = rig.n_sent;
    rig_request(PEER, RIG_NODE_ID + 1u, NODE_DC_SRV_GET_NODE_INFO, NODE_DC_GET_NODE_INFO_CRC_SEED, 0u, NULL, 0u);
    assert_int_equal(loop.dc.rx.rejected.not_for_us, 1u);
    /* a response addressed to us: this node asks nothing */
    const dronecan_id_t id = {.priority = 30u, .type_id = NODE_DC_SRV_GET_NODE_INFO, .service = true, .request = false,
                              .source = PEER, .destination = RIG_NODE_ID};
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = rig.now;
    f.id = dronecan_id_build(&id);
    f.flags = NODE_FRAME_EXT;
    f.len = 1u;
    f.data[0] = dronecan_tail(true, true, false, 0u);
    node_loop_frame(&loop, &f);
    assert_int_equal(loop.dc.rx.rejected.unknown_type, 1u);
    /* a service the node does not serve */
    rig_request(PEER, RIG_NODE_ID, 4u, 0u, 0u, NULL, 0u);
    assert_int_equal(loop.dc.rx.rejected.unknown_type, 2u);
    for (unsigned i = from; i < rig.n_sent; i++) {
        dronecan_id_t s;
        dronecan_id_parse(rig.sent[i].id, &s);
        assert_false(((rig.sent[i].flags & NODE_FRAME_EXT) != 0u) && s.service);
    }
    assert_int_equal(loop.dc.counters.requests, 0u);
}

static void test_a_passive_node_answers_nothing(void **st)
{
    (void)st;
    node_loop_set_passive(&loop, true);
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    uint8_t v[4];
    const uint32_t u = landd_f32_bits(0.2f);
    memcpy(v, &u, 4u);
    assert_int_equal(get_set(i, 2u, v, 4u, NULL), -1);
    assert_int_equal(rig.saves, 0u);
    assert_true(landd_get_param(&det, i) != 0.2f);
}

static void test_malformed_get_set_is_counted(void **st)
{
    (void)st;
    const uint8_t q[3] = {0u, 2u, 0u}; /* real_value announced, 1 byte of it */
    const unsigned from = rig.n_sent;
    rig_request(PEER, RIG_NODE_ID, NODE_DC_SRV_GET_SET, NODE_DC_GET_SET_CRC_SEED, 0u, q, sizeof(q));
    assert_int_equal(rig_response(from, NODE_DC_SRV_GET_SET, PEER, NODE_DC_GET_SET_CRC_SEED, resp, RESP_MAX), -1);
    assert_int_equal(loop.dc.counters.bad_requests, 1u);
    const uint8_t bad_tag[2] = {0u, 6u};
    rig_request(PEER, RIG_NODE_ID, NODE_DC_SRV_GET_SET, NODE_DC_GET_SET_CRC_SEED, 1u, bad_tag, sizeof(bad_tag));
    assert_int_equal(loop.dc.counters.bad_requests, 2u);
}

/* CANNODE_NODE_ID's response: integer value (the stored one), default, max 127, min 0, name. */
static void check_node_id_response(long n, unsigned value, unsigned def)
{
    const size_t name_len = strlen(PARAM_BLOB_NODE_ID_NAME);
    assert_int_equal(n, 4 * 9 + (long)name_len);
    const unsigned expect[4] = {value, def, PARAM_BLOB_NODE_ID_MAX, PARAM_BLOB_NODE_ID_MIN};
    for (unsigned k = 0; k < 4u; k++) {
        assert_int_equal(resp[9u * k], 1u); /* integer_value */
        assert_int_equal(resp[9u * k + 1u], expect[k]);
        assert_memory_equal(&resp[9u * k + 2u], "\0\0\0\0\0\0\0", 7u);
    }
    assert_memory_equal(&resp[36], PARAM_BLOB_NODE_ID_NAME, name_len);
}

static long set_node_id(int64_t v, bool by_name)
{
    uint8_t iv[8];
    for (unsigned i = 0; i < 8u; i++) {
        iv[i] = (uint8_t)((uint64_t)v >> (8u * i));
    }
    return get_set(by_name ? 0u : PARAM_BLOB_NODE_ID_INDEX, 1u, iv, 8u, by_name ? PARAM_BLOB_NODE_ID_NAME : NULL);
}

/* The node started again from the rig's store, as a restart or power cycle does: the
 * platform's default given, the node ID the store's or that default. */
static void reboot(uint8_t default_id)
{
    rig.n_sent = 0;
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, &rig_port, &det, NULL, NULL);
    node_loop_dronecan_port(&loop, &rig_hooks);
    node_loop_node_id_default(&loop, default_id);
    assert_true(node_loop_dronecan(&loop, node_loop_node_id(&loop)));
    target = node_loop_node_id(&loop);
    rig_set("armed", 0.0f);
    rig_run(1.5);
}

/* The source node ID of every NodeStatus sent since frame from; -1 when none was. */
static int status_source(unsigned from)
{
    int src = -1;
    for (unsigned i = from; i < rig.n_sent; i++) {
        if (is_dc_message(&rig.sent[i], NODE_DC_STATUS_TYPE_ID)) {
            dronecan_id_t id;
            dronecan_id_parse(rig.sent[i].id, &id);
            assert_true((src < 0) || (src == (int)id.source));
            src = (int)id.source;
        }
    }
    return src;
}

/* CANNODE_NODE_ID through GetSet: read by index (right after the detector's parameters) and
 * by name with its range and the platform's default; a set goes to the store only (the
 * running node keeps its ID and says so in NodeStatus), a refused one is answered with the
 * stored value unchanged, and the next start runs with the new ID. */
static void test_get_set_node_id_by_index_and_name(void **st)
{
    (void)st;
    node_loop_node_id_default(&loop, RIG_NODE_ID);
    check_node_id_response(get_set(PARAM_BLOB_NODE_ID_INDEX, 0u, NULL, 0u, NULL), RIG_NODE_ID, RIG_NODE_ID);
    check_node_id_response(get_set(3u, 0u, NULL, 0u, PARAM_BLOB_NODE_ID_NAME), RIG_NODE_ID, RIG_NODE_ID);
    assert_int_equal(rig.saves, 0u);

    check_node_id_response(set_node_id(77, true), 77u, RIG_NODE_ID);
    assert_int_equal(rig.saves, 1u);
    assert_int_equal(loop.dc.node_id, RIG_NODE_ID); /* running: until the next start */
    unsigned from = rig.n_sent;
    rig_run(1.5);
    assert_int_equal(status_source(from), (int)RIG_NODE_ID);
    /* refused: out of range, negative, armed; each answered with the stored 77, not saved */
    check_node_id_response(set_node_id(128, false), 77u, RIG_NODE_ID);
    check_node_id_response(set_node_id(-1, true), 77u, RIG_NODE_ID);
    check_node_id_response(set_node_id((int64_t)1 << 40, false), 77u, RIG_NODE_ID);
    uint8_t real[4];
    const uint32_t half = landd_f32_bits(5.5f);
    memcpy(real, &half, 4u);
    check_node_id_response(get_set(PARAM_BLOB_NODE_ID_INDEX, 2u, real, 4u, NULL), 77u, RIG_NODE_ID);
    rig_set("armed", 1.0f);
    rig_run(0.5);
    check_node_id_response(set_node_id(9, false), 77u, RIG_NODE_ID);
    assert_int_equal(rig.saves, 1u);
    /* a detector parameter set afterwards keeps the stored node ID beside it */
    rig_set("armed", 0.0f);
    rig_run(0.5);
    const unsigned i = (unsigned)param("LNDMC_Z_VEL_MAX");
    assert_int_equal(node_loop_param_set(&loop, i, 0.2f, rig.now), LANDD_PP_OK);

    reboot(RIG_NODE_ID);
    assert_int_equal(loop.dc.node_id, 77u);
    from = rig.n_sent;
    rig_run(1.5);
    assert_int_equal(status_source(from), 77);
    assert_true(landd_get_param(&det, i) == 0.2f);
    check_node_id_response(get_set(PARAM_BLOB_NODE_ID_INDEX, 0u, NULL, 0u, NULL), 77u, RIG_NODE_ID);
}

/* SAVE keeps the stored node ID; ERASE drops it with the parameters: the next start is back
 * on the platform's default. A store that cannot save refuses the set: nothing changes. */
static void test_execute_opcode_saves_and_erases_the_node_id(void **st)
{
    (void)st;
    node_loop_node_id_default(&loop, RIG_NODE_ID);
    rig.save_rc = -1;
    check_node_id_response(set_node_id(12, false), RIG_NODE_ID, RIG_NODE_ID);
    assert_int_equal(node_loop_node_id(&loop), RIG_NODE_ID);
    rig.save_rc = 0;
    check_node_id_response(set_node_id(12, false), 12u, RIG_NODE_ID);
    assert_int_equal(opcode(0u), 7);
    assert_int_equal(resp[6], 0x80u);
    reboot(RIG_NODE_ID);
    assert_int_equal(loop.dc.node_id, 12u);
    assert_int_equal(opcode(1u), 7); /* erase */
    assert_int_equal(resp[6], 0x80u);
    check_node_id_response(get_set(PARAM_BLOB_NODE_ID_INDEX, 0u, NULL, 0u, NULL), RIG_NODE_ID, RIG_NODE_ID);
    assert_int_equal(loop.dc.node_id, 12u); /* running on until the restart */
    reboot(RIG_NODE_ID);
    assert_int_equal(loop.dc.node_id, RIG_NODE_ID);
}

/* A stored node ID out of range (a damaged or foreign store with a good CRC) is refused with
 * the parameters beside it, reported with its reason; the default is used. */
static void test_a_bad_stored_node_id_is_not_used(void **st)
{
    (void)st;
    node_loop_node_id_default(&loop, RIG_NODE_ID);
    check_node_id_response(set_node_id(100, false), 100u, RIG_NODE_ID);
    /* the entry's value made 200, the CRC made good again */
    const size_t at = rig.blob_len - PARAM_BLOB_CRC_LEN - 4u;
    const uint32_t bits = landd_f32_bits(200.0f);
    for (unsigned k = 0; k < 4u; k++) {
        rig.blob[at + k] = (uint8_t)(bits >> (8u * k));
    }
    const uint32_t crc = param_blob_crc32(rig.blob, rig.blob_len - PARAM_BLOB_CRC_LEN);
    for (unsigned k = 0; k < 4u; k++) {
        rig.blob[rig.blob_len - PARAM_BLOB_CRC_LEN + k] = (uint8_t)(crc >> (8u * k));
    }
    reboot(RIG_NODE_ID);
    assert_int_equal(loop.dc.node_id, RIG_NODE_ID);
    assert_false(loop.stored.has_node_id);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_get_node_info, setup),
        cmocka_unit_test_setup(test_get_node_info_without_a_unique_id, setup),
        cmocka_unit_test_setup(test_get_set_reads_by_index_and_by_name, setup),
        cmocka_unit_test_setup(test_get_set_unknown_is_empty, setup),
        cmocka_unit_test_setup(test_get_set_sets_through_the_store, setup),
        cmocka_unit_test_setup(test_refused_set_is_answered_unchanged, setup),
        cmocka_unit_test_setup(test_execute_opcode_save_and_erase, setup),
        cmocka_unit_test_setup(test_restart_only_while_disarmed, setup),
        cmocka_unit_test_setup(test_requests_for_others_and_responses_are_ignored, setup),
        cmocka_unit_test_setup(test_a_passive_node_answers_nothing, setup),
        cmocka_unit_test_setup(test_malformed_get_set_is_counted, setup),
        cmocka_unit_test_setup(test_get_set_node_id_by_index_and_name, setup),
        cmocka_unit_test_setup(test_execute_opcode_saves_and_erases_the_node_id, setup),
        cmocka_unit_test_setup(test_a_bad_stored_node_id_is_not_used, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
