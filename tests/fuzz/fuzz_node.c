/*
 * libFuzzer target: the node's frame handling and stepping (runtime/node/node.c, the
 * code build/landd runs, without its OS part) fed raw CAN frames, as main.c feeds it:
 * every frame to node_handle_frame(), a step on each good trigger frame, and the backup
 * step when none came for LANDD_NODE_BACKUP_STEP_US.
 * Input: byte 0 picks the vehicle; then records:
 *   0 a frame: flags byte (bit0 extended, bit1 RTR, bit2 error), id u16 (extended: and
 *     one more byte), length byte (mod 9), 8 data bytes, a delay byte (ms) before it
 *   1 run: up to 255 periods of 10 ms, in each of which the latest frame given for each
 *     input ID is sent again (a bus repeating itself: long dwells are reachable)
 *   2 clock: u16 ms forward (bit 15: backwards), then a step
 *   3 a bus error, or a failed send of what the latest step produced
 * Invariants, beyond "no crash":
 *   - rx_frames counts every frame, and equals the good ones plus every rejection cause
 *     (the E2E ones included); no counter ever decreases; built against the E2E variant
 *     spec (fuzz_node_e2e), no more protected frames pass than were good or later refused
 *     for their values;
 *   - a rejected frame leaves the detector's inputs exactly as they were;
 *   - the spec's chain holds in every step's states;
 *   - a disarm frame goes out only while the vehicle is armed, COM_DISARM_LAND > 0 and
 *     landed has held for COM_DISARM_LAND without a break (timed here);
 *   - every frame sent is an output frame of the spec, with its ID and length.
 */
#include <stdlib.h>

#include "fuzz_chain.h"
#include "fuzz_states.h"
#include "fuzz_input.h"
#include "node.h"

#define check(cond) ((cond) ? (void)0 : abort())
#define RUN_PERIOD_US 10000u
/* Periods one input may ask for in runs: 40 s of flight (the scripted one takes 21 s). */
#define MAX_RUN_PERIODS 4000u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct {
    uint32_t id;
    unsigned flags;
    uint8_t len;
    uint8_t data[8];
} frame_t;

typedef struct {
    node_t node;
    const fuzz_chain_t *chain;
    uint64_t now_us;
    uint32_t good;
    landd_node_counters_t seen; /* counters as of the last check */
    frame_t latest[LANDD_N_FRAMES];
    uint32_t have_latest;
    fuzz_landed_t landed;
    node_frame_t tx[NODE_MAX_TX];
    unsigned n_tx;
} world_t;

static void check_counters(world_t *w)
{
    const landd_node_counters_t *c = &w->node.counters;
    const uint32_t rejected = c->rejected_dlc + c->rejected_unknown + c->rejected_rtr + c->rejected_error +
                              c->rejected_range + c->rejected_invalid + c->rejected_e2e_crc +
                              c->rejected_e2e_repeated + c->rejected_e2e_sequence + c->rejected_e2e_counter;
    check(c->rx_frames == w->good + rejected);
    /* Every protected frame that got past the check was accepted once; the rest are good
     * frames of unprotected IDs. */
    check(c->e2e_accepted <= w->good + c->rejected_range + c->rejected_invalid);
    check(c->e2e_accepted >= w->seen.e2e_accepted && c->e2e_lost >= w->seen.e2e_lost &&
          c->rejected_e2e_crc >= w->seen.rejected_e2e_crc && c->rejected_e2e_repeated >= w->seen.rejected_e2e_repeated &&
          c->rejected_e2e_sequence >= w->seen.rejected_e2e_sequence &&
          c->rejected_e2e_counter >= w->seen.rejected_e2e_counter);
    check(c->rx_frames >= w->seen.rx_frames && c->rejected_dlc >= w->seen.rejected_dlc &&
          c->rejected_unknown >= w->seen.rejected_unknown && c->rejected_rtr >= w->seen.rejected_rtr &&
          c->rejected_error >= w->seen.rejected_error && c->rejected_range >= w->seen.rejected_range &&
          c->rejected_invalid >= w->seen.rejected_invalid && c->bus_errors >= w->seen.bus_errors &&
          c->time_faults >= w->seen.time_faults);
    w->seen = *c;
}

/* One received frame as a port hands it to the node (node_frame_t). */
static bool rx_frame(node_t *n, uint32_t id, unsigned flags, const uint8_t *data, uint8_t len, uint64_t t_us)
{
    node_frame_t f;
    memset(&f, 0, sizeof(f));
    f.t_us = t_us;
    f.id = id;
    f.flags = (uint8_t)flags;
    f.len = len;
    if (data != NULL) {
        memcpy(f.data, data, (len <= sizeof(f.data)) ? len : sizeof(f.data));
    }
    return node_handle_frame(n, &f);
}

/* The spec's frame index of a frame the node sent. */
static unsigned tx_index(const node_frame_t *t)
{
    return (unsigned)landd_frame_lookup(t->id, (t->flags & NODE_FRAME_EXT) != 0u);
}

