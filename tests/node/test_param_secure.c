/*
 * Secured parameter sets through the node loop (runtime/node/param_secure.c): a correct
 * set is applied, saved and answered with a signed reply; a forged set (wrong key), a
 * replay (same session, after the node restarts, after the sender restarts), a flipped bit
 * in payload, MAC or freshness, truncated frames, freshness far ahead, a counter at its end,
 * a set with no key: each refused, counted by cause, and never judged, applied or saved.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "landd_gen.h"
#include "landd_param_proto.h"
#include "node_loop.h"
#include "param_secure.h"
#include "param_proto.h"

#define MAX_SENT 32
#define AUTH_REQ 0x1A2u
#define AUTH_REP 0x1A3u
#define WINDOW 1000u

static const param_secure_config_t CFG = {
    LANDD_PP_REQUEST_ID, LANDD_PP_REPLY_ID, {AUTH_REQ, 1u, 3u, 4u, WINDOW}, {AUTH_REP, 1u, 3u, 4u, WINDOW}, NULL, 0u};
static const uint8_t KEY[16] = {0x2b, 0x7e, 0x15, 0x16, 0x28, 0xae, 0xd2, 0xa6,
                                0xab, 0xf7, 0x15, 0x88, 0x09, 0xcf, 0x4f, 0x3c};
static const uint8_t OTHER_KEY[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

typedef struct {
    uint64_t now;
    node_frame_t sent[MAX_SENT];
    unsigned n_sent;
    uint8_t store[PARAM_BLOB_MAX];
    long store_len;
    unsigned saves;
    uint8_t sec[PARAM_SECURE_BLOB_MAX];
    long sec_len;
    unsigned sec_saves;
} port_state_t;

static port_state_t ps;
static node_loop_t loop;
static landd_t det;
static param_secure_t sec;
static uint32_t sender_fv; /* the sender's counter: its last used value */

static int p_send(void *ctx, const node_frame_t *f)
{
    port_state_t *p = ctx;
    if (p->n_sent < MAX_SENT) {
        p->sent[p->n_sent++] = *f;
    }
    return 0;
}
static uint64_t p_now(void *ctx) { return ((port_state_t *)ctx)->now; }
static long p_load(void *ctx, uint8_t *buf, size_t cap)
{
    port_state_t *p = ctx;
    assert_true((size_t)p->store_len <= cap);
    memcpy(buf, p->store, (size_t)p->store_len);
    return p->store_len;
}
static int p_save(void *ctx, const uint8_t *blob, size_t len)
{
    port_state_t *p = ctx;
    p->saves++;
    memcpy(p->store, blob, len);
    p->store_len = (long)len;
    return 0;
}
static long s_load(void *ctx, uint8_t *buf, size_t cap)
{
    port_state_t *p = ctx;
    assert_true((size_t)p->sec_len <= cap);
    memcpy(buf, p->sec, (size_t)p->sec_len);
    return p->sec_len;
}
static int s_save(void *ctx, const uint8_t *blob, size_t len)
{
    port_state_t *p = ctx;
    p->sec_saves++;
    memcpy(p->sec, blob, len);
    p->sec_len = (long)len;
    return 0;
}

static const node_port_t port = {&ps, p_send, p_now, p_load, p_save};
static const param_secure_port_t sport = {&ps, s_load, s_save};

static void provision(const uint8_t key[16])
{
    param_secure_slot_t slot;
    memset(&slot, 0, sizeof(slot));
    slot.have_key = true;
    slot.key_id = 1u;
    memcpy(slot.key, key, 16);
    param_secure_encode(&slot, ps.sec);
    ps.sec_len = PARAM_SECURE_BLOB_LEN;
}

/* (Re)starts the node from what its stores hold; returns whether it has a key. */
static bool start(void)
{
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, &port, &det, NULL, NULL);
    const bool key = param_secure_init(&sec, &CFG, &sport, NULL);
    node_loop_set_secure(&loop, &sec);
    return key;
}

