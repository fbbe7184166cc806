/* The node's DroneCAN services: see node_dc_svc.h. */
#include "node_dc_svc.h"

#if LANDD_HAS_DRONECAN
#include <string.h>

#include "param_proto.h"

/* uavcan.protocol.param.Value's union tags; NumericValue's first three are the same. */
#define VALUE_EMPTY 0u
#define VALUE_INTEGER 1u
#define VALUE_REAL 2u
#define VALUE_BOOLEAN 3u
#define VALUE_STRING 4u
#define INT64_BYTES 8u
#define F32_BYTES 4u
#define GET_SET_INDEX_MASK 0x1FFFu
#define GET_SET_TAG_MASK 0x7u
#define GET_SET_TAG_SHIFT 3u  /* the index's top 5 bits sit above the tag in byte 1 */
#define OPCODE_SAVE 0u
#define OPCODE_ERASE 1u
#define OPCODE_REQUEST_BYTES 7u   /* uint8 opcode, int48 argument */
#define OPCODE_RESPONSE_BYTES 7u  /* int48 argument, bool ok (the 7th byte's top bit) */
#define RESTART_REQUEST_BYTES 5u
#define BOOL_TOP 0x80u
#define SW_VERSION_BYTES 15u      /* major, minor, optional_field_flags, vcs_commit, image_crc */
#define VERSION_PART_MAX 255u

const landd_dc_type_t node_dc_services[NODE_DC_N_SERVICES] = {
    {NODE_DC_SRV_GET_NODE_INFO, NODE_DC_GET_NODE_INFO_CRC_SEED, 0u},
    {NODE_DC_SRV_RESTART_NODE, NODE_DC_RESTART_NODE_CRC_SEED, RESTART_REQUEST_BYTES},
    {NODE_DC_SRV_EXECUTE_OPCODE, NODE_DC_EXECUTE_OPCODE_CRC_SEED, OPCODE_REQUEST_BYTES},
    {NODE_DC_SRV_GET_SET, NODE_DC_GET_SET_CRC_SEED, NODE_DC_GET_SET_REQUEST_MAX},
};

static void svc_count(uint32_t *c)
{
    if (*c < UINT32_MAX) {
        (*c)++;
    }
}

static void respond(node_loop_t *l, const dronecan_transfer_t *t, uint16_t seed, const uint8_t *p, size_t len)
{
    const dronecan_id_t id = {.priority = t->priority, .type_id = t->type_id, .service = true, .request = false,
                              .source = l->dc.node_id, .destination = t->source};
    node_frame_t frames[NODE_DC_TX_FRAMES_MAX];
    const size_t k = node_dc_split(&id, t->transfer_id, seed, p, len, t->time_us, frames, NODE_DC_TX_FRAMES_MAX);
    for (size_t i = 0u; i < k; i++) {
        if (l->port->send(l->port->ctx, &frames[i]) != 0) {
            node_bus_error(&l->node);
            break; /* the rest of a transfer is worthless without this frame */
        }
    }
}

/* "1.2.3" -> 1, 2: the leading numbers of the first two parts. */
static void version_parts(const char *v, uint8_t *major, uint8_t *minor)
{
    unsigned part[2] = {0u, 0u};
    unsigned k = 0u;
    for (const char *c = v; (*c != '\0') && (k < 2u); c++) {
        if ((*c >= '0') && (*c <= '9')) {
            const unsigned d = (unsigned)(*c - '0');
            part[k] = (part[k] > ((VERSION_PART_MAX - d) / 10u)) ? VERSION_PART_MAX : ((part[k] * 10u) + d);
        } else if (*c == '.') {
            k++;
        } else {
            break;
        }
    }
    *major = (uint8_t)part[0];
    *minor = (uint8_t)part[1];
}

static void get_node_info(node_loop_t *l, const dronecan_transfer_t *t)
{
    uint8_t p[NODE_DC_RESPONSE_MAX];
    (void)memset(p, 0, sizeof(p));
    size_t k = 0u;
    node_dc_status_payload(&l->node, t->time_us, &p[k]);
    k += NODE_DC_STATUS_BYTES;
    version_parts(LANDD_GEN_VERSION, &p[k], &p[k + 1u]);
    k += SW_VERSION_BYTES; /* no optional fields: vcs_commit and image_crc stay 0 */
    k += 2u;               /* hardware version 0.0 */
    if (l->dc.hooks.unique_id != NULL) {
        l->dc.hooks.unique_id(l->dc.hooks.ctx, &p[k]);
    }
    k += NODE_DC_UNIQUE_ID_BYTES;
    k += 1u; /* certificate_of_authenticity: none (its length prefix 0) */
    const size_t name_len = sizeof(NODE_DC_NAME) - 1u;
    (void)memcpy(&p[k], NODE_DC_NAME, name_len); /* the tail array: no length prefix */
    k += name_len;
    respond(l, t, NODE_DC_GET_NODE_INFO_CRC_SEED, p, k);
}

