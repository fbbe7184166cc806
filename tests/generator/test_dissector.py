"""The generated Wireshark dissector (gen/landd.lua) against cantools reading gen/landd.dbc:
a scripted flight whose range finder reads nothing from the final descent on (range_out:
"not available" distances), replayed through landd's logic (build/replay) for its output
frames, written as a SocketCAN pcap (landtools.pcap) and decoded by tshark. Every frame of
the capture must decode to the same signals and values in both."""
import heapq
import json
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
