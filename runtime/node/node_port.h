/*
 * The port: everything the portable node (node_loop.h) needs from the platform it runs on.
 *
 * A port is four functions and a context pointer, filled in by the platform's main():
 * runtime/linux/main.c (SocketCAN, CLOCK_MONOTONIC, a file), firmware/ (SLCAN over a UART,
 * SysTick, two flash pages), tools/replay.c (a candump log, the log's time, no store).
 *
 *   send        put one frame on the bus. Returns 0 when the frame was queued,
 *               NODE_PORT_LINK_DOWN while the link is down (a periodic frame not sent then
 *               is no fault), another negative number when it failed (bus off, queue
 *               full): counted in node_health's bus_errors. Must not block
 *               for long: it is called from the step, between the decision and the next
 *               frame. A disarm that could not be sent stays pending (node.h).
 *   now_us      a monotonic clock in microseconds that never wraps and never goes back.
 *               On an MCU with a 32-bit timer, widen it in the timer's overflow interrupt
 *               (docs/porting.md). Received frames carry their own receive stamp
 *               (node_frame_t.t_us), taken by the port as close to the bus as it can.
 *   store_load  read the whole parameter store into buf[0, cap). Returns its length, 0 when
 *               there is none, a negative number when it could not be read. The node checks
 *               the content (param_blob.h): the port need not.
 *   store_save  replace the whole store by blob[0, len), atomically: after a reset or power
 *               loss at any point the next store_load returns the old blob or the new one,
 *               never a mixture (Linux: write, fsync, rename; an MCU: two flash pages, each
 *               with a sequence number and a CRC). Returns 0 once the new blob is durable.
 *               NULL store_save: the node refuses parameter sets over CAN (no store).
 *
 * All four are called only from node_loop_* functions, which the port calls from one thread
 * (or one task, or the main loop): none needs to be reentrant.
 */
#ifndef LANDD_NODE_PORT_H
#define LANDD_NODE_PORT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Frame flags (node_frame_t.flags), defined here once for every layer. */
#define NODE_FRAME_EXT 0x1u /* 29-bit identifier */
#define NODE_FRAME_RTR 0x2u /* remote request */
#define NODE_FRAME_ERR 0x4u /* an error frame the controller reports */
#define NODE_FRAME_MAX_LEN 8u /* classic CAN payload */

#define NODE_PORT_LINK_DOWN (-2)

/* The one frame type: what a port receives (SocketCAN, SLCAN, a candump log) is handed to
 * the node as it is, and what the node decides to send (node_step) is what the port sends. */
typedef struct {
    uint64_t t_us;   /* receive stamp (port's clock); for a frame sent, the step's time */
    uint32_t id;
    uint8_t flags;   /* NODE_FRAME_* */
    uint8_t len;     /* 0..NODE_FRAME_MAX_LEN */
    uint8_t data[NODE_FRAME_MAX_LEN];
} node_frame_t;

typedef struct {
    void *ctx;
    int (*send)(void *ctx, const node_frame_t *f);
    uint64_t (*now_us)(void *ctx);
    long (*store_load)(void *ctx, uint8_t *buf, size_t cap);
    int (*store_save)(void *ctx, const uint8_t *blob, size_t len);
} node_port_t;

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_PORT_H */