static uint64_t get_le(const uint8_t *p, unsigned n)
{
    uint64_t v = 0u;
    for (unsigned i = 0u; i < n; i++) {
        const unsigned shift = 8u * i;
        v |= (uint64_t)p[i] << shift;
    }
    return v;
}

static void put_le(uint8_t *p, uint64_t v, unsigned n)
{
    for (unsigned i = 0u; i < n; i++) {
        const unsigned shift = 8u * i;
        p[i] = (uint8_t)(v >> shift);
    }
}

/* int64 and float through int32, never a 64-bit conversion: libgcc does those in double,
 * which the M4 build must not pull in (make cross). No landd parameter's range comes near
 * 2^31, so a value beyond it is clamped there and refused by the range check. */
#define I32_EDGE 2147483648.0f

static float float_of_int64(uint64_t u)
{
    const int64_t v = (int64_t)u;
    if (v > (int64_t)INT32_MAX) {
        return I32_EDGE;
    }
    if (v < (int64_t)INT32_MIN) {
        return -I32_EDGE;
    }
    return (float)(int32_t)v;
}

static int64_t int64_of_float(float v)
{
    if (v >= I32_EDGE) {
        return (int64_t)INT32_MAX;
    }
    if (v <= -I32_EDGE) {
        return (int64_t)INT32_MIN;
    }
    return (int64_t)(int32_t)v;
}

/* A parameter value in its DroneCAN form (Value or NumericValue, whose numeric tags agree),
 * the void bits before the tag zero: tag byte then the value; returns the bytes. */
static size_t put_value(uint8_t *p, uint8_t type, float v)
{
    if (type == (uint8_t)LANDD_PTYPE_FLOAT) {
        p[0] = VALUE_REAL;
        put_le(&p[1], landd_f32_bits(v), F32_BYTES);
        return 1u + F32_BYTES;
    }
    p[0] = VALUE_INTEGER;
    put_le(&p[1], (uint64_t)int64_of_float(v), INT64_BYTES);
    return 1u + INT64_BYTES;
}

static int find_param_name(const uint8_t *name, size_t len)
{
    for (unsigned i = 0u; i < (unsigned)landd_spec.n_params; i++) {
        const char *pn = landd_spec.params[i].name;
        if ((pn != NULL) && (strlen(pn) == len)) {
            size_t k = 0u;
            while ((k < len) && ((uint8_t)pn[k] == name[k])) {
                k++;
            }
            if (k == len) {
                return (int)i;
            }
        }
    }
    return -1;
}

