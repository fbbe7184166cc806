#!/usr/bin/env python3
"""Scripted multicopter flights for landd, as timed CAN frames.

A flight is a list of phases (pad, arm, take-off, climb, hover, descent, touchdown, ...);
each phase sets the physical value of every input signal of spec/inputs.yaml. Building a
flight samples it at the frame periods of gen/landd.dbc (local_velocity, angular_rate,
acceleration, thrust_status at 100 Hz, distance at 50 Hz, vehicle_status at 10 Hz and on
change) and encodes every frame with cantools from gen/landd.dbc, so the generated DBC is
what the bytes on the bus come from, not a second hand-written layout.

    landtools flight list
    landtools flight play --iface vcan0 [--scenario NAME] [--speed X]
    landtools flight log --scenario NAME [--speed X] > file.log   # candump -l format
    canplayer -I file.log vcan0=vcan0

(the command line: landtools/commands/flight.py)

Timing. A tick is 10 ms of wall time. --speed X plays the phases in the air X times
faster; phases whose duration landd itself measures (everything on the ground, sensor
dropouts, holds a test acts in) always play in real time, so what the node decides does
not depend on the speed. One more clock is the node's: landd counts a take-off only after
every input group has been fresh, without a gap, for SETTLE_S seconds
(runtime/node/node.h NODE_SETTLE_US), and auto-disarms only after a take-off it counted.
The built-in flights keep at least SETTLE_S + SETTLE_MARGIN_S of uninterrupted inputs
before the landing they expect a disarm after; at high speeds the time on the pad grows
to keep that (a vehicle that waits on the pad is realistic, a faster detector is not).

The module is also the test and demo library: build(NAME) gives a Schedule (ticks of
frames plus the wall time of every phase start and what the spec says the node should
do), play() sends one on a python-can bus, write_log() writes it as candump -l text.
"""
from __future__ import annotations

import errno
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Tuple

from . import candump
from .codec import Codec
from .frame import Frame

TICK_S = 0.01  # the fastest input period (100 Hz); every other period is a multiple of it
SETTLE_S = 10.0  # runtime/node/node.h NODE_SETTLE_US; tests/vcan checks the two agree
SETTLE_MARGIN_S = 1.5  # head room over SETTLE_S for a slow machine
SENSOR_HEIGHT_M = 0.10  # the range finder sits this high above the ground when landed
RANGE_MAX_M = 12.0  # range finder's reach; flights stay well below it

# The order in which one tick's frames go out: local_velocity last, because the node steps
# on it (spec/frames.yaml node.step_on) and PX4 likewise runs the detector on each local
# position update with the other topics already published for that cycle.
SEND_ORDER = ("vehicle_status", "distance", "angular_rate", "acceleration", "thrust_status", "local_velocity")
# Status-like frames are published on change as well as at their period, as uORB's
# vehicle_status is; without this, arming or a new setpoint would reach the node up to
# 90 ms after the phase that caused it, which blurs the timing the tests measure.
ON_CHANGE = frozenset({"vehicle_status"})

GRAVITY = 9.81


# --------------------------------------------------------------------------------------
# Flights


@dataclass
class Phase:
    name: str
    duration: float  # s of profile time
    timed: bool  # landd measures something here: real time whatever --speed says
    values: Dict[str, object]  # signal -> number, or (start, end) for a linear ramp
    vz: Tuple[float, float] = (0.0, 0.0)  # NED down velocity at the start and end (m/s)
    silent: frozenset = frozenset()  # frames not sent during the phase
    range_ok: bool = True  # the range finder (if fitted) has a reading
    on_ground: bool = False


# What every phase starts from: level, still, height-rate mode, a multicopter.
BASE = {
    "vx": 0.0, "vy": 0.0, "v_xy_valid": 1, "v_z_valid": 1, "z_valid": 1,
    "wx": 0.0, "wy": 0.0, "wz": 0.0,
    "ax": 0.0, "ay": 0.0, "az": -GRAVITY,
    "thrust": 0.0, "hover_thrust": 0.5, "hte_valid": 0,
    "armed": 1, "climb_rate_control": 1, "vz_setpoint": 0.0, "vz_setpoint_valid": 1,
    "in_transition": 0, "airspeed": 0.0, "airspeed_valid": 0,
    "takeoff_state": 4, "vehicle_type": 1,  # flight, rotary_wing (spec/inputs.yaml enums)
}
TAKEOFF = {"disarmed": 0, "spoolup": 1, "ready_for_takeoff": 2, "rampup": 3, "flight": 4}

