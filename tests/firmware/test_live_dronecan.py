"""Live: the firmware as a DroneCAN node over its SLCAN link, against the dronecan package.

The test image built as DroneCAN node 42 (build/firmware/landd-fw-test-dc.elf, make
firmware's FW_TEST_NODE_ID) runs in QEMU in real time (no -icount) as in test_live.py, its
UART0 a python-can slcan bus (socket://). The peer is this test: every message and request
it sends is built, packed and split into frames by the `dronecan` package (its DSDL, its
CRC, its tail bytes), and every frame the node sends in 29 bits is reassembled and decoded
by the same package (dronecan.transport.Transfer.from_frames: CRC, toggles, tail), with
landd's own DSDL (dsdl/landd) for LandState and DisarmRequest.

The flight is landtools.flight's "normal" scenario at speed 2, its values (decoded from the
classic frames the scenario builds) published as the stock messages of a PX4 vehicle's bus,
from the nodes landtools/px4log/dronecan_bus.py uses: Fix2 (the GNSS node), Measurement
(the rangefinder), RawIMU (an IMU node), RawCommand and ArmingStatus (the autopilot). The
rates are below a stock bus's (the multi-frame Fix2 and RawIMU at 5 Hz, ~105 frames/s):
QEMU's UART carries ~260 frames/s of 11-bit SLCAN (firmware/README.md, "The live tests"),
and a 29-bit frame's line is longer. Every group's timeout (0.5-1.0 s) is 2.5 periods or
more.

Parameters: the shipped spec secures sets (docs/security.md), and DroneCAN's GetSet has no
authentication, so a GetSet write is refused there with the value unchanged, as on the
Linux node (docs/dronecan.md). The value this test saves is therefore set through the
secured classic protocol (landtools.paramclient with the test image's key), then read,
saved (ExecuteOpcode SAVE), restarted (RestartNode) and read again over DroneCAN.

`make test-firmware-live` runs it with test_live.py and test_live_flights.py.
"""
import os
import threading
import time

import pytest

from fwpaths import BUILD, ROOT, fw_key

from landtools import flight
from landtools.codec import Codec
from landtools.fwqemu import Firmware

dronecan = pytest.importorskip("dronecan")
can = pytest.importorskip("can")
pytestmark = pytest.mark.realtime

DC_ELF = os.path.join(BUILD, "firmware", "landd-fw-test-dc.elf")
NODE = 42            # mk/firmware.mk FW_TEST_NODE_ID
PEER = 7             # this test's node ID (the requester)
AUTOPILOT, GNSS, RANGEFINDER, IMU = 1, 125, 124, 123   # landtools/px4log/dronecan_bus.py's
SPEED = 2.0
# Each message's period (s), as multiples of the flight's 10 ms tick.
PERIOD = {"uavcan.equipment.gnss.Fix2": 0.2, "uavcan.equipment.ahrs.RawIMU": 0.2,
          "uavcan.equipment.range_sensor.Measurement": 0.2, "uavcan.equipment.esc.RawCommand": 0.1,
          "uavcan.equipment.safety.ArmingStatus": 0.1}
SOURCE = {"uavcan.equipment.gnss.Fix2": GNSS, "uavcan.equipment.ahrs.RawIMU": IMU,
          "uavcan.equipment.range_sensor.Measurement": RANGEFINDER, "uavcan.equipment.esc.RawCommand": AUTOPILOT,
          "uavcan.equipment.safety.ArmingStatus": AUTOPILOT}
ESC_MAX = 8191       # RawCommand's full scale (docs/dronecan.md: thrust = mean cmd / 8191)
N_ESC = 4
REPLY_S = 3.0
LAND_STATE, DISARM, NODE_STATUS = 20870, 20871, 341
_loaded = []


def _dc():
    if not _loaded:
        dronecan.load_dsdl(os.path.join(ROOT, "dsdl", "landd"))
        _loaded.append(True)
    return dronecan


