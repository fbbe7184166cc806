"""ulog2can / replay --transport dronecan (landtools/px4log/dronecan_bus.py, dronecan_bridge.py):
the stock DroneCAN bus built from a synthetic log's sensor topics, checked with the dronecan
package's own reassembly, and replayed offline."""
import math
import os
import subprocess
import sys
from collections import defaultdict

import numpy as np
import pytest

dronecan = pytest.importorskip("dronecan")

from landtools import candump  # noqa: E402
from landtools.frame import Frame  # noqa: E402
from landtools.px4log import agreement, convert, dronecan_bridge, dronecan_bus, frames, params, synth  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REPLAY = os.path.join(ROOT, "build", "replay")
SPEC = os.path.join(ROOT, "spec")

# converting a flight through the dronecan package takes seconds a message type: make test's
# tier, not make check's (issue 25 §4)
pytestmark = pytest.mark.slow


def _log(tmp_path, **kw):
    p = tmp_path / "s.ulg"
    tl = synth.flight(str(p), "1.14", sensors=True, **kw)
    return str(p), tl


@pytest.fixture(scope="module")
def stock(tmp_path_factory):
    """The synthetic flight's stock bus, converted and reassembled once for the module."""
    path, tl = _log(tmp_path_factory.mktemp("stock"))
    conv = convert.convert(path, transport="dronecan")
    return path, tl, conv, _transfers(conv.frames)


def _transfers(fr):
    """Every transfer of a frame list, reassembled by the dronecan package: [(t_us of the last
    frame, source node, transfer ID, priority, message)]; raises on any bad transfer."""
    pending, out = {}, []
    for f in fr:
        assert f.extended and 1 <= len(f.data) <= 8
        key = (f.id & 0x7F, f.id >> 8 & 0xFFFF)
        if f.data[-1] & 0x80:
            assert key not in pending, "a transfer started before the last one of its session ended"
            pending[key] = []
        pending[key].append(dronecan.transport.Frame(f.id, f.data))
        if f.data[-1] & 0x40:
            tr = dronecan.transport.Transfer()
            tr.from_frames(pending.pop(key))
            out.append((f.t_us, tr.source_node_id, tr.transfer_id, f.id >> 24, tr.payload))
    assert not pending
    return out


def test_bus_is_dronecans_own_transfers_from_the_usual_nodes(stock):
    path, tl, conv, trs = stock
    assert conv.transport == "dronecan" and conv.meta()["transport"] == "dronecan"
    assert [f.t_us for f in conv.frames] == sorted(f.t_us for f in conv.frames)
    by = defaultdict(list)
    for t, src, tid, prio, msg in trs:
        by[(src, msg._type.full_name)].append((t, tid, prio))
    ap, gnss, rng, imu = (dronecan_bus.AUTOPILOT, dronecan_bus.GNSS, dronecan_bus.RANGEFINDER, dronecan_bus.IMU)
    assert set(by) == {(ap, "uavcan.equipment.esc.RawCommand"), (ap, "uavcan.equipment.safety.ArmingStatus"),
                       (gnss, "uavcan.equipment.gnss.Fix2"), (gnss, "uavcan.equipment.air_data.StaticPressure"),
                       (gnss, "uavcan.equipment.air_data.StaticTemperature"),
                       (rng, "uavcan.equipment.range_sensor.Measurement"), (imu, "uavcan.equipment.ahrs.RawIMU")} | \
        {(n, "uavcan.protocol.NodeStatus") for n in (ap, gnss, rng, imu)}
    span = (conv.grid.t[-1] - conv.grid.t[0]) / 1e6
    for (src, name), xs in by.items():
        # each session's transfer ID counts up from 0 and wraps at 32
        assert [tid for _, tid, _ in xs] == [k % 32 for k in range(len(xs))], (src, name)
        assert len({p for _, _, p in xs}) == 1
    rate = {k: len(v) / span for k, v in by.items()}
    assert rate[(ap, "uavcan.equipment.esc.RawCommand")] == pytest.approx(dronecan_bus.ESC_RATE_HZ, rel=0.02)
    assert rate[(ap, "uavcan.equipment.safety.ArmingStatus")] == pytest.approx(dronecan_bus.ARMING_RATE_HZ, rel=0.05)
    assert rate[(imu, "uavcan.equipment.ahrs.RawIMU")] == pytest.approx(dronecan_bus.IMU_RATE_HZ, rel=0.02)
    assert rate[(gnss, "uavcan.equipment.gnss.Fix2")] == pytest.approx(5.0, rel=0.1)      # the log's 5 Hz
    assert rate[(gnss, "uavcan.protocol.NodeStatus")] == pytest.approx(1.0, abs=1.0 / span + 0.01)
    # RawCommand first (PX4 sends it at the highest priority), NodeStatus last
    assert by[(ap, "uavcan.equipment.esc.RawCommand")][0][2] == 0
    assert by[(gnss, "uavcan.protocol.NodeStatus")][0][2] == 31
    # Fix2 is a multi-frame transfer, its frames one after the other
    fix = [f for f in conv.frames if (f.id >> 8 & 0xFFFF) == 1063 and f.id & 0x7F == gnss]
    assert len(fix) > 5 * len(by[(gnss, "uavcan.equipment.gnss.Fix2")])


