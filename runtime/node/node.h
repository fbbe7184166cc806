/*
 * landd node logic, free of any OS call: frames in, detector steps, frames out.
 * node_loop.c drives it for every platform (node_port.h); tests/node/test_node.c feeds it
 * scripted frames directly.
 *
 * Receiving (node_handle_frame)
 *   Every frame is classified once and counted under one cause: error frame, RTR,
 *   unknown ID (or an output frame's ID), wrong DLC, a value out of range, a value
 *   "not available" (invalid_raw) where the frame does not itself mark the signal
 *   invalid. A bad frame is dropped whole: nothing of it reaches the detector's inputs,
 *   so no state can change because of it (its group simply ages, and the core's loss
 *   handling takes over if the bad frames persist). "Not available" on a signal whose
 *   validity flag in the same frame is false is normal (no airspeed sensor, no range
 *   reading) and the frame is good: the core sees that signal as lost, as it would anyway.
 *   A frame the spec marks end-to-end protected (landd_frame_info_t.e2e) is checked right
 *   after its DLC, before anything of it is decoded; failing the check is a cause of its
 *   own (CRC, repeated, sequence, counter 15), and the frames the counter shows missing
 *   are counted in e2e_lost.
 *
 * Stepping and sending (node_step)
 *   land_state: the first step, every step in which any state bit changes, and
 *   otherwise at its period. node_status, node_health: at their period. disarm: when
 *   disarm_request rises -- and only if the node's own checks pass in that step:
 *     1. the vehicle is armed: the latest vehicle_status was good, is fresh, and says armed;
 *     2. COM_DISARM_LAND > 0;
 *     3. landed has been true without a break for COM_DISARM_LAND seconds, timed here;
 *     4. a take-off has been seen since the node started or last saw the vehicle
 *        disarmed: a step with landed false while armed, once every required input group
 *        (every group not marked `optional: true` in spec/inputs.yaml) has been fresh
 *        without a gap for NODE_SETTLE_US. A required group never received holds auto-
 *        disarm off for good: the node reports it in land_state.disarm_waits and, once,
 *        through waits_announce. An optional group's absence holds nothing back (its
 *        signals are lost, and the conditions' on_lost decide). Landed is false while inputs are
 *        missing (at start-up, after an outage) and for the whole landing sequence
 *        after they come back; none of that is a flight. A first step that finds every
 *        group in keeps the spec's initial states (PX4's: landed): no flight either. NODE_SETTLE_US is longer than
 *        that sequence takes with the default parameters (the multicopter's 8-second
 *        rule included), so a vehicle restarted armed on the ground is never taken for
 *        one that flew; the price is that a flight shorter than that after a node
 *        restart ends without an auto-disarm (the pilot disarms, as with -1).
 *   These repeat what the core's disarm_request already means, on purpose: the disarm
 *   is the one output that acts on the vehicle, so it must not rest on one mechanism.
 *   A rising edge that fails a check stays pending while disarm_request holds and is
 *   sent in the first step in which every check passes.
 */
#ifndef LANDD_NODE_H
#define LANDD_NODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "landd_frames.h"
#include "landd_gen.h"
#include "node_port.h" /* node_frame_t, NODE_FRAME_* flags */

