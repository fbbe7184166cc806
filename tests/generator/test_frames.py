"""spec/frames.yaml: every validation error class, reproducible output, and interop of the
generated C codecs with cantools reading gen/landd.dbc (both directions, every frame).

A broken case copies spec/ to a temporary folder, changes one thing in frames.yaml, runs
the generator against a copy of gen/, and expects exactly one `file:line:col: key: message`
line naming that change, a non-zero exit, and the output folder left byte-for-byte as it was.
"""
import os
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

import cantools
import pytest
import yaml

import generator_run  # tests/common

from generator.model import load_spec  # the top folder is on sys.path: run as python3 -m pytest

from paths import BUILD, GEN, ROOT, SPEC, make_target, make_vars  # tests/common: the checkout's, or an edited copy's
# How many bits the mask fields need: as many as the spec under test has conditions and groups.
_SPEC_DOCS = {n: yaml.safe_load((SPEC / n).read_text()) for n in ("landd.yaml", "inputs.yaml")}
N_CONDITIONS = len(_SPEC_DOCS["landd.yaml"]["outputs"]["conditions"])
N_GROUPS = len(_SPEC_DOCS["inputs.yaml"]["groups"])
STRICT = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
ERROR_LINE = re.compile(r"^(?P<file>[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<key>\S+): (?P<msg>.+)$")

from generator.frames import dbc_signals
from generator.model import load_spec


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(Path(folder).rglob("*")) if p.is_file()}


def generate(spec_dir, out_dir):
    return generator_run.run(["--spec", spec_dir, "--out", out_dir])


def frame_block(text, name):
    """(start, end) of frame `name`'s entry in frames.yaml's text, or None. The cases edit
    and locate within it, so that a frame a user added (make test-spec-edit runs these on
    an edited copy) cannot make their anchors ambiguous."""
    m = re.search(rf"^  {re.escape(name)}:\n", text, re.M)
    if m is None:
        return None
    nxt = re.compile(r"^  \S|^\S", re.M).search(text, m.end())
    return m.start(), (nxt.start() if nxt else len(text))


def broken_spec(tmp_path, edits, scope=None):
    """spec/ copied with frames.yaml edited; edits are (old, new), each old occurring once
    (within frame `scope` when it is one)."""
    spec = tmp_path / "spec"
    shutil.copytree(SPEC, spec)
    path = spec / "frames.yaml"
    text = path.read_text(encoding="utf-8")
    for old, new in edits:
        block = frame_block(text, scope) if scope else None
        a, b = block if block and text.count(old, *block) == 1 else (0, len(text))
        assert text.count(old, a, b) == 1, f"edit target not unique in frames.yaml: {old!r}"
        text = text[:a] + text[a:b].replace(old, new) + text[b:]
    path.write_text(text, encoding="utf-8")
    return spec, text


def expect_one_error(tmp_path, spec):
    out = tmp_path / "out"
    shutil.copytree(GEN, out)
    before = snapshot(out)
    r = generate(spec, out)
    assert r.returncode != 0, r.stdout + r.stderr
    assert snapshot(out) == before, "the output folder changed on error"
    lines = [ln for ln in r.stderr.splitlines() if not ln.startswith("generator:")]
    assert len(lines) == 1, r.stderr
    m = ERROR_LINE.match(lines[0])
    assert m, lines[0]
    return m


def position(text, line_marker, col_marker=None, line_offset=0, scope=None):
    """1-based (line, column) of col_marker in the one line containing line_marker (within
    frame `scope`, when its entry holds the marker)."""
    lines = text.split("\n")
    block = frame_block(text, scope) if scope else None
    first, last = (0, len(lines)) if block is None else (text.count("\n", 0, block[0]), text.count("\n", 0, block[1]))
    hits = [i for i in range(first, last) if line_marker in lines[i]]
    if not hits:
        hits = [i for i, ln in enumerate(lines) if line_marker in ln]
    assert len(hits) == 1, f"marker not unique: {line_marker!r}"
    line = text.split("\n")[hits[0] + line_offset]
    col = line.index(col_marker) + 1 if col_marker else None
    return hits[0] + 1 + line_offset, col