def test_bus_carries_the_logs_values(stock):
    path, tl, conv, trs = stock
    t0 = 10_000_000   # synth.flight's t0_us: log time of the timeline's 0
    armed_seen, checked = set(), 0
    bends = (tl.spool, tl.liftoff, tl.hover, tl.touchdown, tl.touchdown + 0.5)
    for t, src, tid, prio, msg in trs:
        s = (t - t0) / 1e6
        name = msg._type.full_name
        if name == "uavcan.equipment.gnss.Fix2" and 0.5 < s < tl.end - 0.5:
            assert msg.status == msg.STATUS_3D_FIX
            assert msg.ned_velocity[2] == pytest.approx(synth._vz(s - 0.0008, tl), abs=1e-6) or \
                abs(s - tl.liftoff) < 0.3 or abs(s - tl.hover) < 0.3 or abs(s - tl.descend) < 0.3 or \
                abs(s - tl.touchdown) < 0.3
            checked += 1
        if name == "uavcan.equipment.esc.RawCommand" and tl.arm + 0.1 < s < tl.disarm - 0.1 and \
                min(abs(s - b) for b in bends) > 0.05:
            mean = np.mean(list(msg.cmd))
            assert len(msg.cmd) == 4
            assert (mean - 1) / 8190 == pytest.approx(synth._thrust(s, tl), abs=0.02)
        if name == "uavcan.equipment.esc.RawCommand" and (s < tl.arm - 0.1 or s > tl.disarm + 0.1):
            assert list(msg.cmd) == [0, 0, 0, 0]          # disarmed: the ESCs are told to stop
        if name == "uavcan.equipment.safety.ArmingStatus" and abs(s - tl.arm) > 0.1 and abs(s - tl.disarm) > 0.1:
            want = msg.STATUS_FULLY_ARMED if tl.arm <= s < tl.disarm else msg.STATUS_DISARMED
            assert msg.status == want
            armed_seen.add(msg.status)
        if name == "uavcan.equipment.range_sensor.Measurement":
            assert msg.reading_type == msg.READING_TYPE_VALID_RANGE
    assert checked > 50 and armed_seen == {0, 255}


def test_a_rangefinder_without_signal_and_a_log_without_gnss(tmp_path):
    p = tmp_path / "n.ulg"
    synth.flight(str(p), "1.14", sensors=True, range_ok=False, omit=("sensor_gps",))
    conv = convert.convert(str(p), transport="dronecan")
    names = {m._type.full_name: m for *_, m in _transfers(conv.frames)}
    assert "uavcan.equipment.gnss.Fix2" not in names
    assert any("no Fix2" in n for n in conv.notes)
    m = names["uavcan.equipment.range_sensor.Measurement"]
    assert m.reading_type == m.READING_TYPE_UNDEFINED     # uavcannode: signal quality 0


def _pwm_log(tmp_path, others, first_zero=False):
    """A log without actuator_motors: a quad's PWM outputs (PWM_MAIN_MIN..MAX), then the
    channels `others(armed)` gives; with first_zero the first sample is 0 on every channel (the
    outputs not yet driven, as a SITL log starts)."""
    from landtools.px4log.ulogwriter import ULogWriter
    tl = synth.Timeline()
    ao = [("actuator_outputs", [("uint64_t", "timestamp"), ("uint32_t", "noutputs"), ("float", 16, "output")])]
    w = ULogWriter(10_000_000)
    w.info("ver_sw_release", 0x010E00FF, "uint32_t")
    w.param("PWM_MAIN_MIN", 1100.0)
    w.param("PWM_MAIN_MAX", 2000.0)
    w.topic(*ao[0])
    w.topic("actuator_armed", [("uint64_t", "timestamp"), ("bool", "armed")])
    for k in range(0, 160):
        s = k * 0.1
        th = synth._thrust(s, tl)
        armed = tl.arm <= s < tl.disarm
        pwm = 1100.0 + 900.0 * th if armed else 900.0
        out = [pwm] * 4 + others(armed)
        if first_zero and k == 0:
            out = [0.0] * len(out)
        w.data("actuator_outputs", {"timestamp": 10_000_000 + int(s * 1e6), "noutputs": len(out),
                                    "output": out + [0.0] * (16 - len(out))})
        w.data("actuator_armed", {"timestamp": 10_000_000 + int(s * 1e6), "armed": tl.arm <= s < tl.disarm})
    q = w.save(str(tmp_path / "ao.ulg"))
    L = convert.Log(q)
    from landtools.px4log.inputs import Series
    arm = L.topic("actuator_armed")
    bus = dronecan_bus.build(L, 10_000_000, 10_000_000 + int(15.9e6), armed=Series.of(arm.t, arm.need("armed")))
    cmds = [(t, m) for t, _, _, _, m in _transfers(bus.frames) if m._type.full_name.endswith("RawCommand")]
    return tl, bus, cmds


