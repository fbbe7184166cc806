"""build/landd as a DroneCAN node on vcan0 (landd --node-id), with the `dronecan` package
(the DroneCAN project's Python stack) as the peer node: issue 22, part 6.

  - the flight: landtools' built-in "normal" flight as the stock bus of a vehicle
    (tests/common/dronecan_flight.py: Fix2, StaticPressure, range_sensor.Measurement,
    RawIMU, esc.RawCommand, safety.ArmingStatus, every message packed and split into
    frames by the dronecan package) goes out through the peer node's own socket. The peer,
    with landd's DSDL loaded (dronecan.load_dsdl on dsdl/landd), decodes landd.LandState,
    landd.DisarmRequest and NodeStatus: landed one trigger time after the touchdown, nothing
    of a landing in the air, one DisarmRequest COM_DISARM_LAND after landed; NodeStatus at
    1 Hz with its uptime counting and its health OK while every input is fresh;
  - services on the shipped node: GetNodeInfo (name, version, the unique ID of
    /etc/machine-id), param.GetSet by index and by name against spec/params.yaml; its sets
    are secured (docs/security.md) and a GetSet carries no MAC, so every set is refused,
    answered with the value unchanged;
  - services on the node built without secured sets (make dc-open-node,
    tests/vcan/make_open_spec.py): a valid set applied and read back, an out-of-range one
    refused unchanged, ExecuteOpcode SAVE, RestartNode, and a new process on the same store:
    the saved value survives both.

Timing as in test_scenarios.py: every duration between two events (the player's stamps
before and after a phase's first tick, the kernel receive time of the peer's socket, the
node's own clock in its log), every wait on an event with a generous deadline, no bare
sleeps. Without vcan0 the module fails at collection (the import of test_scenarios).
"""
from __future__ import annotations

import os
import re
import signal
import subprocess
import threading
import time
import types
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import pytest
from test_scenarios import (IFACE, LANDD, ROOT, between, codec, group_bit, lag_reason, node_log,  # noqa: F401
                            report, until_valid)

import dronecan_flight
from expectations import DISARM_REQUEST_MATCH, EARLY, IMMEDIATE, LATE, NODE_CLOCK, PERIOD, TAKEOFF_RAMP, window
from landtools import flight

OPEN_NODE = Path(os.environ.get("LANDD_DC_OPEN_NODE") or ROOT / "build" / "dc-open" / "build" / "landd")
NODE_ID = 42  # landd's
PEER_ID = 7  # the dronecan package's node: none of dronecan_flight's senders (1, 123..125)
MIN_PERIOD = 0.1  # s: the flight's input period (dronecan_flight.build); decisions come up to one later
WAIT = 60.0  # s: deadline of any wait on an event (a slow VM), never a delay that must pass
TEST_PARAM = "LNDMC_Z_VEL_MAX"

import dronecan  # noqa: E402  (after test_scenarios' check for the bus)

_dsdl = []


def _dc():
    if not _dsdl:
        dronecan.load_dsdl(str(ROOT / "dsdl" / "landd"))
        _dsdl.append(True)
    return dronecan


# --------------------------------------------------------------------------------------
# The peer: a dronecan node on vcan0


