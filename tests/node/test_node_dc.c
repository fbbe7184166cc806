/*
 * The node's DroneCAN intake (runtime/node/node_dc.c) through node_loop_frame: extended
 * frames reassembled by the transport, decoded by the generated decoders, written into the
 * inputs with the frame's receive time; Fix2 steps the detector as the classic local
 * velocity frame does; a message that fills part of a group leaves its other signals lost,
 * not fresh; rejections counted by cause; off by default, and classic frames unchanged.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "dronecan_transport.h"
#include "landd_dronecan.h"
#include "landd_gen.h"
#include "node_loop.h"

#define OUR_ID 42u
#define GNSS_ID 10u
#define FIX2_LEN 46u     /* up to and including status, the last field a binding reads */
#define FIX2_VEL_BYTE 33u /* ned_velocity[0]: bit 264 */
#define FIX2_STATUS_BYTE 45u /* status (uint2): bits 366-367, the byte's two low bits */
#define MAX_TX_FRAMES 40u

typedef struct {
    uint64_t now;
    unsigned steps;
    unsigned sent;
} port_state_t;

static port_state_t ps;
static node_loop_t loop;
static landd_t det;
static uint8_t tid;

static int p_send(void *ctx, const node_frame_t *f)
{
    (void)f;
    ((port_state_t *)ctx)->sent++;
    return 0;
}
static uint64_t p_now(void *ctx) { return ((port_state_t *)ctx)->now; }
static void on_event(void *ctx, const node_event_t *e)
{
    if (e->kind == NODE_EV_STEP) {
        ((port_state_t *)ctx)->steps++;
    }
}
static const node_port_t port = {&ps, p_send, p_now, NULL, NULL};

static int setup(void **st)
{
    (void)st;
    memset(&ps, 0, sizeof(ps));
    ps.now = 1000000u;
    tid = 0u;
    assert_int_equal(landd_init(&det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    node_loop_init(&loop, &port, &det, on_event, &ps);
    return 0;
}

static void put_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof(u));
    for (unsigned i = 0; i < 4u; i++) {
        p[i] = (uint8_t)(u >> (8u * i));
    }
}

/* A message transfer from source, split by the transport, each frame through the loop. */
static void send_message(uint16_t type_id, uint8_t rx_type, uint8_t source, const uint8_t *payload, size_t len)
{
    dronecan_id_t id = {.priority = 16u, .type_id = type_id, .source = source};
    dronecan_frame_t frames[MAX_TX_FRAMES];
    const size_t n = dronecan_tx_message(&id, tid++, landd_dc_rx_types[rx_type].crc_seed, payload, len, frames,
                                         MAX_TX_FRAMES);
    assert_true(n > 0u);
    for (size_t i = 0; i < n; i++) {
        node_frame_t f;
        memset(&f, 0, sizeof(f));
        f.t_us = ps.now;
        f.id = frames[i].can_id;
        f.flags = NODE_FRAME_EXT;
        f.len = frames[i].len;
        memcpy(f.data, frames[i].data, f.len);
        node_loop_frame(&loop, &f);
    }
}

static void fix2(float vx, float vy, float vz, uint8_t status, size_t len)
{
    uint8_t p[FIX2_LEN] = {0};
    put_f32(&p[FIX2_VEL_BYTE], vx);
    put_f32(&p[FIX2_VEL_BYTE + 4u], vy);
    put_f32(&p[FIX2_VEL_BYTE + 8u], vz);
    p[FIX2_STATUS_BYTE] = status & 3u;
    send_message(LANDD_DC_IN_GNSS_VELOCITY_TYPE_ID, LANDD_DC_RX_UAVCAN_EQUIPMENT_GNSS_FIX2, GNSS_ID, p, len);
}

static void test_off_by_default(void **st)
{
    (void)st;
    fix2(0.5f, 0.0f, 0.0f, 3u, FIX2_LEN);
    assert_int_equal(ps.steps, 0);
    assert_int_equal(loop.dc.counters.frames, 0);
    /* the classic path counts them, as before: extended IDs no classic frame has */
    assert_true(loop.node.counters.rejected_unknown > 0u);
    assert_int_equal(landd_received_groups(&loop.node.in), 0u);
}

static void test_node_id_range(void **st)
{
    (void)st;
    assert_false(node_loop_dronecan(&loop, 128u));
    assert_false(loop.dc.on);
    assert_true(node_loop_dronecan(&loop, 0u));
    assert_false(loop.dc.on);
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    assert_true(loop.dc.on);
}

static void test_fix2_steps_with_its_receive_time(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    ps.now = 2500000u;
    fix2(1.25f, -0.5f, 0.75f, 3u, FIX2_LEN);
    assert_int_equal(ps.steps, 1);
    assert_int_equal(loop.node.last_step_us, 2500000u);
    assert_int_equal(loop.dc.counters.transfers, 1);
    assert_int_equal(loop.dc.counters.samples, 1);
    float v = 0.0f;
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_VX, &v));
    assert_true(v == 1.25f);
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_VZ, &v));
    assert_true(v == 0.75f);
    assert_true((landd_fresh_groups(&landd_spec, &loop.node.in, 2500000u) & (1u << LANDD_GROUP_LOCAL_VELOCITY)) != 0u);
    /* the classic node counters saw none of it */
    assert_int_equal(loop.node.counters.rx_frames, 0);
}

