/*
 * The node without a bus: scripted CAN frames (packed with the generated codecs) go into
 * node_handle_frame(), steps come from the trigger frame as on the real node, and what
 * node_step() would send is tallied. Covers the frame classification, the output
 * schedule and the node's own disarm checks (restarts while armed, COM_DISARM_LAND -1,
 * landing interrupted).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "node.h"
#include "scenario.h"

#define TICK_US 10000u /* every input frame at 100 Hz, local velocity last (the trigger) */
#define SEC(s) ((uint64_t)((s) * 1e6))

typedef struct {
    node_t n;
    landd_t det; /* the node's detector: it is borrowed, not copied */
    uint64_t now;
    float v[LANDD_N_SIGNALS];
    uint32_t silent; /* frames (bit = frame index) not sent */
    node_frame_t tx[NODE_MAX_TX];
    unsigned n_tx;
    /* tallies over the run */
    unsigned sent[LANDD_N_FRAMES];
    unsigned disarms;
    uint64_t disarm_at;
    uint64_t landed_at; /* latest rising edge of landed */
    unsigned fail_next_disarm; /* make the "bus" refuse this many disarm frames */
} rig_t;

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

static rig_t rig; /* node_t is large: keep it off the stack */

static void set(rig_t *r, const char *name, float v)
{
    const int i = landd_find_signal(&landd_spec, name);
    assert_true(i >= 0);
    r->v[i] = v;
}

static void hover(rig_t *r)
{
    for (size_t i = 0; i < scen_n_hover_values; i++) {
        set(r, scen_hover_values[i].name, scen_hover_values[i].v);
    }
}

static void touchdown(rig_t *r)
{
    hover(r);
    set(r, "thrust", 0.05f);
    set(r, "vz_setpoint", 0.5f);
}

static void rig_init_params(rig_t *r, const char *param, float value)
{
    memset(r, 0, sizeof(*r));
    landd_t *det = &r->det;
    assert_int_equal(landd_init(det, &landd_spec, landd_find_vehicle(&landd_spec, "mc")), LANDD_OK);
    if (param != NULL) {
        const int id = landd_find_param(&landd_spec, param);
        assert_true(id >= 0);
        assert_int_equal(landd_set_param(det, (unsigned)id, value, NULL), LANDD_OK);
    }
    r->now = SEC(100.0);
    node_init(&r->n, det, r->now);
    hover(r);
}

static void rig_init(rig_t *r) { rig_init_params(r, NULL, 0.0f); }

static void tally(rig_t *r, uint32_t before)
{
    for (unsigned i = 0; i < r->n_tx; i++) {
        const unsigned f = tx_index(&r->tx[i]);
        if ((f == LANDD_FRAME_DISARM) && (r->fail_next_disarm > 0u)) {
            r->fail_next_disarm--;
            node_tx_failed(&r->n, &r->tx[i]);
            continue;
        }
        r->sent[f]++;
        assert_int_equal(r->tx[i].id, landd_frames[f].id);
        assert_int_equal(r->tx[i].len, landd_frames[f].dlc);
        if (f == LANDD_FRAME_DISARM) {
            r->disarms++;
            r->disarm_at = r->now;
        }
    }
    if (((r->n.out.states & ~before) & LANDD_STATE_LANDED) != 0u) {
        r->landed_at = r->now;
    }
}

static void rig_step(rig_t *r)
{
    const uint32_t before = r->n.out.states;
    node_step(&r->n, r->now, r->tx, &r->n_tx);
    tally(r, before);
}

/* Packs the current values of one input frame's group and hands the frame to the node. */
static bool feed(rig_t *r, unsigned f)
{
    const landd_frame_info_t *fi = &landd_frames[f];
    uint8_t data[8] = {0};
    const unsigned first = landd_spec.groups[fi->group].first;
    assert_int_equal(landd_frame_pack_input(f, &r->v[first], data), LANDD_CODEC_OK);
    return rx_frame(&r->n, fi->id, fi->extended ? NODE_FRAME_EXT : 0u, data, fi->dlc, r->now);
}