static void step(world_t *w, uint64_t now_us)
{
    const int backwards = w->node.stepped && (now_us < w->node.last_step_us);
    const landd_status_t st = node_step(&w->node, now_us, w->tx, &w->n_tx);
    check((st == LANDD_OK) || (st == LANDD_ERR_TIME));
    check(w->n_tx <= NODE_MAX_TX);
    const uint32_t s = w->node.out.states;
    const int landed = fuzz_check_states(w->chain, s, &w->landed, now_us, backwards);
    for (unsigned i = 0; i < w->n_tx; i++) {
        const node_frame_t *t = &w->tx[i];
        check(tx_index(t) < LANDD_N_FRAMES);
        const landd_frame_info_t *fi = &landd_frames[tx_index(t)];
        check(fi->direction == (uint8_t)LANDD_DIR_OUT);
        check((t->id == fi->id) && (t->len == fi->dlc) && (((t->flags & NODE_FRAME_EXT) != 0u) == fi->extended));
        if (tx_index(t) == LANDD_FRAME_DISARM) {
            const float delay = landd_get_param(w->node.det, LANDD_PARAM_COM_DISARM_LAND);
            check(w->node.armed && (delay > 0.0f) && !backwards);
            check(landed && w->landed.valid && ((now_us - w->landed.since_us) >= landd_dwell_us(delay)));
        }
    }
    check_counters(w);
}

static void deliver(world_t *w, const frame_t *f)
{
    static landd_inputs_t before;
    before = w->node.in;
    const bool trigger = rx_frame(&w->node, f->id, f->flags, f->data, f->len, w->now_us);
    if (w->node.last_rx == NODE_RX_GOOD) {
        w->good++;
    } else {
        check(!trigger);
        check(memcmp(&before, &w->node.in, sizeof(before)) == 0);
    }
    const int idx = landd_frame_lookup(f->id, (f->flags & NODE_FRAME_EXT) != 0u);
    if ((idx >= 0) && (landd_frames[idx].direction == (uint8_t)LANDD_DIR_IN)) {
        w->latest[idx] = *f;
        w->have_latest |= 1u << (unsigned)idx;
    }
    check_counters(w);
    if (trigger || !w->node.stepped || ((w->now_us - w->node.last_step_us) >= LANDD_NODE_BACKUP_STEP_US)) {
        step(w, w->now_us);
    }
}

static void take_frame(world_t *w, fuzz_in_t *in)
{
    frame_t f;
    memset(&f, 0, sizeof(f));
    const uint8_t fl = take_u8(in);
    f.flags = (fl & 1u ? NODE_FRAME_EXT : 0u) | (fl & 2u ? NODE_FRAME_RTR : 0u) | (fl & 4u ? NODE_FRAME_ERR : 0u);
    f.id = take_u16(in);
    f.id = ((f.flags & NODE_FRAME_EXT) != 0u) ? ((f.id | ((uint32_t)take_u8(in) << 16)) & 0x1fffffffu) : (f.id & 0x7ffu);
    f.len = (uint8_t)(take_u8(in) % 9u);
    take_bytes(in, f.data, sizeof(f.data));
    w->now_us += (uint64_t)take_u8(in) * 1000u;
    deliver(w, &f);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static world_t w; /* node_t is large: not on the stack */
    static landd_t det;
    fuzz_in_t in = {data, size};
    const unsigned vi = take_u8(&in) % landd_spec.n_vehicles;
    memset(&w, 0, sizeof(w));
    check(landd_init(&det, &landd_spec, landd_spec.vehicles[vi]) == LANDD_OK);
    w.now_us = 1000000u;
    node_init(&w.node, &det, w.now_us);
    w.chain = fuzz_chain_of(landd_spec.vehicles[vi]->name);
    unsigned run_budget = MAX_RUN_PERIODS;
    while (fuzz_more(&in)) {
        switch (take_u8(&in) % 4u) {
        case 0:
            take_frame(&w, &in);
            break;
        case 1: {
            unsigned n = take_u8(&in);
            n = (n < run_budget) ? n : run_budget;
            run_budget -= n;
            for (unsigned k = 0; k < n; k++) {
                w.now_us += RUN_PERIOD_US;
                for (unsigned f = 0; f < LANDD_N_FRAMES; f++) {
                    if ((w.have_latest & (1u << f)) != 0u) {
                        deliver(&w, &w.latest[f]);
                    }
                }
            }
            break;
        }
        case 2: {
            const uint16_t dt = take_u16(&in);
            const uint64_t delta = (uint64_t)(dt & 0x7fffu) * 1000u;
            w.now_us = ((dt & 0x8000u) != 0u) ? ((w.now_us > delta) ? (w.now_us - delta) : 0u) : (w.now_us + delta);
            step(&w, w.now_us);
            break;
        }
        default:
            if (((take_u8(&in) & 1u) != 0u) && (w.n_tx > 0u)) {
                node_tx_failed(&w.node, &w.tx[0]);
            } else {
                node_bus_error(&w.node);
            }
            check_counters(&w);
            break;
        }
    }
    return 0;
}
