"""Small synthetic PX4 logs (for tests and examples; no real flight in them).

flight(path, style="1.14"|"1.9"|"1.10", ...) writes a ULog of one hop: on the ground disarmed,
armed, a take-off, a hover, a descent in a height-rate mode, touchdown, idle, disarmed.
The topics and fields are those of the chosen release (1.14: vehicle_thrust_setpoint,
vehicle_angular_velocity, vehicle_acceleration, actuator_armed, vehicle_control_mode,
trajectory_setpoint.velocity[2], takeoff_status; 1.9: actuator_controls_0,
vehicle_rates_setpoint.thrust_body, vehicle_attitude rates, sensor_combined,
vehicle_status.arming_state/nav_state, vehicle_local_position_setpoint.vz; 1.10 the same topics;
1.12 the same; 1.11 too, with the setpoint's acceleration[2]: from ground contact on in the
landing 1.11's position controller published vz NaN and acceleration 100 down).
`sensors=True` adds the sensor topics a DroneCAN bus is built from (ulog2can --transport
dronecan): sensor_gps (5 Hz, its NED velocity as the estimator's), actuator_motors (four motors
at the collective thrust, 50 Hz), vehicle_air_data (10 Hz) and, 1.14-style, sensor_combined
(100 Hz) and distance_sensor (10 Hz, `range_ok`: its readings valid).
`omit` names topics left out of the log (as a logger profile that did not log them). The estimator
runs every `period_us`; the log keeps the first local position at least `log_interval`
(jittered by +-5 %) after the last one kept, as PX4's logger keeps ~10 Hz. vehicle_land_detected holds what `expected` says (times of the landed changes).
"""
from dataclasses import dataclass

import numpy as np

from .ulogwriter import ULogWriter


@dataclass
class Timeline:
    arm: float = 2.0
    spool: float = 3.0        # thrust ramps from idle
    liftoff: float = 4.0      # climbing from here
    hover: float = 6.0
    descend: float = 9.0
    touchdown: float = 12.0   # vz -> 0, thrust ramps down to idle over 0.5 s
    disarm: float = 15.0
    end: float = 16.0


def _thrust(t, tl):
    idle = 0.05
    if t < tl.arm:
        return 0.0
    if t < tl.spool:
        return idle
    if t < tl.liftoff:
        return idle + (0.6 - idle) * (t - tl.spool) / (tl.liftoff - tl.spool)
    if t < tl.hover:
        return 0.6
    if t < tl.touchdown:
        return 0.5
    if t < tl.touchdown + 0.5:
        return 0.5 - (0.5 - idle) * (t - tl.touchdown) / 0.5
    if t < tl.disarm:
        return idle
    return 0.0


def _vz(t, tl):
    if tl.liftoff <= t < tl.hover:
        return -1.0
    if tl.descend <= t < tl.touchdown:
        return 0.7
    return 0.0


def _vz_sp(t, tl):
    if tl.spool <= t < tl.hover:
        return -1.0
    if t >= tl.descend and t < tl.disarm:
        return 0.7
    return 0.0


# PX4's ground contact in the synthetic landing (1.11: no hover-thrust estimate): the thrust
# ramp passes 0.3 of MPC_THR_MIN..MPC_THR_HOVER 0.3 s after touchdown, held 0.35 s; the position
# controller's next setpoint after it.
IDLE_SETPOINT_AFTER_TOUCHDOWN = 0.7


class _Omitting:
    """A ULogWriter that leaves the named topics out."""

    def __init__(self, w, omit):
        self.w, self.omit = w, set(omit)

    def topic(self, name, fields):
        if name not in self.omit:
            self.w.topic(name, fields)

    def data(self, name, values):
        if name not in self.omit:
            self.w.data(name, values)

    def __getattr__(self, name):
        return getattr(self.w, name)


