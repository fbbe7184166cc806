/*
 * The Cortex-M4 step bench (bench/m4/run): the flights of build/bench/m4/flights.c replayed
 * in QEMU's mps2-an386 under -icount shift=0 (one instruction = 1 ns of virtual time), as
 * bench/step_bench.c replays them on the host: frames through the node's receive path
 * (node_handle_frame), a step on each good local_velocity frame and LANDD_NODE_BACKUP_STEP_US
 * after the last one when none came, each run a fresh detector.
 *
 * Pass 1, timed: at every step landd_step() (gen/ mc tables), mc_direct_step() (the
 * hand-written baseline) and an empty function of the same signature, each between two
 * reads of SysTick's counter (25 MHz in this QEMU model: one tick per 40 instructions, the
 * sums over all steps are printed and bench/m4/run divides); the empty call is the
 * overhead to subtract (the reads, the argument set-up, the call). Outputs are compared on
 * every step: a mismatch voids the comparison, as in step_bench --impl check.
 * Pass 2, stack: the same steps again, the 8 KiB below the stack pointer painted before
 * each call and scanned after it: the deepest word each function overwrote.
 * Pass 1 also times the intake: node_handle_frame() and the hand-written decode
 * (intake_direct.c) on every frame, and compares their verdicts and inputs after each.
 * Passes 3 and 4, node: a node_t of its own fed the same frames through node_handle_frame()
 * and node_step() (the node's whole step path: the step, its checks, the frames packed),
 * timed (3) and stack-probed (4).
 * Calibration: SysTick ticks of a loop of exactly 2 * BM4_CAL_N + 1 instructions (systick.h).
 *
 * Output (semihosting, one line each): "m4: key=value ..."; exit status 1 on a mismatch.
 */
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "flights.h"
#include "intake_direct.h"
#include "landd_gen.h"
#include "mc_direct.h"
#include "node.h"
#include "semihost.h"
#include "systick.h"

#define PAINT_WORDS 2048u /* 8 KiB of the 16 KiB stack */
#define PATTERN 0xA5C3E1F0u

static node_t node;  /* the receive path of passes 1 and 2 */
static node_t pnode; /* pass 3 */
static landd_t core, pcore;
static mc_direct_t direct;

static uint64_t ticks_core, ticks_direct, ticks_empty, ticks_node;
static uint32_t stack_core, stack_direct, stack_node, stack_rx;
static bool stack_overflow;
static uint64_t steps, backup_steps, frames, transitions, mismatches, node_steps;

/* The intake: node_handle_frame on every frame of the flight (classification, decode, E2E,
 * the core's whole-sample write), the hand-written decode of the same frame into inputs of
 * its own (intake_direct.c), and an empty call of their signature to subtract. A frame on
 * which the two differ (verdict, or any value, good bit, stamp written) is a mismatch. */
static uint64_t ticks_rx, ticks_rx_direct, ticks_rx_empty, rx_mismatches;
static landd_inputs_t direct_in;
static node_rx_t direct_last;

static bool same_inputs(const landd_inputs_t *a, const landd_inputs_t *b)
{
    if ((a->good != b->good) || (a->received != b->received)) {
        return false;
    }
    for (unsigned i = 0; i < (unsigned)LANDD_MAX_SIGNALS; i++) {
        /* bit for bit: both store the same float or neither writes it */
        if (memcmp(&a->value[i], &b->value[i], sizeof a->value[i]) != 0) {
            return false;
        }
    }
    for (unsigned g = 0; g < (unsigned)LANDD_MAX_GROUPS; g++) {
        if (a->stamp_us[g] != b->stamp_us[g]) {
            return false;
        }
    }
    return true;
}

__attribute__((noipa)) static bool empty_rx(node_t *n, const node_frame_t *f)
{
    (void)n;
    (void)f;
    return false;
}

/* The hand-written decode behind the node's call signature, so that the empty call
 * subtracted is the same for both. */
__attribute__((noipa)) static bool direct_rx(node_t *n, const node_frame_t *f)
{
    (void)n;
    direct_last = intake_direct_frame(&direct_in, f);
    return direct_last == NODE_RX_GOOD;
}

__attribute__((noipa)) static landd_status_t empty_step(landd_t *d, uint64_t t, const landd_inputs_t *in,
                                                        landd_output_t *o)
{
    (void)d;
    (void)t;
    (void)in;
    (void)o;
    return LANDD_OK;
}

