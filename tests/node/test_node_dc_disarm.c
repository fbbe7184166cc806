/*
 * The node's DroneCAN DisarmRequest (runtime/node/node_dc_out.c through node_loop): every
 * classic disarm frame followed by a landd.DisarmRequest and no other, none without a flight,
 * a failed DisarmRequest keeping the disarm pending as a failed classic one does. It needs the
 * shipped detector to land (tests/shipped-detector); the rest of the outputs are
 * test_node_dc_out.c's, machinery on any spec.
 */
#include "dc_rig.h"

static int setup(void **st)
{
    (void)st;
    rig_start(RIG_NODE_ID, true);
    return 0;
}

/* A flight and a landing: one classic disarm, one DisarmRequest right after it, nothing on a
 * ground start with no flight. */
static void test_disarm_only_with_the_classic_disarm(void **st)
{
    (void)st;
    rig_run((double)NODE_SETTLE_US / 1e6 + 2.0);
    assert_int_equal(count_dc(LANDD_DC_OUT_DISARM_TYPE_ID, 0u), 0u);
    rig_touchdown();
    rig_run(8.0);
    assert_int_equal(count_classic(LANDD_FRAME_DISARM, 0u), 1u);
    assert_int_equal(count_dc(LANDD_DC_OUT_DISARM_TYPE_ID, 0u), 1u);
    assert_int_equal(loop.node.disarms_sent, 1u);
    for (unsigned i = 0; i < rig.n_sent; i++) {
        if (is_dc_message(&rig.sent[i], LANDD_DC_OUT_DISARM_TYPE_ID)) {
            assert_true(i > 0u);
            assert_int_equal(rig.sent[i - 1u].id, landd_frames[LANDD_FRAME_DISARM].id);
            landd_dc_disarm_t m;
            assert_int_equal(landd_dc_decode_disarm(rig.sent[i].data, rig.sent[i].len - 1u, &m), LANDD_DC_OK);
            assert_int_equal(m.reason, 1u);
            dronecan_id_t id;
            dronecan_id_parse(rig.sent[i].id, &id);
            assert_int_equal(id.priority, LANDD_DC_OUT_DISARM_PRIORITY);
        }
    }
}

static void test_no_disarm_without_a_flight(void **st)
{
    (void)st;
    rig_touchdown(); /* restarted armed on the ground: landed, but no take-off seen */
    rig_run(20.0);
    assert_true((loop.node.out.states & LANDD_STATE_LANDED) != 0u);
    assert_int_equal(count_classic(LANDD_FRAME_DISARM, 0u), 0u);
    assert_int_equal(count_dc(LANDD_DC_OUT_DISARM_TYPE_ID, 0u), 0u);
}

/* The DisarmRequest cannot go out: the disarm stays pending and both go out in the next
 * step, as after a failed classic disarm. */
static void test_failed_disarm_request_keeps_the_disarm_pending(void **st)
{
    (void)st;
    rig_run((double)NODE_SETTLE_US / 1e6 + 2.0);
    rig.fail_dc_disarm = 1u;
    rig_touchdown();
    rig_run(8.0);
    assert_int_equal(rig.fail_dc_disarm, 0u);
    assert_int_equal(count_classic(LANDD_FRAME_DISARM, 0u), 2u); /* the first, and the retry */
    assert_int_equal(count_dc(LANDD_DC_OUT_DISARM_TYPE_ID, 0u), 1u);
    assert_int_equal(loop.node.disarms_sent, 1u);
    assert_true(loop.node.counters.bus_errors >= 1u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_disarm_only_with_the_classic_disarm, setup),
        cmocka_unit_test_setup(test_no_disarm_without_a_flight, setup),
        cmocka_unit_test_setup(test_failed_disarm_request_keeps_the_disarm_pending, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
