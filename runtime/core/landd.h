/*
 * landd core: a table-driven land detector (PX4 semantics), portable C11.
 *
 * Design notes
 * ------------
 * - The detector is data: gen/ holds, per vehicle, tables generated from spec/. This file
 *   and landd.c are the whole interpreter; they know nothing of multicopters, only of
 *   these element kinds:
 *     condition  a flag computed from an expression; `only_if` false makes it hold;
 *                when a signal it needs is lost it takes its `on_lost` value;
 *     timer      a flag that follows a requested flag after the request held for
 *                `rise` seconds (becoming true) or `fall` seconds (becoming false),
 *                restarting the wait whenever the request changes (PX4's Hysteresis);
 *                states (ground contact, landed, ...) are timers marked as outputs;
 *     hold       a number sampled whenever `when` holds, else kept (hover thrust, latches);
 *     (lets are inlined by the generator and cost nothing here).
 *   Elements run in the order the generator derived from what each reads, once per step.
 *   The conditions and holds between two timers are compiled together into one generated
 *   function, a segment, that also returns the request of the timer that ends it; the
 *   step runs the vehicle's segments in order and, after each, that timer (landd_segment_t).
 *   Each element's needs are a constant mask in its segment, checked against the mask of
 *   good and fresh signals computed once when the step starts: one AND per check.
 *   The element table (landd_element_t) describes every element for introspection (names,
 *   kinds, flag and output bits); the step does not walk it.
 * - Flag bits: the generator puts each output state at its landd_output_t.states bit and
 *   each reported condition at n_states + its conditions bit, the other flags above them;
 *   a step's outputs are then the flags shifted and masked.
 * - No malloc, no OS calls, no global mutable state: everything lives in landd_t and
 *   landd_inputs_t, both owned by the caller. Tables are const. Time is injected.
 * - Loss: every signal has a "good" bit (finite, in range, its validity flag set) kept by
 *   landd_inputs_write(), and its group has a timeout. An expression whose needed signals
 *   are not all good and fresh is not evaluated: the element takes its lost value instead.
 * - A parameter change is checked for range, integrality and every cross-parameter rule;
 *   a rejected change leaves the detector exactly as it was.
 * - Time going backwards is not trusted: that step sees every input as lost and restarts
 *   pending waits, so no timer can fire early because of a clock jump.
 */
#ifndef LANDD_H
#define LANDD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h> /* memcpy: landd_f32_bits */