/* A fresh vehicle_status saying disarmed: what a set needs. */
static void disarmed(void)
{
    const unsigned f = LANDD_FRAME_VEHICLE_STATUS;
    float vals[LANDD_MAX_SIGNALS] = {0};
    node_frame_t nf;
    memset(&nf, 0, sizeof(nf));
    nf.id = landd_frames[f].id;
    nf.len = landd_frames[f].dlc;
    assert_int_equal(landd_frame_pack_input(f, vals, nf.data), LANDD_CODEC_OK);
    node_loop_frame(&loop, &nf);
}

static int setup(void **st)
{
    (void)st;
    memset(&ps, 0, sizeof(ps));
    sender_fv = 0u;
    provision(KEY);
    assert_true(start());
    disarmed();
    return 0;
}

static node_frame_t set_request(unsigned index, float value)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = ps.now;
    f.id = LANDD_PP_REQUEST_ID;
    f.len = LANDD_PP_DLC;
    f.data[0] = LANDD_PP_OP_SET;
    f.data[1] = 9;
    f.data[2] = (uint8_t)index;
    f.data[3] = (uint8_t)(param_proto_name_crc(index) & 0xFFu);
    uint32_t bits;
    memcpy(&bits, &value, sizeof(bits));
    for (unsigned i = 0; i < 4u; i++) {
        f.data[4 + i] = (uint8_t)(bits >> (8u * i));
    }
    return f;
}

static node_frame_t sign(const node_frame_t *req, const uint8_t key[16], uint32_t fv)
{
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, key, NULL));
    node_frame_t auth;
    param_secure_sign(&k, &CFG.request, req, fv, &auth);
    return auth;
}

static void send_pair(const node_frame_t *req, const node_frame_t *auth)
{
    node_loop_frame(&loop, req);
    node_loop_frame(&loop, auth);
}

/* A correctly signed set with the sender's next freshness value. */
static void good_set(float value)
{
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, value);
    const node_frame_t auth = sign(&req, KEY, ++sender_fv);
    send_pair(&req, &auth);
}

static float disarm_land(void) { return landd_get_param(&det, LANDD_PARAM_COM_DISARM_LAND); }

static unsigned refused_total(void)
{
    unsigned n = 0;
    for (unsigned c = 0; c < PARAM_SECURE_N_CAUSES; c++) {
        n += sec.refused[c];
    }
    return n;
}

/* Nothing was judged, applied, saved or answered since the counters were taken. */
static void assert_untouched(float before, unsigned saves, unsigned sent)
{
    assert_true(disarm_land() == before);
    assert_int_equal(ps.saves, saves);
    assert_int_equal(ps.n_sent, sent);
}

static void test_a_correct_set_is_applied_saved_and_answered_signed(void **st)
{
    (void)st;
    good_set(4.5f);
    assert_true(disarm_land() == 4.5f);
    assert_int_equal(ps.saves, 1);
    assert_int_equal(sec.accepted, 1);
    assert_int_equal(refused_total(), 0);
    assert_int_equal(ps.n_sent, 2);
    const node_frame_t *reply = &ps.sent[0], *auth = &ps.sent[1];
    assert_int_equal(reply->id, LANDD_PP_REPLY_ID);
    assert_int_equal(reply->data[3], LANDD_PP_OK);
    assert_int_equal(auth->id, AUTH_REP);
    /* the reply's authentication frame verifies under the key, with the node's freshness */
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, KEY, NULL));
    const uint32_t fv = (uint32_t)auth->data[1] | ((uint32_t)auth->data[2] << 8) | ((uint32_t)auth->data[3] << 16);
    assert_true(fv >= 1u);
    node_frame_t want;
    param_secure_sign(&k, &CFG.reply, reply, fv, &want);
    assert_memory_equal(auth->data, want.data, 8);
    assert_int_equal(auth->len, 8);
    /* and the set survives a restart as an unsecured one does */
    assert_true(start());
    assert_true(disarm_land() == 4.5f);
}

