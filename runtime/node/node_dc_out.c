/* The node's DroneCAN outputs: landd's messages and NodeStatus (see node_dc.h). */
#include "node_dc.h"

#if LANDD_HAS_DRONECAN
#include <limits.h>
#include <string.h>

#define STATUS_UPTIME_BYTES 4u
#define STATUS_HEALTH_SHIFT 6u

size_t node_dc_split(const dronecan_id_t *id, uint8_t transfer_id, uint16_t crc_seed, const uint8_t *payload,
                     size_t len, uint64_t t_us, node_frame_t *frames, size_t max)
{
    dronecan_frame_t fr[NODE_DC_TX_FRAMES_MAX];
    const size_t cap = (max < (size_t)NODE_DC_TX_FRAMES_MAX) ? max : (size_t)NODE_DC_TX_FRAMES_MAX;
    const size_t k = dronecan_tx_message(id, transfer_id, crc_seed, payload, len, fr, cap);
    for (size_t i = 0u; i < k; i++) {
        (void)memset(&frames[i], 0, sizeof(frames[i]));
        frames[i].t_us = t_us;
        frames[i].id = fr[i].can_id;
        frames[i].flags = NODE_FRAME_EXT;
        frames[i].len = fr[i].len;
        (void)memcpy(frames[i].data, fr[i].data, fr[i].len);
    }
    return k;
}

/* A message type the node sends. */
typedef struct {
    uint16_t type_id;
    uint16_t crc_seed;
    uint8_t priority;
} tx_type_t;

/* NodeStatus among the classic output frames' indexes: no frame has this one. */
#define OUT_STATUS UINT_MAX
#if LANDD_DC_TX_PAYLOAD_MAX > NODE_DC_STATUS_BYTES
#define OUT_PAYLOAD_MAX LANDD_DC_TX_PAYLOAD_MAX
#else
#define OUT_PAYLOAD_MAX NODE_DC_STATUS_BYTES
#endif

void node_dc_status_payload(const node_t *n, uint64_t t_us, uint8_t out[NODE_DC_STATUS_BYTES])
{
    const uint32_t uptime = (uint32_t)((t_us >= n->start_us) ? ((t_us - n->start_us) / 1000000u) : 0u);
    uint8_t health = NODE_DC_HEALTH_OK;
    if (n->waits_checked && (n->disarm_waits != 0u)) {
        health = NODE_DC_HEALTH_ERROR; /* a required group never came: auto-disarm is off */
    } else if ((n->counters.lost_groups & LANDD_REQUIRED_GROUPS) != 0u) {
        health = NODE_DC_HEALTH_WARNING;
    } else {
        /* every required group fresh */
    }
    for (unsigned i = 0u; i < STATUS_UPTIME_BYTES; i++) {
        out[i] = (uint8_t)(uptime >> (8u * i));
    }
    /* health in bits 7-6; mode OPERATIONAL is 0 (bits 5-3) and sub_mode 0 (bits 2-0) */
    out[4] = (uint8_t)(health << STATUS_HEALTH_SHIFT);
    const uint16_t vendor = (uint16_t)n->counters.lost_groups;
    out[5] = (uint8_t)(vendor & 0xFFu);
    out[6] = (uint8_t)(vendor >> 8u);
}

/* The message that goes with `frame` (a classic output frame's index, or OUT_STATUS) as of
 * t_us, split into frames with the next transfer ID of its type: one send path for all. */