/* A frame of an optional input group (spec/inputs.yaml): not sent by these flights, as by a
 * vehicle without that sensor. */
static bool optional_frame(unsigned f)
{
    return (landd_frames[f].group >= 0) && ((LANDD_OPTIONAL_GROUPS & (1u << landd_frames[f].group)) != 0u);
}

/* One 10 ms tick: every input frame, the trigger last; no trigger -> the backup step. */
static void tick(rig_t *r)
{
    r->now += TICK_US;
    bool stepped = false;
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        if ((landd_frames[f].direction == LANDD_DIR_IN) && (f != LANDD_NODE_STEP_FRAME) &&
            ((r->silent & (1u << f)) == 0u) && !optional_frame(f)) {
            assert_false(feed(r, f));
        }
    }
    if ((r->silent & (1u << LANDD_NODE_STEP_FRAME)) == 0u) {
        assert_true(feed(r, LANDD_NODE_STEP_FRAME));
        rig_step(r);
        stepped = true;
    }
    if (!stepped && (!r->n.stepped || ((r->now - r->n.last_step_us) >= LANDD_NODE_BACKUP_STEP_US))) {
        rig_step(r);
    }
}

static void run(rig_t *r, double s)
{
    const uint64_t end = r->now + SEC(s);
    while (r->now < end) {
        tick(r);
    }
}

static bool has(const rig_t *r, uint32_t state) { return (r->n.out.states & state) != 0u; }

/* Ticks until the state equals want; returns the seconds taken or -1 after max_s. */
static double until(rig_t *r, uint32_t state, bool want, double max_s)
{
    const uint64_t start = r->now;
    while ((r->now - start) <= SEC(max_s)) {
        tick(r);
        if (has(r, state) == want) {
            return (double)(r->now - start) / 1e6;
        }
    }
    return -1.0;
}

/* A flight long enough for the node to count it as one (NODE_SETTLE_US), then a landing. */
static void fly_and_land(rig_t *r)
{
    run(r, (double)NODE_SETTLE_US / 1e6 + 2.0);
    assert_false(has(r, LANDD_STATE_LANDED));
    touchdown(r);
    assert_true(until(r, LANDD_STATE_LANDED, true, 3.0) > 0.0);
}

/* ---- disarm and its checks -------------------------------------------------------- */

static void test_flight_then_landing_sends_one_disarm_after_com_disarm_land(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    set(r, "armed", 0.0f); /* on the ground, disarmed */
    touchdown(r);
    set(r, "armed", 0.0f);
    run(r, 1.0);
    assert_true(has(r, LANDD_STATE_LANDED));
    set(r, "armed", 1.0f); /* armed, then take-off */
    run(r, 0.5);
    hover(r);
    fly_and_land(r);
    assert_true(until(r, LANDD_STATE_DISARM_REQUEST, true, 5.0) > 0.0);
    assert_int_equal(r->disarms, 1);
    assert_true((r->disarm_at - r->landed_at) >= SEC(2.0));
    assert_true((r->disarm_at - r->landed_at) < SEC(2.0) + 2 * TICK_US);
    assert_int_equal(r->n.disarms_sent, 1);
    assert_int_equal(r->n.disarms_blocked, 0);
    run(r, 10.0); /* the request holds: no second frame */
    assert_int_equal(r->disarms, 1);
}

static void test_disarm_frame_payload(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    node_frame_t disarm;
    bool found = false;
    for (int i = 0; (i < 400) && !found; i++) {
        r->now += TICK_US;
        for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
            if ((landd_frames[f].direction == LANDD_DIR_IN) && !optional_frame(f)) {
                (void)feed(r, f);
            }
        }
        node_step(&r->n, r->now, r->tx, &r->n_tx);
        for (unsigned k = 0; k < r->n_tx; k++) {
            if (tx_index(&r->tx[k]) == LANDD_FRAME_DISARM) {
                disarm = r->tx[k];
                found = true;
            }
        }
    }
    assert_true(found);
    assert_int_equal(disarm.id, LANDD_FRAME_DISARM_ID);
    assert_int_equal(disarm.len, LANDD_FRAME_DISARM_DLC);
    assert_int_equal(disarm.data[0], 1); /* reason: landed */
    assert_int_equal(disarm.data[1], 0); /* the first disarm frame's counter */
}