class Peer:
    """The dronecan package's side of the bus: sends transfers, reassembles the node's."""

    def __init__(self, url):
        self.dc = _dc()
        self.url = url
        self.tid = {}
        self.lock = threading.Lock()
        self.transfers = []          # (receive time, dronecan Transfer)
        self.bad = []                # what the package could not reassemble, and why
        self.open()

    def open(self):
        self.bus = can.ThreadSafeBus(interface="slcan", channel=self.url, bitrate=500000)
        self.resume()

    def pause(self):
        """Stops the capture, so that another reader of the bus (paramclient) gets every frame."""
        self._stop.set()
        self._thread.join(timeout=5)

    def resume(self):
        self._partial = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._capture, daemon=True)
        self._thread.start()

    def close(self):
        self.pause()
        self.bus.shutdown()

    def _capture(self):
        while not self._stop.is_set():
            try:
                m = self.bus.recv(timeout=0.1)
            except Exception:  # a line python-can cannot parse (the boot line after a reset)
                continue
            if m is None or not m.is_extended_id or m.is_remote_frame or not m.data:
                continue
            frames = self._partial.setdefault(m.arbitration_id, [])
            frames.append(self.dc.transport.Frame(m.arbitration_id, bytes(m.data)))
            if m.data[-1] & 0x40:                      # the tail byte's end of transfer
                del self._partial[m.arbitration_id]
                tr = self.dc.transport.Transfer()
                try:
                    tr.from_frames(frames)             # raises on a bad CRC, toggle or tail
                except Exception as e:                 # kept: the test fails on it
                    self.bad.append((hex(m.arbitration_id), repr(e)))
                    continue
                with self.lock:
                    self.transfers.append((m.timestamp, tr))

    def _send(self, tr):
        for fr in tr.to_frames():
            self.bus.send(can.Message(arbitration_id=fr.message_id, is_extended_id=True, data=bytes(fr.bytes)))

    def publish(self, source, msg, priority=16):
        key = (source, msg._type.full_name)
        tid = self.tid.get(key, 0)
        self.tid[key] = (tid + 1) % 32
        self._send(self.dc.transport.Transfer(payload=msg, source_node_id=source, transfer_id=tid,
                                              transfer_priority=priority))

    def messages(self, dtid, t_from=0.0):
        with self.lock:
            return [(t, tr) for t, tr in self.transfers
                    if not tr.service_not_message and tr.data_type_id == dtid and t >= t_from]

    def call(self, req, timeout=REPLY_S):
        """A service request to the node; its response's payload, or None."""
        key = ("req", req._type.full_name)
        tid = self.tid.get(key, 0)
        self.tid[key] = (tid + 1) % 32
        t0 = time.time()
        self._send(self.dc.transport.Transfer(payload=req, source_node_id=PEER, dest_node_id=NODE, transfer_id=tid,
                                              transfer_priority=30, service_not_message=True,
                                              request_not_response=True))
        dtid = req._type.default_dtid
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                for t, tr in self.transfers:
                    if (t >= t0 - 0.05 and tr.service_not_message and not tr.request_not_response
                            and tr.data_type_id == dtid and tr.transfer_id == tid and tr.dest_node_id == PEER):
                        assert tr.source_node_id == NODE
                        return tr.payload
            time.sleep(0.02)
        return None


def _union(v):
    tag = dronecan.get_active_union_field(v)
    return None if tag == "empty" else getattr(v, tag)


