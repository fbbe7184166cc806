"""What the tools need to know about landd, read from the generated DBC and the spec.

Frames are looked up by their CAN ID (the wire contract) and decoded by cantools from
gen/landd.dbc; bit positions of the state, condition and lost-group masks follow the order
of spec/landd.yaml and spec/inputs.yaml, as the generator assigns them. The DBC shows each
bitmask as one 1-bit signal per bit (a decoder then names them); tools that want the packed
number rebuild it with packed()."""
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Mapping

ROOT = Path(__file__).resolve().parents[2]
GEN = ROOT / "gen"
SPEC = ROOT / "spec"
LOST_PREFIX = "lost_"              # generator/frames.py: the DBC names lost_groups' bits lost_<group>


@dataclass
class Spec:
    db: object                     # cantools database of gen/landd.dbc
    states: List[str]              # land_state bit order
    conditions: List[str]          # conditions bitmask order
    groups: List[str]              # lost_groups bitmask order
    group_timeout: Dict[str, float]
    inputs: Dict[int, str]         # input frame ID -> group name
    frame_ids: Dict[str, int]      # frame name (spec/frames.yaml) -> ID
    params: Dict[str, dict]        # spec/params.yaml parameters, in order
    invalid_raw: Dict[tuple, int]  # (frame ID, signal) -> raw value meaning "not available"
    params_db: object = None       # cantools database of gen/landd_params.dbc (parameter protocol)

    @property
    def masks(self) -> Dict[str, List[str]]:
        """Each bitmask field's DBC bit signals, least significant first."""
        return bitmask_signals(self.conditions, self.groups)

    def message(self, name):
        return self.db.get_message_by_frame_id(self.frame_ids[name])


def load(dbc: Path = GEN / "landd.dbc", spec_dir: Path = SPEC) -> Spec:
    import cantools
    import yaml

    def y(name):
        return yaml.safe_load((Path(spec_dir) / name).read_text())

    if not Path(dbc).is_file():
        raise FileNotFoundError(f"{dbc}: no DBC (generated from spec/frames.yaml by `make gen`)")
    db = cantools.database.load_file(str(dbc), strict=False)
    outputs = y("landd.yaml")["outputs"]
    groups = y("inputs.yaml")["groups"]
    frames = y("frames.yaml")["frames"]
    pdbc = Path(dbc).with_name("landd_params.dbc")
    return Spec(db=db, states=list(outputs["states"]), conditions=list(outputs["conditions"]),
                groups=list(groups), group_timeout={g: float(v["timeout"]) for g, v in groups.items()},
                inputs={f["id"]: f["group"] for f in frames.values() if f["direction"] == "in"},
                frame_ids={n: f["id"] for n, f in frames.items()},
                params=dict(y("params.yaml")["parameters"]),
                invalid_raw={(f["id"], sn): int(sg["invalid_raw"]) for f in frames.values()
                             for sn, sg in f["signals"].items() if "invalid_raw" in sg},
                params_db=cantools.database.load_file(str(pdbc)) if pdbc.is_file() else None)


def bitmask_signals(conditions: List[str], groups: List[str]) -> Dict[str, List[str]]:
    return {"conditions": list(conditions), "lost_groups": [LOST_PREFIX + g for g in groups]}


def spec_bitmasks(spec_dir: Path = SPEC) -> Dict[str, List[str]]:
    """bitmask_signals() of a spec folder, without loading the DBC."""
    import yaml
    outputs = yaml.safe_load((Path(spec_dir) / "landd.yaml").read_text())["outputs"]
    groups = yaml.safe_load((Path(spec_dir) / "inputs.yaml").read_text())["groups"]
    return bitmask_signals(outputs["conditions"], list(groups))


def packed(decoded: Mapping[str, object], masks: Dict[str, List[str]]) -> Dict[str, int]:
    """The bitmasks a decoded frame carries as bit signals, as numbers ({"conditions": 5, ...});
    a mask whose bits the frame lacks is left out."""
    return {m: sum(int(decoded[n]) << i for i, n in enumerate(names))
            for m, names in masks.items() if names and all(n in decoded for n in names)}


def bits(mask: int, names: List[str]) -> List[str]:
    return [n for i, n in enumerate(names) if mask >> i & 1]
