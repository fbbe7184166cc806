"""landmon on a DroneCAN bus (landtools/dronecan_rx.py, landtools/monitor.py): every frame
here is built and split by the `dronecan` package (as landtools/px4log/dronecan_bus.py
builds a stock vehicle's bus), so the CAN ID fields, tail bytes, CRCs and payloads are the
package's, not the monitor's own idea of them."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from landtools import dronecan_rx, monitor, spec as landspec

import paths  # tests/common: the checkout's spec/, or an edited copy's

import dronecan  # a dependency of landtools (pyproject.toml)
SPEC = landspec.load()
ROOT = Path(__file__).resolve().parents[2]
DSDL = paths.SPEC.parent / "dsdl" if (paths.SPEC.parent / "dsdl").is_dir() else ROOT / "dsdl"
if "landd.LandState" not in dronecan.TYPENAMES:
    dronecan.load_dsdl(*[str(d) for d in sorted(DSDL.iterdir()) if d.is_dir()])
T = dronecan.TYPENAMES
BINDINGS = yaml.safe_load((paths.SPEC / "dronecan.yaml").read_text())


def frames(msg, node, tid=0, prio=16, dest=None, request=None):
    """[(can_id, data)] of one transfer, as the dronecan package splits it."""
    kw = {}
    if dest is not None:
        kw = dict(dest_node_id=dest, service_not_message=True, request_not_response=request)
    tr = dronecan.transport.Transfer(payload=msg, source_node_id=node, transfer_id=tid, transfer_priority=prio, **kw)
    return [(f.message_id, bytes(f.bytes)) for f in tr.to_frames()]


def feed_all(m, t, fs):
    return [m.feed(t, cid, data, True) for cid, data in fs]


def decoder():
    return dronecan_rx.Decoder(SPEC.spec_dir, SPEC.states, SPEC.conditions, SPEC.groups)


def run(d, fs, t=1.0):
    infos = [d.feed(t, cid, data) for cid, data in fs]
    return infos, infos[-1].transfer


def feeds(tr, name):
    return next(f for f in tr.fields if f.name == name).feeds


def test_can_id_and_tail_byte_fields():
    d = decoder()
    fix = frames(T["uavcan.equipment.gnss.Fix2"](status=3), 125, tid=30, prio=1)
    infos, tr = run(d, fix)
    assert len(fix) > 2
    for k, info in enumerate(infos):
        assert (info.id.priority, info.id.service, info.id.type_id, info.id.source) == (1, False, 1063, 125)
        assert (info.tail.start, info.tail.end) == (k == 0, k == len(fix) - 1)
        assert info.tail.toggle == k % 2 and info.tail.transfer_id == 30
    assert "prio 1 msg 1063 src 125 tail start toggle 0 tid 30" == infos[0].text()
    assert (tr.type_name, tr.frames, tr.transfer_id) == ("uavcan.equipment.gnss.Fix2", len(fix), 30)
    # a service request: type, request flag, source and destination
    req = frames(T["uavcan.protocol.GetNodeInfo"].Request(), 10, tid=3, prio=30, dest=100, request=True)
    infos, tr = run(d, req)
    i = infos[0].id
    assert (i.priority, i.service, i.type_id, i.request, i.source, i.dest) == (30, True, 1, True, 10, 100)
    assert tr.title() == "request uavcan.protocol.GetNodeInfo (1) 10->100"
    resp = frames(T["uavcan.protocol.GetNodeInfo"].Response(name="org.landd.detector"), 100, tid=3, dest=10,
                  request=False)
    infos, tr = run(d, resp)
    assert infos[0].id.request is False and tr.frames == len(resp) > 1
    assert any(f.name == "name" and f.value == "org.landd.detector" for f in tr.fields)
    # an anonymous message: no source, the discriminator
    a = dronecan_rx.parse_id(16 << 24 | 0x1234 << 10 | 1 << 8)
    assert (a.source, a.service, a.type_id, a.discriminator) == (0, False, 1, 0x1234)


def test_bound_fields_with_the_signals_they_feed():
    """Fix2 (multi-frame, reassembled with its CRC): the bound fields by name, each with the
    signal it feeds in the signal's unit; without a 3D fix the velocities are not available."""
    d = decoder()
    _, tr = run(d, frames(T["uavcan.equipment.gnss.Fix2"](status=3, ned_velocity=[0.5, -0.25, 1.5]), 125))
    assert tr.bound == ["gnss_velocity"]
    assert [f.name for f in tr.fields] == ["ned_velocity[0]", "ned_velocity[1]", "ned_velocity[2]", "status"]
    assert feeds(tr, "ned_velocity[0]") == ["local_velocity.vx = 0.5 m/s"]
    assert feeds(tr, "ned_velocity[2]") == ["local_velocity.vz = 1.5 m/s", "local_velocity.z_deriv = 1.5 m/s"]
    assert next(f for f in tr.fields if f.name == "status").text == "3 (STATUS_3D_FIX)"
    assert "local_velocity.v_xy_valid = 1" in feeds(tr, "status")
    _, tr = run(d, frames(T["uavcan.equipment.gnss.Fix2"](status=2, ned_velocity=[0.5, 0, 0]), 125, tid=1))
    assert feeds(tr, "ned_velocity[0]") == ["local_velocity.vx = not available"]
    assert "local_velocity.v_xy_valid = 0" in feeds(tr, "status")


