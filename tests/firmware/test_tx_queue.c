/* The firmware's transmit queue (firmware/tx_queue.h): the newest frame of an ID wins in
 * place, parameter replies and DroneCAN frames that are not a whole message queue one each, a full queue refuses (so a disarm stays pending
 * in the node), order is kept, and every replacement and refusal is counted. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "tx_queue.h"

#define REPLY_ID 0x1A1u

static node_frame_t frame(uint32_t id, uint8_t b)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.id = id;
    f.len = 1;
    f.data[0] = b;
    return f;
}

static void test_newest_of_an_id_wins_in_place(void **state)
{
    (void)state;
    tx_queue_t q;
    tx_queue_init(&q);
    node_frame_t a = frame(0x180, 1), b = frame(0x181, 2), a2 = frame(0x180, 3);
    assert_int_equal(tx_queue_put(&q, &a, true), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &b, true), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &a2, true), TX_QUEUE_REPLACED);
    assert_int_equal(q.n, 2);
    assert_int_equal(q.replaced, 1);
    assert_int_equal(tx_queue_head(&q)->id, 0x180);
    assert_int_equal(tx_queue_head(&q)->data[0], 3); /* the newest, where the first was */
    tx_queue_pop(&q);
    assert_int_equal(tx_queue_head(&q)->id, 0x181);
    tx_queue_pop(&q);
    assert_null(tx_queue_head(&q));
    tx_queue_pop(&q); /* empty: nothing happens */
    assert_int_equal(q.n, 0);
    /* Same ID, other flags (extended): another frame. */
    node_frame_t e = frame(0x180, 4);
    e.flags = NODE_FRAME_EXT;
    assert_int_equal(tx_queue_put(&q, &a, true), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &e, true), TX_QUEUE_QUEUED);
}

static void test_replies_queue_and_a_full_queue_refuses(void **state)
{
    (void)state;
    tx_queue_t q;
    tx_queue_init(&q);
    for (unsigned i = 0; i < TX_QUEUE_FRAMES; i++) {
        node_frame_t r = frame(REPLY_ID, (uint8_t)i);
        assert_int_equal(tx_queue_put(&q, &r, false), TX_QUEUE_QUEUED);
    }
    node_frame_t disarm = frame(0x190, 9), r = frame(REPLY_ID, 99);
    assert_int_equal(tx_queue_put(&q, &disarm, true), TX_QUEUE_FULL);
    assert_int_equal(tx_queue_put(&q, &r, false), TX_QUEUE_FULL);
    assert_int_equal(q.refused, 2);
    assert_int_equal(q.replaced, 0);
    for (unsigned i = 0; i < TX_QUEUE_FRAMES; i++) {
        assert_int_equal(tx_queue_head(&q)->data[0], i); /* each reply, in order */
        tx_queue_pop(&q);
    }
    assert_int_equal(tx_queue_put(&q, &disarm, true), TX_QUEUE_QUEUED); /* room again */
}

/* DroneCAN: a single-frame message may be replaced by its newer self; a frame of a
 * multi-frame transfer (all its frames share the CAN ID) or a service frame may not. */
static void test_dronecan_frames_whole_or_not(void **state)
{
    (void)state;
    node_frame_t f = frame(0x1001552Au, 0xC3); /* priority 16, NodeStatus 341, node 42; tail: start, end, tid 3 */
    f.flags = NODE_FRAME_EXT;
    assert_true(tx_queue_dronecan_whole(&f));
    f.data[0] = 0x83; /* start, not end: the first of several */
    assert_false(tx_queue_dronecan_whole(&f));
    f.data[0] = 0x63; /* end, toggle: the last of several */
    assert_false(tx_queue_dronecan_whole(&f));
    f.data[0] = 0x03; /* a middle frame */
    assert_false(tx_queue_dronecan_whole(&f));
    node_frame_t svc = frame(0x18010BAAu, 0xC0); /* a GetNodeInfo response from 42 to 11: one frame, but a service */
    svc.flags = NODE_FRAME_EXT;
    assert_false(tx_queue_dronecan_whole(&svc));
    node_frame_t std = frame(0x180u, 0xC0); /* 11 bits: not DroneCAN */
    assert_false(tx_queue_dronecan_whole(&std));
    node_frame_t empty = frame(0x1001552Au, 0);
    empty.flags = NODE_FRAME_EXT;
    empty.len = 0; /* no tail byte */
    assert_false(tx_queue_dronecan_whole(&empty));
    /* Frames not replaceable keep their order, each one queued. */
    tx_queue_t q;
    tx_queue_init(&q);
    node_frame_t a = frame(0x18010BAAu, 0x80), b = frame(0x18010BAAu, 0x40);
    a.flags = b.flags = NODE_FRAME_EXT;
    assert_int_equal(tx_queue_put(&q, &a, false), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &b, false), TX_QUEUE_QUEUED);
    assert_int_equal(q.n, 2);
    assert_int_equal(q.replaced, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_newest_of_an_id_wins_in_place),
        cmocka_unit_test(test_replies_queue_and_a_full_queue_refuses),
        cmocka_unit_test(test_dronecan_frames_whole_or_not),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