static void test_a_forged_set_is_refused_and_counted(void **st)
{
    (void)st;
    const float before = disarm_land();
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 9.0f);
    const node_frame_t auth = sign(&req, OTHER_KEY, 1u);
    send_pair(&req, &auth);
    assert_untouched(before, 0, 0);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_MAC], 1);
    assert_int_equal(ps.sec_saves, 0); /* a forgery does not move the freshness */
}

static void test_a_replay_is_refused_in_the_session_and_after_a_node_restart(void **st)
{
    (void)st;
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    const node_frame_t auth = sign(&req, KEY, ++sender_fv);
    send_pair(&req, &auth);
    assert_true(disarm_land() == 4.5f);
    good_set(3.0f); /* the owner sets another value */
    unsigned saves = ps.saves, sent = ps.n_sent;
    send_pair(&req, &auth); /* the captured set comes again */
    assert_untouched(3.0f, saves, sent);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_FRESHNESS], 1);
    assert_true(start());
    ps.n_sent = 0;
    saves = ps.saves;
    disarmed();
    send_pair(&req, &auth); /* after the restart: the saved last value refuses it */
    assert_untouched(3.0f, saves, 0);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_FRESHNESS], 1);
    good_set(2.0f); /* the owner's next set still goes through */
    assert_true(disarm_land() == 2.0f);
}

/* A sender that restarts and, having lost its counter, starts again from 1 is refused; one
 * that kept its counter (written ahead: it skips values) is accepted within the window. */
static void test_a_sender_restart_cannot_reuse_values(void **st)
{
    (void)st;
    good_set(4.5f);
    good_set(3.0f);
    const unsigned saves = ps.saves;
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 6.0f);
    node_frame_t auth = sign(&req, KEY, 1u);
    send_pair(&req, &auth);
    assert_untouched(3.0f, saves, ps.n_sent);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_FRESHNESS], 1);
    auth = sign(&req, KEY, sender_fv + 64u); /* the sender's next block */
    send_pair(&req, &auth);
    assert_true(disarm_land() == 6.0f);
}

static void test_a_flipped_bit_anywhere_is_refused(void **st)
{
    (void)st;
    const float before = disarm_land();
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    const node_frame_t auth = sign(&req, KEY, 1u);
    for (unsigned bit = 0; bit < 64u; bit++) { /* payload */
        node_frame_t r = req;
        r.data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        send_pair(&r, &auth);
    }
    for (unsigned bit = 8; bit < 64u; bit++) { /* freshness and MAC (byte 0 is the key ID) */
        node_frame_t a = auth;
        a.data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        send_pair(&req, &a);
    }
    /* A flipped op bit makes a get or an unknown op, answered as unsecured; nothing is set. */
    assert_true(disarm_land() == before);
    assert_int_equal(ps.saves, 0);
    assert_int_equal(refused_total(), 64u + 56u);
    assert_true(sec.refused[PARAM_SECURE_REFUSED_MAC] >= 64u + 32u);
    node_frame_t a = auth;
    a.data[0] ^= 1u; /* another key ID */
    send_pair(&req, &a);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_NO_KEY], 1);
    send_pair(&req, &auth); /* the untouched pair still passes: nothing above moved the state */
    assert_true(disarm_land() == 4.5f);
}

static void test_truncated_lone_and_late_frames_are_layout_refusals(void **st)
{
    (void)st;
    const float before = disarm_land();
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    node_frame_t auth = sign(&req, KEY, 1u);
    auth.len = 7u; /* truncated authentication frame */
    send_pair(&req, &auth);
    auth.len = 8u;
    node_loop_frame(&loop, &auth); /* alone: no set held */
    node_loop_frame(&loop, &req);
    node_loop_frame(&loop, &req); /* the first never got its frame */
    ps.now += PARAM_SECURE_PAIR_US + 1u;
    auth.t_us = ps.now;
    node_loop_frame(&loop, &auth); /* too late */
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_LAYOUT], 4);
    assert_untouched(before, 0, 0);
    node_frame_t shortreq = req;
    shortreq.len = 7u; /* a truncated request is the protocol's own bad_request, unapplied */
    node_loop_frame(&loop, &shortreq);
    assert_true(disarm_land() == before);
    assert_int_equal(ps.sent[ps.n_sent - 1u].data[3], LANDD_PP_REFUSED_BAD_REQUEST);
}