# Thrusts (normalised): a 0.5 hover thrust vehicle, as MPC_THR_HOVER's default.
THR_CLIMB, THR_HOVER, THR_DESCENT, THR_FINAL, THR_IDLE = 0.58, 0.50, 0.45, 0.47, 0.05


class Profile:
    """Builds the phase list while keeping track of the altitude, so climbs and
    descents last as long as the distance and speed make them."""

    def __init__(self, rangefinder: str = "ok", base: Optional[Dict[str, object]] = None):
        assert rangefinder in ("ok", "none")
        self.rangefinder = rangefinder
        self.base = dict(base or {})  # what differs from BASE in every phase (the vehicle type)
        self.phases: List[Phase] = []
        self.h = 0.0
        self.hte = False  # the hover-thrust estimate, once valid, stays valid

    def _add(self, p: Phase) -> "Profile":
        v0, v1 = p.vz
        self.h = 0.0 if p.on_ground else max(0.0, self.h - (v0 + v1) / 2.0 * p.duration)
        if p.values.get("hte_valid") == 1:
            self.hte = True
        if self.hte:
            p.values.setdefault("hte_valid", 1)
        self.phases.append(p)
        return self

    def pad(self, name="pad", duration=1.0):
        """On the ground, disarmed: the node starts seeing inputs and settles to landed."""
        return self._add(Phase(name, duration, True, {"armed": 0, "takeoff_state": TAKEOFF["disarmed"]},
                               on_ground=True))

    def arm(self, name="arm", duration=1.0):
        """Armed on the ground, motors spooling up: still landed, no take-off yet."""
        return self._add(Phase(name, duration, True, {"takeoff_state": TAKEOFF["spoolup"], "thrust": 0.0},
                               on_ground=True))

    def takeoff(self, name="takeoff", duration=0.5):
        """PX4's ramp-up: thrust rises to climb thrust, the vehicle starts to rise."""
        return self._add(Phase(name, duration, False,
                               {"takeoff_state": TAKEOFF["rampup"], "thrust": (0.0, THR_CLIMB),
                                "vz_setpoint": -1.5, "az": (-GRAVITY, -GRAVITY - 1.5)}, vz=(0.0, -0.5)))

    def climb(self, to_m, speed=1.5, name="climb"):
        d = max(0.0, to_m - self.h)
        return self._add(Phase(name, d / speed, False,
                               {"thrust": THR_CLIMB, "vz_setpoint": -speed}, vz=(-speed, -speed)))

    def hover(self, duration, name="hover", timed=False, silent=()):
        # The hover-thrust estimate has converged by now: from here on the 0.6 factor of
        # the ground-contact thrust limit applies (spec/vehicles/mc.yaml hte_in_use).
        return self._add(Phase(name, duration, timed,
                               {"thrust": THR_HOVER, "hte_valid": 1},
                               silent=frozenset(silent)))

    def descend(self, to_m, speed, name, thrust=THR_DESCENT, range_ok=True):
        d = max(0.0, self.h - to_m)
        return self._add(Phase(name, d / speed, False,
                               {"thrust": thrust, "vz_setpoint": speed},
                               vz=(speed, speed), range_ok=range_ok))

    def ground(self, duration, name="touchdown", range_ok=True):
        """Touched down, still armed: the vehicle stops at once, the land mode keeps
        commanding its descent and the controller's thrust is at idle. Every
        ground-contact condition holds from the first tick of this phase."""
        return self._add(Phase(name, duration, True, {"thrust": THR_IDLE, "vz_setpoint": 0.5},
                               range_ok=range_ok, on_ground=True))

    def phase(self, name, duration, values, timed=False, vz=(0.0, 0.0), on_ground=False):
        """Any other phase: the fixed-wing and VTOL flights are built from these."""
        return self._add(Phase(name, duration, timed, dict(values), vz=vz, on_ground=on_ground))

    def disarmed(self, duration=1.0, name="disarmed"):
        """The flight controller disarms (after landd's disarm frame, or the pilot does)."""
        return self._add(Phase(name, duration, True,
                               {"armed": 0, "takeoff_state": TAKEOFF["disarmed"], "thrust": 0.0,
                                "vz_setpoint": 0.0}, on_ground=True))


