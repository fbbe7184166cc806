/* landd core interpreter: see the design notes in landd.h. */
#include "landd.h"

#include <math.h>
#include <string.h>

static bool is_finite(float x) { return (x == x) && ((x - x) == 0.0f); }

static bool name_equal(const char *a, const char *b)
{
    return (a != NULL) && (b != NULL) && (strcmp(a, b) == 0);
}

float landd_norm2(float a, float b) { return sqrtf((a * a) + (b * b)); }
float landd_norm3(float a, float b, float c) { return sqrtf((a * a) + (b * b) + (c * c)); }

static bool tables_fit(const landd_spec_t *s, const landd_vehicle_t *v)
{
    return (s->abi == (uint32_t)LANDD_CORE_ABI) && (s->n_params <= (unsigned)LANDD_MAX_PARAMS) &&
           (s->n_states <= 32u) && (s->n_conditions <= 32u) &&
           (((unsigned)s->n_states + (unsigned)s->n_conditions) <= (unsigned)LANDD_MAX_FLAGS) &&
           (s->n_signals <= (unsigned)LANDD_MAX_SIGNALS) && (s->n_groups <= (unsigned)LANDD_MAX_GROUPS) &&
           (v->n_flags <= (unsigned)LANDD_MAX_FLAGS) && (v->n_timers <= (unsigned)LANDD_MAX_TIMERS) &&
           (v->n_holds <= (unsigned)LANDD_MAX_HOLDS);
}

landd_status_t landd_init(landd_t *d, const landd_spec_t *spec, const landd_vehicle_t *vehicle)
{
    if ((d == NULL) || (spec == NULL) || (vehicle == NULL) || !tables_fit(spec, vehicle)) {
        return LANDD_ERR_ARG;
    }
    (void)memset(d, 0, sizeof(*d));
    d->spec = spec;
    d->vehicle = vehicle;
    for (unsigned i = 0; i < spec->n_params; i++) {
        d->param[i] = spec->params[i].def;
    }
    d->flags = vehicle->initial_flags;
    d->requested = vehicle->initial_flags;
    return LANDD_OK;
}

float landd_get_param(const landd_t *d, unsigned id)
{
    return ((d != NULL) && (d->spec != NULL) && (id < d->spec->n_params)) ? d->param[id] : NAN;
}

/* One value on its own: finite, in range, whole where the type asks it. */
static landd_status_t value_ok(const landd_param_info_t *p, float value)
{
    if (!is_finite(value)) {
        return LANDD_ERR_NOT_FINITE;
    }
    if ((value < p->min) || (value > p->max)) {
        return LANDD_ERR_RANGE;
    }
    if ((p->type != (uint8_t)LANDD_PTYPE_FLOAT) && (floorf(value) != value)) {
        return LANDD_ERR_NOT_INTEGER;
    }
    return LANDD_OK;
}

/* Every rule on a candidate set. */
static landd_status_t rules_hold(const landd_spec_t *spec, const float *candidate, unsigned *failed_rule)
{
    for (unsigned r = 0; r < spec->n_rules; r++) {
        if (!spec->rules[r].holds(candidate)) {
            if (failed_rule != NULL) {
                *failed_rule = r;
            }
            return LANDD_ERR_RULE;
        }
    }
    return LANDD_OK;
}

landd_status_t landd_check_param(const landd_t *d, unsigned id, float value, unsigned *failed_rule)
{
    if ((d == NULL) || (d->spec == NULL) || (id >= d->spec->n_params)) {
        return LANDD_ERR_ARG;
    }
    const landd_status_t st = value_ok(&d->spec->params[id], value);
    if (st != LANDD_OK) {
        return st;
    }
    /* Rules see the candidate set; the live set is not touched. */
    float candidate[LANDD_MAX_PARAMS];
    (void)memcpy(candidate, d->param, sizeof(candidate));
    candidate[id] = value;
    return rules_hold(d->spec, candidate, failed_rule);
}

landd_status_t landd_set_param(landd_t *d, unsigned id, float value, unsigned *failed_rule)
{
    const landd_status_t st = landd_check_param(d, id, value, failed_rule);
    if (st == LANDD_OK) {
        d->param[id] = value;
    }
    return st;
}