static void test_fix2_without_3d_fix_is_not_available(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    fix2(1.0f, 1.0f, 1.0f, 2u, FIX2_LEN); /* 2D fix */
    float v = 0.0f;
    assert_false(landd_input_good(&loop.node.in, LANDD_SIG_VX, &v));
    assert_int_equal(loop.dc.counters.samples, 1);
    assert_int_equal(ps.steps, 1); /* a sample of the trigger's group all the same */
}

static void test_truncated_fix2_is_counted_and_changes_nothing(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    fix2(1.0f, 0.0f, 0.0f, 3u, FIX2_STATUS_BYTE); /* ends before status */
    assert_int_equal(loop.dc.counters.transfers, 1);
    assert_int_equal(loop.dc.counters.truncated, 1);
    assert_int_equal(loop.dc.counters.samples, 0);
    assert_int_equal(ps.steps, 0);
    assert_int_equal(landd_received_groups(&loop.node.in), 0u);
}

static void test_partial_group_leaves_the_rest_lost(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    /* vehicle_status complete and good first (a classic sender, say) */
    const landd_group_info_t *g = &landd_spec.groups[LANDD_GROUP_VEHICLE_STATUS];
    float vals[LANDD_MAX_SIGNALS] = {0};
    assert_int_equal(landd_inputs_write(&loop.node.in, &landd_spec, LANDD_GROUP_VEHICLE_STATUS, 500000u, vals, g->count,
                                        NULL),
                     LANDD_OK);
    float v = 1.0f;
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_CLIMB_RATE_CONTROL, &v));
    /* then ArmingStatus, which carries armed only */
    ps.now = 3000000u;
    const uint8_t armed = 255u; /* STATUS_FULLY_ARMED */
    send_message(LANDD_DC_IN_ARMING_TYPE_ID, LANDD_DC_RX_UAVCAN_EQUIPMENT_SAFETY_ARMINGSTATUS, 1u, &armed, 1u);
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_ARMED, &v));
    assert_true(v == 1.0f);
    /* the group's stamp moved: the old climb_rate_control (0) must not ride on it. The
     * shipped binding now gives it the stock-bus profile's stand-in (const 1,
     * spec/dronecan.yaml); a binding without it would leave it lost. */
    v = 0.0f;
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_CLIMB_RATE_CONTROL, &v));
    assert_true(v == 1.0f);
    assert_int_equal(ps.steps, 0); /* not the trigger's group */
}

static void test_out_of_range_value_drops_the_sample(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    /* range_sensor.Measurement: reading_type (uint3) at bit 101, range (float16) at bit 104 */
    uint8_t p[15] = {0};
    p[12] = 1u;    /* READING_TYPE_VALID_RANGE */
    p[13] = 0x00u; /* -5.0 as float16: 0xC500, least significant byte first */
    p[14] = 0xC5u;
    send_message(LANDD_DC_IN_RANGEFINDER_TYPE_ID, LANDD_DC_RX_UAVCAN_EQUIPMENT_RANGE_SENSOR_MEASUREMENT, 5u, p,
                 sizeof(p));
    assert_int_equal(loop.dc.counters.rejected_value, 1);
    assert_int_equal(landd_received_groups(&loop.node.in), 0u);
    p[14] = 0x45u; /* +5.0 */
    send_message(LANDD_DC_IN_RANGEFINDER_TYPE_ID, LANDD_DC_RX_UAVCAN_EQUIPMENT_RANGE_SENSOR_MEASUREMENT, 5u, p,
                 sizeof(p));
    float v = 0.0f;
    assert_true(landd_input_good(&loop.node.in, LANDD_SIG_DIST_BOTTOM, &v));
    assert_true(v == 5.0f);
}

static void test_transport_rejections_are_counted(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    fix2(1.0f, 0.0f, 0.0f, 3u, FIX2_LEN);
    /* a node using our ID, and an unbound type */
    const uint8_t armed = 255u;
    send_message(LANDD_DC_IN_ARMING_TYPE_ID, LANDD_DC_RX_UAVCAN_EQUIPMENT_SAFETY_ARMINGSTATUS, OUR_ID, &armed, 1u);
    send_message(1028u, LANDD_DC_RX_UAVCAN_EQUIPMENT_SAFETY_ARMINGSTATUS, 3u, &armed, 1u);
    assert_int_equal(loop.dc.rx.rejected.own_node_id, 1);
    assert_int_equal(loop.dc.rx.rejected.unknown_type, 1);
    assert_int_equal(ps.steps, 1);
}

static void test_classic_frames_unchanged_with_dronecan_on(void **st)
{
    (void)st;
    assert_true(node_loop_dronecan(&loop, OUR_ID));
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = ps.now;
    f.id = 0x7FFu; /* an 11-bit ID of no frame */
    f.len = 8u;
    node_loop_frame(&loop, &f);
    assert_int_equal(loop.node.counters.rx_frames, 1);
    assert_int_equal(loop.node.counters.rejected_unknown, 1);
    assert_int_equal(loop.dc.counters.frames, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_off_by_default, setup),
        cmocka_unit_test_setup(test_node_id_range, setup),
        cmocka_unit_test_setup(test_fix2_steps_with_its_receive_time, setup),
        cmocka_unit_test_setup(test_fix2_without_3d_fix_is_not_available, setup),
        cmocka_unit_test_setup(test_truncated_fix2_is_counted_and_changes_nothing, setup),
        cmocka_unit_test_setup(test_partial_group_leaves_the_rest_lost, setup),
        cmocka_unit_test_setup(test_out_of_range_value_drops_the_sample, setup),
        cmocka_unit_test_setup(test_transport_rejections_are_counted, setup),
        cmocka_unit_test_setup(test_classic_frames_unchanged_with_dronecan_on, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
