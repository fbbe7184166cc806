/*
 * The node's DroneCAN outputs (runtime/node/node_dc_out.c through node_loop): every classic
 * land_state frame followed by a landd.LandState of the same step, transfer IDs per type,
 * NodeStatus at 1 Hz with its health. The DisarmRequest, which needs the shipped detector to
 * land, is test_node_dc_disarm.c's.
 */
#include "dc_rig.h"

#define MODE_OPERATIONAL 0u /* uavcan.protocol.NodeStatus */

static int setup(void **st)
{
    (void)st;
    rig_start(RIG_NODE_ID, true);
    return 0;
}

/* Every classic land_state is followed at once by its LandState twin, whose fields are the
 * classic frame's; transfer IDs count up by one, modulo 32. */
static void test_land_state_twins_the_classic_frame(void **st)
{
    (void)st;
    rig_run(15.0);
    rig_touchdown();
    rig_run(5.0);
    const unsigned classic = count_classic(LANDD_FRAME_LAND_STATE, 0u);
    assert_true(classic > 15u); /* the period and the changes of the landing */
    assert_int_equal(count_dc(LANDD_DC_OUT_LAND_STATE_TYPE_ID, 0u), classic);
    unsigned seen = 0;
    for (unsigned i = 0; i + 1u < rig.n_sent; i++) {
        const node_frame_t *c = &rig.sent[i];
        if (((c->flags & NODE_FRAME_EXT) != 0u) || (c->id != landd_frames[LANDD_FRAME_LAND_STATE].id)) {
            continue;
        }
        const node_frame_t *d = &rig.sent[i + 1u];
        assert_true(is_dc_message(d, LANDD_DC_OUT_LAND_STATE_TYPE_ID));
        dronecan_id_t id;
        dronecan_id_parse(d->id, &id);
        assert_int_equal(id.priority, LANDD_DC_OUT_LAND_STATE_PRIORITY);
        assert_int_equal(id.source, RIG_NODE_ID);
        assert_int_equal(d->data[d->len - 1u], dronecan_tail(true, true, false, (uint8_t)(seen % 32u)));
        landd_dc_land_state_t m;
        assert_int_equal(landd_dc_decode_land_state(d->data, d->len - 1u, &m), LANDD_DC_OK);
        /* the classic frame's first byte carries the state bits in the shipped spec */
        const uint8_t bits = c->data[0];
        assert_int_equal(m.ground_contact, (bits & LANDD_STATE_GROUND_CONTACT) != 0u);
        assert_int_equal(m.maybe_landed, (bits & LANDD_STATE_MAYBE_LANDED) != 0u);
        assert_int_equal(m.landed, (bits & LANDD_STATE_LANDED) != 0u);
        assert_int_equal(m.freefall, (bits & LANDD_STATE_FREEFALL) != 0u);
        assert_int_equal(m.in_ground_effect, (bits & LANDD_STATE_IN_GROUND_EFFECT) != 0u);
        seen++;
    }
    assert_int_equal(seen, classic);
    assert_int_equal(loop.dc.tid_land_state, seen % 32u);
}

static void test_off_sends_no_dronecan(void **st)
{
    (void)st;
    rig_start(0u, false);
    rig_run(12.0);
    assert_true(count_classic(LANDD_FRAME_LAND_STATE, 0u) > 0u);
    for (unsigned i = 0; i < rig.n_sent; i++) {
        assert_true((rig.sent[i].flags & NODE_FRAME_EXT) == 0u);
    }
}

static unsigned statuses(uint64_t *first, uint64_t *gap_min, uint64_t *gap_max, uint8_t *last)
{
    unsigned k = 0;
    uint64_t prev = 0;
    *gap_min = UINT64_MAX;
    *gap_max = 0;
    for (unsigned i = 0; i < rig.n_sent; i++) {
        const node_frame_t *f = &rig.sent[i];
        if (!is_dc_message(f, NODE_DC_STATUS_TYPE_ID)) {
            continue;
        }
        dronecan_id_t id;
        dronecan_id_parse(f->id, &id);
        assert_int_equal(id.priority, NODE_DC_STATUS_PRIORITY);
        assert_int_equal(f->len, NODE_DC_STATUS_BYTES + 1u);
        assert_int_equal(f->data[7] & DRONECAN_TAIL_TID, k % 32u);
        if (k == 0u) {
            *first = f->t_us;
        } else {
            const uint64_t g = f->t_us - prev;
            *gap_min = (g < *gap_min) ? g : *gap_min;
            *gap_max = (g > *gap_max) ? g : *gap_max;
        }
        prev = f->t_us;
        memcpy(last, f->data, NODE_DC_STATUS_BYTES);
        k++;
    }
    return k;
}

