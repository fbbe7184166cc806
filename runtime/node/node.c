/* landd node logic: see node.h. No OS calls, no allocation; time is given by the caller. */
#include "node.h"

#include <string.h>

static unsigned popcount32(uint32_t bits)
{
    uint32_t v = bits;
    unsigned c = 0;
    while (v != 0u) {
        v &= v - 1u;
        c++;
    }
    return c;
}

void node_init(node_t *n, landd_t *det, uint64_t now_us)
{
    (void)memset(n, 0, sizeof(*n));
    n->det = det;
    landd_inputs_clear(&n->in);
    n->start_us = now_us;
    n->last_frame = -1;
}

/* Each cause of node_rx_t: its name in logs, and the node counter (spec/frames.yaml) a
 * frame rejected for it is counted in (-1: none, a good frame). */
static const struct {
    const char *name;
    int counter;
} rx_causes[NODE_RX_N_CAUSES] = {
    [NODE_RX_GOOD] = {"good", -1},
    [NODE_RX_ERROR] = {"error-frame", LANDD_NODE_REJECTED_ERROR},
    [NODE_RX_RTR] = {"rtr", LANDD_NODE_REJECTED_RTR},
    [NODE_RX_UNKNOWN] = {"unknown-id", LANDD_NODE_REJECTED_UNKNOWN},
    [NODE_RX_DLC] = {"wrong-dlc", LANDD_NODE_REJECTED_DLC},
    [NODE_RX_RANGE] = {"out-of-range", LANDD_NODE_REJECTED_RANGE},
    [NODE_RX_INVALID] = {"not-available", LANDD_NODE_REJECTED_INVALID},
    [NODE_RX_E2E_CRC] = {"e2e-crc", LANDD_NODE_REJECTED_E2E_CRC},
    [NODE_RX_E2E_REPEATED] = {"e2e-repeated", LANDD_NODE_REJECTED_E2E_REPEATED},
    [NODE_RX_E2E_SEQUENCE] = {"e2e-sequence", LANDD_NODE_REJECTED_E2E_SEQUENCE},
    [NODE_RX_E2E_COUNTER] = {"e2e-counter", LANDD_NODE_REJECTED_E2E_COUNTER},
};
/* Sized by the enum (MISRA 9.5); test_every_rx_cause_has_its_own_name finds a row left out. */
#define N_RX_CAUSES ((unsigned)NODE_RX_N_CAUSES)

const char *node_rx_name(node_rx_t r) { return ((unsigned)r < N_RX_CAUSES) ? rx_causes[r].name : "?"; }

static node_rx_t reject(node_t *n, node_rx_t why)
{
    uint32_t *c = ((unsigned)why < N_RX_CAUSES) && (rx_causes[why].counter >= 0)
                      ? landd_node_counter(&n->counters, (unsigned)rx_causes[why].counter)
                      : NULL;
    if (c != NULL) {
        (*c)++;
    }
    return why;
}

/* Decides what an input frame's unusable fields mean (see node.h), from why the codec found
 * each unusable: NODE_RX_GOOD when each one is "not available" on a signal its own frame marks
 * invalid (*benign gets those, group-relative), else the cause that rejects the frame. */
static node_rx_t judge_faults(const landd_frame_info_t *fi, const float *values, const landd_field_faults_t *why,
                              uint64_t *benign)
{
    *benign = 0u;
    if (why->out_of_range != 0u) {
        return NODE_RX_RANGE;
    }
    const landd_group_info_t *g = &landd_spec.groups[fi->group];
    const uint64_t bad = why->not_available;
    for (uint64_t m = bad; m != 0u; m &= m - 1u) {
        unsigned k = 0u;
        while ((m & LANDD_BIT(k)) == 0u) {
            k++;
        }
        /* "Not available": fine if the signal's validity flag, in this very frame, is a
         * good 0 (the sender says so itself); otherwise the frame contradicts itself. */
        const int vb = (int)landd_spec.signals[(unsigned)g->first + k].valid_by; /* an index or -1 */
        const bool flag_in_frame = (vb >= (int)g->first) && (vb < ((int)g->first + (int)g->count));
        const unsigned vk = flag_in_frame ? ((unsigned)vb - (unsigned)g->first) : 0u;
        if (!flag_in_frame || ((bad & LANDD_BIT(vk)) != 0u) || (values[vk] != 0.0f)) {
            return NODE_RX_INVALID;
        }
        *benign |= LANDD_BIT(k);
    }
    return NODE_RX_GOOD;
}