def flight(path, style="1.14", t0_us=10_000_000, period_us=9000, log_interval=0.1, timeline=None,
           expected=None, hover_estimate=0.5, params=None, uuid="000000000000000000000001", seed=1,
           stages=None, omit=(), sensors=False, range_ok=True):
    tl = timeline or Timeline()
    w = _Omitting(ULogWriter(t0_us), omit)
    release = {"1.14": 0x010E00FF, "1.15": 0x010F00FF, "1.12": 0x010C03FF, "1.11": 0x010B03FF,
               "1.10": 0x010A01FF, "1.9": 0x010900FF, "1.8": 0x010802FF}[style]
    setpoint_acc = style == "1.11"
    w.info("ver_sw_release", release, "uint32_t")
    w.info("ver_sw", "0123456789abcdef0123456789abcdef01234567")
    w.info("ver_hw", "SYNTHETIC")
    w.info("sys_name", "PX4")
    w.info("sys_uuid", uuid)
    p = {"LNDMC_Z_VEL_MAX": 0.25, "LNDMC_XY_VEL_MAX": 1.5, "LNDMC_ROT_MAX": 20.0, "MPC_THR_HOVER": 0.5,
         "MPC_THR_MIN": 0.12, "MPC_MANTHR_MIN": 0.08, "MPC_LAND_SPEED": 0.7, "COM_DISARM_LAND": 2.0}
    if style in ("1.14", "1.15"):
        p.update({"LNDMC_TRIG_TIME": 1.0, "LNDMC_ALT_GND": 2.0, "MPC_LAND_CRWL": 0.3, "MPC_USE_HTE": 1})
    else:
        p.update({"LNDMC_Z_VEL_MAX": 0.5, "LNDMC_FFALL_THR": 2.0, "LNDMC_FFALL_TTRI": 0.3})
    p.update(params or {})
    for k, v in p.items():
        w.param(k, v)
    modern = style in ("1.14", "1.15")
    lpos_fields = [("uint64_t", "timestamp"), ("float", "z"), ("float", "vx"), ("float", "vy"), ("float", "vz"),
                   ("float", "z_deriv"), ("bool", "xy_valid"), ("bool", "z_valid"), ("bool", "v_xy_valid"),
                   ("bool", "v_z_valid"), ("float", "dist_bottom"), ("bool", "dist_bottom_valid")]
    if modern:
        lpos_fields.append(("uint8_t", "dist_bottom_sensor_bitfield"))
    w.topic("vehicle_local_position", lpos_fields)
    if modern:
        w.topic("vehicle_thrust_setpoint", [("uint64_t", "timestamp"), ("float", 3, "xyz")])
        w.topic("vehicle_angular_velocity", [("uint64_t", "timestamp"), ("float", 3, "xyz")])
        w.topic("vehicle_acceleration", [("uint64_t", "timestamp"), ("float", 3, "xyz")])
        w.topic("actuator_armed", [("uint64_t", "timestamp"), ("bool", "armed")])
        w.topic("vehicle_control_mode", [("uint64_t", "timestamp"), ("bool", "flag_control_climb_rate_enabled")])
        w.topic("trajectory_setpoint", [("uint64_t", "timestamp"), ("float", 3, "velocity")])
        w.topic("takeoff_status", [("uint64_t", "timestamp"), ("uint8_t", "takeoff_state")])
        w.topic("hover_thrust_estimate", [("uint64_t", "timestamp"), ("float", "hover_thrust"), ("bool", "valid")])
        w.topic("vehicle_status", [("uint64_t", "timestamp"), ("uint8_t", "arming_state"), ("uint8_t", "nav_state"),
                                   ("uint8_t", "vehicle_type"), ("bool", "in_transition_mode")])
    else:
        w.topic("actuator_controls_0", [("uint64_t", "timestamp"), ("float", 8, "control")])
        w.topic("vehicle_rates_setpoint", [("uint64_t", "timestamp"), ("float", 3, "thrust_body")])
        w.topic("vehicle_attitude", [("uint64_t", "timestamp"), ("float", "rollspeed"), ("float", "pitchspeed"),
                                     ("float", "yawspeed")])
        w.topic("sensor_combined", [("uint64_t", "timestamp"), ("float", 3, "accelerometer_m_s2"),
                                    ("float", 3, "gyro_rad")])
        w.topic("vehicle_local_position_setpoint", [("uint64_t", "timestamp"), ("float", "vz")] +
                ([("float", 3, "acceleration")] if setpoint_acc else []))
        w.topic("vehicle_status", [("uint64_t", "timestamp"), ("uint8_t", "arming_state"), ("uint8_t", "nav_state"),
                                   ("bool", "is_rotary_wing"), ("bool", "in_transition_mode")])
    if sensors:
        w.topic("sensor_gps", [("uint64_t", "timestamp"), ("double", "latitude_deg"), ("double", "longitude_deg"),
                               ("double", "altitude_msl_m"), ("float", "vel_n_m_s"), ("float", "vel_e_m_s"),
                               ("float", "vel_d_m_s"), ("uint8_t", "fix_type"), ("uint8_t", "satellites_used"),
                               ("float", "eph"), ("float", "epv"), ("float", "s_variance_m_s")])
        w.topic("actuator_motors", [("uint64_t", "timestamp"), ("float", 12, "control")])
        w.topic("vehicle_air_data", [("uint64_t", "timestamp"), ("float", "baro_pressure_pa"),
                                     ("float", "baro_temp_celcius")])
        w.topic("distance_sensor", [("uint64_t", "timestamp"), ("float", "min_distance"), ("float", "max_distance"),
                                    ("float", "current_distance"), ("int8_t", "signal_quality")])
        if modern:
            w.topic("sensor_combined", [("uint64_t", "timestamp"), ("float", 3, "accelerometer_m_s2"),
                                        ("float", 3, "gyro_rad")])
    w.topic("vehicle_land_detected", [("uint64_t", "timestamp"), ("bool", "freefall"), ("bool", "ground_contact"),
                                      ("bool", "maybe_landed"), ("bool", "landed")])

    us = lambda s: t0_us + int(round(s * 1e6))  # noqa: E731
    armed = lambda t: tl.arm <= t < tl.disarm   # noqa: E731
    # Estimator: every period; the log keeps every log_every-th.
    rng = np.random.default_rng(seed)
    z = 0.0
    k = 0
    t = 0.0
    last = -1.0
    due = 0.0
    while t <= tl.end:
        vz = _vz(t, tl)
        z += vz * period_us / 1e6
        if t - last >= due - 1e-9:
            last, due = t, log_interval * (1.0 + rng.uniform(-0.05, 0.05))
            vals = {"timestamp": us(t), "z": z, "vx": 0.0, "vy": 0.0, "vz": vz, "z_deriv": vz, "xy_valid": True,
                    "z_valid": True, "v_xy_valid": True, "v_z_valid": True, "dist_bottom": max(0.1, -z),
                    "dist_bottom_valid": False}
            if modern:
                vals["dist_bottom_sensor_bitfield"] = 0
            w.data("vehicle_local_position", vals)
        k += 1
        t = k * period_us / 1e6
    # Fast topics: 50 Hz thrust and rates, 20 Hz acceleration (1.14); 10 Hz actuator
    # controls + 30 Hz rates setpoint, 30 Hz attitude, 250 Hz sensor_combined (1.9).
    for t in np.arange(0.0, tl.end, 0.02):
        th = _thrust(t, tl)
        if modern:
            w.data("vehicle_thrust_setpoint", {"timestamp": us(t) + 300, "xyz": [0.0, 0.0, -th]})
            w.data("vehicle_angular_velocity", {"timestamp": us(t) + 500, "xyz": [0.001, -0.002, 0.0]})
    if modern:
        for t in np.arange(0.0, tl.end, 0.05):
            w.data("vehicle_acceleration", {"timestamp": us(t) + 700, "xyz": [0.0, 0.0, -9.81]})
    else:
        for t in np.arange(0.0, tl.end, 0.1):
            w.data("actuator_controls_0", {"timestamp": us(t) + 200, "control": [0, 0, 0, _thrust(t, tl), 0, 0, 0, 0]})
        for t in np.arange(0.0, tl.end, 0.032):
            w.data("vehicle_rates_setpoint", {"timestamp": us(t) + 100, "thrust_body": [0, 0, -_thrust(t, tl)]})
            w.data("vehicle_attitude", {"timestamp": us(t) + 150, "rollspeed": 0.001, "pitchspeed": 0.0,
                                        "yawspeed": -0.001})
        for t in np.arange(0.0, tl.end, 0.004):
            w.data("sensor_combined", {"timestamp": us(t), "accelerometer_m_s2": [0.0, 0.0, -9.81],
                                       "gyro_rad": [0.0, 0.0, 0.0]})
        for t in np.arange(0.0, tl.end, 0.1):
            sp = {"timestamp": us(t) + 50, "vz": _vz_sp(t, tl)}
            if setpoint_acc:
                idle = tl.touchdown + IDLE_SETPOINT_AFTER_TOUCHDOWN <= t < tl.disarm
                sp.update({"vz": float("nan"), "acceleration": [float("nan"), float("nan"), 100.0]} if idle else
                          {"acceleration": [0.0, 0.0, 0.0]})
            w.data("vehicle_local_position_setpoint", sp)
    # Slow topics: 2 Hz status and on change.
    changes = [tl.arm, tl.disarm]
    times = sorted(set(list(np.arange(0.0, tl.end, 0.5)) + changes))
    for t in times:
        a = armed(t)
        nav = 18 if t >= tl.descend else 2  # AUTO_LAND while descending, POSCTL before
        if modern:
            w.data("actuator_armed", {"timestamp": us(t), "armed": a})
            w.data("vehicle_control_mode", {"timestamp": us(t), "flag_control_climb_rate_enabled": True})
            w.data("vehicle_status", {"timestamp": us(t), "arming_state": 2 if a else 1, "nav_state": nav,
                                      "vehicle_type": 1, "in_transition_mode": False})
            state = 1 if not a else (3 if t < tl.spool else (4 if t < tl.liftoff else 5))
            w.data("takeoff_status", {"timestamp": us(t), "takeoff_state": state})
        else:
            w.data("vehicle_status", {"timestamp": us(t), "arming_state": 2 if a else 1, "nav_state": nav,
                                      "is_rotary_wing": True, "in_transition_mode": False})
    if modern:
        for t in np.arange(tl.liftoff, tl.touchdown, 0.1):
            w.data("hover_thrust_estimate", {"timestamp": us(t), "hover_thrust": hover_estimate,
                                             "valid": t > tl.liftoff + 1.0})
        for t in np.arange(0.0, tl.end, 0.2):
            w.data("trajectory_setpoint", {"timestamp": us(t) + 20, "velocity": [0.0, 0.0, _vz_sp(t, tl)]})
    if sensors:
        zs = 0.0
        for t in np.arange(0.0, tl.end, 0.01):
            zs += _vz(t, tl) * 0.01
            k = int(round(t * 100))
            if k % 20 == 0:
                w.data("sensor_gps", {"timestamp": us(t) + 800, "latitude_deg": 47.4, "longitude_deg": 8.5,
                                      "altitude_msl_m": 400.0 - zs, "vel_n_m_s": 0.0, "vel_e_m_s": 0.0,
                                      "vel_d_m_s": _vz(t, tl), "fix_type": 3, "satellites_used": 12, "eph": 0.8,
                                      "epv": 1.2, "s_variance_m_s": 0.1})
            if k % 2 == 0:
                th = _thrust(t, tl)
                w.data("actuator_motors", {"timestamp": us(t) + 400,
                                           "control": [th] * 4 + [float("nan")] * 8})
            if k % 10 == 0:
                w.data("vehicle_air_data", {"timestamp": us(t) + 600, "baro_pressure_pa": 96000.0 + 12.0 * zs,
                                            "baro_temp_celcius": 20.0})
                w.data("distance_sensor", {"timestamp": us(t) + 900, "min_distance": 0.1, "max_distance": 20.0,
                                           "current_distance": max(0.15, -zs), "signal_quality": -1 if range_ok else 0})
            if modern:
                w.data("sensor_combined", {"timestamp": us(t) + 100, "accelerometer_m_s2": [0.0, 0.0, -9.81],
                                           "gyro_rad": [0.001, -0.002, 0.0]})
    # vehicle_land_detected: landed as `expected` says (list of (t, landed)), 1 Hz and on change;
    # ground contact and maybe landed as landed unless `stages` gives their own lists.
    expected = expected if expected is not None else [(0.0, True)]
    tracks = {"landed": expected, "ground_contact": expected, "maybe_landed": expected, **(stages or {})}
    ld_times = sorted(set(list(np.arange(0.0, tl.end, 1.0)) + [t for tr in tracks.values() for t, _ in tr]))
    for t in ld_times:
        now = {k: [v for tt, v in tr if tt <= t][-1] for k, tr in tracks.items()}
        w.data("vehicle_land_detected", {"timestamp": us(t) + 100, "freefall": False, **now})
    w.save(path)
    return tl
