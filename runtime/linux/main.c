/*
 * landd node: the Linux port of the portable node (runtime/node/node_loop.h).
 *
 * The port (node_port.h): frames go out on a SocketCAN socket, the clock is
 * CLOCK_MONOTONIC in µs, and the parameter store is a file (--param-store), replaced
 * atomically (params_store.h). Around it, one epoll set over three fds:
 *   - the CAN socket: every received frame goes to node_loop_frame(), stamped with the
 *     kernel's receive time where the socket gives it;
 *   - a timerfd, kept armed at node_loop_next_due_us(): it fires only when no trigger frame
 *     stepped the detector for LANDD_NODE_BACKUP_STEP_US, and node_loop_poll() steps it; it
 *     also watches the link while the interface is down;
 *   - a signalfd for SIGINT/SIGTERM: the loop ends and one summary line is printed.
 * What the loop does is logged from its event hook, one line each on stderr.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "cli.h"
#include "key_store.h"
#include "landd_hex.h"
#include "landd_param_proto.h"
#include "node_loop.h"
#include "params_store.h"
#include "socketcan.h"

typedef struct {
    cli_options_t opt;
    socketcan_t can;
    node_loop_t loop;
    node_port_t port;
    int ep, tfd, sfd;
    bool can_registered;
    uint32_t can_generation; /* socketcan reopens when the fd was registered */
    bool link_up;
    bool initial_logged;
    uint32_t blocked_seen;   /* node.disarms_blocked as last logged */
    int send_errno;          /* of the latest failed send */
    char store_err[512];     /* of the latest failed store read or write */
    bool restart;            /* a DroneCAN RestartNode was granted: leave the loop, exec again */
    param_secure_t secure;   /* secured sets (LANDD_PP_SECURED): the key slot and the counts */
    param_secure_port_t secure_port;
    bool secured;            /* node_loop_set_secure done */
    char key_err[512];       /* of the latest failed key store read or write */
} app_t;

static app_t app; /* large (the detector and its inputs): not on the stack */

/* DroneCAN GetNodeInfo's unique ID: the machine's (systemd's /etc/machine-id, 128 bits in
 * hex), all zero when there is none. */
static void port_unique_id(void *ctx, uint8_t id[16])
{
    (void)ctx;
    FILE *f = fopen("/etc/machine-id", "r");
    if (f == NULL) {
        return;
    }
    char hex[33] = {0};
    if (fgets(hex, sizeof(hex), f) != NULL) {
        for (size_t i = 0; i < 32u; i++) {
            const int d = landd_hex_digit(hex[i]);
            if (d < 0) {
                (void)memset(id, 0, 16u);
                break;
            }
            id[i / 2u] = (uint8_t)((id[i / 2u] << 4) | (unsigned)d);
        }
    }
    (void)fclose(f);
}

/* DroneCAN RestartNode (granted only while disarmed): the loop ends and main() executes the
 * program again with the same arguments, the store loaded anew. */
static int port_restart(void *ctx)
{
    ((app_t *)ctx)->restart = true;
    return 0;
}

static double since_start(const app_t *a, uint64_t t_us)
{
    return (t_us >= a->loop.node.start_us) ? ((double)(t_us - a->loop.node.start_us) / 1e6) : 0.0;
}

/* Keeps the epoll set in step with the socket, which socketcan closes on its own when the
 * interface goes away and reopens from socketcan_poll_link. */
static void sync_can_fd(app_t *a)
{
    const bool open = socketcan_is_open(&a->can);
    if (!open) {
        a->can_registered = false; /* close() already removed it from the epoll set */
    } else if (!a->can_registered || (a->can_generation != a->can.reopens)) {
        struct epoll_event ev = {.events = EPOLLIN, .data = {.fd = socketcan_fd(&a->can)}};
        if ((epoll_ctl(a->ep, EPOLL_CTL_ADD, ev.data.fd, &ev) != 0) && (errno == EEXIST)) {
            (void)epoll_ctl(a->ep, EPOLL_CTL_MOD, ev.data.fd, &ev);
        }
        a->can_registered = true;
        a->can_generation = a->can.reopens;
    }
    if (open != a->link_up) {
        a->link_up = open;
        fprintf(stderr, "landd: [%12.6f] %s: %s\n", since_start(a, socketcan_now_us()), a->can.iface,
                open ? "link up, socket (re)opened" : "link down, waiting for it to come back");
    }
}

