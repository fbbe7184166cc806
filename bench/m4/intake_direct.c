/* See intake_direct.h. Written against spec/frames.yaml and spec/inputs.yaml as they ship:
 * a change of either needs a change here, and step_m4.c's comparison says so. */
#include "intake_direct.h"

#include "landd_frames.h"
#include "landd_gen.h"

#define ID_LOCAL_VELOCITY 0x100u
#define ID_DISTANCE 0x101u
#define ID_ANGULAR_RATE 0x102u
#define ID_ACCELERATION 0x103u
#define ID_THRUST_STATUS 0x104u
#define ID_VEHICLE_STATUS 0x105u

#define NA_S16 (-32768)   /* a signed 16-bit field's "not available" */
#define NA_U16 65535u     /* an unsigned 16-bit field's */
#define NA_S13 (-4096)    /* z_deriv's */

static int32_t s16(const uint8_t *d) { return (int32_t)(int16_t)(uint16_t)((uint16_t)d[0] | ((uint16_t)d[1] << 8)); }
static uint32_t u16(const uint8_t *d) { return (uint32_t)d[0] | ((uint32_t)d[1] << 8); }
static float bit(uint8_t byte, unsigned b) { return ((byte >> b) & 1u) ? 1.0f : 0.0f; }

static void put(landd_inputs_t *in, unsigned sig, float v)
{
    in->value[sig] = v;
    in->good |= LANDD_BIT(sig);
}

/* A value stored and good only while its validity flag (already stored) is 1. */
static void put_valid_by(landd_inputs_t *in, unsigned sig, float v, bool valid)
{
    in->value[sig] = v;
    if (valid) {
        in->good |= LANDD_BIT(sig);
    } else {
        in->good &= ~LANDD_BIT(sig);
    }
}

static void stamp(landd_inputs_t *in, unsigned group, uint64_t t_us)
{
    in->stamp_us[group] = t_us;
    in->received |= (uint32_t)1u << group;
}

/* vx, vy, vz (0.01 m/s, +-100), z_deriv (13 bits, 0.01 m/s, +-40), three validity flags. */
static node_rx_t local_velocity(landd_inputs_t *in, const uint8_t *d, uint64_t t_us)
{
    const int32_t vx = s16(&d[0]);
    const int32_t vy = s16(&d[2]);
    const int32_t vz = s16(&d[4]);
    const uint32_t zr = u16(&d[6]) & 0x1FFFu;
    const int32_t zd = ((zr & 0x1000u) != 0u) ? ((int32_t)zr - 0x2000) : (int32_t)zr;
    const bool xy_ok = (d[7] & 0x20u) != 0u;
    const bool z_ok = (d[7] & 0x40u) != 0u;
    const bool zv_ok = (d[7] & 0x80u) != 0u;
    const bool vx_na = vx == NA_S16, vy_na = vy == NA_S16, vz_na = vz == NA_S16, zd_na = zd == NA_S13;
    if ((!vx_na && ((vx < -10000) || (vx > 10000))) || (!vy_na && ((vy < -10000) || (vy > 10000))) ||
        (!vz_na && ((vz < -10000) || (vz > 10000))) || (!zd_na && ((zd < -4000) || (zd > 4000)))) {
        return NODE_RX_RANGE;
    }
    /* "not available" only where the frame's own flag says the value is invalid */
    if (((vx_na || vy_na) && xy_ok) || (vz_na && z_ok) || (zd_na && zv_ok)) {
        return NODE_RX_INVALID;
    }
    put(in, LANDD_SIG_V_XY_VALID, xy_ok ? 1.0f : 0.0f);
    put(in, LANDD_SIG_V_Z_VALID, z_ok ? 1.0f : 0.0f);
    put(in, LANDD_SIG_Z_VALID, zv_ok ? 1.0f : 0.0f);
    if (vx_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_VX);
    } else {
        put_valid_by(in, LANDD_SIG_VX, (float)vx * 0.01f, xy_ok);
    }
    if (vy_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_VY);
    } else {
        put_valid_by(in, LANDD_SIG_VY, (float)vy * 0.01f, xy_ok);
    }
    if (vz_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_VZ);
    } else {
        put_valid_by(in, LANDD_SIG_VZ, (float)vz * 0.01f, z_ok);
    }
    if (zd_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_Z_DERIV);
    } else {
        put_valid_by(in, LANDD_SIG_Z_DERIV, (float)zd * 0.01f, zv_ok);
    }
    stamp(in, LANDD_GROUP_LOCAL_VELOCITY, t_us);
    return NODE_RX_GOOD;
}