@dataclass
class Scenario:
    name: str
    description: str
    make: Callable[[float], Profile]  # speed -> profile
    node_params: Tuple[str, ...] = ()  # landd --param NAME=VALUE the scenario is meant for
    disarm_after: Optional[str] = "touchdown"  # ground phase after whose landing one disarm comes
    dwell_factor: float = 1.0  # x3 while a fitted range finder has no reading
    bad_frames: bool = False
    vehicle: str = "mc"  # landd --vehicle


def _air(p: Profile, hover_s: float = 3.0) -> Profile:
    """Take-off, climb to 5 m and hover."""
    p.takeoff().climb(5.0).hover(hover_s)
    return p


def _land(p: Profile, ground_s: float, range_ok: bool = True) -> Profile:
    """PX4's land mode: 1 m/s down to 1.5 m, then 0.5 m/s to the ground; armed on the
    ground for ground_s, then disarmed."""
    return (p.descend(1.5, 1.0, "descent").descend(0.0, 0.5, "final_descent", THR_FINAL, range_ok)
            .ground(ground_s, range_ok=range_ok).disarmed())


def _pad_for_settle(speed: float) -> float:
    """Pad time such that the node has SETTLE_S + margin of inputs before it lands after
    _air + _land: at speed 1 the flight itself is long enough, faster it waits on the pad."""
    arm_s, landing_s = 1.0, 1.0
    air_s = (0.5 + (5.0 - 0.125) / 1.5 + 3.0 + 3.5 / 1.0 + 1.5 / 0.5) / speed  # _air + _land's descents
    return max(1.0, SETTLE_S + SETTLE_MARGIN_S - arm_s - air_s - landing_s)


def _normal(speed: float, ground_s: float = 5.0) -> Profile:
    p = Profile().pad(duration=_pad_for_settle(speed)).arm()
    return _land(_air(p), ground_s)


def _bounce(speed: float) -> Profile:
    p = _air(Profile().pad(duration=_pad_for_settle(speed)).arm())
    p.descend(1.5, 1.0, "descent").descend(0.0, 0.5, "final_descent", THR_FINAL)
    # 2 s on the ground: landed (~1 s) but the disarm (~3 s) not yet due.
    p.ground(2.0, "touchdown")
    p.climb(2.0, 1.0, name="bounce").hover(1.0, "hover2")
    p.descend(0.0, 0.5, "descent2", THR_FINAL).ground(5.0, "touchdown2").disarmed()
    return p


def _hover_hold(speed: float, silent_s: float = 0.0) -> Profile:
    """A 7 s real-time hover ("hold") in which tests act: restart the node, take the link
    down, or (silent_s > 0) stop local_velocity. After an interruption the node needs
    SETTLE_S of inputs again before a landing counts as one after a take-off; the hold
    plus the descent give it that."""
    p = Profile().pad().arm().takeoff().climb(5.0).hover(1.0)
    if silent_s > 0:
        # 5 s of hover after the dropout: with the timed descent the node gets
        # SETTLE_S + 2.5 s of fresh inputs before it lands.
        p.hover(0.5, "hold", timed=True)
        p.hover(silent_s, "velocity_loss", timed=True, silent={"local_velocity"})
        p.hover(5.0, "velocity_back", timed=True)
    else:
        p.hover(7.0, "hold", timed=True)
    # The descent is timed here: after an interruption in the hold it is what gives the
    # node its SETTLE_S of fresh inputs before the landing.
    return _land_timed(p)


def _land_timed(p: Profile) -> Profile:
    p.descend(1.5, 1.0, "descent").descend(0.0, 0.5, "final_descent", THR_FINAL)
    for ph in p.phases[-2:]:
        ph.timed = True
    return p.ground(5.0).disarmed()


def _range_out(speed: float) -> Profile:
    p = _air(Profile().pad(duration=_pad_for_settle(speed)).arm())
    # The range finder reads from the pad to the hover and loses its reading in the final
    # descent (out of range: too close, or an obstructed beam) for the rest of the flight.
    # 8 s on the ground: landing ~3 s (x3 dwell), disarm 2 s later, and a margin.
    return _land(p, 8.0, range_ok=False)


