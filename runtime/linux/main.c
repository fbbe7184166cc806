/*
 * landd node: the Linux event loop around node.c.
 *
 * One epoll set over three fds:
 *   - the CAN socket: every received frame goes to node_handle_frame(); a good frame of
 *     the step trigger (LANDD_NODE_STEP_FRAME, local velocity) steps the detector at the
 *     frame's receive time, as PX4 runs its land detector on each local position update;
 *   - a timerfd, kept armed at "last step + LANDD_NODE_BACKUP_STEP_US": it fires only
 *     when no trigger frame stepped the detector for that long (PX4's 50 ms backup
 *     schedule), so a silent estimator still gets its inputs timed out and its states
 *     left; it also watches the link while the interface is down;
 *   - a signalfd for SIGINT/SIGTERM: the loop ends and one summary line is printed.
 * Time is CLOCK_MONOTONIC in µs throughout and never goes backwards between steps.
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
#include "node.h"
#include "param_proto.h"
#include "params_store.h"
#include "socketcan.h"

typedef struct {
    cli_options_t opt;
    socketcan_t can;
    node_t node;
    int ep, tfd, sfd;
    bool can_registered;
    uint32_t can_generation; /* socketcan reopens when the fd was registered */
    bool link_up;
    bool initial_logged;
    uint32_t store_mask; /* parameters set over CAN, kept in --param-store */
} app_t;

static app_t app; /* large (the detector and its inputs): not on the stack */

