"""The generated Wireshark dissector (gen/landd.lua) against cantools reading gen/landd.dbc:
a scripted flight whose range finder reads nothing from the final descent on (range_out:
"not available" distances), replayed through landd's logic (build/replay) for its output
frames, written as a SocketCAN pcap (landtools.pcap) and decoded by tshark. Every frame of
the capture must decode to the same signals and values in both."""
import heapq
import json
import math
import os
import random
import shutil
import struct
import subprocess
import sys

import cantools
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from landtools import candump, pcap
from landtools.frame import Frame
from test_frames import VARIANT, broken_spec, generate  # the variant spec the DBC tests use

import paths  # tests/common: the checkout's spec/, gen/ and build/, or an edited copy's

# make check leaves these out (make test runs them): pyproject.toml's `slow` marker.
pytestmark = pytest.mark.slow

GEN = str(paths.GEN)


def log_frame(t_us, iface, can_id, extended, data):
    return Frame(can_id, data, t_us, iface, extended)

LUA = os.path.join(GEN, "landd.lua")
DBC = os.path.join(GEN, "landd.dbc")


def tshark(capture, *args, lua=LUA):
    exe = shutil.which("tshark")
    assert exe, "tshark is not installed (scripts/install-deps installs it)"
    r = subprocess.run([exe, "-X", f"lua_script:{lua}", "-r", str(capture), *args], capture_output=True, text=True)
    assert r.returncode == 0 and "Lua: Error" not in r.stderr, r.stderr
    assert "Lua Error" not in r.stdout, "the dissector failed on a packet"
    return r.stdout


@pytest.fixture(scope="module")
def capture(tmp_path_factory):
    d = tmp_path_factory.mktemp("dissector")
    r = subprocess.run(["make", "-s", "-C", ROOT, *paths.make_vars(), paths.make_target("replay")], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    inputs, outputs = d / "in.log", d / "out.log"
    with open(inputs, "w") as f:
        subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", "range_out"], cwd=ROOT,
                       stdout=f, check=True)
    subprocess.run([str(paths.BUILD / "replay"), "-o", str(outputs), str(inputs)], check=True,
                   capture_output=True)
    with open(inputs) as a, open(outputs) as b:
        frames = list(heapq.merge(candump.read(a), candump.read(b), key=lambda fr: fr.t_us))
    # A frame the scripted flight does not know (an input frame a user added to the spec, as
    # make test-spec-edit does): one all-zero frame of it at the end, so that the dissector
    # is still checked on every frame of the DBC. The shipped spec needs none.
    sent = {f.id for f in frames}
    unknown = [m for m in cantools.database.load_file(DBC).messages if m.frame_id not in sent]
    frames += [Frame(m.frame_id, bytes(m.length), frames[-1].t_us + 1000 * (i + 1), "vcan0", m.is_extended_frame)
               for i, m in enumerate(unknown)]
    path = d / "capture.pcap"
    with open(path, "wb") as out:
        assert pcap.write(out, frames) == len(frames)
    return path, frames


def test_pcap_records_are_socketcan_frames(capture):
    path, frames = capture
    data = path.read_bytes()
    magic, _, _, _, _, _, linktype = struct.unpack_from("<IHHiIII", data)
    assert (magic, linktype) == (0xA1B2C3D4, 227)
    _, _, incl, orig = struct.unpack_from("<IIII", data, 24)
    can_id, length = struct.unpack_from(">IB", data, 40)
    assert incl == orig == 16 and can_id == frames[0].id and length == len(frames[0].data)
    assert data[48:48 + length] == frames[0].data


def test_tshark_decodes_what_cantools_decodes(capture):
    path, frames = capture
    db = cantools.database.load_file(DBC)
    seen, not_available, numbers = same_as_cantools(db, LUA, path, frames)
    assert seen == {m.name for m in db.messages}, "the flight should send and provoke every frame"
    assert not_available > 0 and numbers > 0