/* The end-to-end check of a protected frame whose DLC is right (the unpack checked it): decide first, then move the
 * receiver's state only for a frame the decision accepts (landd_e2e.h), so that nothing
 * refused, a replay included, can shift what the next frame must carry. */
static node_rx_t check_e2e(node_t *n, unsigned frame, const uint8_t *data, uint8_t len)
{
    const landd_e2e_config_t *cfg = landd_frames[frame].e2e;
    landd_e2e_state_t *st = &n->e2e_rx[frame];
    const landd_e2e_status_t s = landd_e2e_check(cfg, st, data, len);
    switch (s) {
    case LANDD_E2E_OK:
    case LANDD_E2E_OK_SOME_LOST:
    case LANDD_E2E_INITIAL:
        n->counters.e2e_lost += landd_e2e_lost(cfg, st, data, s);
        landd_e2e_update(cfg, st, data, s);
        n->counters.e2e_accepted++;
        return NODE_RX_GOOD;
    case LANDD_E2E_REPEATED:
        return NODE_RX_E2E_REPEATED;
    case LANDD_E2E_WRONG_SEQUENCE:
        return NODE_RX_E2E_SEQUENCE;
    case LANDD_E2E_BAD_COUNTER:
        return NODE_RX_E2E_COUNTER;
    case LANDD_E2E_WRONG_CRC:
        return NODE_RX_E2E_CRC;
    default:
        return NODE_RX_DLC; /* ERR_ARG: the length, checked before, is all it can be */
    }
}

static node_rx_t classify_and_store(node_t *n, const node_frame_t *rx)
{
    n->last_frame = -1;
    n->last_bad_mask = 0u;
    if ((rx->flags & NODE_FRAME_ERR) != 0u) {
        return reject(n, NODE_RX_ERROR);
    }
    const int frame = landd_frame_lookup(rx->id, (rx->flags & NODE_FRAME_EXT) != 0u);
    n->last_frame = frame;
    if ((rx->flags & NODE_FRAME_RTR) != 0u) {
        return reject(n, NODE_RX_RTR); /* a request, never data, whatever its ID */
    }
    if (frame < 0) {
        return reject(n, NODE_RX_UNKNOWN);
    }
    /* Decoded once, here; the unpack is also where direction and length are checked. Nothing
     * of it is used before the end-to-end check has passed. */
    float values[LANDD_FRAMES_MAX_VALUES];
    landd_field_faults_t why = {0u, 0u};
    const landd_codec_status_t cs = landd_frame_unpack((unsigned)frame, rx->data, rx->len, values, &why);
    if (cs == LANDD_CODEC_ERR_DLC) {
        return reject(n, NODE_RX_DLC);
    }
    if ((cs != LANDD_CODEC_OK) && (cs != LANDD_CODEC_SOME_BAD)) {
        /* An output frame's ID coming in (another node, a loop) is not an input either. */
        return reject(n, NODE_RX_UNKNOWN);
    }
    const landd_frame_info_t *fi = &landd_frames[frame];
    if (fi->e2e != NULL) {
        const node_rx_t e = check_e2e(n, (unsigned)frame, rx->data, rx->len);
        if (e != NODE_RX_GOOD) {
            return reject(n, e);
        }
    }
    n->last_bad_mask = why.not_available | why.out_of_range;
    uint64_t benign = 0u;
    if (cs == LANDD_CODEC_SOME_BAD) {
        const node_rx_t v = judge_faults(fi, values, &why, &benign);
        if (v != NODE_RX_GOOD) {
            return reject(n, v);
        }
    }
    /* The core checks the whole sample (range, bool, enum membership) before it stores any of
     * it: a frame it refuses (apart from the benign "not available" fields) changes nothing. */
    uint64_t refused = 0u;
    const landd_status_t st = landd_inputs_write_whole(&n->in, &landd_spec, (unsigned)fi->group, rx->t_us, values,
                                                       fi->n_fields, benign, &refused);
    if (st == LANDD_ERR_REJECTED) {
        n->last_bad_mask |= refused >> landd_spec.groups[fi->group].first;
        return reject(n, NODE_RX_RANGE);
    }
    if (st != LANDD_OK) {
        return reject(n, NODE_RX_UNKNOWN);
    }
    return NODE_RX_GOOD;
}

bool node_handle_frame(node_t *n, const node_frame_t *f)
{
    n->counters.rx_frames++;
    n->last_rx = classify_and_store(n, f);
    return (n->last_rx == NODE_RX_GOOD) && (n->last_frame == (int)LANDD_NODE_STEP_FRAME);
}