static void arm_backup(app_t *a)
{
    /* Absolute, a backup period after the last step: a trigger frame every 10 ms keeps
     * pushing it out, and it fires once that stream stops. */
    uint64_t due = node_loop_next_due_us(&a->loop);
    const uint64_t now = socketcan_now_us();
    if (due <= now) {
        due = now + LANDD_NODE_BACKUP_STEP_US;
    }
    struct itimerspec its;
    memset(&its, 0, sizeof(its));
    its.it_value.tv_sec = (time_t)(due / 1000000u);
    its.it_value.tv_nsec = (long)((due % 1000000u) * 1000u);
    (void)timerfd_settime(a->tfd, TFD_TIMER_ABSTIME, &its, NULL);
}

static void log_hex(const char *what, uint32_t id, bool ext, const uint8_t *data, uint8_t len, const char *tail,
                    double t)
{
    char hex[3 * 8 + 1];
    size_t used = 0;
    hex[0] = '\0';
    for (uint8_t i = 0; (i < len) && (i < 8u); i++) {
        used += (size_t)snprintf(hex + used, sizeof(hex) - used, "%s%02x", (i > 0u) ? " " : "", data[i]);
    }
    fprintf(stderr, "landd: [%12.6f] %s %0*x [%u] %s  %s\n", t, what, ext ? 8 : 3, (unsigned)id, (unsigned)len, hex,
            tail);
}

static void log_step(app_t *a, uint64_t now)
{
    node_t *n = &a->loop.node;
    const double t = since_start(a, now);
    char conds[256];
    node_condition_names(n->out.conditions, conds, sizeof(conds));
    if (!a->initial_logged) {
        a->initial_logged = true;
        fprintf(stderr, "landd: [%12.6f] initial:", t);
        for (unsigned i = 0; i < landd_spec.n_states; i++) {
            fprintf(stderr, " %s=%u", landd_spec.state_names[i], (n->out.states >> i) & 1u);
        }
        fprintf(stderr, " conditions=0x%02x (%s)\n", (unsigned)n->out.conditions, conds);
    }
    for (unsigned i = 0; i < landd_spec.n_states; i++) {
        if ((n->changed & (1u << i)) != 0u) {
            fprintf(stderr, "landd: [%12.6f] %s -> %u conditions=0x%02x (%s)\n", t, landd_spec.state_names[i],
                    (n->out.states >> i) & 1u, (unsigned)n->out.conditions, conds);
        }
    }
}

static const char *frame_name(uint32_t id)
{
    if (id == LANDD_PP_REPLY_ID) {
        return "param_reply";
    }
    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        if (landd_frames[f].id == id) {
            return landd_frames[f].name;
        }
    }
    return "?";
}


/* --- the port --- */

static int port_send(void *ctx, const node_frame_t *f)
{
    app_t *a = ctx;
    int rc = -ENETDOWN;
    if (socketcan_is_open(&a->can)) {
        rc = socketcan_send(&a->can, f);
    }
    if (rc == 0) {
        return 0;
    }
    a->send_errno = -rc;
    return (rc == -ENETDOWN) ? NODE_PORT_LINK_DOWN : -1;
}

static uint64_t port_now_us(void *ctx)
{
    (void)ctx;
    return socketcan_now_us();
}

static long port_store_load(void *ctx, uint8_t *buf, size_t cap)
{
    app_t *a = ctx;
    const long n = params_store_read(a->opt.param_store, buf, cap, a->store_err, sizeof(a->store_err));
    return n;
}

