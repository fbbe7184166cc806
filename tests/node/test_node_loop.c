/*
 * The node's run loop (runtime/node/node_loop.c) through a scripted port: when it steps
 * (trigger frame, backup timer, offline advance), what it sends, and the parameter store
 * through the port - loaded over the configuration at start or ignored whole, a set over
 * CAN stored before it is applied and refused when the store fails.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "landd_gen.h"
#include "landd_param_proto.h"
#include "node_loop.h"
#include "param_proto.h"

#define MAX_SENT 64
#define MAX_STEPS 64

typedef struct {
    uint64_t now;
    int send_rc;                 /* what send returns */
    node_frame_t sent[MAX_SENT];
    unsigned n_sent;
    uint8_t store[PARAM_BLOB_MAX + 16u];
    long store_len;              /* store_load returns this (-1: unreadable) */
    int save_rc;
    unsigned saves;
    uint64_t step_t[MAX_STEPS];
    bool step_backup[MAX_STEPS];
    unsigned n_steps;
    unsigned total_steps;
    uint64_t step_hash;          /* every step's time and kind, in order */
    node_event_kind_t last_store_event;
    unsigned loaded;
    const char *why;             /* the last STORE_IGNORED's reason */
    unsigned last_set;           /* the last PARAM_SET's index */
    unsigned unserved;
} port_state_t;

static port_state_t ps;
static node_loop_t loop;
static landd_t configured;

static int p_send(void *ctx, const node_frame_t *f)
{
    port_state_t *p = ctx;
    if ((p->send_rc == 0) && (p->n_sent < MAX_SENT)) {
        p->sent[p->n_sent++] = *f;
    }
    return p->send_rc;
}

static uint64_t p_now(void *ctx) { return ((port_state_t *)ctx)->now; }

static long p_load(void *ctx, uint8_t *buf, size_t cap)
{
    port_state_t *p = ctx;
    if (p->store_len > 0) {
        assert_true((size_t)p->store_len <= cap);
        memcpy(buf, p->store, (size_t)p->store_len);
    }
    return p->store_len;
}

static int p_save(void *ctx, const uint8_t *blob, size_t len)
{
    port_state_t *p = ctx;
    p->saves++;
    if (p->save_rc == 0) {
        memcpy(p->store, blob, len);
        p->store_len = (long)len;
    }
    return p->save_rc;
}

static void on_event(void *ctx, const node_event_t *e)
{
    port_state_t *p = ctx;
    p->total_steps += (e->kind == NODE_EV_STEP) ? 1u : 0u;
    if (e->kind == NODE_EV_STEP) {
        p->step_hash = (p->step_hash * 1000003u) ^ e->t_us ^ (e->backup ? 1u : 0u);
    }
    if ((e->kind == NODE_EV_STEP) && (p->n_steps < MAX_STEPS)) {
        p->step_t[p->n_steps] = e->t_us;
        p->step_backup[p->n_steps] = e->backup;
        p->n_steps++;
    } else if (e->kind == NODE_EV_PARAM_UNSERVED) {
        p->unserved++;
    } else if ((e->kind == NODE_EV_STORE_LOADED) || (e->kind == NODE_EV_STORE_IGNORED)) {
        p->last_store_event = e->kind;
        p->loaded = e->count;
        p->why = e->why;
    } else if (e->kind == NODE_EV_PARAM_SET) {
        p->last_set = e->param;
    } else {
        /* frames are seen through the port */
    }
}

static const node_port_t with_store = {&ps, p_send, p_now, p_load, p_save};
static const node_port_t no_store = {&ps, p_send, p_now, NULL, NULL};

