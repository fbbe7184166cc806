/*
 * The DroneCAN transport (runtime/dronecan/dronecan_transport.c) on hostile input: every
 * rejected frame counted under its one cause, never a transfer handed out that was not
 * sent whole, and the sessions still usable afterwards. Built against gen/'s type table
 * (spec/dronecan.yaml): Fix2 (multi-frame) and ArmingStatus (one byte).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "dronecan_transport.h"
#include "landd_dronecan.h"

#define US 1000000u
#define OUR_NODE 42u
#define FIX2 1063u
#define ARMING 1100u
#define ESC_STATUS 1034u          /* a standard type the spec binds none of */
#define MAX_TEST_FRAMES 40u

static dronecan_rx_t rx;
static dronecan_transfer_t got;

static int setup(void **state)
{
    (void)state;
    assert_true(dronecan_rx_init(&rx, OUR_NODE, landd_dc_rx_types, (uint8_t)LANDD_DC_N_RX_TYPES,
                                 LANDD_DC_TRANSFER_TIMEOUT_US));
    return 0;
}

static uint16_t seed_of(uint16_t type_id)
{
    for (size_t i = 0u; i < LANDD_DC_N_RX_TYPES; i++) {
        if (landd_dc_rx_types[i].type_id == type_id) {
            return landd_dc_rx_types[i].crc_seed;
        }
    }
    fail_msg("type %u not in gen/'s table", type_id);
    return 0u;
}

static size_t split(uint16_t type_id, uint8_t source, uint8_t tid, const uint8_t *payload, size_t len,
                    dronecan_frame_t *frames)
{
    const dronecan_id_t id = {.priority = 16u, .type_id = type_id, .source = source};
    const size_t n = dronecan_tx_message(&id, tid, seed_of(type_id), payload, len, frames, MAX_TEST_FRAMES);
    assert_true(n > 0u);
    return n;
}

static dronecan_rx_result_t feed(uint64_t t, const dronecan_frame_t *f)
{
    return dronecan_rx_frame(&rx, t, f->can_id, true, f->data, f->len, &got);
}

static void pattern(uint8_t *p, size_t len, uint8_t salt)
{
    for (size_t i = 0u; i < len; i++) {
        p[i] = (uint8_t)(i * 37u + salt);
    }
}

static uint32_t total_rejected(void)
{
    const dronecan_rx_rejected_t *r = &rx.rejected;
    return r->not_extended + r->malformed + r->anonymous + r->own_node_id + r->not_for_us + r->unknown_type +
           r->no_session + r->order + r->toggle + r->timeout + r->oversize + r->crc;
}

/* Feeds frames in order; returns how many transfers came out (the last in got). */
static unsigned feed_all(uint64_t t, const dronecan_frame_t *frames, size_t n)
{
    unsigned done = 0u;
    for (size_t i = 0u; i < n; i++) {
        if (feed(t + i, &frames[i]) == DRONECAN_RX_TRANSFER) {
            done++;
        }
    }
    return done;
}

static void test_id_layout(void **state)
{
    (void)state;
    const dronecan_id_t msg = {.priority = 16u, .type_id = FIX2, .source = 10u};
    assert_int_equal(dronecan_id_build(&msg), (16u << 24) | (FIX2 << 8) | 10u);
    const dronecan_id_t srv = {.priority = 30u, .type_id = 11u, .service = true, .request = true, .source = 5u,
                               .destination = 99u};
    const uint32_t v = dronecan_id_build(&srv);
    assert_int_equal(v, (30u << 24) | (11u << 16) | 0x8000u | (99u << 8) | 0x80u | 5u);
    dronecan_id_t back;
    dronecan_id_parse(v, &back);
    assert_true(back.service && back.request);
    assert_int_equal(back.type_id, 11u);
    assert_int_equal(back.destination, 99u);
    assert_int_equal(back.source, 5u);
    assert_int_equal(back.priority, 30u);
    assert_int_equal(dronecan_tail(true, false, true, 33u), 0x80u | 0x20u | 1u);
}

static void test_crc_check_value(void **state)
{
    (void)state;
    /* CRC-16-CCITT-FALSE's check value */
    assert_int_equal(dronecan_crc16(0xFFFFu, (const uint8_t *)"123456789", 9u), 0x29B1u);
}

