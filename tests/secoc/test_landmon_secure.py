"""landmon's count of secured-set refusals by cause (landtools/monitor.py SecureWatch) is the
node's own, for every cause a listener can see: the same frames go to the node's C
(tests/secoc/secure_node_harness.c, 1 ms apart) and, with what the node sent in answer, to
the monitor; the node's end-of-run counts and the monitor's must agree. The node's counts
are not on the bus (node_status has no spare field), so this is what landmon shows."""
import os
import struct
import subprocess
import zlib
from pathlib import Path

import pytest

from landtools import monitor, secure, spec as landspec
from landtools.commands import key as key_cmd

ROOT = Path(__file__).resolve().parents[2]
HARNESS = os.environ.get("SECURE_HARNESS", str(ROOT / "build" / "tests" / "secure_node_harness"))
SPEC = landspec.load()
PP = SPEC.param_protocol
LAY = secure.layouts(PP)
PARAM = "COM_DISARM_LAND"


def request(seq, value=2.0):
    i = list(SPEC.params).index(PARAM)
    return struct.pack("<BBBBf", PP["ops"]["set"], seq, i, zlib.crc32(PARAM.encode()) & 0xFF, value)


def auth(key, payload, fv, key_id=None):
    lay = LAY["set_request"]
    a = secure.auth_frame(key, lay, PP["request"], payload, fv)
    return a if key_id is None else bytes([key_id]) + a[1:]


def flip(b, i):
    b = bytearray(b)
    b[i] ^= 0x01
    return bytes(b)


def run(store, frames, key):
    """frames through the node (its counts) and the monitor (with the node's answers)."""
    assert os.access(HARNESS, os.X_OK), f"{HARNESS} missing: make test-secoc builds it"
    p = subprocess.Popen([HARNESS, str(store)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    mon = monitor.Monitor(SPEC, key=key)
    for n, (fid, data) in enumerate(frames, start=1):
        t = n * 0.001
        p.stdin.write(f"{fid:X} {data.hex()}\n")
        p.stdin.flush()
        mon.feed(t, fid, data)
        line = p.stdout.readline().strip()
        for item in ([] if line == "-" else line.split()):
            i, h = item.split(":")
            mon.feed(t, int(i, 16), bytes.fromhex(h))
    out, err = p.communicate(timeout=10)
    w = out.split()
    node = {w[i]: int(float(w[i + 1])) for i in range(0, len(w), 2)}
    return node, mon.view(1.0).secure


@pytest.fixture
def keyed(tmp_path):
    k = tmp_path / "vehicle.key"
    assert key_cmd.main(["generate", str(k)]) == 0
    store = tmp_path / "node.keystore"
    assert key_cmd.main(["provision", str(k), "--key-id", "1", "--key-store", str(store)]) == 0
    return secure.read_key(k), store


def test_the_spec_secures_sets():
    assert LAY is not None, "spec/frames.yaml param_protocol.secure: these tests are of the shipped secured sets"


def test_landmon_counts_each_refusal_as_the_node_does(keyed, tmp_path):
    key, store = keyed
    other = bytes(range(16))
    a, b, c, e, f, g, h, i = (request(s) for s in (1, 2, 3, 5, 6, 7, 8, 9))
    frames = [
        (PP["request"], a), (LAY["set_request"].auth_id, auth(key, a, 1)),                 # accepted
        (PP["request"], a), (LAY["set_request"].auth_id, auth(key, a, 1)),                 # replayed: freshness
        (PP["request"], b), (LAY["set_request"].auth_id, flip(auth(key, b, 2), 5)),        # a MAC bit: mac
        (PP["request"], b), (LAY["set_request"].auth_id, auth(key, b, 2)),                 # accepted
        (PP["request"], c), (LAY["set_request"].auth_id, auth(key, c, 3, key_id=2)),       # another key ID: no_key
        (LAY["set_request"].auth_id, auth(key, c, 3)),                                     # alone: layout
        (PP["request"], request(4)), (PP["request"], e),                                   # unpaired: layout
        (LAY["set_request"].auth_id, auth(key, e, 3)),                                     # accepted
        (PP["request"], f), (LAY["set_request"].auth_id, auth(key, f, 3 + 70000)),         # far ahead: freshness
        (PP["request"], g), (LAY["set_request"].auth_id, auth(key, g, 4)[:-1]),            # truncated: layout
        (PP["request"], h), (LAY["set_request"].auth_id, auth(other, h, 4)),               # wrong key: mac
        (PP["request"], flip(i, 4)), (LAY["set_request"].auth_id, auth(key, i, 4)),        # a payload bit: mac
        (PP["request"], i), (LAY["set_request"].auth_id, flip(auth(key, i, 4), 1)),        # a freshness bit
        (PP["request"], i), (LAY["set_request"].auth_id, auth(key, i, 5)),                 # accepted
    ]
    node, seen = run(store, frames, key)
    assert node["accepted"] == 4 and node["store"] == 0, node
    for cause in monitor.SECURE_CAUSES:
        assert seen[cause] == node[cause], (cause, node, seen)
    assert seen["accepted"] == node["accepted"] and seen["keyed"]
    assert all(node[c] > 0 for c in monitor.SECURE_CAUSES), node


def test_a_node_without_a_key_counted_from_its_replies(tmp_path, keyed):
    key, _ = keyed
    a = request(1)
    frames = [(PP["request"], a), (LAY["set_request"].auth_id, auth(key, a, 1))]
    node, seen = run(tmp_path / "no.keystore", frames, None)     # neither the node nor landmon has a key
    assert node["no_key"] == 1 and node["layout"] == 0, node  # one refused set, counted once
    for cause in monitor.SECURE_CAUSES:
        assert seen[cause] == node[cause], (cause, node, seen)
    assert not seen["keyed"] and seen["signed"] == 1
