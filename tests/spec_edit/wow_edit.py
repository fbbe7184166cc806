#!/usr/bin/env python3
"""The worked example of docs/adding-a-sensor.md, applied to a copy of spec/.

    python3 tests/spec_edit/wow_edit.py [--required] SPEC_DIR OUT_DIR

Copies SPEC_DIR to OUT_DIR and makes there, as text, exactly the edits the document shows:
a weight-on-wheels switch as an optional input group (inputs.yaml), its frame 0x106
(frames.yaml), a reported condition (landd.yaml) and that condition in the multicopter's
ground contact (vehicles/mc.yaml). Each edit must find its anchor exactly once: if the
shipped spec moved on, this fails and says which edit no longer applies, rather than
testing something else.

--required: the same edit with the group required (no `optional: true` line, the
document's "Optional and required groups"): the switch must then be on the bus for
auto-disarm, and the harnesses of the shipped detector's checks, which do not send it,
see a vehicle that never touches down. make test-spec-edit runs the machinery on both.
"""
import shutil
import sys
from pathlib import Path

# (file, anchor, text inserted after the anchor) -- the document quotes these blocks.
GROUP = """  landing_gear:
    timeout: 0.5
    optional: true        # may be absent: its signals are then lost, and auto-disarm does not wait for it
    description: Landing gear weight-on-wheels switch.
    signals:
      wow: {type: bool, description: Weight on wheels (the gear is compressed)}
"""
FRAME = """  landing_gear:
    direction: in
    id: 0x106
    dlc: 1
    period: 0.1
    group: landing_gear
    signals:
      wow: {start: 0, length: 1}

"""
CONDITION = """  - condition: wow_or_unknown # weight on wheels, or no switch on the bus
    expr: wow
    on_lost: true
"""
EDITS = [
    # appended after the last group, at the end of inputs.yaml
    ("inputs.yaml", None, GROUP),
    ("frames.yaml", "\n  land_state:\n", FRAME, "before"),
    ("landd.yaml", "    - minimum_thrust\n", "    - wow_or_unknown\n"),
    ("vehicles/mc.yaml", "  - state: ground_contact\n", CONDITION, "before"),
    ("vehicles/mc.yaml", "and no_horizontal_movement and no_vertical_movement)",
     "and no_horizontal_movement and no_vertical_movement and wow_or_unknown)", "replace"),
]


OPTIONAL = "    optional: true"


def apply(spec: Path, out: Path, required: bool = False) -> None:
    if out.exists():
        shutil.rmtree(out)
    shutil.copytree(spec, out)
    for edit in EDITS:
        name, anchor, text = edit[:3]
        if required and text is GROUP:
            text = "".join(ln for ln in GROUP.splitlines(keepends=True) if not ln.startswith(OPTIONAL))
        how = edit[3] if len(edit) > 3 else "after"
        p = out / name
        s = p.read_text()
        if anchor is None:
            s = s.rstrip("\n") + "\n" + text
        else:
            if s.count(anchor) != 1:
                raise SystemExit(f"wow_edit: {name}: the anchor {anchor!r} is there {s.count(anchor)} times, "
                                 "not once: the worked example no longer applies to this spec")
            if how == "replace":
                s = s.replace(anchor, text)
            elif how == "before":
                s = s.replace(anchor, anchor[:len(anchor) - len(anchor.lstrip(chr(10)))] + text
                              + anchor.lstrip(chr(10)))
            else:
                s = s.replace(anchor, anchor + text)
        p.write_text(s)


if __name__ == "__main__":
    args = sys.argv[1:]
    required = args[:1] == ["--required"]
    args = args[1:] if required else args
    if len(args) != 2:
        raise SystemExit(__doc__)
    apply(Path(args[0]), Path(args[1]), required)
