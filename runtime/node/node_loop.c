/* The node's run loop: see node_loop.h. */
#include "node_loop.h"

#include <limits.h>
#include <string.h>

#include "node_dc_svc.h"
#include "param_proto.h"

static void emit_event(const node_loop_t *l, const node_event_t *e)
{
    if (l->on_event != NULL) {
        l->on_event(l->event_ctx, e);
    }
}

static node_event_t event(node_event_kind_t kind, uint64_t t_us)
{
    node_event_t e;
    (void)memset(&e, 0, sizeof(e));
    e.kind = kind;
    e.t_us = t_us;
    return e;
}

static int send_frame(node_loop_t *l, const node_frame_t *f, uint64_t t_us)
{
    const int rc = l->port->send(l->port->ctx, f);
    node_event_t e = event((rc == 0) ? NODE_EV_SENT : NODE_EV_SEND_FAILED, t_us);
    e.frame = f;
    e.rc = rc;
    emit_event(l, &e);
    return rc;
}

/* The DroneCAN message that goes with classic output frame f (node_dc_output), if any:
 * 0, or the first failing send's code. */
static int send_dc_twin(node_loop_t *l, const node_frame_t *f, uint64_t t_us)
{
#if LANDD_HAS_DRONECAN
    const int frame = landd_frame_lookup(f->id, (f->flags & NODE_FRAME_EXT) != 0u);
    if ((frame < 0) || !l->dc.on) {
        return 0;
    }
    node_frame_t frames[NODE_DC_TX_FRAMES_MAX];
    const size_t k = node_dc_output(&l->dc, &l->node, (unsigned)frame, frames, NODE_DC_TX_FRAMES_MAX);
    for (size_t i = 0u; i < k; i++) {
        const int rc = send_frame(l, &frames[i], t_us);
        if (rc != 0) {
            return rc;
        }
    }
#else
    (void)l;
    (void)f;
    (void)t_us;
#endif
    return 0;
}

static void send_dc_status(node_loop_t *l, uint64_t t_us)
{
#if LANDD_HAS_DRONECAN
    node_frame_t frames[NODE_DC_TX_FRAMES_MAX];
    const size_t k = node_dc_status(&l->dc, &l->node, t_us, frames, NODE_DC_TX_FRAMES_MAX);
    for (size_t i = 0u; i < k; i++) {
        const int rc = send_frame(l, &frames[i], t_us);
        if (rc != 0) {
            if (rc != NODE_PORT_LINK_DOWN) {
                node_bus_error(&l->node);
            }
            break;
        }
    }
#else
    (void)l;
    (void)t_us;
#endif
}

static void step_at(node_loop_t *l, uint64_t stamp_us, bool backup)
{
    node_t *n = &l->node;
    uint64_t t_us = stamp_us;
    if (n->stepped && (t_us < n->last_step_us)) {
        t_us = n->last_step_us; /* a frame stamped before the backup step that preceded it */
    }
    node_frame_t tx[NODE_MAX_TX];
    unsigned n_tx = 0;
    const landd_status_t st = node_step(n, t_us, tx, &n_tx);
    for (unsigned i = 0; i < n_tx; i++) {
        int rc;
#if PARAM_SECURE_CODE
        node_frame_t auth;
        const param_secure_out_verdict_t sv = (l->secure != NULL) ? param_secure_sign_output(l->secure, &tx[i], &auth)
                                                                  : PARAM_SECURE_OUT_PLAIN;
        rc = send_frame(l, &tx[i], t_us);
        if ((rc == 0) && (sv == PARAM_SECURE_OUT_FOLLOWED)) {
            rc = send_frame(l, &auth, t_us); /* right behind its frame: the consumer pairs them */
        }
#else
        rc = send_frame(l, &tx[i], t_us);
#endif
        if (rc == 0) {
            rc = send_dc_twin(l, &tx[i], t_us);
        }
        /* While the link is down the periodic frames are simply not sent; a disarm is kept
         * pending (node_tx_failed) and checked again in the next step. A disarm counts as
         * sent only once its DroneCAN twin is out too (when DroneCAN is on): a receiver may
         * listen to either. */
        if ((rc != 0) && ((rc != NODE_PORT_LINK_DOWN) || node_is_disarm(&tx[i]))) {
            node_tx_failed(n, &tx[i]);
        }
    }
    send_dc_status(l, t_us);
    /* The event after the frames: a platform that logs it must not delay the land_state
     * frame on the bus. */
    node_event_t e = event(NODE_EV_STEP, t_us);
    e.backup = backup;
    e.status = st;
    emit_event(l, &e);
}