landd_status_t landd_set_params(landd_t *d, const float *values, uint32_t mask, unsigned *failed_rule)
{
    if ((d == NULL) || (d->spec == NULL) || (values == NULL)) {
        return LANDD_ERR_ARG;
    }
    const unsigned n = d->spec->n_params;
    if ((n < 32u) && ((mask >> n) != 0u)) {
        return LANDD_ERR_ARG; /* a bit for a parameter this spec does not have */
    }
    float candidate[LANDD_MAX_PARAMS];
    (void)memcpy(candidate, d->param, sizeof(candidate));
    for (unsigned i = 0; (i < n) && (i < 32u); i++) {
        if ((mask & ((uint32_t)1u << i)) != 0u) {
            const landd_status_t st = value_ok(&d->spec->params[i], values[i]);
            if (st != LANDD_OK) {
                return st;
            }
            candidate[i] = values[i];
        }
    }
    const landd_status_t st = rules_hold(d->spec, candidate, failed_rule);
    if (st == LANDD_OK) {
        (void)memcpy(d->param, candidate, sizeof(candidate));
    }
    return st;
}

void landd_inputs_clear(landd_inputs_t *in)
{
    if (in != NULL) {
        (void)memset(in, 0, sizeof(*in));
    }
}

static bool value_acceptable(const landd_signal_info_t *s, float v)
{
    if (!is_finite(v) || (v < s->min) || (v > s->max)) {
        return false;
    }
    return (s->type == (uint8_t)LANDD_STYPE_FLOAT) || (floorf(v) == v);
}

/* The signals of group g whose values a write would reject (signal bits); no state touched. */
static uint64_t rejected_values(const landd_spec_t *spec, const landd_group_info_t *g, const float *values)
{
    uint64_t bad = 0u;
    uint64_t bit = LANDD_BIT(g->first);
    for (unsigned k = 0; k < g->count; k++) {
        if (!value_acceptable(&spec->signals[(unsigned)g->first + k], values[k])) {
            bad |= bit;
        }
        bit <<= 1u;
    }
    return bad;
}

/* Stores a checked sample: bad (signal bits) are stored as lost, the rest as good. */
static void commit_sample(landd_inputs_t *in, const landd_spec_t *spec, unsigned group, uint64_t now_us,
                          const float *values, uint64_t bad)
{
    const landd_group_info_t *g = &spec->groups[group];
    /* The mask kept in a local and each signal's bit shifted along: a 64-bit shift by a
     * variable count is several instructions on a 32-bit MCU, and this runs on every frame. */
    uint64_t good = in->good;
    uint64_t bit = LANDD_BIT(g->first);
    for (unsigned k = 0; k < g->count; k++) {
        const unsigned i = (unsigned)g->first + k;
        if ((bad & bit) == 0u) {
            in->value[i] = values[k];
            good |= bit;
        } else {
            good &= ~bit;
        }
        bit <<= 1u;
    }
    /* A signal whose validity flag is false (or rejected) is not good either;
     * the generator only allows flags of the same group, so they were just written. */
    bit = LANDD_BIT(g->first);
    for (unsigned k = 0; k < g->count; k++) {
        const int vb = (int)spec->signals[(unsigned)g->first + k].valid_by;
        if ((vb >= 0) && (((good & LANDD_BIT((unsigned)vb)) == 0u) || (in->value[vb] == 0.0f))) {
            good &= ~bit;
        }
        bit <<= 1u;
    }
    in->good = good;
    in->stamp_us[group] = now_us;
    in->received |= (uint32_t)1u << group;
}

static bool write_args_ok(const landd_inputs_t *in, const landd_spec_t *spec, unsigned group, const float *values,
                          unsigned n)
{
    return (in != NULL) && (spec != NULL) && (values != NULL) && (group < spec->n_groups) &&
           (n == spec->groups[group].count);
}