# (name, edits, (line marker, column marker, line offset), key, message fragment)
LV_Z_DERIV = "z_deriv:    {start: 48, length: 13, signed: true, scale: 0.01, invalid_raw: -4096}"
DIST = "dist_bottom:        {start: 0,  length: 16, scale: 0.01, invalid_raw: 65535}"
FITTED = "dist_sensor_fitted: {start: 17, length: 1}"
VX = "vx:         {start: 0,  length: 16, signed: true, scale: 0.01, invalid_raw: -32768}"
CASES = [
    ("unknown key", [("    group: local_velocity\n", "    group: local_velocity\n    colour: red\n")],
     ("colour: red", "colour"), "frames.local_velocity.colour", "unknown key"),
    ("missing key", [("    dlc: 3\n", "")], ("  distance:", "direction", 1), "frames.distance.dlc",
     "missing required key"),
    ("wrong type: id", [("id: 0x101", 'id: "0x101"')], ('id: "0x101"', '"0x101"'), "frames.distance.id",
     "expected an integer"),
    ("wrong type: signed", [(LV_Z_DERIV, LV_Z_DERIV.replace("signed: true", "signed: 1"))],
     ("z_deriv:", "1, scale"), "frames.local_velocity.signals.z_deriv.signed", "expected true or false"),
    ("wrong type: scale", [(VX, VX.replace("scale: 0.01", "scale: fast"))], ("vx:", "fast"),
     "frames.local_velocity.signals.vx.scale", "expected a number"),
    ("unknown direction", [("    direction: in\n    id: 0x101", "    direction: sideways\n    id: 0x101")],
     ("sideways", "sideways"), "frames.distance.direction", "expected in or out"),
    ("frame name", [("  distance:\n", "  Distance:\n")], ("  Distance:", "Distance"), "frames.Distance",
     "lower-case C names"),
    ("id beyond 11 bits", [("id: 0x101", "id: 0x800")], ("id: 0x800", "0x800"), "frames.distance.id",
     "11-bit identifier"),
    ("id beyond 29 bits", [("id: 0x101", "id: 0x20000000\n    extended: true")], ("0x20000000", "0x20000000"),
     "frames.distance.id", "29-bit identifier"),
    ("duplicate CAN ID", [("id: 0x101", "id: 0x0100")], ("id: 0x0100", "0x0100"), "frames.distance.id",
     "already used by frame local_velocity"),
    ("dlc above 8 without fd", [("dlc: 3", "dlc: 9")], ("dlc: 9", "9"), "frames.distance.dlc", "needs fd: true"),
    ("dlc not a CAN FD size", [("dlc: 3", "dlc: 9\n    fd: true")], ("dlc: 9", "9"), "frames.distance.dlc",
     "CAN FD payload size"),
    ("dlc above 64 with fd", [("dlc: 3", "dlc: 65\n    fd: true")], ("dlc: 65", "65"), "frames.distance.dlc",
     "CAN FD payload size"),
    ("signal wider than its frame", [(DIST, DIST.replace("start: 0, ", "start: 12,"))], ("dist_bottom:", "dist_bottom"),
     "frames.distance.signals.dist_bottom", "do not fit in the 24-bit payload"),
    ("big-endian signal past the frame",
     [(DIST, DIST.replace("start: 0, ", "start: 23, byte_order: big_endian,"))], ("dist_bottom:", "dist_bottom"),
     "frames.distance.signals.dist_bottom", "do not fit"),
    ("start past the frame", [(FITTED, FITTED.replace("start: 17", "start: 24"))], ("dist_sensor_fitted:", "24"),
     "frames.distance.signals.dist_sensor_fitted.start", "a bit number 0..23"),
    ("unknown byte order", [(FITTED, FITTED.replace("length: 1", "length: 1, byte_order: motorola"))],
     ("dist_sensor_fitted:", "motorola"), "frames.distance.signals.dist_sensor_fitted.byte_order",
     "little_endian or big_endian"),
    ("overlapping signals", [(FITTED, FITTED.replace("start: 17", "start: 16"))],
     ("dist_sensor_fitted:", "dist_sensor_fitted"), "frames.distance.signals.dist_sensor_fitted",
     "overlap dist_bottom_valid"),
    ("length 0", [("v_xy_valid: {start: 61, length: 1}", "v_xy_valid: {start: 61, length: 0}")],
     ("v_xy_valid: {", "0}"), "frames.local_velocity.signals.v_xy_valid.length", "1..32 bits"),
    ("length above 64", [("length: 32, source: node.uptime_s", "length: 65, source: node.uptime_s")],
     ("uptime:", "65"), "frames.node_health.signals.uptime.length", "1..64 bits"),
    ("input wider than a float decode", [("airspeed:           {start: 32, length: 16",
                                          "airspeed:           {start: 32, length: 33")],
     ("airspeed:  ", "33"), "frames.vehicle_status.signals.airspeed.length", "decoded into a float"),
    ("scale of zero", [(VX, VX.replace("scale: 0.01", "scale: 0"))], ("vx:", "0, invalid"),
     "frames.local_velocity.signals.vx.scale", "non-zero scale"),
    ("signed 1-bit", [("hte_valid:    {start: 32, length: 1}", "hte_valid:    {start: 32, length: 1, signed: true}")],
     ("hte_valid:", "true"), "frames.thrust_status.signals.hte_valid.signed", "at least 2 bits"),
    ("unknown group", [("group: distance", "group: distanse")], ("distanse", "distanse"), "frames.distance.group",
     "unknown input group 'distanse'"),
    ("signal not in group", [(FITTED, FITTED + "\n      bogus: {start: 20, length: 1}")], ("bogus:", "bogus"),
     "frames.distance.signals.bogus", "has no signal 'bogus'"),
    ("group signal missing", [("      " + FITTED + "\n", "")], (DIST, "dist_bottom"),
     "frames.distance.signals.dist_sensor_fitted", "is not laid out"),
    ("range not covered", [("wx: {start: 0,  length: 16, signed: true, scale: 0.002",
                            "wx: {start: 0,  length: 16, signed: true, scale: 0.001")],
     ("wx: {", "wx"), "frames.angular_rate.signals.wx", "needs [-35, 35]"),
    ("range not covered by offset", [(DIST, DIST.replace("scale: 0.01,", "scale: 0.01, offset: 1,"))],
     ("dist_bottom:", "dist_bottom"), "frames.distance.signals.dist_bottom", "needs [0, 600]"),
    ("bool with a scale", [("armed:              {start: 0,  length: 1}",
                            "armed:              {start: 0,  length: 1, scale: 2}")],
     ("armed:  ", "2}"), "frames.vehicle_status.signals.armed.scale", "is a bool"),
    ("bool wider than 1 bit", [("armed:              {start: 0,  length: 1}",
                                "armed:              {start: 5,  length: 2}")],
     ("armed:  ", "2}"), "frames.vehicle_status.signals.armed.length", "is a bool"),
    ("enum too narrow", [("takeoff_state:      {start: 8,  length: 4}", "takeoff_state:      {start: 8,  length: 2}")],
     ("takeoff_state:", "2}"), "frames.vehicle_status.signals.takeoff_state.length", "values up to 4"),
    ("invalid_raw outside the field", [(DIST, DIST.replace("65535", "65536"))], ("dist_bottom:", "65536"),
     "frames.distance.signals.dist_bottom.invalid_raw", "0..65535"),
    ("invalid_raw inside the range", [(VX, VX.replace("invalid_raw: -32768", "invalid_raw: 0"))], ("vx:", "0}"),
     "frames.local_velocity.signals.vx.invalid_raw", "inside vx's range"),
    ("unknown state source", [("source: state.freefall}", "source: state.freefal}")], ("state.freefal}", "state"),
     "frames.land_state.signals.freefall.source", "unknown state 'freefal'"),
    ("malformed source", [("source: conditions}", "source: condition}")], ("source: condition}", "condition}"),
     "frames.land_state.signals.conditions.source", "expected state.<name>, conditions, counter"),
    ("constant too large", [("source: const.1,", "source: const.256,")], ("const.256", "const"),
     "frames.disarm.signals.reason.source", "0..255"),
    ("node counter wider than uint32", [("length: 32, source: node.uptime_s", "length: 33, source: node.uptime_s")],
     ("uptime:", "33"), "frames.node_health.signals.uptime.length", "uint32_t"),
    ("counter wider than uint8", [("counter:          {start: 56, length: 8,  source: counter}",
                                   "counter:          {start: 40, length: 9,  source: counter}")],
     ("start: 40, length: 9", "9,"), "frames.land_state.signals.counter.length", "uint8_t"),
    ("conditions field too narrow", [("conditions:       {start: 8,  length: 16", "conditions:       {start: 8,  length: 4")],
     ("conditions:  ", "4,"), "frames.land_state.signals.conditions.length", f"needs {N_CONDITIONS}..32 bits"),
    ("lost_groups field too narrow", [("lost_groups:      {start: 24, length: 16", "lost_groups:      {start: 24, length: 5")],
     ("lost_groups:      {start: 24", "5,"), "frames.land_state.signals.lost_groups.length", f"needs {N_GROUPS}..32 bits"),
    ("bit signal clashes with a signal", [("counter:          {start: 56, length: 8,  source: counter}",
                                           "low_thrust:       {start: 56, length: 8,  source: counter}")],
     ("low_thrust:       {start: 56", "low_thrust"), "frames.land_state.signals.low_thrust",
     "the DBC signal low_thrust clashes with low_thrust, bit signal of conditions"),
    ("enum value out of the field", [("values: {landed: 1}", "values: {landed: 300}")], ("landed: 300", "300"),
     "frames.disarm.signals.reason.values.landed", "0..255"),
    ("unknown send", [("send: on_change", "send: sometimes")], ("sometimes", "sometimes"), "frames.land_state.send",
     "expected on_change, periodic or on_rising"),
    ("on_rising of an unknown state", [("on_rising(state.disarm_request)", "on_rising(state.disarmed)")],
     ("on_rising", "on_rising"), "frames.disarm.send", "unknown state 'disarmed'"),
    ("periodic frame without period", [("    period: 1.0             # sent on every change", "    # sent on every change")],
     ("  land_state:", "direction", 1), "frames.land_state.period", "needs a period"),
    ("on_rising frame with a period", [("    dlc: 2\n", "    dlc: 2\n    period: 0.5\n")], ("period: 0.5", "0.5"),
     "frames.disarm.period", "remove the period"),
    ("negative period", [("period: 0.02", "period: -0.02")], ("period: -0.02", "-0.02"), "frames.distance.period",
     "expected seconds in (0"),
    ("period not whole ms", [("period: 0.02", "period: 0.0205")], ("period: 0.0205", "0.0205"),
     "frames.distance.period", "whole number of milliseconds"),
    ("period reaches the group timeout", [("period: 0.02", "period: 1.5")], ("period: 1.5", "1.5"),
     "frames.distance.period", "timeout"),
    ("step_on an output frame", [("step_on: local_velocity", "step_on: land_state")], ("step_on:", "land_state"),
     "node.step_on", "is an output frame"),
    ("step_on unknown", [("step_on: local_velocity", "step_on: nowhere")], ("step_on:", "nowhere"), "node.step_on",
     "is not a frame"),
    ("backup_step of zero", [("backup_step: 0.05", "backup_step: 0")], ("backup_step:", "0 "), "node.backup_step",
     "(0, 10]"),
    ("backup_step above 10 s", [("backup_step: 0.05", "backup_step: 10.5")], ("backup_step:", "10.5"),
     "node.backup_step", "(0, 10]"),
    ("backup_step within the step period", [("backup_step: 0.05", "backup_step: 0.01")], ("backup_step:", "0.01"),
     "node.backup_step", "longer than local_velocity's period"),
    ("generated names clash", [("  land_state:\n", "  local:\n    direction: out\n    id: 0x190\n    dlc: 1\n"
                                "    send: on_rising(state.landed)\n    signals:\n"
                                "      velocity_vx: {start: 0, length: 1, source: state.landed}\n  land_state:\n")],
     ("  local:", "local"), "frames.local", "clashes"),
]


