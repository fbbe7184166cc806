/*
 * landd's secured outputs (runtime/node/param_secure.c param_secure_sign_output, through
 * the node loop): a secured land_state is followed by its authentication frame, a secured
 * disarm carries its authentication bytes in the frame (placement in_frame); each MAC
 * verifies over CAN ID, key ID, payload and the full freshness value; each frame has its
 * own counter, reserved ahead in the secure store before a value of the block goes out, so
 * a restart (or power cut) never reuses one; without a key, or when the reserve cannot be
 * saved, the frame goes out bare (no authentication bytes, no frame) and is counted. The
 * secure store's version 2 blob (with the reserves) round-trips, and version 1 still reads.
 *
 * The shipped spec secures no output (docs/security.md: one line per frame does), so the
 * configuration here names the shipped land_state and disarm frames itself.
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

#define MAX_SENT 64
#define LS_AUTH 0x18Au
#define STEP_US 10000u

static const param_secure_out_t OUT[2] = {
    {LANDD_FRAME_LAND_STATE_ID, {LS_AUTH, 1u, 3u, 4u, 65535u}, false, LANDD_FRAME_LAND_STATE_DLC},
    {LANDD_FRAME_DISARM_ID, {0u, 1u, 1u, 4u, 255u}, true, LANDD_FRAME_DISARM_DLC},
};
static const param_secure_config_t CFG = {LANDD_PP_REQUEST_ID, LANDD_PP_REPLY_ID, {0x1A2u, 1u, 3u, 4u, 1000u},
                                          {0x1A3u, 1u, 3u, 4u, 1000u}, OUT, 2u};
static const param_secure_config_t CFG_ONE = {LANDD_PP_REQUEST_ID, LANDD_PP_REPLY_ID, {0x1A2u, 1u, 3u, 4u, 1000u},
                                              {0x1A3u, 1u, 3u, 4u, 1000u}, OUT, 1u};
static const uint8_t KEY[16] = {0x2b, 0x7e, 0x15, 0x16, 0x28, 0xae, 0xd2, 0xa6,
                                0xab, 0xf7, 0x15, 0x88, 0x09, 0xcf, 0x4f, 0x3c};

typedef struct {
    uint64_t now;
    node_frame_t sent[MAX_SENT];
    unsigned n_sent;
    uint8_t sec[PARAM_SECURE_BLOB_MAX];
    long sec_len;
    unsigned sec_saves;
    bool save_fails;
} port_state_t;

static port_state_t ps;
static node_loop_t loop;
static landd_t det;
static param_secure_t sec;

static int p_send(void *ctx, const node_frame_t *f)
{
    port_state_t *p = ctx;
    if (p->n_sent < MAX_SENT) {
        p->sent[p->n_sent++] = *f;
    }
    return 0;
}
static uint64_t p_now(void *ctx) { return ((port_state_t *)ctx)->now; }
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
    if (p->save_fails) {
        return -1;
    }
    assert_true(len <= sizeof(p->sec));
    p->sec_saves++;
    memcpy(p->sec, blob, len);
    p->sec_len = (long)len;
    return 0;
}

static const node_port_t port = {&ps, p_send, p_now, NULL, NULL};
static const param_secure_port_t sport = {&ps, s_load, s_save};

static void provision(void)
{
    param_secure_slot_t slot;
    memset(&slot, 0, sizeof(slot));
    slot.have_key = true;
    slot.key_id = 1u;
    memcpy(slot.key, KEY, 16);
    param_secure_encode(&slot, ps.sec);
    ps.sec_len = PARAM_SECURE_BLOB_LEN;
}

static bool start(const param_secure_config_t *cfg)
{
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, &port, &det, NULL, NULL);
    const bool key = param_secure_init(&sec, cfg, &sport, NULL);
    node_loop_set_secure(&loop, &sec);
    ps.n_sent = 0u;
    return key;
}

/* One step trigger frame: the node steps and sends what is due (land_state first). */
static void step(void)
{
    const unsigned f = LANDD_NODE_STEP_FRAME;
    float vals[LANDD_MAX_SIGNALS] = {0};
    node_frame_t nf;
    memset(&nf, 0, sizeof(nf));
    ps.now += STEP_US;
    nf.t_us = ps.now;
    nf.id = landd_frames[f].id;
    nf.len = landd_frames[f].dlc;
    assert_int_equal(landd_frame_pack_input(f, vals, nf.data), LANDD_CODEC_OK);
    node_loop_frame(&loop, &nf);
}