landd_status_t landd_inputs_write(landd_inputs_t *in, const landd_spec_t *spec, unsigned group,
                                  uint64_t now_us, const float *values, unsigned n, uint64_t *rejected)
{
    if (!write_args_ok(in, spec, group, values, n)) {
        return LANDD_ERR_ARG;
    }
    const uint64_t bad = rejected_values(spec, &spec->groups[group], values);
    commit_sample(in, spec, group, now_us, values, bad);
    if (rejected != NULL) {
        *rejected = bad;
    }
    return (bad != 0u) ? LANDD_ERR_REJECTED : LANDD_OK;
}

landd_status_t landd_inputs_write_whole(landd_inputs_t *in, const landd_spec_t *spec, unsigned group,
                                        uint64_t now_us, const float *values, unsigned n, uint64_t lost_ok,
                                        uint64_t *rejected)
{
    if (!write_args_ok(in, spec, group, values, n)) {
        return LANDD_ERR_ARG;
    }
    const landd_group_info_t *g = &spec->groups[group];
    const uint64_t bad = rejected_values(spec, g, values);
    const uint64_t refused = bad & ~(lost_ok << g->first);
    if (rejected != NULL) {
        *rejected = refused;
    }
    if (refused != 0u) {
        return LANDD_ERR_REJECTED;
    }
    commit_sample(in, spec, group, now_us, values, bad);
    return LANDD_OK;
}

/* The one definition of freshness: written (received, in->received read once by the
 * caller), not in the future, younger than the timeout. */
static bool group_fresh(const landd_group_info_t *gi, uint32_t received, uint64_t stamp, unsigned g, uint64_t now_us)
{
    return ((received & ((uint32_t)1u << g)) != 0u) && (stamp <= now_us) && ((now_us - stamp) < gi->timeout_us);
}

static uint64_t fresh_signals(const landd_spec_t *spec, uint64_t now_us, const landd_inputs_t *in)
{
    uint64_t mask = 0;
    const uint32_t received = in->received;
    for (unsigned g = 0; g < spec->n_groups; g++) {
        const landd_group_info_t *gi = &spec->groups[g];
        if (group_fresh(gi, received, in->stamp_us[g], g, now_us)) {
            mask |= ((LANDD_BIT(gi->count) - 1u) << gi->first);
        }
    }
    return mask;
}

uint32_t landd_received_groups(const landd_inputs_t *in) { return (in != NULL) ? in->received : 0u; }

uint32_t landd_fresh_groups(const landd_spec_t *spec, const landd_inputs_t *in, uint64_t now_us)
{
    uint32_t mask = 0u;
    const uint32_t received = (in != NULL) ? in->received : 0u;
    for (unsigned g = 0; (spec != NULL) && (in != NULL) && (g < spec->n_groups); g++) {
        if (group_fresh(&spec->groups[g], received, in->stamp_us[g], g, now_us)) {
            mask |= (uint32_t)1u << g;
        }
    }
    return mask;
}

bool landd_input_good(const landd_inputs_t *in, unsigned sig, float *value)
{
    const bool good = (in != NULL) && (sig < (unsigned)LANDD_MAX_SIGNALS) && ((in->good & LANDD_BIT(sig)) != 0u);
    if (good && (value != NULL)) {
        *value = in->value[sig];
    }
    return good;
}

/* PX4's Hysteresis: the flag follows the request once it has been held for the dwell.
 * *requested is the step's copy of d->requested. */
static bool run_timer(landd_t *d, const landd_segment_t *t, bool request, uint32_t now32, uint64_t ok,
                      landd_flags_t *requested)
{
    const landd_flags_t bit = LANDD_FLAG(t->flag);
    const bool state = (d->flags & bit) != 0u;
    if (request == state) {
        *requested = (*requested & ~bit) | (state ? bit : 0u);
        return state;
    }
    if (((*requested & bit) != 0u) != request) {
        *requested = (*requested & ~bit) | (request ? bit : 0u);
        d->since_us[t->slot] = now32;
    }
    const uint64_t dwell = landd_dwell_us(request ? t->rise(d, ok) : t->fall(d, ok));
    return ((uint64_t)(uint32_t)(now32 - d->since_us[t->slot]) >= dwell) ? request : state;
}

