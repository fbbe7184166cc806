/* DroneCAN (UAVCAN v0) transport: see dronecan_transport.h for the design notes. */
#include "landd_frames.h"

/* A spec without spec/dronecan.yaml has no DroneCAN side: nothing to build (the node's
 * intake is off, node_dc.h). */
#if LANDD_HAS_DRONECAN
#include "dronecan_transport.h"

#include <string.h>

#define ID_PRIORITY_SHIFT 24u
#define ID_MESSAGE_TYPE_SHIFT 8u
#define ID_SERVICE_TYPE_SHIFT 16u
#define ID_REQUEST_BIT 0x8000u
#define ID_DESTINATION_SHIFT 8u
#define ID_SERVICE_BIT 0x80u
#define ID_NODE_MASK 0x7Fu
#define ID_PRIORITY_MASK 0x1Fu
#define CRC_POLY 0x1021u
#define CRC_TOP 0x8000u

uint32_t dronecan_id_build(const dronecan_id_t *id)
{
    uint32_t v = ((uint32_t)(id->priority & ID_PRIORITY_MASK) << ID_PRIORITY_SHIFT) | (uint32_t)(id->source & ID_NODE_MASK);
    if (id->service) {
        v |= ((uint32_t)(id->type_id & DRONECAN_MAX_SERVICE_TYPE) << ID_SERVICE_TYPE_SHIFT) | ID_SERVICE_BIT |
             (id->request ? ID_REQUEST_BIT : 0u) | ((uint32_t)(id->destination & ID_NODE_MASK) << ID_DESTINATION_SHIFT);
    } else {
        v |= (uint32_t)id->type_id << ID_MESSAGE_TYPE_SHIFT;
    }
    return v & DRONECAN_CAN_ID_MASK;
}

void dronecan_id_parse(uint32_t can_id, dronecan_id_t *id)
{
    id->priority = (uint8_t)((can_id >> ID_PRIORITY_SHIFT) & ID_PRIORITY_MASK);
    id->source = (uint8_t)(can_id & ID_NODE_MASK);
    id->service = (can_id & ID_SERVICE_BIT) != 0u;
    if (id->service) {
        id->type_id = (uint16_t)((can_id >> ID_SERVICE_TYPE_SHIFT) & DRONECAN_MAX_SERVICE_TYPE);
        id->request = (can_id & ID_REQUEST_BIT) != 0u;
        id->destination = (uint8_t)((can_id >> ID_DESTINATION_SHIFT) & ID_NODE_MASK);
    } else {
        id->type_id = (uint16_t)((can_id >> ID_MESSAGE_TYPE_SHIFT) & DRONECAN_MAX_MESSAGE_TYPE);
        id->request = false;
        id->destination = 0u;
    }
}

uint8_t dronecan_tail(bool start, bool end, bool toggle, uint8_t transfer_id)
{
    return (uint8_t)((start ? DRONECAN_TAIL_START : 0u) | (end ? DRONECAN_TAIL_END : 0u) |
                     (toggle ? DRONECAN_TAIL_TOGGLE : 0u) | (transfer_id & DRONECAN_TAIL_TID));
}

uint16_t dronecan_crc16(uint16_t crc, const uint8_t *data, size_t len)
{
    uint16_t c = crc;
    for (size_t i = 0u; i < len; i++) {
        c = (uint16_t)(c ^ ((uint16_t)data[i] << 8u));
        for (unsigned b = 0u; b < 8u; b++) {
            c = ((c & CRC_TOP) != 0u) ? (uint16_t)((uint16_t)(c << 1u) ^ CRC_POLY) : (uint16_t)(c << 1u);
        }
    }
    return c;
}

bool dronecan_rx_init(dronecan_rx_t *rx, uint8_t node_id, const landd_dc_type_t *types, uint8_t n_types,
                      uint64_t timeout_us)
{
    (void)memset(rx, 0, sizeof *rx);
    if (node_id == 0u || node_id > DRONECAN_MAX_NODE_ID || types == NULL || timeout_us == 0u) {
        return false;
    }
    rx->node_id = node_id;
    rx->types = types;
    rx->n_types = n_types;
    rx->timeout_us = timeout_us;
    return true;
}

bool dronecan_rx_services(dronecan_rx_t *rx, const landd_dc_type_t *services, uint8_t n_services)
{
    if ((unsigned)rx->n_types + n_services > UINT8_MAX) {
        return false;
    }
    rx->services = services;
    rx->n_services = (services == NULL) ? 0u : n_services;
    return true;
}

/* The index of type_id in table (n entries), -1 when it is not there. */
static int find_type(const landd_dc_type_t *table, uint8_t n, uint16_t type_id)
{
    for (uint8_t i = 0u; i < n; i++) {
        if (table[i].type_id == type_id) {
            return (int)i;
        }
    }
    return -1;
}