static bool emit(node_t *n, unsigned frame, uint64_t now_us, node_frame_t *tx, unsigned *n_tx)
{
    const landd_frame_info_t *fi = &landd_frames[frame];
    node_frame_t *t = &tx[*n_tx];
    (void)memset(t, 0, sizeof(*t));
    if (landd_frame_pack(frame, &n->out, &n->counters, n->counter[frame], t->data) != LANDD_CODEC_OK) {
        return false; /* cannot happen with generated tables; never send a half-built frame */
    }
    if (fi->e2e != NULL) {
        if (landd_e2e_protect(fi->e2e, n->e2e_tx[frame], t->data) != LANDD_E2E_OK) {
            return false; /* as above */
        }
        n->e2e_tx[frame] = (uint8_t)((n->e2e_tx[frame] + 1u) % LANDD_E2E_COUNTER_MODULO);
    }
    t->t_us = now_us;
    t->id = fi->id;
    t->flags = fi->extended ? (uint8_t)NODE_FRAME_EXT : 0u;
    t->len = fi->dlc;
    n->counter[frame]++;
    (*n_tx)++;
    return true;
}

/* The node's own disarm checks (node.h, 1-4); NULL when all pass, else the first failing. */
static const char *disarm_blocker(const node_t *n, uint64_t now_us, bool time_fault)
{
    const float delay_s = landd_get_param(n->det, LANDD_PARAM_COM_DISARM_LAND);
    if (!n->armed) {
        return "vehicle not known to be armed";
    }
    if (!(delay_s > 0.0f)) {
        return "COM_DISARM_LAND <= 0";
    }
    /* The core's own dwell conversion: this landed timer and the core's disarm_request
     * timer agree to the microsecond. */
    if (time_fault || !n->landed_valid || (now_us < n->landed_since_us) ||
        ((now_us - n->landed_since_us) < landd_dwell_us(delay_s))) {
        return "not landed for COM_DISARM_LAND";
    }
    if (!n->takeoff_seen) {
        return "no take-off seen";
    }
    return NULL;
}

static void track_safety(node_t *n, uint64_t now_us, uint32_t fresh, bool time_fault)
{
    const unsigned vs = LANDD_GROUP_VEHICLE_STATUS;
    float armed = 0.0f;
    const bool status_ok = ((fresh & (1u << vs)) != 0u) && landd_input_good(&n->in, LANDD_SIG_ARMED, &armed);
    n->armed = status_ok && (armed == 1.0f);
    if (status_ok && !n->armed) {
        n->takeoff_seen = false; /* disarmed: the next arming needs a take-off of its own */
    }
    const bool landed = (n->out.states & LANDD_STATE_LANDED) != 0u;
    /* Only the required groups: an optional one (spec/inputs.yaml) may be absent for good. */
    const uint32_t required = LANDD_REQUIRED_GROUPS;
    if (((fresh & required) != required) || time_fault) {
        n->fresh_valid = false;
    } else if (!n->fresh_valid) {
        n->fresh_valid = true;
        n->fresh_since_us = now_us;
    } else {
        /* fresh and already counting: the settle time runs on */
    }
    const bool settled = n->fresh_valid && ((now_us - n->fresh_since_us) >= NODE_SETTLE_US);
    if (!landed) {
        n->landed_valid = false;
        if (n->armed && settled) {
            n->takeoff_seen = true;
        }
    } else if (!n->landed_valid || time_fault) {
        /* A landing starts now; after a clock fault the wait restarts, as in the core. */
        n->landed_valid = true;
        n->landed_since_us = now_us;
    } else {
        /* still landed: the landing keeps its start */
    }
}