/* One request in the parameter protocol's layout: judged, an accepted set stored first and
 * applied second, so that what is in effect is what a restart loads; reply filled. */
static void serve_param(node_loop_t *l, const uint8_t *data, uint8_t len, uint64_t t_us, uint8_t reply[LANDD_PP_DLC])
{
    node_t *n = &l->node;
    param_proto_set_t set = {0};
    const bool disarmed = param_proto_disarmed(&n->in, t_us);
    const bool have_store = l->port->store_save != NULL;
    const uint8_t node_id = node_loop_node_id(l);
    if (param_proto_handle(n->det, node_id, disarmed, have_store, data, len, reply, &set) == PARAM_PROTO_SET) {
        const bool is_node = set.index == PARAM_BLOB_NODE_ID_INDEX;
        const uint32_t mask = is_node ? l->store_mask : (l->store_mask | (1u << set.index));
        param_blob_node_t stored = l->stored;
        if (is_node) {
            stored.has_node_id = true;
            stored.node_id = (uint8_t)set.value; /* whole, 0..127: param_blob_check_node_id */
        }
        /* The store gets the set before the detector does: encoded with the new value. A node
         * setting goes only to the store: the running node keeps its ID until it restarts. */
        const size_t blen = param_blob_encode_node(n->det, mask, &stored, is_node ? (unsigned)LANDD_MAX_PARAMS : set.index,
                                                   set.value, l->blob, sizeof(l->blob));
        node_event_t e = event(NODE_EV_PARAM_SET, t_us);
        e.param = set.index;
        if ((blen == 0u) || (l->port->store_save(l->port->ctx, l->blob, blen) != 0)) {
            param_proto_refuse(n->det, node_id, reply, LANDD_PP_REFUSED_STORE_FAILED);
            e.kind = NODE_EV_PARAM_STORE_FAILED;
            e.pp_status = LANDD_PP_REFUSED_STORE_FAILED;
        } else {
            if (!is_node) {
                (void)param_proto_commit(n->det, &set);
            }
            l->store_mask = mask;
            l->stored = stored;
        }
        emit_event(l, &e);
    } else if (reply[3] != LANDD_PP_OK) {
        node_event_t e = event(NODE_EV_PARAM_REFUSED, t_us);
        e.param = reply[2];
        e.pp_status = reply[3];
        emit_event(l, &e);
    } else {
        /* a get: nothing to report */
    }
}

uint8_t node_loop_param_set(node_loop_t *l, unsigned index, float value, uint64_t t_us)
{
    if ((index >= (unsigned)LANDD_N_PARAMS) && (index != PARAM_BLOB_NODE_ID_INDEX)) {
        return LANDD_PP_REFUSED_UNKNOWN_INDEX;
    }
    if (l->secure != NULL) {
        return LANDD_PP_REFUSED_NO_KEY; /* sets are served only through param_secure then */
    }
    uint8_t req[LANDD_PP_DLC];
    const uint32_t u = landd_f32_bits(value);
    req[0] = LANDD_PP_OP_SET;
    req[1] = 0u;
    req[2] = (uint8_t)index;
    req[3] = (uint8_t)(param_proto_name_crc(index) & 0xFFu);
    for (unsigned i = 0u; i < 4u; i++) {
        req[4u + i] = (uint8_t)(u >> (8u * i));
    }
    uint8_t reply[LANDD_PP_DLC];
    serve_param(l, req, LANDD_PP_DLC, t_us, reply);
    return reply[3];
}

bool node_loop_store_save(node_loop_t *l, bool erase)
{
    if (l->port->store_save == NULL) {
        return false;
    }
    /* Erased: a valid store that holds no parameter, so a restart loads the configured ones. */
    const uint32_t mask = erase ? 0u : l->store_mask;
    const param_blob_node_t none = {false, 0u};
    const param_blob_node_t stored = erase ? none : l->stored;
    const size_t len =
        param_blob_encode_node(l->node.det, mask, &stored, LANDD_MAX_PARAMS, 0.0f, l->blob, sizeof(l->blob));
    if ((len == 0u) || (l->port->store_save(l->port->ctx, l->blob, len) != 0)) {
        return false;
    }
    l->store_mask = mask;
    l->stored = stored;
    return true;
}

