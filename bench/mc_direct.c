/* Hand-written multicopter detector: the baseline of figure 1 (see mc_direct.h). It keeps
 * the core's semantics exactly (loss, on_lost values, hysteresis, holds, evaluation order,
 * prev() reads), because a comparison against a detector that decides differently would
 * measure nothing; what it drops is the interpretation: no table, no function pointers,
 * every expression inline, the stage dwell computed once. */
#include "mc_direct.h"

#include <math.h>

#include "landd_gen.h"

#define P(i) (d->param[(i)])
#define S(i) (in->value[(i)])
#define OK(m) ((ok & (m)) == (m))
#define B(i) LANDD_BIT(LANDD_SIG_##i)

/* PX4's hysteresis; rise_us/fall_us are only read when the request differs from the state. */
static inline bool hyst(mc_direct_t *d, unsigned t, bool request, uint64_t now, uint64_t rise_us, uint64_t fall_us)
{
    if (request == d->flag[t]) {
        d->requested[t] = request;
        return request;
    }
    if (d->requested[t] != request) {
        d->requested[t] = request;
        d->since_us[t] = now;
    }
    if ((now - d->since_us[t]) >= (request ? rise_us : fall_us)) {
        d->flag[t] = request;
    }
    return d->flag[t];
}

void mc_direct_init(mc_direct_t *d, const float *param)
{
    *d = (mc_direct_t){0};
    d->param = param;
    /* PX4 starts landed: ground contact, maybe landed and landed true. */
    d->flag[MCD_GROUND_CONTACT] = d->requested[MCD_GROUND_CONTACT] = true;
    d->flag[MCD_MAYBE_LANDED] = d->requested[MCD_MAYBE_LANDED] = true;
    d->flag[MCD_LANDED] = d->requested[MCD_LANDED] = true;
}