/* Paints the PAINT_WORDS below sp, runs call, finds the deepest word it changed. */
#define PROBE(max, call)                                                                                              \
    do {                                                                                                               \
        uint32_t *sp_;                                                                                                 \
        __asm volatile("mov %0, sp" : "=r"(sp_));                                                                      \
        uint32_t *lo_ = sp_ - PAINT_WORDS;                                                                             \
        for (volatile uint32_t *p_ = lo_; p_ < sp_; p_++) {                                                            \
            *p_ = PATTERN;                                                                                             \
        }                                                                                                              \
        call;                                                                                                          \
        volatile uint32_t *q_ = lo_;                                                                                   \
        while ((q_ < sp_) && (*q_ == PATTERN)) {                                                                       \
            q_++;                                                                                                      \
        }                                                                                                              \
        if (q_ == lo_) {                                                                                               \
            stack_overflow = true;                                                                                     \
        }                                                                                                              \
        const uint32_t d_ = (uint32_t)((uintptr_t)sp_ - (uintptr_t)q_);                                              \
        if (d_ > (max)) {                                                                                              \
            (max) = d_;                                                                                                \
        }                                                                                                              \
    } while (0)

typedef enum { PASS_TIMED, PASS_STACK, PASS_NODE, PASS_NODE_STACK, PASS_COLLECT } pass_t;

typedef struct {
    pass_t pass;
    bool stepped;
    uint64_t last_step_us;
    uint32_t last_states;
} run_t;

#if defined(BENCH_PROFILE)
#define PROF_MAX 4096u
static landd_inputs_t prof_in[PROF_MAX];
static uint64_t prof_t[PROF_MAX];
static unsigned prof_n;
static uint64_t prof_frames; /* the frames the collecting pass took in (node_handle_frame) */
#endif

static void step(run_t *r, uint64_t t)
{
    landd_output_t oc = {0}, od = {0}, oe = {0};
#if defined(BENCH_PROFILE)
    if (r->pass == PASS_COLLECT) {
        if (prof_n < PROF_MAX) {
            prof_t[prof_n] = t;
            prof_in[prof_n] = node.in;
            prof_n++;
        }
        r->stepped = true;
        r->last_step_us = t;
        return;
    }
#endif
    if ((r->pass == PASS_NODE) || (r->pass == PASS_NODE_STACK)) {
        node_frame_t tx[NODE_MAX_TX];
        unsigned n_tx = 0;
        if (r->pass == PASS_NODE) {
            BM4_TIMED(ticks_node, (void)node_step(&pnode, t, tx, &n_tx));
            node_steps++;
        } else {
            PROBE(stack_node, (void)node_step(&pnode, t, tx, &n_tx));
        }
        r->stepped = true;
        r->last_step_us = t;
        return;
    }
    if (r->pass == PASS_TIMED) {
        BM4_TIMED(ticks_core, (void)landd_step(&core, t, &node.in, &oc));
        BM4_TIMED(ticks_direct, mc_direct_step(&direct, t, &node.in, &od));
        BM4_TIMED(ticks_empty, (void)empty_step(&core, t, &node.in, &oe));
        if ((oc.states != od.states) || (oc.conditions != od.conditions) || (oc.lost != od.lost)) {
            mismatches++;
        }
        if (r->stepped && (oc.states != r->last_states)) {
            transitions++;
        }
        steps++;
    } else {
        PROBE(stack_core, (void)landd_step(&core, t, &node.in, &oc));
        PROBE(stack_direct, mc_direct_step(&direct, t, &node.in, &od));
    }
    r->last_states = oc.states;
    r->stepped = true;
    r->last_step_us = t;
}

static void run(const bench_run_t *br, pass_t pass)
{
    run_t r = {.pass = pass};
    (void)landd_init(&core, &landd_spec, &landd_vehicle_mc);
    /* node only takes the frames in (core steps on its inputs); pnode steps a detector of
     * its own, configured as core is. */
    (void)landd_init(&pcore, &landd_spec, &landd_vehicle_mc);
    node_init(&node, &core, 0);
    node_init(&pnode, &pcore, 0);
    landd_inputs_clear(&direct_in);
    mc_direct_init(&direct, core.param);
    node_t *n = ((pass == PASS_NODE) || (pass == PASS_NODE_STACK)) ? &pnode : &node;
    const uint64_t t0 = bench_frames[br->first].t_us;
    for (unsigned i = br->first; i < br->first + br->count; i++) {
        const bench_frame_t *f = &bench_frames[i];
        const uint64_t t = f->t_us;
        for (;;) { /* the backup timer, armed from the first frame until a step happens */
            const uint64_t due = (r.stepped ? r.last_step_us : t0) + LANDD_NODE_BACKUP_STEP_US;
            if (t < due) {
                break;
            }
            if (pass == PASS_TIMED) {
                backup_steps++;
            }
            step(&r, due);
        }
        node_frame_t nf = {t, f->id, f->flags, f->len, {0}};
        for (unsigned k = 0; k < f->len; k++) {
            nf.data[k] = f->data[k];
        }
        bool trigger;
        if (pass == PASS_STACK) {
            PROBE(stack_rx, trigger = node_handle_frame(n, &nf));
        } else if (pass == PASS_TIMED) {
            BM4_TIMED(ticks_rx, trigger = node_handle_frame(n, &nf));
            bool good = false;
            BM4_TIMED(ticks_rx_direct, good = direct_rx(n, &nf));
            bool none = false;
            BM4_TIMED(ticks_rx_empty, none = empty_rx(n, &nf));
            (void)none;
            (void)good;
            if ((direct_last != n->last_rx) || !same_inputs(&n->in, &direct_in)) {
                rx_mismatches++;
            }
        } else {
            trigger = node_handle_frame(n, &nf);
        }
        if (pass == PASS_TIMED) {
            frames++;
        }
#if defined(BENCH_PROFILE)
        if (pass == PASS_COLLECT) {
            prof_frames++;
        }
#endif
        if (trigger) {
            step(&r, t);
        }
    }
}