# An output field wider than 32 bits (a constant may be up to 64): the dissector's UInt64 path.
WIDE = [("    dlc: 2\n    send: on_rising", "    dlc: 8\n    send: on_rising"),
        ("reason:  {start: 0, length: 8,", "reason:  {start: 0, length: 56,"),
        ("counter: {start: 8, length: 8, source: counter}", "counter: {start: 56, length: 8, source: counter}")]


# The variant specs made by a script: E2E protection everywhere there is room, and the
# secured outputs of docs/security.md's worked example.
MAKE_SPEC = {"e2e": ("tests", "e2e", "make_spec.py"), "secure": ("tests", "secoc", "make_spec.py")}


def variant_spec(tmp_path, kind):
    if kind in ("layout", "wide"):
        return broken_spec(tmp_path, VARIANT if kind == "layout" else WIDE)[0]
    spec = tmp_path / "spec"
    subprocess.run([sys.executable, os.path.join(ROOT, *MAKE_SPEC[kind]), str(paths.SPEC),
                    str(spec)], check=True, capture_output=True)
    return spec


def _with_auth_frames(db, gen):
    """db plus the parameter protocol's authentication frames (gen/landd_params.dbc): the
    dissector shows those too, so they are compared as well."""
    params = gen / "landd_params.dbc"
    if params.is_file():
        for m in cantools.database.load_file(str(params)).messages:
            if m.name.endswith("_auth"):
                db.messages.append(m)
        db.refresh()
    return db


@pytest.mark.parametrize("kind", ["layout", "e2e", "wide", "secure"])
def test_variant_spec_dissector(tmp_path, kind):
    """What the shipped spec has none of: big-endian and unaligned fields, an offset, an
    extended ID and a CAN FD frame (layout); protected frames' counter and CRC (e2e); a
    56-bit field (wide); secured outputs' key ID, freshness and MAC, in the frame and in an
    authentication frame of their own (secure).
    Random raw values of every signal, "not available" among them. Every variant's
    dissector shows the parameter sets' authentication frames as landd_params.dbc lays them out."""
    spec = variant_spec(tmp_path, kind)
    gen = tmp_path / "gen"
    r = generate(spec, gen)
    assert r.returncode == 0, r.stderr
    db = _with_auth_frames(cantools.database.load_file(str(gen / "landd.dbc")), gen)
    if kind == "secure":
        names = {m.name for m in db.messages}
        assert {"land_state_auth", "param_set_request_auth", "param_set_reply_auth"} <= names
        assert [s.name for s in db.get_message_by_name("disarm").signals][-3:] == ["key_id", "freshness", "mac"]
    rng = random.Random(13)
    frames = []
    for m in db.messages:
        for k in range(8):
            raw = {}
            for s in m.signals:
                lo, hi = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed else (0, (1 << s.length) - 1)
                na = [v for v, n in (s.choices or {}).items() if str(n) == "not_available"]
                raw[s.name] = na[0] if na and k == 0 else rng.randint(lo, hi)
            data = m.encode(raw, scaling=False, strict=False, padding=False)
            frames.append(log_frame(len(frames), "vcan0", m.frame_id, m.is_extended_frame, bytes(data)))
    path = tmp_path / "variant.pcap"
    with open(path, "wb") as out:
        pcap.write(out, frames)
    seen, not_available, _ = same_as_cantools(db, gen / "landd.lua", path, frames)
    assert seen == {m.name for m in db.messages} and not_available > 0


