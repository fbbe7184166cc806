"""landtools.secure.OutputVerifier, the consumer of landd's secured outputs, on the worked
example's spec (tests/secoc/make_spec.py, docs/security.md): the freshness window, the
resynchronisation from truncated bits (disarm carries 8 of 32), MAC, key ID and layout
refusals, and that a refused frame moves nothing. landd's own C signing is checked against
it on a real bus (tests/vcan/test_secure_out.py) and in tests/node/test_secure_out.c; here
the frames are made with landtools.secure.auth_frame, whose CMAC the `cryptography`
package computes. Also: the lines docs/security.md shows are the lines the variant adds."""
import os

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import make_spec  # beside this file: pytest puts its folder on the path

from landtools import secure  # noqa: E402

KEY = bytes(range(16))
OTHER = bytes(range(1, 17))


@pytest.fixture
def frames_yaml():
    with open(os.path.join(ROOT, "spec", "frames.yaml"), encoding="utf-8") as f:
        return yaml.safe_load(make_spec.edit(f.read()))


def outs(frames_yaml):
    o = secure.secured_outputs(frames_yaml)
    return {v.name: v for v in o.values()}


def disarm(o, fv, key=KEY, payload=b"\x01\x07"):
    return o.frame_id, payload + secure.auth_frame(key, o.lay, o.frame_id, payload, fv)


def land_state(o, fv, key=KEY, payload=bytes(range(8))):
    return [(o.frame_id, payload), (o.lay.auth_id, secure.auth_frame(key, o.lay, o.frame_id, payload, fv))]


def feed(v, frames):
    return [x for fid, d in frames for x in v.feed(fid, d)]


def test_the_shipped_spec_secures_no_output_and_the_worked_example_secures_both():
    with open(os.path.join(ROOT, "spec", "frames.yaml"), encoding="utf-8") as f:
        assert secure.secured_outputs(yaml.safe_load(f)) == {}
    with open(os.path.join(ROOT, "spec", "frames.yaml"), encoding="utf-8") as f:
        got = outs(yaml.safe_load(make_spec.edit(f.read())))
    assert set(got) == {"land_state", "disarm"} and got["disarm"].in_frame and not got["land_state"].in_frame


def test_docs_show_the_very_lines_the_example_adds():
    with open(os.path.join(ROOT, "docs", "security.md"), encoding="utf-8") as f:
        doc = f.read()
    for line in make_spec.LINES.values():
        assert "\n    " + line + "\n" in doc, f"docs/security.md does not show {line.strip()!r}"


def test_every_fresh_frame_is_accepted_across_the_truncated_counters_wrap(frames_yaml):
    o = outs(frames_yaml)
    v = secure.OutputVerifier(KEY, frames_yaml)
    for fv in range(1, 600, 3):      # disarm carries 8 bits: wraps twice, resynchronised each time
        (r,) = v.feed(*disarm(o["disarm"], fv))
        assert r.accepted and r.fv == fv, (fv, r)
    rs = feed(v, land_state(o["land_state"], 1) + land_state(o["land_state"], 40000))
    assert [r.accepted for r in rs] == [True, True] and rs[1].fv == 40000
    assert v.counts["accepted"] == len(range(1, 600, 3)) + 2


def test_refusals_by_cause_and_none_moves_the_freshness(frames_yaml):
    o = outs(frames_yaml)
    d, ls = o["disarm"], o["land_state"]
    v = secure.OutputVerifier(KEY, frames_yaml)
    assert v.feed(*disarm(d, 10))[0].accepted
    cases = [
        ("another key", [disarm(d, 11, key=OTHER)], "mac"),
        ("replayed", [disarm(d, 10)], "freshness"),
        # an older value reads, from 8 bits, as one 255 ahead: within the window, so the MAC
        # over that full value is what refuses it (as SecOC's receiver does)
        ("older", [disarm(d, 9)], "mac"),
        ("beyond the window", [disarm(d, 10 + 256)], "freshness"),   # 8 bits, window 255
        ("payload bit", [(d.frame_id, b"\x03\x07" + disarm(d, 11)[1][2:])], "mac"),
        ("MAC bit", [(d.frame_id, disarm(d, 11)[1][:-1] + bytes([disarm(d, 11)[1][-1] ^ 1]))], "mac"),
        ("key ID", [(d.frame_id, disarm(d, 11)[1][:2] + b"\x07" + disarm(d, 11)[1][3:])], "no_key"),
        ("bare (no key on the node)", [(d.frame_id, b"\x01\x07")], "layout"),
        ("truncated", [(d.frame_id, disarm(d, 11)[1][:-1])], "layout"),
    ]
    for what, frames, cause in cases:
        rs = feed(v, frames)
        assert len(rs) == 1 and not rs[0].accepted and rs[0].cause == cause, (what, rs)
        assert v.last["disarm"] == 10, what
    assert v.feed(*disarm(d, 11))[0].accepted
    assert v.feed(*land_state(ls, 5)[1])[0].cause == "layout"       # an authentication frame alone
    rs = feed(v, [land_state(ls, 5)[0], land_state(ls, 6)[0]])        # a payload never authenticated
    assert [r.cause for r in rs] == ["layout"]
    assert [r.cause for r in v.flush()] == ["layout"]
    rs = feed(v, land_state(ls, 0x1000000 + 5))                       # past the window: refused
    assert not rs[0].accepted
    assert v.feed(0x100, bytes(8)) == []                              # not a secured output's


def test_a_restarted_consumer_with_its_saved_state_refuses_the_old_frames(frames_yaml):
    o = outs(frames_yaml)
    v = secure.OutputVerifier(KEY, frames_yaml)
    old = feed(v, land_state(o["land_state"], 7))
    assert old[0].accepted
    again = secure.OutputVerifier(KEY, frames_yaml, last=dict(v.last))
    assert feed(again, land_state(o["land_state"], 7))[0].cause == "freshness"
    assert feed(again, land_state(o["land_state"], 8))[0].accepted


def test_a_key_store_with_output_reserves_is_read_and_reprovisioning_keeps_them(tmp_path):
    """The node writes version 2 of the key slot once outputs are secured: landtools key
    provision must read it, and provisioning the same key again keeps every counter."""
    kf = tmp_path / "vehicle.key"
    kf.write_text(KEY.hex() + "\n")
    kf.chmod(0o600)
    store = tmp_path / "landd.key"
    blob = secure.encode_slot(KEY, 1, 9, 70, [65, 129])
    assert len(blob) == secure.BLOB_LEN + 1 + 8 and blob[4] == secure.BLOB_VERSION_OUT
    assert secure.decode_slot(blob) == (KEY, 1, 9, 70) and secure.out_reserves(blob) == [65, 129]
    damaged = bytearray(blob)
    damaged[32] = 3                                          # a count the length does not hold
    assert secure.decode_slot(bytes(damaged)) is None
    store.write_bytes(blob)
    store.chmod(0o600)
    secure.provision(kf, 1, store)
    assert store.read_bytes() == blob
    assert secure.encode_slot(KEY, 1, 9, 70) == secure.encode_slot(KEY, 1, 9, 70, [])   # version 1 unchanged
