"""landmon shows the secured-set refusals it sees on the bus, by cause (landtools/monitor.py
SecureWatch; that its counts are the node's own is tests/secoc/test_landmon_secure.py):
with --key-file every cause, without it only no key and layout, said so on the screen."""
import os
import struct
import subprocess
import sys
import zlib

from landtools import monitor, secure, spec as landspec

import paths  # noqa: F401  (tests/common on the path: the checkout's gen/ and build/)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPEC = landspec.load()
PP = SPEC.param_protocol
LAY = secure.layouts(PP)["set_request"]
KEY = bytes.fromhex("000102030405060708090a0b0c0d0e0f")


def request(seq):
    i = list(SPEC.params).index("COM_DISARM_LAND")
    return struct.pack("<BBBBf", PP["ops"]["set"], seq, i, zlib.crc32(b"COM_DISARM_LAND") & 0xFF, 2.0)


def signed(seq, fv, key=KEY):
    r = request(seq)
    return [(PP["request"], r), (LAY.auth_id, secure.auth_frame(key, LAY, PP["request"], r, fv))]


def frames():
    """(t, id, data): a good set, its replay, a late frame (150 ms after its set), a wrong key."""
    out = []
    for t0, pair in ((1.0, signed(1, 1)), (2.0, signed(1, 1)), (4.0, signed(3, 2, bytes(16)))):
        out += [(t0, pair[0][0], pair[0][1]), (t0 + 0.001, pair[1][0], pair[1][1])]
    late = signed(2, 2)
    out += [(3.0, late[0][0], late[0][1]), (3.15, late[1][0], late[1][1])]
    return sorted(out)


def test_with_the_key_every_cause_is_counted_and_shown():
    m = monitor.Monitor(SPEC, key=KEY)
    for t, fid, data in frames():
        m.feed(t, fid, data)
    v = m.view(5.0)
    assert (v.secure["accepted"], v.secure["freshness"], v.secure["layout"], v.secure["mac"]) == (1, 1, 1, 1)
    text = monitor.render(v)
    assert ("secured sets (seen on the bus, checked with the key): 1 accepted; refused: 1 mac, 1 freshness, "
            "0 no-key, 1 layout") in text, text


def test_without_the_key_it_says_what_it_cannot_check():
    m = monitor.Monitor(SPEC)
    for t, fid, data in frames():
        m.feed(t, fid, data)
    text = monitor.render(m.view(5.0))
    assert ("secured sets (seen on the bus; no --key-file, MAC and freshness not checked): 4 signed; refused: "
            "0 mac, 0 freshness, 0 no-key, 1 layout") in text, text


def test_no_secured_traffic_no_line():
    assert "secured sets" not in monitor.render(monitor.Monitor(SPEC, key=KEY).view(1.0))


def test_landmon_key_file_from_a_log(tmp_path):
    log = tmp_path / "bus.log"
    log.write_text("".join(f"({t:017.6f}) vcan0 {fid:03X}#{data.hex().upper()}\n" for t, fid, data in frames()))
    key = tmp_path / "vehicle.key"
    key.write_text(KEY.hex() + "\n")
    key.chmod(0o600)
    r = subprocess.run([sys.executable, "-m", "landtools", "monitor", "--log", str(log), "--key-file", str(key)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "checked with the key): 1 accepted; refused: 1 mac, 1 freshness, 0 no-key, 1 layout" in r.stdout, r.stdout
    key.chmod(0o644)
    r = subprocess.run([sys.executable, "-m", "landtools", "monitor", "--log", str(log), "--key-file", str(key)],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "chmod 600" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    h = subprocess.run([sys.executable, "-m", "landtools", "monitor", "--help"], cwd=ROOT, capture_output=True,
                       text=True).stdout
    assert "--key-file" in h and "not on the bus" in " ".join(h.split())