__attribute__((noinline)) void mc_direct_step(mc_direct_t *d, uint64_t now, const landd_inputs_t *in,
                                              landd_output_t *out)
{
    uint64_t ok;
    if (d->stepped && (now < d->last_now_us)) {
        for (unsigned t = 0; t < MCD_N_TIMERS; t++) {
            d->since_us[t] = now;
        }
        ok = 0u;
    } else {
        uint64_t fresh = 0u;
        for (unsigned g = 0; g < LANDD_N_GROUPS; g++) {
            const landd_group_info_t *gi = &landd_spec.groups[g];
            if (((in->received >> g) & 1u) && (in->stamp_us[g] <= now) && ((now - in->stamp_us[g]) < gi->timeout_us)) {
                fresh |= (LANDD_BIT(gi->count) - 1u) << gi->first;
            }
        }
        ok = in->good & fresh;
    }
    d->last_now_us = now;
    d->stepped = true;

    const bool landed_prev = d->flag[MCD_LANDED];
    const bool maybe_landed_prev = d->flag[MCD_MAYBE_LANDED];
    const float widen = landed_prev ? 2.5f : 1.0f;
    const bool armed_ok = OK(B(ARMED));
    const bool armed = S(LANDD_SIG_ARMED) != 0.0f;
    const bool crc_ok = OK(B(CLIMB_RATE_CONTROL));
    const bool crc = S(LANDD_SIG_CLIMB_RATE_CONTROL) != 0.0f;
    const bool use_hte = P(LANDD_PARAM_MPC_USE_HTE) == 1.0f;

    const bool disarmed = armed_ok && !armed;
    if (OK(B(HOVER_THRUST)) && use_hte) {
        d->hover_estimate = S(LANDD_SIG_HOVER_THRUST);
        d->hover_sampled = true;
    }
    const bool hte_recent = hyst(d, MCD_HTE_RECENT, OK(B(HTE_VALID)) && use_hte && (S(LANDD_SIG_HTE_VALID) != 0.0f),
                                 now, 0u, landd_dwell_us(1.0f));
    if (!d->in_descend || hte_recent) {
        d->hte_in_use = hte_recent ? 1.0f : 0.0f;
        d->hte_sampled = true;
    }
    const float thr_min = P(LANDD_PARAM_MPC_THR_MIN);
    const float hover = use_hte ? (d->hover_sampled ? d->hover_estimate : P(LANDD_PARAM_MPC_THR_HOVER))
                                : P(LANDD_PARAM_MPC_THR_HOVER);
    const float thrust = S(LANDD_SIG_THRUST);
    const bool thrust_ok = OK(B(THRUST));
    const float hte_share = (d->hte_sampled && (d->hte_in_use == 1.0f)) ? 0.6f : 0.3f;
    const bool low_thrust = thrust_ok && (thrust <= (thr_min + ((hover - thr_min) * hte_share)));

    const float zmax = P(LANDD_PARAM_LNDMC_Z_VEL_MAX);
    const bool no_vertical = (OK(B(VZ)) && (fabsf(S(LANDD_SIG_VZ)) < (zmax * widen))) ||
                             (OK(B(Z_DERIV)) && (fabsf(S(LANDD_SIG_Z_DERIV)) < (zmax * widen)));
    const bool no_horizontal = !OK(B(VX) | B(VY)) ||
                               (landd_norm2(S(LANDD_SIG_VX), S(LANDD_SIG_VY)) <= P(LANDD_PARAM_LNDMC_XY_VEL_MAX));
    const bool in_descend = OK(B(CLIMB_RATE_CONTROL) | B(VZ_SETPOINT)) && crc &&
                            (S(LANDD_SIG_VZ_SETPOINT) >= (1.1f * zmax));
    d->in_descend = in_descend;
    const bool descend_intent = (crc_ok && !(crc && !maybe_landed_prev && !landed_prev)) || in_descend;

    if (OK(B(DIST_SENSOR_FITTED)) && (S(LANDD_SIG_DIST_SENSOR_FITTED) != 0.0f)) {
        d->dist_observable = 1.0f;
        d->dist_sampled = true;
    }
    const bool observable = d->dist_sampled && (d->dist_observable == 1.0f);
    const bool dist_ok = OK(B(DIST_BOTTOM));
    const float dist = S(LANDD_SIG_DIST_BOTTOM);
    const bool close = !(observable && dist_ok) || (dist < 1.0f);

    const uint64_t stage_us =
        landd_dwell_us((P(LANDD_PARAM_LNDMC_TRIG_TIME) / 3.0f) * ((observable && !dist_ok) ? 3.0f : 1.0f));
    const bool ground_contact =
        hyst(d, MCD_GROUND_CONTACT,
             disarmed || (close && low_thrust && descend_intent && no_horizontal && no_vertical), now, stage_us, 0u);
    const bool freefall =
        hyst(d, MCD_FREEFALL,
             OK(B(AX) | B(AY) | B(AZ)) && (landd_norm3(S(LANDD_SIG_AX), S(LANDD_SIG_AY), S(LANDD_SIG_AZ)) < 2.0f),
             now, landd_dwell_us(0.3f), 0u);
    const bool minimum_thrust =
        OK(B(THRUST) | B(CLIMB_RATE_CONTROL)) &&
        (thrust <= (crc ? (thr_min + ((hover - thr_min) * 0.1f)) : (P(LANDD_PARAM_MPC_MANTHR_MIN) + 0.01f)));
    const bool minimum_thrust_long = hyst(d, MCD_MIN_THRUST_LONG, minimum_thrust, now, landd_dwell_us(8.0f), 0u);
    const bool no_rotation = !OK(B(WX) | B(WY)) ||
                             (landd_norm2(S(LANDD_SIG_WX), S(LANDD_SIG_WY)) <=
                              ((P(LANDD_PARAM_LNDMC_ROT_MAX) * LANDD_DEG_TO_RAD) * widen));
    const bool maybe_landed =
        hyst(d, MCD_MAYBE_LANDED,
             disarmed || (minimum_thrust && !freefall && no_rotation && (OK(B(VZ)) ? ground_contact : minimum_thrust_long)),
             now, stage_us, 0u);
    const bool landed = hyst(d, MCD_LANDED, disarmed || maybe_landed, now, stage_us, 0u);

    if (armed_ok && (!armed || !landed)) {
        d->flown_since_arming = armed ? 1.0f : 0.0f;
        d->flown_sampled = true;
    }
    const float disarm_s = P(LANDD_PARAM_COM_DISARM_LAND);
    const bool disarm_request =
        hyst(d, MCD_DISARM_REQUEST,
             armed_ok && (disarm_s > 0.0f) && armed && landed && d->flown_sampled && (d->flown_since_arming == 1.0f), now,
             landd_dwell_us(disarm_s), 0u);

    const float alt_gnd = P(LANDD_PARAM_LNDMC_ALT_GND);
    const bool below_gnd = dist_ok && (alt_gnd > 0.0f) && (dist < alt_gnd);
    const float takeoff = S(LANDD_SIG_TAKEOFF_STATE);
    const bool in_ground_effect =
        hyst(d, MCD_IN_GROUND_EFFECT,
             OK(B(TAKEOFF_STATE)) && ((in_descend && no_horizontal) || (below_gnd && (takeoff == 4.0f)) || (takeoff == 3.0f)),
             now, 0u, 0u);

    out->states = (ground_contact ? LANDD_STATE_GROUND_CONTACT : 0u) | (maybe_landed ? LANDD_STATE_MAYBE_LANDED : 0u) |
                  (landed ? LANDD_STATE_LANDED : 0u) | (freefall ? LANDD_STATE_FREEFALL : 0u) |
                  (in_ground_effect ? LANDD_STATE_IN_GROUND_EFFECT : 0u) |
                  (disarm_request ? LANDD_STATE_DISARM_REQUEST : 0u);
    out->conditions = (low_thrust ? LANDD_COND_LOW_THRUST : 0u) | (no_vertical ? LANDD_COND_NO_VERTICAL_MOVEMENT : 0u) |
                      (no_horizontal ? LANDD_COND_NO_HORIZONTAL_MOVEMENT : 0u) | (no_rotation ? LANDD_COND_NO_ROTATION : 0u) |
                      (close ? LANDD_COND_CLOSE_TO_GROUND_OR_SKIPPED : 0u) | (in_descend ? LANDD_COND_IN_DESCEND : 0u) |
                      (minimum_thrust ? LANDD_COND_MINIMUM_THRUST : 0u);
    out->lost = ~ok & (LANDD_BIT(LANDD_N_SIGNALS) - 1u);
}