/* Steps until the node has sent n land_state frames (a period apart, or on a change). */
static void land_states(unsigned n)
{
    unsigned seen = 0u;
    for (unsigned k = 0u; (k < 10000u) && (seen < n); k++) {
        const unsigned before = ps.n_sent;
        step();
        for (unsigned i = before; i < ps.n_sent; i++) {
            seen += (ps.sent[i].id == LANDD_FRAME_LAND_STATE_ID) ? 1u : 0u;
        }
        if (ps.n_sent > MAX_SENT - 8u) {
            break;
        }
    }
    assert_int_equal(seen, n);
}

static uint32_t fv_of(const node_frame_t *auth, unsigned at, unsigned fv_bytes)
{
    uint32_t v = 0u;
    for (unsigned i = 0u; i < fv_bytes; i++) {
        v |= (uint32_t)auth->data[at + 1u + i] << (8u * i);
    }
    return v;
}

/* The authentication bytes the receiver expects for payload f (its dlc bytes) under fv. */
static void expect_auth(const param_secure_out_t *o, const node_frame_t *f, uint32_t fv, const uint8_t *got)
{
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, KEY, NULL));
    node_frame_t payload = *f, auth;
    memset(&payload.data[o->dlc], 0, NODE_FRAME_MAX_LEN - o->dlc);
    payload.len = o->dlc;
    param_secure_sign(&k, &o->lay, &payload, fv, &auth);
    assert_memory_equal(got, auth.data, auth.len);
}

static int setup(void **st)
{
    (void)st;
    memset(&ps, 0, sizeof(ps));
    provision();
    assert_true(start(&CFG));
    return 0;
}

static void test_land_state_is_followed_by_its_authentication_frame(void **st)
{
    (void)st;
    land_states(3u);
    uint32_t want = 1u;
    unsigned pairs = 0u;
    for (unsigned i = 0u; i < ps.n_sent; i++) {
        if (ps.sent[i].id != LANDD_FRAME_LAND_STATE_ID) {
            assert_int_not_equal(ps.sent[i].id, LS_AUTH);
            continue;
        }
        assert_true(i + 1u < ps.n_sent);
        const node_frame_t *a = &ps.sent[i + 1u]; /* right behind its frame */
        assert_int_equal(a->id, LS_AUTH);
        assert_int_equal(a->len, 8u);
        assert_int_equal(a->data[0], 1u);
        assert_int_equal(ps.sent[i].len, LANDD_FRAME_LAND_STATE_DLC);
        assert_int_equal(fv_of(a, 0u, 3u), want);
        expect_auth(&OUT[0], &ps.sent[i], want, a->data);
        want++;
        pairs++;
        i++; /* past the authentication frame: none stands alone */
    }
    assert_int_equal(pairs, 3u);
    assert_int_equal(sec.out_signed, 3u);
}

static void test_a_flipped_payload_bit_no_longer_matches_its_mac(void **st)
{
    (void)st;
    land_states(1u);
    unsigned i = 0u;
    while (ps.sent[i].id != LANDD_FRAME_LAND_STATE_ID) {
        i++;
    }
    node_frame_t f = ps.sent[i];
    f.data[0] ^= 0x01u;
    landd_cmac_key_t k;
    assert_true(landd_cmac_init(&k, KEY, NULL));
    node_frame_t auth;
    param_secure_sign(&k, &OUT[0].lay, &f, 1u, &auth);
    assert_memory_not_equal(&auth.data[4], &ps.sent[i + 1u].data[4], 4u);
}

