/* Links through landd::node alone (landd::core comes with it) and runs the node: a backup
 * step must send the periodic frames. Exit 0 when it did. */
#include <stdio.h>
#include <string.h>

#include "landd_gen.h"
#include "node_loop.h"

static uint64_t clock_us = 1000u;
static unsigned sent;

static int port_send(void *ctx, const node_frame_t *f)
{
    (void)ctx;
    (void)f;
    sent++;
    return 0;
}

static uint64_t port_now_us(void *ctx)
{
    (void)ctx;
    return clock_us;
}

int main(void)
{
    static node_loop_t loop;
    static landd_t det;
    if (landd_init(&det, &landd_spec, landd_spec.vehicles[0]) != LANDD_OK) {
        return 1;
    }
    node_port_t port;
    memset(&port, 0, sizeof(port));
    port.send = port_send;
    port.now_us = port_now_us;
    node_loop_init(&loop, &port, &det, NULL, NULL);
    clock_us = node_loop_next_due_us(&loop);
    node_loop_poll(&loop);
    printf("consumer: vehicle %s, %u frames sent by the backup step\n", landd_spec.vehicles[0]->name, sent);
    return (sent > 0u) ? 0 : 1;
}