@pytest.mark.parametrize("name,edits,where,key,fragment", CASES, ids=[c[0] for c in CASES])
def test_broken_spec(tmp_path, name, edits, where, key, fragment):
    frame = key.split(".")[1] if key.startswith("frames.") else None
    spec, text = broken_spec(tmp_path, edits, frame)
    m = expect_one_error(tmp_path, spec)
    line, col = position(text, *where, scope=frame)
    assert m["file"] == "spec/frames.yaml"
    assert (int(m["line"]), m["key"]) == (line, key), m.group(0)
    if col is not None:
        assert int(m["col"]) == col, m.group(0)
    assert fragment in m["msg"], m.group(0)


def test_missing_frames_yaml(tmp_path):
    spec = tmp_path / "spec"
    shutil.copytree(SPEC, spec)
    (spec / "frames.yaml").unlink()
    m = expect_one_error(tmp_path, spec)
    assert (m["file"], m["key"], m["msg"]) == ("spec/frames.yaml", "<file>", "missing spec file")


# ---------------------------------------------------------------------------
def test_output_is_reproducible(tmp_path):
    for d in ("a", "b"):
        assert generate(SPEC, tmp_path / d).returncode == 0
    assert snapshot(tmp_path / "a") == snapshot(tmp_path / "b")
    assert snapshot(tmp_path / "a") == snapshot(GEN), "gen/ is stale: run make gen"
    for name in ("landd_frames.h", "landd_frames.c", "landd.dbc", "frames.md", "landd.lua"):
        text = (tmp_path / "a" / name).read_text(encoding="utf-8")
        assert "Generated by the landd generator" in text and "Do not edit" in text