static void test_the_reserve_is_saved_before_a_value_is_sent_and_a_restart_never_reuses_one(void **st)
{
    (void)st;
    assert_int_equal(ps.sec_saves, 0u);
    land_states(1u);
    /* One store write for the first block, and the blob now carries the outputs' reserves. */
    assert_int_equal(ps.sec_saves, 1u);
    assert_int_equal(ps.sec_len, (long)(PARAM_SECURE_BLOB_LEN + 1u + 8u));
    param_secure_slot_t slot;
    assert_true(param_secure_decode(ps.sec, (size_t)ps.sec_len, &slot));
    assert_int_equal(slot.n_out, 2u);
    assert_int_equal(slot.out_reserved[0], 1u + PARAM_SECURE_TX_BLOCK);
    assert_int_equal(slot.out_reserved[1], 0u);
    land_states(2u);
    assert_int_equal(ps.sec_saves, 1u); /* within the block: no more writes */
    /* Power cut: what RAM held is gone; the restart starts at the reserve. */
    assert_true(start(&CFG));
    land_states(1u);
    unsigned i = 0u;
    while (ps.sent[i].id != LS_AUTH) {
        i++;
    }
    assert_int_equal(fv_of(&ps.sent[i], 0u, 3u), 1u + PARAM_SECURE_TX_BLOCK);
    assert_int_equal(ps.sec_saves, 2u); /* the next block reserved before that value went out */
    assert_true(param_secure_decode(ps.sec, (size_t)ps.sec_len, &slot));
    assert_int_equal(slot.out_reserved[0], 1u + (2u * PARAM_SECURE_TX_BLOCK));
}

static void test_disarm_carries_its_authentication_in_the_frame_with_its_own_counter(void **st)
{
    (void)st;
    land_states(2u); /* land_state's counter moves; disarm's must not */
    node_frame_t f, auth;
    memset(&f, 0, sizeof(f));
    f.id = LANDD_FRAME_DISARM_ID;
    f.len = LANDD_FRAME_DISARM_DLC;
    f.data[0] = 1u;
    f.data[1] = 7u;
    assert_int_equal(param_secure_sign_output(&sec, &f, &auth), PARAM_SECURE_OUT_SIGNED);
    assert_int_equal(f.len, LANDD_FRAME_DISARM_DLC + 6u);
    assert_int_equal(f.data[0], 1u);
    assert_int_equal(f.data[1], 7u);
    assert_int_equal(f.data[LANDD_FRAME_DISARM_DLC], 1u);
    assert_int_equal(fv_of(&f, LANDD_FRAME_DISARM_DLC, 1u), 1u);
    expect_auth(&OUT[1], &f, 1u, &f.data[LANDD_FRAME_DISARM_DLC]);
    f.len = LANDD_FRAME_DISARM_DLC;
    assert_int_equal(param_secure_sign_output(&sec, &f, &auth), PARAM_SECURE_OUT_SIGNED);
    assert_int_equal(fv_of(&f, LANDD_FRAME_DISARM_DLC, 1u), 2u);
    /* an unsecured output passes untouched */
    node_frame_t other;
    memset(&other, 0, sizeof(other));
    other.id = LANDD_FRAME_NODE_HEALTH_ID;
    other.len = 8u;
    assert_int_equal(param_secure_sign_output(&sec, &other, &auth), PARAM_SECURE_OUT_PLAIN);
    assert_int_equal(other.len, 8u);
}

static void test_without_a_key_outputs_go_out_bare_and_are_counted(void **st)
{
    (void)st;
    ps.sec_len = 0; /* nothing provisioned */
    assert_false(start(&CFG));
    land_states(2u);
    for (unsigned i = 0u; i < ps.n_sent; i++) {
        assert_int_not_equal(ps.sent[i].id, LS_AUTH);
    }
    assert_int_equal(sec.out_unsigned[PARAM_SECURE_REFUSED_NO_KEY], 2u);
    assert_int_equal(sec.out_signed, 0u);
    node_frame_t f, auth;
    memset(&f, 0, sizeof(f));
    f.id = LANDD_FRAME_DISARM_ID;
    f.len = LANDD_FRAME_DISARM_DLC;
    assert_int_equal(param_secure_sign_output(&sec, &f, &auth), PARAM_SECURE_OUT_UNSIGNED);
    assert_int_equal(f.len, LANDD_FRAME_DISARM_DLC); /* no authentication bytes that are not one */
    assert_int_equal(ps.sec_saves, 0u);
}

