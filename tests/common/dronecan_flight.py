"""A built-in landtools flight (landtools/flight.py) as the stock DroneCAN bus a vehicle
would carry, every message built and split into frames by the `dronecan` package.

The classic schedule (flight.build, its ticks, phase times and the spec's nominal times)
is the single source of the numbers: each classic input frame it would send is decoded
from gen/landd.dbc and becomes the DroneCAN message(s) spec/dronecan.yaml binds for its
group, sent by the node that carries it on a real vehicle (the node IDs and priorities of
landtools/px4log/dronecan_bus.py):

  classic frame    DroneCAN message                           node
  local_velocity   uavcan.equipment.gnss.Fix2 (3D fix while v_xy/v_z valid),
                   uavcan.equipment.air_data.StaticPressure   GNSS (125)
  distance         uavcan.equipment.range_sensor.Measurement  RANGEFINDER (124)
  acceleration     uavcan.equipment.ahrs.RawIMU (with the tick's angular_rate)  IMU (123)
  thrust_status    uavcan.equipment.esc.RawCommand (4 ESCs)   AUTOPILOT (1)
  vehicle_status   uavcan.equipment.safety.ArmingStatus       AUTOPILOT (1)

The schedule keeps its ticks and phase times, so landtools.flight.play sends it as it
sends a classic flight. tests/vcan/test_dronecan_peer.py flies it at landd on vcan0;
tests/dronecan/test_dronecan_flight.py replays it offline through build/replay --node-id.
Importable without a bus.
"""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Dict, List

from landtools import flight
from landtools.codec import Codec
from landtools.frame import Frame
from landtools.px4log.dronecan_bus import (AUTOPILOT, DEFAULT_PRIORITY, EC_MAX, EC_MIN, FRAME_US, GNSS, IMU,
                                           PRIORITY, RANGEFINDER)

N_ESC = 4  # a quadcopter
# The flight's altitude above a 400 m MSL field, for the GNSS height and the barometer.
FIELD_MSL_M = 400.0


def pressure_pa(msl_m: float) -> float:
    """ISA static pressure at an altitude (troposphere)."""
    return 101325.0 * (1.0 - 2.25577e-5 * msl_m) ** 5.25588


class _Sender:
    def __init__(self, dronecan):
        self.dc = dronecan
        self.tid: Dict[tuple, int] = {}
        self.counts: Dict[str, int] = {}

    def frames(self, node: int, msg) -> List[Frame]:
        name = msg._type.full_name
        tid = self.tid.get((node, name), 0)
        self.tid[(node, name)] = (tid + 1) % 32
        tr = self.dc.transport.Transfer(payload=msg, source_node_id=node, transfer_id=tid,
                                        transfer_priority=PRIORITY.get(name, DEFAULT_PRIORITY))
        self.counts[name] = self.counts.get(name, 0) + 1
        return [Frame(f.message_id, bytes(f.bytes), extended=True, name=name) for f in tr.to_frames()]


def build(name: str = "normal", codec: Codec = None, min_period: float = 0.1) -> flight.Schedule:
    """Scenario `name` at speed 1 as DroneCAN frames. min_period: as flight.build's (a GNSS
    receiver sends its fix at 5-10 Hz; 0.1 s keeps the bus light for a slow VM too)."""
    import dronecan

    codec = codec or Codec()
    sched = flight.build(name, 1.0, codec, min_period=min_period)
    tx = _Sender(dronecan)
    T = dronecan.uavcan.equipment
    height = 0.0
    last_t = 0.0
    rate = None
    ticks = []
    for tk in sched.ticks:
        out: List[Frame] = []
        for f in tk.frames:
            v = codec.decode(f.id, f.data)
            if f.name == "local_velocity":
                height = max(0.0, height - v["vz"] * (tk.t - last_t))
                last_t = tk.t
                m = T.gnss.Fix2()
                valid = bool(v["v_xy_valid"]) and bool(v["v_z_valid"])
                m.status = m.STATUS_3D_FIX if valid else m.STATUS_NO_FIX
                m.ned_velocity = [v["vx"], v["vy"], v["vz"]]
                m.height_msl_mm = int(round((FIELD_MSL_M + height) * 1000))
                m.height_ellipsoid_mm = m.height_msl_mm
                m.sats_used = 12 if valid else 0
                out += tx.frames(GNSS, m)
                p = T.air_data.StaticPressure()
                p.static_pressure = pressure_pa(FIELD_MSL_M + height)
                p.static_pressure_variance = 1.0
                out += tx.frames(GNSS, p)
            elif f.name == "distance":
                m = T.range_sensor.Measurement()
                m.sensor_type = m.SENSOR_TYPE_LIDAR
                ok = bool(v["dist_bottom_valid"]) and math.isfinite(v["dist_bottom"])
                m.reading_type = m.READING_TYPE_VALID_RANGE if ok else m.READING_TYPE_UNDEFINED
                m.range = v["dist_bottom"] if ok else 0.0
                out += tx.frames(RANGEFINDER, m)
            elif f.name == "angular_rate":
                rate = [v["wx"], v["wy"], v["wz"]]
            elif f.name == "acceleration":
                assert rate is not None, "acceleration before angular_rate: flight.SEND_ORDER changed"
                m = T.ahrs.RawIMU()
                m.integration_interval = min_period or flight.TICK_S
                m.rate_gyro_latest = rate
                m.accelerometer_latest = [v["ax"], v["ay"], v["az"]]
                out += tx.frames(IMU, m)
            elif f.name == "thrust_status":
                m = T.esc.RawCommand()
                # PX4's ESC command range (uavcan/actuators/esc.cpp); the flight is at idle or
                # 0 when disarmed, as PX4 sends 0 to disarmed ESCs
                x = min(max(v["thrust"], 0.0), 1.0)
                m.cmd = [int(round(EC_MIN + x * (EC_MAX - EC_MIN))) if x > 0 else 0] * N_ESC
                out += tx.frames(AUTOPILOT, m)
            elif f.name == "vehicle_status":
                m = T.safety.ArmingStatus()
                m.status = m.STATUS_FULLY_ARMED if v["armed"] else m.STATUS_DISARMED
                out += tx.frames(AUTOPILOT, m)
            else:
                raise ValueError(f"{f.name}: a classic input frame this conversion does not know")
        ticks.append(flight.Tick(tk.t, out, tk.events))
    counts = {"good": sum(len(t.frames) for t in ticks), "dlc": 0, "rtr": 0, "unknown": 0, "range": 0}
    return replace(sched, ticks=ticks, counts=counts)


def log_frames(sched: flight.Schedule, iface: str = "vcan0"):
    """The frames with times (a transfer's frames FRAME_US apart, as on a 1 Mbit/s bus)."""
    for tk in sched.ticks:
        for j, f in enumerate(tk.frames):
            yield replace(f, t_us=int(round(tk.t * 1e6)) + j * FRAME_US, iface=iface)
