/*
 * The node's end-to-end protection (docs/e2e.md), built against the variant spec of
 * tests/e2e/make_spec.py, in which vehicle_status, the other inputs with room, land_state
 * and disarm are protected and local_velocity is not. Frames go straight into
 * node_handle_frame(); the faults are injected into their bytes.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "node.h"

#if !defined(LANDD_FRAME_VEHICLE_STATUS_E2E_DATA_ID) || !defined(LANDD_FRAME_LAND_STATE_E2E_DATA_ID) || \
    !defined(LANDD_FRAME_DISARM_E2E_DATA_ID) || defined(LANDD_FRAME_LOCAL_VELOCITY_E2E_DATA_ID)
#error "build this against the E2E variant spec (make test-e2e), not gen/"
#endif

#define VS LANDD_FRAME_VEHICLE_STATUS
#define SEC(s) ((uint64_t)((s) * 1e6))

static node_t node; /* large: off the stack */
static uint64_t now;

static const landd_e2e_config_t *cfg_of(unsigned frame) { return landd_frames[frame].e2e; }

/* A vehicle_status payload (armed, in flight) with E2E counter c. */
static void vehicle_status(uint8_t data[8], uint8_t counter, float armed)
{
    const landd_frame_info_t *fi = &landd_frames[VS];
    float v[LANDD_FRAMES_MAX_VALUES] = {0};
    for (unsigned k = 0; k < fi->n_fields; k++) {
        const char *name = fi->fields[k].name;
        v[k] = (strcmp(name, "armed") == 0) ? armed
               : (strcmp(name, "takeoff_state") == 0) ? (float)LANDD_TAKEOFF_STATE_FLIGHT
               : (strcmp(name, "vehicle_type") == 0) ? (float)LANDD_VEHICLE_TYPE_ROTARY_WING
                                                      : 0.0f;
    }
    memset(data, 0, 8);
    assert_int_equal(landd_frame_pack_input(VS, v, data), LANDD_CODEC_OK);
    assert_int_equal(landd_e2e_protect(cfg_of(VS), counter, data), LANDD_E2E_OK);
}

/* One received frame as a port hands it to the node (node_frame_t). */
static bool rx_frame(node_t *n, uint32_t id, unsigned flags, const uint8_t *data, uint8_t len, uint64_t t_us)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = t_us;
    f.id = id;
    f.flags = (uint8_t)flags;
    f.len = len;
    if (data != NULL) {
        memcpy(f.data, data, (len <= sizeof(f.data)) ? len : sizeof(f.data));
    }
    return node_handle_frame(n, &f);
}

/* The spec's frame index of a frame the node sent. */
static unsigned tx_index(const node_frame_t *t)
{
    return (unsigned)landd_frame_lookup(t->id, (t->flags & NODE_FRAME_EXT) != 0u);
}

static node_rx_t send(const uint8_t *data, uint8_t len)
{
    now += 100000u;
    (void)rx_frame(&node, LANDD_FRAME_VEHICLE_STATUS_ID, 0u, data, len, now);
    return node.last_rx;
}

static node_rx_t send_vs(uint8_t counter)
{
    uint8_t d[8];
    vehicle_status(d, counter, 1.0f);
    return send(d, 8u);
}

static int setup(void **state)
{
    (void)state;
    static landd_t det; /* borrowed by the node: it outlives this function */
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    now = SEC(10.0);
    node_init(&node, &det, now);
    return 0;
}

static bool inputs_same(const landd_inputs_t *a, const landd_inputs_t *b) { return memcmp(a, b, sizeof(*a)) == 0; }

static void test_the_variant_protects_what_it_says(void **state)
{
    (void)state;
    assert_non_null(cfg_of(VS));
    assert_int_equal(cfg_of(VS)->data_id, LANDD_FRAME_VEHICLE_STATUS_E2E_DATA_ID);
    assert_int_equal(cfg_of(VS)->len, LANDD_FRAME_VEHICLE_STATUS_DLC);
    assert_null(cfg_of(LANDD_FRAME_LOCAL_VELOCITY));
    assert_null(cfg_of(LANDD_FRAME_NODE_E2E)); /* full: the counters themselves go unprotected */
    unsigned n = 0;
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        n += (cfg_of(f) != NULL) ? 1u : 0u;
    }
    assert_int_equal(n, LANDD_N_E2E_FRAMES);
}

static void test_a_sequence_is_accepted_and_reaches_the_inputs(void **state)
{
    (void)state;
    for (uint8_t c = 0; c < 20u; c++) {
        assert_int_equal(send_vs((uint8_t)(c % LANDD_E2E_COUNTER_MODULO)), NODE_RX_GOOD);
        assert_int_equal(node.in.stamp_us[LANDD_GROUP_VEHICLE_STATUS], now);
    }
    assert_int_equal(node.counters.e2e_accepted, 20u);
    assert_int_equal(node.counters.e2e_lost, 0u);
    assert_int_equal(node.in.value[LANDD_SIG_ARMED], 1.0f);
}