static void test_single_frame(void **state)
{
    (void)state;
    const uint8_t armed = 255u;
    dronecan_frame_t f[1];
    assert_int_equal(split(ARMING, 7u, 3u, &armed, 1u, f), 1u);
    assert_int_equal(f[0].len, 2u);
    assert_int_equal(f[0].data[1], 0xC0u | 3u);
    assert_int_equal(feed(1u, &f[0]), DRONECAN_RX_TRANSFER);
    assert_int_equal(got.len, 1u);
    assert_int_equal(got.payload[0], 255u);
    assert_int_equal(got.id.source, 7u);
    assert_int_equal(got.transfer_id, 3u);
    assert_int_equal(got.id.type_id, ARMING);
    assert_int_equal(total_rejected(), 0u);
}

static void test_multi_frame(void **state)
{
    (void)state;
    uint8_t p[100];
    pattern(p, sizeof p, 1u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 0u, p, sizeof p, f);
    assert_int_equal(n, dronecan_frames_for(sizeof p));
    assert_int_equal(n, (sizeof p + 2u + 6u) / 7u);
    assert_int_equal(feed_all(10u, f, n), 1u);
    assert_int_equal(got.len, sizeof p);
    assert_memory_equal(got.payload, p, sizeof p);
    assert_int_equal(total_rejected(), 0u);
}

static void test_bad_crc(void **state)
{
    (void)state;
    uint8_t p[40];
    pattern(p, sizeof p, 2u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 5u, p, sizeof p, f);
    f[2].data[3] ^= 0x10u;
    assert_int_equal(feed_all(10u, f, n), 0u);
    assert_int_equal(rx.rejected.crc, 1u);
    assert_int_equal(total_rejected(), 1u);
    /* the session is clean: the next transfer comes through */
    pattern(p, sizeof p, 3u);
    const size_t m = split(FIX2, 9u, 6u, p, sizeof p, f);
    assert_int_equal(feed_all(100u, f, m), 1u);
    assert_memory_equal(got.payload, p, sizeof p);
}

