/*
 * The node's DroneCAN services (UAVCAN v0 uavcan.protocol.*), served to requests addressed
 * to this node; a request for another node is counted by the transport (not_for_us) and
 * ignored. Hand-written serialisation (the types carry unions, which the generator does not
 * take), checked byte for byte against the dronecan package (tests/dronecan/test_services.py).
 * A response goes back with the request's priority and transfer ID.
 *
 *   GetNodeInfo (1)    NodeStatus as now, software version from the generator's
 *                      LANDD_GEN_VERSION, the port's unique ID (zero when it has none),
 *                      name NODE_DC_NAME.
 *   param.GetSet (11)  by name when the request has one, else by index: landd's parameters
 *                      with value, default, min and max (float parameters as real_value,
 *                      int and bool as integer_value). A set (a value in the request) goes
 *                      the node loop's way: the core's check, store first, apply second
 *                      (node_loop_param_set); a refused one is answered with the value in
 *                      effect, unchanged. An unknown name or index: empty value and name.
 *   param.ExecuteOpcode (10)  SAVE writes the store (it already holds every set: a no-op
 *                      in effect), ERASE leaves a store with no parameter, which a restart
 *                      loads; ok false without a store or when it fails.
 *   RestartNode (5)    granted only with the magic number, while the vehicle is known to be
 *                      disarmed (param_proto_disarmed) and the port has a restart hook; the
 *                      response goes out before the hook runs.
 */
#ifndef LANDD_NODE_DC_SVC_H
#define LANDD_NODE_DC_SVC_H

#include "node_loop.h"

#ifdef __cplusplus
extern "C" {
#endif

#define NODE_DC_NAME "org.landd.detector"

#define NODE_DC_SRV_GET_NODE_INFO 1u
#define NODE_DC_SRV_RESTART_NODE 5u
#define NODE_DC_SRV_EXECUTE_OPCODE 10u
#define NODE_DC_SRV_GET_SET 11u
#define NODE_DC_N_SERVICES 4u

/* The transfer CRC's seeds, from each type's DSDL signature (the test checks them). */
#define NODE_DC_GET_NODE_INFO_CRC_SEED 0xD9A7u
#define NODE_DC_RESTART_NODE_CRC_SEED 0x1F7Fu
#define NODE_DC_EXECUTE_OPCODE_CRC_SEED 0xD7D4u
#define NODE_DC_GET_SET_CRC_SEED 0xFB10u

/* The longest request kept: GetSet with an int64 value and a 92-byte name (a string value,
 * which no landd parameter takes, is longer: counted as oversize). */
#define NODE_DC_GET_SET_NAME_MAX 92u
#define NODE_DC_GET_SET_REQUEST_MAX (2u + 8u + NODE_DC_GET_SET_NAME_MAX)
#define NODE_DC_RESPONSE_MAX 140u
#define NODE_DC_RESTART_MAGIC 0xACCE551B1EULL
#define NODE_DC_UNIQUE_ID_BYTES 16u

#if LANDD_HAS_DRONECAN
#if NODE_DC_GET_SET_REQUEST_MAX > LANDD_DC_RX_PAYLOAD_MAX
#error "a GetSet request would not fit a reassembly session (LANDD_DC_RX_PAYLOAD_MAX)"
#endif
extern const landd_dc_type_t node_dc_services[NODE_DC_N_SERVICES];

/* Serves l->dc.request (node_dc_frame returned NODE_DC_SERVICE): answers through the port. */
void node_dc_serve(node_loop_t *l);
#endif

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_DC_SVC_H */