uint8_t node_loop_node_id(const node_loop_t *l)
{
    return l->stored.has_node_id ? l->stored.node_id : l->node_id_default;
}

void node_loop_node_id_default(node_loop_t *l, uint8_t default_id)
{
    l->node_id_default = default_id;
}

/* A parameter request frame: served, the reply last. */
static void param_request(node_loop_t *l, const node_frame_t *f)
{
    node_t *n = &l->node;
    if (l->passive) {
        /* No reply could go out: a set would be applied and saved unacknowledged, and the
         * requester could not tell it from a lost request (param_proto.h). */
        node_event_t u = event(NODE_EV_PARAM_UNSERVED, f->t_us);
        u.param = (f->len > 2u) ? f->data[2] : 0u;
        emit_event(l, &u);
        return;
    }
    uint8_t reply[LANDD_PP_DLC];
    serve_param(l, f->data, f->len, f->t_us, reply);
    node_frame_t r;
    (void)memset(&r, 0, sizeof(r));
    r.t_us = f->t_us;
    r.id = LANDD_PP_REPLY_ID;
    r.len = LANDD_PP_DLC;
    (void)memcpy(r.data, reply, LANDD_PP_DLC);
    if (send_frame(l, &r, f->t_us) != 0) {
        node_bus_error(n);
    }
#if PARAM_SECURE_CODE
    node_frame_t auth;
    /* Under param_secure every set reaching here was verified: its reply is signed. */
    if ((l->secure != NULL) && (f->data[0] == LANDD_PP_OP_SET) && param_secure_sign_reply(l->secure, &r, &auth) &&
        (send_frame(l, &auth, f->t_us) != 0)) {
        node_bus_error(n);
    }
#endif
}

static void load_store(node_loop_t *l, landd_t *det, uint64_t now_us)
{
    l->store_mask = 0u;
    if (l->port->store_load == NULL) {
        return;
    }
    const long got = l->port->store_load(l->port->ctx, l->blob, sizeof(l->blob));
    if (got == 0) {
        return; /* nothing set over CAN yet */
    }
    node_event_t e = event(NODE_EV_STORE_IGNORED, now_us);
    if (got < 0) {
        e.why = "unreadable";
    } else {
        uint32_t mask = 0;
        const param_blob_status_t st = param_blob_apply_node(l->blob, (size_t)got, det, &mask, &l->stored);
        if (st == PARAM_BLOB_OK) {
            l->store_mask = mask;
            e.kind = NODE_EV_STORE_LOADED;
            for (uint32_t m = mask; m != 0u; m &= m - 1u) {
                e.count++;
            }
            e.count += l->stored.has_node_id ? 1u : 0u;
        } else {
            e.why = param_blob_status_name(st);
        }
    }
    emit_event(l, &e);
}

void node_loop_init(node_loop_t *l, const node_port_t *port, landd_t *det, node_event_fn on_event, void *event_ctx)
{
    (void)memset(l, 0, sizeof(*l));
    l->port = port;
    l->on_event = on_event;
    l->event_ctx = event_ctx;
    const uint64_t now = port->now_us(port->ctx);
    /* det is the one detector; the store is applied to it before the node starts. */
    load_store(l, det, now);
    node_init(&l->node, det, now);
    l->armed_from_us = now;
}

#if PARAM_SECURE_CODE
/* A secured set request or authentication frame (param_secure.h): held, refused, or served. */
static void secure_frame(node_loop_t *l, const node_frame_t *f)
{
    node_frame_t out;
    const param_secure_verdict_t v = param_secure_frame(l->secure, f, LANDD_PP_REFUSED_NO_KEY, &out);
    if (v == PARAM_SECURE_SERVE) {
        param_request(l, &out);
    } else if ((v == PARAM_SECURE_REPLY) && !l->passive && (send_frame(l, &out, f->t_us) != 0)) {
        node_bus_error(&l->node);
    } else {
        /* held, or refused and counted by param_secure */
    }
}
#endif