def test_dbc_matches_spec():
    db = cantools.database.load_file(str(GEN / "landd.dbc"), strict=True)
    spec = load_spec(str(SPEC))
    assert [m.name for m in db.messages] == [f.name for f in spec.frames]
    assert [n.name for n in db.nodes] == ["landd", "flight_controller"]
    for fr in spec.frames:
        msg = db.get_message_by_name(fr.name)
        assert (msg.frame_id, msg.is_extended_frame, msg.length) == (fr.id, fr.extended, fr.dlc)
        assert msg.cycle_time == (round(fr.period * 1000) if fr.period else None)
        assert [s.name for s in msg.signals] == [s.name for s in dbc_signals(fr)]
        sender, receiver = ("landd", "flight_controller") if fr.direction == "out" else ("flight_controller", "landd")
        assert msg.senders == [sender]
        assert all(s.receivers == [receiver] for s in msg.signals), fr.name
        for fl in fr.fields:
            if fl.invalid_raw is not None:
                assert msg.get_signal_by_name(fl.name).choices[fl.invalid_raw] == "not_available", fl.name
    vs = db.get_message_by_name("vehicle_status")
    assert vs.get_signal_by_name("takeoff_state").choices[4] == "flight"
    assert vs.get_signal_by_name("vehicle_type").choices[1] == "rotary_wing"
    assert db.get_message_by_name("disarm").get_signal_by_name("reason").choices[1] == "landed"
    lv = db.get_message_by_name("local_velocity")
    assert lv.decode(bytes([0x00, 0x80]) + bytes(6))["vx"] == "not_available"
    assert lv.decode(bytes([0x01, 0x80]) + bytes(6))["vx"] == pytest.approx(-327.67)


