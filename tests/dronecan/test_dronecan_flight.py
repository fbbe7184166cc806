"""The scripted flight as a stock DroneCAN bus (tests/common/dronecan_flight.py), offline:
every transfer reassembled by the dronecan package carries the classic flight's values, and
build/replay --node-id (the node's own DroneCAN intake, no bus) lands it when the classic
flight lands: what tests/vcan/test_dronecan_peer.py then asserts on vcan0, here without the
VM's timing. `make test-dronecan`."""
import os
import subprocess

import pytest

dronecan = pytest.importorskip("dronecan")

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
REPLAY = os.environ.get("LANDD_REPLAY") or os.path.join(ROOT, "build", "replay")

import dronecan_flight  # tests/common (pyproject.toml pythonpath)
from landtools import candump, flight  # noqa: E402
from landtools.codec import Codec  # noqa: E402
from landtools.px4log import dronecan_bridge  # noqa: E402

MIN_PERIOD = 0.1
BACKUP_STEP = 0.05  # s: LANDD_NODE_BACKUP_STEP_US, the node's step when no Fix2 comes
NODE_ID = 42


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    codec = Codec()
    sched = dronecan_flight.build("normal", codec, min_period=MIN_PERIOD)
    d = tmp_path_factory.mktemp("dcflight")
    bus, out = d / "bus.log", d / "out.log"
    candump.write_file(bus, dronecan_flight.log_frames(sched))
    assert os.access(REPLAY, os.X_OK), f"{REPLAY} missing: make build/replay"
    r = subprocess.run([REPLAY, "--node-id", str(NODE_ID), "-o", str(out), str(bus)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return codec, sched, candump.read_file(out), r.stderr


def test_every_message_carries_the_classic_flights_values():
    codec = Codec()
    classic = flight.build("normal", 1.0, codec, min_period=MIN_PERIOD)
    dc = dronecan_flight.build("normal", codec, min_period=MIN_PERIOD)
    assert [tk.t for tk in dc.ticks] == [tk.t for tk in classic.ticks] and dc.events == classic.events
    pending, got = {}, []
    for tk in dc.ticks:
        for f in tk.frames:
            assert f.extended
            key = (f.id & 0x7F, (f.id >> 8) & 0xFFFF)
            pending.setdefault(key, []).append(dronecan.transport.Frame(f.id, f.data))
            if f.data[-1] & 0x40:   # end of transfer
                tr = dronecan.transport.Transfer()
                tr.from_frames(pending.pop(key))   # raises on a bad CRC or toggle
                got.append((tk.t, tr.source_node_id, tr.payload))
    assert not pending
    by = {}
    for t, src, m in got:
        by.setdefault(dronecan.get_dronecan_data_type(m).full_name, []).append((t, src, m))
    vel = [(tk.t, codec.decode(f.id, f.data)) for tk in classic.ticks for f in tk.frames if f.name == "local_velocity"]
    fix = by["uavcan.equipment.gnss.Fix2"]
    assert len(fix) == len(vel) == len(by["uavcan.equipment.air_data.StaticPressure"])
    for (t, v), (t2, src, m) in zip(vel, fix):
        assert t == t2 and src == dronecan_flight.GNSS and m.status == m.STATUS_3D_FIX
        assert list(m.ned_velocity) == pytest.approx([v["vx"], v["vy"], v["vz"]], abs=1e-6)
    thr = [codec.decode(f.id, f.data)["thrust"] for tk in classic.ticks for f in tk.frames if f.name == "thrust_status"]
    esc = by["uavcan.equipment.esc.RawCommand"]
    assert len(esc) == len(thr)
    for x, (_, src, m) in zip(thr, esc):
        assert src == dronecan_flight.AUTOPILOT and len(m.cmd) == dronecan_flight.N_ESC
        assert sum(m.cmd) / len(m.cmd) / 8191 == pytest.approx(x, abs=2e-4)
    arm = [codec.decode(f.id, f.data)["armed"] for tk in classic.ticks for f in tk.frames if f.name == "vehicle_status"]
    assert [m.status == m.STATUS_FULLY_ARMED for _, _, m in by["uavcan.equipment.safety.ArmingStatus"]] == \
        [bool(a) for a in arm]
    assert {0, 1} <= set(int(a) for a in arm)
    for name in ("uavcan.equipment.ahrs.RawIMU", "uavcan.equipment.range_sensor.Measurement"):
        assert by[name], f"no {name}"


def test_the_node_lands_and_disarms_the_dronecan_flight(flown):
    codec, sched, out, err = flown
    assert "0 rejected" in err, err
    ls = [(t / 1e6, s) for t, s in dronecan_bridge.land_states(out, os.path.join(ROOT, "dsdl", "landd"))]
    assert ls
    ev, stage, delay = sched.events, sched.nominal["stage"], sched.nominal["disarm"]
    late = MIN_PERIOD + BACKUP_STEP + flight.TICK_S

    def first(state, value, after):
        return next((t for t, s in ls if t >= after and s[state] == value), None)

    assert [s for t, s in ls if t <= ev["takeoff"]][-1]["landed"], "not landed on the pad"
    assert first("landed", False, ev["takeoff"]) - ev["takeoff"] <= 0.5 + late
    for t, s in ls:
        if ev["climb"] + late <= t <= ev["touchdown"]:
            assert not (s["ground_contact"] or s["maybe_landed"] or s["landed"] or s["disarm_request"]), (t, s)
    for k, state in enumerate(("ground_contact", "maybe_landed", "landed"), 1):
        dt = first(state, True, ev["touchdown"]) - ev["touchdown"]
        assert k * stage <= dt <= k * stage + late, f"{state} {dt:.3f} s after the touchdown"
    t_l = first("landed", True, ev["touchdown"])
    dr = [f.t for f in out if f.extended and (f.id >> 8) & 0xFFFF == 20871 and f.id & 0x7F == NODE_ID]
    assert len(dr) == 1, f"{len(dr)} DisarmRequests"
    assert delay <= dr[0] - t_l <= delay + late