static int port_store_save(void *ctx, const uint8_t *blob, size_t len)
{
    app_t *a = ctx;
    return params_store_write(a->opt.param_store, blob, len, a->store_err, sizeof(a->store_err));
}

#if LANDD_PP_SECURED
static long port_key_load(void *ctx, uint8_t *buf, size_t cap)
{
    app_t *a = ctx;
    return key_store_read(a->opt.key_store, buf, cap, a->key_err, sizeof(a->key_err));
}

static int port_key_save(void *ctx, const uint8_t *blob, size_t len)
{
    app_t *a = ctx;
    const int rc = key_store_write(a->opt.key_store, blob, len, a->key_err, sizeof(a->key_err));
    if (rc != 0) {
        fprintf(stderr, "landd: secured set refused: key store: %s\n", a->key_err);
    }
    return rc;
}

#endif

/* Secured sets: the key slot loaded and attached, or one line saying why every set will be
 * refused; the node runs as before otherwise (gets, the detector). */
static void setup_secure(app_t *a)
{
#if LANDD_PP_SECURED
    a->secure_port.ctx = a;
    a->secure_port.load = port_key_load;
    a->secure_port.save = port_key_save;
    const bool have = param_secure_init(&a->secure, &param_secure_spec_config, (a->opt.key_store != NULL) ? &a->secure_port : NULL,
                                        NULL);
    node_loop_set_secure(&a->loop, &a->secure);
    a->secured = true;
    if (have && (a->secure.slot.key_id != param_secure_spec_config.request.key_id)) {
        fprintf(stderr, "landd: %s: key ID %u, but the spec's sets use key ID %u: every set will be refused (no_key) "
                "until they agree (docs/security.md, rotation)\n", a->opt.key_store, (unsigned)a->secure.slot.key_id,
                (unsigned)param_secure_spec_config.request.key_id);
    } else if (have) {
        fprintf(stderr, "landd: %s: key ID %u provisioned: parameter sets must be signed (landtools param --key-file)\n",
                a->opt.key_store, (unsigned)a->secure.slot.key_id);
    } else {
        fprintf(stderr, "landd: parameter sets are secured by the spec but %s: every set will be refused (no_key); "
                "provision one with landd --provision-key KEYFILE --key-id %u --key-store FILE (docs/security.md)\n",
                (a->opt.key_store == NULL) ? "no --key-store is given"
                : (a->key_err[0] != '\0') ? a->key_err : "the key store holds no usable key",
                (unsigned)param_secure_spec_config.request.key_id);
    }
    if (param_secure_spec_config.n_out > 0u) {
        /* A secured output never goes out with a MAC that is not one: without the key it is
         * sent bare (no authentication bytes or frame), and a verifying consumer refuses it. */
        fprintf(stderr, "landd: %u output frame(s) secured by the spec: %s\n", (unsigned)param_secure_spec_config.n_out,
                (have && (a->secure.slot.key_id == param_secure_spec_config.request.key_id))
                    ? "signed with the provisioned key"
                    : "sent WITHOUT authentication (no usable key): a verifying consumer refuses them");
    }
#else
    if (a->opt.key_store != NULL) {
        fprintf(stderr, "landd: %s: this build's spec does not secure parameter sets: key store unused\n",
                a->opt.key_store);
    }
#endif
}

/* --- what the loop did, logged --- */