static void test_restart_while_armed_in_air_waits_for_a_full_landing(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r); /* the node starts with the vehicle armed and hovering */
    run(r, (double)NODE_SETTLE_US / 1e6 + 2.0);
    assert_int_equal(r->disarms, 0);
    touchdown(r);
    assert_true(until(r, LANDD_STATE_LANDED, true, 3.0) > 0.0);
    run(r, 1.9);
    assert_int_equal(r->disarms, 0);
    run(r, 0.2);
    assert_int_equal(r->disarms, 1);
    assert_true((r->disarm_at - r->landed_at) >= SEC(2.0));
}

/* Restarted in the air shortly before landing: too little seen to call it a flight. The
 * core asks for the disarm; the node holds it back (the safe side: the pilot disarms). */
static void test_restart_in_air_just_before_landing_holds_the_disarm(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    run(r, 3.0);
    touchdown(r);
    assert_true(until(r, LANDD_STATE_LANDED, true, 3.0) > 0.0);
    run(r, 10.0);
    assert_true(has(r, LANDD_STATE_DISARM_REQUEST));
    assert_int_equal(r->disarms, 0);
    assert_int_equal(r->n.disarms_blocked, 1);
    assert_string_equal(r->n.blocked_by, "no take-off seen");
}

static void test_restart_while_armed_on_ground_never_disarms(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    touchdown(r); /* armed, idle thrust, on the ground */
    run(r, 30.0);
    assert_true(has(r, LANDD_STATE_LANDED));
    assert_int_equal(r->disarms, 0);
    assert_false(r->n.takeoff_seen);
}

/* On a real bus the groups arrive one after the other: here thrust is missing for the
 * first 0.3 s, so the detector's landed drops while armed -- which the core takes for a
 * take-off (its disarm_request rises later). The node does not: landed went false only
 * because an input was missing, so its own check holds the disarm back. */
static void test_restart_on_ground_with_inputs_arriving_late_never_disarms(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    touchdown(r);
    r->silent = 1u << LANDD_FRAME_THRUST_STATUS;
    run(r, 0.3);
    assert_false(has(r, LANDD_STATE_LANDED));
    r->silent = 0u;
    run(r, 30.0);
    assert_true(has(r, LANDD_STATE_LANDED));
    assert_true(has(r, LANDD_STATE_DISARM_REQUEST)); /* the core alone would have disarmed */
    assert_int_equal(r->disarms, 0);
    assert_int_equal(r->n.disarms_blocked, 1);
    assert_false(r->n.takeoff_seen);
}

/* A node restarted on the ground whose first trigger frame finds every group in (the case
 * CI once met on vcan): like PX4 at boot it keeps its initial states, landed, with no
 * landing sequence and no blip through not-landed -- and still never disarms, having seen
 * no take-off. The detector alone, stepped once on the same inputs, agrees. */
static void test_first_step_with_every_group_in_keeps_the_initial_landed(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    touchdown(r);
    landd_t alone = *r->n.det; /* the configured detector, before any step */
    tick(r);                   /* every group, the trigger last: the node's first step */
    landd_output_t out;
    assert_int_equal(landd_step(&alone, r->now, &r->n.in, &out), LANDD_OK);
    assert_int_equal(out.states, r->n.out.states);
    assert_true(has(r, LANDD_STATE_LANDED));
    const unsigned transitions = r->n.transitions;
    run(r, 30.0);
    assert_int_equal(r->n.transitions, transitions); /* landed throughout */
    assert_int_equal(r->disarms, 0);
    assert_false(r->n.takeoff_seen);
}

static void test_com_disarm_land_minus_one_never_disarms(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init_params(r, "COM_DISARM_LAND", -1.0f);
    fly_and_land(r);
    run(r, 60.0);
    assert_true(has(r, LANDD_STATE_LANDED));
    assert_false(has(r, LANDD_STATE_DISARM_REQUEST));
    assert_int_equal(r->disarms, 0);
}

