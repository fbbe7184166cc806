/*
 * The multicopter land detector (spec/vehicles/mc.yaml + common.yaml) written by hand as
 * one straight-line C function: the baseline the table-driven core is measured against
 * (bench/README.md, figure 1). It reads the same landd_inputs_t and parameter values and
 * must produce the same landd_output_t as landd_step() with gen/landd_vehicle_mc.c;
 * bench/step_bench --impl check proves it on every step of the bench's flights.
 */
#ifndef MC_DIRECT_H
#define MC_DIRECT_H

#include <stdbool.h>
#include <stdint.h>

#include "landd.h"

/* The mc vehicle has 8 timers (hte_recent, 4 stages, freefall, minimum_thrust_long,
 * disarm_request), each with its own start time. */
enum { MCD_HTE_RECENT, MCD_GROUND_CONTACT, MCD_FREEFALL, MCD_MIN_THRUST_LONG, MCD_MAYBE_LANDED,
       MCD_LANDED, MCD_DISARM_REQUEST, MCD_IN_GROUND_EFFECT, MCD_N_TIMERS };

typedef struct {
    const float *param; /* LANDD_PARAM_* values, owned by the caller */
    uint64_t since_us[MCD_N_TIMERS];
    bool flag[MCD_N_TIMERS];      /* each timer's value */
    bool requested[MCD_N_TIMERS]; /* each timer's pending request */
    bool in_descend;              /* previous step's, read by hte_in_use */
    float hover_estimate, hte_in_use, dist_observable, flown_since_arming;
    bool hover_sampled, hte_sampled, dist_sampled, flown_sampled;
    uint64_t last_now_us;
    bool stepped;
} mc_direct_t;

void mc_direct_init(mc_direct_t *d, const float *param);
void mc_direct_step(mc_direct_t *d, uint64_t now_us, const landd_inputs_t *in, landd_output_t *out);

#endif /* MC_DIRECT_H */