static void on_step(app_t *a, const node_event_t *e)
{
    node_t *n = &a->loop.node;
    const double t = since_start(a, e->t_us);
    if (e->status == LANDD_ERR_TIME) {
        fprintf(stderr, "landd: [%12.6f] time went backwards: inputs treated as lost for this step\n", t);
    }
    if (a->opt.verbose) {
        fprintf(stderr, "landd: [%12.6f] step (%s) states=0x%02x conditions=0x%02x lost_groups=0x%02x\n", t,
                e->backup ? "backup" : "trigger", (unsigned)n->out.states, (unsigned)n->out.conditions,
                (unsigned)n->counters.lost_groups);
    }
    if (n->disarms_blocked != a->blocked_seen) {
        a->blocked_seen = n->disarms_blocked;
        fprintf(stderr, "landd: [%12.6f] disarm request held back by the node: %s\n", t,
                (n->blocked_by != NULL) ? n->blocked_by : "?");
    }
    if (n->waits_announce) {
        char names[256] = "";
        size_t used = 0;
        for (unsigned g = 0; g < landd_spec.n_groups; g++) {
            if ((n->disarm_waits & (1u << g)) != 0u) {
                const int w = snprintf(names + used, sizeof(names) - used, "%s%s", (used > 0u) ? " " : "",
                                       landd_spec.groups[g].name);
                used = ((w > 0) && ((size_t)w < sizeof(names) - used)) ? used + (size_t)w : used;
            }
        }
        fprintf(stderr,
                "landd: [%12.6f] auto-disarm waits for input group(s) never received: %s "
                "(no disarm until they come; a group that may be absent is `optional: true` in spec/inputs.yaml)\n",
                t, names);
    }
    log_step(a, e->t_us);
    sync_can_fd(a);
    arm_backup(a);
}

static void on_event(void *ctx, const node_event_t *e)
{
    app_t *a = ctx;
    node_t *n = &a->loop.node;
    const double t = since_start(a, e->t_us);
    switch (e->kind) {
    case NODE_EV_STEP:
        on_step(a, e);
        break;
    case NODE_EV_SENT:
        if (a->opt.verbose) {
            log_hex("tx", e->frame->id, (e->frame->flags & NODE_FRAME_EXT) != 0u, e->frame->data, e->frame->len,
                    frame_name(e->frame->id), t);
        }
        if (node_is_disarm(e->frame)) {
            fprintf(stderr, "landd: [%12.6f] disarm sent (landed for %.3f s, COM_DISARM_LAND %g s)\n", t,
                    (double)(e->t_us - n->landed_since_us) / 1e6,
                    (double)landd_get_param(n->det, LANDD_PARAM_COM_DISARM_LAND));
        }
        break;
    case NODE_EV_SEND_FAILED:
        if (node_is_disarm(e->frame) || (e->frame->id == LANDD_PP_REPLY_ID) || a->opt.verbose) {
            fprintf(stderr, "landd: [%12.6f] send %s failed: %s\n", t, frame_name(e->frame->id),
                    strerror(a->send_errno));
        }
        break;
    case NODE_EV_RX:
        if (a->opt.verbose) {
            const node_frame_t *f = e->frame;
            char tail[96];
            const int fr = n->last_frame;
            snprintf(tail, sizeof(tail), "%s %s", (fr >= 0) ? landd_frames[fr].name : "-", node_rx_name(e->rx));
            log_hex((f->flags & NODE_FRAME_ERR) ? "rx-err" : ((f->flags & NODE_FRAME_RTR) ? "rx-rtr" : "rx"), f->id,
                    (f->flags & NODE_FRAME_EXT) != 0u, f->data, (f->flags & NODE_FRAME_RTR) ? 0u : f->len, tail, t);
        }
        break;
    case NODE_EV_PARAM_SET:
        if (e->param == PARAM_BLOB_NODE_ID_INDEX) {
            fprintf(stderr,
                    "landd: [%12.6f] parameter " PARAM_BLOB_NODE_ID_NAME " = %u (over CAN, stored in %s): the node "
                    "ID from the next start%s\n",
                    t, (unsigned)node_loop_node_id(&a->loop), a->opt.param_store,
                    (a->opt.node_id != 0u) ? " without --node-id" : "");
        } else {
            fprintf(stderr, "landd: [%12.6f] parameter %s = %g (over CAN, stored in %s)\n", t,
                    landd_spec.params[e->param].name, (double)landd_get_param(n->det, e->param), a->opt.param_store);
        }
        break;
    case NODE_EV_PARAM_STORE_FAILED:
        fprintf(stderr, "landd: [%12.6f] parameter %s not set: store: %s\n", t,
                (e->param == PARAM_BLOB_NODE_ID_INDEX) ? PARAM_BLOB_NODE_ID_NAME : landd_spec.params[e->param].name,
                a->store_err);
        break;
    case NODE_EV_PARAM_REFUSED:
        if (a->opt.verbose) {
            fprintf(stderr, "landd: [%12.6f] parameter request index %u refused (status %u)\n", t, e->param,
                    (unsigned)e->pp_status);
        }
        break;
    case NODE_EV_STORE_LOADED:
        fprintf(stderr, "landd: %s: %u parameter%s from the store\n", a->opt.param_store, e->count,
                (e->count == 1u) ? "" : "s");
        break;
    case NODE_EV_STORE_IGNORED:
        fprintf(stderr, "landd: %s: parameter store ignored, %s: using the spec defaults and the command line\n",
                a->opt.param_store, (strcmp(e->why, "unreadable") == 0) ? a->store_err : e->why);
        break;
    default:
        break;
    }
}