# Fixed wing and VTOL. Speeds are what a small fixed wing flies: take-off and approach
# at 12-15 m/s, cruise at 18 m/s; the LNDFW_* limits are 6 m/s airspeed, 5 m/s ground
# speed, 1 m/s vertical. "ax" is the forward specific force (body x, m/s^2).
FW = {"vehicle_type": 2, "airspeed_valid": 1, "climb_rate_control": 0, "thrust": 0.0}


def _fw_climb_cruise_approach(p: Profile) -> Profile:
    p.phase("climb", 6.0, {"vx": 15.0, "airspeed": 16.0, "thrust": 0.8}, vz=(-3.0, -3.0))
    p.phase("cruise", 4.0, {"vx": 18.0, "airspeed": 18.0, "thrust": 0.5})
    return p.phase("approach", 5.0, {"vx": (16.0, 12.0), "airspeed": (16.0, 12.0), "thrust": 0.2,
                                     "ax": -0.8}, vz=(3.0, 2.0))


def _fw_landing(speed: float) -> Profile:
    """Runway take-off and landing. The roll-out decelerates at 2 m/s^2 from 12 m/s: the
    airspeed passes 6 m/s after 3 s and the ground speed 5 m/s after 3.5 s; landed may
    come only LNDFW_TRIG_TIME after both (and the filters) are below their limits."""
    p = Profile(base=FW).pad(duration=2.0).arm()
    p.phase("takeoff", 4.0, {"takeoff_state": TAKEOFF["flight"], "vx": (0.0, 15.0), "airspeed": (0.0, 15.0),
                             "ax": 3.75, "thrust": 1.0}, on_ground=True)
    _fw_climb_cruise_approach(p)
    p.phase("rollout", 6.0, {"vx": (12.0, 0.0), "airspeed": (12.0, 0.0), "ax": -2.0}, timed=True, on_ground=True)
    p.phase("stopped", 5.0, {}, timed=True, on_ground=True)
    return p.disarmed()


def _fw_hand_launch(speed: float) -> Profile:
    """Armed in the thrower's hand, a run-up faster than every LNDFW limit, the throw
    (40 m/s^2 forward for 0.2 s, over FW_LAUN_AC_THLD for more than FW_LAUN_AC_T),
    flight, and a belly landing."""
    p = Profile(base=FW).pad(duration=2.0).arm()
    p.phase("runup", 3.0, {"takeoff_state": TAKEOFF["flight"], "vx": 6.5, "airspeed": 7.5, "ax": 1.0,
                           "wx": 0.3, "wy": -0.2}, timed=True)
    p.phase("throw", 0.2, {"takeoff_state": TAKEOFF["flight"], "vx": (6.5, 14.0), "airspeed": (7.5, 15.0),
                           "ax": 40.0, "thrust": 1.0}, timed=True)
    _fw_climb_cruise_approach(p)
    p.phase("belly_landing", 2.0, {"vx": (10.0, 0.0), "airspeed": (10.0, 0.0), "ax": -5.0}, timed=True,
            on_ground=True)
    p.phase("stopped", 5.0, {}, timed=True, on_ground=True)
    return p.disarmed()


def _vtol_back_transition(speed: float) -> Profile:
    """Vertical take-off, front transition, fixed-wing cruise with the lift rotors idle,
    back transition, hover, vertical landing; a gust on the ground (airspeed above
    LNDFW_AIRSPD_MAX) holds the landing off until the air is calm."""
    p = Profile().pad(duration=2.0).arm().takeoff().climb(10.0, 2.0).hover(1.0)
    p.phase("front_transition", 3.0, {"thrust": 0.5, "in_transition": 1, "vx": (0.0, 18.0),
                                      "airspeed": (0.0, 18.0), "airspeed_valid": 1, "ax": 6.0})
    # Fixed-wing mode: the multicopter's collective thrust is idle and nothing moves
    # vertically - only the mode keeps the detector from calling it a landing.
    p.phase("fw_cruise", 5.0, {"vehicle_type": 2, "thrust": 0.0, "climb_rate_control": 0, "vx": 18.0,
                               "airspeed": 18.0, "airspeed_valid": 1})
    p.phase("back_transition", 3.0, {"in_transition": 1, "thrust": 0.5, "vx": (18.0, 0.0),
                                     "airspeed": (18.0, 1.0), "airspeed_valid": 1, "ax": -6.0})
    p.phase("hover2", 2.0, {"thrust": THR_HOVER, "airspeed": 1.0, "airspeed_valid": 1})
    p.descend(1.5, 2.0, "descent").descend(0.0, 0.5, "final_descent", THR_FINAL)
    for ph in p.phases[-2:]:
        ph.values.update({"airspeed": 1.0, "airspeed_valid": 1})
    p.phase("gust", 2.0, {"thrust": THR_IDLE, "vz_setpoint": 0.5, "airspeed": 9.0, "airspeed_valid": 1},
            timed=True, on_ground=True)
    p.phase("touchdown", 5.0, {"thrust": THR_IDLE, "vz_setpoint": 0.5, "airspeed": 1.0, "airspeed_valid": 1},
            timed=True, on_ground=True)
    return p.disarmed()


