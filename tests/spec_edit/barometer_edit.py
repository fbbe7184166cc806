#!/usr/bin/env python3
"""A second user edit, unlike the worked example in every part, applied to a copy of spec/:

    python3 tests/spec_edit/barometer_edit.py SPEC_DIR OUT_DIR

a required input group with a float signal (a barometric height, frame 0x107), a
parameter of the user's own, a reported condition in the multicopter's ground contact, and
a vehicle of their own that extends mc. make test-spec-edit runs the machinery on it, as
on the worked example's copies: tests that pass only on the shipped spec's exact text (an
anchor the new frame repeats, a list of vehicles spelled out) fail here. Each edit must find
its anchor exactly once, or this stops and says which no longer applies."""
import shutil
import sys
from pathlib import Path

GROUP = """  baro:
    timeout: 0.5
    description: Barometric height above the take-off point.
    signals:
      baro_alt: {type: float, unit: m, min: -100.0, max: 1000.0, description: Height above take-off}
"""
FRAME = """  baro:
    direction: in
    id: 0x107
    dlc: 2
    period: 0.05
    group: baro
    signals:
      baro_alt: {start: 0, length: 16, signed: true, scale: 0.05, invalid_raw: -32768}

"""
PARAM = """  LNDMC_BARO_ALT:
    type: float
    unit: m
    default: 1.0
    min: 0.0
    max: 10.0
    description: Barometric height above take-off below which ground contact is possible.
"""
CONDITION = """  - condition: low_baro_alt
    expr: baro_alt < LNDMC_BARO_ALT
    on_lost: true
"""
VEHICLE = """vehicle: mc_heavy
extends: mc
description: A heavy multicopter, slower to call a freefall
constants:
  FREEFALL_TIME: {value: 0.5, unit: s, description: Time the specific force must stay low to declare freefall}
elements: []
"""
# (file, anchor, text, where: after / before / replace)
EDITS = [
    ("frames.yaml", "  land_state:\n", FRAME, "before"),
    ("params.yaml", "parameters:\n", PARAM, "after"),
    ("landd.yaml", "    - minimum_thrust\n", "    - low_baro_alt\n", "after"),
    ("vehicles/mc.yaml", "  - state: ground_contact\n", CONDITION, "before"),
    ("vehicles/mc.yaml", "and no_horizontal_movement and no_vertical_movement)",
     "and no_horizontal_movement and no_vertical_movement and low_baro_alt)", "replace"),
]


def apply(spec: Path, out: Path) -> None:
    if out.exists():
        shutil.rmtree(out)
    shutil.copytree(spec, out)
    inputs = out / "inputs.yaml"
    inputs.write_text(inputs.read_text().rstrip("\n") + "\n" + GROUP)
    for name, anchor, text, how in EDITS:
        p = out / name
        s = p.read_text()
        if s.count(anchor) != 1:
            raise SystemExit(f"barometer_edit: {name}: the anchor {anchor!r} is there {s.count(anchor)} times, "
                             "not once: the edit no longer applies to this spec")
        new = {"after": anchor + text, "before": text + anchor, "replace": text}[how]
        p.write_text(s.replace(anchor, new))
    (out / "vehicles" / "mc_heavy.yaml").write_text(VEHICLE)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    apply(Path(sys.argv[1]), Path(sys.argv[2]))