def same_as_cantools(db, lua, path, frames):
    """Each packet's landd fields against cantools' decoding of the same payload; returns the
    frame names seen and how many not-available and numeric values were compared."""
    packets = json.loads(tshark(path, "-T", "json", "--no-duplicate-keys", lua=lua))
    assert len(packets) == len(frames)
    seen, not_available, numbers = set(), 0, 0
    for pkt, fr in zip(packets, frames):
        msg = db.get_message_by_frame_id(fr.id)
        want = msg.decode(fr.data)                       # decode_choices: not_available, enum names
        raw = msg.decode(fr.data, decode_choices=False, scaling=False)
        got = pkt["_source"]["layers"]["landd"]
        assert got["landd.frame"] == msg.name
        seen.add(msg.name)
        na = got.get("landd.not_available", [])
        na = [na] if isinstance(na, str) else na
        prefix = f"landd.{msg.name}."
        fields = {k[len(prefix):]: v for k, v in got.items()
                  if k.startswith(prefix) and not k.endswith("_tree")}        # _tree: an expert entry's
        assert set(fields) | set(na) == set(want) and not set(fields) & set(na), (msg.name, got)
        for name, value in want.items():
            if str(value) == "not_available":
                assert name in na, (msg.name, name, got)
                not_available += 1
            elif isinstance(value, int):                 # unscaled: to the bit, 64-bit fields too
                assert int(fields[name]) == value, (msg.name, name, got)
                numbers += 1
            elif isinstance(value, float):
                assert float(fields[name]) == pytest.approx(value, rel=1e-12, abs=1e-12), (msg.name, name, got)
                numbers += 1
            else:                                        # an enum member: tshark gives its raw value
                assert int(fields[name]) == raw[name], (msg.name, name, got)
    return seen, not_available, numbers


def test_tree_shows_names_units_and_not_available(capture):
    text = tshark(capture[0], "-V")
    assert "landd local_velocity (flight_controller to landd)" in text
    assert "    az: -9.810 m/s^2\n" in text                        # scaled, to the scale's 3 decimals
    assert "    takeoff_state: flight (4)\n" in text
    assert "    dist_bottom: not available (raw 65535)\n" in text
    assert "    low_thrust: 1\n" in text and "    lost_distance: 0\n" in text
    assert "    uptime: 1 s\n" in text


def test_a_frame_landd_would_drop_is_flagged(tmp_path):
    path = tmp_path / "bad.pcap"
    frames = [log_frame(0, "vcan0", 0x101, False, bytes([0x10, 0x27])),          # distance, 2 of 3 bytes
              log_frame(1, "vcan0", 0x100, False, bytes([0x10, 0x27]) + bytes(6))]  # vx 100.00: the edge
    with open(path, "wb") as out:
        pcap.write(out, frames)
    text = tshark(path, "-V")
    assert "[Expert Info (Error/Malformed): length 2, distance has 3 bytes: landd drops it (rejected_dlc)]" in text
    assert "vx: 100.00 m/s" in text and "Expert Info (Warning" not in text
    frames[1] = log_frame(1, "vcan0", 0x100, False, bytes([0x11, 0x27]) + bytes(6))   # 100.01 m/s
    with open(path, "wb") as out:
        pcap.write(out, frames)
    frames.append(log_frame(2, "vcan0", 0x105, False, bytes([0, 0x19]) + bytes(6)))  # takeoff_state 9
    with open(path, "wb") as out:
        pcap.write(out, frames)
    text = tshark(path, "-V")
    assert "[Expert Info (Warning/Protocol): vx 100.01 outside [-100, 100]: landd drops the frame (rejected_range)]" \
        in text
    assert "takeoff_state: Unknown (9)" in text and "takeoff_state 9 outside [0, 4]" in text


def test_e2e_crc_and_counter_checked(tmp_path):
    """Protected frames (the E2E variant spec) as landtools.e2e protects them pass; one bit
    flipped after protection, or the counter 15 no sender sends, is flagged."""
    import yaml
    from landtools import e2e

    spec = variant_spec(tmp_path, "e2e")
    gen = tmp_path / "gen"
    assert generate(spec, gen).returncode == 0
    specs = yaml.safe_load((spec / "frames.yaml").read_text())["frames"]
    cfgs = {f["id"]: e2e.Config.from_spec(f) for f in specs.values() if "e2e" in f}
    assert cfgs, "the E2E variant protects no frame"
    cid, cfg = sorted(cfgs.items())[0]
    frames = [log_frame(i, "vcan0", c, False, cf.protect(bytes(cf.length), i))
              for i, (c, cf) in enumerate(sorted(cfgs.items()) * 3)]
    good = len(frames)
    flipped = bytearray(cfg.protect(bytes(cfg.length), 1))
    flipped[next(i for i in range(cfg.length) if i not in (cfg.crc_byte, cfg.counter_byte))] ^= 0x04
    c15 = bytearray(bytes(cfg.length))
    c15[cfg.counter_byte] |= 0xF << cfg.counter_shift
    c15[cfg.crc_byte] = cfg.crc(bytes(c15))
    frames += [log_frame(good, "vcan0", cid, False, bytes(flipped)),
               log_frame(good + 1, "vcan0", cid, False, bytes(c15))]
    path = tmp_path / "e2e.pcap"
    with open(path, "wb") as out:
        pcap.write(out, frames)
    text = tshark(path, "-V", lua=gen / "landd.lua")
    assert text.count("landd ") >= len(frames)
    assert text.count("[Expert Info (Error/Checksum): E2E CRC 0x") == 1
    assert text.count("[Expert Info (Error/Sequence): E2E counter 15") == 1