def test_scale_reduction_and_consts_follow_the_binding():
    d = decoder()
    cmd = [100, 8191, 4000]
    _, tr = run(d, frames(T["uavcan.equipment.esc.RawCommand"](cmd=cmd), 1))
    scale = BINDINGS["inputs"]["esc_command"]["signals"]["thrust"]["scale"]
    (feed,) = feeds(tr, "cmd")
    assert feed.startswith("thrust_status.thrust = ") and feed.endswith(" (mean)")
    assert float(feed.split()[2]) == pytest.approx(sum(cmd) / len(cmd) * scale, rel=1e-5)
    assert feeds(tr, dronecan_rx.CONST) == ["thrust_status.hte_valid = 0"]
    # the rangefinder: float16 range in metres, gated by its reading type
    _, tr = run(d, frames(T["uavcan.equipment.range_sensor.Measurement"](range=1.5, reading_type=1), 124))
    assert feeds(tr, "range") == ["distance.dist_bottom = 1.5 m"]
    _, tr = run(d, frames(T["uavcan.equipment.range_sensor.Measurement"](range=1.5, reading_type=2), 124, tid=1))
    assert feeds(tr, "range") == ["distance.dist_bottom = not available"]


def test_landd_outputs_and_node_status_by_name():
    d = decoder()
    bit = {c: 1 << i for i, c in enumerate(SPEC.conditions)}
    lost = 1 << SPEC.groups.index("distance")
    _, tr = run(d, frames(T["landd.LandState"](landed=1, conditions=bit["low_thrust"], lost_groups=lost), 42))
    assert tr.bound == ["land_state"]
    byname = {f.name: f for f in tr.fields}
    assert byname["landed"].text == "1" and byname["landed"].feeds == ["state.landed"]
    assert byname["conditions"].text == f"{bit['low_thrust']} (low_thrust)"
    assert byname["lost_groups"].text == f"{lost} (distance)" and byname["lost_groups"].feeds == ["node.lost_groups"]
    _, tr = run(d, frames(T["landd.DisarmRequest"](reason=1), 42))
    assert [(f.name, f.text) for f in tr.fields] == [("reason", "1 (REASON_LANDED)")]
    # NodeStatus: constant names; landd's (the node that sent LandState) vendor code as lost groups
    _, tr = run(d, frames(T["uavcan.protocol.NodeStatus"](uptime_sec=7, health=1, vendor_specific_status_code=lost), 42))
    byname = {f.name: f for f in tr.fields}
    assert byname["health"].text == "1 (HEALTH_WARNING)" and byname["uptime_sec"].value == 7
    assert byname["vendor_specific_status_code"].text == f"{lost} (distance)"
    _, tr = run(d, frames(T["uavcan.protocol.NodeStatus"](vendor_specific_status_code=lost), 43))
    assert next(f for f in tr.fields if f.name == "vendor_specific_status_code").text == str(lost)


def free_type_id():
    taken = {dtid for dtid, _kind in dronecan.DATATYPES}
    return next(i for i in range(21999, 20000, -1) if i not in taken)


