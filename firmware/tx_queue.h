/*
 * The node's frames waiting for the UART (firmware/main.c), so that a host that stops
 * reading never stalls the loop. Pure code, host-tested (tests/firmware/test_tx_queue.c).
 *
 * Policy: a frame the caller marks replaceable replaces a queued one with the same ID and
 * flags in its place (the newest land state or status is the one worth sending; counted in
 * replaced); the others always queue: the parameter reply (each request gets its own) and
 * every DroneCAN frame that is not a whole message on its own (tx_queue_dronecan_whole: a
 * frame of a multi-frame transfer shares its CAN ID with the transfer's other frames, and
 * a service response shares it with the responses to the same requester's other requests,
 * so replacing one would cut a transfer or drop an answer). A frame
 * that finds the queue full is refused (TX_QUEUE_FULL, counted): the port's send then fails,
 * so the node keeps a disarm pending and sends it with a later step (node.h).
 */
#ifndef LANDD_FW_TX_QUEUE_H
#define LANDD_FW_TX_QUEUE_H

#include <stdbool.h>
#include <stdint.h>

#include "node_port.h"

#define TX_QUEUE_FRAMES 8u /* one step's frames and the replies of a few requests */

typedef struct {
    node_frame_t f[TX_QUEUE_FRAMES];
    unsigned n;
    uint32_t replaced;
    uint32_t refused;
} tx_queue_t;

typedef enum { TX_QUEUE_QUEUED = 0, TX_QUEUE_REPLACED, TX_QUEUE_FULL } tx_queue_result_t;

void tx_queue_init(tx_queue_t *q);
tx_queue_result_t tx_queue_put(tx_queue_t *q, const node_frame_t *f, bool replaceable);

/* Whether f, a DroneCAN (UAVCAN v0) frame, is a whole message transfer: a message (the
 * 29-bit ID's service bit clear) in one frame (its tail byte marks both start and end). */
bool tx_queue_dronecan_whole(const node_frame_t *f);

/* The oldest frame, or NULL when the queue is empty; tx_queue_pop() removes it. */
const node_frame_t *tx_queue_head(const tx_queue_t *q);
void tx_queue_pop(tx_queue_t *q);

#endif