static void start(const node_port_t *port, uint64_t t0)
{
    ps.now = t0;
    assert_int_equal(landd_init(&configured, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, port, &configured, on_event, &ps);
}

static int setup(void **st)
{
    (void)st;
    memset(&ps, 0, sizeof(ps));
    ps.last_store_event = NODE_EV_N_KINDS;
    return 0;
}

/* One input frame of group values vals (group order), at the port's time. */
static void frame(unsigned f, const float *vals)
{
    node_frame_t nf;
    memset(&nf, 0, sizeof(nf));
    nf.t_us = ps.now;
    nf.id = landd_frames[f].id;
    nf.len = landd_frames[f].dlc;
    assert_int_equal(landd_frame_pack_input(f, vals, nf.data), LANDD_CODEC_OK);
    node_loop_frame(&loop, &nf);
}

/* vehicle_status with armed as given and every other field at a valid value. */
static void vehicle_status(bool armed)
{
    const unsigned f = LANDD_FRAME_VEHICLE_STATUS;
    const landd_group_info_t *g = &landd_spec.groups[landd_frames[f].group];
    float vals[LANDD_MAX_SIGNALS] = {0};
    for (unsigned k = 0; k < g->count; k++) {
        const unsigned s = g->first + k;
        vals[k] = (s == LANDD_SIG_ARMED) ? (armed ? 1.0f : 0.0f) : 0.0f;
    }
    frame(f, vals);
}

static void request(uint8_t op, unsigned index, float value)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = ps.now;
    f.id = LANDD_PP_REQUEST_ID;
    f.len = LANDD_PP_DLC;
    f.data[0] = op;
    f.data[1] = 7; /* seq */
    f.data[2] = (uint8_t)index;
    f.data[3] = (uint8_t)(param_proto_name_crc(index) & 0xFFu);
    uint32_t bits;
    memcpy(&bits, &value, sizeof(bits));
    for (unsigned i = 0; i < 4u; i++) {
        f.data[4 + i] = (uint8_t)(bits >> (8u * i));
    }
    node_loop_frame(&loop, &f);
}

static const node_frame_t *last_reply(void)
{
    for (unsigned i = ps.n_sent; i > 0u; i--) {
        if (ps.sent[i - 1u].id == LANDD_PP_REPLY_ID) {
            return &ps.sent[i - 1u];
        }
    }
    fail_msg("no parameter reply sent");
    return NULL;
}

static void test_backup_steps_come_when_due_and_advance_runs_them_at_their_times(void **st)
{
    (void)st;
    start(&no_store, 1000000u);
    assert_int_equal(node_loop_next_due_us(&loop), 1000000u + LANDD_NODE_BACKUP_STEP_US);
    ps.now += LANDD_NODE_BACKUP_STEP_US - 1u;
    assert_false(node_loop_poll(&loop));
    assert_int_equal(ps.n_steps, 0); /* not yet due */
    ps.now += 1u;
    assert_true(node_loop_poll(&loop));
    assert_int_equal(ps.n_steps, 1);
    assert_true(ps.step_backup[0]);
    assert_int_equal(ps.step_t[0], 1000000u + LANDD_NODE_BACKUP_STEP_US);
    /* The first step sends land_state and the periodic frames, each once. */
    assert_true(ps.n_sent >= 1u);
    assert_int_equal(ps.sent[0].id, landd_frames[LANDD_FRAME_LAND_STATE].id);

    const uint64_t from = ps.step_t[0];
    node_loop_advance(&loop, from + (3u * LANDD_NODE_BACKUP_STEP_US) + 7u);
    assert_int_equal(ps.n_steps, 4);
    for (unsigned i = 1; i < 4u; i++) {
        assert_int_equal(ps.step_t[i], from + (i * LANDD_NODE_BACKUP_STEP_US)); /* exact, not the caller's time */
        assert_true(ps.step_backup[i]);
    }
    /* A timestamp at the end of the clock's range: a bounded number of steps, the last one
     * within a period of it, and no wrap-around. */
    const unsigned before = ps.total_steps;
    node_loop_advance(&loop, UINT64_MAX);
    assert_int_equal(ps.total_steps - before, NODE_ADVANCE_MAX_STEPS + 1u);
    assert_true(loop.node.last_step_us > (UINT64_MAX - (2u * LANDD_NODE_BACKUP_STEP_US)));
}