SCENARIOS: Dict[str, Scenario] = {}


def _register(s: Scenario) -> None:
    SCENARIOS[s.name] = s


_register(Scenario("normal", "take-off, climb to 5 m, hover 3 s, descend at 1 then 0.5 m/s, touch down, "
                   "5 s armed on the ground (landed ~1 s, disarm ~3 s after touchdown), disarmed", _normal))
_register(Scenario("no_auto_disarm", "the normal flight, for a node started with COM_DISARM_LAND=-1: "
                   "it lands but never disarms", _normal, node_params=("COM_DISARM_LAND=-1",), disarm_after=None))
_register(Scenario("bounce", "touchdown, landed, then climbs to 2 m before the disarm is due, lands again; "
                   "the disarm comes only after the second landing's full time", _bounce,
                   disarm_after="touchdown2"))
_register(Scenario("sensor_loss", "local_velocity stops for 2.5 s in a hover (over its 1 s timeout): "
                   "no landing and no disarm in the air; the flight then lands normally",
                   lambda sp: _hover_hold(sp, silent_s=2.5)))
_register(Scenario("range_out", "range finder fitted but without a reading from the final descent on: "
                   "every stage dwell is x3, landed ~3 s after touchdown", _range_out, dwell_factor=3.0))
_register(Scenario("bad_frames", "the normal flight with bad frames mixed in (wrong DLC, unknown IDs, RTR, "
                   "out-of-range values) at 10 Hz: they must change nothing", _normal, bad_frames=True))
_register(Scenario("hover_hold", "the normal flight with a 7 s real-time hover ('hold') for tests that "
                   "restart the node or take the link down in the air", _hover_hold))
_register(Scenario("fw_landing", "fixed wing: runway take-off, climb, cruise, approach, touchdown at 12 m/s "
                   "and a 6 s roll-out; landed LNDFW_TRIG_TIME after the filtered speeds are below "
                   "their limits, then the disarm", _fw_landing, disarm_after="rollout", vehicle="fw"))
_register(Scenario("fw_hand_launch", "fixed wing with launch detection: a run-up faster than the landed "
                   "limits keeps landed, the throw ends it; belly landing and disarm", _fw_hand_launch,
                   node_params=("FW_LAUN_DETCN_ON=1",), disarm_after="belly_landing", vehicle="fw"))
_register(Scenario("vtol_back_transition", "VTOL: vertical take-off, front transition, fixed-wing cruise, "
                   "back transition, hover, vertical landing held off by a gust", _vtol_back_transition,
                   disarm_after="gust", vehicle="vtol"))
_register(Scenario("ground_hold", "the normal flight with 7 s armed on the ground, for a node restarted "
                   "there", lambda sp: _normal(sp, ground_s=7.0)))


# --------------------------------------------------------------------------------------
# Schedules


@dataclass
class Tick:
    t: float  # wall s from the start of playback
    frames: List[Frame]
    events: List[str]  # phase names starting here


@dataclass
class Schedule:
    scenario: Scenario
    speed: float
    ticks: List[Tick]
    events: Dict[str, float]  # phase name -> wall s of its first tick
    phase_ends: Dict[str, float]
    counts: Dict[str, int]  # frames by kind
    nominal: Dict[str, float]  # what the spec says: stage dwell, landing time, disarm delay
    duration: float

    @property
    def node_params(self) -> Tuple[str, ...]:
        return self.scenario.node_params