static void test_node_status_at_1_hz(void **st)
{
    (void)st;
    const uint64_t t0 = rig.now;
    rig_run(10.0);
    uint64_t first, gmin, gmax;
    uint8_t p[NODE_DC_STATUS_BYTES];
    const unsigned k = statuses(&first, &gmin, &gmax, p);
    assert_true((k == 10u) || (k == 11u));
    assert_int_equal(gmin, NODE_DC_STATUS_PERIOD_US);
    assert_int_equal(gmax, NODE_DC_STATUS_PERIOD_US);
    assert_true(first - t0 <= RIG_TICK_US);
    const uint32_t uptime = (uint32_t)p[0] | ((uint32_t)p[1] << 8);
    assert_true((uptime == 9u) || (uptime == 10u));
    assert_int_equal(p[4], (NODE_DC_HEALTH_OK << 6) | (MODE_OPERATIONAL << 3));
    /* the rig never sends an optional group (an edited spec may add one): lost, but no warning */
    assert_int_equal(p[5] | (p[6] << 8), LANDD_OPTIONAL_GROUPS);
}

/* Only backup steps (the trigger silent): NodeStatus keeps its 1 Hz. A lost required group
 * is a WARNING, with the lost groups as the vendor code. */
static void test_node_status_warning_while_a_required_group_is_lost(void **st)
{
    (void)st;
    rig_run(12.0);
    rig.silent_groups = 1u << LANDD_GROUP_ACCELERATION;
    rig_run(3.0);
    uint64_t first, gmin, gmax;
    uint8_t p[NODE_DC_STATUS_BYTES];
    (void)statuses(&first, &gmin, &gmax, p);
    assert_int_equal(p[4] >> 6, NODE_DC_HEALTH_WARNING);
    assert_int_equal(p[5] | (p[6] << 8), (1u << LANDD_GROUP_ACCELERATION) | LANDD_OPTIONAL_GROUPS);
    rig.silent_groups = 1u << landd_frames[LANDD_NODE_STEP_FRAME].group;
    const unsigned before = count_dc(NODE_DC_STATUS_TYPE_ID, 0u);
    rig_run(5.0);
    const unsigned after = count_dc(NODE_DC_STATUS_TYPE_ID, 0u);
    assert_true((after - before == 5u) || (after - before == 4u));
    rig.silent_groups = 0u;
    rig_run(2.0);
    (void)statuses(&first, &gmin, &gmax, p);
    assert_int_equal(p[4] >> 6, NODE_DC_HEALTH_OK);
}

/* A required group never received past NODE_SETTLE_US: auto-disarm is off for good, ERROR. */
static void test_node_status_error_when_a_required_group_never_came(void **st)
{
    (void)st;
    rig.silent_groups = 1u << LANDD_GROUP_ACCELERATION;
    rig_run(5.0);
    uint64_t first, gmin, gmax;
    uint8_t p[NODE_DC_STATUS_BYTES];
    (void)statuses(&first, &gmin, &gmax, p);
    assert_int_equal(p[4] >> 6, NODE_DC_HEALTH_WARNING);
    rig_run((double)NODE_SETTLE_US / 1e6);
    (void)statuses(&first, &gmin, &gmax, p);
    assert_int_equal(p[4] >> 6, NODE_DC_HEALTH_ERROR);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_land_state_twins_the_classic_frame, setup),
        cmocka_unit_test_setup(test_off_sends_no_dronecan, setup),
        cmocka_unit_test_setup(test_node_status_at_1_hz, setup),
        cmocka_unit_test_setup(test_node_status_warning_while_a_required_group_is_lost, setup),
        cmocka_unit_test_setup(test_node_status_error_when_a_required_group_never_came, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
