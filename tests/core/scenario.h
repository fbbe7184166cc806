/* Test harness: drives one detector on the generated tables with named signals,
 * writing every group at a fixed step, as the node does with its frames. */
#ifndef SCENARIO_H
#define SCENARIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "landd_gen.h"

#define SCEN_STEP_US 10000u /* 100 Hz: a typical EKF output rate */

typedef struct {
    landd_t d;
    landd_inputs_t in;
    landd_output_t out;
    uint64_t now_us;
    float value[LANDD_N_SIGNALS]; /* what each group carries next time it is written */
    uint32_t silent_groups;       /* groups not written (their frames stopped) */
} scen_t;

/* A detector for `vehicle` with default parameters, armed and hovering in a height-rate mode;
 * optional input groups silent (scen_silence(s, g, false) writes one). */
void scen_init(scen_t *s, const char *vehicle);
void scen_set(scen_t *s, const char *signal, float value);
void scen_param(scen_t *s, const char *name, float value); /* fails the test if rejected */
void scen_silence(scen_t *s, unsigned group, bool silent);

typedef struct {
    const char *name;
    float v;
} scen_value_t;

/* The hover preset as a table, for harnesses that write frames instead (test_node.c). */
extern const scen_value_t scen_hover_values[];
extern const size_t scen_n_hover_values;

/* Presets of the inputs. */
void scen_hover(scen_t *s);            /* armed, in air, hover thrust, not moving */
void scen_touchdown(scen_t *s);        /* armed, on the ground, idle thrust, descend commanded */

/* Writes the groups and steps once, advancing time by one step first. */
void scen_step(scen_t *s);
void scen_run(scen_t *s, double seconds);
/* Steps until (out.states & mask) != 0 equals `want`; returns the seconds it took, or -1 after max_s. */
double scen_until(scen_t *s, uint32_t mask, bool want, double max_s);
bool scen_has(const scen_t *s, uint32_t state_mask);
bool scen_cond(const scen_t *s, uint32_t cond_mask);

#endif