class Stock:
    """A flight's values as the stock messages of a DroneCAN vehicle."""

    def __init__(self, dc):
        self.T = dc.TYPENAMES

    def messages(self, v):
        T = self.T
        fix = T["uavcan.equipment.gnss.Fix2"]()
        fix.ned_velocity = [v["vx"], v["vy"], v["vz"]]
        fix.status = fix.STATUS_3D_FIX if v["v_z_valid"] else fix.STATUS_NO_FIX
        fix.sats_used = 12
        rng = T["uavcan.equipment.range_sensor.Measurement"]()
        ok = bool(v["dist_bottom_valid"]) and v["dist_bottom"] == v["dist_bottom"]
        rng.reading_type = rng.READING_TYPE_VALID_RANGE if ok else rng.READING_TYPE_UNDEFINED
        rng.range = v["dist_bottom"] if ok else 0.0
        rng.sensor_type = rng.SENSOR_TYPE_LIDAR
        imu = T["uavcan.equipment.ahrs.RawIMU"]()
        imu.rate_gyro_latest = [v["wx"], v["wy"], v["wz"]]
        imu.accelerometer_latest = [v["ax"], v["ay"], v["az"]]
        esc = T["uavcan.equipment.esc.RawCommand"]()
        esc.cmd = [int(round(max(0.0, min(1.0, v["thrust"])) * ESC_MAX))] * N_ESC
        arm = T["uavcan.equipment.safety.ArmingStatus"]()
        arm.status = arm.STATUS_FULLY_ARMED if v["armed"] else arm.STATUS_DISARMED
        return {"uavcan.equipment.gnss.Fix2": fix, "uavcan.equipment.range_sensor.Measurement": rng,
                "uavcan.equipment.ahrs.RawIMU": imu, "uavcan.equipment.esc.RawCommand": esc,
                "uavcan.equipment.safety.ArmingStatus": arm}

    def arming(self, armed):
        arm = self.T["uavcan.equipment.safety.ArmingStatus"]()
        arm.status = arm.STATUS_FULLY_ARMED if armed else arm.STATUS_DISARMED
        return arm


def _ticks(codec):
    """The normal flight's ticks as (time, values, phase names): the scenario's classic
    frames decoded, each signal holding its last value."""
    sched = flight.build("normal", SPEED, codec)
    vals, out = {}, []
    for tick in sched.ticks:
        for f in tick.frames:
            vals.update(codec.decode(f.id, f.data))
        out.append((tick.t, dict(vals), tick.events))
    return sched, out


def _fly(peer, stock, codec):
    """Plays the flight in real time; returns each phase's start (wall time) and the end."""
    sched, ticks = _ticks(codec)
    next_due = {name: 0.0 for name in PERIOD}
    events = {}
    t0 = time.time() + 0.1
    for t, vals, names in ticks:
        wait = t0 + t - time.time()
        if wait > 0:
            time.sleep(wait)
        for n in names:
            events[n] = time.time()
        msgs = stock.messages(vals)
        # Fix2 last: the node steps on it (the step trigger's group, docs/dronecan.md)
        for name in sorted(PERIOD, key=lambda n: n == "uavcan.equipment.gnss.Fix2"):
            if t + 1e-9 >= next_due[name]:
                peer.publish(SOURCE[name], msgs[name])
                next_due[name] = t + PERIOD[name]
    return sched, events, time.time()


class Arming:
    """ArmingStatus at 5 Hz in the background: the vehicle known (dis)armed for the
    services that need it (GetSet writes, RestartNode)."""

    def __init__(self, peer, stock, armed=False):
        self.peer, self.stock, self.armed = peer, stock, armed
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self):
        while not self._stop.is_set():
            self.peer.publish(AUTOPILOT, self.stock.arming(self.armed))
            time.sleep(0.2)

    def stop(self):
        self._stop.set()
        self._t.join(timeout=2)


@pytest.fixture(scope="module")
def node():
    fw = Firmware(DC_ELF, icount=False)
    fw.start()
    info = []
    while True:                                        # the lines after the boot line
        tok, _ = fw.read_token(5.0)
        info.append(tok)
        if tok.startswith(b"!I DroneCAN"):
            break
    assert info[-1] == b"!I DroneCAN node 42", info
    fw.release()
    peer = Peer(fw.url)
    yield fw, peer
    peer.close()
    fw.stop()


