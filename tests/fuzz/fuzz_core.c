/*
 * libFuzzer target: the core (runtime/core/landd.c) stepped by an arbitrary script of
 * input samples (any float, NaN and infinities included), parameter changes and time
 * steps (forward, huge, backward).
 * Input: byte 0 picks the vehicle; then records, each an opcode byte and its operands:
 *   0 write a group: group byte, then one float per signal of the group
 *   1 set a parameter: id byte, float
 *   2 step: time delta, u16 ms (bit 15: backwards by the low bits)
 *   3 run: up to 255 steps, 10 ms apart, each group written before each step with
 *     the values it was last given (sensors repeating themselves: long dwells reachable)
 * Invariants checked after every step, beyond "no crash":
 *   - the vehicle's chain (spec `chain:`, fuzz_chain.h): each state only within the one
 *     before it;
 *   - disarm_request only while COM_DISARM_LAND > 0, armed (good, fresh, 1) and landed;
 *     and it rises only once landed has held without a break for COM_DISARM_LAND (timed
 *     here, restarted on a backward time step, as the core restarts its waits; a later
 *     change of the parameter does not retract a request already made);
 *   - a rejected parameter leaves every parameter as it was; an accepted one is stored;
 *   - the time-fault count never decreases and grows exactly on backward steps.
 */
#include <stdlib.h>

#include "fuzz_chain.h"
#include "fuzz_states.h"
#include "fuzz_input.h"
#include "landd_gen.h"

#define check(cond) ((cond) ? (void)0 : abort())
#define RUN_STEP_US 10000u
/* Steps one input may ask for in runs: 40 s of flight (the scripted one takes 21 s), so
 * that no input costs more than a few ms and the fuzzer keeps its pace. */
#define MAX_RUN_STEPS 4000u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct {
    landd_t d;
    landd_inputs_t in;
    landd_output_t out;
    const fuzz_chain_t *chain;
    uint64_t now_us;
    float last[LANDD_MAX_GROUPS][LANDD_MAX_SIGNALS]; /* what each group was last given */
    uint32_t written;
    fuzz_landed_t landed;
    int requested;
    uint32_t time_faults;
} world_t;

static void check_step(world_t *w, uint64_t now_us)
{
    const int backwards = w->d.stepped && (now_us < w->d.last_now_us);
    const uint32_t faults_before = w->d.time_faults;
    const landd_status_t st = landd_step(&w->d, now_us, &w->in, &w->out);
    check((st == LANDD_OK) || (st == LANDD_ERR_TIME));
    check((st == LANDD_ERR_TIME) == backwards);
    check(w->d.time_faults == faults_before + (backwards ? 1u : 0u));
    w->now_us = now_us;

    const uint32_t s = w->out.states;
    const int landed = fuzz_check_states(w->chain, s, &w->landed, now_us, backwards);
    const int request = (s & LANDD_STATE_DISARM_REQUEST) != 0u;
    if (request) {
        const float delay = landd_get_param(&w->d, LANDD_PARAM_COM_DISARM_LAND);
        const int armed_ok = ((w->out.lost & LANDD_BIT(LANDD_SIG_ARMED)) == 0u) &&
                             (w->in.value[LANDD_SIG_ARMED] == 1.0f);
        check(delay > 0.0f);
        check(armed_ok && landed);
        if (!w->requested) {
            check(w->landed.valid && ((now_us - w->landed.since_us) >= landd_dwell_us(delay)));
        }
    }
    w->requested = request;
}

static void write_values(world_t *w, unsigned g, const float *v)
{
    const landd_group_info_t *gi = &landd_spec.groups[g];
    uint64_t rejected = ~0ULL;
    const landd_status_t st = landd_inputs_write(&w->in, &landd_spec, g, w->now_us, v, gi->count, &rejected);
    check((st == LANDD_OK) || (st == LANDD_ERR_REJECTED));
    check((st == LANDD_OK) == (rejected == 0u));
    /* Whatever was refused is not good; whatever is good is what was written. */
    check((w->in.good & rejected) == 0u);
    for (unsigned k = 0; k < gi->count; k++) {
        const unsigned i = gi->first + k;
        if ((w->in.good & LANDD_BIT(i)) != 0u) {
            check(w->in.value[i] == v[k]);
        }
    }
    memcpy(w->last[g], v, sizeof(float) * gi->count);
    w->written |= 1u << g;
}

static void write_group(world_t *w, fuzz_in_t *in)
{
    const unsigned g = take_u8(in) % landd_spec.n_groups;
    const landd_group_info_t *gi = &landd_spec.groups[g];
    float v[LANDD_MAX_SIGNALS];
    for (unsigned k = 0; k < gi->count; k++) {
        const landd_signal_info_t *si = &landd_spec.signals[gi->first + k];
        v[k] = take_float(in, si->min, si->max);
    }
    write_values(w, g, v);
}

static void set_param(world_t *w, fuzz_in_t *in)
{
    const unsigned id = take_u8(in) % (landd_spec.n_params + 1u); /* one past: an unknown id */
    const landd_param_info_t *p = (id < landd_spec.n_params) ? &landd_spec.params[id] : NULL;
    const float v = take_float(in, (p != NULL) ? p->min : 0.0f, (p != NULL) ? p->max : 1.0f);
    float before[LANDD_MAX_PARAMS];
    memcpy(before, w->d.param, sizeof(before));
    const landd_status_t st = landd_set_param(&w->d, id, v, NULL);
    if (st == LANDD_OK) {
        check(p != NULL);
        check(w->d.param[id] == v);
        check(isfinite(v) && (v >= p->min) && (v <= p->max));
        before[id] = v;
    }
    check(memcmp(before, w->d.param, sizeof(before)) == 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static world_t w; /* large: not on the stack */
    fuzz_in_t in = {data, size};
    const unsigned vi = take_u8(&in) % landd_spec.n_vehicles;
    memset(&w, 0, sizeof(w));
    check(landd_init(&w.d, &landd_spec, landd_spec.vehicles[vi]) == LANDD_OK);
    landd_inputs_clear(&w.in);
    w.chain = fuzz_chain_of(landd_spec.vehicles[vi]->name);
    w.now_us = 1000000u;
    unsigned run_budget = MAX_RUN_STEPS;
    while (fuzz_more(&in)) {
        switch (take_u8(&in) % 4u) {
        case 0:
            write_group(&w, &in);
            break;
        case 1:
            set_param(&w, &in);
            break;
        case 2: {
            const uint16_t dt = take_u16(&in);
            const uint64_t delta = (uint64_t)(dt & 0x7fffu) * 1000u;
            const uint64_t t = ((dt & 0x8000u) != 0u) ? ((w.now_us > delta) ? (w.now_us - delta) : 0u)
                                                      : (w.now_us + delta);
            check_step(&w, t);
            break;
        }
        default: {
            unsigned n = take_u8(&in);
            n = (n < run_budget) ? n : run_budget;
            run_budget -= n;
            for (unsigned k = 0; k < n; k++) {
                w.now_us += RUN_STEP_US;
                for (unsigned g = 0; g < landd_spec.n_groups; g++) {
                    if ((w.written & (1u << g)) != 0u) {
                        write_values(&w, g, w.last[g]);
                    }
                }
                check_step(&w, w.now_us);
            }
            break;
        }
        }
    }
    return 0;
}
