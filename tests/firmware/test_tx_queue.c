/* The firmware's transmit queue (firmware/tx_queue.h): the newest frame of an ID wins in
 * place, parameter replies queue one each, a full queue refuses (so a disarm stays pending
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
    assert_int_equal(tx_queue_put(&q, &a, REPLY_ID), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &b, REPLY_ID), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &a2, REPLY_ID), TX_QUEUE_REPLACED);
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
    assert_int_equal(tx_queue_put(&q, &a, REPLY_ID), TX_QUEUE_QUEUED);
    assert_int_equal(tx_queue_put(&q, &e, REPLY_ID), TX_QUEUE_QUEUED);
}

static void test_replies_queue_and_a_full_queue_refuses(void **state)
{
    (void)state;
    tx_queue_t q;
    tx_queue_init(&q);
    for (unsigned i = 0; i < TX_QUEUE_FRAMES; i++) {
        node_frame_t r = frame(REPLY_ID, (uint8_t)i);
        assert_int_equal(tx_queue_put(&q, &r, REPLY_ID), TX_QUEUE_QUEUED);
    }
    node_frame_t disarm = frame(0x190, 9), r = frame(REPLY_ID, 99);
    assert_int_equal(tx_queue_put(&q, &disarm, REPLY_ID), TX_QUEUE_FULL);
    assert_int_equal(tx_queue_put(&q, &r, REPLY_ID), TX_QUEUE_FULL);
    assert_int_equal(q.refused, 2);
    assert_int_equal(q.replaced, 0);
    for (unsigned i = 0; i < TX_QUEUE_FRAMES; i++) {
        assert_int_equal(tx_queue_head(&q)->data[0], i); /* each reply, in order */
        tx_queue_pop(&q);
    }
    assert_int_equal(tx_queue_put(&q, &disarm, REPLY_ID), TX_QUEUE_QUEUED); /* room again */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_newest_of_an_id_wins_in_place),
        cmocka_unit_test(test_replies_queue_and_a_full_queue_refuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