class _BadFrames:
    """Bad frames of four kinds, one every 100 ms, each kind in turn, each kind cycling
    through its targets. The node drops a bad frame whole (runtime/node/node.h), so none
    may change a state; they are counted in node_status."""

    UNKNOWN_IDS = ((0x106, False), (0x0FF, False), (0x7FF, False), (0x123, False),
                   (0x100, True), (0x105, True))  # the last two: an input's number as a 29-bit ID
    # One out-of-range value per frame (so per-frame and per-signal counting agree), in
    # signals the detector uses; an enum's range is its members (takeoff_state).
    RANGE = (("local_velocity", "vx"), ("distance", "dist_bottom"), ("angular_rate", "wx"),
             ("acceleration", "az"), ("thrust_status", "thrust"), ("vehicle_status", "vz_setpoint"),
             ("vehicle_status", "takeoff_state"), ("local_velocity", "z_deriv"))
    DLC = (("local_velocity", -1), ("distance", +1), ("angular_rate", -1), ("acceleration", +2),
           ("thrust_status", None), ("vehicle_status", -1))  # None: an empty frame
    RTR = ("local_velocity", "distance", "angular_rate", "acceleration", "thrust_status", "vehicle_status")
    KINDS = ("dlc", "rtr", "unknown", "range")

    def __init__(self, codec: Codec):
        self.c = codec
        self.n = 0
        self.idx = {k: 0 for k in self.KINDS}
        known = {(m.frame_id, m.is_extended_frame) for m in codec.db.messages}
        self.unknown = tuple(i for i in self.UNKNOWN_IDS if i not in known)
        # Raw values from the DBC, not written here: halfway between the largest legal raw
        # value and the top of the field, so a scale change in spec/frames.yaml cannot turn
        # a bad frame into a good one. A field with no room above its maximum is skipped.
        self.range = []
        for frame, sig in self.RANGE:
            s = codec.msg[frame].get_signal_by_name(sig)
            top = (1 << (s.length - 1)) - 1 if s.is_signed else (1 << s.length) - 1
            legal = int(math.floor(s.conversion.numeric_scaled_to_raw(s.maximum)))
            raw = (legal + top + 1) // 2
            if raw > legal and raw != codec.spec.signals[frame][sig].invalid_raw and s.conversion.raw_to_scaled(raw) > s.maximum:
                self.range.append((frame, sig, raw))
        assert self.range and self.unknown, "no out-of-range value or unknown ID left to send"

    def _next(self, kind, seq):
        item = seq[self.idx[kind] % len(seq)]
        self.idx[kind] += 1
        return item

    def make(self, values: Dict[str, float]) -> Frame:
        kind = self.KINDS[self.n % len(self.KINDS)]
        self.n += 1
        c = self.c
        if kind == "dlc":
            name, delta = self._next(kind, self.DLC)
            good = c.encode(name, values)
            n = 0 if delta is None else len(good) + delta
            data = (good + bytes(8))[:n]
            return Frame(c.frame_id(name), data, kind="dlc", name=name)
        if kind == "rtr":
            name = self._next(kind, self.RTR)
            return Frame(c.frame_id(name), b"", rtr=True, dlc=c.dlc(name), kind="rtr", name=name)
        if kind == "unknown":
            fid, ext = self._next(kind, self.unknown)
            return Frame(fid, bytes([0xA5] * 8), extended=ext, kind="unknown")
        name, sig, bad = self._next(kind, self.range)
        raw = c.to_raw(name, values)
        raw[sig] = bad
        return Frame(c.frame_id(name), c.encode_raw(name, raw), kind="range", name=name)


def _value(v, tau, dur):
    if isinstance(v, tuple):
        a, b = v
        return a + (b - a) * (tau / dur if dur > 0 else 1.0)
    return float(v)


