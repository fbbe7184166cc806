/* The node's DroneCAN intake: see node_dc.h. */
#include "node_dc.h"

#include <string.h>

#include "node_dc_svc.h"

static void count(uint32_t *c)
{
    if (*c < UINT32_MAX) {
        (*c)++;
    }
}

bool node_dc_init(node_dc_t *dc, uint8_t node_id)
{
    (void)memset(dc, 0, sizeof(*dc));
    if (node_id == 0u) {
        return true;
    }
#if LANDD_HAS_DRONECAN
    if (!dronecan_rx_init(&dc->rx, node_id, landd_dc_rx_types, (uint8_t)LANDD_DC_N_RX_TYPES,
                          LANDD_DC_TRANSFER_TIMEOUT_US) ||
        !dronecan_rx_services(&dc->rx, node_dc_services, (uint8_t)NODE_DC_N_SERVICES)) {
        (void)memset(dc, 0, sizeof(*dc));
        return false;
    }
    dc->on = true;
    dc->node_id = node_id;
    return true;
#else
    return false;
#endif
}

bool node_dc_takes(const node_dc_t *dc, const node_frame_t *f)
{
    return dc->on && ((f->flags & NODE_FRAME_EXT) != 0u) && ((f->flags & (NODE_FRAME_RTR | NODE_FRAME_ERR)) == 0u) &&
           (landd_frame_lookup(f->id, true) < 0);
}

#if LANDD_HAS_DRONECAN
/* One binding's sample: decoded, then written whole (NaN: stored as lost, see node_dc.h). */
static bool write_sample(node_dc_t *dc, node_t *n, const landd_dc_input_t *b, const dronecan_transfer_t *t)
{
    float values[LANDD_MAX_SIGNALS];
    const landd_dc_status_t st = b->decode(t->payload, t->len, values);
    if (st == LANDD_DC_TRUNCATED) {
        count(&dc->counters.truncated);
        return false;
    }
    if (st != LANDD_DC_OK) {
        count(&dc->counters.bad_length);
        return false;
    }
    /* The mask in 32-bit words: the M4 shifts a 64-bit value by a variable in many steps. */
    uint32_t lost[2] = {0u, 0u};
    for (unsigned k = 0u; k < (unsigned)b->n_values; k++) {
        if (values[k] != values[k]) { /* NaN, without isnan's double promotion */
            lost[k >> 5u] |= (uint32_t)1u << (k & 31u);
        }
    }
    const uint64_t not_available = ((uint64_t)lost[1] << 32u) | lost[0];
    const landd_status_t ws = landd_inputs_write_whole(&n->in, &landd_spec, b->group, t->time_us, values,
                                                       b->n_values, not_available, NULL);
    if (ws != LANDD_OK) {
        count(&dc->counters.rejected_value);
        return false;
    }
    count(&dc->counters.samples);
    return true;
}

#endif

unsigned node_dc_frame(node_dc_t *dc, node_t *n, const node_frame_t *f)
{
    count(&dc->counters.frames);
#if !LANDD_HAS_DRONECAN
    (void)n;
    (void)f;
    return 0u;
#else
    /* Every whole transfer lands in dc->request: a request stays there for node_dc_serve, a
     * message is used here and then overwritten by the next transfer. */
    const dronecan_transfer_t *t = &dc->request;
    if (dronecan_rx_frame(&dc->rx, f->t_us, f->id, true, f->data, f->len, &dc->request) != DRONECAN_RX_TRANSFER) {
        return 0u;
    }
    if (t->id.service == true) {
        return NODE_DC_SERVICE;
    }
    count(&dc->counters.transfers);
    const int step_group = (int)landd_frames[LANDD_NODE_STEP_FRAME].group;
    bool trigger = false;
    for (unsigned i = 0u; i < LANDD_DC_N_INPUTS; i++) {
        const landd_dc_input_t *b = &landd_dc_inputs[i];
        if (b->rx_type != t->type) {
            continue;
        }
        if ((b->source_node != 0u) && (b->source_node != t->id.source)) {
            count(&dc->counters.other_source);
            continue;
        }
        if (write_sample(dc, n, b, t) && ((int)b->group == step_group)) {
            trigger = true;
        }
    }
    return trigger ? NODE_DC_STEP : 0u;
#endif
}
