/*
 * The node's run loop, free of any OS call: what a platform's main() drives.
 *
 * A port (node_port.h) hands every received frame to node_loop_frame() and calls
 * node_loop_poll() whenever it wakes up (a timer, an interrupt, a loop iteration). This
 * file decides everything else, the same on every platform:
 *
 *   - stepping: a good frame of the step trigger (LANDD_NODE_STEP_FRAME, local velocity)
 *     steps the detector at its receive stamp, as PX4 runs its land detector on each
 *     local-position update; when none came for LANDD_NODE_BACKUP_STEP_US, the next
 *     node_loop_poll() steps it (PX4's backup schedule), so a silent estimator still gets
 *     its inputs timed out. node_loop_next_due_us() says when that is, for a port that
 *     sleeps. A step never goes back in time: a frame stamped before the backup step that
 *     preceded it steps at that step's time.
 *   - sending: the frames node_step() decides (node.h) go out through port->send in the
 *     order decided; a failed send is counted, and a disarm stays pending (node_tx_failed).
 *   - DroneCAN (node_dc.h), once on: a 29-bit frame that is not one of the spec's own goes
 *     to the DroneCAN intake, and a sample of the step trigger's group steps as above; a
 *     service request for this node is answered (node_dc_svc.h). Each land_state and
 *     disarm frame sent is followed by its DroneCAN twin (landd.LandState,
 *     landd.DisarmRequest), and a step sends uavcan.protocol.NodeStatus when it is due.
 *   - parameters over CAN (param_proto.h): a set is decided by the core's check on the
 *     detector itself (landd_check_param), stored first (the store's blob holds every
 *     parameter set over CAN so far, param_blob.h), applied second, so what is in effect is
 *     what a restart loads; the reply goes out last. No copy of the detector is made.
 *   - the store at start: node_loop_init() loads it through the port and applies it to the
 *     configured detector as one set, or, when it is damaged or from another build, not at
 *     all (reported through the event hook).
 *
 * Offline front ends (tools/replay.c, the firmware's replay mode) call node_loop_advance()
 * before each frame instead of polling: it runs the backup steps a real clock would have
 * run before that frame, each at its exact due time, so a log replays the same everywhere.
 * A gap in the log longer than NODE_ADVANCE_MAX_STEPS backup periods (longer than the
 * longest dwell one timer can count, LANDD_MAX_DWELL_S: every input has long timed out and
 * every stage the silence started has had its full dwell) costs that many steps and one
 * more at the gap's end, not one step per period, so a timestamp far in the future cannot
 * make a replay run for ever. The periodic frames of the skipped periods are not produced;
 * a chain of several stages that each wait the maximum dwell could still be moving at the
 * skip (no shipped vehicle has dwells of more than seconds).
 *
 * The optional event hook tells the platform what happened (steps, parameter changes, send
 * failures, the store) for its logs; the loop itself never prints. Everything lives in the
 * caller's node_loop_t: no static state, several nodes in one program are independent.
 */
#ifndef LANDD_NODE_LOOP_H
#define LANDD_NODE_LOOP_H

#include <stdbool.h>
#include <stdint.h>

#include "node.h"
#include "node_dc.h"
#include "node_port.h"
#include "param_blob.h"
#include "param_secure.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Backup steps one node_loop_advance() runs at their own times before it skips ahead. */
#define NODE_ADVANCE_MAX_STEPS ((unsigned)((LANDD_MAX_DWELL_US / LANDD_NODE_BACKUP_STEP_US) + 1u))

typedef enum {
    NODE_EV_STEP = 0,          /* a step ran: status, backup; node.out/changed are its result */
    NODE_EV_SENT,              /* frame went out (a step's or a parameter reply) */
    NODE_EV_SEND_FAILED,       /* frame could not be sent: rc is the port's error */
    NODE_EV_RX,                /* frame was received and classified: rx */
    NODE_EV_PARAM_SET,         /* parameter param was set over CAN and stored (param
                                  PARAM_BLOB_NODE_ID_INDEX: CANNODE_NODE_ID, node_loop_node_id) */
    NODE_EV_PARAM_STORE_FAILED, /* a set of param was refused: the store could not save it */
    NODE_EV_PARAM_REFUSED,     /* a request was refused with status pp_status */
    NODE_EV_STORE_LOADED,      /* start: count parameters came from the store */
    NODE_EV_STORE_IGNORED,     /* start: the store was damaged or unusable (why); none applied */
    NODE_EV_PARAM_UNSERVED,    /* a request came while the link is passive: not served (param) */
    NODE_EV_N_KINDS
} node_event_kind_t;

typedef struct {
    node_event_kind_t kind;
    uint64_t t_us;
    const node_frame_t *frame; /* SENT, SEND_FAILED, RX */
    int rc;                    /* SEND_FAILED */
    node_rx_t rx;              /* RX */
    bool backup;               /* STEP */
    landd_status_t status;     /* STEP */
    unsigned param;            /* PARAM_*: its index */
    uint8_t pp_status;         /* PARAM_REFUSED, PARAM_STORE_FAILED */
    unsigned count;            /* STORE_LOADED */
    const char *why;           /* STORE_IGNORED */
} node_event_t;

typedef void (*node_event_fn)(void *ctx, const node_event_t *e);