static void test_com_disarm_land_zero_never_disarms(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init_params(r, "COM_DISARM_LAND", 0.0f);
    fly_and_land(r);
    run(r, 30.0);
    assert_int_equal(r->disarms, 0);
}

static void test_landed_lost_before_disarm_restarts_the_wait(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    run(r, 1.5);
    set(r, "thrust", 0.6f); /* a bounce */
    tick(r);
    assert_false(has(r, LANDD_STATE_LANDED));
    run(r, 0.5);
    assert_int_equal(r->disarms, 0);
    touchdown(r);
    assert_true(until(r, LANDD_STATE_LANDED, true, 3.0) > 0.0);
    const uint64_t second_landing = r->landed_at;
    run(r, 1.9);
    assert_int_equal(r->disarms, 0);
    run(r, 0.2);
    assert_int_equal(r->disarms, 1);
    assert_true((r->disarm_at - second_landing) >= SEC(2.0));
}

static void test_vehicle_status_lost_blocks_disarm(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    run(r, 1.0);
    r->silent = 1u << LANDD_FRAME_VEHICLE_STATUS;
    run(r, 10.0);
    assert_int_equal(r->disarms, 0);
}

static void test_disarmed_vehicle_gets_no_disarm_and_rearming_needs_a_takeoff(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    set(r, "armed", 0.0f); /* the pilot disarms before COM_DISARM_LAND */
    run(r, 5.0);
    assert_int_equal(r->disarms, 0);
    set(r, "armed", 1.0f);
    run(r, 20.0);
    assert_int_equal(r->disarms, 0);
}

static void test_failed_disarm_send_is_retried(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    r->fail_next_disarm = 2;
    run(r, 3.0);
    assert_int_equal(r->disarms, 1);
    assert_int_equal(r->n.disarms_sent, 1);
    assert_int_equal(r->n.counters.bus_errors, 2);
}

static void test_clock_going_back_never_fires_a_disarm_early(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    run(r, 1.0);
    r->now -= SEC(0.5); /* the clock jumps back half a second */
    tick(r);
    assert_int_equal(r->n.counters.time_faults, 1);
    const uint64_t fault = r->now;
    run(r, 10.0);
    /* Whatever the fault did to the states, no disarm came sooner than a full
     * COM_DISARM_LAND after it, and one did come after a full landed period. */
    assert_int_equal(r->disarms, 1);
    assert_true(r->disarm_at >= fault + SEC(2.0));
    assert_true((r->disarm_at - r->landed_at) >= SEC(2.0));
}

/* ---- frame classification --------------------------------------------------------- */

typedef struct {
    landd_inputs_t in;
    landd_node_counters_t c;
    uint32_t states;
} snap_t;

static void snap(const rig_t *r, snap_t *s)
{
    s->in = r->n.in;
    s->c = r->n.counters;
    s->states = r->n.out.states;
}

/* The frame changed nothing but the count of its own cause (and rx_frames). */
static void assert_only_counted(const rig_t *r, const snap_t *s, size_t counter_offset)
{
    assert_memory_equal(&r->n.in, &s->in, sizeof(s->in));
    landd_node_counters_t want = s->c;
    want.rx_frames++;
    if (counter_offset != (size_t)-1) {
        uint32_t *field = (uint32_t *)(void *)((char *)&want + counter_offset);
        (*field)++;
    }
    assert_memory_equal(&r->n.counters, &want, sizeof(want));
}

static void pack(rig_t *r, unsigned f, uint8_t *data)
{
    memset(data, 0, 8);
    const unsigned first = landd_spec.groups[landd_frames[f].group].first;
    assert_int_equal(landd_frame_pack_input(f, &r->v[first], data), LANDD_CODEC_OK);
}

static void put_raw(uint8_t *data, unsigned frame, unsigned field, uint64_t raw)
{
    assert_true(landd_bits_put(data, 8, &landd_frames[frame].fields[field].bits, raw));
}

#define CNT(f) offsetof(landd_node_counters_t, f)