/* The sliced catch-up (a port that serves its watchdog between slices) runs the very steps
 * of one node_loop_advance(), the skip after NODE_ADVANCE_MAX_STEPS included, and never more
 * than its budget in one call. */
static void test_advance_in_slices_is_advance(void **st)
{
    (void)st;
    const uint64_t gap = (3u * NODE_ADVANCE_MAX_STEPS * (uint64_t)LANDD_NODE_BACKUP_STEP_US) + 12345u;
    start(&no_store, 1000u);
    node_loop_advance(&loop, 1000u + gap);
    const unsigned whole_steps = ps.total_steps;
    const uint64_t whole_hash = ps.step_hash, whole_last = loop.node.last_step_us;
    const unsigned whole_sent = ps.n_sent;
    assert_int_equal(whole_steps, NODE_ADVANCE_MAX_STEPS + 1u);

    memset(&ps, 0, sizeof(ps));
    start(&no_store, 1000u);
    unsigned done = 0, calls = 0;
    bool finished = false;
    while (!finished) {
        const unsigned before = ps.total_steps;
        finished = node_loop_advance_part(&loop, 1000u + gap, &done, 7u);
        assert_true((ps.total_steps - before) <= 7u);
        calls++;
        assert_true(calls <= (NODE_ADVANCE_MAX_STEPS / 7u) + 2u);
    }
    assert_int_equal(ps.total_steps, whole_steps);
    assert_int_equal(done, whole_steps);
    assert_true(ps.step_hash == whole_hash);
    assert_true(loop.node.last_step_us == whole_last);
    assert_int_equal(ps.n_sent, whole_sent);
    /* Nothing left: another slice runs nothing and says so. */
    assert_true(node_loop_advance_part(&loop, 1000u + gap, &done, 7u));
    assert_int_equal(ps.total_steps, whole_steps);
}

static void test_a_trigger_frame_steps_at_its_stamp_never_before_the_last_step(void **st)
{
    (void)st;
    start(&no_store, 0u);
    const unsigned f = LANDD_NODE_STEP_FRAME;
    float vals[LANDD_MAX_SIGNALS] = {0};
    const landd_group_info_t *g = &landd_spec.groups[landd_frames[f].group];
    for (unsigned k = 0; k < g->count; k++) {
        vals[k] = (landd_spec.signals[g->first + k].type == LANDD_STYPE_BOOL) ? 1.0f : 0.0f;
    }
    ps.now = 20000u;
    frame(f, vals);
    assert_int_equal(ps.n_steps, 1);
    assert_false(ps.step_backup[0]);
    assert_int_equal(ps.step_t[0], 20000u);
    ps.now = 19000u; /* stamped before the step that came first */
    frame(f, vals);
    assert_int_equal(ps.n_steps, 2);
    assert_int_equal(ps.step_t[1], 20000u);
}

static void test_link_down_is_no_fault_but_a_failed_send_is(void **st)
{
    (void)st;
    start(&no_store, 0u);
    ps.send_rc = NODE_PORT_LINK_DOWN;
    ps.now = LANDD_NODE_BACKUP_STEP_US;
    assert_true(node_loop_poll(&loop));
    assert_int_equal(loop.node.counters.bus_errors, 0);
    ps.send_rc = -5;
    ps.now += 2000000u; /* the periodic frames are due again */
    assert_true(node_loop_poll(&loop));
    assert_true(loop.node.counters.bus_errors > 0u);
}