/* dist_bottom (0.01 m, 0..600), its validity flag, dist_sensor_fitted. */
static node_rx_t distance(landd_inputs_t *in, const uint8_t *d, uint64_t t_us)
{
    const uint32_t db = u16(&d[0]);
    const bool valid = (d[2] & 0x1u) != 0u;
    const bool na = db == NA_U16;
    if (!na && (db > 60000u)) {
        return NODE_RX_RANGE;
    }
    if (na && valid) {
        return NODE_RX_INVALID;
    }
    put(in, LANDD_SIG_DIST_BOTTOM_VALID, valid ? 1.0f : 0.0f);
    put(in, LANDD_SIG_DIST_SENSOR_FITTED, bit(d[2], 1u));
    if (na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_DIST_BOTTOM);
    } else {
        put_valid_by(in, LANDD_SIG_DIST_BOTTOM, (float)db * 0.01f, valid);
    }
    stamp(in, LANDD_GROUP_DISTANCE, t_us);
    return NODE_RX_GOOD;
}

/* Three signed 16-bit values without validity flags: "not available" rejects the frame. */
static node_rx_t three_s16(landd_inputs_t *in, const uint8_t *d, uint64_t t_us, unsigned group, unsigned sig,
                           int32_t lim, float scale)
{
    const int32_t a = s16(&d[0]);
    const int32_t b = s16(&d[2]);
    const int32_t c = s16(&d[4]);
    const bool na = (a == NA_S16) || (b == NA_S16) || (c == NA_S16);
    if (((a != NA_S16) && ((a < -lim) || (a > lim))) || ((b != NA_S16) && ((b < -lim) || (b > lim))) ||
        ((c != NA_S16) && ((c < -lim) || (c > lim)))) {
        return NODE_RX_RANGE;
    }
    if (na) {
        return NODE_RX_INVALID;
    }
    put(in, sig, (float)a * scale);
    put(in, sig + 1u, (float)b * scale);
    put(in, sig + 2u, (float)c * scale);
    stamp(in, group, t_us);
    return NODE_RX_GOOD;
}

/* thrust and hover_thrust (0.0001, 0..1), hte_valid for the hover thrust. */
static node_rx_t thrust_status(landd_inputs_t *in, const uint8_t *d, uint64_t t_us)
{
    const uint32_t th = u16(&d[0]);
    const uint32_t ht = u16(&d[2]);
    const bool valid = (d[4] & 0x1u) != 0u;
    const bool th_na = th == NA_U16, ht_na = ht == NA_U16;
    if ((!th_na && (th > 10000u)) || (!ht_na && (ht > 10000u))) {
        return NODE_RX_RANGE;
    }
    if (th_na || (ht_na && valid)) {
        return NODE_RX_INVALID;
    }
    put(in, LANDD_SIG_HTE_VALID, valid ? 1.0f : 0.0f);
    put(in, LANDD_SIG_THRUST, (float)th * 0.0001f);
    if (ht_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_HOVER_THRUST);
    } else {
        put_valid_by(in, LANDD_SIG_HOVER_THRUST, (float)ht * 0.0001f, valid);
    }
    stamp(in, LANDD_GROUP_THRUST_STATUS, t_us);
    return NODE_RX_GOOD;
}

/* Five flags in byte 0, take-off state (0..4) and vehicle type (0..3) in byte 1's nibbles,
 * vz_setpoint (0.001 m/s, +-20), airspeed (0.01 m/s, 0..150). */