static void test_freshness_far_ahead_and_at_the_counter_end_is_refused(void **st)
{
    (void)st;
    const float before = disarm_land();
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    node_frame_t auth = sign(&req, KEY, WINDOW + 1u); /* correctly signed, beyond the window */
    send_pair(&req, &auth);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_FRESHNESS], 1);
    /* counter wrap: a receiver near the end of the 32-bit counter accepts up to its end and
     * never a value that wrapped round */
    param_secure_slot_t slot;
    assert_true(param_secure_decode(ps.sec, (size_t)ps.sec_len, &slot));
    slot.rx_last = 0xFFFFFFF0u;
    param_secure_encode(&slot, ps.sec);
    assert_true(start());
    auth = sign(&req, KEY, 3u); /* low bits 3 after 0x...FFF0: would be 0x1_00000003 */
    send_pair(&req, &auth);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_FRESHNESS], 1);
    assert_untouched(before, 0, 0);
}

/* A sender that signs its sets meets a node with no key: the set and its authentication
 * frame are one refused set, counted once (for no key), not once more as a lone frame. */
static void test_no_key_counts_a_signed_set_once(void **st)
{
    (void)st;
    ps.sec_len = 0;
    assert_false(start());
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    const node_frame_t auth = sign(&req, KEY, 1u);
    send_pair(&req, &auth);
    send_pair(&req, &auth);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_NO_KEY], 2);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_LAYOUT], 0);
    assert_true(disarm_land() != 4.5f);
    /* an authentication frame alone is still a layout refusal */
    node_loop_frame(&loop, &auth);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_LAYOUT], 1);
}

static void test_no_key_says_so_and_refuses_every_set(void **st)
{
    (void)st;
    ps.sec_len = 0;
    assert_false(start()); /* the platform prints this at start-up */
    const node_frame_t req = set_request(LANDD_PARAM_COM_DISARM_LAND, 4.5f);
    node_loop_frame(&loop, &req);
    assert_true(disarm_land() != 4.5f);
    assert_int_equal(ps.saves, 0);
    assert_int_equal(ps.n_sent, 1);
    assert_int_equal(ps.sent[0].data[3], LANDD_PP_REFUSED_NO_KEY);
    assert_int_equal(sec.refused[PARAM_SECURE_REFUSED_NO_KEY], 1);
    /* a get is still served */
    node_frame_t get = req;
    get.data[0] = LANDD_PP_OP_GET;
    node_loop_frame(&loop, &get);
    assert_int_equal(ps.sent[1].data[3], LANDD_PP_OK);
    /* a damaged slot is no key either */
    provision(KEY);
    ps.sec[10] ^= 1u;
    assert_false(start());
}

static void test_reply_freshness_is_reserved_ahead_and_never_reused(void **st)
{
    (void)st;
    good_set(4.5f);
    const node_frame_t a1 = ps.sent[1];
    const uint32_t fv1 = (uint32_t)a1.data[1] | ((uint32_t)a1.data[2] << 8) | ((uint32_t)a1.data[3] << 16);
    param_secure_slot_t slot;
    assert_true(param_secure_decode(ps.sec, (size_t)ps.sec_len, &slot));
    assert_true(slot.tx_reserved > fv1); /* saved before the value went out */
    const unsigned writes = ps.sec_saves;
    good_set(3.0f);
    assert_int_equal(ps.sec_saves, writes + 1u); /* the request's value, not another block */
    assert_true(start()); /* power cut: the next reply skips to the reserve */
    disarmed();
    ps.n_sent = 0;
    good_set(2.5f);
    assert_true(disarm_land() == 2.5f);
    const node_frame_t a3 = ps.sent[1];
    const uint32_t fv3 = (uint32_t)a3.data[1] | ((uint32_t)a3.data[2] << 8) | ((uint32_t)a3.data[3] << 16);
    assert_true(fv3 >= slot.tx_reserved);
}