static void test_a_reserve_that_cannot_be_saved_sends_nothing_signed(void **st)
{
    (void)st;
    ps.save_fails = true;
    land_states(1u);
    for (unsigned i = 0u; i < ps.n_sent; i++) {
        assert_int_not_equal(ps.sent[i].id, LS_AUTH);
    }
    assert_int_equal(sec.out_unsigned[PARAM_SECURE_REFUSED_STORE], 1u);
    ps.save_fails = false;
    land_states(1u);
    assert_int_equal(sec.out_signed, 1u);
}

static void test_blob_versions(void **st)
{
    (void)st;
    param_secure_slot_t slot, back;
    memset(&slot, 0, sizeof(slot));
    slot.have_key = true;
    slot.key_id = 3u;
    slot.rx_last = 9u;
    slot.tx_reserved = 70u;
    uint8_t blob[PARAM_SECURE_BLOB_MAX];
    assert_int_equal(param_secure_blob_len(&slot), PARAM_SECURE_BLOB_LEN);
    param_secure_encode(&slot, blob);
    assert_int_equal(blob[4], PARAM_SECURE_VERSION);
    assert_true(param_secure_decode(blob, PARAM_SECURE_BLOB_LEN, &back));
    assert_int_equal(back.n_out, 0u);
    slot.n_out = 3u;
    slot.out_reserved[0] = 65u;
    slot.out_reserved[2] = 0xFFFFFFF0u;
    const size_t len = param_secure_blob_len(&slot);
    assert_int_equal(len, PARAM_SECURE_BLOB_LEN + 1u + 12u);
    param_secure_encode(&slot, blob);
    assert_int_equal(blob[4], PARAM_SECURE_VERSION_OUT);
    assert_true(param_secure_decode(blob, len, &back));
    assert_int_equal(back.n_out, 3u);
    assert_int_equal(back.out_reserved[0], 65u);
    assert_int_equal(back.out_reserved[2], 0xFFFFFFF0u);
    assert_int_equal(back.tx_reserved, 70u);
    assert_false(param_secure_decode(blob, len - 4u, &back)); /* truncated */
    blob[PARAM_SECURE_BLOB_LEN - 4u] = 9u;                    /* a count the length does not hold */
    assert_false(param_secure_decode(blob, len, &back));
    param_secure_encode(&slot, blob);
    blob[len - 1u] ^= 1u;
    assert_false(param_secure_decode(blob, len, &back));
}

static void test_a_changed_set_of_secured_outputs_starts_every_counter_at_the_highest_reserve(void **st)
{
    (void)st;
    land_states(1u); /* land_state: reserve 65; disarm: none */
    assert_true(start(&CFG));
    assert_int_equal(sec.out_next[0], 1u + PARAM_SECURE_TX_BLOCK);
    assert_int_equal(sec.out_next[1], 1u); /* the same outputs: each its own */
    assert_true(start(&CFG_ONE));           /* the spec now secures one output */
    assert_int_equal(sec.out_next[0], 1u + PARAM_SECURE_TX_BLOCK);
    land_states(1u);                        /* reserves 129, in a blob of one */
    assert_true(start(&CFG));               /* two again: which was whose is unknown */
    assert_int_equal(sec.out_next[0], 1u + (2u * PARAM_SECURE_TX_BLOCK));
    assert_int_equal(sec.out_next[1], 1u + (2u * PARAM_SECURE_TX_BLOCK));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_land_state_is_followed_by_its_authentication_frame, setup),
        cmocka_unit_test_setup(test_a_flipped_payload_bit_no_longer_matches_its_mac, setup),
        cmocka_unit_test_setup(test_the_reserve_is_saved_before_a_value_is_sent_and_a_restart_never_reuses_one, setup),
        cmocka_unit_test_setup(test_disarm_carries_its_authentication_in_the_frame_with_its_own_counter, setup),
        cmocka_unit_test_setup(test_without_a_key_outputs_go_out_bare_and_are_counted, setup),
        cmocka_unit_test_setup(test_a_reserve_that_cannot_be_saved_sends_nothing_signed, setup),
        cmocka_unit_test_setup(test_blob_versions, setup),
        cmocka_unit_test_setup(test_a_changed_set_of_secured_outputs_starts_every_counter_at_the_highest_reserve, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