/* Frames received per batch: the timer and signals are served between batches even on a
 * flooded bus (a batch is a fraction of what the socket's default receive buffer holds). */
#define RX_BATCH 64

/* Drains one batch of what is queued: true when nothing is left (or the socket failed),
 * false when the batch ended with frames still queued. */
static bool on_can(app_t *a)
{
    bool drained = false;
    for (int k = 0; (k < RX_BATCH) && !drained; k++) {
        node_frame_t f;
        const int rc = socketcan_recv(&a->can, &f);
        if (rc == 0) {
            drained = true;
        } else if (rc < 0) {
            node_bus_error(&a->loop.node);
            if (socketcan_is_open(&a->can)) {
                fprintf(stderr, "landd: %s: receive error: %s\n", a->can.iface, strerror(-rc));
            }
            drained = true;
        } else {
            node_loop_frame(&a->loop, &f);
        }
    }
    sync_can_fd(a);
    return drained;
}

static void on_timer(app_t *a)
{
    uint64_t expirations = 0;
    (void)read(a->tfd, &expirations, sizeof(expirations));
    const int link = socketcan_poll_link(&a->can);
    if ((link < 0) && a->opt.verbose) {
        fprintf(stderr, "landd: %s: link check failed: %s\n", a->can.iface, strerror(-link));
    }
    sync_can_fd(a);
    /* Frames the kernel queued before this expiry go first. A node behind its queue (a
     * starved machine) would otherwise take a backup step at the timer's time, ahead of
     * frames received before it, and judge their groups stale; while frames are still
     * queued they step the node, so no backup step is due. */
    if (a->can_registered && !on_can(a)) {
        arm_backup(a);
        return;
    }
    if (!node_loop_poll(&a->loop)) {
        arm_backup(a); /* a trigger step came in between: wait from that one */
    }
}

/* DroneCAN (node_dc.h): what the intake did, and the frames the transport rejected by cause. */
static void summary_dronecan(const node_dc_t *dc)
{
    const node_dc_counters_t *c = &dc->counters;
    const dronecan_rx_rejected_t *r = &dc->rx.rejected;
    fprintf(stderr,
            "landd: exit: DroneCAN node %u: %u frames, %u transfers, %u samples; dropped: %u other-source, "
            "%u truncated, %u bad-length, %u rejected-value; frames rejected: %u malformed, %u anonymous, "
            "%u own-node-id, %u not-for-us, %u unknown-type, %u no-session, %u order, %u toggle, %u timeout, "
            "%u oversize, %u crc; %u service requests served (%u malformed)\n",
            (unsigned)dc->node_id, (unsigned)c->frames, (unsigned)c->transfers, (unsigned)c->samples,
            (unsigned)c->other_source, (unsigned)c->truncated, (unsigned)c->bad_length, (unsigned)c->rejected_value,
            (unsigned)r->malformed, (unsigned)r->anonymous, (unsigned)r->own_node_id, (unsigned)r->not_for_us,
            (unsigned)r->unknown_type, (unsigned)r->no_session, (unsigned)r->order, (unsigned)r->toggle,
            (unsigned)r->timeout, (unsigned)r->oversize, (unsigned)r->crc, (unsigned)c->requests,
            (unsigned)c->bad_requests);
}