#if defined(BENCH_PROFILE)
/* The profile image (bench/m4/run, QEMU -d exec,in_asm): the first flight's step inputs
 * collected first (its frames through node_handle_frame: the intake's profile), then every step of the core, then every step of the hand-written
 * detector, each in a loop of its own, so that what runs between the first instruction of
 * prof_core and the first of prof_direct is the core's steps and nothing else. */
__attribute__((noinline)) static void prof_core(void)
{
    landd_output_t o;
    for (unsigned i = 0; i < prof_n; i++) {
        (void)landd_step(&core, prof_t[i], &prof_in[i], &o);
    }
}

__attribute__((noinline)) static void prof_direct(void)
{
    landd_output_t o;
    for (unsigned i = 0; i < prof_n; i++) {
        mc_direct_step(&direct, prof_t[i], &prof_in[i], &o);
    }
}

__attribute__((noinline)) static void prof_end(void)
{
    sh_write0("m4: profile");
    bm4_put("steps", prof_n);
    bm4_put("frames", prof_frames);
    sh_write0("\n");
}

int main(void)
{
    run(&bench_runs[0], PASS_COLLECT);
    (void)landd_init(&core, &landd_spec, &landd_vehicle_mc);
    mc_direct_init(&direct, core.param);
    prof_core();
    prof_direct();
    prof_end();
    sh_exit((prof_n < PROF_MAX) ? 0 : 1); /* the firmware's reset handler would wait after main */
}
#else
int main(void)
{
    bm4_systick_calibrate("m4");

    for (unsigned k = 0; k < bench_n_runs; k++) {
        const bench_run_t *br = &bench_runs[k];
        ticks_core = ticks_direct = ticks_empty = ticks_node = ticks_rx = ticks_rx_direct = ticks_rx_empty = 0;
        stack_core = stack_direct = stack_node = stack_rx = 0;
        steps = backup_steps = frames = transitions = mismatches = node_steps = rx_mismatches = 0;
        stack_overflow = false;
        run(br, PASS_TIMED);
        run(br, PASS_STACK);
        run(br, PASS_NODE);
        run(br, PASS_NODE_STACK);
        sh_write0("m4: run=");
        sh_write0(br->name);
        bm4_put("frames", frames);
        bm4_put("steps", steps);
        bm4_put("backup_steps", backup_steps);
        bm4_put("transitions", transitions);
        bm4_put("mismatches", mismatches);
        bm4_put("ticks_core", ticks_core);
        bm4_put("ticks_direct", ticks_direct);
        bm4_put("ticks_empty", ticks_empty);
        bm4_put("node_steps", node_steps);
        bm4_put("ticks_node", ticks_node);
        bm4_put("ticks_rx", ticks_rx);
        bm4_put("ticks_rx_direct", ticks_rx_direct);
        bm4_put("ticks_rx_empty", ticks_rx_empty);
        bm4_put("rx_mismatches", rx_mismatches);
        bm4_put("stack_core", stack_core);
        bm4_put("stack_direct", stack_direct);
        bm4_put("stack_node_step", stack_node);
        bm4_put("stack_node_rx", stack_rx);
        bm4_put("stack_overflow", stack_overflow ? 1u : 0u);
        sh_write0("\n");
        if ((mismatches != 0u) || (rx_mismatches != 0u) || stack_overflow) {
            sh_exit(1);
        }
    }
    sh_write0("m4: done\n");
    sh_exit(0); /* the firmware's reset handler would wait after main */
}
#endif