static bool expired(const dronecan_rx_t *rx, const dronecan_session_t *s, uint64_t now_us)
{
    return now_us < s->last_us || now_us - s->last_us > rx->timeout_us;
}

static dronecan_session_t *find_session(dronecan_rx_t *rx, uint8_t type, uint8_t source)
{
    for (size_t i = 0u; i < LANDD_DC_RX_SESSIONS; i++) {
        dronecan_session_t *s = &rx->sessions[i];
        if (s->used && s->type == type && s->source == source) {
            return s;
        }
    }
    return NULL;
}

/* A free session, else the one idle longest among those with no transfer in progress or
 * past the timeout, else none: a partial transfer is never taken over while it may still
 * complete. */
static dronecan_session_t *new_session(dronecan_rx_t *rx, uint64_t now_us, uint8_t type, uint8_t source)
{
    dronecan_session_t *pick = NULL;
    for (size_t i = 0u; i < LANDD_DC_RX_SESSIONS; i++) {
        dronecan_session_t *s = &rx->sessions[i];
        if (!s->used) {
            pick = s;
            break;
        }
        if ((!s->busy || expired(rx, s, now_us)) && (pick == NULL || s->last_us < pick->last_us)) {
            pick = s;
        }
    }
    if (pick != NULL) {
        pick->used = true;
        pick->busy = false;
        pick->type = type;
        pick->source = source;
        pick->last_us = now_us;
    }
    return pick;
}

static dronecan_rx_result_t reject(uint32_t *counter)
{
    if (*counter < UINT32_MAX) {
        (*counter)++;
    }
    return DRONECAN_RX_REJECTED;
}

dronecan_rx_result_t dronecan_rx_frame(dronecan_rx_t *rx, uint64_t now_us, uint32_t can_id, bool extended,
                                       const uint8_t *data, uint8_t len, dronecan_transfer_t *out)
{
    dronecan_rx_rejected_t *rj = &rx->rejected;
    if (!extended) {
        return reject(&rj->not_extended);
    }
    if (len == 0u || len > DRONECAN_FRAME_BYTES) {
        return reject(&rj->malformed);
    }
    dronecan_id_t id;
    dronecan_id_parse(can_id, &id);
    const uint8_t tail = data[len - 1u];
    const bool start = (tail & DRONECAN_TAIL_START) != 0u;
    const bool end = (tail & DRONECAN_TAIL_END) != 0u;
    const bool toggle = (tail & DRONECAN_TAIL_TOGGLE) != 0u;
    const uint8_t tid = (uint8_t)(tail & DRONECAN_TAIL_TID);
    const uint8_t n = (uint8_t)(len - 1u);
    if (id.source == 0u) {
        return reject(&rj->anonymous);
    }
    if (id.source == rx->node_id) {
        return reject(&rj->own_node_id);
    }
    if (id.service && id.destination != rx->node_id) {
        return reject(&rj->not_for_us);
    }
    /* A session's type indexes the message types, then the services past them. */
    const landd_dc_type_t *table = rx->types;
    uint8_t count = rx->n_types;
    uint8_t base = 0u;
    if (id.service) {
        table = rx->services;
        count = id.request ? rx->n_services : 0u; /* a response: this node asks nothing */
        base = rx->n_types;
    }
    const int t = find_type(table, count, id.type_id);
    if (t < 0) {
        return reject(&rj->unknown_type);
    }
    const landd_dc_type_t *info = &table[t];
    const uint8_t type = (uint8_t)(base + (uint8_t)t);
    const uint16_t max_bytes = info->max_bytes;
    if (start && toggle) {         /* a transfer's first frame carries toggle 0 */
        return reject(&rj->toggle);
    }
    dronecan_session_t *s = find_session(rx, type, id.source);
    const uint8_t *payload = data;
    uint16_t size = n;
    if (start && end) {            /* single frame: no CRC */
        if (n > max_bytes) {
            return reject(&rj->oversize);
        }
        if (s != NULL) {
            if (s->busy) {         /* the partial transfer it cuts short is lost */
                s->busy = false;
                (void)reject(&rj->order);
            }
            s->last_us = now_us;
            s->transfer_id = (uint8_t)((tid + 1u) % DRONECAN_TRANSFER_ID_MODULO);
        }
    } else if (start) {
        if (n != DRONECAN_FRAME_DATA) {
            return reject(&rj->malformed);
        }
        if (s == NULL) {
            s = new_session(rx, now_us, type, id.source);
            if (s == NULL) {
                return reject(&rj->no_session);
            }
        } else if (s->busy) {
            (void)reject(&rj->order);
        } else {
            /* an idle session of this type and source: reused */
        }
        s->busy = true;
        s->transfer_id = tid;
        s->priority = id.priority;
        s->toggle = true;
        s->last_us = now_us;
        s->crc = (uint16_t)(data[0] | ((uint16_t)data[1] << 8u));
        s->len = (uint16_t)(n - DRONECAN_CRC_BYTES);
        if (s->len > max_bytes) {
            s->busy = false;
            return reject(&rj->oversize);
        }
        (void)memcpy(s->payload, &data[DRONECAN_CRC_BYTES], s->len);
        return DRONECAN_RX_NONE;
    } else {
        if (s == NULL || !s->busy || s->transfer_id != tid) {
            return reject(&rj->order);
        }
        /* In this order, each ending the transfer: */
        uint32_t *bad = NULL;
        if (expired(rx, s, now_us)) {
            bad = &rj->timeout;
        } else if (toggle != s->toggle) {
            bad = &rj->toggle;
        } else if (!end && n != DRONECAN_FRAME_DATA) {
            bad = &rj->malformed;
        } else if ((size_t)s->len + n > max_bytes) {
            bad = &rj->oversize;
        } else {
            /* the frame continues the transfer */
        }
        if (bad != NULL) {
            s->busy = false;
            return reject(bad);
        }
        (void)memcpy(&s->payload[s->len], data, n);
        s->len = (uint16_t)(s->len + n);
        s->toggle = !s->toggle;
        s->last_us = now_us;
        if (!end) {
            return DRONECAN_RX_NONE;
        }
        s->busy = false;
        s->transfer_id = (uint8_t)((tid + 1u) % DRONECAN_TRANSFER_ID_MODULO);
        if (dronecan_crc16(info->crc_seed, s->payload, s->len) != s->crc) {
            return reject(&rj->crc);
        }
        payload = s->payload;
        size = s->len;
    }
    out->time_us = now_us;
    out->payload = payload;
    out->len = size;
    out->type = type;
    out->transfer_id = tid;
    out->id = id;
    rx->accepted++;
    return DRONECAN_RX_TRANSFER;
}