static void test_a_set_is_stored_before_it_is_applied(void **st)
{
    (void)st;
    start(&with_store, 0u);
    assert_int_equal(ps.last_store_event, NODE_EV_N_KINDS); /* no store yet: nothing said */
    vehicle_status(false);
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_OK);
    assert_int_equal(ps.saves, 1);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 4.5f);
    /* The loop runs the caller's detector itself: no copy that could drift from it. */
    assert_ptr_equal(loop.node.det, &configured);
    assert_true(landd_get_param(&configured, LANDD_PARAM_COM_DISARM_LAND) == 4.5f);
    /* What was stored is what applies at the next start, over the configuration. */
    memset(&loop, 0, sizeof(loop));
    start(&with_store, 0u);
    assert_int_equal(ps.last_store_event, NODE_EV_STORE_LOADED);
    assert_int_equal(ps.loaded, 1);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 4.5f);
    assert_int_equal(loop.store_mask, 1u << LANDD_PARAM_COM_DISARM_LAND);
}

/* A node whose link only listens serves no request: the set that would be accepted is
 * neither saved nor applied nor answered, and it is counted; once the link transmits again
 * the same request is served. */
static void test_a_passive_node_serves_no_request(void **st)
{
    (void)st;
    start(&with_store, 0u);
    vehicle_status(false);
    const unsigned sent = ps.n_sent;
    node_loop_set_passive(&loop, true);
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    request(LANDD_PP_OP_GET, LANDD_PARAM_COM_DISARM_LAND, 0.0f);
    assert_int_equal(ps.unserved, 2);
    assert_int_equal(ps.saves, 0);
    assert_int_equal(ps.n_sent, sent); /* no reply attempted */
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
    assert_int_equal(loop.store_mask, 0);
    node_loop_set_passive(&loop, false);
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_OK);
    assert_int_equal(ps.saves, 1);
    assert_int_equal(ps.unserved, 2);
}

static void test_a_store_that_fails_refuses_the_set(void **st)
{
    (void)st;
    start(&with_store, 0u);
    vehicle_status(false);
    ps.save_rc = -1;
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_REFUSED_STORE_FAILED);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
    assert_int_equal(loop.store_mask, 0);
}

static void test_no_store_and_armed_are_refused_without_saving(void **st)
{
    (void)st;
    start(&no_store, 0u);
    vehicle_status(false);
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_REFUSED_NO_STORE);
    start(&with_store, 0u);
    vehicle_status(true);
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_REFUSED_NOT_DISARMED);
    assert_int_equal(ps.saves, 0);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
}

static void test_a_damaged_store_is_ignored_whole(void **st)
{
    (void)st;
    landd_t d;
    assert_int_equal(landd_init(&d, &landd_spec, landd_spec.vehicles[0]), LANDD_OK);
    assert_int_equal(landd_set_param(&d, LANDD_PARAM_COM_DISARM_LAND, 6.0f, NULL), LANDD_OK);
    ps.store_len = (long)param_blob_encode(&d, 1u << LANDD_PARAM_COM_DISARM_LAND, ps.store, sizeof(ps.store));
    ps.store[PARAM_BLOB_HEADER_LEN + 1u] ^= 0x20u;
    start(&with_store, 0u);
    assert_int_equal(ps.last_store_event, NODE_EV_STORE_IGNORED);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 2.0f);
    assert_int_equal(loop.store_mask, 0);
    ps.store_len = -1; /* unreadable: the same */
    start(&with_store, 0u);
    assert_int_equal(ps.last_store_event, NODE_EV_STORE_IGNORED);
}

/* CANNODE_NODE_ID over the classic protocol: the set is stored, reported as a parameter set
 * of its index, read back as the pending value; the running detector is untouched, and the
 * next start has the new ID. Out of range: refused, nothing saved. Without a store: no_store. */