def test_spec_text_is_escaped_for_lua(tmp_path):
    """A description with quotes and a backslash reaches Wireshark's field list as written."""
    text = 'frames "missing" before an accepted one \\ or C:\\x'
    spec, _ = broken_spec(tmp_path, [("description: frames the counter shows missing before an accepted one}",
                                      "description: '" + text + "'}")])
    gen = tmp_path / "gen"
    r = generate(spec, gen)
    assert r.returncode == 0, r.stderr
    out = subprocess.run([shutil.which("tshark"), "-G", "fields", "-X", f"lua_script:{gen / 'landd.lua'}"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "Lua" not in out.stderr, out.stderr
    row = next(ln.split("\t") for ln in out.stdout.splitlines() if "\tlandd.node_e2e.e2e_lost\t" in ln)
    assert row[-1].startswith(text + ";"), row


# --- DroneCAN (spec/dronecan.yaml): the frames' ID and tail fields, reassembly, the bound
# messages' signals. Every frame is built by the `dronecan` package; the expected signals
# are the package's decoding of the same transfers read through the bindings
# (landtools.px4log.dronecan_bridge.decode_bus, the replay's reference), so the dissector's
# generated decode steps are checked against a decoder that is not the project's.
def _dronecan():
    import dronecan
    if "landd.LandState" not in dronecan.TYPENAMES:
        dsdl = paths.SPEC.parent / "dsdl" if (paths.SPEC.parent / "dsdl").is_dir() else os.path.join(ROOT, "dsdl")
        dronecan.load_dsdl(*[os.path.join(dsdl, d) for d in sorted(os.listdir(dsdl))])
    return dronecan


def _random_value(dc, ftype, rng, consts):
    """A random value for a DSDL field type; an integer field often takes one of its
    type's constants (a status the bindings test)."""
    P = dc.dsdl
    if ftype.category == ftype.CATEGORY_PRIMITIVE:
        bits = ftype.bitlen
        if ftype.kind == P.PrimitiveType.KIND_BOOLEAN:
            return rng.random() < 0.5
        if ftype.kind == P.PrimitiveType.KIND_FLOAT:
            if rng.random() < 0.05:
                return float("nan")
            return rng.uniform(-100, 100) if bits == 16 else rng.uniform(-1e4, 1e4)
        if consts and rng.random() < 0.4:
            return rng.choice(consts)
        if ftype.kind == P.PrimitiveType.KIND_UNSIGNED_INT:
            return rng.randint(0, (1 << bits) - 1)
        return rng.randint(-(1 << (bits - 1)), (1 << (bits - 1)) - 1)
    if ftype.category == ftype.CATEGORY_ARRAY:
        n = ftype.max_size if ftype.mode == ftype.MODE_STATIC else rng.randint(0, ftype.max_size)
        return [_random_value(dc, ftype.value_type, rng, consts) for _ in range(n)]
    if ftype.category == ftype.CATEGORY_COMPOUND:
        v = dc.transport.CompoundValue(ftype)
        _fill(dc, v, rng)
        return v
    return None


def _fill(dc, msg, rng, prefer=None):
    """Random fields; an integer field often takes one of its constants or of the values
    the bindings test (prefer: {field name: [raw values]}: `in`, `invalid`, `available_if`)."""
    t = msg._type
    for f in t.fields:
        if not f.name:
            continue
        consts = [c.value for c in t.constants if c.name.startswith(f.name.upper() + "_")]
        consts += (prefer or {}).get(f.name, [])
        setattr(msg, f.name, _random_value(dc, f.type, rng, consts))
        if t.union:
            break


def _transfer_frames(dc, msg, node, tid, prio, t_us, **kw):
    tr = dc.transport.Transfer(payload=msg, source_node_id=node, transfer_id=tid, transfer_priority=prio, **kw)
    return [log_frame(t_us + k, "vcan0", f.message_id, True, bytes(f.bytes)) for k, f in enumerate(tr.to_frames())]


def _layer_values(layer):
    """Every field of a tshark JSON layer, nested trees included: {name: [values]}."""
    out = {}

    def walk(d):
        for k, v in d.items():
            for item in (v if isinstance(v, list) else [v]):
                if isinstance(item, dict):
                    walk(item)
                elif not k.endswith("_tree"):
                    out.setdefault(k, []).append(item)
    walk(layer)
    return out


def dronecan_bus(spec_dir, seed, per_type=12):
    """Frames of random messages of every type spec_dir/dronecan.yaml binds and of landd's
    outputs and NodeStatus, from two nodes each, the two transfers' frames interleaved
    (reassembly by CAN ID); a message type no DSDL here carries; a service request."""
    import yaml
    dc = _dronecan()
    doc = yaml.safe_load((spec_dir / "dronecan.yaml").read_text())
    rng = random.Random(seed)
    names = sorted({b["type"] for b in doc["inputs"].values()} | {b["type"] for b in doc["outputs"].values()}
                   | {"uavcan.protocol.NodeStatus"})
    nodes = sorted({b["source_node"] for b in doc["inputs"].values() if "source_node" in b} | {1, 125})
    prefer = {}
    for b in doc["inputs"].values():
        consts = {c.name: c.value for c in dc.TYPENAMES[b["type"]].constants}
        for sb in b["signals"].values():
            tests = [(sb.get("field"), sb.get(k, [])) for k in ("in", "invalid")]
            af = sb.get("available_if") or {}
            tests += [(af.get("field"), af.get(k, [])) for k in ("in", "not_in")]
            for path, values in tests:
                if path and "." not in path and "[" not in path:
                    prefer.setdefault((b["type"], path), []).extend(consts.get(v, v) for v in values)
    frames, tids, t = [], {}, 0
    for k in range(per_type):
        for name in names:
            batch = []
            for node in nodes[:2] if k % 2 else nodes[-2:]:
                msg = dc.TYPENAMES[name]()
                _fill(dc, msg, rng, {p: v for (n, p), v in prefer.items() if n == name})
                tid = tids.get((name, node), 0)
                tids[(name, node)] = (tid + 1) % 32
                batch.append(_transfer_frames(dc, msg, node, tid, rng.randint(0, 31), 0))
            merged = [f for pair in zip(*batch) for f in pair] if len(batch) == 2 and \
                len(batch[0]) == len(batch[1]) else [f for b in batch for f in b]
            for f in merged:
                t += 1000
                frames.append(log_frame(t, f.iface, f.id, True, f.data))
    taken = {dtid for dtid, _ in dc.DATATYPES}
    unknown = next(i for i in range(21999, 20000, -1) if i not in taken)
    frames.append(log_frame(t + 1000, "vcan0", 16 << 24 | unknown << 8 | 55, True, bytes([0xAB, 0xCD, 0xC0 | 9])))
    req = dc.TYPENAMES["uavcan.protocol.GetNodeInfo"].Request()
    for f in _transfer_frames(dc, req, 10, 4, 30, 0, dest_node_id=100, service_not_message=True,
                              request_not_response=True):
        frames.append(log_frame(t + 2000, "vcan0", f.id, True, f.data))
    return frames, doc, unknown


def check_dronecan(lua, capture, frames, doc, unknown):
    """Each frame's landd_dc fields against the frame itself; each bound transfer's signals
    against the dronecan package's decoding through the bindings; outputs field by field."""
    from landtools.px4log import dronecan_bridge
    dc = _dronecan()
    packets = json.loads(tshark(frames_pcap(capture, frames), "-T", "json",
                                "--no-duplicate-keys", lua=lua))
    assert len(packets) == len(frames)
    expected = {}
    for t_us, binding, _group, vals in dronecan_bridge.decode_bus(frames, doc["inputs"])[0]:
        expected.setdefault(t_us, {})[binding] = vals
    out_types = {dc.TYPENAMES[b["type"]].default_dtid if "type_id" not in b else b["type_id"]: (n, b)
                 for n, b in doc["outputs"].items()}
    pending, compared, na, not_taken = {}, 0, 0, 0
    for pkt, fr in zip(packets, frames):
        got = _layer_values(pkt["_source"]["layers"]["landd_dc"])
        one = {k: v[0] for k, v in got.items()}
        tail = fr.data[-1]
        assert int(one["landd_dc.priority"]) == fr.id >> 24 & 0x1F
        assert one["landd_dc.service"] == str(int(bool(fr.id & 0x80)))
        assert int(one["landd_dc.source"]) == fr.id & 0x7F
        assert (one["landd_dc.start"], one["landd_dc.end"]) == (str(tail >> 7 & 1), str(tail >> 6 & 1))
        assert int(one["landd_dc.toggle"]) == tail >> 5 & 1 and int(one["landd_dc.transfer_id"]) == tail & 0x1F
        if fr.id & 0x80:
            assert int(one["landd_dc.type_id"]) == fr.id >> 16 & 0xFF and int(one["landd_dc.dest"]) == fr.id >> 8 & 0x7F
            assert one["landd_dc.request"] == str(fr.id >> 15 & 1)
            continue
        dtid = fr.id >> 8 & 0xFFFF
        assert int(one["landd_dc.type_id"]) == dtid
        key = fr.id
        pending.setdefault(key, []).append(fr)
        if not tail & 0x40:
            assert "landd_dc.frames" not in one
            continue
        parts = pending.pop(key)
        assert int(one["landd_dc.frames"]) == len(parts)
        if dtid == unknown:
            assert one["landd_dc.payload"].replace(":", "") == "abcd" and "landd_dc.type" not in one
            continue
        for binding, vals in expected.get(fr.t_us, {}).items():
            for sig, want in vals.items():
                field = f"landd_dc.{binding}.{sig}"
                if math.isnan(want):
                    assert field not in got and any(n == sig for n in got.get("landd_dc.not_available", [])), \
                        (binding, sig, got)
                    na += 1
                else:
                    assert float(one[field]) == pytest.approx(want, rel=1e-9, abs=1e-12), (binding, sig, got)
                    compared += 1
        bindings = [n for n, b in doc["inputs"].items() if dc.TYPENAMES[b["type"]].default_dtid == dtid]
        for name in bindings:
            if name not in expected.get(fr.t_us, {}):           # another node's (source_node): not decoded
                assert not any(k.startswith(f"landd_dc.{name}.") for k in got), (name, got)
                not_taken += 1
        ref = dc.transport.Transfer()
        ref.from_frames([dc.transport.Frame(p.id, p.data) for p in parts])
        if dtid in out_types or ref.payload._type.full_name == "uavcan.protocol.NodeStatus":
            prefix = f"landd_dc.{out_types[dtid][0]}." if dtid in out_types else "landd_dc.nodestatus."
            for f in ref.payload._type.fields:
                if f.name:
                    assert int(one[prefix + f.name]) == int(getattr(ref.payload, f.name)), (f.name, got)
                    compared += 1
    return compared, na, not_taken


def frames_pcap(path, frames):
    with open(path, "wb") as out:
        assert pcap.write(out, frames) == len(frames)
    return path


def test_dronecan_frames_and_bound_messages(tmp_path):
    assert (paths.SPEC / "dronecan.yaml").is_file(), "the spec has no spec/dronecan.yaml: nothing DroneCAN to dissect"
    frames, doc, unknown = dronecan_bus(paths.SPEC, 5)
    compared, na, _ = check_dronecan(LUA, tmp_path / "dc.pcap", frames, doc, unknown)
    assert compared > 500 and na > 10


# Binding kinds the shipped spec has none of: an element of a variable array with a length
# prefix (Fix2's covariance), a field after that array (pdop), min and max over an index
# range, scale and offset, `invalid`, `not_in`, a source-node filter, an enum-like `in`.
DC_VARIANT = {
    "gnss_velocity": {"type": "uavcan.equipment.gnss.Fix2", "group": "local_velocity", "signals": {
        "vx": {"field": "ned_velocity[0]", "scale": -2.0, "offset": 0.5,
               "available_if": {"field": "status", "not_in": ["STATUS_NO_FIX"]}},
        "vy": {"field": "covariance[1]"},
        "vz": {"field": "covariance", "reduce": "min", "range": [1, 3]},
        "z_deriv": {"field": "pdop"},
        "v_xy_valid": {"field": "sats_used", "in": [10, 11], "invalid": [0]},
        "v_z_valid": {"field": "mode", "in": ["MODE_RTK"]},
        "z_valid": {"const": 1}}},
    "esc_command": {"type": "uavcan.equipment.esc.RawCommand", "group": "thrust_status", "source_node": 1,
                    "signals": {"thrust": {"field": "cmd", "reduce": "max", "range": [1, 2], "scale": 0.0001}}},
}


def test_dronecan_variant_bindings(tmp_path):
    import yaml
    spec = tmp_path / "spec"
    shutil.copytree(paths.SPEC, spec)
    doc = yaml.safe_load((spec / "dronecan.yaml").read_text())
    doc["inputs"].update(DC_VARIANT)
    (spec / "dronecan.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    gen = tmp_path / "gen"
    r = generate(spec, gen)
    assert r.returncode == 0, r.stderr
    frames, doc, unknown = dronecan_bus(spec, 11, per_type=16)
    compared, na, not_taken = check_dronecan(gen / "landd.lua", tmp_path / "dc.pcap", frames, doc, unknown)
    assert compared > 500 and na > 10 and not_taken > 0


def test_dronecan_bad_transfers_are_flagged(tmp_path):
    """A flipped payload bit (the transfer CRC), a lost middle frame (the toggle), a frame
    without its start: flagged, and their signals not shown; the next good one decodes."""
    dc = _dronecan()
    msg = dc.TYPENAMES["uavcan.equipment.gnss.Fix2"](status=3, ned_velocity=[1.0, 2.0, 3.0])
    good = _transfer_frames(dc, msg, 125, 0, 1, 0)
    assert len(good) > 3
    flipped = list(_transfer_frames(dc, msg, 125, 1, 1, 0))
    flipped[2] = log_frame(0, "vcan0", flipped[2].id, True, bytes([flipped[2].data[0] ^ 0x10]) + flipped[2].data[1:])
    lost = _transfer_frames(dc, msg, 125, 2, 1, 0)
    lost = lost[:1] + lost[2:]
    orphan = _transfer_frames(dc, msg, 125, 3, 1, 0)[1:2]
    frames = [log_frame(i * 1000, "vcan0", f.id, True, f.data)
              for i, f in enumerate(flipped + lost + orphan + good)]
    text = tshark(frames_pcap(tmp_path / "bad.pcap", frames), "-V")
    assert text.count("[Expert Info (Error/Checksum): transfer CRC 0x") == 1
    assert text.count("[Expert Info (Warning/Sequence): toggle 0, expected 1 (a frame lost or repeated): dropped]") == 1
    # the lost transfer's frames after the break, and the orphan
    assert text.count("[Expert Info (Warning/Sequence): no start of transfer before it: dropped]") == len(good) - 2
    assert text.count("vx: 1 m/s (ned_velocity[0] = 1)") == 1          # the good one only