void node_loop_frame(node_loop_t *l, const node_frame_t *f)
{
    if (node_dc_takes(&l->dc, f)) {
        const unsigned got = node_dc_frame(&l->dc, &l->node, f);
#if LANDD_HAS_DRONECAN
        if ((got & NODE_DC_SERVICE) != 0u) {
            node_dc_serve(l);
        }
#endif
        if ((got & NODE_DC_STEP) != 0u) {
            step_at(l, f->t_us, false);
        }
        return;
    }
#if PARAM_SECURE_CODE
    if ((f->id == LANDD_PP_REQUEST_ID) && (l->secure != NULL) &&
        ((f->flags & (NODE_FRAME_EXT | NODE_FRAME_RTR | NODE_FRAME_ERR)) == 0u) && (f->len == LANDD_PP_DLC) &&
        (f->data[0] == LANDD_PP_OP_SET)) {
        secure_frame(l, f);
        return;
    }
#endif
    if ((f->id == LANDD_PP_REQUEST_ID) &&
        ((f->flags & (NODE_FRAME_EXT | NODE_FRAME_RTR | NODE_FRAME_ERR)) == 0u)) {
        param_request(l, f); /* not an input: not counted by the node */
        return;
    }
#if PARAM_SECURE_CODE
    if ((l->secure != NULL) && (f->id == l->secure->cfg->request.auth_id)) {
        secure_frame(l, f);
        return;
    }
#endif
    const bool trigger = node_handle_frame(&l->node, f);
    node_event_t e = event(NODE_EV_RX, f->t_us);
    e.frame = f;
    e.rx = l->node.last_rx;
    emit_event(l, &e);
    if (trigger) {
        step_at(l, f->t_us, false);
    }
}

bool node_loop_dronecan(node_loop_t *l, uint8_t node_id)
{
    const node_dc_port_t hooks = l->dc.hooks; /* set before or after: kept */
    const bool ok = node_dc_init(&l->dc, node_id);
    l->dc.hooks = hooks;
    return ok;
}

void node_loop_dronecan_port(node_loop_t *l, const node_dc_port_t *hooks)
{
    if (hooks == NULL) {
        (void)memset(&l->dc.hooks, 0, sizeof(l->dc.hooks));
    } else {
        l->dc.hooks = *hooks;
    }
}

#if PARAM_SECURE_CODE
void node_loop_set_secure(node_loop_t *l, param_secure_t *s)
{
    l->secure = s;
}
#endif

void node_loop_set_passive(node_loop_t *l, bool passive)
{
    l->passive = passive;
}

uint64_t node_loop_next_due_us(const node_loop_t *l)
{
    const uint64_t base = l->node.stepped ? l->node.last_step_us : l->armed_from_us;
    /* Saturates: a clock at the end of its range has no next step rather than a wrapped one. */
    return (base > (UINT64_MAX - LANDD_NODE_BACKUP_STEP_US)) ? UINT64_MAX : (base + LANDD_NODE_BACKUP_STEP_US);
}

bool node_loop_poll(node_loop_t *l)
{
    const uint64_t now = l->port->now_us(l->port->ctx);
    if (now < node_loop_next_due_us(l)) {
        return false;
    }
    step_at(l, now, true);
    return true;
}

/* MISRA 8.7: the port's API (a catch-up in bounded slices, tests/node), called from outside
 * the translation units cppcheck checks together. */
/* cppcheck-suppress misra-c2012-8.7 */
bool node_loop_advance_part(node_loop_t *l, uint64_t t_us, unsigned *done, unsigned budget)
{
    for (unsigned k = 0; k < budget; k++) {
        const uint64_t due = node_loop_next_due_us(l);
        if ((due > t_us) || (due == UINT64_MAX)) {
            return true;
        }
        if (*done >= NODE_ADVANCE_MAX_STEPS) {
            /* The rest of the gap: the node is at rest, so one step at the last due time
             * stands for the ones in between (see node_loop.h). */
            const uint64_t last = due + (((t_us - due) / LANDD_NODE_BACKUP_STEP_US) * LANDD_NODE_BACKUP_STEP_US);
            step_at(l, last, true);
            (*done)++;
            return true;
        }
        step_at(l, due, true);
        (*done)++;
    }
    const uint64_t due = node_loop_next_due_us(l);
    return (due > t_us) || (due == UINT64_MAX);
}

void node_loop_advance(node_loop_t *l, uint64_t t_us)
{
    unsigned done = 0;
    (void)node_loop_advance_part(l, t_us, &done, UINT_MAX);
}
