/* The node's DroneCAN services: see node_dc_svc.h. */
#include "node_dc_svc.h"

#if LANDD_HAS_DRONECAN
#include <string.h>

#include "param_proto.h"

/* uavcan.protocol.param.Value's union tags; NumericValue's first three are the same. */
#define VALUE_EMPTY_BYTES 0u /* tag 0, empty: no value */
#define VALUE_INTEGER 1u
#define VALUE_REAL 2u
#define VALUE_BOOLEAN 3u
#define VALUE_STRING 4u
#define INT64_BYTES 8u
#define F32_BYTES 4u
#define GET_SET_INDEX_MASK 0x1FFFu
#define GET_SET_TAG_MASK 0x7u
#define GET_SET_TAG_SHIFT 3u  /* the index's top 5 bits sit above the tag in byte 1 */
#define OPCODE_ERASE 1u
#define OPCODE_REQUEST_BYTES 7u   /* uint8 opcode, int48 argument */
#define OPCODE_RESPONSE_BYTES 7u  /* int48 argument, bool ok (the 7th byte's top bit) */
#define RESTART_REQUEST_BYTES 5u
#define BOOL_TOP 0x80u
#define SW_VERSION_BYTES 15u      /* major, minor, optional_field_flags, vcs_commit, image_crc */

#define U32_BYTES 4u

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

/* Each handler writes its response into p (NODE_DC_RESPONSE_MAX bytes, zeroed) and returns
 * its length, 0 for none (a malformed request, counted). */
static size_t get_node_info(node_loop_t *l, const dronecan_transfer_t *t, uint8_t *p)
{
    size_t k = 0u;
    node_dc_status_payload(&l->node, t->time_us, &p[k]);
    k += NODE_DC_STATUS_BYTES;
    p[k] = (uint8_t)LANDD_GEN_VERSION_MAJOR; /* LANDD_GEN_VERSION's first two numbers */
    p[k + 1u] = (uint8_t)LANDD_GEN_VERSION_MINOR;
    k += SW_VERSION_BYTES; /* no optional fields: vcs_commit and image_crc stay 0 */
    k += 2u;               /* hardware version 0.0 */
    if (l->dc.hooks.unique_id != NULL) {
        l->dc.hooks.unique_id(l->dc.hooks.ctx, &p[k]);
    }
    k += NODE_DC_UNIQUE_ID_BYTES;
    k += 1u; /* certificate_of_authenticity: none (its length prefix 0) */
    const size_t name_len = sizeof(NODE_DC_NAME) - 1u;
    (void)memcpy(&p[k], NODE_DC_NAME, name_len); /* the tail array: no length prefix */
    return k + name_len;
}

/* 32-bit words only: the M4 has no 64-bit registers, and every value here fits. */
static uint32_t get_le32(const uint8_t *p)
{
    uint32_t v = 0u;
    for (unsigned i = 0u; i < U32_BYTES; i++) {
        const unsigned shift = 8u * i;
        v |= (uint32_t)p[i] << shift;
    }
    return v;
}

static void put_le32(uint8_t *p, uint32_t v)
{
    for (unsigned i = 0u; i < U32_BYTES; i++) {
        const unsigned shift = 8u * i;
        p[i] = (uint8_t)(v >> shift);
    }
}

/* int64 and float through int32, never a 64-bit conversion: libgcc does those in double,
 * which the M4 build must not pull in (make cross). No landd parameter's range comes near
 * 2^31, so a value beyond it is clamped there and refused by the range check. */
#define I32_EDGE 2147483648.0f
#define SIGN_WORD 0xFFFFFFFFu

/* An int64 as its low and high words: within int32 when the high word is the low word's
 * sign extension, else beyond it on the high word's side. */
static float float_of_int64(const uint8_t *p)
{
    const uint32_t lo = get_le32(p);
    const uint32_t hi = get_le32(&p[U32_BYTES]);
    const uint32_t ext = ((lo & 0x80000000u) != 0u) ? SIGN_WORD : 0u;
    if (hi != ext) {
        return ((hi & 0x80000000u) != 0u) ? -I32_EDGE : I32_EDGE;
    }
    /* the low word as int32 without an implementation-defined conversion */
    const uint32_t low31 = lo & 0x7FFFFFFFu;
    int32_t v = (int32_t)low31;
    if ((lo & 0x80000000u) != 0u) {
        v = (v - INT32_MAX) - 1; /* lo - 2^32, within int32 */
    }
    return (float)v;
}