static node_rx_t vehicle_status(landd_inputs_t *in, const uint8_t *d, uint64_t t_us)
{
    const uint32_t takeoff = d[1] & 0xFu;
    const uint32_t type = (uint32_t)d[1] >> 4;
    const int32_t vsp = s16(&d[2]);
    const uint32_t as = u16(&d[4]);
    const bool vsp_ok = (d[0] & 0x4u) != 0u;
    const bool as_ok = (d[0] & 0x10u) != 0u;
    const bool vsp_na = vsp == NA_S16, as_na = as == NA_U16;
    if ((takeoff > 4u) || (type > 3u) || (!vsp_na && ((vsp < -20000) || (vsp > 20000))) ||
        (!as_na && (as > 15000u))) {
        return NODE_RX_RANGE;
    }
    if ((vsp_na && vsp_ok) || (as_na && as_ok)) {
        return NODE_RX_INVALID;
    }
    put(in, LANDD_SIG_ARMED, bit(d[0], 0u));
    put(in, LANDD_SIG_CLIMB_RATE_CONTROL, bit(d[0], 1u));
    put(in, LANDD_SIG_VZ_SETPOINT_VALID, vsp_ok ? 1.0f : 0.0f);
    put(in, LANDD_SIG_TAKEOFF_STATE, (float)takeoff);
    put(in, LANDD_SIG_VEHICLE_TYPE, (float)type);
    put(in, LANDD_SIG_IN_TRANSITION, bit(d[0], 3u));
    put(in, LANDD_SIG_AIRSPEED_VALID, as_ok ? 1.0f : 0.0f);
    if (vsp_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_VZ_SETPOINT);
    } else {
        put_valid_by(in, LANDD_SIG_VZ_SETPOINT, (float)vsp * 0.001f, vsp_ok);
    }
    if (as_na) {
        in->good &= ~LANDD_BIT(LANDD_SIG_AIRSPEED);
    } else {
        put_valid_by(in, LANDD_SIG_AIRSPEED, (float)as * 0.01f, as_ok);
    }
    stamp(in, LANDD_GROUP_VEHICLE_STATUS, t_us);
    return NODE_RX_GOOD;
}

node_rx_t intake_direct_frame(landd_inputs_t *in, const node_frame_t *f)
{
    if ((f->flags & NODE_FRAME_ERR) != 0u) {
        return NODE_RX_ERROR;
    }
    if ((f->flags & NODE_FRAME_RTR) != 0u) {
        return NODE_RX_RTR;
    }
    if ((f->flags & NODE_FRAME_EXT) != 0u) {
        return NODE_RX_UNKNOWN; /* every input frame has an 11-bit ID */
    }
    switch (f->id) {
    case ID_LOCAL_VELOCITY:
        return (f->len != 8u) ? NODE_RX_DLC : local_velocity(in, f->data, f->t_us);
    case ID_DISTANCE:
        return (f->len != 3u) ? NODE_RX_DLC : distance(in, f->data, f->t_us);
    case ID_ANGULAR_RATE:
        return (f->len != 6u) ? NODE_RX_DLC
                              : three_s16(in, f->data, f->t_us, LANDD_GROUP_ANGULAR_RATE, LANDD_SIG_WX, 17500, 0.002f);
    case ID_ACCELERATION:
        return (f->len != 6u) ? NODE_RX_DLC
                              : three_s16(in, f->data, f->t_us, LANDD_GROUP_ACCELERATION, LANDD_SIG_AX, 32000, 0.005f);
    case ID_THRUST_STATUS:
        return (f->len != 5u) ? NODE_RX_DLC : thrust_status(in, f->data, f->t_us);
    case ID_VEHICLE_STATUS:
        return (f->len != 8u) ? NODE_RX_DLC : vehicle_status(in, f->data, f->t_us);
    default:
        return NODE_RX_UNKNOWN;
    }
}
