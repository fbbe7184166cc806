"""Which detector semantics (a spec vehicle: a profile) and which input mapping a log needs.

The semantics of each PX4 release live in spec/vehicles/ (mc.yaml is PX4 1.14+, older
releases are vehicle files that `extends: mc` and replace what differs); this table only
says which one a log's PX4 version needs, and how that release fed and stepped its
detector (cadence), which is not the detector's business but the replay's.
"""
from dataclasses import dataclass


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
    exclusive_states: bool = False   # PX4 <= 1.10 published exactly one of its states
    # Where that release's detector read its vertical-velocity setpoint and its thrust: the
    # topics in order of preference (a log may lack the first).
    setpoint_topics: tuple = ("trajectory_setpoint", "vehicle_local_position_setpoint")
    thrust_from_actuator_controls: bool = False   # actuator_controls_0[3] (PX4 <= 1.13)
    note: str = ""


PROFILES = (
    Profile("px4-1.14+", "mc", (1, 14, 0), (99, 0, 0), cadence="lpos",
            note="PX4 1.14 and later: the spec's own multicopter semantics"),
    Profile("px4-1.12..1.13", "mc_px4v1_12", (1, 12, 0), (1, 14, 0), cadence="lpos",
            thrust_from_actuator_controls=True,
            note="PX4 1.12 and 1.13: 2 s land phase after maybe landed, |vz| limit from MPC_LAND_SPEED"),
    Profile("px4-1.11", "mc_px4v1_11", (1, 11, 0), (1, 12, 0), cadence="lpos",
            setpoint_topics=("vehicle_local_position_setpoint", "trajectory_setpoint"),
            thrust_from_actuator_controls=True,
            note="PX4 1.11: as 1.12 with fixed stage times, no range sensor, the position setpoint"),
    Profile("px4-1.8..1.9", "mc_px4v1_9", (1, 8, 0), (1, 10, 0), cadence="fixed", fixed_hz=50.0,
            setpoint_max_age=0.5, exclusive_states=True,
            setpoint_topics=("vehicle_local_position_setpoint", "trajectory_setpoint"),
            thrust_from_actuator_controls=True,
            note="PX4 1.8 and 1.9: 50 Hz timer, fixed stage times, exclusive states"),
)

BY_NAME = {p.name: p for p in PROFILES}
BY_VEHICLE = {p.vehicle: p for p in PROFILES}


def choose(version):
    """The profile for a PX4 version; (profile, warning or None)."""
    if version is None:
        return PROFILES[0], "PX4 version unknown: using the 1.14+ profile"
    key = (version.major, version.minor, version.patch)
    for p in PROFILES:
        if p.since <= key < p.until:
            return p, None
    # No profile of its own (1.10, older than 1.8): the nearest in architecture, said loudly.
    # Up to 1.10 PX4 ran its detector on a 50 Hz timer and published exclusive states (the
    # 1.8..1.9 profile's world).
    best = BY_VEHICLE["mc_px4v1_9"] if key < (1, 11, 0) else BY_VEHICLE["mc"]
    return best, f"no profile for PX4 {version}: using the nearest ({best.name}, vehicle {best.vehicle})"


def lookup(name_or_vehicle):
    p = BY_NAME.get(name_or_vehicle) or BY_VEHICLE.get(name_or_vehicle)
    if p is None:
        raise KeyError(f"unknown profile {name_or_vehicle!r} (known: "
                       f"{', '.join(sorted(set(BY_NAME) | set(BY_VEHICLE)))})")
    return p
