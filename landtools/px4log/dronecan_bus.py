"""A PX4 log's sensor topics as the DroneCAN bus a stock vehicle would have carried.

Every message is built and serialised by the `dronecan` package (its DSDL, its bit packing,
its transfer CRC and frame splitting: dronecan.transport.Transfer.to_frames), never by
landd's own encoder, so the replay of such a bus tests the node's intake against an encoder
that is not the project's. What each node sends, and how often, follows what PX4's and
ArduPilot's sources publish (docs/semantics.md "DroneCAN: the stock-bus profile"):

  node  sends                                   from the log                          when
  AUTOPILOT (1, PX4's UAVCAN_NODE_ID default)
        uavcan.equipment.esc.RawCommand         actuator_motors (else actuator_outputs)  ESC_RATE_HZ
        uavcan.equipment.safety.ArmingStatus    actuator_armed (else vehicle_status)     ARMING_RATE_HZ
  GNSS  (125: the first ID a DNA server hands out) a GNSS + baro node
        uavcan.equipment.gnss.Fix2              sensor_gps (else vehicle_gps_position)  each logged sample
        uavcan.equipment.air_data.StaticPressure, StaticTemperature
                                                vehicle_air_data (else sensor_baro)     each logged sample
  RANGEFINDER (124)
        uavcan.equipment.range_sensor.Measurement distance_sensor                       each logged sample
  IMU   (123, a CAN node publishing its IMU: PX4 uavcannode CANNODE_PUB_IMU)
        uavcan.equipment.ahrs.RawIMU            sensor_combined                         IMU_RATE_HZ
  every node: uavcan.protocol.NodeStatus at 1 Hz.

Each (node, type) keeps its own transfer ID (0..31, wrapping); a transfer's frames follow each
other FRAME_US apart (an 8-byte frame at 1 Mbit/s). The streams start at the step grid's first
instant (the pre-roll: each holds its first logged value) and end at its last.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from ..frame import Frame
from .inputs import Series

AUTOPILOT, GNSS, RANGEFINDER, IMU = 1, 125, 124, 123
NODES = {"autopilot": AUTOPILOT, "gnss": GNSS, "rangefinder": RANGEFINDER, "imu": IMU}
# PX4: UAVCAN_ESC_RTMAX (400 Hz, uavcan/actuators/esc.cpp); ArduPilot sends on every output
# push (its main loop, 400 Hz on a copter).
ESC_RATE_HZ = 400.0
# PX4's UavcanArmingStatus MAX_RATE_HZ (uavcan/arming_status.cpp); ArduPilot sends 2 Hz.
ARMING_RATE_HZ = 10.0
# RawIMU from a CAN node's IMU. uavcannode publishes each vehicle_imu (up to ~200 Hz); 100 Hz
# is what a replay of a log can honestly rebuild (sensor_combined is logged at 10-100 Hz) and
# keeps the conversion of a long flight in seconds (the dronecan package packs a RawIMU in
# about 0.3 ms).
IMU_RATE_HZ = 100.0
NODE_STATUS_HZ = 1.0
# The slowest a GNSS receiver on a PX4 or ArduPilot vehicle sends its fix (u-blox M8: 5 Hz;
# F9P and others: 8-10 Hz). A log that kept fewer samples gets Fix2 at this rate.
GNSS_MIN_HZ = 5.0
FRAME_US = 130
# A motor's PWM takes many levels in a flight; fewer distinct values than this and the
# channel only switches (disarmed / armed trim) or rests: not a motor.
MOTOR_MIN_LEVELS = 8
# PX4's ESC command range (UAVCAN_EC_MIN / UAVCAN_EC_MAX defaults); 0 while disarmed.
EC_MIN, EC_MAX = 1, 8191
# Priorities (0 highest) as the publishers set them: PX4's RawCommand NumericallyMin, Fix2
# OneLowerThanHighest, RawIMU MiddleLower, the others Default; NodeStatus lowest.
PRIORITY = {"uavcan.equipment.esc.RawCommand": 0, "uavcan.equipment.gnss.Fix2": 1,
            "uavcan.equipment.ahrs.RawIMU": 24, "uavcan.protocol.NodeStatus": 31}
DEFAULT_PRIORITY = 16
# Fix2 has no field for DGPS or RTK in `status` (a uint2: 3 is the best); PX4's fix_type
# 4 / 5 / 6 become mode DGPS / RTK with sub_mode RTK_FLOAT / RTK_FIXED, as uavcannode does.
FIX_MODE = {4: (1, 0), 5: (2, 0), 6: (2, 1)}
# Linear between logged samples across gaps up to this long (as the classic conversion's
# continuous signals); a longer gap holds the last value.
INTERP_GAP_US = 500_000


def _dronecan():
    try:
        import dronecan
    except ImportError as e:  # pragma: no cover - a dependency of the package
        raise ValueError("the dronecan package is needed for --transport dronecan (pip install dronecan)") from e
    return dronecan


@dataclass
class Bus:
    frames: list
    notes: list = field(default_factory=list)
    sources: dict = field(default_factory=dict)     # message type -> where its values came from
    counts: dict = field(default_factory=dict)      # message type -> transfers


class _Builder:
    def __init__(self, iface):
        self.dc = _dronecan()
        self.iface = iface
        self.frames = []
        self.tid = {}
        self.counts = {}

    def send(self, t_us, node, msg):
        name = msg._type.full_name
        key = (node, name)
        tid = self.tid.get(key, 0)
        self.tid[key] = (tid + 1) % 32
        tr = self.dc.transport.Transfer(payload=msg, source_node_id=node, transfer_id=tid,
                                        transfer_priority=PRIORITY.get(name, DEFAULT_PRIORITY))
        for k, fr in enumerate(tr.to_frames()):
            self.frames.append(Frame(fr.message_id, bytes(fr.bytes), int(t_us) + k * FRAME_US, self.iface,
                                     extended=True, name=name))
        self.counts[name] = self.counts.get(name, 0) + 1

    def new(self, name):
        return self.dc.TYPENAMES[name]()


def _periodic(t0, t1, hz, phase_us=0):
    step = 1e6 / hz
    n = int((t1 - t0) // step) + 1
    return (t0 + phase_us + np.round(np.arange(n) * step)).astype(np.int64)


def _events(t, t0, t1):
    """A sensor's logged sample times inside [t0, t1], preceded by copies of its first sample
    at its median period back to t0 (the pre-roll)."""
    t = np.asarray(t, dtype=np.int64)
    inside = t[(t >= t0) & (t <= t1)]
    if len(t) < 2 or not len(inside):
        return inside
    period = max(int(np.median(np.diff(t))), 1000)
    pre = np.arange(inside[0] - period, t0 - 1, -period)[::-1]
    return np.concatenate([pre, inside]).astype(np.int64)


def _series(topic, name, source=None, interp=True):
    s = Series.of(topic.t, topic.need(name), source or f"{topic.name}.{name}")
    if interp:
        s.interp_max_gap_us = INTERP_GAP_US
    return s


def _sample(series, t):
    return series.at(np.asarray(t, dtype=np.int64))


def _f16(x):
    """A value a float16 field can carry (dronecan saturates, but NaN must stay NaN)."""
    return float(x)


def build(log, t0_us, t1_us, iface="vcan0", armed=None):
    """The bus over [t0_us, t1_us] (log time). armed: the arming Series the conversion mapped
    (actuator_armed, else vehicle_status), for ArmingStatus and the ESCs' disarmed command."""
    b = _Builder(iface)
    notes, sources = [], {}
    t0, t1 = int(t0_us), int(t1_us)
    senders = set()

    # --- the autopilot: ESC commands and arming --------------------------------------------
    if armed is not None:
        tt = _periodic(t0, t1, ARMING_RATE_HZ, 3_000)
        a = armed.at(tt)
        for t, v in zip(tt, a):
            if not math.isfinite(v):
                continue
            m = b.new("uavcan.equipment.safety.ArmingStatus")
            m.status = m.STATUS_FULLY_ARMED if v > 0.5 else m.STATUS_DISARMED
            b.send(t, AUTOPILOT, m)
        sources["uavcan.equipment.safety.ArmingStatus"] = armed.source
        senders.add(AUTOPILOT)
    else:
        notes.append("no arming state in the log: no ArmingStatus on the bus")
    motors, msrc = _motors(log, notes)
    if motors:
        tt = _periodic(t0, t1, ESC_RATE_HZ, 1_000)
        vals = np.column_stack([_sample(s, tt) for s in motors])
        arm = armed.at(tt) if armed is not None else np.ones(len(tt))
        for t, row, av in zip(tt, vals, arm):
            if not np.all(np.isfinite(row)):
                continue
            m = b.new("uavcan.equipment.esc.RawCommand")
            on = math.isfinite(av) and av > 0.5
            m.cmd = [int(round(EC_MIN + min(max(x, 0.0), 1.0) * (EC_MAX - EC_MIN))) if on else 0 for x in row]
            b.send(t, AUTOPILOT, m)
        sources["uavcan.equipment.esc.RawCommand"] = msrc
        senders.add(AUTOPILOT)

    # --- the GNSS node: Fix2 and the barometer -----------------------------------------------
    gps = log.first_topic("sensor_gps", "vehicle_gps_position")
    if gps is not None and gps.has("vel_n_m_s", "vel_e_m_s", "vel_d_m_s", "fix_type"):
        _fix2(b, gps, t0, t1, notes)
        sources["uavcan.equipment.gnss.Fix2"] = f"{gps.name}.vel_n_m_s, vel_e_m_s, vel_d_m_s, fix_type"
        senders.add(GNSS)
    else:
        notes.append("no sensor_gps / vehicle_gps_position with NED velocity in the log: no Fix2 on the bus")
    if _baro(b, log, t0, t1, sources):
        senders.add(GNSS)

    # --- the rangefinder ------------------------------------------------------------------------
    ds = log.topic("distance_sensor")
    if ds is not None and ds.has("current_distance"):
        _range(b, ds, t0, t1)
        sources["uavcan.equipment.range_sensor.Measurement"] = "distance_sensor.current_distance"
        senders.add(RANGEFINDER)

    # --- a CAN node's IMU -------------------------------------------------------------------------
    sc = log.topic("sensor_combined")
    if sc is not None and sc.has("gyro_rad[0]", "accelerometer_m_s2[0]"):
        gy = [_series(sc, f"gyro_rad[{i}]") for i in range(3)]
        ac = [_series(sc, f"accelerometer_m_s2[{i}]") for i in range(3)]
        tt = _periodic(t0, t1, IMU_RATE_HZ, 5_000)
        g = np.column_stack([_sample(s, tt) for s in gy])
        acc = np.column_stack([_sample(s, tt) for s in ac])
        for t, gr, ar in zip(tt, g, acc):
            if not (np.all(np.isfinite(gr)) and np.all(np.isfinite(ar))):
                continue
            m = b.new("uavcan.equipment.ahrs.RawIMU")
            m.integration_interval = 1.0 / IMU_RATE_HZ
            m.rate_gyro_latest = [float(x) for x in gr]
            m.accelerometer_latest = [float(x) for x in ar]
            m.rate_gyro_integral = [float(x) / IMU_RATE_HZ for x in gr]
            m.accelerometer_integral = [float(x) / IMU_RATE_HZ for x in ar]
            b.send(t, IMU, m)
        sources["uavcan.equipment.ahrs.RawIMU"] = "sensor_combined.gyro_rad, accelerometer_m_s2"
        senders.add(IMU)
    else:
        notes.append("no sensor_combined in the log: no RawIMU on the bus (angular rate and acceleration lost)")

    for node in sorted(senders):
        for k, t in enumerate(_periodic(t0, t1, NODE_STATUS_HZ, 7_000 + node * 1000)):
            m = b.new("uavcan.protocol.NodeStatus")
            m.uptime_sec = int(max(t, 0) // 1_000_000)
            m.health, m.mode = 0, 0
            b.send(t, node, m)
    frames = sorted(b.frames, key=lambda f: (f.t_us, f.id))
    frames = [f for f in frames if f.t_us >= 0]
    return Bus(frames, notes, sources, dict(b.counts))


def _motors(log, notes):
    """Each motor's command as a fraction 0..1 (Series), and where they came from."""
    am = log.topic("actuator_motors")
    if am is not None and am.has("control[0]"):
        out = []
        for i in range(12):
            f = f"control[{i}]"
            if not am.has(f):
                break
            v = np.asarray(am.need(f), dtype=np.float64)
            if np.any(np.isfinite(v)):
                out.append(Series.of(am.t, np.nan_to_num(v, nan=0.0), f"actuator_motors.{f}"))
        if out:
            for s in out:
                s.interp_max_gap_us = INTERP_GAP_US
            return out, f"actuator_motors.control[0..{len(out) - 1}] x {EC_MAX - EC_MIN} + {EC_MIN}"
    ao = log.topic("actuator_outputs")
    if ao is not None and ao.has("output[0]"):
        p = log.params
        lo = float(p.get("PWM_MAIN_MIN", p.get("PWM_MIN", 1000.0)))
        hi = float(p.get("PWM_MAIN_MAX", p.get("PWM_MAX", 2000.0)))
        if hi <= lo:
            lo, hi = 1000.0, 2000.0
        n = int(np.max(ao.field("noutputs", default=8))) if ao.has("noutputs") else 8
        out = []
        for i in range(min(max(n, 1), 8)):
            f = f"output[{i}]"
            if not ao.has(f):
                break
            v = np.asarray(ao.need(f), dtype=np.float64)
            if _is_motor_pwm(v, lo, hi):
                out.append(Series.of(ao.t, np.clip((v - lo) / (hi - lo), 0.0, 1.0), f"actuator_outputs.{f}"))
        if out:
            for s in out:
                s.interp_max_gap_us = INTERP_GAP_US
            notes.append(f"ESC commands from actuator_outputs' PWM ({len(out)} motor channels, "
                         f"{lo:g}..{hi:g} us): actuator_motors not in the log")
            return out, f"(actuator_outputs.output[i] - {lo:g}) / {hi - lo:g}, {len(out)} motors"
        notes.append(f"no motor channel in actuator_outputs (none throttled up through {lo:g}..{hi:g} us) and no "
                     "actuator_motors: no RawCommand on the bus (thrust lost)")
        return [], ""
    notes.append("no actuator_motors / actuator_outputs in the log: no RawCommand on the bus (thrust lost)")
    return [], ""


def _is_motor_pwm(v, lo, hi):
    """A motor channel of actuator_outputs: PWM, at or below its minimum at some point
    (disarmed, idle) and throttled up at another, through many values as its controller moves
    it. A servo rests at its trim, an unused channel at 0, and a channel a mixer does not drive
    only switches between two levels (SITL's 900 disarmed, 1500 armed); 0 samples are the
    output not yet driven (a SITL log's first) and say nothing."""
    on = v[np.isfinite(v) & (v > 0.0)]
    if on.size == 0 or len(np.unique(on)) < MOTOR_MIN_LEVELS:
        return False
    return 500.0 < on.min() <= lo + 0.02 * (hi - lo) and lo + 0.1 * (hi - lo) < on.max() < hi + 200.0


def _fix2(b, gps, t0, t1, notes):
    """Fix2 at each logged sample when the log kept the receiver's rate (GNSS_MIN_HZ or more);
    else at GNSS_MIN_HZ, the velocity linear between logged samples up to INTERP_GAP_US
    apart and held across longer gaps (what the receiver said in between is not in the log)."""
    period = float(np.median(np.diff(gps.t))) if len(gps.t) > 1 else 1e6
    vel_s = [_series(gps, f) for f in ("vel_n_m_s", "vel_e_m_s", "vel_d_m_s")]
    if period <= 1e6 / GNSS_MIN_HZ * 1.05:
        tt = _events(gps.t, t0, t1)
    else:
        tt = _periodic(t0, t1, GNSS_MIN_HZ, 2_000)
        notes.append(f"{gps.name} logged at {1e6 / period:.1f} Hz: Fix2 sent at {GNSS_MIN_HZ:g} Hz, "
                     f"the velocity held or linear between logged samples")
    idx = np.clip(np.searchsorted(gps.t, tt, side="right") - 1, 0, len(gps.t) - 1)
    vel_at = [s.at(tt) for s in vel_s]
    fix = np.asarray(gps.need("fix_type"), dtype=np.int64)
    lat = gps.field("latitude_deg")
    lon = gps.field("longitude_deg")
    if lat is None:   # before 1.14: int32 in 1e-7 degrees
        lat = np.asarray(gps.field("lat", default=0.0), dtype=np.float64) * 1e-7
        lon = np.asarray(gps.field("lon", default=0.0), dtype=np.float64) * 1e-7
    alt = gps.field("altitude_msl_m")
    if alt is None:
        alt = np.asarray(gps.field("alt", default=0.0), dtype=np.float64) * 1e-3
    sats = gps.field("satellites_used", default=0.0)
    eph = gps.field("eph", default=np.nan)
    epv = gps.field("epv", default=np.nan)
    svar = gps.field("s_variance_m_s", default=np.nan)
    for k, (t, i) in enumerate(zip(tt, idx)):
        m = b.new("uavcan.equipment.gnss.Fix2")
        ft = int(fix[i])
        m.status = min(max(ft, 0), 3)
        m.mode, m.sub_mode = FIX_MODE.get(ft, (0, 0))
        m.latitude_deg_1e8 = int(round(float(lat[i]) * 1e8)) if math.isfinite(lat[i]) else 0
        m.longitude_deg_1e8 = int(round(float(lon[i]) * 1e8)) if math.isfinite(lon[i]) else 0
        m.height_msl_mm = int(round(float(alt[i]) * 1e3)) if math.isfinite(alt[i]) else 0
        m.height_ellipsoid_mm = m.height_msl_mm
        m.ned_velocity = [float(v[k]) for v in vel_at]
        m.sats_used = int(min(max(sats[i], 0), 63))
        m.covariance = [_f16(eph[i] ** 2), _f16(eph[i] ** 2), _f16(epv[i] ** 2),
                        _f16(svar[i]), _f16(svar[i]), _f16(svar[i])]
        b.send(t, GNSS, m)


def _baro(b, log, t0, t1, sources):
    ad = log.topic("vehicle_air_data")
    sb = log.topic("sensor_baro")
    if ad is not None and ad.has("baro_pressure_pa"):
        topic, p, temp = ad, np.asarray(ad.need("baro_pressure_pa"), dtype=np.float64), \
            ad.field("baro_temp_celcius", default=15.0)
        src = "vehicle_air_data.baro_pressure_pa"
    elif sb is not None and sb.has("pressure"):
        p = np.asarray(sb.need("pressure"), dtype=np.float64)
        if np.nanmedian(p) < 2000:   # before 1.14 sensor_baro held mbar
            p = p * 100.0
        topic, temp, src = sb, sb.field("temperature", default=15.0), "sensor_baro.pressure"
    else:
        return False
    tt = _events(topic.t, t0, t1)
    idx = np.clip(np.searchsorted(topic.t, tt, side="right") - 1, 0, len(topic.t) - 1)
    for t, i in zip(tt, idx):
        if not math.isfinite(p[i]):
            continue
        m = b.new("uavcan.equipment.air_data.StaticPressure")
        m.static_pressure = float(p[i])
        b.send(t, GNSS, m)
        m = b.new("uavcan.equipment.air_data.StaticTemperature")
        m.static_temperature = float(temp[i]) + 273.15
        b.send(t + 2 * FRAME_US, GNSS, m)
    sources["uavcan.equipment.air_data.StaticPressure"] = src + " (not bound: landd has no pressure input)"
    return True


def _range(b, ds, t0, t1):
    tt = _events(ds.t, t0, t1)
    idx = np.clip(np.searchsorted(ds.t, tt, side="right") - 1, 0, len(ds.t) - 1)
    d = np.asarray(ds.need("current_distance"), dtype=np.float64)
    lo = ds.field("min_distance", default=0.0)
    hi = ds.field("max_distance", default=np.inf)
    q = ds.field("signal_quality", default=-1)
    for t, i in zip(tt, idx):
        m = b.new("uavcan.equipment.range_sensor.Measurement")
        m.sensor_id = 0
        m.sensor_type = m.SENSOR_TYPE_LIDAR
        m.range = float(d[i]) if math.isfinite(d[i]) else 0.0
        # uavcannode's RangeSensorMeasurement: out of range either way, else valid unless the
        # signal quality says 0 (no signal; -1 is "unknown" and counts as valid)
        if not math.isfinite(d[i]) or d[i] >= hi[i]:
            m.reading_type = m.READING_TYPE_TOO_FAR
        elif d[i] <= lo[i]:
            m.reading_type = m.READING_TYPE_TOO_CLOSE
        elif q[i] != 0:
            m.reading_type = m.READING_TYPE_VALID_RANGE
        else:
            m.reading_type = m.READING_TYPE_UNDEFINED
        b.send(t, RANGEFINDER, m)
