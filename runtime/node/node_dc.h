/*
 * The node's DroneCAN (UAVCAN v0) intake: extended frames in, input samples out.
 * node_loop.c hands it every 29-bit frame that is not one of the spec's own classic frames
 * (spec/frames.yaml may give a frame an extended ID; those stay classic) once DroneCAN is
 * on (node_loop_dronecan(), a node ID 1..127). Off, the node is exactly the classic node. A
 * spec without spec/dronecan.yaml builds it too (LANDD_HAS_DRONECAN 0): always off.
 *
 * A frame goes to the transport (runtime/dronecan/dronecan_transport.h), which counts every
 * rejected frame by cause; a whole message transfer goes to each binding of its type in
 * gen/landd_dronecan.h (landd_dc_inputs[]), a binding with a source_node taking that node's
 * messages only; the values reach the inputs through the core's whole-sample write, as a
 * classic frame's do, stamped with the receive time of the transfer's last frame.
 *
 * Not available: a decoder writes NaN for a signal the message does not carry now (a
 * velocity without a 3D fix) or never carries (ArmingStatus fills only `armed` of
 * vehicle_status). Those signals are stored as lost, not kept from an earlier sample: the
 * write stamps the whole group, so a value left in place would look as fresh as the bound
 * ones. The detector sees them as lost, and the conditions' on_lost decide (spec/inputs.yaml);
 * a group fed by a classic frame and a DroneCAN message takes each sample whole, the latest
 * wins. Any other value the core refuses (out of range, not a bool) drops the whole sample,
 * counted as `rejected_value`, as a classic frame out of range is.
 *
 * The step trigger: a sample of the group LANDD_NODE_STEP_FRAME fills (local velocity, from
 * Fix2 in the shipped spec) steps the detector, as that classic frame does.
 */
#ifndef LANDD_NODE_DC_H
#define LANDD_NODE_DC_H

#include <stdbool.h>
#include <stdint.h>

#include "landd_frames.h"
#include "node.h"
#if LANDD_HAS_DRONECAN
#include "dronecan_transport.h"
#include "landd_dronecan.h"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* uavcan.protocol.NodeStatus: its type, signature's CRC seed, period, and its priority (low,
 * below landd's own outputs: a status is never urgent). */
#define NODE_DC_STATUS_TYPE_ID 341u
#define NODE_DC_STATUS_CRC_SEED 0xBE5Fu
#define NODE_DC_STATUS_PERIOD_US 1000000u
#define NODE_DC_STATUS_PRIORITY 24u
#define NODE_DC_STATUS_BYTES 7u
#define NODE_DC_HEALTH_OK 0u
#define NODE_DC_HEALTH_WARNING 1u
#define NODE_DC_HEALTH_ERROR 2u
/* The most frames one transfer the node sends takes (a GetSet response, node_dc_svc.h). */
#define NODE_DC_TX_FRAMES_MAX 21u

/* What the platform gives the DroneCAN node besides node_port.h; every hook may be NULL.
 *   unique_id  fills id[16] with the board's unique ID (GetNodeInfo); NULL: all zero.
 *   restart    restarts the node after a granted RestartNode (its response sent first);
 *              returns 0 when it will. NULL: RestartNode is refused. */
typedef struct {
    void *ctx;
    void (*unique_id)(void *ctx, uint8_t id[16]);
    int (*restart)(void *ctx);
} node_dc_port_t;

/* What the intake did with whole transfers (the transport counts the frames it rejects). */
typedef struct {
    uint32_t frames;          /* extended frames handed to the transport */
    uint32_t transfers;       /* whole message transfers of a bound type */
    uint32_t samples;         /* samples written into an input group */
    uint32_t other_source;    /* a binding's source_node filter left the transfer out */
    uint32_t truncated;       /* the payload ends before a bound field */
    uint32_t bad_length;      /* a variable array longer than its DSDL maximum */
    uint32_t rejected_value;  /* the core refused a value: the sample was dropped whole */
    uint32_t requests;        /* service requests to this node served (node_dc_svc.h) */
    uint32_t bad_requests;    /* service requests too short or malformed: answered with nothing */
} node_dc_counters_t;

/* What node_dc_frame found (bits). */
#define NODE_DC_STEP 0x1u     /* a sample of the step trigger's group: step at f->t_us */
#define NODE_DC_SERVICE 0x2u  /* a whole service request for this node: in dc->request */

typedef struct {
    bool on;
    uint8_t node_id;
#if LANDD_HAS_DRONECAN
    dronecan_rx_t rx;
    dronecan_transfer_t request;   /* the last whole transfer: after NODE_DC_SERVICE, the request, until the next frame */
#endif
    node_dc_port_t hooks;
    uint8_t tid_land_state;        /* the next transfer ID of each message the node sends */
    uint8_t tid_disarm;
    uint8_t tid_status;
    uint64_t status_due_us;        /* the next NodeStatus */
    bool status_started;
    node_dc_counters_t counters;
} node_dc_t;

/* Off (node_id 0) or on with node_id (1..127); false for an ID outside 0..127, or any but 0
 * when the spec has no spec/dronecan.yaml (LANDD_HAS_DRONECAN 0). */
bool node_dc_init(node_dc_t *dc, uint8_t node_id);

/* Whether f goes to the DroneCAN intake: DroneCAN on, a 29-bit data frame, and no classic
 * frame of the spec has that ID. */
bool node_dc_takes(const node_dc_t *dc, const node_frame_t *f);

/* One frame for the intake. Returns NODE_DC_* bits: STEP when it completed a sample of the
 * step trigger's group (the caller steps at f->t_us), SERVICE when it completed a service
 * request for this node (the caller serves dc->request, node_dc_svc.h). */
unsigned node_dc_frame(node_dc_t *dc, node_t *n, const node_frame_t *f);

#if LANDD_HAS_DRONECAN
/* Outputs: the DroneCAN message that goes with classic output frame `frame` (land_state:
 * landd.LandState, disarm: landd.DisarmRequest), from the step's state, split into
 * frames[0, max) with the next transfer ID of its type. Returns the frame count, 0 for a
 * frame that has no DroneCAN twin or DroneCAN off. The caller sends it right after the
 * classic frame, on the classic frame's decision (node.h). */
size_t node_dc_output(node_dc_t *dc, const node_t *n, unsigned frame, node_frame_t *frames, size_t max);

/* uavcan.protocol.NodeStatus, when due at t_us (the first step, then every
 * NODE_DC_STATUS_PERIOD_US): uptime, health (ERROR once a required input group has never
 * come NODE_SETTLE_US after start, so auto-disarm is off; WARNING while a required group is
 * lost; else OK), mode OPERATIONAL, the lost groups as the vendor status code. Returns the
 * frame count (0: not due). */
size_t node_dc_status(node_dc_t *dc, const node_t *n, uint64_t t_us, node_frame_t *frames, size_t max);

/* The NodeStatus payload as of now (GetNodeInfo carries it too). */
void node_dc_status_payload(const node_t *n, uint64_t t_us, uint8_t out[NODE_DC_STATUS_BYTES]);

/* A transfer split into node frames stamped t_us: dronecan_tx_message's, as node_frame_t. */
size_t node_dc_split(const dronecan_id_t *id, uint8_t transfer_id, uint16_t crc_seed, const uint8_t *payload,
                     size_t len, uint64_t t_us, node_frame_t *frames, size_t max);
#endif

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_DC_H */
