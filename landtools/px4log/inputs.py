"""A log's topics as landd input groups, sampled on the grid of steps PX4's detector ran.

PX4's land detector reads the latest message of each topic when it runs; the log holds a
subset of those messages (the logger keeps about 10 Hz of vehicle_local_position and
50 Hz of the thrust setpoint, ...). Here every input signal is a step function of time
(the latest logged message at or before t, held) and the detector's steps are rebuilt:

  lpos   PX4 1.11+ runs its detector on every vehicle_local_position publication. The
         logged samples are a subset of those, so every gap between two logged samples is
         a whole number of estimator periods: the period is estimated from all gaps and
         each gap is cut into that many equal steps (inputs held).
  fixed  PX4 1.10 and older ran the detector on its own timer (LAND_DETECTOR_UPDATE_RATE_HZ).
  logged only the logged local-position samples (for comparison: it loses up to 35 points).
"""
from dataclasses import dataclass, field

import numpy as np

from .ulog import MissingField

# PX4 takeoff_status.takeoff_state (1.13+): 0 uninitialized, 1 disarmed, 2 spoolup,
# 3 ready_for_takeoff, 4 rampup, 5 flight. The spec's enum starts at disarmed = 0.
PX4_TAKEOFF_TO_SPEC = {0: 0, 1: 0, 2: 1, 3: 2, 4: 3, 5: 4}

# vehicle_status.nav_state values whose control mode has flag_control_climb_rate_enabled
# (PX4 Commander's set_control_mode, 1.8..1.10), for logs without vehicle_control_mode:
# ALTCTL 1, POSCTL 2, AUTO_MISSION 3, AUTO_LOITER 4, AUTO_RTL 5, AUTO_RCRECOVER 6,
# AUTO_RTGS 7, AUTO_LANDENGFAIL 8, AUTO_LANDGPSFAIL 9, DESCEND 12, OFFBOARD 14 (velocity or
# position offboard, the common case), AUTO_TAKEOFF 17, AUTO_LAND 18, AUTO_FOLLOW_TARGET 19,
# AUTO_PRECLAND 20, ORBIT 21. Not: MANUAL 0, ACRO 10, TERMINATION 13, STAB 15, RATTITUDE 16.
CLIMB_RATE_NAV_STATES = {1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 14, 17, 18, 19, 20, 21}
ARMING_STATE_ARMED = 2
# The vertical-velocity setpoint sent for a descent commanded by acceleration alone (a
# profile's descent_acceleration_sp): landd's input carries speeds, so such a command is
# sent as the fastest descent the signal holds (spec/inputs.yaml vz_setpoint max), above
# any descend threshold.
DESCENT_COMMANDED_VZ = 20.0

GROUP_ORDER = ("local_velocity", "distance", "angular_rate", "acceleration", "thrust_status", "vehicle_status")
TRIGGER_GROUP = "local_velocity"