static void summary(const app_t *a)
{
    const landd_node_counters_t *c = &a->loop.node.counters;
    fprintf(stderr,
            "landd: exit: %u frames received, rejected: %u wrong-dlc, %u unknown-id, %u rtr, %u error-frame, "
            "%u out-of-range, %u not-available, %u e2e-crc, %u e2e-repeated, %u e2e-sequence, %u e2e-counter "
            "(%u protected frames accepted, %u missing); %u transitions, %u disarms sent (%u held back), %u bus errors, "
            "%u time faults, %u link reopens, up %u s\n",
            (unsigned)c->rx_frames, (unsigned)c->rejected_dlc, (unsigned)c->rejected_unknown,
            (unsigned)c->rejected_rtr, (unsigned)c->rejected_error, (unsigned)c->rejected_range,
            (unsigned)c->rejected_invalid, (unsigned)c->rejected_e2e_crc, (unsigned)c->rejected_e2e_repeated,
            (unsigned)c->rejected_e2e_sequence, (unsigned)c->rejected_e2e_counter, (unsigned)c->e2e_accepted,
            (unsigned)c->e2e_lost, (unsigned)a->loop.node.transitions, (unsigned)a->loop.node.disarms_sent,
            (unsigned)a->loop.node.disarms_blocked, (unsigned)c->bus_errors, (unsigned)c->time_faults,
            (unsigned)a->can.reopens, (unsigned)c->uptime_s);
    if (a->loop.dc.on) {
        summary_dronecan(&a->loop.dc);
    }
    if (a->secured) {
        const uint32_t *r = a->secure.refused;
        fprintf(stderr, "landd: exit: secured sets: %u accepted; refused: %u mac, %u freshness, %u no-key, %u layout, "
                "%u store\n", (unsigned)a->secure.accepted, (unsigned)r[PARAM_SECURE_REFUSED_MAC],
                (unsigned)r[PARAM_SECURE_REFUSED_FRESHNESS], (unsigned)r[PARAM_SECURE_REFUSED_NO_KEY],
                (unsigned)r[PARAM_SECURE_REFUSED_LAYOUT], (unsigned)r[PARAM_SECURE_REFUSED_STORE]);
        if (a->secure.cfg->n_out > 0u) {
            const uint32_t *u = a->secure.out_unsigned;
            fprintf(stderr, "landd: exit: secured outputs: %u signed; sent unsigned: %u no-key, %u freshness, %u store\n",
                    (unsigned)a->secure.out_signed, (unsigned)u[PARAM_SECURE_REFUSED_NO_KEY],
                    (unsigned)u[PARAM_SECURE_REFUSED_FRESHNESS], (unsigned)u[PARAM_SECURE_REFUSED_STORE]);
        }
    }
}