def test_unknown_type_is_its_id_and_raw_payload():
    d = decoder()
    tid = free_type_id()
    cid = 16 << 24 | tid << 8 | 55
    _, tr = run(d, [(cid, bytes([1, 2, 3, 0xC0 | 4]))])
    assert tr.type_name is None and tr.payload == bytes([1, 2, 3])
    assert dronecan_rx.transfer_lines(tr) == [f"msg type {tid} from 55, tid 4, 1 frame", "    raw 01 02 03"]


def test_bad_transfers_are_counted_not_decoded():
    d = decoder()
    fix = frames(T["uavcan.equipment.gnss.Fix2"](status=3), 125)
    bad = list(fix)
    bad[1] = (bad[1][0], bytes([bad[1][1][0] ^ 1]) + bad[1][1][1:])
    infos, _ = run(d, bad)
    assert infos[-1].rejected == "crc" and infos[-1].transfer is None
    infos, _ = run(d, fix[:2] + fix[3:])                      # a frame lost: the toggle tells
    assert "toggle" in [i.rejected for i in infos]
    infos, _ = run(d, fix[1:])                                # no start of transfer
    assert infos[0].rejected == "no_start"
    assert d.rejected["crc"] == 1 and d.rejected["toggle"] == 1 and d.rejected["no_start"] >= 1
    _, tr = run(d, fix)                                       # and the next whole one decodes
    assert tr is not None and tr.type_name == "uavcan.equipment.gnss.Fix2"


def test_moved_type_id_decodes_at_the_spec_s_id(tmp_path):
    """outputs.<x>.type_id moves landd's type: the monitor decodes that ID as it."""
    spec = tmp_path / "spec"
    shutil.copytree(paths.SPEC, spec)
    shutil.copytree(DSDL, tmp_path / "dsdl")
    doc = yaml.safe_load((spec / "dronecan.yaml").read_text())
    moved = free_type_id()
    doc["outputs"]["land_state"]["type_id"] = moved
    (spec / "dronecan.yaml").write_text(yaml.safe_dump(doc))
    d = dronecan_rx.Decoder(spec, SPEC.states, SPEC.conditions, SPEC.groups)
    ((cid, data),) = frames(T["landd.LandState"](landed=1), 9)
    cid = cid & ~(0xFFFF << 8) | moved << 8
    tr = d.feed(0.0, cid, data).transfer
    assert tr.type_name == "landd.LandState" and tr.id.type_id == moved


def test_monitor_view_shows_dronecan_and_keeps_bound_groups_fresh():
    m = monitor.Monitor(SPEC)
    assert "DRONECAN" not in monitor.render(m.view(0.0))           # a classic bus: nothing new shown
    fix = frames(T["uavcan.equipment.gnss.Fix2"](status=3, ned_velocity=[0.5, 0, 0]), 125, prio=1)
    what = feed_all(m, 1.0, fix)
    assert what[:-1] == ["dronecan"] * (len(fix) - 1) and what[-1] == "uavcan.equipment.gnss.Fix2"
    feed_all(m, 1.1, frames(T["uavcan.equipment.gnss.Fix2"](status=3), 125, tid=1, prio=1))
    tid = free_type_id()
    m.feed(1.2, 16 << 24 | tid << 8 | 55, bytes([0xAB, 0xC0]), True)
    v = m.view(1.5)
    fresh = {i.group: i for i in v.inputs}
    assert fresh["local_velocity"].frames == 2 and fresh["local_velocity"].status == "fresh"
    assert fresh["distance"].status == "never"
    text = monitor.render(v)
    assert f"  DRONECAN: {2 * len(fix) + 1} frames, 3 transfers; rejected: -" in text
    assert ("  msg uavcan.equipment.gnss.Fix2 (1063) from 125, tid 1, "
            f"{len(fix)} frames [gnss_velocity]; prio 1, 2 transfers, last 400 ms ago") in text
    assert "    ned_velocity[0] = 0 -> local_velocity.vx = 0 m/s" in text    # the last transfer's
    assert f"  msg type {tid} from 55, tid 0, 1 frame; prio 16, 1 transfers" in text and "    raw ab" in text