static void test_every_bad_frame_cause_is_counted_and_changes_nothing(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    snap_t s;
    uint8_t d[8];
    const unsigned lv = LANDD_FRAME_LOCAL_VELOCITY;

    pack(r, lv, d); /* wrong DLC: the trigger frame one byte short */
    snap(r, &s);
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, 0, d, 7, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_DLC);
    assert_only_counted(r, &s, CNT(rejected_dlc));

    snap(r, &s); /* an ID not in the spec */
    assert_false(rx_frame(&r->n, 0x123, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_UNKNOWN);
    assert_only_counted(r, &s, CNT(rejected_unknown));

    snap(r, &s); /* the right ID as an extended frame is another frame */
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, NODE_FRAME_EXT, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_UNKNOWN);
    assert_only_counted(r, &s, CNT(rejected_unknown));

    snap(r, &s); /* one of our own output IDs coming in */
    assert_false(rx_frame(&r->n, LANDD_FRAME_LAND_STATE_ID, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_UNKNOWN);
    assert_only_counted(r, &s, CNT(rejected_unknown));

    snap(r, &s); /* a remote request for the trigger frame */
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, NODE_FRAME_RTR, NULL, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_RTR);
    assert_only_counted(r, &s, CNT(rejected_rtr));

    snap(r, &s); /* an error frame (bus-off class) */
    assert_false(rx_frame(&r->n, 0x40, NODE_FRAME_ERR, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_ERROR);
    assert_only_counted(r, &s, CNT(rejected_error));

    pack(r, lv, d); /* vz = 200 m/s: outside [-100, 100] */
    put_raw(d, lv, LANDD_FIELD_LOCAL_VELOCITY_VZ, 20000u);
    snap(r, &s);
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_RANGE);
    assert_only_counted(r, &s, CNT(rejected_range));

    const unsigned vs = LANDD_FRAME_VEHICLE_STATUS; /* take-off state 9: not a member */
    pack(r, vs, d);
    put_raw(d, vs, LANDD_FIELD_VEHICLE_STATUS_TAKEOFF_STATE, 9u);
    snap(r, &s);
    assert_false(rx_frame(&r->n, LANDD_FRAME_VEHICLE_STATUS_ID, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_RANGE);
    assert_only_counted(r, &s, CNT(rejected_range));

    pack(r, lv, d); /* vx "not available" while the frame says v_xy_valid */
    put_raw(d, lv, LANDD_FIELD_LOCAL_VELOCITY_VX, 0x8000u);
    snap(r, &s);
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_INVALID);
    assert_only_counted(r, &s, CNT(rejected_invalid));

    const unsigned ar = LANDD_FRAME_ANGULAR_RATE; /* a rate "not available": no flag covers it */
    pack(r, ar, d);
    put_raw(d, ar, LANDD_FIELD_ANGULAR_RATE_WY, 0x8000u);
    snap(r, &s);
    assert_false(rx_frame(&r->n, LANDD_FRAME_ANGULAR_RATE_ID, 0, d, 6, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_INVALID);
    assert_only_counted(r, &s, CNT(rejected_invalid));

    /* None of them stepped the detector or moved a state. */
    assert_int_equal(r->n.out.states, s.states);
}