@pytest.mark.parametrize("others, first_zero", [
    (lambda armed: [1500.0], False),                                   # a servo held at its trim
    (lambda armed: [1500.0 if armed else 900.0] * 2, True),            # SITL: undriven channels
], ids=["servo", "sitl"])
def test_pwm_outputs_stand_in_for_actuator_motors(tmp_path, others, first_zero):
    """The motors' commands as fractions of the PWM range; a channel held at its trim, or one
    that only switches from its disarmed level to 1500 when armed, is not a motor, nor does a
    first sample of 0 (outputs not yet driven) hide the quad's four."""
    tl, bus, cmds = _pwm_log(tmp_path, others, first_zero)
    assert cmds and all(len(m.cmd) == 4 for _, m in cmds)
    hover = [m for t, m in cmds if tl.hover + 0.2 < (t - 10_000_000) / 1e6 < tl.touchdown - 0.2]
    assert hover and all((np.mean(list(m.cmd)) - 1) / 8190 == pytest.approx(0.55, abs=0.06) for m in hover)
    assert any("actuator_outputs" in n for n in bus.notes)


def test_the_bridge_reads_the_bindings_as_the_spec_says():
    """A Fix2 without a 3D fix is no velocity; RawCommand's mean over the ESCs present / 8191;
    ArmingStatus and the profile's stand-ins (spec/dronecan.yaml)."""
    tf = []

    def send(t, msg, src):
        tr = dronecan.transport.Transfer(payload=msg, source_node_id=src, transfer_id=len(tf) % 32)
        tf.extend(Frame(f.message_id, bytes(f.bytes), t, extended=True) for f in tr.to_frames())

    T = dronecan.TYPENAMES
    fix = T["uavcan.equipment.gnss.Fix2"]()
    fix.ned_velocity = [1.0, -2.0, 0.5]
    fix.status = fix.STATUS_2D_FIX
    send(1000, fix, 125)
    fix.status = fix.STATUS_3D_FIX
    send(2000, fix, 125)
    cmd = T["uavcan.equipment.esc.RawCommand"]()
    cmd.cmd = [8191, 0, 4095]
    send(3000, cmd, 1)
    arm = T["uavcan.equipment.safety.ArmingStatus"]()
    arm.status = arm.STATUS_FULLY_ARMED
    send(4000, arm, 1)
    got, refused, unbound = dronecan_bridge.decode_bus(tf, dronecan_bridge.load_bindings(SPEC))
    assert refused == 0 and unbound == 0
    by = [(t, g, v) for t, _, g, v in got]
    (_, g0, v0), (_, g1, v1) = [x for x in by if x[1] == "local_velocity"]
    assert math.isnan(v0["vx"]) and v0["v_xy_valid"] == 0 and v0["v_z_valid"] == 0
    assert (v1["vx"], v1["vy"], v1["vz"], v1["z_deriv"], v1["v_xy_valid"]) == (1.0, -2.0, 0.5, 0.5, 1.0)
    thrust = [v for _, g, v in by if g == "thrust_status"][0]
    assert thrust["thrust"] == pytest.approx((8191 + 0 + 4095) / 3 / 8191)
    vs = [v for _, g, v in by if g == "vehicle_status"][0]
    assert vs["armed"] == 1.0 and vs["climb_rate_control"] == 1.0 and vs["vehicle_type"] == 1.0
    # a transfer whose CRC is broken is refused, as the node's transport would
    bad = list(tf[:-1])
    i = next(k for k, f in enumerate(bad) if (f.id >> 8 & 0xFFFF) == 1063)
    bad[i] = Frame(bad[i].id, bytes([bad[i].data[0] ^ 0xFF]) + bad[i].data[1:], bad[i].t_us, extended=True)
    _, refused, _ = dronecan_bridge.decode_bus(bad, dronecan_bridge.load_bindings(SPEC))
    assert refused == 1