def test_dbc_bitmasks_by_name():
    """conditions and lost_groups: one named 1-bit signal per bit, over the packed bytes the C writes."""
    db = cantools.database.load_file(str(GEN / "landd.dbc"), strict=True)
    spec = load_spec(str(SPEC))
    ls = db.get_message_by_name("land_state")
    names = [s.name for s in ls.signals]
    assert "conditions" not in names and "lost_groups" not in names
    conditions = list(spec.conditions)
    groups = [g.name for g in spec.groups]
    assert conditions[0] == "low_thrust" and groups[1] == "distance"
    # conditions 8|16, lost_groups 24|16 (spec/frames.yaml): bit 0 of each packed field
    d = ls.decode(bytes([0, 0b101, 0, 0b10, 0, 0, 0, 0]))
    assert [c for c in conditions if d[c]] == [conditions[0], conditions[2]]
    assert [g for g in groups if d["lost_" + g]] == ["distance"]
    nh = db.get_message_by_name("node_health")
    assert nh.decode(bytes(4) + bytes([1 << 5, 0, 0, 0]))["lost_" + groups[5]] == 1


def signal_facts(msg):
    return [(s.name, s.start, s.length, s.byte_order, s.is_signed, s.scale, s.offset, s.minimum, s.maximum, s.unit,
             dict(s.choices or {}), s.receivers, s.comment) for s in msg.signals]