static double since_start(const app_t *a, uint64_t t_us)
{
    return (t_us >= a->node.start_us) ? ((double)(t_us - a->node.start_us) / 1e6) : 0.0;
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
    uint64_t due = a->node.last_step_us + LANDD_NODE_BACKUP_STEP_US;
    const uint64_t now = socketcan_now_us();
    if (!a->node.stepped || (due <= now)) {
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
    node_t *n = &a->node;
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

static void do_step(app_t *a, uint64_t now, const char *why)
{
    node_t *n = &a->node;
    if (n->stepped && (now < n->last_step_us)) {
        now = n->last_step_us; /* a frame stamped before the backup step that preceded it */
    }
    node_tx_t tx[NODE_MAX_TX];
    unsigned n_tx = 0;
    const uint32_t blocked = n->disarms_blocked;
    const landd_status_t st = node_step(n, now, tx, &n_tx);
    const double t = since_start(a, now);
    if (st == LANDD_ERR_TIME) {
        fprintf(stderr, "landd: [%12.6f] time went backwards: inputs treated as lost for this step\n", t);
    }
    if (a->opt.verbose) {
        fprintf(stderr, "landd: [%12.6f] step (%s) states=0x%02x conditions=0x%02x lost_groups=0x%02x\n", t, why,
                (unsigned)n->out.states, (unsigned)n->out.conditions, (unsigned)n->counters.lost_groups);
    }
    if (n->disarms_blocked != blocked) {
        fprintf(stderr, "landd: [%12.6f] disarm request held back by the node: %s\n", t,
                (n->blocked_by != NULL) ? n->blocked_by : "?");
    }
    for (unsigned i = 0; i < n_tx; i++) {
        const landd_frame_info_t *fi = &landd_frames[tx[i].frame];
        int rc = -ENETDOWN;
        if (socketcan_is_open(&a->can)) {
            rc = socketcan_send(&a->can, tx[i].id, tx[i].extended, tx[i].data, tx[i].len);
        }
        const bool is_disarm = fi->send == (uint8_t)LANDD_SEND_ON_RISING;
        if (rc != 0) {
            /* While the link is down the periodic frames are simply not sent; a disarm is
             * kept pending and re-checked on the next step. */
            if (is_disarm || (rc != -ENETDOWN)) {
                node_tx_failed(n, &tx[i]);
            }
            if (is_disarm || a->opt.verbose) {
                fprintf(stderr, "landd: [%12.6f] send %s failed: %s\n", t, fi->name, strerror(-rc));
            }
        } else if (a->opt.verbose) {
            log_hex("tx", tx[i].id, tx[i].extended, tx[i].data, tx[i].len, fi->name, t);
        }
        if ((rc == 0) && is_disarm) {
            fprintf(stderr, "landd: [%12.6f] disarm sent (landed for %.3f s, COM_DISARM_LAND %g s)\n", t,
                    (double)(now - n->landed_since_us) / 1e6,
                    (double)landd_get_param(&n->det, LANDD_PARAM_COM_DISARM_LAND));
        }
    }
    /* The transition lines after the frames: a write to stderr is a system call, and it
     * must not sit between the decision and the land_state frame on the bus. */
    log_step(a, now);
    sync_can_fd(a);
    arm_backup(a);
}

/* A parameter request (param_proto.h): an accepted set is stored first, applied second,
 * so what is in effect is what a restart will load. */
static void on_param_request(app_t *a, const socketcan_frame_t *f)
{
    node_t *n = &a->node;
    const double t = since_start(a, f->t_us);
    uint8_t reply[LANDD_PP_DLC];
    param_proto_set_t set = {0};
    const bool disarmed = param_proto_disarmed(&n->det, &n->in, f->t_us);
    if (param_proto_handle(&n->det, disarmed, a->opt.param_store != NULL, f->data, f->len, reply, &set) ==
        PARAM_PROTO_SET) {
        static landd_t trial;
        static char text[PARAMS_STORE_TEXT_MAX];
        char err[512];
        trial = n->det;
        const uint32_t mask = a->store_mask | (1u << set.index);
        size_t len = 0;
        if (param_proto_commit(&trial, &set)) {
            len = params_store_format(&landd_spec, &trial, mask, "landd parameter store (set over CAN)", text,
                                      sizeof(text));
        }
        if ((len == 0u) || (params_store_write(a->opt.param_store, text, len, err, sizeof(err)) != 0)) {
            param_proto_refuse(&n->det, reply, LANDD_PP_REFUSED_STORE_FAILED);
            fprintf(stderr, "landd: [%12.6f] parameter %s not set: store: %s\n", t, landd_spec.params[set.index].name,
                    (len == 0u) ? "text too long" : err);
        } else {
            (void)param_proto_commit(&n->det, &set);
            a->store_mask = mask;
            fprintf(stderr, "landd: [%12.6f] parameter %s = %g (over CAN, stored in %s)\n", t,
                    landd_spec.params[set.index].name, (double)landd_get_param(&n->det, set.index),
                    a->opt.param_store);
        }
    } else if ((reply[3] != LANDD_PP_OK) && a->opt.verbose) {
        fprintf(stderr, "landd: [%12.6f] parameter request op %u index %u refused (status %u)\n", t, reply[0],
                reply[2], reply[3]);
    }
    const int rc = socketcan_send(&a->can, LANDD_PP_REPLY_ID, false, reply, LANDD_PP_DLC);
    if (rc != 0) {
        node_bus_error(n);
        fprintf(stderr, "landd: [%12.6f] send param_reply failed: %s\n", t, strerror(-rc));
    }
}

static void on_can(app_t *a)
{
    /* Drain what is queued, a bounded batch at a time so the timer and signals are
     * served even on a flooded bus. */
    for (int k = 0; k < 256; k++) {
        socketcan_frame_t f;
        const int rc = socketcan_recv(&a->can, &f);
        if (rc == 0) {
            break;
        }
        if (rc < 0) {
            node_bus_error(&a->node);
            if (socketcan_is_open(&a->can)) {
                fprintf(stderr, "landd: %s: receive error: %s\n", a->can.iface, strerror(-rc));
            }
            break;
        }
        if ((f.id == LANDD_PP_REQUEST_ID) && ((f.flags & (SOCKETCAN_EXT | SOCKETCAN_RTR | SOCKETCAN_ERR)) == 0u)) {
            on_param_request(a, &f); /* not an input: not counted by the node */
            continue;
        }
        const bool trigger = node_handle_frame(&a->node, f.id, f.flags, f.data, f.len, f.t_us);
        if (a->opt.verbose) {
            char tail[96];
            const int fr = a->node.last_frame;
            snprintf(tail, sizeof(tail), "%s %s", (fr >= 0) ? landd_frames[fr].name : "-",
                     node_rx_name(a->node.last_rx));
            log_hex((f.flags & SOCKETCAN_ERR) ? "rx-err" : ((f.flags & SOCKETCAN_RTR) ? "rx-rtr" : "rx"), f.id,
                    (f.flags & SOCKETCAN_EXT) != 0u, f.data, (f.flags & SOCKETCAN_RTR) ? 0u : f.len, tail,
                    since_start(a, f.t_us));
        }
        if (trigger) {
            do_step(a, f.t_us, "trigger");
        }
    }
    sync_can_fd(a);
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
    const uint64_t now = socketcan_now_us();
    if (!a->node.stepped || ((now - a->node.last_step_us) >= LANDD_NODE_BACKUP_STEP_US)) {
        do_step(a, now, "backup");
    } else {
        arm_backup(a); /* a trigger step came in between: wait from that one */
    }
}

static void summary(const app_t *a)
{
    const landd_node_counters_t *c = &a->node.counters;
    fprintf(stderr,
            "landd: exit: %u frames received, rejected: %u wrong-dlc, %u unknown-id, %u rtr, %u error-frame, "
            "%u out-of-range, %u not-available, %u e2e-crc, %u e2e-repeated, %u e2e-sequence, %u e2e-counter "
            "(%u protected frames accepted, %u missing); %u transitions, %u disarms sent (%u held back), %u bus errors, "
            "%u time faults, %u link reopens, up %u s\n",
            (unsigned)c->rx_frames, (unsigned)c->rejected_dlc, (unsigned)c->rejected_unknown,
            (unsigned)c->rejected_rtr, (unsigned)c->rejected_error, (unsigned)c->rejected_range,
            (unsigned)c->rejected_invalid, (unsigned)c->rejected_e2e_crc, (unsigned)c->rejected_e2e_repeated,
            (unsigned)c->rejected_e2e_sequence, (unsigned)c->rejected_e2e_counter, (unsigned)c->e2e_accepted,
            (unsigned)c->e2e_lost, (unsigned)a->node.transitions, (unsigned)a->node.disarms_sent,
            (unsigned)a->node.disarms_blocked, (unsigned)c->bus_errors, (unsigned)c->time_faults,
            (unsigned)a->can.reopens, (unsigned)c->uptime_s);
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
    const int rc = socketcan_open(&a->can, a->opt.iface, ids, n_ids);
    if ((rc != 0) && (rc != -ENETDOWN)) {
        fprintf(stderr, "landd: %s: %s\n", a->opt.iface, strerror(-rc));
        (void)close(a->ep);
        a->ep = -1;
        return 1;
    }
    a->link_up = (rc == 0);
    fprintf(stderr, "landd: %s (spec %d), vehicle %s, %s%s, %zu input IDs filtered, backup step %u ms%s\n",
            LANDD_GEN_VERSION, LANDD_SPEC_VERSION, a->node.det.vehicle->name, a->opt.iface,
            a->link_up ? "" : " (down: waiting)", n_ids, (unsigned)(LANDD_NODE_BACKUP_STEP_US / 1000u),
            a->can.timestamps ? ", kernel timestamps" : "");
    sync_can_fd(a);
    arm_backup(a);

    bool running = true;
    while (running) {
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
                on_can(a);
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
    static landd_t det;
    if (cli_configure(&app.opt, &landd_spec, &det, NULL, stderr, err, sizeof(err)) != 0) {
        fprintf(stderr, "landd: %s\n", err);
        return CLI_EXIT_USAGE;
    }
    if ((app.opt.param_store != NULL) &&
        (params_store_load(app.opt.param_store, &landd_spec, &det, &app.store_mask, stderr) < 0)) {
        return 1;
    }
    if (app.opt.save_params != NULL) {
        static char text[PARAMS_STORE_TEXT_MAX];
        const uint32_t all = (uint32_t)((1ULL << landd_spec.n_params) - 1u);
        const size_t n = params_store_format(&landd_spec, &det, all, "landd parameters (landd --save-params)", text,
                                             sizeof(text));
        if ((n == 0u) || (params_store_write(app.opt.save_params, text, n, err, sizeof(err)) != 0)) {
            fprintf(stderr, "landd: --save-params %s\n", (n == 0u) ? "failed: text too long" : err);
            return 1;
        }
        fprintf(stderr, "landd: %u parameters written to %s\n", (unsigned)landd_spec.n_params, app.opt.save_params);
        return 0;
    }
    node_init(&app.node, &det, socketcan_now_us());
    app.ep = -1;
    const int rc = run(&app);
    if (app.ep >= 0) {
        summary(&app); /* only once the loop ran: a start-up failure has its own line */
    }
    socketcan_close(&app.can);
    return rc;
}