@dataclass
class Series:
    """A step function: value v[i] from time t[i] (µs) on; NaN before the first sample, and
    (max_age_us > 0) once the latest sample is older than max_age_us."""
    t: np.ndarray
    v: np.ndarray
    max_age_us: int = 0
    source: str = ""
    initial: float = np.nan   # the value before the first sample
    # Linear between logged samples (a continuous quantity the log holds only a subset of):
    # interp_max_gap_us > 0 interpolates across gaps up to that long; interp_max_jump
    # (> 0) holds instead where two samples differ by more (a step, not a ramp).
    interp_max_gap_us: int = 0
    interp_max_jump: float = 0.0

    @staticmethod
    def of(t, v, source="", max_age_us=0, initial=None):
        """initial None: the first sample's value (the log starts in the middle of a stream
        PX4 had been publishing: what the detector held then is best guessed by it)."""
        if v is None:  # Topic.field() found none of the names: a topic logged without it
            raise MissingField(f"{source or 'a signal'}: the log has the topic but not this field")
        t = np.atleast_1d(np.asarray(t, dtype=np.int64))
        v = np.atleast_1d(np.asarray(v, dtype=np.float64))
        if v.shape != t.shape:
            raise ValueError(f"{source or 'a signal'}: {v.size} values for {t.size} times (a damaged log?)")
        order = np.argsort(t, kind="stable")
        t, v = t[order], v[order]
        if initial is None:
            initial = v[0] if len(v) else np.nan
        return Series(t, v, int(max_age_us), source, float(initial))

    @staticmethod
    def constant(value, source="constant"):
        return Series(np.array([np.iinfo(np.int64).min // 2], dtype=np.int64), np.array([float(value)]), 0, source)

    def at(self, grid):
        grid = np.asarray(grid, dtype=np.int64)
        idx = np.searchsorted(self.t, grid, side="right") - 1
        out = np.full(len(grid), self.initial)
        ok = idx >= 0
        out[ok] = self.v[idx[ok]]
        if self.interp_max_gap_us > 0 and len(self.t) > 1:
            j = np.where(ok & (idx < len(self.t) - 1), idx, -1)
            m = j >= 0
            a, b = self.t[j[m]], self.t[j[m] + 1]
            va, vb = self.v[j[m]], self.v[j[m] + 1]
            use = ((b - a) <= self.interp_max_gap_us) & np.isfinite(va) & np.isfinite(vb)
            if self.interp_max_jump > 0:
                use &= np.abs(vb - va) <= self.interp_max_jump
            frac = (grid[m] - a) / np.maximum(b - a, 1)
            lin = va + (vb - va) * frac
            sel = np.nonzero(m)[0][use]
            out[sel] = lin[use]
        if self.max_age_us > 0:
            age = np.zeros(len(grid), dtype=np.int64)
            age[ok] = grid[ok] - self.t[idx[ok]]
            out[ok & (age > self.max_age_us)] = np.nan
        return out

    def first_time(self):
        return int(self.t[0]) if len(self.t) else None


def merge(*series, source=""):
    """One series from several that carry the same quantity (the latest of any)."""
    parts = [s for s in series if s is not None and len(s.t)]
    if not parts:
        return None
    t = np.concatenate([s.t for s in parts])
    v = np.concatenate([s.v for s in parts])
    rank = np.concatenate([np.full(len(s.t), i) for i, s in enumerate(parts)])
    order = np.lexsort((-rank, t))  # equal times: the first series listed wins (comes last)
    return Series.of(t[order], v[order], source or "+".join(s.source for s in parts))


@dataclass
class Mapping:
    """Every spec input signal's series, and where it came from."""
    signals: dict
    notes: list = field(default_factory=list)

    def describe(self):
        return {k: s.source for k, s in self.signals.items() if s is not None}


def _valid_or_nan(value, valid):
    v = np.array(value, dtype=np.float64)
    v[~(np.asarray(valid) > 0.5)] = np.nan
    return v


# The continuous quantities: PX4 publishes them far faster than the logger keeps them, and
# the detector read the latest at each of its steps; between two logged samples that value is
# best estimated on the line between them (a step of the setpoint is then seen a little
# early, a ramp on time). Flags, modes, states and the hover-thrust estimate are held.
CONTINUOUS = ("vx", "vy", "vz", "z_deriv", "wx", "wy", "wz", "ax", "ay", "az", "thrust", "vz_setpoint", "airspeed")
DEFAULT_INTERP = "continuous"


def parse_interp(spec):
    """'continuous' (the default), 'none' (hold everything), or 'name[:max_gap_s[:max_jump]],...'
    ('continuous' may be one of the items). Returns {signal: (max gap s, max jump)}."""
    out = {}
    for item in [x for x in (spec if spec is not None else DEFAULT_INTERP).split(",") if x and x != "none"]:
        parts = item.split(":")
        names = CONTINUOUS if parts[0] in ("continuous", "all") else (parts[0],)
        gap = float(parts[1]) if len(parts) > 1 else 0.5
        jump = float(parts[2]) if len(parts) > 2 else 0.0
        for n in names:
            out[n] = (gap, jump)
    return out


def map_signals(log, profile, interp=None):
    """The log's topics as the spec's input signals (names of spec/inputs.yaml); interp as
    parse_interp() takes it. Interpolation never spans more than its max gap (0.5 s: a
    dropout is held, not bridged)."""
    m = _map_signals(log, profile)
    for n, (gap, jump) in parse_interp(interp).items():
        s = m.signals.get(n)
        if s is not None and gap > 0:
            s.interp_max_gap_us = int(gap * 1e6)
            s.interp_max_jump = jump
            s.source += " (linear between logged samples)"
    return m


def _map_signals(log, profile):
    sig, notes = {}, []
    lp = log.topic("vehicle_local_position")
    if lp is None:
        raise ValueError(f"{log.path}: no vehicle_local_position: nothing to step the detector on")
    src = "vehicle_local_position"
    for name in ("vx", "vy", "vz", "z_deriv"):
        sig[name] = Series.of(lp.t, lp.field(name, default=np.nan), f"{src}.{name}")
    for name in ("v_xy_valid", "v_z_valid", "z_valid"):
        sig[name] = Series.of(lp.t, lp.field(name, default=0), f"{src}.{name}")
    if not profile.velocity_flags:
        vx, vy, vz = (lp.field(n, default=np.nan) for n in ("vx", "vy", "vz"))
        sig["v_xy_valid"] = Series.of(lp.t, (np.isfinite(vx) & np.isfinite(vy)).astype(float), "isfinite(vx, vy)")
        sig["v_z_valid"] = Series.of(lp.t, np.isfinite(vz).astype(float), "isfinite(vz)")
        notes.append("velocity validity as this release's detector judged it: finite (v_xy_valid, v_z_valid "
                     "not read)")
    sig["dist_bottom"] = Series.of(lp.t, lp.field("dist_bottom", default=np.nan), f"{src}.dist_bottom")
    sig["dist_bottom_valid"] = Series.of(lp.t, lp.field("dist_bottom_valid", default=0), f"{src}.dist_bottom_valid")
    bits = lp.field("dist_bottom_sensor_bitfield")
    if bits is None:
        sig["dist_sensor_fitted"] = Series.of(lp.t, np.zeros(len(lp.t)), "0 (no dist_bottom_sensor_bitfield)")
    else:
        sig["dist_sensor_fitted"] = Series.of(lp.t, (bits.astype(np.int64) & 1).astype(float),
                                              f"{src}.dist_bottom_sensor_bitfield & RANGE")

    # Angular rate: what the detector read. 1.10+: vehicle_angular_velocity; before:
    # vehicle_attitude's rates (the estimator's bias-corrected gyro).
    av = log.topic("vehicle_angular_velocity")
    att = log.topic("vehicle_attitude")
    sc = log.topic("sensor_combined")
    if av is not None and av.has("xyz[0]"):
        for i, n in enumerate(("wx", "wy", "wz")):
            sig[n] = Series.of(av.t, av.field(f"xyz[{i}]"), f"vehicle_angular_velocity.xyz[{i}]")
    elif att is not None and att.has("rollspeed"):
        for n, f in zip(("wx", "wy", "wz"), ("rollspeed", "pitchspeed", "yawspeed")):
            sig[n] = Series.of(att.t, att.field(f), f"vehicle_attitude.{f}")
    elif sc is not None and sc.has("gyro_rad[0]"):
        for i, n in enumerate(("wx", "wy", "wz")):
            sig[n] = Series.of(sc.t, sc.field(f"gyro_rad[{i}]"), f"sensor_combined.gyro_rad[{i}]")
        notes.append("angular rate from sensor_combined (raw gyro): neither vehicle_angular_velocity nor vehicle_attitude logged")
    else:
        notes.append("no angular rate in the log")

    # Specific force: vehicle_acceleration (1.10+), else sensor_combined (PX4 <= 1.9 read
    # sensor_bias, the same accelerometer less its bias: not logged).
    va = log.topic("vehicle_acceleration")
    faster_sc = (profile.fastest_acceleration and va is not None and sc is not None and
                 sc.has("accelerometer_m_s2[0]") and len(sc.t) >= 2 * len(va.t))
    if faster_sc:
        for i, n in enumerate(("ax", "ay", "az")):
            sig[n] = Series.of(sc.t, sc.field(f"accelerometer_m_s2[{i}]"), f"sensor_combined.accelerometer_m_s2[{i}]")
        notes.append(f"acceleration from sensor_combined ({len(sc.t)} samples), logged faster than "
                     f"vehicle_acceleration ({len(va.t)}), which PX4 read: no bias correction")
    elif va is not None and va.has("xyz[0]"):
        for i, n in enumerate(("ax", "ay", "az")):
            sig[n] = Series.of(va.t, va.field(f"xyz[{i}]"), f"vehicle_acceleration.xyz[{i}]")
    elif sc is not None and sc.has("accelerometer_m_s2[0]"):
        for i, n in enumerate(("ax", "ay", "az")):
            sig[n] = Series.of(sc.t, sc.field(f"accelerometer_m_s2[{i}]"), f"sensor_combined.accelerometer_m_s2[{i}]")
    else:
        notes.append("no acceleration in the log")

    # Thrust: 1.14+ vehicle_thrust_setpoint (-z); before, actuator_controls_0[3] (the profile
    # says; 1.13 logs hold both, its detector read the latter), which the
    # rate controller copies from vehicle_rates_setpoint's thrust in its next cycle: that
    # topic is usually logged 3x faster, so both are merged (the latest of either).
    sig["thrust"] = _thrust(log, profile, notes)
    # Hover-thrust estimate (1.11+). A valid estimate counts while messages keep coming.
    hte = log.topic("hover_thrust_estimate")
    if hte is not None:
        valid = hte.field("valid", default=0)
        sig["hover_thrust"] = Series.of(hte.t, _valid_or_nan(hte.need("hover_thrust"), valid),
                                        "hover_thrust_estimate.hover_thrust", max_age_us=200_000)
        sig["hte_valid"] = Series.of(hte.t, (valid > 0.5).astype(float), "hover_thrust_estimate.valid",
                                     max_age_us=200_000)
    else:
        sig["hover_thrust"] = Series.constant(np.nan, "none (no hover_thrust_estimate)")
        sig["hte_valid"] = Series.constant(0.0, "0 (no hover_thrust_estimate)")

    vs = log.topic("vehicle_status")
    arm = log.topic("actuator_armed")
    if arm is not None:
        sig["armed"] = Series.of(arm.t, arm.need("armed"), "actuator_armed.armed")
    elif vs is not None:
        sig["armed"] = Series.of(vs.t, (vs.need("arming_state") == ARMING_STATE_ARMED).astype(float),
                                 "vehicle_status.arming_state == ARMED")
    else:
        notes.append("no arming state in the log")

    cm = log.topic("vehicle_control_mode")
    if cm is not None and cm.has("flag_control_climb_rate_enabled"):
        sig["climb_rate_control"] = Series.of(cm.t, cm.field("flag_control_climb_rate_enabled"),
                                              "vehicle_control_mode.flag_control_climb_rate_enabled")
    elif vs is not None:
        nav = vs.need("nav_state").astype(np.int64)
        sig["climb_rate_control"] = Series.of(vs.t, np.isin(nav, list(CLIMB_RATE_NAV_STATES)).astype(float),
                                              "vehicle_status.nav_state in climb-rate modes")
        notes.append("climb-rate control derived from nav_state (vehicle_control_mode not logged)")

    # Vertical-velocity setpoint (NED, down positive).
    sp = log.first_topic(*profile.setpoint_topics)
    if sp is not None:
        vz = np.array(sp.need("velocity[2]", "vz"), dtype=np.float64)
        source = f"{sp.name}.{'velocity[2]' if sp.has('velocity[2]') else 'vz'}"
        if profile.descent_acceleration_sp > 0:
            acc = sp.field("acceleration[2]")
            if acc is not None:
                down = np.isfinite(acc) & (acc >= profile.descent_acceleration_sp)
                vz[down] = DESCENT_COMMANDED_VZ
                source += (f", {DESCENT_COMMANDED_VZ:g} (a commanded descent) where acceleration[2] >= "
                           f"{profile.descent_acceleration_sp:g}")
        sig["vz_setpoint"] = Series.of(sp.t, vz, source, max_age_us=int(profile.setpoint_max_age * 1e6))
    else:
        sig["vz_setpoint"] = Series.constant(np.nan, "none (no setpoint logged)")

    to = log.topic("takeoff_status")
    if to is not None:
        st = to.need("takeoff_state").astype(np.int64)
        sig["takeoff_state"] = Series.of(to.t, [PX4_TAKEOFF_TO_SPEC.get(int(x), 0) for x in st],
                                         "takeoff_status.takeoff_state - 1")
    else:
        sig["takeoff_state"] = Series.constant(0, "0 (no takeoff_status)")

    if vs is not None and vs.has("vehicle_type"):
        vt = vs.field("vehicle_type").astype(np.int64)
        sig["vehicle_type"] = Series.of(vs.t, np.where(vt <= 3, vt, 0), "vehicle_status.vehicle_type")
    elif vs is not None and vs.has("is_rotary_wing"):
        sig["vehicle_type"] = Series.of(vs.t, np.where(vs.field("is_rotary_wing") > 0.5, 1, 2),
                                        "vehicle_status.is_rotary_wing")
    else:
        sig["vehicle_type"] = Series.constant(1, "1 (rotary wing)")
    if vs is not None and vs.has("in_transition_mode"):
        sig["in_transition"] = Series.of(vs.t, vs.field("in_transition_mode"), "vehicle_status.in_transition_mode")
    else:
        sig["in_transition"] = Series.constant(0)
    _map_airspeed(log, sig, notes)
    return Mapping(sig, notes)


def _rates_setpoint_thrust(log):
    """The collective thrust the rate controller was given (vehicle_rates_setpoint: `thrust`
    up to 1.9, `thrust_body[2]`, negative up, from 1.10), or None."""
    rs = log.topic("vehicle_rates_setpoint")
    if rs is not None and rs.has("thrust"):
        return Series.of(rs.t, rs.need("thrust"), "vehicle_rates_setpoint.thrust")
    if rs is not None and rs.has("thrust_body[2]"):
        return Series.of(rs.t, -rs.need("thrust_body[2]"), "-vehicle_rates_setpoint.thrust_body[2]")
    return None


def _thrust(log, profile, notes):
    """The thrust the profile's release read, else the next logged topic that carries the same
    command (said in the notes): PX4's default logger profile did not always log
    actuator_controls_0 (1.12), and vehicle_rates_setpoint / vehicle_attitude_setpoint hold the
    thrust the controllers passed down to it."""
    ts = log.topic("vehicle_thrust_setpoint")
    ac = log.topic("actuator_controls_0")
    has_ts = ts is not None and ts.has("xyz[2]")
    has_ac = ac is not None and ac.has("control[3]")
    if has_ts and not (profile.thrust_from_actuator_controls and has_ac):
        if profile.thrust_from_actuator_controls:
            notes.append("thrust from vehicle_thrust_setpoint: actuator_controls_0, which this release's "
                         "detector read, is not in the log")
        return Series.of(ts.t, -ts.need("xyz[2]"), "-vehicle_thrust_setpoint.xyz[2]")
    rates = _rates_setpoint_thrust(log)
    if has_ac:
        thr = Series.of(ac.t, ac.need("control[3]"), "actuator_controls_0.control[3]")
        return merge(thr, rates) if rates is not None else thr
    wanted = "actuator_controls_0" if profile.thrust_from_actuator_controls else "vehicle_thrust_setpoint"
    if rates is not None:
        notes.append(f"thrust from {rates.source.lstrip('-')}: {wanted}, which this release's detector read, "
                     "is not in the log")
        return rates
    vas = log.topic("vehicle_attitude_setpoint")
    for f, sign in (("thrust_body[2]", -1.0), ("thrust", 1.0)):
        if vas is not None and vas.has(f):
            src = f"{'-' if sign < 0 else ''}vehicle_attitude_setpoint.{f}"
            notes.append(f"thrust from vehicle_attitude_setpoint.{f}: {wanted}, which this release's detector "
                         "read, and vehicle_rates_setpoint are not in the log")
            return Series.of(vas.t, sign * vas.need(f), src)
    notes.append("no thrust setpoint in the log")
    return None


# PX4's airspeed_validated stales after this: its fixed-wing and VTOL detectors zero their
# filtered airspeed when the latest message is older than 1 s (or not finite).
AIRSPEED_MAX_AGE_US = 1_000_000


def _map_airspeed(log, sig, notes):
    """The airspeed the fixed-wing and VTOL detectors read: airspeed_validated's true airspeed
    (1.11+), else the raw airspeed topic (older releases read it). Not finite (no sensor, or
    the validator rejected it: PX4 publishes NaN) or stale: not available, so the spec's
    filter resets and the ground-speed limit tightens, as PX4 did. The multicopter vehicles
    do not read it."""
    av = log.topic("airspeed_validated")
    raw = log.topic("airspeed")
    if av is not None and av.has("true_airspeed_m_s"):
        t, v, src = av.t, av.field("true_airspeed_m_s"), "airspeed_validated.true_airspeed_m_s"
    elif raw is not None and raw.has("true_airspeed_m_s"):
        t, v, src = raw.t, raw.field("true_airspeed_m_s"), "airspeed.true_airspeed_m_s"
    else:
        sig["airspeed"] = Series.constant(np.nan, "none (no airspeed_validated or airspeed)")
        sig["airspeed_valid"] = Series.constant(0.0, "0 (no airspeed logged)")
        return
    v = np.asarray(v, dtype=np.float64)
    ok = np.isfinite(v)
    sig["airspeed"] = Series.of(t, np.where(ok, v, np.nan), src, max_age_us=AIRSPEED_MAX_AGE_US)
    sig["airspeed_valid"] = Series.of(t, ok.astype(float), f"isfinite({src})", max_age_us=AIRSPEED_MAX_AGE_US)
    if len(v) and not np.any(ok):
        notes.append(f"{src} never finite (no airspeed sensor in use): airspeed not available")


# ---------------------------------------------------------------------------------------
def estimate_period(t_us, lo_us=5000, hi_us=15000):
    """The estimator period behind logged publication times: the largest period in
    [lo, hi] of which (almost) every gap is a whole multiple. Returns (period_us, residual:
    the share of gaps that are not).

    A gap is a whole multiple when it is within 300 µs (or 3 % of a period) of one. Some
    estimators' own period wanders by up to ~1 % (an IMU integrating 5.00 and 5.05 ms
    intervals in turns), which adds up over the ten periods of a 10 Hz log's gap: when no
    period fits that way, a gap may be off by 1 % of its length. Never looser first: a 1 %
    tolerance on a 100 ms gap would let a period 10 % off fit too."""
    t = np.asarray(t_us, dtype=np.int64)
    d = np.diff(t).astype(np.float64)
    d = d[(d > lo_us * 0.5) & (d < 1_000_000)]
    if len(d) == 0:
        return None, None
    ps = np.arange(lo_us, hi_us + 1, 5.0)
    for rel in (0.0, 0.01):
        def tol(p):
            return np.maximum(max(300.0, 0.03 * p), rel * d)
        fits = []
        for p in ps:
            k = np.maximum(np.round(d / p), 1)
            fits.append(float(np.mean(np.abs(d - k * p) <= tol(p))))  # share of gaps that are whole periods
        fits = np.array(fits)
        good = np.nonzero(fits >= 0.95)[0]
        if len(good):
            break
    i = int(good[-1]) if len(good) else int(np.argmax(fits))
    p, residual = float(ps[i]), 1.0 - float(fits[i])
    # Refine: the mean implied period over the gaps that fit.
    k = np.maximum(np.round(d / p), 1)
    fit = np.abs(d - k * p) <= tol(p)
    if np.any(fit):
        p = float(np.sum(d[fit]) / np.sum(k[fit]))
    return p, residual


def lpos_period(lp):
    """The estimator period of a log's vehicle_local_position: from timestamp_sample when
    logged (1.12+: the estimator's own sample instants, free of the publisher's scheduling
    jitter, which on some boards moves a 100 ms gap by more than 300 µs and made the
    publication times fit only half the period), else from the publication times.
    Returns (period_us, residual, source)."""
    tried = []
    if lp.has("timestamp_sample"):
        ts = lp.field("timestamp_sample").astype(np.int64)
        ok = ts > 0
        if np.count_nonzero(ok) > 2:
            tried.append((*estimate_period(ts[ok]), "timestamp_sample"))
    tried.append((*estimate_period(lp.t), "timestamp"))
    tried = [x for x in tried if x[0] is not None]
    if not tried:
        return None, None, None
    for x in tried:            # the first that fits (almost) every gap, timestamp_sample first
        if x[1] <= 0.05:
            return x
    return min(tried, key=lambda x: x[1])


# A gap between two logged local positions longer than this is not filled with estimator
# steps: every input has long timed out by then (the longest timeout is 1 s), so the node's
# backup timer has the same to say, and a damaged timestamp cannot ask for 10^12 steps.
MAX_FILLED_GAP_US = 10_000_000
# A fixed cadence over more than a day of log is not a flight log (a damaged timestamp).
MAX_FIXED_STEPS = 24 * 3600 * 100


def lpos_grid(t_us, period_us):
    """Every gap between logged publications cut into whole estimator periods."""
    t = np.asarray(t_us, dtype=np.int64)
    out = []
    for a, b in zip(t[:-1], t[1:]):
        if b - a > MAX_FILLED_GAP_US:
            out.append(int(a))
            continue
        n = max(1, int(round((b - a) / period_us)))
        out.extend(int(a + round(j * (b - a) / n)) for j in range(n))
    if len(t):
        out.append(int(t[-1]))
    return np.unique(np.array(out, dtype=np.int64))


def fixed_grid(t0_us, t1_us, hz):
    step = 1e6 / hz
    n = int((t1_us - t0_us) / step) + 1
    if n > MAX_FIXED_STEPS:
        raise ValueError(f"local position spans {(t1_us - t0_us) / 3.6e9:.0f} h: more than a flight log "
                         "holds (damaged timestamps?)")
    return (t0_us + np.round(np.arange(n) * step)).astype(np.int64)


@dataclass
class Grid:
    t: np.ndarray          # every step, the pre-roll included
    kind: str
    period_us: float
    residual: float = 0.0
    start_us: int = 0      # the first step of the log itself (after the pre-roll)
    notes: list = field(default_factory=list)
    period_source: str = ""   # lpos: the timestamps the period was estimated from


def build_grid(log, profile, cadence=None, fixed_hz=None, preroll_s=2.0):
    """The step grid, preceded by preroll_s of steps at the log's first inputs (held back
    from their first samples): a detector that starts cold (a node already running, its
    inputs lost) settles into the state those inputs mean before the log begins."""
    g = _grid(log, profile, cadence, fixed_hz)
    g.start_us = int(g.t[0])
    if preroll_s > 0:
        n = int(round(preroll_s * 1e6 / g.period_us))
        # PX4's clock starts at boot: no step before 0 (a candump time has no sign). A log
        # whose inputs start sooner after boot than the pre-roll gets a shorter one.
        fit = int(g.start_us // g.period_us)
        if fit < n:
            g.notes.append(f"pre-roll {fit * g.period_us / 1e6:.2f} s, not {preroll_s:g} s: the log's inputs "
                           f"start {g.start_us / 1e6:.2f} s after boot")
            n = fit
        pre = g.t[0] - np.round(np.arange(n, 0, -1) * g.period_us).astype(np.int64)
        g.t = np.concatenate([pre, g.t])
    return g


def _grid(log, profile, cadence, fixed_hz):
    lp = log.topic("vehicle_local_position")
    kind = cadence or profile.cadence
    if kind == "lpos":
        p, r, src = lpos_period(lp)
        if p is None:
            raise ValueError(f"{log.path}: cannot estimate the estimator period")
        g = Grid(lpos_grid(lp.t, p), "lpos", p, r)
        g.period_source = src
        return g
    if kind == "fixed":
        hz = fixed_hz or profile.fixed_hz
        return Grid(fixed_grid(int(lp.t[0]), int(lp.t[-1]), hz), "fixed", 1e6 / hz)
    if kind == "logged":
        return Grid(np.unique(lp.t), "logged", float(np.median(np.diff(lp.t))))
    if kind == "ld":
        # The detector's own cycle times, rebuilt from vehicle_land_detected's timestamps
        # (each one a cycle of PX4's detector; ~1 Hz plus every change).
        ld = log.topic("vehicle_land_detected")
        hz = fixed_hz or profile.fixed_hz
        p = 1e6 / hz
        # the true cycle may be a little longer than nominal: estimate it near nominal
        p, r = estimate_period(ld.t, lo_us=int(p * 0.9), hi_us=int(p * 1.15))
        g = lpos_grid(ld.t, p)
        g = g[(g >= lp.t[0]) & (g <= lp.t[-1])]
        return Grid(g, "ld", p, r)
    raise ValueError(f"unknown cadence {kind!r} (lpos, fixed, logged, ld)")


# ---------------------------------------------------------------------------------------
@dataclass
class GroupSample:
    t_us: int
    group: str
    values: dict   # signal name -> physical value (NaN: not available)


def group_frames(mapping, grid, group_signals):
    """Every group's values at each step, the trigger group last: a list of GroupSample in time
    order (the converter drops those that repeat the previous frame of their group)."""
    t = grid.t
    cols = {}
    for g, names in group_signals.items():
        cols[g] = np.column_stack([mapping.signals[n].at(t) if mapping.signals.get(n) is not None
                                   else np.full(len(t), np.nan) for n in names])
    order = [g for g in GROUP_ORDER if g in group_signals and g != TRIGGER_GROUP] + \
            [g for g in group_signals if g not in GROUP_ORDER] + [TRIGGER_GROUP]
    frames = []
    for k, tk in enumerate(t):
        for g in order:
            frames.append(GroupSample(int(tk), g, dict(zip(group_signals[g], cols[g][k].tolist()))))
    return frames