static int run(app_t *a)
{
    sigset_t mask;
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    if (sigprocmask(SIG_BLOCK, &mask, NULL) != 0) {
        perror("landd: sigprocmask");
        return 1;
    }
    a->sfd = signalfd(-1, &mask, SFD_CLOEXEC | SFD_NONBLOCK);
    a->tfd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    a->ep = epoll_create1(EPOLL_CLOEXEC);
    if ((a->sfd < 0) || (a->tfd < 0) || (a->ep < 0)) {
        perror("landd: signalfd/timerfd/epoll");
        return 1;
    }
    struct epoll_event ev = {.events = EPOLLIN, .data = {.fd = a->sfd}};
    (void)epoll_ctl(a->ep, EPOLL_CTL_ADD, a->sfd, &ev);
    ev.data.fd = a->tfd;
    (void)epoll_ctl(a->ep, EPOLL_CTL_ADD, a->tfd, &ev);

    socketcan_filter_t ids[SOCKETCAN_MAX_FILTERS];
    (void)memset(ids, 0, sizeof(ids));
    size_t n_ids = 0;
    for (unsigned f = 0; (f < LANDD_N_FRAMES) && (n_ids < SOCKETCAN_MAX_FILTERS); f++) {
        if (landd_frames[f].direction == (uint8_t)LANDD_DIR_IN) {
            ids[n_ids].id = landd_frames[f].id;
            ids[n_ids].extended = landd_frames[f].extended;
            n_ids++;
        }
    }
    if (n_ids < SOCKETCAN_MAX_FILTERS) { /* the parameter protocol's requests (param_proto.h) */
        ids[n_ids].id = LANDD_PP_REQUEST_ID;
        ids[n_ids].extended = false;
        n_ids++;
    }
    if (a->secured && (n_ids < SOCKETCAN_MAX_FILTERS)) { /* a set's authentication frame (param_secure.h) */
        ids[n_ids].id = a->secure.cfg->request.auth_id;
        ids[n_ids].extended = false;
        n_ids++;
    }
    if (a->loop.dc.on && (n_ids < SOCKETCAN_MAX_FILTERS)) { /* DroneCAN (node_dc.h) */
        ids[n_ids].any_extended = true;
        n_ids++;
    }
    const int rc = socketcan_open(&a->can, a->opt.iface, ids, n_ids);
    if ((rc != 0) && (rc != -ENETDOWN)) {
        fprintf(stderr, "landd: %s: %s\n", a->opt.iface, strerror(-rc));
        (void)close(a->ep);
        a->ep = -1;
        return 1;
    }
    a->link_up = (rc == 0);
    fprintf(stderr, "landd: %s (spec %d), vehicle %s, %s%s, %zu input IDs filtered, backup step %u ms%s\n",
            LANDD_GEN_VERSION, LANDD_SPEC_VERSION, a->loop.node.det->vehicle->name, a->opt.iface,
            a->link_up ? "" : " (down: waiting)", n_ids, (unsigned)(LANDD_NODE_BACKUP_STEP_US / 1000u),
            a->can.timestamps ? ", kernel timestamps" : "");
    sync_can_fd(a);
    arm_backup(a);

    bool running = true;
    while (running && !a->restart) {
        struct epoll_event evs[4];
        const int n = epoll_wait(a->ep, evs, 4, -1);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            perror("landd: epoll_wait");
            return 1;
        }
        for (int i = 0; i < n; i++) {
            const int fd = evs[i].data.fd;
            if (fd == a->sfd) {
                struct signalfd_siginfo si;
                if (read(a->sfd, &si, sizeof(si)) == (ssize_t)sizeof(si)) {
                    fprintf(stderr, "landd: %s\n", (si.ssi_signo == (uint32_t)SIGINT) ? "SIGINT" : "SIGTERM");
                    running = false;
                }
            } else if (fd == a->tfd) {
                on_timer(a);
            } else if (a->can_registered && (fd == socketcan_fd(&a->can))) {
                (void)on_can(a);
            }
        }
    }
    return 0;
}