def test_dbc_round_trips_in_cantools():
    """What cantools reads, it writes back and reads again unchanged: value tables, bit
    signals, nodes, comments, cycle times."""
    db = cantools.database.load_file(str(GEN / "landd.dbc"), strict=True)
    again = cantools.database.load_string(db.as_dbc_string(), database_format="dbc", strict=True)
    assert [n.name for n in again.nodes] == [n.name for n in db.nodes]
    assert len(again.messages) == len(db.messages)
    for m in db.messages:
        m2 = again.get_message_by_frame_id(m.frame_id)
        assert (m2.name, m2.length, m2.senders, m2.cycle_time, m2.comment) == \
            (m.name, m.length, m.senders, m.cycle_time, m.comment)
        assert signal_facts(m2) == signal_facts(m), m.name


# A spec exercising what the shipped one does not: big-endian fields, an offset, an
# extended identifier, and a CAN FD frame.
VARIANT = [
    ("ax: {start: 0,  length: 16, signed: true, scale: 0.005",
     "ax: {start: 7,  length: 16, byte_order: big_endian, signed: true, scale: 0.005"),
    ("ay: {start: 16, length: 16, signed: true, scale: 0.005, invalid_raw: -32768}",   # 3 bytes, unaligned
     "ay: {start: 19, length: 14, byte_order: big_endian, signed: true, scale: 0.02, invalid_raw: -8192}"),
    ("az: {start: 32, length: 16, signed: true, scale: 0.005, invalid_raw: -32768}",
     "az: {start: 35, length: 12, byte_order: big_endian, signed: true, scale: 0.1, invalid_raw: -2048}"),
    ("id: 0x105\n", "id: 0x18FF0105\n    extended: true\n"),
    ("id: 0x101\n    dlc: 3\n", "id: 0x101\n    dlc: 16\n    fd: true\n"),
    (DIST, DIST.replace("start: 0, ", "start: 100,").replace("scale: 0.01,", "scale: 0.01, offset: -10,")),
    ("disarm_request:   {start: 5,  length: 1,  source: state.disarm_request}",
     # bit 7, byte 0's MSB (bytes 5-6 hold disarm_waits)
     "disarm_request:   {start: 7,  length: 1,  byte_order: big_endian, source: state.disarm_request}"),
]


def test_variant_spec_dbc(tmp_path):
    spec, _ = broken_spec(tmp_path, VARIANT)
    out = tmp_path / "gen"
    r = generate(spec, out)
    assert r.returncode == 0, r.stderr
    db = cantools.database.load_file(str(out / "landd.dbc"), strict=True)
    vs = db.get_message_by_name("vehicle_status")
    assert vs.is_extended_frame and vs.frame_id == 0x18FF0105 and not vs.is_fd
    dist = db.get_message_by_name("distance")
    assert dist.is_fd and dist.length == 16 and not dist.is_extended_frame
    assert db.get_message_by_name("acceleration").get_signal_by_name("ay").byte_order == "big_endian"
    assert dist.get_signal_by_name("dist_bottom").offset == -10