def test_flight_land_state_node_status_and_node_info(node):
    fw, peer = node
    dc = _dc()
    codec = Codec()
    stock = Stock(dc)
    info = peer.call(dc.uavcan.protocol.GetNodeInfo.Request())
    assert info is not None, "no GetNodeInfo response"
    assert bytes(info.name).decode() == "org.landd.detector"
    assert (info.software_version.major, info.software_version.minor) == (0, 1)
    uid = bytes(info.hardware_version.unique_id)
    assert uid[4:12] == b"landd-fw" and uid[12] == NODE and any(uid[:4]), uid.hex()
    assert info.status.mode == info.status.MODE_OPERATIONAL

    sched, ev, t_end = _fly(peer, stock, codec)
    time.sleep(2.0)                                    # NodeStatus and LandState after the flight
    assert not peer.bad, peer.bad

    ls = peer.messages(LAND_STATE)
    assert ls, "no landd.LandState decoded"
    assert all(tr.source_node_id == NODE for _, tr in ls)
    assert dronecan.get_dronecan_data_type(ls[0][1].payload).full_name == "landd.LandState"
    in_air = [tr.payload.landed for t, tr in ls if ev["hover"] + 0.5 <= t <= ev["descent"]]
    assert in_air and not any(in_air), "landed while hovering"
    after = [(t, tr.payload) for t, tr in ls if t >= ev["touchdown"]]
    landed = [t for t, p in after if p.landed]
    assert landed, f"LandState never landed after touchdown: {[(round(t - ev['touchdown'], 2), p.landed) for t, p in after]}"
    # The stages as the detector runs them (LNDMC_TRIG_TIME / 3 each, ~1 s), plus the
    # 5 Hz Fix2 the node steps on and the link: well inside the ground phase.
    assert landed[0] - ev["touchdown"] < 2.5, landed[0] - ev["touchdown"]
    assert all(p.ground_contact for t, p in after if t >= landed[0] and t < ev["disarmed"])

    st = peer.messages(NODE_STATUS)
    assert len(st) >= int(t_end - ev["pad"]) - 1
    gaps = [b[0] - a[0] for a, b in zip(st, st[1:])]
    assert 0.8 < sorted(gaps)[len(gaps) // 2] < 1.2, gaps
    assert max(gaps) < 2.0, gaps
    up = [tr.payload.uptime_sec for _, tr in st]
    assert all(b - a in (0, 1, 2) for a, b in zip(up, up[1:])) and up[-1] > up[0], up
    assert all(tr.payload.mode == tr.payload.MODE_OPERATIONAL for _, tr in st)
    # No input group lost in the flight (the vendor code: the lost groups' bits): the link
    # kept up. Checked before the disarm, which needs SETTLE_S of inputs without a gap: on
    # an overloaded host QEMU's UART falls behind (firmware/README.md, "The live tests"),
    # and this says so rather than "no disarm".
    during = [(tr.payload.health, tr.payload.vendor_specific_status_code)
              for t, tr in st if ev["takeoff"] <= t <= t_end - 0.5]
    assert during and {h for h, _ in during} == {0}, f"a group lost in the flight, the link fell behind: {during}"
    dis = peer.messages(DISARM, ev["touchdown"])
    assert len(dis) == 1, f"{len(dis)} DisarmRequest after touchdown"
    assert dis[0][1].payload.reason == dis[0][1].payload.REASON_LANDED
    assert dis[0][0] > landed[0]
    assert not peer.messages(DISARM, 0.0)[:-1], "a DisarmRequest before the landing"

    # The 0.5 s groups (spec/inputs.yaml) are lost 0.5 s after the last input.
    late = [tr.payload.health for t, tr in st if t > t_end + 0.6]
    assert late and set(late) == {1}, f"WARNING once the inputs stopped: {late}"

    s = _status(fw, peer)
    assert s["bad_hex"] == s["bad_length"] == s["bad_id"] == s["bad_lost"] == "0", s
    assert s["uart_overruns"] == "0" and s["boots"] == "1", s


def _status(fw, peer):
    """The firmware's "!S" counters: the serial port taken from python-can and given back."""
    peer.close()
    fw.reconnect()
    s = fw.status()
    fw.release()
    peer.open()
    return s


def _get(peer, name, value=None, kind="real_value"):
    req = _dc().uavcan.protocol.param.GetSet.Request(name=name.encode())
    if value is not None:
        setattr(req.value, kind, value)
    r = peer.call(req)
    assert r is not None, f"no GetSet response for {name}"
    assert bytes(r.name).decode() == name
    return _union(r.value), r


def test_parameters_get_set_save_and_restart(node):
    fw, peer = node
    dc = _dc()
    P = dc.uavcan.protocol
    codec = Codec()
    stock = Stock(dc)
    name = "LNDMC_Z_VEL_MAX"
    default = codec.spec.defaults[name]
    arming = Arming(peer, stock, armed=False)
    try:
        time.sleep(0.5)
        v, r = _get(peer, name)
        assert v == pytest.approx(default) and _union(r.default_value) == pytest.approx(default)
        assert _union(r.min_value) < default < _union(r.max_value)
        by_index = peer.call(P.param.GetSet.Request(index=0))
        assert by_index is not None and bytes(by_index.name), "GetSet by index"
        # Sets are secured in the shipped spec: a GetSet write is refused, the value kept.
        v, _ = _get(peer, name, 0.2)
        assert v == pytest.approx(default)
        v, _ = _get(peer, name, 99.0)                    # out of range
        assert v == pytest.approx(default)

        # A secured set (the classic protocol, signed with the test key), then DroneCAN.
        from landtools.paramclient import Client
        peer.pause()                                       # the client reads its replies from the same bus
        try:
            res = Client(peer.bus, key_file=fw_key(fw), reply_timeout=3.0).set(name, 0.2)  # two erases
        finally:
            peer.resume()
        assert res.ok and res.value == pytest.approx(0.2), res
        v, _ = _get(peer, name)
        assert v == pytest.approx(0.2)
        ok = peer.call(P.param.ExecuteOpcode.Request(opcode=P.param.ExecuteOpcode.Request().OPCODE_SAVE))
        assert ok is not None and ok.ok, "SAVE"

        magic = P.RestartNode.Request().MAGIC_NUMBER
        arming.armed = True
        time.sleep(0.5)
        r = peer.call(P.RestartNode.Request(magic_number=magic))
        assert r is not None and not r.ok, "RestartNode granted while armed"
        arming.armed = False
        time.sleep(0.5)
        r = peer.call(P.RestartNode.Request(magic_number=magic - 1))
        assert r is not None and not r.ok, "RestartNode granted without the magic number"
        t_restart = time.time()
        r = peer.call(P.RestartNode.Request(magic_number=magic))
        assert r is not None and r.ok, "RestartNode refused while disarmed"
        time.sleep(1.5)                                     # the boot reads the store and the key slot first
        peer.bus.open()                                     # a reset closes the channel
        time.sleep(1.5)
        st = peer.messages(NODE_STATUS, t_restart + 0.5)
        assert st and st[0][1].payload.uptime_sec <= 2, "no NodeStatus from a restarted node"
        v, _ = _get(peer, name)
        assert v == pytest.approx(0.2), "the saved value did not survive the restart"

        # ERASE, restart: the configured value again.
        ok = peer.call(P.param.ExecuteOpcode.Request(opcode=P.param.ExecuteOpcode.Request().OPCODE_ERASE))
        assert ok is not None and ok.ok, "ERASE"
        r = peer.call(P.RestartNode.Request(magic_number=magic))
        assert r is not None and r.ok
        time.sleep(1.5)
        peer.bus.open()
        time.sleep(1.0)
        v, _ = _get(peer, name)
        assert v == pytest.approx(default), "ERASE then restart: not the configured value"
    finally:
        arming.stop()
    s = _status(fw, peer)
    assert s["boots"] == "3" and s["reset"] == "reset", s
