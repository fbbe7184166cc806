"""Which detector semantics (a spec vehicle: a profile) and which input mapping a log needs.

The semantics of each PX4 release live in spec/vehicles/ (mc.yaml is PX4 1.14+, older
releases are vehicle files that `extends: mc` and replace what differs); this table only
says which one a log's PX4 version needs, and how that release fed and stepped its
detector (cadence), which is not the detector's business but the replay's.
"""
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Profile:
    name: str              # short label for reports
    vehicle: str           # spec vehicle (spec/vehicles/<vehicle>.yaml)
    since: tuple           # first PX4 version (major, minor, patch) it covers
    until: tuple           # first version it no longer covers
    cadence: str           # "lpos": PX4 steps on every local-position publication; "fixed": own timer
    fixed_hz: float = 50.0
    # The land detector's view of the vertical-velocity setpoint: PX4 <= 1.10 reads
    # vehicle_local_position_setpoint and ignores it when older than this (s); later
    # releases read trajectory_setpoint and keep the last one.
    setpoint_max_age: float = 0.0
    exclusive_states: bool = False   # PX4 <= 1.9 published exactly one of its states
    # Where that release's detector read its vertical-velocity setpoint and its thrust: the
    # topics in order of preference (a log may lack the first).
    setpoint_topics: tuple = ("trajectory_setpoint", "vehicle_local_position_setpoint")
    # PX4 1.11's detector also took a setpoint's downward acceleration of at least this
    # (m/s^2) as a commanded descent (0: not read). Its position controller commands exactly
    # that (100, with vz NaN) from ground contact on in a landing, to bring the thrust to idle:
    # without it the descent ends at touchdown and ground contact is lost while settling.
    descent_acceleration_sp: float = 0.0
    thrust_from_actuator_controls: bool = False   # actuator_controls_0[3] (PX4 <= 1.13)
    # The fixed-wing detector integrates short horizontal-acceleration impulses (a hand launch's
    # push lasts ~0.1 s): take the specific force from the faster-logged of vehicle_acceleration
    # and sensor_combined (the same IMU; the latter without the bias correction).
    fastest_acceleration: bool = False
    # Whether the detector heeded vehicle_local_position's v_xy_valid / v_z_valid. PX4's
    # fixed-wing detector before 1.15 filtered vx, vy, vz whenever they were finite (a dead-
    # reckoned velocity without GPS included); the converter then sends the flags as
    # "finite", which is what that detector used. 1.15 resets its filters on the flags.
    velocity_flags: bool = True
    note: str = ""


PROFILES = (
    Profile("px4-1.14+", "mc", (1, 14, 0), (99, 0, 0), cadence="lpos",
            note="PX4 1.14 and later: the spec's own multicopter semantics"),
    Profile("px4-1.12..1.13", "mc_px4v1_12", (1, 12, 0), (1, 14, 0), cadence="lpos",
            thrust_from_actuator_controls=True,
            note="PX4 1.12 and 1.13: 2 s land phase after maybe landed, |vz| limit from MPC_LAND_SPEED"),
    Profile("px4-1.11", "mc_px4v1_11", (1, 11, 0), (1, 12, 0), cadence="lpos",
            setpoint_topics=("vehicle_local_position_setpoint", "trajectory_setpoint"),
            thrust_from_actuator_controls=True, descent_acceleration_sp=100.0,
            note="PX4 1.11: as 1.12 with fixed stage times, no range sensor, the position setpoint"),
    Profile("px4-1.10", "mc_px4v1_10", (1, 10, 0), (1, 11, 0), cadence="fixed", fixed_hz=50.0,
            setpoint_max_age=1.0,
            setpoint_topics=("vehicle_local_position_setpoint", "trajectory_setpoint"),
            thrust_from_actuator_controls=True,
            note="PX4 1.10: as 1.9 with |vz| for vertical movement and every flag published"),
    Profile("px4-1.8..1.9", "mc_px4v1_9", (1, 8, 0), (1, 10, 0), cadence="fixed", fixed_hz=50.0,
            setpoint_max_age=0.5, exclusive_states=True,
            setpoint_topics=("vehicle_local_position_setpoint", "trajectory_setpoint"),
            thrust_from_actuator_controls=True,
            note="PX4 1.8 and 1.9: 50 Hz timer, fixed stage times, exclusive states"),
)

BY_NAME = {p.name: p for p in PROFILES}
BY_VEHICLE = {p.vehicle: p for p in PROFILES}


def choose(version, kind="mc"):
    """The profile for a PX4 version and vehicle kind ("mc", "fw", "vtol": vehicle_kind());
    (profile, warning or None)."""
    base, warn = _by_version(version)
    if kind == "mc":
        return base, warn
    p, kwarn = for_kind(base, kind, version)
    return p, "; ".join(w for w in (warn, kwarn) if w) or None