static void test_not_available_with_its_flag_false_is_a_good_frame(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    run(r, 0.5);
    uint8_t d[8];
    const unsigned di = LANDD_FRAME_DISTANCE; /* no range reading: dist_bottom n/a, valid 0 */
    set(r, "dist_bottom", NAN);
    set(r, "dist_bottom_valid", 0.0f);
    pack(r, di, d);
    const landd_node_counters_t before = r->n.counters;
    r->now += TICK_US;
    assert_false(rx_frame(&r->n, LANDD_FRAME_DISTANCE_ID, 0, d, LANDD_FRAME_DISTANCE_DLC, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_GOOD);
    assert_int_equal(r->n.in.stamp_us[LANDD_GROUP_DISTANCE], r->now); /* written */
    assert_int_equal(r->n.counters.rx_frames, before.rx_frames + 1u);
    assert_int_equal(r->n.counters.rejected_invalid, before.rejected_invalid);
    assert_false((r->n.in.good & LANDD_BIT(LANDD_SIG_DIST_BOTTOM)) != 0u);
    /* and the vehicle status without airspeed sensor, the everyday case */
    set(r, "airspeed", NAN);
    set(r, "airspeed_valid", 0.0f);
    pack(r, LANDD_FRAME_VEHICLE_STATUS, d);
    assert_false(rx_frame(&r->n, LANDD_FRAME_VEHICLE_STATUS_ID, 0, d, 8, r->now));
    assert_int_equal(r->n.last_rx, NODE_RX_GOOD);
}

static void test_bad_frames_instead_of_good_ones_change_no_state(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    run(r, 0.5);
    const uint32_t states = r->n.out.states;
    const uint32_t transitions = r->n.transitions;
    /* For 0.3 s (under the 0.5 s thrust timeout) every thrust frame says 2.0: had it
     * been written, thrust would be lost and landed would drop at once. */
    r->silent = 1u << LANDD_FRAME_THRUST_STATUS;
    for (int i = 0; i < 30; i++) {
        uint8_t d[8];
        pack(r, LANDD_FRAME_THRUST_STATUS, d);
        put_raw(d, LANDD_FRAME_THRUST_STATUS, LANDD_FIELD_THRUST_STATUS_THRUST, 20000u);
        assert_false(rx_frame(&r->n, LANDD_FRAME_THRUST_STATUS_ID, 0, d, 5, r->now));
        tick(r);
    }
    assert_int_equal(r->n.counters.rejected_range, 30);
    assert_int_equal(r->n.out.states, states);
    assert_int_equal(r->n.transitions, transitions);
}

static void test_only_a_good_trigger_frame_steps(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    uint8_t d[8];
    pack(r, LANDD_FRAME_LOCAL_VELOCITY, d);
    assert_true(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, 0, d, 8, r->now));
    pack(r, LANDD_FRAME_THRUST_STATUS, d);
    assert_false(rx_frame(&r->n, LANDD_FRAME_THRUST_STATUS_ID, 0, d, 5, r->now));
    pack(r, LANDD_FRAME_LOCAL_VELOCITY, d);
    assert_false(rx_frame(&r->n, LANDD_FRAME_LOCAL_VELOCITY_ID, 0, d, 3, r->now));
}

/* ---- output schedule ---------------------------------------------------------------- */

static void test_first_step_sends_land_state_and_status(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    tick(r);
    assert_int_equal(r->sent[LANDD_FRAME_LAND_STATE], 1);
    assert_int_equal(r->sent[LANDD_FRAME_NODE_STATUS], 1);
    assert_int_equal(r->sent[LANDD_FRAME_NODE_HEALTH], 1);
    assert_int_equal(r->sent[LANDD_FRAME_DISARM], 0);
}

static void test_land_state_on_change_and_at_its_period(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    run(r, 5.0); /* hovering: no change after the first steps */
    const unsigned steady = r->sent[LANDD_FRAME_LAND_STATE];
    run(r, 3.0);
    assert_int_equal(r->sent[LANDD_FRAME_LAND_STATE] - steady, 3); /* 1 Hz heartbeat */
    assert_int_equal(r->sent[LANDD_FRAME_NODE_STATUS], 8); /* 1 Hz from the first step */
    assert_int_equal(r->sent[LANDD_FRAME_NODE_HEALTH], 8);
    touchdown(r);
    const unsigned before = r->sent[LANDD_FRAME_LAND_STATE];
    const uint32_t tr = r->n.transitions;
    assert_true(until(r, LANDD_STATE_LANDED, true, 3.0) > 0.0);
    /* ground contact, maybe landed, landed (and in ground effect from the descent):
     * each change sent in its own step, none waited for the period */
    assert_true((r->n.transitions - tr) >= 3u);
    assert_true((r->sent[LANDD_FRAME_LAND_STATE] - before) >= 3u);
}

