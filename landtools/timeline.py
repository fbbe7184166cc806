"""A log as time series: what landplot draws. Pure: frames in, arrays out.

States and conditions come from the node's land_state frames, disarms from its disarm
frames, inputs from the input frames (decoded with gen/landd.dbc; "not available" raw
values become NaN, as landd reads them)."""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

from .spec import Spec

# The inputs that drive the multicopter's decisions, by panel.
PANELS = (
    ("speed (m/s)", (("local_velocity", "vz", "vz (down)"), ("vehicle_status", "vz_setpoint", "vz setpoint"),
                     ("local_velocity", "vxy", "horizontal"))),
    ("thrust", (("thrust_status", "thrust", "thrust"), ("thrust_status", "hover_thrust", "hover estimate"))),
    ("distance (m)", (("distance", "dist_bottom", "dist_bottom"),)),
)


@dataclass
class Timeline:
    t0: float
    states: Dict[str, List[Tuple[float, float]]] = field(default_factory=dict)      # name -> [(start, end)]
    conditions: Dict[str, List[Tuple[float, float]]] = field(default_factory=dict)
    armed: List[Tuple[float, float]] = field(default_factory=list)
    disarms: List[float] = field(default_factory=list)
    series: Dict[Tuple[str, str], Tuple[List[float], List[float]]] = field(default_factory=dict)
    end: float = 0.0
    land_state_frames: int = 0


def _intervals(samples: List[Tuple[float, bool]], end: float) -> List[Tuple[float, float]]:
    out, start = [], None
    for t, on in samples:
        if on and start is None:
            start = t
        elif not on and start is not None:
            out.append((start, t))
            start = None
    if start is not None:
        out.append((start, end))
    return out


def build(frames, spec: Spec) -> Timeline:
    """frames: landtools.frame.Frame (or anything with .t in s, .id, .data, .rtr)."""
    frames = [f for f in frames if not f.rtr]
    if not frames:
        raise ValueError("no frames")
    t0 = frames[0].t
    tl = Timeline(t0=t0, end=frames[-1].t - t0)
    names = {spec.frame_ids[n]: n for n in spec.frame_ids}
    msgs = {i: spec.db.get_message_by_frame_id(i) for i in names}
    state_s = {s: [] for s in spec.states}
    cond_s = {c: [] for c in spec.conditions}
    armed_s = []
    wanted = {(fr, sig) for _, lines in PANELS for fr, sig, _ in lines}
    series: Dict[Tuple[str, str], Tuple[List[float], List[float]]] = {k: ([], []) for k in wanted}
    for f in frames:
        name = names.get(f.id)
        if name is None:
            continue
        t = f.t - t0
        try:
            raw = msgs[f.id].decode(bytes(f.data), decode_choices=False, scaling=False)
        except Exception:
            continue            # wrong length: the node drops it too
        phys = msgs[f.id].decode(bytes(f.data), decode_choices=False)

        def value(sig):
            bad = spec.invalid_raw.get((f.id, sig))
            return math.nan if bad is not None and raw[sig] == bad else float(phys[sig])
        if name == "land_state":
            tl.land_state_frames += 1
            for s in spec.states:
                state_s[s].append((t, bool(raw[s])))
            for c in spec.conditions:
                cond_s[c].append((t, bool(raw[c])))
        elif name == "disarm":
            tl.disarms.append(t)
        elif name == "vehicle_status":
            armed_s.append((t, bool(raw["armed"])))
        for fr, sig in wanted:
            if fr != name:
                continue
            xs, ys = series[(fr, sig)]
            xs.append(t)
            ys.append(math.hypot(value("vx"), value("vy")) if sig == "vxy" else value(sig))
    tl.states = {s: _intervals(v, tl.end) for s, v in state_s.items()}
    tl.conditions = {c: _intervals(v, tl.end) for c, v in cond_s.items()}
    tl.armed = _intervals(armed_s, tl.end)
    tl.series = series
    return tl