/* CANNODE_NODE_ID under secured sets: a signed set through the classic protocol is stored
 * (the next start has it) and answered signed; an unsigned one, or a forged one, changes
 * nothing; node_loop_param_set (DroneCAN's GetSet, which carries no MAC) is refused. */
static void test_the_node_id_is_set_only_through_the_secured_path(void **st)
{
    (void)st;
    node_loop_node_id_default(&loop, 42u);
    /* GetSet's way: refused while sets are secured */
    assert_int_equal(node_loop_param_set(&loop, PARAM_BLOB_NODE_ID_INDEX, 9.0f, ps.now), LANDD_PP_REFUSED_NO_KEY);
    assert_int_equal(ps.saves, 0);
    /* unsigned, then forged: nothing */
    const node_frame_t lone = set_request(PARAM_BLOB_NODE_ID_INDEX, 9.0f);
    node_loop_frame(&loop, &lone);
    const node_frame_t forged = sign(&lone, OTHER_KEY, 1u);
    send_pair(&lone, &forged);
    assert_int_equal(ps.saves, 0);
    assert_int_equal(node_loop_node_id(&loop), 42u);
    /* signed and out of range: answered signed with the stored value, nothing saved */
    node_frame_t req = set_request(PARAM_BLOB_NODE_ID_INDEX, 128.0f);
    node_frame_t auth = sign(&req, KEY, ++sender_fv);
    unsigned from = ps.n_sent;
    send_pair(&req, &auth);
    assert_int_equal(ps.saves, 0);
    assert_int_equal(ps.sent[from].id, LANDD_PP_REPLY_ID);
    assert_int_equal(ps.sent[from].data[3], LANDD_PP_REFUSED_OUT_OF_RANGE);
    /* signed and good */
    req = set_request(PARAM_BLOB_NODE_ID_INDEX, 9.0f);
    auth = sign(&req, KEY, ++sender_fv);
    from = ps.n_sent;
    send_pair(&req, &auth);
    assert_int_equal(ps.saves, 1);
    assert_int_equal(ps.sent[from].data[3], LANDD_PP_OK);
    assert_int_equal(ps.sent[from + 1u].id, AUTH_REP);
    assert_int_equal(node_loop_node_id(&loop), 9u);
    assert_true(start());
    node_loop_node_id_default(&loop, 42u);
    assert_int_equal(node_loop_node_id(&loop), 9u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_a_correct_set_is_applied_saved_and_answered_signed, setup),
        cmocka_unit_test_setup(test_a_forged_set_is_refused_and_counted, setup),
        cmocka_unit_test_setup(test_a_replay_is_refused_in_the_session_and_after_a_node_restart, setup),
        cmocka_unit_test_setup(test_a_sender_restart_cannot_reuse_values, setup),
        cmocka_unit_test_setup(test_a_flipped_bit_anywhere_is_refused, setup),
        cmocka_unit_test_setup(test_truncated_lone_and_late_frames_are_layout_refusals, setup),
        cmocka_unit_test_setup(test_freshness_far_ahead_and_at_the_counter_end_is_refused, setup),
        cmocka_unit_test_setup(test_no_key_says_so_and_refuses_every_set, setup),
        cmocka_unit_test_setup(test_no_key_counts_a_signed_set_once, setup),
        cmocka_unit_test_setup(test_reply_freshness_is_reserved_ahead_and_never_reused, setup),
        cmocka_unit_test_setup(test_the_node_id_is_set_only_through_the_secured_path, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
