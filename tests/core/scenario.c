#include "scenario.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

static unsigned signal_id(const char *name)
{
    const int id = landd_find_signal(&landd_spec, name);
    if (id < 0) {
        fail_msg("unknown signal %s", name);
    }
    return (unsigned)id;
}

void scen_set(scen_t *s, const char *signal, float value) { s->value[signal_id(signal)] = value; }

void scen_param(scen_t *s, const char *name, float value)
{
    const int id = landd_find_param(&landd_spec, name);
    assert_true(id >= 0);
    assert_int_equal(landd_set_param(&s->d, (unsigned)id, value, NULL), LANDD_OK);
}

void scen_silence(scen_t *s, unsigned group, bool silent)
{
    s->silent_groups = silent ? (s->silent_groups | (1u << group)) : (s->silent_groups & ~(1u << group));
}

/* Armed, in the air at hover thrust in a height-rate mode, not moving: the inputs every
 * test starts from (tests/node/test_node.c feeds the same values as frames). */
const scen_value_t scen_hover_values[] = {
    {"vx", 0.0f}, {"vy", 0.0f}, {"vz", 0.0f}, {"z_deriv", 0.0f},
    {"v_xy_valid", 1.0f}, {"v_z_valid", 1.0f}, {"z_valid", 1.0f},
    {"dist_bottom", 0.0f}, {"dist_bottom_valid", 0.0f}, {"dist_sensor_fitted", 0.0f},
    {"wx", 0.0f}, {"wy", 0.0f}, {"wz", 0.0f},
    {"ax", 0.0f}, {"ay", 0.0f}, {"az", -9.81f},
    {"thrust", 0.5f}, {"hover_thrust", 0.5f}, {"hte_valid", 0.0f},
    {"armed", 1.0f}, {"climb_rate_control", 1.0f}, {"vz_setpoint", 0.0f}, {"vz_setpoint_valid", 1.0f},
    {"takeoff_state", (float)LANDD_TAKEOFF_STATE_FLIGHT}, {"vehicle_type", (float)LANDD_VEHICLE_TYPE_ROTARY_WING},
    {"in_transition", 0.0f}, {"airspeed", 0.0f}, {"airspeed_valid", 0.0f},
};
const size_t scen_n_hover_values = sizeof(scen_hover_values) / sizeof(scen_hover_values[0]);

void scen_hover(scen_t *s)
{
    for (size_t i = 0; i < scen_n_hover_values; i++) {
        scen_set(s, scen_hover_values[i].name, scen_hover_values[i].v);
    }
}

void scen_touchdown(scen_t *s)
{
    scen_hover(s);
    scen_set(s, "thrust", 0.05f);
    scen_set(s, "vz_setpoint", 0.5f); /* the landing logic keeps commanding a descent */
}

void scen_init(scen_t *s, const char *vehicle)
{
    memset(s, 0, sizeof(*s));
    const landd_vehicle_t *v = landd_find_vehicle(&landd_spec, vehicle);
    assert_non_null(v);
    assert_int_equal(landd_init(&s->d, &landd_spec, v), LANDD_OK);
    landd_inputs_clear(&s->in);
    s->now_us = 1000000u;
    /* An optional group (spec/inputs.yaml) is absent, as on a vehicle without that sensor:
     * the shipped detector's tests then see the detector they were written for. */
    s->silent_groups = LANDD_OPTIONAL_GROUPS;
    scen_hover(s);
}

void scen_step(scen_t *s)
{
    s->now_us += SCEN_STEP_US;
    for (unsigned g = 0; g < landd_spec.n_groups; g++) {
        if ((s->silent_groups & (1u << g)) == 0u) {
            const landd_group_info_t *gi = &landd_spec.groups[g];
            (void)landd_inputs_write(&s->in, &landd_spec, g, s->now_us, &s->value[gi->first], gi->count, NULL);
        }
    }
    assert_int_equal(landd_step(&s->d, s->now_us, &s->in, &s->out), LANDD_OK);
}

void scen_run(scen_t *s, double seconds)
{
    const long n = (long)(seconds * 1e6 / SCEN_STEP_US + 0.5);
    for (long i = 0; i < n; i++) {
        scen_step(s);
    }
}

double scen_until(scen_t *s, uint32_t mask, bool want, double max_s)
{
    const uint64_t start = s->now_us;
    while ((double)(s->now_us - start) <= max_s * 1e6) {
        scen_step(s);
        if (((s->out.states & mask) != 0u) == want) {
            return (double)(s->now_us - start) / 1e6;
        }
    }
    return -1.0;
}

bool scen_has(const scen_t *s, uint32_t state_mask) { return (s->out.states & state_mask) != 0u; }
bool scen_cond(const scen_t *s, uint32_t cond_mask) { return (s->out.conditions & cond_mask) != 0u; }