# ---------------------------------------------------------------------------
# Interop: C packs, cantools decodes; cantools encodes, C decodes.
class Tool:
    def __init__(self, path):
        self.path = str(path)

    def run(self, commands):
        r = subprocess.run([self.path, "-"], input="\n".join(commands) + "\n", capture_output=True, text=True)
        lines = r.stdout.splitlines()
        assert len(lines) == len(commands), r.stdout + r.stderr
        return lines


def make_tool():
    env_tool = os.environ.get("LANDD_CODEC_TOOL")
    if env_tool:
        return Tool(env_tool)
    r = subprocess.run(["make", "-s", *make_vars(), make_target("tests/codec_tool")], cwd=ROOT, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return Tool(BUILD / "tests" / "codec_tool")


def build_tool(gen_dir, tmp_path):
    """The tool against another gen/ folder, with the project's strict flags."""
    exe = tmp_path / "codec_tool"
    cmd = (["gcc"] + STRICT + ["-I", str(ROOT / "runtime" / "core"), "-I", str(gen_dir),
                               str(ROOT / "tests" / "tools" / "codec_tool.c"), str(gen_dir / "landd_frames.c"),
                               str(ROOT / "runtime" / "core" / "landd_codec.c"), "-lm", "-o", str(exe)])
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return Tool(exe)


def value_sets(frame, rng):
    """Signal values to try: min, max and mid of every input signal, then random ones;
    random raw values for output fields."""
    if frame.direction == "in":
        def pick(fl, how):
            s = fl.signal
            if how == "min":
                return s.min
            if how == "max":
                return s.max
            if s.type != "float":
                return float(int((s.min + s.max) // 2) if how == "mid" else rng.randint(int(s.min), int(s.max)))
            v = (s.min + s.max) / 2 if how == "mid" else rng.uniform(s.min, s.max)
            v = round((v - fl.offset) / fl.scale) * fl.scale + fl.offset   # on the grid: both sides round alike
            return min(max(v, s.min), s.max)
        return [{fl.name: pick(fl, how) for fl in frame.fields} for how in ("min", "max", "mid", "r", "r", "r")]

    def raw(fl):
        if fl.kind == "const":
            return fl.arg
        if fl.kind == "state":
            return rng.randint(0, 1)
        if fl.flag_names:          # the node sets no bit above its names (the DBC has none)
            return rng.randint(0, (1 << len(fl.flag_names)) - 1)
        return rng.randint(0, min(fl.raw_max, 255 if fl.kind == "counter" else fl.raw_max))
    return [{fl.name: 0 if fl.kind != "const" else fl.arg for fl in frame.fields}] + \
           [{fl.name: raw(fl) for fl in frame.fields} for _ in range(5)]


def as_dbc(frame, values):
    """Field values as the DBC's signals: a bitmask field becomes its bits."""
    out = {}
    for fl in frame.fields:
        v = values[fl.name]
        if fl.flag_names:
            out.update({n: int(v) >> i & 1 for i, n in enumerate(fl.flag_names)})
        else:
            out[fl.name] = v
    return out


def from_dbc(frame, decoded):
    return {fl.name: (sum(int(decoded[n]) << i for i, n in enumerate(fl.flag_names)) if fl.flag_names
                      else decoded[fl.name]) for fl in frame.fields}


def parse_values(line):
    status, *pairs = line.split()
    assert status == "ok", line
    return {k: float(v) for k, v in (p.split("=", 1) for p in pairs)}


def fmt(v):
    return repr(float(v)) if isinstance(v, float) else str(v)


def check_interop(spec_dir, dbc_path, tool):
    spec = load_spec(str(spec_dir))
    db = cantools.database.load_file(str(dbc_path), strict=True)
    rng = random.Random(1234)
    checked = 0
    for frame in spec.frames:
        msg = db.get_message_by_name(frame.name)
        tolerance = {fl.name: (abs(fl.scale) / 2 + 1e-6) if frame.direction == "in" else 0 for fl in frame.fields}
        sets = value_sets(frame, rng)
        # C -> cantools
        packed = tool.run([f"pack {frame.name} " + " ".join(f"{k}={fmt(v)}" for k, v in vals.items())
                           for vals in sets])
        for vals, line in zip(sets, packed):
            status, hexdata = line.split()
            assert status == "ok", (frame.name, vals, line)
            decoded = from_dbc(frame, msg.decode(bytes.fromhex(hexdata), decode_choices=False, scaling=True))
            for k, v in vals.items():
                assert abs(decoded[k] - v) <= tolerance[k], (frame.name, k, v, decoded[k], hexdata)
            checked += 1
        # cantools -> C
        encoded = [msg.encode(as_dbc(frame, vals), scaling=True, strict=True) for vals in sets]
        unpacked = tool.run([f"unpack {frame.name} {data.hex()}" for data in encoded])
        for vals, data, line in zip(sets, encoded, unpacked):
            got = parse_values(line)
            for k, v in vals.items():
                assert abs(got[k] - v) <= tolerance[k], (frame.name, k, v, got[k], data.hex())
            checked += 1
    assert checked == 2 * sum(len(value_sets(f, random.Random(0))) for f in spec.frames)


def test_interop_with_cantools():
    check_interop(SPEC, GEN / "landd.dbc", make_tool())


def test_interop_variant_spec(tmp_path):
    spec, _ = broken_spec(tmp_path, VARIANT)
    out = tmp_path / "gen"
    assert generate(spec, out).returncode == 0
    check_interop(spec, out / "landd.dbc", build_tool(out, tmp_path))


def test_tool_rejects_bad_frames():
    tool = make_tool()
    lines = tool.run(["unpack distance 0000", "unpack distance 00000000", "unpack nowhere 00",
                      "pack distance dist_bottom=700 dist_bottom_valid=1 dist_sensor_fitted=0",
                      "pack distance dist_bottom=nan dist_bottom_valid=1 dist_sensor_fitted=0",
                      "pack distance dist_bottom=1 dist_bottom_valid=nan dist_sensor_fitted=0",
                      "unpack distance ffff00"])
    assert lines[:6] == ["error dlc", "error dlc", "error unknown_frame nowhere", "error range", "ok ffff01",
                         "error not_finite"]
    assert lines[6] == "bad 0x1 dist_bottom=nan dist_bottom_valid=0 dist_sensor_fitted=0"


def test_lookup_tells_standard_from_extended_of_one_number(tmp_path):
    """The generated landd_frame_lookup (a switch on the ID) with two frames of one number, one
    standard and one extended: each found by its own kind, a number no frame has found by none."""
    spec, _ = broken_spec(tmp_path, [("id: 0x105\n", "id: 0x100\n    extended: true\n")])
    out = tmp_path / "gen"
    r = generate(spec, out)
    assert r.returncode == 0, r.stderr
    main = tmp_path / "lookup.c"
    main.write_text("""#include <stdio.h>
#include "landd_frames.h"
int main(void)
{
    int bad = 0;
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        bad += landd_frame_lookup(landd_frames[i].id, landd_frames[i].extended) != (int)i;
        bad += landd_frame_lookup(landd_frames[i].id + 0x1000u, landd_frames[i].extended) != -1;
    }
    bad += landd_frame_lookup(0x100u, false) != LANDD_FRAME_LOCAL_VELOCITY;
    bad += landd_frame_lookup(0x100u, true) != LANDD_FRAME_VEHICLE_STATUS;
    bad += landd_frame_lookup(0x105u, false) != -1;
    bad += landd_frame_lookup(0x101u, true) != -1;
    printf("%d\\n", bad);
    return bad != 0;
}
""")
    exe = tmp_path / "lookup"
    cmd = (["gcc"] + STRICT + ["-I", str(ROOT / "runtime" / "core"), "-I", str(out), str(main),
                               str(out / "landd_frames.c"), str(ROOT / "runtime" / "core" / "landd_codec.c"), "-lm",
                               "-o", str(exe)])
    c = subprocess.run(cmd, capture_output=True, text=True)
    assert c.returncode == 0, c.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert (run.returncode, run.stdout) == (0, "0\n"), run.stdout + run.stderr