class Peer:
    """A dronecan.make_node peer. Its socket's kernel filter passes only landd's frames (the
    flight's own frames would cost the peer a Python decode each); every LandState,
    DisarmRequest and NodeStatus from landd is kept with its kernel receive time."""

    def __init__(self):
        dc = _dc()
        # What dronecan.make_node(IFACE) builds, with the package's SocketCAN driver named:
        # make_node takes its python-can driver whenever python-can is installed, and that
        # one stamps a frame when Python reads it, not with the kernel's receive time.
        from dronecan.driver.socketcan import SocketCAN
        self.node = dc.node.Node(SocketCAN(IFACE), node_id=PEER_ID,
                                 mode=dc.uavcan.protocol.NodeStatus().MODE_OPERATIONAL)
        sock = self.node.can_driver.socket
        import socket
        import struct
        eff = 0x80000000  # CAN_EFF_FLAG: extended frames whose source node is landd's
        sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, struct.pack("=II", eff | NODE_ID, eff | 0x7F))
        self.got: Dict[str, List[Tuple[float, object]]] = {"LandState": [], "DisarmRequest": [], "NodeStatus": []}
        self.sources: set = set()
        # load_dsdl registers landd's types by name only (no dronecan.landd namespace)
        for name, full in (("LandState", "landd.LandState"), ("DisarmRequest", "landd.DisarmRequest"),
                           ("NodeStatus", "uavcan.protocol.NodeStatus")):
            self.node.add_handler(dc.TYPENAMES[full], self._keep(name))
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None

    def _keep(self, name):
        def on(e):
            self.sources.add(e.transfer.source_node_id)
            if e.transfer.source_node_id == NODE_ID:
                self.got[name].append((e.transfer.ts_real or time.time(), e.message))
        return on

    def of(self, name: str, t_from: float = float("-inf"), t_to: float = float("inf")):
        return [(t, m) for t, m in list(self.got[name]) if t_from <= t <= t_to]

    # Spinning in a thread while the flight plays; in the caller's thread otherwise.
    def spin_in_background(self):
        self._stop.clear()

        def run():
            while not self._stop.is_set():
                self.node.spin(0.05)
        self._thread = threading.Thread(target=run, name="dronecan-peer", daemon=True)
        self._thread.start()

    def stop_background(self):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10)
            self._thread = None

    def wait_for(self, what: str, cond: Callable[[], bool], timeout: float = WAIT) -> None:
        deadline = time.monotonic() + timeout
        while not cond():
            assert time.monotonic() < deadline, f"{what}: not within {timeout:g} s"
            if self._thread is None:
                self.node.spin(0.05)
            else:
                time.sleep(0.02)

    def call(self, request, timeout: float = WAIT):
        """A service request to landd; its response (decoded by the dronecan package)."""
        box = []
        self.node.request(request, NODE_ID, lambda e: box.append(e), timeout=timeout, priority=30)
        self.wait_for(f"response to {dronecan.get_dronecan_data_type(request).full_name}", lambda: box,
                      timeout + 5)
        assert box[0] is not None, f"landd did not answer {dronecan.get_dronecan_data_type(request).full_name}"
        assert box[0].transfer.source_node_id == NODE_ID
        return box[0].response

    def close(self):
        self.stop_background()
        self.node.close()


@pytest.fixture
def peer():
    p = Peer()
    yield p
    p.close()


# --------------------------------------------------------------------------------------
# landd as DroneCAN node NODE_ID


class DcNode:
    def __init__(self, workdir: Path, binary: Path, store: Path, tag: str, params: Tuple[str, ...] = ()):
        assert os.access(binary, os.X_OK), f"{binary}: not built (make node; make dc-open-node)"
        self.err_path = workdir / f"landd-{tag}.stderr"
        args = [str(binary), "--iface", IFACE, "--node-id", str(NODE_ID), "--param-store", str(store)]
        for p in params:
            args += ["--param", p]
        self.t_start = time.time()
        with open(self.err_path, "w") as err:
            self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err)
        self.tag = tag

    @property
    def stderr(self) -> str:
        return self.err_path.read_text(errors="replace")

    def wait_ready(self, peer: Peer) -> None:
        """Up once the peer has its first NodeStatus (sent in its first step)."""
        def up():
            assert self.proc.poll() is None, f"landd ({self.tag}) exited with {self.proc.returncode}:\n{self.stderr}"
            return peer.of("NodeStatus", self.t_start)
        peer.wait_for(f"landd ({self.tag}) NodeStatus after its start", up)

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                pytest.fail(f"landd ({self.tag}) ignored SIGTERM for 30 s")
        return self.proc.returncode


