/* CAN parameter protocol, node side: see param_proto.h. */
#include "param_proto.h"

#include <string.h>

#include "landd_gen.h"

static float pp_get_f32(const uint8_t *p)
{
    const uint32_t u = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
    return landd_f32_from_bits(u);
}

static uint32_t pp_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void pp_put_f32(uint8_t *p, float f)
{
    const uint32_t u = landd_f32_bits(f);
    for (unsigned i = 0; i < 4u; i++) {
        p[i] = (uint8_t)(u >> (8u * i));
    }
}

bool param_proto_disarmed(const landd_inputs_t *in, uint64_t now_us)
{
    float armed = 1.0f;
    const bool fresh = (landd_fresh_groups(&landd_spec, in, now_us) & (1u << LANDD_GROUP_VEHICLE_STATUS)) != 0u;
    return fresh && landd_input_good(in, LANDD_SIG_ARMED, &armed) && (armed == 0.0f);
}

float param_proto_value(const landd_t *d, uint8_t node_id, unsigned index)
{
    if (index == PARAM_BLOB_NODE_ID_INDEX) {
        return (float)node_id;
    }
    return (index < (unsigned)LANDD_N_PARAMS) ? landd_get_param(d, index) : 0.0f;
}

uint32_t param_proto_name_crc(unsigned index)
{
    if (index == PARAM_BLOB_NODE_ID_INDEX) {
        static const char name[] = PARAM_BLOB_NODE_ID_NAME;
        return param_blob_crc32((const uint8_t *)name, sizeof(name) - 1u);
    }
    return (index < (unsigned)LANDD_N_PARAMS) ? landd_pp_name_crc[index] : 0u;
}

void param_proto_refuse(const landd_t *d, uint8_t node_id, uint8_t reply[LANDD_PP_DLC], uint8_t status)
{
    reply[3] = status;
    pp_put_f32(&reply[4], param_proto_value(d, node_id, reply[2]));
}

static uint8_t refusal(landd_status_t st, unsigned rule)
{
    switch (st) {
    case LANDD_ERR_NOT_FINITE:
        return LANDD_PP_REFUSED_NOT_FINITE;
    case LANDD_ERR_RANGE:
        return LANDD_PP_REFUSED_OUT_OF_RANGE;
    case LANDD_ERR_NOT_INTEGER:
        return LANDD_PP_REFUSED_NOT_INTEGER;
    case LANDD_ERR_RULE:
        return (uint8_t)(LANDD_PP_RULE_BASE + rule);
    default:
        return LANDD_PP_REFUSED_BAD_REQUEST;
    }
}

/* The detector's parameters, then the node-level settings (param_blob.h). */
#define PP_N_INDEX ((unsigned)LANDD_N_PARAMS + PARAM_BLOB_N_NODE)

param_proto_action_t param_proto_handle(const landd_t *d, uint8_t node_id, bool disarmed, bool have_store,
                                        const uint8_t *data, uint8_t len, uint8_t reply[LANDD_PP_DLC],
                                        param_proto_set_t *set)
{
    (void)memset(reply, 0, LANDD_PP_DLC);
    if ((data == NULL) || (len != LANDD_PP_DLC)) {
        reply[3] = LANDD_PP_REFUSED_BAD_REQUEST;
        return PARAM_PROTO_REPLY;
    }
    const uint8_t op = data[0];
    reply[0] = op;
    reply[1] = data[1]; /* seq: lets the tool match the reply to its request */
    unsigned index = data[2];
    if (op == LANDD_PP_OP_GET_BY_NAME) {
        const uint32_t crc = pp_get_u32(&data[4]);
        index = PP_N_INDEX;
        for (unsigned i = 0; i < PP_N_INDEX; i++) {
            /* distinct: the generator checks the detector's; CANNODE_NODE_ID's is tested apart */
            if (param_proto_name_crc(i) == crc) {
                index = i;
            }
        }
        if (index >= PP_N_INDEX) {
            reply[2] = data[2];
            reply[3] = LANDD_PP_REFUSED_UNKNOWN_NAME;
            return PARAM_PROTO_REPLY;
        }
    } else if ((op != LANDD_PP_OP_GET) && (op != LANDD_PP_OP_SET)) {
        reply[2] = data[2];
        reply[3] = LANDD_PP_REFUSED_BAD_REQUEST;
        return PARAM_PROTO_REPLY;
    } else {
        /* a get or a set by index: index is data[2] */
    }
    reply[2] = (uint8_t)index;
    if (index >= PP_N_INDEX) {
        reply[3] = LANDD_PP_REFUSED_UNKNOWN_INDEX;
        return PARAM_PROTO_REPLY;
    }
    if ((op != LANDD_PP_OP_GET_BY_NAME) && (data[3] != (uint8_t)(param_proto_name_crc(index) & 0xFFu))) {
        reply[3] = LANDD_PP_REFUSED_NAME_CHECK; /* a tool built from another spec: wrong parameter */
        return PARAM_PROTO_REPLY;
    }
    pp_put_f32(&reply[4], param_proto_value(d, node_id, index));
    if (op != LANDD_PP_OP_SET) {
        reply[3] = LANDD_PP_OK;
        return PARAM_PROTO_REPLY;
    }
    const float value = pp_get_f32(&data[4]);
    /* The value is judged before the vehicle state, so a tool learns a bad value at once. */
    unsigned rule = 0;
    const landd_status_t st =
        (index == PARAM_BLOB_NODE_ID_INDEX) ? param_blob_check_node_id(value) : landd_check_param(d, index, value, &rule);
    if (st != LANDD_OK) {
        reply[3] = refusal(st, rule);
        return PARAM_PROTO_REPLY;
    }
    if (!disarmed) {
        reply[3] = LANDD_PP_REFUSED_NOT_DISARMED;
        return PARAM_PROTO_REPLY;
    }
    if (!have_store) {
        reply[3] = LANDD_PP_REFUSED_NO_STORE;
        return PARAM_PROTO_REPLY;
    }
    reply[3] = LANDD_PP_OK;
    pp_put_f32(&reply[4], value); /* what landd_set_param will store: the value, exactly */
    set->index = index;
    set->value = value;
    return PARAM_PROTO_SET;
}

bool param_proto_commit(landd_t *d, const param_proto_set_t *set)
{
    return (set->index < (unsigned)LANDD_N_PARAMS) && (landd_set_param(d, set->index, set->value, NULL) == LANDD_OK);
}
