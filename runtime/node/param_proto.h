/*
 * The CAN parameter protocol, node side (spec/frames.yaml param_protocol; IDs, codes and
 * layout in gen/landd_param_proto.h). Pure: no OS call, no bus, no state of its own;
 * node_loop.c receives the request, persists an accepted set in the parameter store
 * (param_blob.h, through the port) and sends the reply; tests drive it with packed requests.
 *
 * Safety: a set is decided with the core's own validation, on the detector itself without
 * changing it (landd_check_param: finite, range, integer, every cross-parameter rule), and only while the
 * latest vehicle_status is fresh, good and says disarmed. Parameters never change under an
 * armed vehicle, so a change cannot make the node disarm one (COM_DISARM_LAND lowered
 * while landed, a landed condition widened in flight); the node's own disarm checks
 * (node.h) stay as they are. A set is applied only after the store holds it.
 *
 * A passive node serves no request: while the node's link can only listen (a listen-only
 * channel, node_loop_set_passive), a request is neither judged nor answered, and a set is
 * neither applied nor saved; the node counts it (NODE_EV_PARAM_UNSERVED). A change nobody
 * can be told about is not made: to the requester the node is absent (its request times
 * out), and it can repeat the request once the node transmits again.
 *
 * Index LANDD_N_PARAMS (PARAM_BLOB_NODE_ID_INDEX), right after the detector's parameters, is
 * the node-level setting CANNODE_NODE_ID (param_blob.h), its check byte and get_by_name CRC
 * those of its name like any parameter's: read as the value the store holds (or the
 * platform's default), set with the same rules (disarmed, a store, param_blob_check_node_id
 * for its range), in effect from the node's next start.
 */
#ifndef LANDD_PARAM_PROTO_H_RUNTIME
#define LANDD_PARAM_PROTO_H_RUNTIME

#include <stdbool.h>
#include <stdint.h>

#include "landd.h"
#include "landd_param_proto.h"
#include "param_blob.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    PARAM_PROTO_REPLY = 0, /* send reply as it is */
    PARAM_PROTO_SET        /* persist set (store), then param_proto_commit() or _refuse(STORE_FAILED) */
} param_proto_action_t;

typedef struct {
    unsigned index;
    float value;
} param_proto_set_t;

/* The vehicle is known to be disarmed at now_us: vehicle_status fresh, armed good and 0
 * (the core's landd_fresh_groups and landd_input_good: the freshness the step uses). */
bool param_proto_disarmed(const landd_inputs_t *in, uint64_t now_us);

/* Decides one request (data[0, len)); fills reply[LANDD_PP_DLC]. For an accepted set
 * returns PARAM_PROTO_SET with *set filled and the reply already carrying the new value.
 * d is only read: a set is judged by landd_check_param, no trial copy of the detector.
 * node_id is CANNODE_NODE_ID's value as the store holds it (the pending one). */
param_proto_action_t param_proto_handle(const landd_t *d, uint8_t node_id, bool disarmed, bool have_store,
                                        const uint8_t *data, uint8_t len, uint8_t reply[LANDD_PP_DLC],
                                        param_proto_set_t *set);

/* The value a request's index reads: parameter index of d, or node_id for CANNODE_NODE_ID. */
float param_proto_value(const landd_t *d, uint8_t node_id, unsigned index);

/* The CRC-32 of parameter index's name (the CAN protocol's get_by_name key and check byte),
 * CANNODE_NODE_ID's included. */
uint32_t param_proto_name_crc(unsigned index);

/* Applies an accepted (and persisted) set of a detector parameter to d; false if it no
 * longer passes (cannot happen when d did not change since param_proto_handle), or for
 * CANNODE_NODE_ID, which the node loop keeps (not d). */
bool param_proto_commit(landd_t *d, const param_proto_set_t *set);

/* Turns a prepared reply into a refusal with status (the value becomes the one in effect). */
void param_proto_refuse(const landd_t *d, uint8_t node_id, uint8_t reply[LANDD_PP_DLC], uint8_t status);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_PARAM_PROTO_H_RUNTIME */