int main(int argc, char *argv[])
{
    setvbuf(stderr, NULL, _IOLBF, 0); /* one write per log line: lines never interleave */
    char err[1024];
    switch (cli_parse(argc, argv, &app.opt, err, sizeof(err))) {
    case CLI_EXIT:
        if (app.opt.help) {
            cli_print_help(stdout);
        } else {
            cli_print_version(stdout);
        }
        return 0;
    case CLI_ERROR:
        fprintf(stderr, "landd: %s\n", err);
        return CLI_EXIT_USAGE;
    default:
        break;
    }
    if (app.opt.provision_key != NULL) {
        if (key_store_provision(app.opt.provision_key, (unsigned)app.opt.key_id, app.opt.key_store, err, sizeof(err)) !=
            0) {
            fprintf(stderr, "landd: --provision-key: %s\n", err);
            return 1;
        }
        fprintf(stderr, "landd: key of %s provisioned under key ID %d into %s (mode 0600)\n", app.opt.provision_key,
                app.opt.key_id, app.opt.key_store);
#if LANDD_PP_SECURED
        if ((unsigned)app.opt.key_id != LANDD_PP_SECURE_SET_REQUEST_KEY_ID) {
            fprintf(stderr, "landd: note: this build's spec signs sets with key ID %u: sets are refused until the "
                    "spec's key_id is %d\n", (unsigned)LANDD_PP_SECURE_SET_REQUEST_KEY_ID, app.opt.key_id);
        }
#endif
        return 0;
    }
    static landd_t det;
    if (cli_configure(&app.opt, &landd_spec, &det, NULL, stderr, err, sizeof(err)) != 0) {
        fprintf(stderr, "landd: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    app.port.ctx = &app;
    app.port.send = port_send;
    app.port.now_us = port_now_us;
    if (app.opt.param_store != NULL) {
        app.port.store_load = port_store_load;
        app.port.store_save = port_store_save;
    }
    /* The store goes over the command line here, as at every start. */
    node_loop_init(&app.loop, &app.port, &det, on_event, &app);
    static const node_dc_port_t dc_hooks = {&app, port_unique_id, port_restart};
    node_loop_dronecan_port(&app.loop, &dc_hooks);
    /* --node-id for this run, over the stored CANNODE_NODE_ID (docs/dronecan.md "The node
     * ID"); without it the stored one, 0 (the default here) staying classic. */
    if ((app.opt.node_id != 0u) && !node_loop_dronecan(&app.loop, (uint8_t)app.opt.node_id)) {
        fprintf(stderr, "landd: --node-id: this build's spec has no DroneCAN side (spec/dronecan.yaml)\n");
        return CLI_EXIT_USAGE;
    }
    if (app.opt.save_params != NULL) {
        static char text[PARAMS_STORE_TEXT_MAX];
        const uint32_t all = (uint32_t)((1ULL << landd_spec.n_params) - 1u);
        const size_t n = params_store_format(&landd_spec, app.loop.node.det, all,
                                             app.loop.node.det->vehicle->name, text, sizeof(text));
        if ((n == 0u) || (params_store_write(app.opt.save_params, text, n, err, sizeof(err)) != 0)) {
            fprintf(stderr, "landd: --save-params %s\n", (n == 0u) ? "failed: text too long" : err);
            return 1;
        }
        fprintf(stderr, "landd: %u parameters written to %s\n", (unsigned)landd_spec.n_params, app.opt.save_params);
        return 0;
    }
    const uint8_t stored_id = node_loop_node_id(&app.loop);
    if ((app.opt.node_id == 0u) && (stored_id != 0u)) {
        if (node_loop_dronecan(&app.loop, stored_id)) {
            fprintf(stderr, "landd: DroneCAN node %u (" PARAM_BLOB_NODE_ID_NAME " in %s)\n", (unsigned)stored_id,
                    app.opt.param_store);
        } else {
            fprintf(stderr, "landd: %s: " PARAM_BLOB_NODE_ID_NAME " %u ignored: this build's spec has no DroneCAN "
                    "side (spec/dronecan.yaml)\n", app.opt.param_store, (unsigned)stored_id);
        }
    } else if ((app.opt.node_id != 0u) && (stored_id != 0u) && (stored_id != app.opt.node_id)) {
        fprintf(stderr, "landd: DroneCAN node %u (--node-id, over " PARAM_BLOB_NODE_ID_NAME " %u in %s)\n",
                app.opt.node_id, (unsigned)stored_id, app.opt.param_store);
    } else {
        /* --node-id alone, or the classic node */
    }
    app.ep = -1;
    setup_secure(&app);
    const int rc = run(&app);
    if (app.ep >= 0) {
        summary(&app); /* only once the loop ran: a start-up failure has its own line */
    }
    socketcan_close(&app.can);
    if (app.restart) {
        fprintf(stderr, "landd: DroneCAN RestartNode: restarting\n");
        (void)fflush(stderr);
        (void)execv("/proc/self/exe", argv);
        perror("landd: restart");
        return 1;
    }
    return rc;
}