/* Before a step more than LANDD_MAX_STEP_GAP_US after the last: every timer's start moves
 * so that its elapsed time is what it is, at most LANDD_MAX_DWELL_US (which fires any wait). */
static void rebase_timers(landd_t *d, uint64_t now_us)
{
    const uint64_t gap = now_us - d->last_now_us;
    const uint32_t last32 = (uint32_t)d->last_now_us;
    for (unsigned t = 0; t < d->vehicle->n_timers; t++) {
        uint64_t elapsed = (uint64_t)(uint32_t)(last32 - d->since_us[t]) + gap;
        if (elapsed > LANDD_MAX_DWELL_US) {
            elapsed = LANDD_MAX_DWELL_US;
        }
        d->since_us[t] = (uint32_t)(now_us - elapsed);
    }
}

landd_status_t landd_step(landd_t *d, uint64_t now_us, const landd_inputs_t *in, landd_output_t *out)
{
    if ((d == NULL) || (d->vehicle == NULL) || (in == NULL) || (out == NULL)) {
        return LANDD_ERR_ARG;
    }
    landd_status_t status = LANDD_OK;
    const landd_vehicle_t *veh = d->vehicle;
    const uint32_t now32 = (uint32_t)now_us;
    uint64_t ok = 0u; /* the signals good and fresh in this step: one mask, computed once */
    if (d->stepped && (now_us < d->last_now_us)) {
        /* Distrust this step: nothing is fresh, and pending waits start again from now. */
        d->time_faults++;
        for (unsigned t = 0; t < veh->n_timers; t++) {
            d->since_us[t] = now32;
        }
        status = LANDD_ERR_TIME;
    } else {
        if (d->stepped && ((now_us - d->last_now_us) > LANDD_MAX_STEP_GAP_US)) {
            rebase_timers(d, now_us);
        }
        ok = in->good & fresh_signals(d->spec, now_us, in);
    }
    d->last_now_us = now_us;
    d->stepped = true;
    landd_flags_t requested = d->requested;
    const landd_segment_t *s = veh->segments;
    /* MISRA 18.4 (advisory): a pointer walk over the segment table, from its start to one
     * past its last segment (n_segments is the generated table's own length). */
    /* cppcheck-suppress misra-c2012-18.4 */
    const landd_segment_t *const end = s + veh->n_segments;
    for (; s < end; s++) {
        const bool request = s->run(d, in, ok);
        if (s->flag != LANDD_NO_TIMER) {
            const landd_flags_t bit = LANDD_FLAG(s->flag);
            d->flags = run_timer(d, s, request, now32, ok, &requested) ? (d->flags | bit) : (d->flags & ~bit);
        }
    }
    d->requested = requested;
    const uint64_t flags = d->flags;
    out->states = (uint32_t)(flags & (LANDD_BIT(d->spec->n_states) - 1u));
    out->conditions = (uint32_t)((flags >> d->spec->n_states) & (LANDD_BIT(d->spec->n_conditions) - 1u));
    out->lost = ~ok & ((d->spec->n_signals >= 64u) ? ~0ULL : (LANDD_BIT(d->spec->n_signals) - 1u));
    return status;
}

int landd_find_param(const landd_spec_t *spec, const char *name)
{
    for (unsigned i = 0; (spec != NULL) && (i < spec->n_params); i++) {
        if (name_equal(spec->params[i].name, name)) {
            return (int)i;
        }
    }
    return -1;
}

int landd_find_signal(const landd_spec_t *spec, const char *name)
{
    for (unsigned i = 0; (spec != NULL) && (i < spec->n_signals); i++) {
        if (name_equal(spec->signals[i].name, name)) {
            return (int)i;
        }
    }
    return -1;
}

const landd_vehicle_t *landd_find_vehicle(const landd_spec_t *spec, const char *name)
{
    for (unsigned i = 0; (spec != NULL) && (i < spec->n_vehicles); i++) {
        if (name_equal(spec->vehicles[i]->name, name)) {
            return spec->vehicles[i];
        }
    }
    return NULL;
}