static void test_corruption_is_refused_and_changes_nothing(void **state)
{
    (void)state;
    assert_int_equal(send_vs(0u), NODE_RX_GOOD);
    for (unsigned bit = 0; bit < 64u; bit++) {
        uint8_t d[8];
        vehicle_status(d, 1u, 0.0f); /* says disarmed: must never get through */
        d[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        const landd_inputs_t before = node.in;
        assert_int_equal(send(d, 8u), NODE_RX_E2E_CRC);
        assert_true(inputs_same(&before, &node.in));
    }
    assert_int_equal(node.counters.rejected_e2e_crc, 64u);
    assert_int_equal(node.in.value[LANDD_SIG_ARMED], 1.0f);
    /* The sender's counter moved on past the lost frame: the next is accepted, 1 missing. */
    assert_int_equal(send_vs(2u), NODE_RX_GOOD);
    assert_int_equal(node.counters.e2e_lost, 1u);
}

static void test_a_frame_of_another_data_id_is_refused(void **state)
{
    (void)state;
    assert_int_equal(send_vs(0u), NODE_RX_GOOD);
    uint8_t d[8];
    vehicle_status(d, 1u, 0.0f);
    landd_e2e_config_t other = *cfg_of(VS);
    other.data_id = cfg_of(LANDD_FRAME_ANGULAR_RATE)->data_id; /* a sender mixed up */
    assert_int_equal(landd_e2e_protect(&other, 1u, d), LANDD_E2E_OK);
    assert_int_equal(send(d, 8u), NODE_RX_E2E_CRC);
    assert_int_equal(node.counters.rejected_e2e_crc, 1u);
}

static void test_repetition_reordering_and_replay_are_refused(void **state)
{
    (void)state;
    uint8_t seen[LANDD_E2E_COUNTER_MODULO][8];
    for (uint8_t c = 0; c < 10u; c++) {
        vehicle_status(seen[c], c, 1.0f);
        assert_int_equal(send(seen[c], 8u), NODE_RX_GOOD);
    }
    assert_int_equal(send(seen[9], 8u), NODE_RX_E2E_REPEATED);
    /* Every earlier accepted frame played again: backwards, so refused, and none of them
     * moves the receiver: the sender's next frame is still the one accepted. */
    for (unsigned c = 0; c < 9u; c++) {
        const landd_inputs_t before = node.in;
        assert_int_equal(send(seen[c], 8u), NODE_RX_E2E_SEQUENCE);
        assert_true(inputs_same(&before, &node.in));
    }
    assert_int_equal(node.counters.rejected_e2e_repeated, 1u);
    assert_int_equal(node.counters.rejected_e2e_sequence, 9u);
    /* Reordered: 11 before 10. 11 is accepted (10 missing, within max_delta 2); 10 then
     * goes backwards. */
    assert_int_equal(send_vs(11u), NODE_RX_GOOD);
    assert_int_equal(node.counters.e2e_lost, 1u);
    assert_int_equal(send_vs(10u), NODE_RX_E2E_SEQUENCE);
    assert_int_equal(send_vs(12u), NODE_RX_GOOD);
}

static void test_too_many_lost_is_refused_until_the_counter_comes_round(void **state)
{
    (void)state;
    assert_int_equal(send_vs(0u), NODE_RX_GOOD);
    const uint8_t max_delta = cfg_of(VS)->max_delta;
    unsigned refused = 0;
    /* The sender jumps max_delta + 1 ahead (that many lost) and goes on from there. */
    for (unsigned c = max_delta + 1u; c < LANDD_E2E_COUNTER_MODULO; c++) {
        assert_int_equal(send_vs((uint8_t)c), NODE_RX_E2E_SEQUENCE);
        refused++;
    }
    assert_int_equal(send_vs(0u), NODE_RX_E2E_REPEATED); /* counter 0 again: the last accepted */
    assert_int_equal(send_vs(1u), NODE_RX_GOOD);          /* back in step, on no frame's word */
    assert_int_equal(refused, LANDD_E2E_COUNTER_MODULO - max_delta - 1u);
    assert_int_equal(node.counters.rejected_e2e_sequence, refused);
}

static void test_counter_15_is_refused(void **state)
{
    (void)state;
    uint8_t d[8];
    vehicle_status(d, 0u, 1.0f);
    landd_e2e_config_t c = *cfg_of(VS);
    d[c.counter_byte] = (uint8_t)((d[c.counter_byte] & ~(0xFu << c.counter_shift)) | (0xFu << c.counter_shift));
    d[c.crc_byte] = landd_e2e_crc(&c, d); /* a well-formed CRC over a counter no sender sends */
    assert_int_equal(send(d, 8u), NODE_RX_E2E_COUNTER);
    assert_int_equal(node.counters.rejected_e2e_counter, 1u);
}

static void test_wrong_dlc_is_judged_before_e2e(void **state)
{
    (void)state;
    uint8_t d[8];
    vehicle_status(d, 0u, 1.0f);
    assert_int_equal(send(d, 7u), NODE_RX_DLC);
    assert_int_equal(node.counters.rejected_dlc, 1u);
    assert_int_equal(node.counters.rejected_e2e_crc, 0u);
    assert_int_equal(send(d, 8u), NODE_RX_GOOD); /* the first accepted: the DLC reject taught nothing */
}

static void test_unprotected_frames_need_no_e2e(void **state)
{
    (void)state;
    const unsigned lv = LANDD_FRAME_LOCAL_VELOCITY;
    const landd_frame_info_t *fi = &landd_frames[lv];
    float v[LANDD_FRAMES_MAX_VALUES] = {0};
    uint8_t d[8] = {0};
    assert_int_equal(landd_frame_pack_input(lv, v, d), LANDD_CODEC_OK);
    assert_true(rx_frame(&node, fi->id, 0u, d, fi->dlc, now));
    assert_int_equal(node.counters.e2e_accepted, 0u);
}

/* A frame failing the check is lost input: vehicle_status times out, so the node no
 * longer knows the vehicle armed and no disarm can go out. */
static void test_persistent_failure_is_lost_input(void **state)
{
    (void)state;
    node_frame_t tx[NODE_MAX_TX];
    unsigned n_tx = 0;
    const uint32_t vs_bit = 1u << LANDD_GROUP_VEHICLE_STATUS;
    assert_int_equal(send_vs(0u), NODE_RX_GOOD);
    (void)node_step(&node, now, tx, &n_tx);
    assert_int_equal(node.counters.lost_groups & vs_bit, 0u);
    assert_true(node.armed);
    const uint64_t t0 = now;
    for (uint8_t c = 1; now - t0 <= landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS].timeout_us; c++) {
        uint8_t d[8];
        vehicle_status(d, (uint8_t)(c % LANDD_E2E_COUNTER_MODULO), 1.0f);
        d[7] ^= 0x5Au;
        assert_int_equal(send(d, 8u), NODE_RX_E2E_CRC);
        (void)node_step(&node, now, tx, &n_tx);
    }
    assert_int_equal(node.counters.lost_groups & vs_bit, vs_bit);
    assert_false(node.armed);
}