@pytest.fixture
def start(tmp_path):
    nodes: List[DcNode] = []

    def start_(binary: Path = LANDD, tag: Optional[str] = None, params: Tuple[str, ...] = ()) -> DcNode:
        n = DcNode(tmp_path, binary, tmp_path / "params.store", tag or f"n{len(nodes)}", params)
        nodes.append(n)
        return n

    yield start_
    for n in nodes:
        if n.proc.poll() is None:
            n.proc.kill()
            n.proc.wait()


# --------------------------------------------------------------------------------------
# The flight


@pytest.fixture(scope="module")
def dc_schedule(codec):
    return dronecan_flight.build("normal", codec, min_period=MIN_PERIOD)


def _first(ls, state: str, value: bool, after: float) -> Optional[float]:
    return next((t for t, m in ls if t >= after and bool(getattr(m, state)) == value), None)


def test_scripted_flight_lands_and_disarms_decoded_by_the_dronecan_peer(peer, start, codec, dc_schedule):
    t = "dronecan_flight"
    sched = dc_schedule
    stage, delay = sched.nominal["stage"], sched.nominal["disarm"]
    # A flight whose player fell behind its schedule is void and flown again, as
    # test_scenarios.fly's (every check below reads the peer's messages from the node's start).
    def attempt(k):
        node = start(tag=f"flight{k}")
        peer.spin_in_background()
        node.wait_ready(peer)
        # The flight goes out through the peer node's own CAN socket (flight.play writes
        # packed frames to a bus's `socket`: on time however slow Python is).
        return node, flight.play(sched, types.SimpleNamespace(socket=peer.node.can_driver.socket))

    def on_void(flown):
        peer.stop_background()
        flown[0].stop()

    node, res = until_valid(t, attempt, lambda flown: lag_reason(flown[1].max_lag, codec), on_void)
    assert res.send_errors == 0, f"{res.send_errors} frames could not be sent"
    ev = dict(res.events)
    after = res.events_after

    def since(phase, when, lo, hi, what):
        assert when is not None, f"{what}: never happened"
        d0, d1 = when - ev[phase], when - after[phase]
        assert d0 >= lo and d1 <= hi, f"{what}: {d0:.3f} s after {phase} (its first tick took {d0 - d1:.3f} s " \
                                      f"to send), expected {lo:.3f} .. {hi:.3f} s"
        return d0

    # One more NodeStatus after the last input, then landd stops with its summary.
    n_status = len(peer.of("NodeStatus"))
    peer.wait_for("a NodeStatus after the flight", lambda: len(peer.of("NodeStatus")) > n_status + 1)
    peer.stop_background()
    assert node.stop() == 0, node.stderr
    err = node.stderr
    assert f"DroneCAN node {NODE_ID}" in err, "no DroneCAN line in landd's exit summary:\n" + err
    ls = peer.of("LandState", node.t_start)
    assert ls, "the peer decoded no landd.LandState"
    assert peer.sources == {NODE_ID}, f"frames of other nodes passed the peer's filter: {peer.sources}"

    # On the pad, still landed when armed, landed left in the take-off ramp.
    st_to = [m for tt, m in ls if tt <= ev["takeoff"]]
    assert st_to and st_to[-1].landed, "not landed on the pad before the take-off"
    t_air = _first(ls, "landed", False, ev["takeoff"])
    d_air = since("takeoff", t_air, 0.0, TAKEOFF_RAMP + LATE + MIN_PERIOD, "landed left after take-off")
    # In the air: nothing of a landing, no request, no DisarmRequest.
    for tt, m in ls:
        if ev["takeoff"] + TAKEOFF_RAMP + LATE + MIN_PERIOD <= tt <= ev["touchdown"]:
            on = [s for s in ("ground_contact", "maybe_landed", "landed", "disarm_request") if getattr(m, s)]
            assert not on, f"{', '.join(on)} in the air, {tt - res.t0:.3f} s into the flight"
    assert not peer.of("DisarmRequest", node.t_start, ev["touchdown"]), "a DisarmRequest in the air"

    # The landing: the three stages a stage apart after the touchdown.
    t_gc = _first(ls, "ground_contact", True, ev["touchdown"])
    t_ml = _first(ls, "maybe_landed", True, ev["touchdown"])
    t_l = _first(ls, "landed", True, ev["touchdown"])
    d_gc = since("touchdown", t_gc, *window(stage, MIN_PERIOD), "ground contact after the touchdown")
    d_ml = since("touchdown", t_ml, *window(2 * stage, MIN_PERIOD), "maybe landed after the touchdown")
    d_l = since("touchdown", t_l, *window(3 * stage, MIN_PERIOD), "landed after the touchdown")
    # ... and in the node's clock (its log: the receive time of the frame that stepped it).
    log = node_log(node)
    n_l = [tt for tt, s, v in log if s == "landed" and v == 1][-1]
    n_ml = max(tt for tt, s, v in log if s == "maybe_landed" and v == 1 and tt <= n_l)
    n_gc = max(tt for tt, s, v in log if s == "ground_contact" and v == 1 and tt <= n_ml)
    between(n_ml - n_gc, stage - EARLY, stage + NODE_CLOCK + MIN_PERIOD, "node clock: ground contact to maybe landed")
    between(n_l - n_ml, stage - EARLY, stage + NODE_CLOCK + MIN_PERIOD, "node clock: maybe landed to landed")
    # (until the flight's last tick: after it every input goes lost, and the node with it)
    assert all(m.landed for tt, m in ls if t_l <= tt <= res.end), "landed lost on the ground"

    # One DisarmRequest, COM_DISARM_LAND after landed, with LandState's disarm_request.
    dr = peer.of("DisarmRequest", node.t_start)
    assert len(dr) == 1, f"{len(dr)} DisarmRequests, expected one: " + ", ".join(f"{x - res.t0:.3f} s" for x, _ in dr)
    t_dr, msg = dr[0]
    assert msg.reason == msg.REASON_LANDED, f"DisarmRequest reason {msg.reason}"
    dt = between(t_dr - t_l, delay - IMMEDIATE, delay + LATE, "DisarmRequest after landed")
    t_req = _first(ls, "disarm_request", True, t_l)
    between(t_req and abs(t_req - t_dr), 0.0, DISARM_REQUEST_MATCH, "LandState disarm_request vs DisarmRequest")
    held = [float(x) for x in re.findall(r"disarm sent \(landed for ([0-9.]+) s", err)]
    assert len(held) == 1, f"landd logged {len(held)} disarms:\n{err}"
    between(held[0], delay - EARLY, delay + NODE_CLOCK + MIN_PERIOD, "node clock: landed to disarm")
    # The flight controller disarms: the request ends.
    t_off = _first(ls, "disarm_request", False, ev["disarmed"])
    since("disarmed", t_off, 0.0, IMMEDIATE + MIN_PERIOD, "disarm_request ends once disarmed")

    # NodeStatus: on a steady 1 s grid, uptime counting the seconds, health OK while every
    # input is fresh (hover to touchdown), WARNING with the lost groups before any came.
    st = peer.of("NodeStatus", node.t_start)
    assert len(st) >= sched.duration - 2, f"{len(st)} NodeStatus in a {sched.duration:.0f} s flight"
    origin = min(tt - n * PERIOD for n, (tt, _) in enumerate(st))
    worst = max(tt - (origin + n * PERIOD) for n, (tt, _) in enumerate(st))
    assert worst <= LATE, f"a NodeStatus {worst:.3f} s behind its 1 s grid"
    mean = (st[-1][0] - st[0][0]) / (len(st) - 1)
    between(mean, PERIOD - LATE / (len(st) - 1), PERIOD + LATE / (len(st) - 1), "NodeStatus mean period")
    up = [m.uptime_sec for _, m in st]
    assert all(b > a for a, b in zip(up, up[1:])), f"uptime not increasing: {up}"
    assert abs((up[-1] - up[0]) - (len(up) - 1)) <= 1, f"uptime {up[0]}..{up[-1]} over {len(up)} messages"
    NS = dronecan.uavcan.protocol.NodeStatus()
    assert all(m.mode == NS.MODE_OPERATIONAL and m.sub_mode == 0 for _, m in st), "NodeStatus mode not operational"
    first = st[0][1]
    assert first.health == NS.HEALTH_WARNING and first.vendor_specific_status_code != 0, \
        f"first NodeStatus (before any input): health {first.health}, lost groups {first.vendor_specific_status_code}"
    flying = [m for tt, m in st if ev["hover"] <= tt <= ev["touchdown"]]
    assert flying and all(m.health == NS.HEALTH_OK and m.vendor_specific_status_code == 0 for m in flying), \
        "health not OK (or a group lost) in the air: " + ", ".join(f"{m.health}/{m.vendor_specific_status_code}"
                                                                    for m in flying)
    report(t, f"{res.sent['good']} frames of {sched.counts['good']} sent (worst lag {res.max_lag * 1000:.0f} ms); "
              f"landed left {d_air:.3f} s after take-off; ground contact +{d_gc:.3f}, maybe landed +{d_ml:.3f}, "
              f"landed +{d_l:.3f} s (stage {stage:.3f} s); DisarmRequest {dt:.3f} s after landed "
              f"(COM_DISARM_LAND {delay:g}); NodeStatus mean period {mean:.3f} s, worst {worst * 1000:.0f} ms late")