size_t dronecan_frames_for(size_t len)
{
    return len <= DRONECAN_FRAME_DATA ? 1u : (len + DRONECAN_CRC_BYTES + DRONECAN_FRAME_DATA - 1u) / DRONECAN_FRAME_DATA;
}

size_t dronecan_tx_message(const dronecan_id_t *id, uint8_t transfer_id, uint16_t crc_seed, const uint8_t *payload,
                           size_t len, dronecan_frame_t *frames, size_t max_frames)
{
    const size_t count = dronecan_frames_for(len);
    if (count > max_frames || id->source == 0u || id->source > DRONECAN_MAX_NODE_ID ||
        id->priority > DRONECAN_MAX_PRIORITY ||
        (id->service && (id->destination == 0u || id->destination > DRONECAN_MAX_NODE_ID))) {
        return 0u;
    }
    const uint32_t can_id = dronecan_id_build(id);
    const uint8_t tid = (uint8_t)(transfer_id & DRONECAN_TAIL_TID);
    /* One frame carries the payload alone; several carry the CRC (low byte first), then
     * the payload, 7 bytes a frame but the last; the toggle alternates from 0. */
    uint8_t tail = (uint8_t)(DRONECAN_TAIL_START | tid);
    size_t at = 0u; /* payload bytes placed so far */
    for (size_t f = 0u; f < count; f++) {
        dronecan_frame_t *fr = &frames[f];
        size_t k = 0u;
        if ((f == 0u) && (count > 1u)) {
            const uint16_t crc = dronecan_crc16(crc_seed, payload, len);
            fr->data[0] = (uint8_t)(crc & 0xFFu);
            fr->data[1] = (uint8_t)(crc >> 8u);
            k = DRONECAN_CRC_BYTES;
        }
        size_t take = len - at;
        if (take > DRONECAN_FRAME_DATA - k) {
            take = DRONECAN_FRAME_DATA - k;
        }
        if (take > 0u) {
            (void)memcpy(&fr->data[k], &payload[at], take);
        }
        at += take;
        k += take;
        if (f == count - 1u) {
            tail |= DRONECAN_TAIL_END;
        }
        fr->can_id = can_id;
        fr->data[k] = tail;
        fr->len = (uint8_t)(k + 1u);
        tail = (uint8_t)((tail & (uint8_t)~DRONECAN_TAIL_START) ^ DRONECAN_TAIL_TOGGLE);
    }
    return count;
}
#else
typedef int dronecan_transport_absent_t; /* ISO C wants a translation unit not empty */
#endif
