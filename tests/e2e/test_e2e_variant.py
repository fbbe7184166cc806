"""The E2E variant spec (tests/e2e/make_spec.py) through the generator and the Python side:
the DBC names the protection's fields where the C tables put them, the player protects
every frame the spec marks, and landtools/e2e.py agrees with the profile's check
value and with itself as receiver. The C side is tests/e2e/test_node_e2e.c; both meet on a
real bus in tests/vcan/test_e2e.py."""
import os
import re
from pathlib import Path

import pytest

from landtools import e2e, flight, spec as landspec
from landtools.codec import Codec

import paths  # tests/common: the checkout's build/, or an edited copy's

ROOT = Path(__file__).resolve().parents[2]

BUILD = Path(os.environ.get("BUILD") or paths.BUILD)
VARIANT = BUILD / "e2e"


@pytest.fixture(scope="module")
def variant():
    spec, gen = VARIANT / "spec", VARIANT / "gen"
    assert (gen / "landd.dbc").is_file(), f"{gen}: not generated (make e2e-gen)"
    return spec, gen


def test_crc8_sae_j1850_check_value():
    # The catalogue check value of CRC-8/SAE-J1850 over "123456789".
    assert e2e.crc8_j1850(b"123456789") ^ e2e.XOR_OUT == 0x4B


def test_generated_tables_and_dbc_agree_with_the_spec(variant):
    spec, gen = variant
    loaded = landspec.load(gen / "landd.dbc", spec)
    cfgs = loaded.e2e
    assert set(cfgs) == {"distance", "angular_rate", "acceleration", "thrust_status", "vehicle_status",
                         "land_state", "disarm"}
    c_tables = (gen / "landd_frames.c").read_text()
    db = loaded.db
    for name, c in cfgs.items():
        row = re.search(r"static const landd_e2e_config_t e2e_%s = \{0x([0-9A-F]{4})u, \w+, (\d+)u, (\d+)u, (\d+)u, "
                        r"(\d+)u\};" % name, c_tables)
        assert row, f"no C E2E config for {name}"
        assert (int(row[1], 16), int(row[2]), int(row[3]), int(row[4]), int(row[5])) == \
            (c.data_id, c.crc_byte, c.counter_byte, c.counter_shift, c.max_delta)
        m = db.get_message_by_name(name)
        sig = {s.name: s for s in m.signals}
        assert (sig["e2e_crc"].start, sig["e2e_crc"].length) == (8 * c.crc_byte, 8)
        assert (sig["e2e_counter"].start, sig["e2e_counter"].length) == (8 * c.counter_byte + c.counter_shift, 4)
        assert m.length == c.length
    assert "local_velocity" not in cfgs and "e2e_crc" not in {s.name for s in db.get_message_by_name(
        "local_velocity").signals}


def test_shipped_spec_protects_nothing_and_the_player_leaves_frames_alone():
    codec = Codec()
    assert codec.e2e == {}
    sched = flight.build("bad_frames", 4.0, codec)
    before = [(f.id, f.data) for tk in sched.ticks for f in tk.frames]
    flight.protect(sched.ticks, codec)
    assert [(f.id, f.data) for tk in sched.ticks for f in tk.frames] == before


def test_the_player_protects_every_marked_frame_in_sequence(variant):
    spec, gen = variant
    codec = Codec(landspec.load(gen / "landd.dbc", spec))
    sched = flight.build("bad_frames", 4.0, codec)  # its out-of-range frames are protected too
    rx = {n: e2e.Receiver(c) for n, c in codec.e2e.items()}
    seen = {n: 0 for n in rx}
    for tk in sched.ticks:
        for f in tk.frames:
            if f.name not in rx or f.rtr or len(f.data) != rx[f.name].cfg.length:
                continue
            status = rx[f.name].receive(f.data)
            assert status == (e2e.INITIAL if seen[f.name] == 0 else e2e.OK), (f.name, seen[f.name], status)
            seen[f.name] += 1
    assert all(seen[n] > 10 for n in ("distance", "angular_rate", "acceleration", "thrust_status",
                                      "vehicle_status")), seen


def test_python_receiver_refuses_what_the_profile_refuses():
    cfg = e2e.Config(data_id=0x0105, length=8, crc_byte=7, counter_byte=6, counter_shift=0, max_delta=2)
    frames = [cfg.protect(bytes(8), c) for c in range(15)]
    rx = e2e.Receiver(cfg)
    assert rx.receive(frames[0]) == e2e.INITIAL
    assert rx.receive(frames[0]) == e2e.REPEATED
    assert rx.receive(frames[2]) == e2e.OK_SOME_LOST and rx.lost == 1
    assert rx.receive(frames[1]) == e2e.WRONG_SEQUENCE          # reordered: backwards
    assert rx.receive(frames[6]) == e2e.WRONG_SEQUENCE          # 3 lost: more than max_delta
    assert rx.receive(frames[3]) == e2e.OK                      # the refused ones taught nothing
    bad = bytearray(frames[4])
    bad[0] ^= 1
    assert rx.receive(bytes(bad)) == e2e.WRONG_CRC
    other = e2e.Config(0x0102, 8, 7, 6, 0, 2)
    assert rx.receive(other.protect(bytes(8), 4)) == e2e.WRONG_CRC   # another data ID
    fifteen = bytearray(frames[4])
    fifteen[6] = 0x0F
    fifteen[7] = cfg.crc(bytes(fifteen))
    assert rx.receive(bytes(fifteen)) == e2e.BAD_COUNTER
    assert rx.receive(frames[4]) == e2e.OK