# --------------------------------------------------------------------------------------
# Services


def _value(v):
    tag = dronecan.get_active_union_field(v)
    return None if tag == "empty" else getattr(v, tag)


def _disarmed_feed(peer: Peer, codec) -> None:
    """ArmingStatus DISARMED at 10 Hz from the peer (a set needs the vehicle known disarmed),
    and a wait until landd's NodeStatus no longer reports vehicle_status lost."""
    A = _dc().uavcan.equipment.safety.ArmingStatus

    def send():
        peer.node.broadcast(A(status=A().STATUS_DISARMED))
    peer.node.periodic(0.1, send)
    bit, _ = group_bit("vehicle_status", codec.spec)
    t0 = time.time()
    peer.wait_for("landd's NodeStatus with vehicle_status fresh",
                  lambda: any(not m.vendor_specific_status_code & bit for _, m in peer.of("NodeStatus", t0)))


def _get(peer: Peer, index: int = 0, name: str = "", value=None, kind: str = "real_value"):
    P = _dc().uavcan.protocol.param
    req = P.GetSet.Request(index=index, name=name.encode())
    if value is not None:
        setattr(req.value, kind, value)
    return peer.call(req)


def _machine_id() -> List[int]:
    try:
        text = Path("/etc/machine-id").read_text().strip()
        return list(bytes.fromhex(text[:32])) if len(text) >= 32 else [0] * 16
    except (OSError, ValueError):
        return [0] * 16