#ifdef __cplusplus
extern "C" {
#endif

/* Interface version between generated tables and this core; gen/landd_gen.h checks it. */
#define LANDD_CORE_ABI 2

/* Capacity limits: LANDD_MAX_PARAMS, _SIGNALS, _GROUPS (of the spec), _FLAGS, _TIMERS and
 * _HOLDS (the largest vehicle's), derived from the spec by the generator into
 * gen/landd_limits.h; they size landd_t and landd_inputs_t. gen/landd_gen.h refuses tables
 * that exceed them (a build that sets a smaller one with -D does not compile). */
#include "landd_limits.h"

#if !defined(LANDD_MAX_PARAMS) || !defined(LANDD_MAX_SIGNALS) || !defined(LANDD_MAX_GROUPS) || \
    !defined(LANDD_MAX_FLAGS) || !defined(LANDD_MAX_TIMERS) || !defined(LANDD_MAX_HOLDS)
#error "landd: landd_limits.h must define every LANDD_MAX_ capacity limit"
#endif
#if LANDD_MAX_PARAMS > 255 || LANDD_MAX_SIGNALS > 64 || LANDD_MAX_GROUPS > 32 || LANDD_MAX_FLAGS > 64 || \
    LANDD_MAX_TIMERS > 255 || LANDD_MAX_HOLDS > 32
#error "landd: capacity limits exceed the widths of the index and mask fields"
#endif
#if LANDD_MAX_PARAMS < 1 || LANDD_MAX_SIGNALS < 1 || LANDD_MAX_GROUPS < 1 || LANDD_MAX_FLAGS < 1 || \
    LANDD_MAX_TIMERS < 1 || LANDD_MAX_HOLDS < 1
#error "landd: every capacity limit is at least 1 (an array of each is declared)"
#endif

/* The flags of a detector, one bit per condition and timer: 32 bits when every vehicle fits. */
#if LANDD_MAX_FLAGS <= 32
typedef uint32_t landd_flags_t;
#else
typedef uint64_t landd_flags_t;
#endif
#define LANDD_FLAG(i) ((landd_flags_t)1u << (i))

/* The longest dwell time a timer accepts; longer (or NaN) expressions are clamped to it. */
#define LANDD_MAX_DWELL_S 3600u
#define LANDD_MAX_DWELL_US ((uint64_t)LANDD_MAX_DWELL_S * 1000000ULL)
/* Timers keep their start times as 32-bit microseconds (the low bits of now_us): a pending
 * wait is always shorter than LANDD_MAX_DWELL_US, so its elapsed time fits as long as two
 * steps are at most LANDD_MAX_STEP_GAP_US apart; a longer gap first moves every start
 * forward, keeping each wait's elapsed time (at most the longest dwell) exact. */
#define LANDD_MAX_STEP_GAP_US (0xffffffffULL - LANDD_MAX_DWELL_US)
#if (LANDD_MAX_DWELL_S * 1000000ULL) >= 0xffffffffULL
#error "landd: LANDD_MAX_DWELL_US must fit the 32-bit timer start times"
#endif

/* Names (of parameters, units, rules, signals, groups, elements, vehicles, states and
 * conditions) serve only the look-ups and logs of a node or a debugger. A build with
 * -DLANDD_NO_NAMES leaves their strings out of the generated tables: every name pointer is
 * NULL, landd_find_param/signal/vehicle find nothing, and the detector is unchanged. */
#ifdef LANDD_NO_NAMES
#define LANDD_NAME(s) NULL
#else
#define LANDD_NAME(s) s
#endif

#define LANDD_BIT(i) (1ULL << (i))
#define LANDD_DEG_TO_RAD 0.017453292519943295f

typedef enum {
    LANDD_OK = 0,
    LANDD_ERR_ARG,         /* null pointer, unknown index, wrong ABI, too many values */
    LANDD_ERR_NOT_FINITE,  /* NaN or infinity */
    LANDD_ERR_RANGE,       /* outside the parameter's [min, max] */
    LANDD_ERR_NOT_INTEGER, /* an int or bool parameter given a fraction */
    LANDD_ERR_RULE,        /* a cross-parameter rule would be violated */
    LANDD_ERR_TIME,        /* time went backwards: inputs treated as lost for this step */
    LANDD_ERR_REJECTED     /* some input values were rejected (they count as lost) */
} landd_status_t;

typedef struct landd landd_t;
typedef struct landd_inputs landd_inputs_t;

/* A dwell time in s; ok: the signals good and fresh in this step (see landd_segment_fn). */
typedef float (*landd_num_fn)(const landd_t *d, uint64_t ok);
typedef bool (*landd_rule_fn)(const float *param);

typedef enum { LANDD_PTYPE_FLOAT = 0, LANDD_PTYPE_INT, LANDD_PTYPE_BOOL } landd_param_type_t;
typedef enum { LANDD_STYPE_FLOAT = 0, LANDD_STYPE_BOOL, LANDD_STYPE_ENUM } landd_sig_type_t;
typedef enum { LANDD_EL_CONDITION = 0, LANDD_EL_TIMER, LANDD_EL_HOLD } landd_kind_t;

typedef struct {
    const char *name;
    const char *unit;
    float def;
    float min;
    float max;
    uint8_t type; /* landd_param_type_t */
} landd_param_info_t;

typedef struct {
    const char *name;
    const char *reason;
    landd_rule_fn holds;
} landd_rule_t;

typedef struct {
    const char *name;
    float min;
    float max;
    uint8_t group;
    uint8_t type;     /* landd_sig_type_t */
    int8_t valid_by;  /* index of the bool signal that must be true, or -1 */
} landd_signal_info_t;

typedef struct {
    const char *name;
    uint64_t timeout_us;
    uint8_t first; /* the group's signals are [first, first + count) */
    uint8_t count;
} landd_group_info_t;

/* One element, for introspection only (a debugger, a node listing): the step runs the
 * segments below. flag: condition/timer bit in the flags (-1 for a hold); slot: timer or
 * hold index (-1 for a condition); state_bit/report_bit: landd_output_t bits, or -1. */
typedef struct {
    uint8_t kind; /* landd_kind_t */
    int8_t flag;
    int8_t slot;
    int8_t state_bit;
    int8_t report_bit;
    const char *name;
} landd_element_t;

/* A segment: the generated function that runs, in order, the conditions and holds up to the
 * next timer and returns that timer's request (already its on_lost value when a signal it
 * needs is lost); then the interpreter runs the timer. The last segment of a vehicle may end
 * without a timer (flag LANDD_NO_TIMER; its return value is unused). ok: the mask of signals
 * good and fresh in this step, computed once when the step starts. */
typedef bool (*landd_segment_fn)(landd_t *d, const landd_inputs_t *in, uint64_t ok);
#define LANDD_NO_TIMER 0xffu

typedef struct {
    landd_segment_fn run;
    landd_num_fn rise; /* timer: rise time in s */
    landd_num_fn fall; /* timer: fall time in s */
    uint8_t flag;      /* timer: bit in landd_t.flags, or LANDD_NO_TIMER */
    uint8_t slot;      /* timer: landd_t.since_us index */
} landd_segment_t;

typedef struct {
    const char *name;
    const landd_segment_t *segments;
    const landd_element_t *elements;
    uint8_t n_segments;
    uint8_t n_elements;
    uint8_t n_flags;
    uint8_t n_timers;
    uint8_t n_holds;
    landd_flags_t initial_flags;
} landd_vehicle_t;

typedef struct {
    uint32_t abi; /* LANDD_CORE_ABI the tables were generated for */
    const char *version;
    const landd_param_info_t *params;
    const landd_rule_t *rules;
    const landd_signal_info_t *signals;
    const landd_group_info_t *groups;
    const landd_vehicle_t *const *vehicles;
    uint8_t n_params;
    uint8_t n_rules;
    uint8_t n_signals;
    uint8_t n_groups;
    uint8_t n_vehicles;
    uint8_t n_states;
    uint8_t n_conditions;
    const char *const *state_names;
    const char *const *condition_names;
} landd_spec_t;

/* The latest sample of every signal, owned by the caller and written per group. */
struct landd_inputs {
    float value[LANDD_MAX_SIGNALS];
    uint64_t good;                        /* per signal: last sample acceptable */
    uint64_t stamp_us[LANDD_MAX_GROUPS];  /* per group: time of the last write */
    uint32_t received;                    /* per group: written at least once */
};

/* One detector. All fields are private to landd.c; the caller only provides the storage. */
struct landd {
    uint64_t last_now_us;
    const landd_spec_t *spec;
    const landd_vehicle_t *vehicle;
    float param[LANDD_MAX_PARAMS];
    float hold[LANDD_MAX_HOLDS];
    uint32_t since_us[LANDD_MAX_TIMERS]; /* when the pending request of each timer began (low 32 bits) */
    landd_flags_t flags;     /* current value of every condition and timer */
    landd_flags_t requested; /* timers: the request being waited on */
    uint32_t sampled;        /* holds: sampled at least once */
    uint32_t time_faults;
    bool stepped;
};

typedef struct {
    uint32_t states;     /* bit per spec/landd.yaml outputs.states */
    uint32_t conditions; /* bit per spec/landd.yaml outputs.conditions */
    uint64_t lost;       /* signals lost in this step */
} landd_output_t;

/* Binds a detector to a vehicle's tables with every parameter at its default. */
landd_status_t landd_init(landd_t *d, const landd_spec_t *spec, const landd_vehicle_t *vehicle);

/* Checks value (finite, range, integer, rules) and applies it only if all pass.
 * On LANDD_ERR_RULE, *failed_rule (if non-NULL) names the first violated rule. */
landd_status_t landd_set_param(landd_t *d, unsigned id, float value, unsigned *failed_rule);

/* The same checks, without applying: what landd_set_param would return now. A caller that
 * must do something first (store the value) decides with it, on the detector itself. */
landd_status_t landd_check_param(const landd_t *d, unsigned id, float value, unsigned *failed_rule);

/* Sets every parameter i in mask (bit i) to values[i] as one set: each value is checked
 * (finite, range, integer), then every rule on the whole resulting set, so a rule may hold
 * only once several values are in. Applied only if all pass; otherwise d is unchanged and the
 * status is the first failure (*failed_rule as for landd_set_param). */
landd_status_t landd_set_params(landd_t *d, const float *values, uint32_t mask, unsigned *failed_rule);
float landd_get_param(const landd_t *d, unsigned id);

/* The bits of a float (IEEE 754 binary32 on every target landd builds for) and back: the
 * store blob and the parameter protocol carry a float as its 32 bits, and landd_dwell_us
 * reads its mantissa and exponent. memcpy is the way C defines to copy a representation.
 * MISRA 21.15 (required) asks memcpy for pointers to compatible types; the deviation is
 * these two functions alone, so that no other unit copies between types. */
static inline uint32_t landd_f32_bits(float f)
{
    uint32_t u = 0u;
    /* cppcheck-suppress misra-c2012-21.15 */
    (void)memcpy(&u, &f, sizeof(u));
    return u;
}

static inline float landd_f32_from_bits(uint32_t u)
{
    float f = 0.0f;
    /* cppcheck-suppress misra-c2012-21.15 */
    (void)memcpy(&f, &u, sizeof(f));
    return f;
}

/* A dwell of s seconds as the timers count it: 0 for s <= 0, LANDD_MAX_DWELL_US for NaN or
 * s >= LANDD_MAX_DWELL_S, else truncated to whole microseconds. Callers that time a dwell
 * of their own (the node's disarm check, test harnesses) use it to agree to the microsecond;
 * inline here so that each of them, the core's timers included, pays no call for it.
 *
 * Integer arithmetic only, so that a single-precision FPU (Cortex-M4F) needs no double
 * helper: s is mant * 2^-shift with a mantissa of at most 24 bits, so mant * 10^6 fits in
 * 44 bits and shifting it right is the exact product truncated, the value the former
 * (uint64_t)((double)s * 1e6) gave (exact in double: 44 < 53 bits). tests/unit/test_dwell.c
 * compares the two for every float below LANDD_MAX_DWELL_S. */
static inline uint64_t landd_dwell_us(float s)
{
    uint64_t us = LANDD_MAX_DWELL_US; /* NaN, or beyond the limit: wait as long as possible, never fire early */
    if (s <= 0.0f) {
        us = 0u;
    } else if (s < (float)LANDD_MAX_DWELL_S) {
        const uint32_t bits = landd_f32_bits(s);
        const uint32_t biased = (bits >> 23u) & 0xFFu;
        uint64_t mant = (uint64_t)bits & 0x7FFFFFu;
        uint32_t shift = 149u; /* a subnormal: mant * 2^-149 */
        if (biased != 0u) {
            mant |= 0x800000u; /* the implicit leading bit */
            shift = 150u - biased; /* s < 2^12 makes biased <= 138, so shift >= 12 */
        }
        const uint64_t scaled = mant * 1000000u;
        us = 0u; /* shifts of 64 and more: below a microsecond */
        if (shift < 64u) {
            us = scaled >> shift;
        }
    } else {
        /* keeps the maximum */
    }
    return us;
}

/* Runs every element once at time now_us (microseconds, any epoch, non-decreasing). */
landd_status_t landd_step(landd_t *d, uint64_t now_us, const landd_inputs_t *in, landd_output_t *out);

/* Clears all inputs (nothing received yet). */
void landd_inputs_clear(landd_inputs_t *in);

/* Stores a new sample of one group: values[i] is signal first+i. Each value is checked
 * (finite, range, bool 0/1, enum member); a rejected value makes its signal lost until the
 * next good sample. Returns LANDD_ERR_REJECTED and sets *rejected (if non-NULL) to the
 * mask of rejected signals when any was rejected. */
landd_status_t landd_inputs_write(landd_inputs_t *in, const landd_spec_t *spec, unsigned group,
                                  uint64_t now_us, const float *values, unsigned n, uint64_t *rejected);

/* The same sample taken whole or not at all: every value is checked first, and only then is
 * anything stored, so a refused sample leaves *in exactly as it was (nothing to undo). A
 * rejected value whose bit (i, relative to the group) is in lost_ok is stored as lost, as
 * landd_inputs_write does; any other rejected value refuses the whole sample: the return is
 * LANDD_ERR_REJECTED with *rejected (if non-NULL) the mask of those signals, and nothing is
 * written. A sample taken returns LANDD_OK (*rejected 0). */
landd_status_t landd_inputs_write_whole(landd_inputs_t *in, const landd_spec_t *spec, unsigned group,
                                        uint64_t now_us, const float *values, unsigned n, uint64_t lost_ok,
                                        uint64_t *rejected);

/* What the inputs hold, for the callers that decide with them (the node's disarm checks, the
 * parameter protocol), through these rather than landd_inputs_t's fields:
 * the groups (a bit each) written at least once, and of those the ones whose last write is
 * fresh at now_us (not after it, and younger than the group's timeout): the freshness the
 * step itself uses, computed by one function; and whether signal sig's latest sample was
 * acceptable, with its value in *value (left as it is otherwise). */
uint32_t landd_received_groups(const landd_inputs_t *in);
uint32_t landd_fresh_groups(const landd_spec_t *spec, const landd_inputs_t *in, uint64_t now_us);
bool landd_input_good(const landd_inputs_t *in, unsigned sig, float *value);

/* Look-ups by name; -1 when unknown. */
int landd_find_param(const landd_spec_t *spec, const char *name);
int landd_find_signal(const landd_spec_t *spec, const char *name);
const landd_vehicle_t *landd_find_vehicle(const landd_spec_t *spec, const char *name);

/* Helpers used by generated expressions. */
float landd_norm2(float a, float b);
float landd_norm3(float a, float b, float c);

#ifdef __cplusplus
}
#endif
#endif /* LANDD_H */