static void test_the_node_id_over_the_classic_protocol(void **st)
{
    (void)st;
    start(&no_store, 0u);
    vehicle_status(false);
    request(LANDD_PP_OP_SET, PARAM_BLOB_NODE_ID_INDEX, 5.0f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_REFUSED_NO_STORE);
    start(&with_store, 0u);
    node_loop_node_id_default(&loop, 3u);
    request(LANDD_PP_OP_GET, PARAM_BLOB_NODE_ID_INDEX, 0.0f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_OK);
    assert_int_equal(last_reply()->data[6], 0x40u); /* 3.0f = 0x40400000 */
    vehicle_status(false);
    static landd_t before;
    before = configured;
    request(LANDD_PP_OP_SET, PARAM_BLOB_NODE_ID_INDEX, 200.0f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_REFUSED_OUT_OF_RANGE);
    assert_int_equal(ps.saves, 0);
    request(LANDD_PP_OP_SET, PARAM_BLOB_NODE_ID_INDEX, 5.0f);
    assert_int_equal(last_reply()->data[3], LANDD_PP_OK);
    assert_int_equal(ps.saves, 1);
    assert_int_equal(ps.last_set, PARAM_BLOB_NODE_ID_INDEX);
    assert_int_equal(node_loop_node_id(&loop), 5u);
    assert_int_equal(loop.store_mask, 0u);
    assert_memory_equal(before.param, configured.param, sizeof(before.param));
    request(LANDD_PP_OP_SET, LANDD_PARAM_COM_DISARM_LAND, 4.5f); /* a parameter beside it */
    start(&with_store, 0u);
    node_loop_node_id_default(&loop, 3u);
    assert_int_equal(ps.last_store_event, NODE_EV_STORE_LOADED);
    assert_int_equal(ps.loaded, 2u); /* COM_DISARM_LAND and CANNODE_NODE_ID */
    assert_int_equal(node_loop_node_id(&loop), 5u);
    assert_true(landd_get_param(loop.node.det, LANDD_PARAM_COM_DISARM_LAND) == 4.5f);
}

/* A stored CANNODE_NODE_ID out of range is a store ignored whole, with that reason. */
static void test_a_bad_stored_node_id_is_reported(void **st)
{
    (void)st;
    landd_t d;
    assert_int_equal(landd_init(&d, &landd_spec, landd_spec.vehicles[0]), LANDD_OK);
    const param_blob_node_t node = {true, 127u};
    ps.store_len = (long)param_blob_encode_node(&d, 0u, &node, LANDD_MAX_PARAMS, 0.0f, ps.store, sizeof(ps.store));
    ps.store[PARAM_BLOB_HEADER_LEN + PARAM_BLOB_NAME_LEN + 2u] = 0x01u; /* 127.0f (0x42FE0000) made 32.25f */
    const uint32_t crc = param_blob_crc32(ps.store, (size_t)ps.store_len - PARAM_BLOB_CRC_LEN);
    for (unsigned k = 0; k < 4u; k++) {
        ps.store[(size_t)ps.store_len - PARAM_BLOB_CRC_LEN + k] = (uint8_t)(crc >> (8u * k));
    }
    start(&with_store, 0u);
    node_loop_node_id_default(&loop, 3u);
    assert_int_equal(ps.last_store_event, NODE_EV_STORE_IGNORED);
    assert_string_equal(ps.why, "CANNODE_NODE_ID out of range (a whole number 0..127)");
    assert_int_equal(node_loop_node_id(&loop), 3u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_backup_steps_come_when_due_and_advance_runs_them_at_their_times, setup),
        cmocka_unit_test_setup(test_a_trigger_frame_steps_at_its_stamp_never_before_the_last_step, setup),
        cmocka_unit_test_setup(test_link_down_is_no_fault_but_a_failed_send_is, setup),
        cmocka_unit_test_setup(test_a_set_is_stored_before_it_is_applied, setup),
        cmocka_unit_test_setup(test_a_store_that_fails_refuses_the_set, setup),
        cmocka_unit_test_setup(test_no_store_and_armed_are_refused_without_saving, setup),
        cmocka_unit_test_setup(test_a_damaged_store_is_ignored_whole, setup),
        cmocka_unit_test_setup(test_the_node_id_over_the_classic_protocol, setup),
        cmocka_unit_test_setup(test_a_bad_stored_node_id_is_reported, setup),
        cmocka_unit_test_setup(test_advance_in_slices_is_advance, setup),
        cmocka_unit_test_setup(test_a_passive_node_serves_no_request, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