def build(name: str = "normal", speed: float = 1.0, codec: Optional[Codec] = None,
          min_period: float = 0.0) -> Schedule:
    """Samples scenario `name` into ticks of encoded frames.

    min_period (s, a multiple of TICK_S; 0: none) slows every input whose DBC period is
    shorter down to it, for a link that cannot carry the full rates (the firmware's SLCAN
    UART in QEMU: tests/firmware/test_live.py). The node steps on each local_velocity, so
    its decisions come up to one such period later. The default sends exactly the frames
    of gen/landd.dbc's periods."""
    if name not in SCENARIOS:
        raise KeyError(f"unknown scenario {name!r} (known: {', '.join(SCENARIOS)})")
    if not speed > 0:
        raise ValueError("speed must be > 0")
    floor_ticks = int(round(min_period / TICK_S))
    if min_period < 0 or abs(floor_ticks * TICK_S - min_period) > 1e-9:
        raise ValueError(f"min_period must be a non-negative multiple of {TICK_S} s")
    codec = codec or Codec()
    sc = SCENARIOS[name]
    prof = sc.make(speed)
    bad = _BadFrames(codec) if sc.bad_frames else None
    ticks: List[Tick] = []
    events: Dict[str, float] = {}
    ends: Dict[str, float] = {}
    counts = {"good": 0, "dlc": 0, "rtr": 0, "unknown": 0, "range": 0}
    period_ticks = {n: max(1, floor_ticks, int(round(codec.period(n) / TICK_S))) for n in SEND_ORDER}
    last_sent: Dict[str, int] = {}
    last_payload: Dict[str, bytes] = {}
    k = 0  # global tick index
    h = 0.0
    fitted = 1 if prof.rangefinder != "none" else 0
    for ph in prof.phases:
        rate = 1.0 if ph.timed else speed
        n = max(1, int(round(ph.duration / rate / TICK_S)))
        events[ph.name] = k * TICK_S
        dt = ph.duration / n  # profile s per tick
        v0, v1 = ph.vz
        for i in range(n):
            tau = i * dt
            vals = dict(BASE)
            vals.update(prof.base)
            for s, v in ph.values.items():
                vals[s] = _value(v, tau, ph.duration)
            vz = v0 + (v1 - v0) * (tau / ph.duration if ph.duration > 0 else 0.0)
            vals["vz"] = vz
            vals["z_deriv"] = vz
            h = 0.0 if ph.on_ground else max(0.0, h - vz * dt)
            reading = h + SENSOR_HEIGHT_M
            have = fitted and ph.range_ok and reading <= RANGE_MAX_M
            vals["dist_sensor_fitted"] = fitted
            vals["dist_bottom_valid"] = 1 if have else 0
            vals["dist_bottom"] = round(reading, 2) if have else math.nan
            frames: List[Frame] = []
            if bad is not None and k % 10 == 5:
                f = bad.make(vals)
                frames.append(f)
                counts[f.kind] += 1
            for fr in SEND_ORDER:
                if fr in ph.silent:
                    continue
                payload = codec.encode(fr, vals)
                due = (fr not in last_sent) or (k - last_sent[fr] >= period_ticks[fr])
                if not due and fr in ON_CHANGE and payload != last_payload.get(fr):
                    due = True
                if due:
                    frames.append(Frame(codec.frame_id(fr), payload, name=fr))
                    counts["good"] += 1
                    last_sent[fr] = k
                    last_payload[fr] = payload
            ticks.append(Tick(k * TICK_S, frames, [ph.name] if i == 0 else []))
            k += 1
        ends[ph.name] = k * TICK_S
    stage = codec.spec.defaults["LNDMC_TRIG_TIME"] / 3.0 * sc.dwell_factor
    disarm = codec.spec.defaults["COM_DISARM_LAND"]
    for p in sc.node_params:
        pname, _, pval = p.partition("=")
        if pname == "COM_DISARM_LAND":
            disarm = float(pval)
    nominal = {"stage": stage, "landed": 3 * stage, "disarm": disarm}
    protect(ticks, codec)
    return Schedule(sc, speed, ticks, events, ends, counts, nominal, k * TICK_S)


def protect(ticks: List[Tick], codec: Codec) -> None:
    """Writes the E2E counter and CRC into every frame the spec protects, as its sender
    would: one counter per frame, counting every frame of the right length sent."""
    counters: Dict[str, int] = {}
    for tk in ticks:
        for f in tk.frames:
            cfg = codec.e2e.get(f.name)
            if cfg is None or f.rtr or len(f.data) != cfg.length:
                continue
            c = counters.get(f.name, 0)
            f.data = cfg.protect(f.data, c)
            counters[f.name] = c + 1


# --------------------------------------------------------------------------------------
# Playing and logging