static void get_set(node_loop_t *l, const dronecan_transfer_t *t)
{
    const uint8_t *q = t->payload;
    if (t->len < 2u) {
        svc_count(&l->dc.counters.bad_requests);
        return;
    }
    unsigned index = (unsigned)q[0] | ((unsigned)(q[1] >> GET_SET_TAG_SHIFT) << 8u);
    index &= GET_SET_INDEX_MASK;
    const uint8_t tag = (uint8_t)(q[1] & GET_SET_TAG_MASK);
    size_t k = 2u;
    bool have = false;
    float value = 0.0f;
    size_t need = 0u;
    if (tag == VALUE_INTEGER) {
        need = INT64_BYTES;
    } else if (tag == VALUE_REAL) {
        need = F32_BYTES;
    } else if (tag == VALUE_BOOLEAN) {
        need = 1u;
    } else if (tag == VALUE_STRING) {
        need = (t->len > k) ? (1u + (size_t)q[k]) : 1u;
    } else if (tag == VALUE_EMPTY) {
        need = 0u;
    } else {
        svc_count(&l->dc.counters.bad_requests); /* tags 5..7 do not exist */
        return;
    }
    if ((size_t)t->len < (k + need)) {
        svc_count(&l->dc.counters.bad_requests);
        return;
    }
    if (tag == VALUE_INTEGER) {
        value = float_of_int64(get_le(&q[k], INT64_BYTES));
        have = true;
    } else if (tag == VALUE_REAL) {
        value = landd_f32_from_bits((uint32_t)get_le(&q[k], F32_BYTES));
        have = true;
    } else if (tag == VALUE_BOOLEAN) {
        value = (q[k] != 0u) ? 1.0f : 0.0f;
        have = true;
    } else {
        /* empty: a get; a string: no landd parameter takes one, answered as a get */
    }
    k += need;
    const size_t name_len = (size_t)t->len - k;
    int found;
    if (name_len > 0u) {
        found = find_param_name(&q[k], name_len);
    } else {
        found = (index < (unsigned)landd_spec.n_params) ? (int)index : -1;
    }
    uint8_t p[NODE_DC_RESPONSE_MAX];
    (void)memset(p, 0, sizeof(p));
    size_t n = 0u;
    if (found < 0) {
        p[0] = VALUE_EMPTY; /* value, default, max, min empty; no name: not found */
        p[1] = VALUE_EMPTY;
        p[2] = VALUE_EMPTY;
        p[3] = VALUE_EMPTY;
        respond(l, t, NODE_DC_GET_SET_CRC_SEED, p, 4u);
        return;
    }
    const unsigned i = (unsigned)found;
    if (have) {
        /* Refused or not, the answer is the value in effect after it. */
        (void)node_loop_param_set(l, i, value, t->time_us);
    }
    const landd_param_info_t *pi = &landd_spec.params[i];
    n += put_value(&p[n], pi->type, landd_get_param(l->node.det, i));
    n += put_value(&p[n], pi->type, pi->def);
    n += put_value(&p[n], pi->type, pi->max);
    n += put_value(&p[n], pi->type, pi->min);
    /* A build without names (LANDD_NO_NAMES) answers by index only, with no name. */
    const size_t pn = (pi->name != NULL) ? strlen(pi->name) : 0u;
    if (pn > 0u) {
        (void)memcpy(&p[n], pi->name, (pn > NODE_DC_GET_SET_NAME_MAX) ? NODE_DC_GET_SET_NAME_MAX : pn);
    }
    n += (pn > NODE_DC_GET_SET_NAME_MAX) ? NODE_DC_GET_SET_NAME_MAX : pn;
    respond(l, t, NODE_DC_GET_SET_CRC_SEED, p, n);
}

static void execute_opcode(node_loop_t *l, const dronecan_transfer_t *t)
{
    if (t->len < 1u) {
        svc_count(&l->dc.counters.bad_requests);
        return;
    }
    bool ok = false;
    if (t->payload[0] == OPCODE_SAVE) {
        ok = node_loop_store_save(l, false);
    } else if (t->payload[0] == OPCODE_ERASE) {
        ok = node_loop_store_save(l, true);
    } else {
        /* an opcode DSDL does not define: not done */
    }
    uint8_t p[OPCODE_RESPONSE_BYTES];
    (void)memset(p, 0, sizeof(p));
    p[6] = ok ? BOOL_TOP : 0u;
    respond(l, t, NODE_DC_EXECUTE_OPCODE_CRC_SEED, p, sizeof(p));
}

static void restart_node(node_loop_t *l, const dronecan_transfer_t *t)
{
    if (t->len < RESTART_REQUEST_BYTES) {
        svc_count(&l->dc.counters.bad_requests);
        return;
    }
    const bool ok = (get_le(t->payload, RESTART_REQUEST_BYTES) == NODE_DC_RESTART_MAGIC) &&
                    param_proto_disarmed(&l->node.in, t->time_us) && (l->dc.hooks.restart != NULL);
    const uint8_t p[1] = {ok ? BOOL_TOP : 0u};
    respond(l, t, NODE_DC_RESTART_NODE_CRC_SEED, p, sizeof(p));
    if (ok) {
        (void)l->dc.hooks.restart(l->dc.hooks.ctx);
    }
}

void node_dc_serve(node_loop_t *l)
{
    const dronecan_transfer_t t = l->dc.request;
    if (l->passive) {
        return; /* no response could go out: nothing is done (as param_proto.h) */
    }
    svc_count(&l->dc.counters.requests);
    switch (t.type_id) {
    case NODE_DC_SRV_GET_NODE_INFO:
        get_node_info(l, &t);
        break;
    case NODE_DC_SRV_GET_SET:
        get_set(l, &t);
        break;
    case NODE_DC_SRV_EXECUTE_OPCODE:
        execute_opcode(l, &t);
        break;
    case NODE_DC_SRV_RESTART_NODE:
        restart_node(l, &t);
        break;
    default:
        break; /* the transport takes only the types above */
    }
}
#else
typedef int node_dc_svc_absent_t; /* ISO C wants a translation unit not empty */
#endif