static void test_crc_seeded_with_the_signature(void **state)
{
    (void)state;
    /* the right bytes under another type's seed fail the CRC */
    uint8_t p[30];
    pattern(p, sizeof p, 4u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const dronecan_id_t id = {.priority = 16u, .type_id = FIX2, .source = 9u};
    const size_t n = dronecan_tx_message(&id, 0u, seed_of(ARMING), p, sizeof p, f, MAX_TEST_FRAMES);
    assert_int_equal(feed_all(10u, f, n), 0u);
    assert_int_equal(rx.rejected.crc, 1u);
}

static void test_toggle_error(void **state)
{
    (void)state;
    uint8_t p[40];
    pattern(p, sizeof p, 5u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 1u, p, sizeof p, f);
    f[1].data[f[1].len - 1u] ^= DRONECAN_TAIL_TOGGLE;
    assert_int_equal(feed_all(10u, f, n), 0u);
    assert_int_equal(rx.rejected.toggle, 1u);
    /* the frames after it belong to a dropped transfer */
    assert_int_equal(rx.rejected.order, n - 2u);
    assert_int_equal(total_rejected(), n - 1u);
}

static void test_start_with_toggle_set(void **state)
{
    (void)state;
    const uint8_t armed = 0u;
    dronecan_frame_t f[1];
    (void)split(ARMING, 7u, 3u, &armed, 1u, f);
    f[0].data[1] |= DRONECAN_TAIL_TOGGLE;
    assert_int_equal(feed(1u, &f[0]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.toggle, 1u);
}

static void test_out_of_order(void **state)
{
    (void)state;
    uint8_t p[60];
    pattern(p, sizeof p, 6u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 2u, p, sizeof p, f);
    assert_true(n >= 4u);
    /* a continuation before its start */
    assert_int_equal(feed(1u, &f[1]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.order, 1u);
    /* then two frames swapped: the first out of place breaks the toggle, the rest are orphans */
    dronecan_frame_t swapped[MAX_TEST_FRAMES];
    memcpy(swapped, f, n * sizeof f[0]);
    swapped[1] = f[2];
    swapped[2] = f[1];
    assert_int_equal(feed_all(10u, swapped, n), 0u);
    assert_int_equal(rx.rejected.toggle, 1u);
    assert_int_equal(rx.rejected.order, 1u + (n - 2u));
    /* a frame of another transfer ID within a transfer */
    assert_int_equal(feed(100u, &f[0]), DRONECAN_RX_NONE);
    dronecan_frame_t other = f[1];
    other.data[other.len - 1u] = (uint8_t)((other.data[other.len - 1u] & ~DRONECAN_TAIL_TID) | 9u);
    assert_int_equal(feed(101u, &other), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.order, 2u + (n - 2u));
    /* the transfer in progress is still whole when the rest comes */
    for (size_t i = 1u; i + 1u < n; i++) {
        assert_int_equal(feed(102u + i, &f[i]), DRONECAN_RX_NONE);
    }
    assert_int_equal(feed(200u, &f[n - 1u]), DRONECAN_RX_TRANSFER);
    assert_memory_equal(got.payload, p, sizeof p);
}

static void test_restart_cuts_a_transfer_short(void **state)
{
    (void)state;
    uint8_t p[40];
    pattern(p, sizeof p, 7u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 4u, p, sizeof p, f);
    assert_int_equal(feed(1u, &f[0]), DRONECAN_RX_NONE);
    assert_int_equal(feed(2u, &f[1]), DRONECAN_RX_NONE);
    const size_t m = split(FIX2, 9u, 5u, p, sizeof p, f);
    assert_int_equal(feed_all(10u, f, m), 1u);
    assert_int_equal(got.transfer_id, 5u);
    assert_int_equal(rx.rejected.order, 1u);
    (void)n;
}

static void test_transfer_id_wraps(void **state)
{
    (void)state;
    uint8_t p[20];
    dronecan_frame_t f[MAX_TEST_FRAMES];
    unsigned done = 0u;
    for (unsigned k = 0u; k < 70u; k++) {
        pattern(p, sizeof p, (uint8_t)k);
        const size_t n = split(FIX2, 9u, (uint8_t)(30u + k), p, sizeof p, f);
        done += feed_all(1000u * k, f, n);
        assert_int_equal(got.transfer_id, (30u + k) % 32u);
        assert_memory_equal(got.payload, p, sizeof p);
    }
    assert_int_equal(done, 70u);
    assert_int_equal(total_rejected(), 0u);
}

static void test_interleaved_sources(void **state)
{
    (void)state;
    enum { SOURCES = 4 };
    uint8_t p[SOURCES][50];
    dronecan_frame_t f[SOURCES][MAX_TEST_FRAMES];
    size_t n = 0u;
    for (unsigned s = 0u; s < SOURCES; s++) {
        pattern(p[s], sizeof p[s], (uint8_t)(s * 11u));
        n = split(FIX2, (uint8_t)(10u + s), (uint8_t)s, p[s], sizeof p[s], f[s]);
    }
    unsigned done[SOURCES] = {0};
    for (size_t i = 0u; i < n; i++) {
        for (unsigned s = 0u; s < SOURCES; s++) {
            if (feed(i * 10u + s, &f[s][i]) == DRONECAN_RX_TRANSFER) {
                const unsigned from = got.id.source - 10u;
                assert_true(from < SOURCES);
                assert_memory_equal(got.payload, p[from], sizeof p[from]);
                done[from]++;
            }
        }
    }
    for (unsigned s = 0u; s < SOURCES; s++) {
        assert_int_equal(done[s], 1u);
    }
    assert_int_equal(total_rejected(), 0u);
}

static void test_interleaved_types(void **state)
{
    (void)state;
    uint8_t p[30];
    pattern(p, sizeof p, 8u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 1u, p, sizeof p, f);
    const uint8_t armed = 255u;
    dronecan_frame_t a[1];
    (void)split(ARMING, 9u, 1u, &armed, 1u, a);
    for (size_t i = 0u; i < n; i++) {
        const dronecan_rx_result_t r = feed(i * 2u, &f[i]);
        assert_int_equal(r, i + 1u == n ? DRONECAN_RX_TRANSFER : DRONECAN_RX_NONE);
        if (i == 1u) {
            assert_int_equal(feed(i * 2u + 1u, &a[0]), DRONECAN_RX_TRANSFER);
            assert_int_equal(got.id.type_id, ARMING);
        }
    }
    assert_memory_equal(got.payload, p, sizeof p);
}

static void test_oversize(void **state)
{
    (void)state;
    /* more than Fix2's DSDL maximum: refused at the frame that passes it */
    static uint8_t p[LANDD_DC_RX_PAYLOAD_MAX + 20u];
    pattern(p, sizeof p, 9u);
    dronecan_frame_t f[MAX_TEST_FRAMES + 10u];
    const dronecan_id_t id = {.priority = 16u, .type_id = FIX2, .source = 9u};
    const size_t n = dronecan_tx_message(&id, 0u, seed_of(FIX2), p, sizeof p, f, MAX_TEST_FRAMES + 10u);
    assert_true(n > 0u);
    assert_int_equal(feed_all(1u, f, n), 0u);
    assert_int_equal(rx.rejected.oversize, 1u);
    assert_true(rx.rejected.order > 0u);  /* the frames after it: their transfer is gone */
    /* a multi-frame ArmingStatus (1 byte at most) and a single frame of 2 bytes */
    uint8_t q[10] = {0};
    dronecan_frame_t g[MAX_TEST_FRAMES];
    const size_t m = split(ARMING, 9u, 1u, q, sizeof q, g);
    (void)feed_all(100u, g, m);
    assert_int_equal(rx.rejected.oversize, 2u);
    (void)split(ARMING, 9u, 2u, q, 2u, g);
    assert_int_equal(feed(200u, &g[0]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.oversize, 3u);
}

static void test_anonymous_and_own_id(void **state)
{
    (void)state;
    const uint8_t data[2] = {255u, 0xC0u};
    const uint32_t anon = (16u << 24) | (0x1234u << 10) | ((ARMING & 3u) << 8) | 0u;
    assert_int_equal(dronecan_rx_frame(&rx, 1u, anon, true, data, 2u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.anonymous, 1u);
    const dronecan_id_t twin = {.priority = 16u, .type_id = ARMING, .source = OUR_NODE};
    assert_int_equal(dronecan_rx_frame(&rx, 2u, dronecan_id_build(&twin), true, data, 2u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.own_node_id, 1u);
    assert_int_equal(total_rejected(), 2u);
}

static void test_services(void **state)
{
    (void)state;
    const uint8_t data[2] = {0u, 0xC0u};
    const dronecan_id_t other = {.priority = 30u, .type_id = 1u, .service = true, .request = true, .source = 5u,
                                 .destination = 99u};
    assert_int_equal(dronecan_rx_frame(&rx, 1u, dronecan_id_build(&other), true, data, 2u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.not_for_us, 1u);
    const dronecan_id_t ours = {.priority = 30u, .type_id = 1u, .service = true, .request = true, .source = 5u,
                                .destination = OUR_NODE};
    assert_int_equal(dronecan_rx_frame(&rx, 2u, dronecan_id_build(&ours), true, data, 2u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.unknown_type, 1u);
    assert_int_equal(total_rejected(), 2u);
}

/* With a service table: a request of a listed type for this node is reassembled (its own
 * CRC seed, its own sessions); other services, responses and other nodes' are not. */
static void test_service_table(void **state)
{
    (void)state;
    static const landd_dc_type_t services[1] = {{11u, 0x1234u, 30u}};
    assert_true(dronecan_rx_services(&rx, services, 1u));
    uint8_t p[20];
    pattern(p, sizeof p, 3u);
    const dronecan_id_t req = {.priority = 30u, .type_id = 11u, .service = true, .request = true, .source = 5u,
                               .destination = OUR_NODE};
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = dronecan_tx_message(&req, 7u, 0x1234u, p, sizeof p, f, MAX_TEST_FRAMES);
    assert_int_equal(n, 4u);
    for (size_t i = 0; i + 1u < n; i++) {
        assert_int_equal(feed(1u, &f[i]), DRONECAN_RX_NONE);
    }
    assert_int_equal(feed(1u, &f[n - 1u]), DRONECAN_RX_TRANSFER);
    assert_true(got.id.service && got.id.request);
    assert_int_equal(got.id.type_id, 11u);
    assert_int_equal(got.id.source, 5u);
    assert_int_equal(got.transfer_id, 7u);
    assert_int_equal(got.len, sizeof p);
    assert_memory_equal(got.payload, p, sizeof p);
    /* the CRC is the service's: seeded otherwise, the transfer fails */
    const size_t m = dronecan_tx_message(&req, 8u, 0x4321u, p, sizeof p, f, MAX_TEST_FRAMES);
    for (size_t i = 0; i < m; i++) {
        (void)feed(2u, &f[i]);
    }
    assert_int_equal(rx.rejected.crc, 1u);
    /* longer than the table allows */
    uint8_t big[40] = {0};
    const size_t b = dronecan_tx_message(&req, 9u, 0x1234u, big, sizeof big, f, MAX_TEST_FRAMES);
    for (size_t i = 0; i < b; i++) {
        (void)feed(3u, &f[i]);
    }
    assert_int_equal(rx.rejected.oversize, 1u);
    /* a response of that type, and a request of another: unknown_type */
    dronecan_id_t resp = req;
    resp.request = false;
    assert_int_equal(dronecan_tx_message(&resp, 0u, 0x1234u, p, 3u, f, MAX_TEST_FRAMES), 1u);
    assert_int_equal(feed(4u, &f[0]), DRONECAN_RX_REJECTED);
    dronecan_id_t other = req;
    other.type_id = 1u;
    assert_int_equal(dronecan_tx_message(&other, 0u, 0u, p, 0u, f, MAX_TEST_FRAMES), 1u);
    assert_int_equal(feed(5u, &f[0]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.unknown_type, 2u);
    /* a service transfer needs a destination */
    dronecan_id_t nowhere = req;
    nowhere.destination = 0u;
    assert_int_equal(dronecan_tx_message(&nowhere, 0u, 0u, p, 3u, f, MAX_TEST_FRAMES), 0u);
}

static void test_unknown_type_and_malformed(void **state)
{
    (void)state;
    const uint8_t data[3] = {1u, 2u, 0xC0u};
    const dronecan_id_t id = {.priority = 16u, .type_id = ESC_STATUS, .source = 5u};
    assert_int_equal(dronecan_rx_frame(&rx, 1u, dronecan_id_build(&id), true, data, 3u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.unknown_type, 1u);
    const dronecan_id_t arm = {.priority = 16u, .type_id = ARMING, .source = 5u};
    assert_int_equal(dronecan_rx_frame(&rx, 2u, dronecan_id_build(&arm), false, data, 3u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.not_extended, 1u);
    assert_int_equal(dronecan_rx_frame(&rx, 3u, dronecan_id_build(&arm), true, data, 0u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(dronecan_rx_frame(&rx, 3u, dronecan_id_build(&arm), true, data, 9u, &got), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.malformed, 2u);
    /* a start frame that is not full */
    const uint8_t short_start[4] = {1u, 2u, 3u, 0x80u};
    const dronecan_id_t fix = {.priority = 16u, .type_id = FIX2, .source = 5u};
    assert_int_equal(dronecan_rx_frame(&rx, 4u, dronecan_id_build(&fix), true, short_start, 4u, &got),
                     DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.malformed, 3u);
    assert_int_equal(total_rejected(), 5u);
}

static void test_transfer_id_timeout(void **state)
{
    (void)state;
    uint8_t p[30];
    pattern(p, sizeof p, 10u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    const size_t n = split(FIX2, 9u, 3u, p, sizeof p, f);
    assert_int_equal(feed(1u, &f[0]), DRONECAN_RX_NONE);
    const uint64_t late = 1u + LANDD_DC_TRANSFER_TIMEOUT_US + 1u;
    assert_int_equal(feed(late, &f[1]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.timeout, 1u);
    /* a repeat after the timeout with the same transfer ID is a new transfer */
    assert_int_equal(feed_all(late + 10u, f, n), 1u);
    assert_memory_equal(got.payload, p, sizeof p);
}

static void test_session_pool(void **state)
{
    (void)state;
    uint8_t p[30];
    pattern(p, sizeof p, 11u);
    dronecan_frame_t f[MAX_TEST_FRAMES];
    for (unsigned s = 0u; s < LANDD_DC_RX_SESSIONS; s++) {
        (void)split(FIX2, (uint8_t)(60u + s), 0u, p, sizeof p, f);
        assert_int_equal(feed(1u, &f[0]), DRONECAN_RX_NONE);
    }
    const size_t n = split(FIX2, 100u, 0u, p, sizeof p, f);
    assert_int_equal(feed(2u, &f[0]), DRONECAN_RX_REJECTED);
    assert_int_equal(rx.rejected.no_session, 1u);
    /* once the others are stale, the newcomer takes one */
    assert_int_equal(feed_all(3u + LANDD_DC_TRANSFER_TIMEOUT_US, f, n), 1u);
    assert_int_equal(got.id.source, 100u);
    assert_int_equal(total_rejected(), 1u);
}

static void test_idle_sessions_are_reused(void **state)
{
    (void)state;
    /* many more sources than sessions, one after the other: each transfer whole */
    uint8_t p[30];
    dronecan_frame_t f[MAX_TEST_FRAMES];
    for (unsigned s = 0u; s < 4u * LANDD_DC_RX_SESSIONS; s++) {
        pattern(p, sizeof p, (uint8_t)s);
        const size_t n = split(FIX2, (uint8_t)(1u + s), 0u, p, sizeof p, f);
        assert_int_equal(feed_all(10u * s, f, n), 1u);
        assert_memory_equal(got.payload, p, sizeof p);
    }
    assert_int_equal(total_rejected(), 0u);
}

static void test_tx_limits(void **state)
{
    (void)state;
    uint8_t p[100] = {0};
    dronecan_frame_t f[3];
    const dronecan_id_t id = {.priority = 16u, .type_id = FIX2, .source = 9u};
    assert_int_equal(dronecan_tx_message(&id, 0u, 0u, p, sizeof p, f, 3u), 0u);
    assert_int_equal(dronecan_tx_message(&id, 0u, 0u, p, 7u, f, 3u), 1u);
    assert_int_equal(dronecan_tx_message(&id, 0u, 0u, p, 8u, f, 3u), 2u);
    assert_int_equal(f[0].len, 8u);
    assert_int_equal(f[1].len, 4u);   /* 8 bytes + 2 CRC = 10: 7 then 3, and the tails */
    const dronecan_id_t anon = {.priority = 16u, .type_id = FIX2, .source = 0u};
    assert_int_equal(dronecan_tx_message(&anon, 0u, 0u, p, 1u, f, 3u), 0u);
    assert_int_equal(LANDD_DC_TX_FRAMES_MAX, dronecan_frames_for(LANDD_DC_TX_PAYLOAD_MAX));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_id_layout),
        cmocka_unit_test_setup(test_service_table, setup),
        cmocka_unit_test(test_crc_check_value),
        cmocka_unit_test_setup(test_single_frame, setup),
        cmocka_unit_test_setup(test_multi_frame, setup),
        cmocka_unit_test_setup(test_bad_crc, setup),
        cmocka_unit_test_setup(test_crc_seeded_with_the_signature, setup),
        cmocka_unit_test_setup(test_toggle_error, setup),
        cmocka_unit_test_setup(test_start_with_toggle_set, setup),
        cmocka_unit_test_setup(test_out_of_order, setup),
        cmocka_unit_test_setup(test_restart_cuts_a_transfer_short, setup),
        cmocka_unit_test_setup(test_transfer_id_wraps, setup),
        cmocka_unit_test_setup(test_interleaved_sources, setup),
        cmocka_unit_test_setup(test_interleaved_types, setup),
        cmocka_unit_test_setup(test_oversize, setup),
        cmocka_unit_test_setup(test_anonymous_and_own_id, setup),
        cmocka_unit_test_setup(test_services, setup),
        cmocka_unit_test_setup(test_unknown_type_and_malformed, setup),
        cmocka_unit_test_setup(test_transfer_id_timeout, setup),
        cmocka_unit_test_setup(test_session_pool, setup),
        cmocka_unit_test_setup(test_idle_sessions_are_reused, setup),
        cmocka_unit_test(test_tx_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