static int32_t int32_of_float(float v)
{
    if (v >= I32_EDGE) {
        return INT32_MAX;
    }
    if (v <= -I32_EDGE) {
        return INT32_MIN;
    }
    return (int32_t)v;
}

/* A parameter value in its DroneCAN form (Value or NumericValue, whose numeric tags agree),
 * the void bits before the tag zero: tag byte then the value; returns the bytes. */
static size_t put_value(uint8_t *p, uint8_t type, float v)
{
    if (type == (uint8_t)LANDD_PTYPE_FLOAT) {
        p[0] = VALUE_REAL;
        put_le32(&p[1], landd_f32_bits(v));
        return 1u + F32_BYTES;
    }
    p[0] = VALUE_INTEGER;
    const int32_t i = int32_of_float(v);
    put_le32(&p[1], (uint32_t)i);
    (void)memset(&p[1u + U32_BYTES], (i < 0) ? (int)UINT8_MAX : 0, U32_BYTES); /* the sign extension */
    return 1u + INT64_BYTES;
}

static int find_param_name(const uint8_t *name, size_t len)
{
    for (unsigned i = 0u; i <= (unsigned)landd_spec.n_params; i++) {
        /* after the detector's parameters, the node's own setting (param_blob.h) */
        const char *pn = (i < (unsigned)landd_spec.n_params) ? landd_spec.params[i].name : PARAM_BLOB_NODE_ID_NAME;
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

#define GET_SET_VALUES 4u /* value, default, max, min */

static size_t get_set(node_loop_t *l, const dronecan_transfer_t *t, uint8_t *p)
{
    const uint8_t *q = t->payload;
    unsigned index = (unsigned)q[0] | ((unsigned)(q[1] >> GET_SET_TAG_SHIFT) << 8u);
    index &= GET_SET_INDEX_MASK;
    const uint8_t tag = (uint8_t)(q[1] & GET_SET_TAG_MASK);
    const size_t k = 2u;
    if (tag > VALUE_STRING) {
        svc_count(&l->dc.counters.bad_requests); /* tags 5..7 do not exist */
        return 0u;
    }
    /* The bytes each Value tag's value takes (a string's: its length prefix, counted apart). */
    static const uint8_t value_bytes[VALUE_STRING + 1u] = {VALUE_EMPTY_BYTES, INT64_BYTES, F32_BYTES, 1u, 1u};
    size_t need = value_bytes[tag];
    if ((tag == VALUE_STRING) && (t->len > k)) {
        need += (size_t)q[k];
    }
    if ((size_t)t->len < (k + need)) {
        svc_count(&l->dc.counters.bad_requests);
        return 0u;
    }
    bool have = true;
    float value = 0.0f;
    if (tag == VALUE_INTEGER) {
        value = float_of_int64(&q[k]);
    } else if (tag == VALUE_REAL) {
        value = landd_f32_from_bits(get_le32(&q[k]));
    } else if (tag == VALUE_BOOLEAN) {
        value = (q[k] != 0u) ? 1.0f : 0.0f;
    } else {
        have = false; /* empty: a get; a string: no landd parameter takes one, answered as a get */
    }
    const size_t name_at = k + need;
    const size_t name_len = (size_t)t->len - name_at;
    int found;
    if (name_len > 0u) {
        found = find_param_name(&q[name_at], name_len);
    } else {
        found = (index <= (unsigned)landd_spec.n_params) ? (int)index : -1; /* the last: CANNODE_NODE_ID */
    }
    if (found < 0) {
        return GET_SET_VALUES; /* value, default, max, min empty (tag 0); no name: not found */
    }
    const unsigned i = (unsigned)found;
    if (have) {
        /* Refused or not, the answer is the value in effect after it. */
        (void)node_loop_param_set(l, i, value, t->time_us);
    }
    /* CANNODE_NODE_ID: the stored (pending) value, the platform's default, its range; the
     * running node keeps the ID it started with (NodeStatus' source) until it restarts. */
    static const landd_param_info_t node_id_info = {.name = PARAM_BLOB_NODE_ID_NAME,
                                                    .unit = "",
                                                    .def = 0.0f, /* the platform's: l->node_id_default */
                                                    .min = (float)PARAM_BLOB_NODE_ID_MIN,
                                                    .max = (float)PARAM_BLOB_NODE_ID_MAX,
                                                    .type = (uint8_t)LANDD_PTYPE_INT};
    const bool is_node = i == PARAM_BLOB_NODE_ID_INDEX;
    const landd_param_info_t *pi = is_node ? &node_id_info : &landd_spec.params[i];
    const float values[GET_SET_VALUES] = {is_node ? (float)node_loop_node_id(l) : landd_get_param(l->node.det, i),
                                          is_node ? (float)l->node_id_default : pi->def, pi->max, pi->min};
    size_t n = 0u;
    for (unsigned v = 0u; v < GET_SET_VALUES; v++) {
        n += put_value(&p[n], pi->type, values[v]);
    }
    /* A build without names (LANDD_NO_NAMES) answers by index only, with no name. */
    size_t pn = (pi->name != NULL) ? strlen(pi->name) : 0u;
    if (pn > NODE_DC_GET_SET_NAME_MAX) {
        pn = NODE_DC_GET_SET_NAME_MAX;
    }
    if (pn > 0u) {
        (void)memcpy(&p[n], pi->name, pn);
    }
    return n + pn;
}

static size_t execute_opcode(node_loop_t *l, const dronecan_transfer_t *t, uint8_t *p)
{
    const uint8_t op = t->payload[0];
    /* an opcode DSDL does not define: not done */
    const bool ok = (op <= OPCODE_ERASE) && node_loop_store_save(l, op == OPCODE_ERASE);
    p[OPCODE_RESPONSE_BYTES - 1u] = ok ? BOOL_TOP : 0u;
    return OPCODE_RESPONSE_BYTES;
}

/* The magic number's 40 bits as a word and a byte, split at compile time. */
#define RESTART_MAGIC_LO ((uint32_t)(NODE_DC_RESTART_MAGIC & 0xFFFFFFFFu))
#define RESTART_MAGIC_HI ((uint8_t)(NODE_DC_RESTART_MAGIC >> 32u))

/* Granted (ok set) or not; a granted restart runs after the response went out. */
static size_t restart_node(node_loop_t *l, const dronecan_transfer_t *t, uint8_t *p)
{
    const bool ok = (get_le32(t->payload) == RESTART_MAGIC_LO) && (t->payload[U32_BYTES] == RESTART_MAGIC_HI) &&
                    param_proto_disarmed(&l->node.in, t->time_us) && (l->dc.hooks.restart != NULL);
    p[0] = ok ? BOOL_TOP : 0u;
    return 1u;
}

typedef size_t (*serve_fn)(node_loop_t *l, const dronecan_transfer_t *t, uint8_t *p);

/* In node_dc_services' order, which the transport's session type indexes: the handlers, and
 * the shortest request each reads (a shorter one is counted in bad_requests, unanswered). */
#define SERVICE_RESTART 1u

void node_dc_serve(node_loop_t *l)
{
    static const serve_fn handlers[NODE_DC_N_SERVICES] = {get_node_info, restart_node, execute_opcode, get_set};
    static const uint8_t min_request[NODE_DC_N_SERVICES] = {0u, RESTART_REQUEST_BYTES, 1u, 2u};
    const dronecan_transfer_t *t = &l->dc.request;
    if (l->passive) {
        return; /* no response could go out: nothing is done (as param_proto.h) */
    }
    svc_count(&l->dc.counters.requests);
    const unsigned k = (unsigned)t->type - (unsigned)l->dc.rx.n_types;
    if (k >= NODE_DC_N_SERVICES) {
        return; /* the transport takes only the types above */
    }
    if (t->len < min_request[k]) {
        svc_count(&l->dc.counters.bad_requests);
        return;
    }
    uint8_t p[NODE_DC_RESPONSE_MAX];
    (void)memset(p, 0, sizeof(p));
    const size_t len = handlers[k](l, t, p);
    if (len == 0u) {
        return;
    }
    /* The response goes back with the request's priority and transfer ID. */
    dronecan_id_t id = t->id;
    id.request = false;
    id.destination = t->id.source;
    id.source = l->dc.node_id;
    node_frame_t frames[NODE_DC_TX_FRAMES_MAX];
    const size_t nf = node_dc_split(&id, t->transfer_id, node_dc_services[k].crc_seed, p, len, t->time_us, frames,
                                    NODE_DC_TX_FRAMES_MAX);
    for (size_t i = 0u; i < nf; i++) {
        if (l->port->send(l->port->ctx, &frames[i]) != 0) {
            node_bus_error(&l->node);
            break; /* the rest of a transfer is worthless without this frame */
        }
    }
    if ((k == SERVICE_RESTART) && (p[0] == BOOL_TOP)) {
        (void)l->dc.hooks.restart(l->dc.hooks.ctx); /* granted: its response is out */
    }
}
#else
typedef int node_dc_svc_absent_t; /* ISO C wants a translation unit not empty */
#endif