static size_t message(node_dc_t *dc, const node_t *n, unsigned frame, uint64_t t_us, node_frame_t *frames,
                      size_t max)
{
    static const tx_type_t status_tx = {NODE_DC_STATUS_TYPE_ID, NODE_DC_STATUS_CRC_SEED, NODE_DC_STATUS_PRIORITY};
#if defined(LANDD_FRAME_LAND_STATE) && defined(LANDD_DC_OUT_LAND_STATE_TYPE_ID)
    static const tx_type_t land_state_tx = {LANDD_DC_OUT_LAND_STATE_TYPE_ID, LANDD_DC_OUT_LAND_STATE_CRC_SEED,
                                            LANDD_DC_OUT_LAND_STATE_PRIORITY};
#endif
#if defined(LANDD_FRAME_DISARM) && defined(LANDD_DC_OUT_DISARM_TYPE_ID)
    static const tx_type_t disarm_tx = {LANDD_DC_OUT_DISARM_TYPE_ID, LANDD_DC_OUT_DISARM_CRC_SEED,
                                        LANDD_DC_OUT_DISARM_PRIORITY};
#endif
    uint8_t buf[OUT_PAYLOAD_MAX];
    size_t len = 0u;
    const tx_type_t *ty = NULL;
    uint8_t *tid = NULL;
    if (frame == OUT_STATUS) {
        node_dc_status_payload(n, t_us, buf);
        len = NODE_DC_STATUS_BYTES;
        ty = &status_tx;
        tid = &dc->tid_status;
    }
#if defined(LANDD_FRAME_LAND_STATE) && defined(LANDD_DC_OUT_LAND_STATE_TYPE_ID)
    if (frame == (unsigned)LANDD_FRAME_LAND_STATE) {
        const uint32_t s = n->out.states;
        landd_dc_land_state_t m;
        m.ground_contact = (s & LANDD_STATE_GROUND_CONTACT) != 0u;
        m.maybe_landed = (s & LANDD_STATE_MAYBE_LANDED) != 0u;
        m.landed = (s & LANDD_STATE_LANDED) != 0u;
        m.freefall = (s & LANDD_STATE_FREEFALL) != 0u;
        m.in_ground_effect = (s & LANDD_STATE_IN_GROUND_EFFECT) != 0u;
        m.disarm_request = (s & LANDD_STATE_DISARM_REQUEST) != 0u;
        m.conditions = (uint16_t)n->out.conditions;
        m.lost_groups = (uint16_t)n->counters.lost_groups;
        m.disarm_waits = (uint16_t)n->disarm_waits;
        len = landd_dc_encode_land_state(&m, buf);
        ty = &land_state_tx;
        tid = &dc->tid_land_state;
    }
#endif
#if defined(LANDD_FRAME_DISARM) && defined(LANDD_DC_OUT_DISARM_TYPE_ID)
    if (frame == (unsigned)LANDD_FRAME_DISARM) {
        const landd_dc_disarm_t m = {.reason = 1u}; /* REASON_LANDED: the only one */
        len = landd_dc_encode_disarm(&m, buf);
        ty = &disarm_tx;
        tid = &dc->tid_disarm;
    }
#endif
    if (ty == NULL) {
        return 0u; /* a frame with no DroneCAN twin */
    }
    const dronecan_id_t id = {.priority = ty->priority, .type_id = ty->type_id, .source = dc->node_id};
    const size_t k = node_dc_split(&id, *tid, ty->crc_seed, buf, len, t_us, frames, max);
    if (k > 0u) {
        /* Per type, whether or not the port then gets it out: a receiver sees a gap, not a repeat. */
        *tid = (uint8_t)((*tid + 1u) % DRONECAN_TRANSFER_ID_MODULO);
    }
    return k;
}

size_t node_dc_output(node_dc_t *dc, const node_t *n, unsigned frame, node_frame_t *frames, size_t max)
{
    if (!dc->on || (frame == OUT_STATUS)) {
        return 0u;
    }
    return message(dc, n, frame, n->last_step_us, frames, max);
}

size_t node_dc_status(node_dc_t *dc, const node_t *n, uint64_t t_us, node_frame_t *frames, size_t max)
{
    if (!dc->on || (dc->status_started && (t_us < dc->status_due_us))) {
        return 0u;
    }
    /* A steady 1 Hz from the last due time; after a gap, a period from now. */
    uint64_t next = t_us + NODE_DC_STATUS_PERIOD_US;
    if (dc->status_started && ((dc->status_due_us + NODE_DC_STATUS_PERIOD_US) > t_us)) {
        next = dc->status_due_us + NODE_DC_STATUS_PERIOD_US;
    }
    dc->status_due_us = next;
    dc->status_started = true;
    return message(dc, n, OUT_STATUS, t_us, frames, max);
}
#else
typedef int node_dc_out_absent_t; /* ISO C wants a translation unit not empty */
#endif