/* What the node sends on protected frames passes a receiver's check, in sequence, each
 * frame OK (nothing lost, nothing repeated); the counter wraps 14 -> 0. */
static void test_outputs_are_protected_in_sequence(void **state)
{
    (void)state;
    landd_e2e_state_t rx = {0};
    node_frame_t tx[NODE_MAX_TX];
    unsigned n_tx = 0, seen = 0;
    for (unsigned i = 0; i < 40u; i++) {
        now += SEC(1.0); /* a land_state heartbeat each step */
        (void)node_step(&node, now, tx, &n_tx);
        for (unsigned k = 0; k < n_tx; k++) {
            if (tx_index(&tx[k]) != LANDD_FRAME_LAND_STATE) {
                continue;
            }
            const landd_e2e_status_t s = landd_e2e_check(cfg_of(LANDD_FRAME_LAND_STATE), &rx, tx[k].data, tx[k].len);
            assert_int_equal(s, (seen == 0u) ? LANDD_E2E_INITIAL : LANDD_E2E_OK);
            landd_e2e_update(cfg_of(LANDD_FRAME_LAND_STATE), &rx, tx[k].data, s);
            seen++;
        }
    }
    assert_int_equal(seen, 40u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_the_variant_protects_what_it_says, setup),
        cmocka_unit_test_setup(test_a_sequence_is_accepted_and_reaches_the_inputs, setup),
        cmocka_unit_test_setup(test_corruption_is_refused_and_changes_nothing, setup),
        cmocka_unit_test_setup(test_a_frame_of_another_data_id_is_refused, setup),
        cmocka_unit_test_setup(test_repetition_reordering_and_replay_are_refused, setup),
        cmocka_unit_test_setup(test_too_many_lost_is_refused_until_the_counter_comes_round, setup),
        cmocka_unit_test_setup(test_counter_15_is_refused, setup),
        cmocka_unit_test_setup(test_wrong_dlc_is_judged_before_e2e, setup),
        cmocka_unit_test_setup(test_unprotected_frames_need_no_e2e, setup),
        cmocka_unit_test_setup(test_persistent_failure_is_lost_input, setup),
        cmocka_unit_test_setup(test_outputs_are_protected_in_sequence, setup),
    };
    return cmocka_run_group_tests_name("node_e2e", tests, NULL, NULL);
}
