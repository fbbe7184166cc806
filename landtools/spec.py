"""The one loader of what the tools know about landd: spec/*.yaml and the generated DBC.

Layout and scaling come from gen/landd.dbc (cantools), the names and orders of states,
conditions and input groups, the parameters, the "not available" raw values, the
validity flags and the E2E layout from spec/ (the source the DBC was generated from; a
DBC can say "not available" only in a comment). Frames are looked up by their CAN ID, the
wire contract; bit positions of the state, condition and lost-group masks follow the
order of spec/landd.yaml and spec/inputs.yaml, as the generator assigns them.

Every tool and test takes these facts from load(); none works them out again."""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional

from . import checkout

LOST_PREFIX = "lost_"   # generator/frames.py: the DBC names lost_groups' bits lost_<group>
WAITS_PREFIX = "waits_"  # ... and disarm_waits' bits waits_<group>
from .e2e import Config as E2EConfig, configs as e2e_configs


@dataclass(frozen=True)
class Signal:
    name: str
    frame: str
    scale: float
    offset: float
    raw_lo: int                   # the legal raw range: the DBC's [min|max], within the field's bits
    raw_hi: int
    invalid_raw: Optional[int]    # raw value meaning "not available" (spec/frames.yaml), if any
    valid_by: Optional[str]       # the flag signal that says it is valid (spec/inputs.yaml), if any
    integral: bool                # a flag or an enum: whole values only

    def physical(self, raw: int) -> float:
        """The value a raw field stands for; NaN for "not available"."""
        if self.invalid_raw is not None and raw == self.invalid_raw:
            return math.nan
        return raw * self.scale + self.offset


@dataclass
class Spec:
    db: object                     # cantools database of gen/landd.dbc
    states: List[str]              # land_state bit order
    conditions: List[str]          # conditions bitmask order
    groups: List[str]              # lost_groups bitmask order
    group_timeout: Dict[str, float]
    inputs: Dict[int, str]         # input frame ID -> group name
    frame_ids: Dict[str, int]      # frame name (spec/frames.yaml) -> ID
    frames: Dict[str, dict]        # spec/frames.yaml frames, as parsed
    params: Dict[str, dict]        # spec/params.yaml parameters, in order
    rules: Dict[str, str]          # cross-parameter rule name -> its reason
    signals: Dict[str, Dict[str, Signal]]   # frame name -> signal name -> facts, in DBC order
    e2e: Dict[str, E2EConfig] = field(default_factory=dict)   # protected frames
    params_db: object = None       # cantools database of gen/landd_params.dbc (parameter protocol)
    param_protocol: Dict[str, object] = field(default_factory=dict)   # spec/frames.yaml param_protocol
    spec_dir: Optional[Path] = None
    dbc: Optional[Path] = None

    def message(self, name):
        return self.db.get_message_by_frame_id(self.frame_ids[name])

    @property
    def masks(self) -> Dict[str, List[str]]:
        """Each bitmask field's DBC bit signals, least significant first (the DBC shows
        conditions, lost_groups and disarm_waits as one named 1-bit signal per bit)."""
        return {"conditions": list(self.conditions), "lost_groups": [LOST_PREFIX + g for g in self.groups],
                "disarm_waits": [WAITS_PREFIX + g for g in self.groups]}

    @property
    def defaults(self) -> Dict[str, float]:
        return {n: float(p["default"]) for n, p in self.params.items()}

    @property
    def input_frames(self) -> List[str]:
        return [n for n, f in self.frames.items() if f["direction"] == "in"]

    @property
    def output_frames(self) -> List[str]:
        return [n for n, f in self.frames.items() if f["direction"] == "out"]

    @property
    def invalid_raw(self) -> Dict[tuple, int]:
        """(frame ID, signal) -> raw value meaning "not available"."""
        return {(self.frame_ids[f], s.name): s.invalid_raw for f, sigs in self.signals.items()
                for s in sigs.values() if s.invalid_raw is not None}


