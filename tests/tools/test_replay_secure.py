"""build/replay attaches the spec's secured sets as build/landd does (docs/security.md): a
logged set request with its authentication frame is refused without a key (no_key, the reply
the node sends written to -o), never applied, and the authentication frame is judged by
param_secure rather than counted as an input frame of unknown ID."""
import re
import struct
import subprocess
import sys
import zlib

from paths import BUILD, ROOT

from landtools.spec import load

PARAM = "COM_DISARM_LAND"


def _flight(tmp_path):
    log = tmp_path / "in.log"
    subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", "normal", "-o", str(log)],
                   cwd=ROOT, check=True, capture_output=True)
    return log


def _line(t_us, can_id, data):
    return f"({t_us // 1000000:010d}.{t_us % 1000000:06d}) vcan0 {can_id:03X}#{data.hex().upper()}"


def _with_set(log, out, value):
    """log with a set of PARAM to value (and its authentication frame, signed with a key the
    node does not hold) inserted near the start, time order kept."""
    spec = load()
    pp = spec.param_protocol
    index = list(spec.params).index(PARAM)
    req = struct.pack("<BBBBf", pp["ops"]["set"], 7, index, zlib.crc32(PARAM.encode()) & 0xFF, value)
    lay = pp["secure"]["set_request"]
    auth = bytes([lay["key_id"]]) + (1).to_bytes(lay["freshness_bits"] // 8, "little")
    auth += b"\x5a" * (lay["mac_bits"] // 8)
    lines = log.read_text().splitlines()
    t0 = int(float(lines[0][1:18]) * 1e6) + 500000
    extra = [_line(t0, pp["request"], req), _line(t0 + 1000, lay["auth_id"], auth)]
    merged = sorted(lines + extra, key=lambda s: float(s[1:18]))
    out.write_text("\n".join(merged) + "\n")
    return pp


def _replay(log, out):
    r = subprocess.run([str(BUILD / "replay"), "-o", str(out), str(log)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stderr


def test_a_logged_set_is_refused_for_want_of_a_key_and_not_applied(tmp_path):
    log = _flight(tmp_path)
    base_out = tmp_path / "base.out"
    base_err = _replay(log, base_out)
    edited = tmp_path / "set.log"
    pp = _with_set(log, edited, 0.0)
    out = tmp_path / "set.out"
    err = _replay(edited, out)
    # The authentication frame is not an input frame of unknown ID: the rejected count stays.
    rej = re.compile(r"frames \((\d+) rejected\)")
    assert rej.search(err).group(1) == rej.search(base_err).group(1), (base_err, err)
    assert re.search(r"secured sets: 0 accepted; refused: 0 mac, 0 freshness, 1 no-key, ", err), err
    replies = [l for l in out.read_text().splitlines() if f" {pp['reply']:03X}#" in l]
    assert len(replies) == 1, replies
    status = bytes.fromhex(replies[0].split("#")[1])[3]
    assert status == pp["status"]["no_key"], replies
    # Nothing applied: every other frame the node sent is what it sends without the set.
    rest = [l for l in out.read_text().splitlines() if l not in replies]
    assert rest == base_out.read_text().splitlines()
