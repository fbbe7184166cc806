"""ULog -> landd input frames (the whole conversion, used by ulog2can.py and replay-all)."""
import json

import numpy as np
from dataclasses import dataclass, field

from .. import outfile
from . import inputs, params, profiles
from ..frame import Frame
from .frames import Encoders
from .ulog import Log


@dataclass
class Conversion:
    log: Log
    profile: profiles.Profile
    grid: inputs.Grid
    frames: list                      # landtools.frame.Frame, time order
    params: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    sources: dict = field(default_factory=dict)
    skipped: int = 0
    interp: str = ""
    # Input signals the log could not supply for a large part of the flight: "thrust missing
    # for 100 % of the flight (...)"; the replay's table and report show them by the row.
    warnings: list = field(default_factory=list)
    transport: str = "classic"        # classic: landd's frames; dronecan: a stock DroneCAN bus

    def meta(self):
        v = self.log.version
        return {
            "log": self.log.path,
            "px4_version": str(v) if v else None,
            "hardware": self.log.info.get("ver_hw"),
            "sys_uuid": self.log.info.get("sys_uuid"),
            "profile": self.profile.name,
            "vehicle": self.profile.vehicle,
            "exclusive_states": self.profile.exclusive_states,
            "cadence": self.grid.kind,
            "interpolated": self.interp,
            "period_us": round(self.grid.period_us, 3),
            "period_from": self.grid.period_source,
            "period_residual": None if self.grid.residual is None else round(float(self.grid.residual), 4),
            "steps": int(len(self.grid.t)),
            "first_step_us": int(self.grid.start_us),
            "preroll_start_us": int(self.grid.t[0]),
            "last_step_us": int(self.grid.t[-1]),
            "log_start_us": self.log.start_us,
            "log_last_us": self.log.last_us,
            "frames": len(self.frames),
            "frames_skipped": self.skipped,
            "params": self.params,
            "sources": self.sources,
            "notes": self.notes,
            "warnings": self.warnings,
            "transport": self.transport,
        }

    def write_meta(self, path):
        with outfile.replaced(path) as f:
            json.dump(self.meta(), f, indent=1, sort_keys=True)


TRANSPORTS = ("classic", "dronecan")


def convert(path_or_log, profile=None, cadence=None, fixed_hz=None, params_from_log=True, encoders=None,
            iface="vcan0", refresh_us=100_000, preroll_s=2.0, interp=None, transport="classic"):
    """transport classic: landd's own input frames from the log's estimator topics;
    dronecan: the DroneCAN bus a stock vehicle carries, from its sensor topics
    (px4log.dronecan_bus, every message encoded by the dronecan package)."""
    if transport not in TRANSPORTS:
        raise ValueError(f"unknown transport {transport!r} ({', '.join(TRANSPORTS)})")
    log = path_or_log if isinstance(path_or_log, Log) else Log(path_or_log)
    notes = []
    if profile is None:
        kind, why = profiles.vehicle_kind(log)
        profile, warn = profiles.choose(log.version, kind)
        if warn:
            notes.append(warn)
        if kind != "mc":
            notes.append(f"{kind} (from {why}): vehicle {profile.vehicle}")
    elif isinstance(profile, str):
        profile = profiles.lookup(profile, log.version)
    encoders = encoders or Encoders()
    mapping = inputs.map_signals(log, profile, interp)
    notes.extend(mapping.notes)
    grid = inputs.build_grid(log, profile, cadence, fixed_hz, preroll_s)
    notes.extend(grid.notes)
    groups = encoders.group_signals()
    missing = set(groups) - set(inputs.GROUP_ORDER)
    if missing:
        notes.append(f"frames the converter does not know (sent as not available): {', '.join(sorted(missing))}")
    warnings = missing_signals(mapping, grid, groups, encoders.codec.spec) if transport == "classic" else []
    raw = inputs.group_frames(mapping, grid, groups) if transport == "classic" else []
    frames, skipped, value_notes = [], 0, {}
    last = {}  # group -> (data, t_us) last sent
    for fr in raw:
        fc = encoders.frames[fr.group]
        data, n = fc.encode(fr.values)
        for x in n:
            value_notes[x] = value_notes.get(x, 0) + 1
        if data is None:
            skipped += 1
            continue
        prev = last.get(fr.group)
        # A group is sent when its frame changes, and at least every refresh_us (well
        # inside every group's timeout); the trigger group on every step.
        if fr.group != inputs.TRIGGER_GROUP and prev is not None and prev[0] == data and \
                fr.t_us - prev[1] < refresh_us:
            continue
        last[fr.group] = (data, fr.t_us)
        frames.append(Frame(fc.id, data, fr.t_us, iface, name=fr.group))
    for k, c in sorted(value_notes.items()):
        if "not known yet" not in k:
            notes.append(f"{k} x{c}")
    if transport == "dronecan":
        from . import dronecan_bus
        bus = dronecan_bus.build(log, int(grid.t[0]), int(grid.t[-1]), iface=iface, armed=mapping.signals.get("armed"))
        frames, skipped = bus.frames, 0
        notes.extend(bus.notes)
        warnings = [w for w in bus.notes if "lost" in w]
        mapping.signals = {}   # what the classic frames would have carried is not on this bus
        sources = {"transport": "dronecan", **bus.sources,
                   **{f"transfers {k}": v for k, v in sorted(bus.counts.items())}}
    pv = {}
    if params_from_log:
        pv, pn = params.from_log(log, profile, encoders.codec.spec.params)
        notes.extend(pn)
    conv = Conversion(log, profile, grid, frames, pv, notes, mapping.describe(), skipped,
                      interp if interp is not None else inputs.DEFAULT_INTERP, warnings, transport)
    if transport == "dronecan":
        conv.sources = sources
    return conv


# A signal the log leaves without a value for at least this share of the flight is a warning:
# its group is lost for that long, and the agreement figure beside it says why.
MISSING_WARN_SHARE = 0.10


def missing_signals(mapping, grid, groups, spec):
    """Warnings for the input signals without a value (no source in the log, or NaN) for at
    least MISSING_WARN_SHARE of the flight's steps (the pre-roll left out). A signal with a
    validity flag is judged only by whether the log has a source for it at all: NaN is then
    the estimator's own "not valid", not a hole in the log; a validity flag itself is left
    out (the encoder derives it from its signal where the log has none)."""
    t = grid.t[grid.t >= grid.start_us]
    if len(t) == 0:
        return []
    out = []
    for group, names in groups.items():
        facts = spec.signals.get(group, {})
        flags = {f.valid_by for f in facts.values() if f.valid_by}
        for n in names:
            series = mapping.signals.get(n)
            sd = facts.get(n)
            if n in flags or (series is not None and sd is not None and sd.valid_by):
                continue
            share = 1.0 if series is None else float(np.mean(np.isnan(series.at(t))))
            if share >= MISSING_WARN_SHARE:
                src = "no source in the log" if series is None else series.source
                out.append(f"{n} ({group}) missing for {100 * share:.0f} % of the flight ({src})")
    return out