def _signal(msg, frame: str, sig, spec_sig: dict, valid_by: Optional[str]) -> Signal:
    scale, offset = float(sig.scale), float(sig.offset)
    bits_lo = -(1 << (sig.length - 1)) if sig.is_signed else 0
    bits_hi = (1 << (sig.length - 1)) - 1 if sig.is_signed else (1 << sig.length) - 1
    lo = bits_lo if sig.minimum is None else max(bits_lo, math.ceil((float(sig.minimum) - offset) / scale - 1e-9))
    hi = bits_hi if sig.maximum is None else min(bits_hi, math.floor((float(sig.maximum) - offset) / scale + 1e-9))
    inv = spec_sig.get("invalid_raw")
    # A value table alone does not make a signal an enum: a scaled one has its "not available"
    # raw value there (VAL_ ... "not_available") and is still a number.
    enum = sig.choices is not None and scale == 1 and offset == 0
    return Signal(sig.name, frame, scale, offset, lo, hi, None if inv is None else int(inv), valid_by,
                  sig.length == 1 or enum)


def load(dbc: Optional[Path] = None, spec_dir: Optional[Path] = None) -> Spec:
    """The spec and DBC of the checkout (landtools.checkout), or the ones given."""
    import cantools
    import yaml

    spec_dir = checkout.spec_dir(spec_dir)
    dbc = checkout.dbc(dbc)

    def y(name):
        path = Path(spec_dir) / name
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such spec file (give --spec DIR, the folder of landd.yaml)")
        return yaml.safe_load(path.read_text())

    if not Path(dbc).is_file():
        raise FileNotFoundError(f"{dbc}: no DBC (generated from spec/frames.yaml by `make gen`; or give --dbc FILE)")
    db = cantools.database.load_file(str(dbc), strict=False)
    outputs = y("landd.yaml")["outputs"]
    groups = y("inputs.yaml")["groups"]
    frames_yaml = y("frames.yaml")
    frames = frames_yaml["frames"]
    params = y("params.yaml")
    valid_by = {s: d["valid_by"] for g in groups.values() for s, d in g.get("signals", {}).items()
                if d.get("valid_by")}
    signals = {}
    for name, f in frames.items():
        msg = db.get_message_by_frame_id(f["id"])
        sigs = f.get("signals", {})
        signals[name] = {s.name: _signal(msg, name, s, sigs.get(s.name, {}),
                                         valid_by.get(s.name) if f["direction"] == "in" else None)
                         for s in msg.signals}
    pdbc = Path(dbc).with_name("landd_params.dbc")
    return Spec(db=db, states=list(outputs["states"]), conditions=list(outputs["conditions"]),
                groups=list(groups), group_timeout={g: float(v["timeout"]) for g, v in groups.items()},
                inputs={f["id"]: f["group"] for f in frames.values() if f["direction"] == "in"},
                frame_ids={n: f["id"] for n, f in frames.items()}, frames=frames,
                params=dict(params["parameters"]),
                rules={f"rule_{r['name']}": r["reason"] for r in params.get("rules", [])},
                signals=signals, e2e=e2e_configs(frames),
                params_db=cantools.database.load_file(str(pdbc)) if pdbc.is_file() else None,
                param_protocol=dict(frames_yaml.get("param_protocol") or {}),
                spec_dir=Path(spec_dir), dbc=Path(dbc))


def packed(decoded: Mapping[str, object], masks: Dict[str, List[str]]) -> Dict[str, int]:
    """The bitmasks a decoded frame carries as bit signals, as numbers ({"conditions": 5, ...});
    a mask whose bits the frame lacks is left out."""
    return {m: sum(int(decoded[n]) << i for i, n in enumerate(names))
            for m, names in masks.items() if names and all(n in decoded for n in names)}


def bits(mask: int, names: List[str]) -> List[str]:
    return [n for i, n in enumerate(names) if mask >> i & 1]
