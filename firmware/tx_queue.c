/* The node's frames waiting for the UART: see tx_queue.h. */
#include "tx_queue.h"

#include <string.h>

void tx_queue_init(tx_queue_t *q)
{
    (void)memset(q, 0, sizeof(*q));
}

#define DC_SERVICE_BIT 0x80u   /* the 29-bit ID's service-not-message bit */
#define DC_TAIL_START_END 0xC0u /* the tail byte's start and end of transfer bits */

bool tx_queue_dronecan_whole(const node_frame_t *f)
{
    return ((f->flags & NODE_FRAME_EXT) != 0u) && ((f->id & DC_SERVICE_BIT) == 0u) && (f->len > 0u) &&
           ((f->data[f->len - 1u] & DC_TAIL_START_END) == DC_TAIL_START_END);
}

tx_queue_result_t tx_queue_put(tx_queue_t *q, const node_frame_t *f, bool replaceable)
{
    if (replaceable) {
        for (unsigned i = 0; i < q->n; i++) {
            if ((q->f[i].id == f->id) && (q->f[i].flags == f->flags)) {
                q->f[i] = *f;
                q->replaced++;
                return TX_QUEUE_REPLACED;
            }
        }
    }
    if (q->n == TX_QUEUE_FRAMES) {
        q->refused++;
        return TX_QUEUE_FULL;
    }
    q->f[q->n] = *f;
    q->n++;
    return TX_QUEUE_QUEUED;
}

const node_frame_t *tx_queue_head(const tx_queue_t *q)
{
    return (q->n > 0u) ? &q->f[0] : NULL;
}

void tx_queue_pop(tx_queue_t *q)
{
    if (q->n > 0u) {
        (void)memmove(&q->f[0], &q->f[1], (q->n - 1u) * sizeof(q->f[0]));
        q->n--;
    }
}