def test_get_node_info_and_get_set_on_the_shipped_node(peer, start, codec):
    node = start(tag="services")
    node.wait_ready(peer)
    info = peer.call(_dc().uavcan.protocol.GetNodeInfo.Request())
    assert bytes(info.name).decode() == "org.landd.detector"
    gen = (ROOT / "gen" / "landd_gen.h").read_text()
    major, minor = re.search(r'#define LANDD_GEN_VERSION "(\d+)\.(\d+)', gen).groups()
    assert (info.software_version.major, info.software_version.minor) == (int(major), int(minor))
    assert list(info.hardware_version.unique_id) == _machine_id(), "unique ID is not /etc/machine-id's"
    assert info.status.mode == info.status.MODE_OPERATIONAL
    # Every parameter by index and by name, as spec/params.yaml has it.
    params = codec.spec.params
    for i, (name, p) in enumerate(params.items()):
        for r in (_get(peer, index=i), _get(peer, index=len(params) + 3, name=name)):
            assert bytes(r.name).decode() == name
            want = "real_value" if p["type"] == "float" else "integer_value"
            assert dronecan.get_active_union_field(r.value) == want, f"{name}: {r.value}"
            for field, key in (("value", "default"), ("default_value", "default"), ("min_value", "min"),
                               ("max_value", "max")):
                assert _value(getattr(r, field)) == pytest.approx(float(p[key]), rel=1e-6), f"{name} {field}"
    # Then the node's own setting (docs/dronecan.md "The node ID"): nothing stored, so its
    # default (0 on Linux, where --node-id gives the running ID); then nothing.
    r = _get(peer, index=len(params))
    assert bytes(r.name) == b"CANNODE_NODE_ID" and dronecan.get_active_union_field(r.value) == "integer_value"
    assert [_value(getattr(r, f)) for f in ("value", "default_value", "min_value", "max_value")] == [0, 0, 0, 127]
    r = _get(peer, index=len(params) + 1)
    assert bytes(r.name) == b"" and _value(r.value) is None, "an index beyond CANNODE_NODE_ID was found"
    # The shipped spec secures sets: a set over DroneCAN (no MAC) is refused, the value unchanged.
    _disarmed_feed(peer, codec)
    p = params[TEST_PARAM]
    r = _get(peer, name=TEST_PARAM, value=p["default"] * 0.8)
    assert _value(r.value) == pytest.approx(p["default"]), "a DroneCAN set applied on a node whose sets are secured"
    assert node.stop() == 0, node.stderr
    assert "landd: exit:" in node.stderr