#ifdef __cplusplus
extern "C" {
#endif

/* How long every input must have been fresh before landed false counts as a take-off. */
#define NODE_SETTLE_US 10000000u

/* At most one of each output frame per step. */
#define NODE_MAX_TX LANDD_N_FRAMES

typedef enum {
    NODE_RX_GOOD = 0,
    NODE_RX_ERROR,   /* error frame */
    NODE_RX_RTR,     /* remote request */
    NODE_RX_UNKNOWN, /* no input frame has this ID */
    NODE_RX_DLC,     /* length differs from the spec's DLC */
    NODE_RX_RANGE,   /* a value outside its spec range */
    NODE_RX_INVALID, /* a value "not available" that the frame does not mark invalid */
    NODE_RX_E2E_CRC,      /* protected frame: CRC wrong (corrupted, or another data ID) */
    NODE_RX_E2E_REPEATED, /* protected frame: the counter of the last accepted one again */
    NODE_RX_E2E_SEQUENCE, /* protected frame: counter backwards, or more lost than max_delta allows */
    NODE_RX_E2E_COUNTER,  /* protected frame: counter 15, which no sender sends */
    NODE_RX_N_CAUSES      /* how many there are, not a cause */
} node_rx_t;

#if LANDD_FRAMES_MAX_DLC > NODE_FRAME_MAX_LEN
#error "spec/frames.yaml has a frame longer than node_frame_t carries (NODE_FRAME_MAX_LEN)"
#endif

typedef struct {
    /* The detector: the caller's, configured by it (vehicle, parameters) before node_init and
     * only borrowed here, never copied; the inputs are the node's own. */
    landd_t *det;
    landd_inputs_t in;
    landd_output_t out;      /* of the latest step */
    landd_node_counters_t counters;

    uint64_t start_us;
    uint64_t last_step_us;
    bool stepped;
    uint32_t changed;        /* state bits that changed in the latest step */
    uint32_t transitions;    /* state bit changes since start */
    uint32_t disarms_sent;
    uint32_t disarms_blocked; /* rising edges of disarm_request the checks held back */

    /* Last received frame, for --verbose logging. */
    node_rx_t last_rx;
    int last_frame;          /* LANDD_FRAME_* or -1 */
    uint64_t last_bad_mask;  /* fields of the latest frame that were bad */

    /* Output scheduling. */
    uint64_t next_due_us[LANDD_N_FRAMES];
    uint8_t counter[LANDD_N_FRAMES];

    /* End-to-end protection: the receiver's state per protected input frame, and the
     * E2E counter (0..14) of each protected output frame. */
    landd_e2e_state_t e2e_rx[LANDD_N_FRAMES];
    uint8_t e2e_tx[LANDD_N_FRAMES];

    /* Safety (see the header comment). */
    bool landed_valid;       /* landed_since_us is meaningful */
    uint64_t landed_since_us;
    bool takeoff_seen;
    bool fresh_valid;        /* every group fresh since fresh_since_us */
    uint64_t fresh_since_us;
    bool disarm_pending;
    bool armed;              /* check 1, as of the latest step */
    /* Required groups never received (a bit per group): check 4 cannot pass while any is
     * missing. Sent as node.disarm_waits where spec/frames.yaml has such a field (the
     * shipped spec: land_state bytes 5-6). waits_announce is true in the one step, the first
     * NODE_SETTLE_US or more after start, in which the node first judges that mask and finds
     * it not empty: the moment a port tells its user, once, that auto-disarm is off until
     * those groups come (or are marked optional in the spec). */
    uint32_t disarm_waits;
    bool waits_checked;
    bool waits_announce;
    const char *blocked_by;  /* why the pending disarm was held in the latest step, or NULL */
} node_t;

/* Runs det, the caller's configured detector (vehicle and parameters set), which must outlive
 * the node; clears the inputs and everything else. */
void node_init(node_t *n, landd_t *det, uint64_t now_us);

/* Classifies, counts and (if good) stores one received frame, stamped f->t_us. Returns true
 * when it is a good frame of the step trigger (LANDD_NODE_STEP_FRAME): the caller then steps. */
bool node_handle_frame(node_t *n, const node_frame_t *f);

/* Steps the detector at now_us and fills tx[0, *n_tx) with the frames to send now, stamped
 * now_us (tx must hold NODE_MAX_TX). Returns the core's status (LANDD_ERR_TIME counts a fault). */
landd_status_t node_step(node_t *n, uint64_t now_us, node_frame_t *tx, unsigned *n_tx);

/* The caller could not send tx (bus error): counted; a disarm becomes pending again so
 * that the next step retries it, after the same checks. */
void node_tx_failed(node_t *n, const node_frame_t *tx);

/* f is one of the spec's frames sent on a rising state (the disarm): the one output that acts
 * on the vehicle, kept pending when it cannot be sent and logged by every port. */
bool node_is_disarm(const node_frame_t *f);

/* An error of the bus layer (receive error, interface down): counted in bus_errors. */
void node_bus_error(node_t *n);

/* Writes the names of the condition bits in conds, space separated, into buf. */
void node_condition_names(uint32_t conds, char *buf, size_t len);

/* The name of a cause, for logs ("good", "dlc", ...). */
const char *node_rx_name(node_rx_t r);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_H */