@dataclass
class PlayResult:
    t0: float  # time.time() of tick 0
    events: Dict[str, float]  # phase -> time.time() just before its first tick went out
    events_after: Dict[str, float] = field(default_factory=dict)  # ... and just after
    sent: Dict[str, int] = field(default_factory=dict)  # frames sent, by kind
    send_errors: int = 0
    max_lag: float = 0.0  # worst lateness of a tick against the schedule (s)
    end: float = 0.0


def play(sched: Schedule, bus, on_event: Optional[Callable[[str, float], None]] = None,
         stop: Optional[Callable[[], bool]] = None) -> PlayResult:
    """Sends the schedule on a python-can bus in real time.

    Each phase start is stamped just before and just after its first tick went out, so
    the node saw that tick between the two: a duration measured from the first stamp is
    never too short, one measured from the second never too long, however the player
    was scheduled. A failing send (the link is down, a full queue) is counted and
    playback goes on, as a flight controller's would.

    On a SocketCAN bus the frames are packed once, before the clock starts, with
    python-can's own build_can_frame, and written to the bus's socket: under QEMU without
    KVM, Bus.send() costs about 1 ms of CPU a frame, and at 460 frames/s that starves the
    node under test. Other python-can buses get Bus.send()."""
    import can

    raw_sock = getattr(bus, "socket", None)
    if raw_sock is not None:
        from can.interfaces.socketcan.socketcan import build_can_frame
    prepared = []
    for tk in sched.ticks:
        out = []
        for f in tk.frames:
            if f.rtr:
                m = can.Message(arbitration_id=f.id, is_extended_id=f.extended, is_remote_frame=True, dlc=f.dlc)
            else:
                m = can.Message(arbitration_id=f.id, is_extended_id=f.extended, data=f.data)
            out.append((build_can_frame(m) if raw_sock is not None else m, f.kind))
        prepared.append((tk.t, out, tk.events))
    res = PlayResult(t0=0.0, events={})
    sent = {"good": 0, "dlc": 0, "rtr": 0, "unknown": 0, "range": 0}
    start_mono = time.monotonic() + 0.02
    res.t0 = time.time() + (start_mono - time.monotonic())
    for t, out, evs in prepared:
        if stop is not None and stop():
            break
        delay = start_mono + t - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            res.max_lag = max(res.max_lag, -delay)
        before = time.time()
        for item, kind in out:
            for attempt in range(3):
                try:
                    if raw_sock is not None:
                        raw_sock.send(item)
                    else:
                        bus.send(item)
                    sent[kind] += 1
                    break
                except (OSError, can.CanError) as err:
                    code = getattr(err, "errno", None) or getattr(err, "error_code", None)
                    # ENOBUFS: the queue is full, retry soon. ENETDOWN (link down) and the
                    # rest: drop the frame; the next tick's frames try again.
                    if attempt == 2 or code != errno.ENOBUFS:
                        res.send_errors += 1
                        break
                    time.sleep(0.001)
        if evs:
            after = time.time()
            for e in evs:
                res.events[e] = before
                res.events_after[e] = after
                if on_event is not None:
                    on_event(e, before)
    res.end = time.time()
    res.sent = sent
    return res


def format_log_line(t: float, iface: str, f: Frame) -> str:
    """One frame in candump -l (log file) format, which canplayer -I reads back."""
    return candump.format_line(int(round(t * 1e6)), iface, f.id, f.data, f.extended, f.rtr, f.dlc)


def log_frames(sched: Schedule, iface: str = "vcan0", start: float = 0.0):
    """The schedule's frames with the times write_log gives them (for candump.write_file's
    other formats)."""
    import dataclasses
    for tk in sched.ticks:
        for j, f in enumerate(tk.frames):
            yield dataclasses.replace(f, t_us=int(round((start + tk.t + j * 1e-6) * 1e6)), iface=iface)


def write_log(sched: Schedule, out, iface: str = "vcan0", start: float = 0.0) -> int:
    """Writes the schedule as a candump -l log; frames of one tick share a timestamp
    plus 1 µs each (candump's own logs are strictly increasing too). Returns frames written."""
    n = 0
    for tk in sched.ticks:
        for j, f in enumerate(tk.frames):
            out.write(format_log_line(start + tk.t + j * 1e-6, iface, f) + "\n")
            n += 1
    return n