typedef struct {
    node_t node;
    const node_port_t *port;
    node_event_fn on_event; /* NULL: no events */
    void *event_ctx;
    uint64_t armed_from_us; /* the backup timer's base until the first step */
    uint32_t store_mask;    /* parameters set over CAN so far: what the store holds */
    bool passive;           /* the port's link only listens (node_loop_set_passive) */
    node_dc_t dc;           /* DroneCAN (node_dc.h): off until node_loop_dronecan() */
    param_blob_node_t stored; /* the node-level settings the store holds (CANNODE_NODE_ID) */
    uint8_t node_id_default;  /* CANNODE_NODE_ID when the store holds none */
    uint8_t blob[PARAM_BLOB_MAX];
    param_secure_t *secure; /* NULL: sets unsecured; else param_secure.h (node_loop_set_secure) */
} node_loop_t;

/* Loads the store through the port (if it has one) into det, then node_init() at
 * port->now_us(). det is the caller's detector with its vehicle and parameters set (spec
 * defaults, then the platform's own configuration): the loop runs it in place (the store's
 * values and later sets over CAN change it), so it must outlive the loop. */
void node_loop_init(node_loop_t *l, const node_port_t *port, landd_t *det, node_event_fn on_event, void *event_ctx);

/* One received frame, stamped f->t_us. Steps (and sends) when it is a good trigger frame;
 * answers it when it is a parameter request. */
void node_loop_frame(node_loop_t *l, const node_frame_t *f);

/* The backup step, if it is due at port->now_us(); true when it stepped (a timer-driven
 * port re-arms from that step, as it does after a trigger step). */
bool node_loop_poll(node_loop_t *l);

/* The port's link can receive but not transmit (a listen-only channel), or can again. A
 * passive node serves no parameter request (param_proto.h): each one is reported as
 * NODE_EV_PARAM_UNSERVED, nothing judged, applied, saved or answered. */
void node_loop_set_passive(node_loop_t *l, bool passive);

/* DroneCAN on with node_id (1..127), or off (0): 29-bit frames that are not the spec's
 * own then go to the DroneCAN intake (node_dc.h). Call after node_loop_init(). False for
 * an ID above 127 (DroneCAN stays off). */
bool node_loop_dronecan(node_loop_t *l, uint8_t node_id);

/* CANNODE_NODE_ID (param_blob.h), the DroneCAN node ID a node starts with: the store's
 * value, or default_id (set by node_loop_node_id_default; 0 until then) when the store holds
 * none. Set over CAN (either parameter protocol, index PARAM_BLOB_NODE_ID_INDEX) it changes
 * the store, not the running node: the platform reads it at start and passes it to
 * node_loop_dronecan() (0: stays classic), so a new ID takes effect at the next start. */
uint8_t node_loop_node_id(const node_loop_t *l);

/* The platform's CANNODE_NODE_ID when the store holds none (the firmware's build setting
 * LANDD_FW_NODE_ID; 0 on Linux, where --node-id overrides both); GetSet reports it as the
 * default. */
void node_loop_node_id_default(node_loop_t *l, uint8_t default_id);

/* The DroneCAN node's platform hooks (node_dc.h: unique ID, restart); NULL: none. */
void node_loop_dronecan_port(node_loop_t *l, const node_dc_port_t *hooks);

/* Sets parameter index to value the way a CAN parameter request does (param_proto.h: the
 * core's check, only while disarmed, stored first, applied second; events as for a
 * request); index PARAM_BLOB_NODE_ID_INDEX is CANNODE_NODE_ID (stored, in effect at the next
 * start). Returns its LANDD_PP_* status (LANDD_PP_OK: set, stored and in effect).
 * Refused (LANDD_PP_REFUSED_NO_KEY) while sets are secured: those come only through
 * param_secure. */
uint8_t node_loop_param_set(node_loop_t *l, unsigned index, float value, uint64_t t_us);

/* Writes the store now: every parameter and node setting set so far, or none (erase: a
 * restart then loads the configured values and the default node ID). False without a store or when saving failed. */
bool node_loop_store_save(node_loop_t *l, bool erase);

/* Secures parameter sets (param_secure.h) from now on, with s initialised by the caller
 * (param_secure_init). A set is then served only once its authentication frame verifies,
 * and its reply is followed by the node's own. NULL: unsecured again. */
#if PARAM_SECURE_CODE /* a build with LANDD_SECURE_SETS=0 has no secured path to attach */
void node_loop_set_secure(node_loop_t *l, param_secure_t *s);
#endif

/* When the next backup step is due (port clock), if no trigger frame comes first. */
uint64_t node_loop_next_due_us(const node_loop_t *l);

/* Offline: runs every backup step due at or before t_us, each at its due time. */
void node_loop_advance(node_loop_t *l, uint64_t t_us);

/* node_loop_advance() in slices, for a port that must serve its watchdog in between: runs at
 * most budget of the steps node_loop_advance(l, t_us) would run; *done counts the steps of
 * this catch-up so far (0 before its first slice). Returns true when none is left. Slices
 * with the same t_us until true run exactly node_loop_advance(l, t_us)'s steps, with the
 * same skip after NODE_ADVANCE_MAX_STEPS. */
bool node_loop_advance_part(node_loop_t *l, uint64_t t_us, unsigned *done, unsigned budget);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_NODE_LOOP_H */