def test_landmon_frames_prints_each_frame_and_transfer(tmp_path):
    log = tmp_path / "bus.log"
    fs = frames(T["uavcan.equipment.gnss.Fix2"](status=3, ned_velocity=[0.5, 0, 0]), 125, tid=7, prio=1)
    fs += frames(T["uavcan.equipment.safety.ArmingStatus"](status=255), 1)
    log.write_text("".join(f"({1.0 + k * 0.001:.6f}) vcan0 {cid:08X}#{data.hex().upper()}\n"
                           for k, (cid, data) in enumerate(fs)))
    r = subprocess.run([sys.executable, "-m", "landtools", "monitor", "--log", str(log), "--frames"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert f"  0.000000 {fs[0][0]:08X} prio 1 msg 1063 src 125 tail start toggle 0 tid 7" in lines
    assert any(ln.endswith("prio 1 msg 1063 src 125 tail end toggle 1 tid 7") for ln in lines)
    assert any(ln.strip() == "status = 255 (STATUS_FULLY_ARMED) -> vehicle_status.armed = 1" for ln in lines)
    assert "  DRONECAN: " in r.stdout                         # and the view after
    assert sum(1 for ln in lines if " prio " in ln and " tail " in ln) == len(fs)


def test_variant_bindings_element_reduction_range_and_source_filter(tmp_path):
    """Binding kinds the shipped spec has none of: an element of a length-prefixed array
    (present or beyond the length), min over an index range, scale and offset with
    `not_in`, `invalid`; a source_node binding leaves other nodes' messages untaken."""
    spec = tmp_path / "spec"
    shutil.copytree(paths.SPEC, spec)
    shutil.copytree(DSDL, tmp_path / "dsdl")
    doc = yaml.safe_load((spec / "dronecan.yaml").read_text())
    doc["inputs"]["gnss_velocity"]["signals"] = {
        "vx": {"field": "ned_velocity[0]", "scale": -2.0, "offset": 0.5,
               "available_if": {"field": "status", "not_in": ["STATUS_NO_FIX"]}},
        "vy": {"field": "covariance[1]"},
        "vz": {"field": "covariance", "reduce": "min", "range": [1, 3]},
        "v_xy_valid": {"field": "sats_used", "in": [10], "invalid": [0]}}
    doc["inputs"]["esc_command"]["source_node"] = 1
    (spec / "dronecan.yaml").write_text(yaml.safe_dump(doc))
    d = dronecan_rx.Decoder(spec, SPEC.states, SPEC.conditions, SPEC.groups)
    fix = T["uavcan.equipment.gnss.Fix2"](status=3, ned_velocity=[1.0, 0, 0], covariance=[9, 4, 6, 2, 1], sats_used=10)
    _, tr = run(d, frames(fix, 125))
    assert feeds(tr, "ned_velocity[0]") == ["local_velocity.vx = -1.5 m/s"]
    assert feeds(tr, "covariance[1]") == ["local_velocity.vy = 4 m/s"]
    assert feeds(tr, "covariance") == ["local_velocity.vz = 2 m/s (min)"]
    assert feeds(tr, "sats_used") == ["local_velocity.v_xy_valid = 1"]
    fix = T["uavcan.equipment.gnss.Fix2"](status=0, ned_velocity=[1.0, 0, 0], covariance=[9], sats_used=0)
    _, tr = run(d, frames(fix, 125, tid=1))
    assert feeds(tr, "ned_velocity[0]") == ["local_velocity.vx = not available"]
    assert feeds(tr, "covariance[1]") == ["local_velocity.vy = not available"]       # beyond the length
    assert feeds(tr, "covariance") == ["local_velocity.vz = not available (min)"]     # none in [1, 3]
    assert feeds(tr, "sats_used") == ["local_velocity.v_xy_valid = not available"]
    _, tr = run(d, frames(T["uavcan.equipment.esc.RawCommand"](cmd=[10]), 2))
    assert tr.bound == [] and tr.fields == []
    assert dronecan_rx.transfer_lines(tr)[0].endswith("(not taken: esc_command: node 1's only)")
    _, tr = run(d, frames(T["uavcan.equipment.esc.RawCommand"](cmd=[10]), 1))
    assert tr.bound == ["esc_command"]