def test_set_save_and_restart_keep_the_value(peer, start, codec):
    P = _dc().uavcan.protocol
    names = list(codec.spec.params)
    p, idx = codec.spec.params[TEST_PARAM], names.index(TEST_PARAM)
    new = p["default"] * 0.8  # inside the range, and not the default
    node = start(OPEN_NODE, tag="open")
    node.wait_ready(peer)
    _disarmed_feed(peer, codec)
    r = _get(peer, name=TEST_PARAM, value=new)
    assert _value(r.value) == pytest.approx(new, rel=1e-6), f"valid set refused: {r.value}\n{node.stderr}"
    r = _get(peer, index=idx)
    assert bytes(r.name).decode() == TEST_PARAM and _value(r.value) == pytest.approx(new, rel=1e-6)
    r = _get(peer, name=TEST_PARAM, value=p["max"] * 2)
    assert _value(r.value) == pytest.approx(new, rel=1e-6), "an out-of-range set was not answered unchanged"
    ok = peer.call(P.param.ExecuteOpcode.Request(opcode=P.param.ExecuteOpcode.Request().OPCODE_SAVE))
    assert ok.ok, "ExecuteOpcode SAVE refused:\n" + node.stderr
    assert f"parameter {TEST_PARAM} = {new:g}" in node.stderr

    # RestartNode: landd executes itself again and loads the store.
    before = peer.of("NodeStatus")[-1][1].uptime_sec
    t_restart = time.time()
    rs = peer.call(P.RestartNode.Request(magic_number=P.RestartNode.Request().MAGIC_NUMBER))
    assert rs.ok, "RestartNode refused while disarmed:\n" + node.stderr
    peer.wait_for("NodeStatus of the restarted node (uptime from 0)",
                  lambda: any(m.uptime_sec < before or m.uptime_sec == 0 for _, m in peer.of("NodeStatus", t_restart)))
    peer.wait_for("landd's restart logged", lambda: "RestartNode: restarting" in node.stderr)
    r = _get(peer, index=idx)
    assert _value(r.value) == pytest.approx(new, rel=1e-6), "the saved value did not survive RestartNode"

    # A new process on the same store.
    assert node.stop() == 0, node.stderr
    again = start(OPEN_NODE, tag="again")
    again.wait_ready(peer)
    r = _get(peer, name=TEST_PARAM)
    assert _value(r.value) == pytest.approx(new, rel=1e-6), \
        f"the saved value did not survive a restart: {_value(r.value)}\n{again.stderr}"
    assert "1 parameter from the store" in again.stderr, again.stderr
    assert again.stop() == 0, again.stderr
    report("dronecan_services", f"{TEST_PARAM} = {new:g} set, refused {p['max'] * 2:g}, saved, kept over "
                                f"RestartNode and a new process")