/* Steps 30 ms apart (late against the 1 s grid): the heartbeat keeps its rate. */
static void test_periods_do_not_drift_with_late_steps(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    run(r, 1.0);
    const unsigned ls = r->sent[LANDD_FRAME_LAND_STATE];
    const unsigned ns = r->sent[LANDD_FRAME_NODE_STATUS];
    for (int i = 0; i < 300; i++) { /* 9 s */
        r->now += 30000u;
        for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
            if (landd_frames[f].direction == LANDD_DIR_IN) {
                (void)feed(r, f);
            }
        }
        rig_step(r);
    }
    assert_int_equal(r->sent[LANDD_FRAME_LAND_STATE] - ls, 9);
    assert_int_equal(r->sent[LANDD_FRAME_NODE_STATUS] - ns, 9);
}

static void test_land_state_payload_and_counter(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    fly_and_land(r);
    r->now += TICK_US;
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        if ((landd_frames[f].direction == LANDD_DIR_IN) && !optional_frame(f)) {
            (void)feed(r, f);
        }
    }
    r->n.next_due_us[LANDD_FRAME_LAND_STATE] = 0; /* force the heartbeat now */
    const uint8_t counter = r->n.counter[LANDD_FRAME_LAND_STATE];
    node_step(&r->n, r->now, r->tx, &r->n_tx);
    const node_frame_t *ls = NULL;
    for (unsigned k = 0; k < r->n_tx; k++) {
        if (tx_index(&r->tx[k]) == LANDD_FRAME_LAND_STATE) {
            ls = &r->tx[k];
        }
    }
    assert_non_null(ls);
    assert_int_equal(ls->data[0] & 0x07u, 0x07u); /* ground contact, maybe landed, landed */
    assert_int_equal(ls->data[7], counter);
    assert_int_equal(ls->data[1], r->n.out.conditions & 0xffu);
}

static void test_lost_groups_reported(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    run(r, 1.0);
    /* An optional group these flights do not send is lost, as any absent group is. */
    assert_int_equal(r->n.counters.lost_groups, LANDD_OPTIONAL_GROUPS);
    r->silent = 1u << LANDD_FRAME_DISTANCE;
    run(r, 1.5);
    assert_int_equal(r->n.counters.lost_groups, LANDD_OPTIONAL_GROUPS | (1u << LANDD_GROUP_DISTANCE));
    assert_int_equal(r->n.counters.uptime_s, 2);
}

/* A required group never received: auto-disarm waits for it, says so in land_state's
 * disarm_waits from the first step, and once (waits_announce) after NODE_SETTLE_US; a
 * flight and landing then end without a disarm; the group's first frame clears the bit. */
static void test_required_group_never_received_holds_auto_disarm_and_says_so(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    r->silent = 1u << LANDD_FRAME_DISTANCE;
    unsigned announced = 0;
    uint64_t announced_at = 0;
    const uint64_t start = r->n.start_us;
    for (int i = 0; i < 1500; i++) { /* 15 s */
        tick(r);
        assert_int_equal(r->n.disarm_waits, 1u << LANDD_GROUP_DISTANCE);
        if (r->n.waits_announce) {
            announced++;
            announced_at = r->n.last_step_us;
        }
    }
    assert_int_equal(announced, 1);
    assert_true(announced_at - start >= NODE_SETTLE_US);
    assert_true(announced_at - start < NODE_SETTLE_US + 2 * TICK_US);
    /* On the bus: the land_state field, whose bits the spec lays out. */
    r->n.next_due_us[LANDD_FRAME_LAND_STATE] = 0;
    tick(r);
    const node_frame_t *ls = NULL;
    for (unsigned k = 0; k < r->n_tx; k++) {
        ls = (tx_index(&r->tx[k]) == LANDD_FRAME_LAND_STATE) ? &r->tx[k] : ls;
    }
    assert_non_null(ls);
    const landd_out_field_t *fl = &landd_frames[LANDD_FRAME_LAND_STATE].out_fields[LANDD_FIELD_LAND_STATE_DISARM_WAITS];
    assert_int_equal(fl->source, LANDD_SRC_NODE);
    assert_int_equal(fl->arg, LANDD_NODE_DISARM_WAITS);
    uint64_t raw = 0;
    assert_true(landd_bits_get(ls->data, ls->len, &fl->bits, &raw));
    assert_int_equal(raw, 1u << LANDD_GROUP_DISTANCE);
    fly_and_land(r);
    run(r, 5.0);
    assert_true(has(r, LANDD_STATE_DISARM_REQUEST)); /* the core alone would have disarmed */
    assert_int_equal(r->disarms, 0);
    assert_false(r->n.takeoff_seen);
    r->silent = 0u;
    tick(r);
    assert_int_equal(r->n.disarm_waits, 0);
    assert_false(r->n.waits_announce);
}