def test_ulog2can_writes_a_candump_log_of_extended_frames(tmp_path):
    path, _ = _log(tmp_path)
    out = tmp_path / "bus.log"
    r = subprocess.run([sys.executable, "-m", "landtools", "ulog2can", path, "-o", str(out), "--transport",
                        "dronecan", "-q"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    lines = out.read_text().splitlines()
    assert lines and all(ln.split()[2].index("#") == 8 for ln in lines)
    back = candump.read_file(str(out))
    assert all(f.extended for f in back) and len(_transfers(back)) > 1000


def test_offline_replay_of_the_stock_bus_lands_and_takes_off(tmp_path, stock):
    """The synthetic flight as a stock DroneCAN bus, through the offline harness: the take-off
    and the landing as PX4 logged them, within the GNSS' 200 ms."""
    if not os.path.exists(REPLAY):
        r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    path, tl, conv, _ = stock
    enc = frames.Encoders()
    given, how, extra = dronecan_bridge.harness_inputs(conv, enc, REPLAY)
    assert how
    d = tmp_path / "r"
    d.mkdir()
    candump.write_file(str(d / "in.log"), given)
    params.write_qgc(str(d / "in.params"), conv.params)
    r = subprocess.run([REPLAY, "--vehicle", conv.profile.vehicle, "--params", str(d / "in.params"), *extra,
                        "-o", str(d / "out.log"), str(d / "in.log")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    tracks = agreement.read_our_tracks(str(d / "out.log"))
    t0 = conv.grid.start_us
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    takeoff, landing = [(t - t0) / 1e6 for t, _ in ch]
    assert tl.spool < takeoff < tl.liftoff
    assert tl.touchdown < landing < tl.touchdown + 0.5 + 1.0 + 0.3


def test_land_state_published_on_dronecan_is_compared_too():
    """A harness whose outputs are landd.LandState transfers (the node's DroneCAN side): the
    replay's tracks come from them when no classic land_state frame is there."""
    dronecan.load_dsdl(os.path.join(ROOT, "dsdl", "landd"))
    T = dronecan.TYPENAMES["landd.LandState"]
    fr = []
    for k, (t, landed) in enumerate([(1000, 1), (2000, 0), (3000, 1)]):
        m = T()
        m.landed = m.maybe_landed = m.ground_contact = landed
        tr = dronecan.transport.Transfer(payload=m, source_node_id=42, transfer_id=k)
        fr += [Frame(f.message_id, bytes(f.bytes), t, extended=True) for f in tr.to_frames()]
    tracks = agreement.our_tracks(fr)
    assert [(t, v) for t, v in tracks["landed"].changes(0, 4000)] == [(2000, 0), (3000, 1)]
    with pytest.raises(ValueError):
        agreement.our_tracks(fr[:0])


def test_the_nodes_dronecan_intake_decides_as_the_bindings_read_here(tmp_path, stock):
    """The harness reading the DroneCAN bus itself (--node-id: runtime/node's intake, the
    generated decoders) and the same bus read through the bindings here as classic frames give
    the same landed and ground-contact timelines, within one backup step."""
    if not os.path.exists(REPLAY):
        r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    assert dronecan_bridge.harness_has_dronecan(REPLAY)
    path, tl, conv, _ = stock
    classic, _ = dronecan_bridge.to_classic(conv.frames, frames.Encoders(), SPEC)
    params.write_qgc(str(tmp_path / "in.params"), conv.params)
    got = {}
    for name, fr, extra in (("node", conv.frames, ["--node-id", "100"]), ("bridge", classic, [])):
        candump.write_file(str(tmp_path / f"{name}.log"), fr)
        r = subprocess.run([REPLAY, "--vehicle", conv.profile.vehicle, "--params", str(tmp_path / "in.params"),
                            *extra, "-o", str(tmp_path / f"{name}.out"), str(tmp_path / f"{name}.log")],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        got[name] = agreement.read_our_tracks(str(tmp_path / f"{name}.out"))
    t0, t1 = conv.grid.start_us, int(conv.grid.t[-1])
    for s in ("landed", "maybe_landed", "ground_contact"):
        a, b = (got[k][s].changes(t0, t1) for k in ("node", "bridge"))
        assert [v for _, v in a] == [v for _, v in b] and a, s
        assert all(abs(x - y) <= 50_000 for (x, _), (y, _) in zip(a, b)), (s, a, b)
    # without --node-id the node reads none of it: nothing steps it, landed never changes
    r = subprocess.run([REPLAY, "--vehicle", conv.profile.vehicle, "-o", str(tmp_path / "off.out"),
                        str(tmp_path / "node.log")], capture_output=True, text=True)
    assert r.returncode == 0
    off = agreement.read_our_tracks(str(tmp_path / "off.out"))
    assert off["landed"].changes(t0, t1) == []