landd_status_t node_step(node_t *n, uint64_t now_us, node_frame_t *tx, unsigned *n_tx)
{
    *n_tx = 0;
    const uint32_t before = n->out.states;
    const bool first = !n->stepped;
    const bool time_fault = n->stepped && (now_us < n->last_step_us);
    const landd_status_t st = landd_step(n->det, now_us, &n->in, &n->out);
    if (st == LANDD_ERR_TIME) {
        n->counters.time_faults++;
    }
    n->stepped = true;
    n->last_step_us = now_us;
    n->changed = first ? 0u : (before ^ n->out.states);
    n->transitions += popcount32(n->changed);

    const uint32_t fresh = landd_fresh_groups(&landd_spec, &n->in, now_us);
    const uint32_t all_groups = (uint32_t)((1ULL << landd_spec.n_groups) - 1u);
    n->counters.lost_groups = all_groups & ~fresh;
    n->counters.uptime_s = (uint32_t)((now_us >= n->start_us) ? ((now_us - n->start_us) / 1000000u) : 0u);
    n->disarm_waits = LANDD_REQUIRED_GROUPS & ~landd_received_groups(&n->in) & all_groups;
#ifdef LANDD_NODE_DISARM_WAITS
    n->counters.disarm_waits = n->disarm_waits; /* on the bus where the spec has a field for it */
#endif
    n->waits_announce = false;
    if (!n->waits_checked && (now_us >= n->start_us) && ((now_us - n->start_us) >= NODE_SETTLE_US)) {
        n->waits_checked = true;
        n->waits_announce = n->disarm_waits != 0u;
    }
    track_safety(n, now_us, fresh, time_fault || (st == LANDD_ERR_TIME));

    for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
        const landd_frame_info_t *fi = &landd_frames[f];
        if (fi->direction != (uint8_t)LANDD_DIR_OUT) {
            continue;
        }
        bool send = false;
        bool restart_period = first;
        switch (fi->send) {
        case LANDD_SEND_PERIODIC:
            send = first || (now_us >= n->next_due_us[f]);
            break;
        case LANDD_SEND_ON_CHANGE:
            /* A change goes out at once and restarts the heartbeat: a period of quiet. */
            restart_period = first || (n->changed != 0u);
            send = restart_period || (now_us >= n->next_due_us[f]);
            break;
        case LANDD_SEND_ON_RISING: {
            const uint32_t m = fi->trigger_mask;
            const bool held = (n->out.states & m) != 0u;
            if (!held) {
                n->disarm_pending = false; /* the request ended: nothing left to send */
            } else if ((n->changed & n->out.states & m) != 0u) {
                n->disarm_pending = true; /* the rising edge */
            } else {
                /* held since an earlier step: pending stays as it is */
            }
            n->blocked_by = NULL;
            if (n->disarm_pending) {
                /* Every frame sent on a rising state is treated as a disarm: it is the
                 * only kind the spec has, and the checks cost nothing for others. */
                n->blocked_by = disarm_blocker(n, now_us, time_fault || (st == LANDD_ERR_TIME));
                if (n->blocked_by == NULL) {
                    send = true;
                    n->disarm_pending = false;
                    n->disarms_sent++;
                } else if ((n->changed & n->out.states & m) != 0u) {
                    n->disarms_blocked++;
                } else {
                    /* still blocked: counted once, at the rising edge */
                }
            }
            break;
        }
        default:
            break;
        }
        if (send && !emit(n, f, now_us, tx, n_tx) && (fi->send == (uint8_t)LANDD_SEND_ON_RISING)) {
            n->disarms_sent--; /* not built, so not sent */
            n->disarm_pending = true;
        }
        if (send) {
            if ((fi->period_us > 0u) && (fi->send != (uint8_t)LANDD_SEND_ON_RISING)) {
                /* A steady rate: a period after the last due time, so late steps do not
                 * stretch it; after a gap without steps, a period from now rather than a
                 * burst of catch-ups. */
                uint64_t next = (restart_period ? now_us : n->next_due_us[f]) + fi->period_us;
                n->next_due_us[f] = (next <= now_us) ? (now_us + fi->period_us) : next;
            }
        }
    }
    return st;
}

void node_tx_failed(node_t *n, const node_frame_t *tx)
{
    n->counters.bus_errors++;
    if (node_is_disarm(tx)) {
        if (n->disarms_sent > 0u) {
            n->disarms_sent--;
        }
        n->disarm_pending = true; /* retried next step, if the request and the checks still hold */
    }
}

bool node_is_disarm(const node_frame_t *f)
{
    const int frame = landd_frame_lookup(f->id, (f->flags & NODE_FRAME_EXT) != 0u);
    return (frame >= 0) && (landd_frames[frame].send == (uint8_t)LANDD_SEND_ON_RISING);
}

void node_bus_error(node_t *n) { n->counters.bus_errors++; }

void node_condition_names(uint32_t conds, char *buf, size_t len)
{
    if (len == 0u) {
        return;
    }
    buf[0] = '\0';
    size_t used = 0;
    for (unsigned i = 0; i < landd_spec.n_conditions; i++) {
        if ((conds & (1u << i)) == 0u) {
            continue;
        }
        const char *name = landd_spec.condition_names[i];
        const size_t l = strlen(name);
        size_t sep = 0u;
        if (used > 0u) {
            sep = 1u;
        }
        if ((used + sep + l + 1u) > len) {
            break;
        }
        if (sep != 0u) {
            buf[used] = ' ';
            used++;
        }
        (void)memcpy(&buf[used], name, l + 1u);
        used += l;
    }
}