static void test_every_required_group_received_nothing_announced(void **st)
{
    (void)st;
    rig_t *r = &rig;
    rig_init(r);
    for (int i = 0; i < 1200; i++) {
        tick(r);
        assert_false(r->n.waits_announce);
        if (i > 0) {
            assert_int_equal(r->n.disarm_waits, 0);
        }
    }
}

static void test_condition_names(void **st)
{
    (void)st;
    char buf[256];
    node_condition_names(LANDD_COND_LOW_THRUST | LANDD_COND_NO_ROTATION, buf, sizeof(buf));
    assert_string_equal(buf, "low_thrust no_rotation");
    node_condition_names(0, buf, sizeof(buf));
    assert_string_equal(buf, "");
    node_condition_names(LANDD_COND_LOW_THRUST | LANDD_COND_NO_ROTATION, buf, 12);
    assert_string_equal(buf, "low_thrust"); /* cut at a whole name */
}

static void test_every_rx_cause_has_its_own_name(void **state)
{
    (void)state;
    for (unsigned a = 0; a < (unsigned)NODE_RX_N_CAUSES; a++) {
        const char *name = node_rx_name((node_rx_t)a);
        assert_non_null(name);
        assert_string_not_equal(name, "?");
        for (unsigned b = 0; b < a; b++) {
            assert_string_not_equal(name, node_rx_name((node_rx_t)b));
        }
    }
    assert_string_equal(node_rx_name(NODE_RX_N_CAUSES), "?");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flight_then_landing_sends_one_disarm_after_com_disarm_land),
        cmocka_unit_test(test_disarm_frame_payload),
        cmocka_unit_test(test_restart_while_armed_in_air_waits_for_a_full_landing),
        cmocka_unit_test(test_restart_in_air_just_before_landing_holds_the_disarm),
        cmocka_unit_test(test_restart_while_armed_on_ground_never_disarms),
        cmocka_unit_test(test_restart_on_ground_with_inputs_arriving_late_never_disarms),
        cmocka_unit_test(test_first_step_with_every_group_in_keeps_the_initial_landed),
        cmocka_unit_test(test_com_disarm_land_minus_one_never_disarms),
        cmocka_unit_test(test_com_disarm_land_zero_never_disarms),
        cmocka_unit_test(test_landed_lost_before_disarm_restarts_the_wait),
        cmocka_unit_test(test_vehicle_status_lost_blocks_disarm),
        cmocka_unit_test(test_disarmed_vehicle_gets_no_disarm_and_rearming_needs_a_takeoff),
        cmocka_unit_test(test_failed_disarm_send_is_retried),
        cmocka_unit_test(test_clock_going_back_never_fires_a_disarm_early),
        cmocka_unit_test(test_every_bad_frame_cause_is_counted_and_changes_nothing),
        cmocka_unit_test(test_not_available_with_its_flag_false_is_a_good_frame),
        cmocka_unit_test(test_bad_frames_instead_of_good_ones_change_no_state),
        cmocka_unit_test(test_only_a_good_trigger_frame_steps),
        cmocka_unit_test(test_first_step_sends_land_state_and_status),
        cmocka_unit_test(test_land_state_on_change_and_at_its_period),
        cmocka_unit_test(test_periods_do_not_drift_with_late_steps),
        cmocka_unit_test(test_land_state_payload_and_counter),
        cmocka_unit_test(test_lost_groups_reported),
        cmocka_unit_test(test_required_group_never_received_holds_auto_disarm_and_says_so),
        cmocka_unit_test(test_every_required_group_received_nothing_announced),
        cmocka_unit_test(test_condition_names),
        cmocka_unit_test(test_every_rx_cause_has_its_own_name),
    };
    return cmocka_run_group_tests_name("node", tests, NULL, NULL);
}