def _by_version(version):
    if version is None:
        return PROFILES[0], "PX4 version unknown: using the 1.14+ profile"
    key = (version.major, version.minor, version.patch)
    for p in PROFILES:
        if p.since <= key < p.until:
            return p, None
    # No profile of its own (older than 1.8): the nearest in architecture, said loudly. Up to
    # 1.9 PX4 ran its detector on a 50 Hz timer and published exclusive states (the 1.8..1.9
    # profile's world).
    best = BY_VEHICLE["mc_px4v1_9"] if key < (1, 11, 0) else BY_VEHICLE["mc"]
    return best, f"no profile for PX4 {version}: using the nearest ({best.name}, vehicle {best.vehicle})"


# PX4's land_detector module picks its detector from the vehicle at start: a VTOL
# (vehicle_status.is_vtol) gets VtolLandDetector, a fixed wing FixedwingLandDetector, else the
# multicopter one. The version's profile still says how that release stepped its detector
# (cadence) and fed it (thrust and setpoint topics, which VTOL's multicopter half reads).
# fw.yaml is the fixed-wing detector of 1.11-1.15 (filters, 2 s; the converter feeds the
# velocity flags as pre-1.15 read them). PX4's VTOL detector is its multicopter detector plus
# the VTOL rules: vtol.yaml on 1.14+ (mc), vtol_px4v1_11.yaml on 1.11 (mc_px4v1_11); other
# releases get vtol, said loudly.
KINDS = ("fw", "vtol")
VTOL_BY_BASE = {"mc": "vtol", "mc_px4v1_11": "vtol_px4v1_11"}


def for_kind(base, kind, version=None):
    """The profile of a fixed wing or VTOL on the release `base` covers; (profile, warning or None)."""
    if kind not in KINDS:
        raise ValueError(f"unknown vehicle kind {kind!r} (mc, fw, vtol)")
    warn = None
    if kind == "fw":
        vehicle = "fw"
    else:
        vehicle = VTOL_BY_BASE.get(base.vehicle, "vtol")
        if base.vehicle not in VTOL_BY_BASE:
            warn = (f"no VTOL vehicle for the rules of {base.vehicle}: using vtol (the 1.14+ multicopter "
                    f"rules in hover)")
    exclusive = base.exclusive_states and kind == "vtol"   # fw publishes landed only either way
    old_fw = kind == "fw" and version is not None and not version.at_least(1, 15)
    return replace(base, name=f"{kind} {base.name}", vehicle=vehicle, exclusive_states=exclusive,
                   fastest_acceleration=kind == "fw", velocity_flags=not old_fw,
                   note=f"{base.note}; {kind}: the spec's {vehicle} vehicle"), warn


# vehicle_status.vehicle_type (1.9+): 1 rotary wing, 2 fixed wing, 3 rover; a VTOL reports
# its current mode there, so is_vtol decides first. Older logs: is_rotary_wing / is_vtol.
VEHICLE_TYPE_FIXED_WING = 2


def vehicle_kind(log):
    """"vtol", "fw" or "mc" from the log's vehicle_status (its first messages: PX4 sets the
    vehicle's kind at boot from the airframe), and the field it was read from."""
    vs = log.topic("vehicle_status")
    if vs is None:
        return "mc", "no vehicle_status: multicopter"
    vtol = vs.field("is_vtol")
    if vtol is not None and len(vtol) and np.any(vtol > 0.5):
        return "vtol", "vehicle_status.is_vtol"
    vt = vs.field("vehicle_type")
    if vt is not None and len(vt):
        # a fixed wing says so from its first message; a VTOL in forward flight was caught above
        if int(vt[0]) == VEHICLE_TYPE_FIXED_WING:
            return "fw", "vehicle_status.vehicle_type == FIXED_WING"
        return "mc", "vehicle_status.vehicle_type"
    rw = vs.field("is_rotary_wing")
    if rw is not None and len(rw) and not np.any(rw > 0.5):
        return "fw", "vehicle_status.is_rotary_wing == 0"
    return "mc", "vehicle_status"


def lookup(name_or_vehicle, version=None):
    """A profile by name or vehicle; "fw" and "vtol" take the version's profile for the rest."""
    if name_or_vehicle in KINDS:
        return for_kind(_by_version(version)[0], name_or_vehicle, version)[0]
    for base, vtol in VTOL_BY_BASE.items():
        if name_or_vehicle == vtol:
            return for_kind(BY_VEHICLE[base], "vtol", version)[0]
    p = BY_NAME.get(name_or_vehicle) or BY_VEHICLE.get(name_or_vehicle)
    if p is None:
        raise KeyError(f"unknown profile {name_or_vehicle!r} (known: "
                       f"{', '.join(sorted(set(BY_NAME) | set(BY_VEHICLE)))})")
    return p
