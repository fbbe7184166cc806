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

/* What the intake did with whole transfers (the transport counts the frames it rejects). */
typedef struct {
    uint32_t frames;          /* extended frames handed to the transport */
    uint32_t transfers;       /* whole message transfers of a bound type */
    uint32_t samples;         /* samples written into an input group */
    uint32_t other_source;    /* a binding's source_node filter left the transfer out */
    uint32_t truncated;       /* the payload ends before a bound field */
    uint32_t bad_length;      /* a variable array longer than its DSDL maximum */
    uint32_t rejected_value;  /* the core refused a value: the sample was dropped whole */
} node_dc_counters_t;

typedef struct {
    bool on;
    uint8_t node_id;
#if LANDD_HAS_DRONECAN
    dronecan_rx_t rx;
#endif
    node_dc_counters_t counters;
} node_dc_t;

/* Off (node_id 0) or on with node_id (1..127); false for an ID outside 0..127, or any but 0
 * when the spec has no spec/dronecan.yaml (LANDD_HAS_DRONECAN 0). */
bool node_dc_init(node_dc_t *dc, uint8_t node_id);

/* Whether f goes to the DroneCAN intake: DroneCAN on, a 29-bit data frame, and no classic
 * frame of the spec has that ID. */
bool node_dc_takes(const node_dc_t *dc, const node_frame_t *f);

/* One frame for the intake. Returns true when it completed a sample of the step trigger's
 * group (the caller steps at f->t_us). */
bool node_dc_frame(node_dc_t *dc, node_t *n, const node_frame_t *f);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_DC_H */
