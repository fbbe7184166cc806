"""The engineer tools against a real landd on vcan: the parameter protocol end to end
(get by name and index, set, every kind of refusal on the wire), persistence across a
restart, a restart in the middle of a store write, a damaged store at start, and landmon's
one-shot view of the running node, and secured sets (docs/security.md): the node's key
provisioned with landd --provision-key, sets signed with landparam --key-file; a node
without the key refuses them and says so. Run with scripts/with-vcan (tests/vcan/run)."""
import os
import random
import re
import struct
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
IFACE = os.environ.get("LANDD_VCAN_IFACE", "vcan0")
LANDD = Path(os.environ.get("LANDD_NODE") or ROOT / "build" / "landd")
if not Path(f"/sys/class/net/{IFACE}").exists():
    pytest.fail(f"{IFACE} does not exist: run under scripts/with-vcan", pytrace=False)

import can  # noqa: E402

from landtools import paramclient, secure, spec as landspec  # noqa: E402
from landtools.commands import monitor as landmon, param as landparam  # noqa: E402

DB = landspec.load(ROOT / "gen" / "landd.dbc", ROOT / "spec").db
STATUS = DB.get_message_by_name("vehicle_status")


class Status(threading.Thread):
    """The flight controller's vehicle_status at 10 Hz: armed or not, as the test says."""

    def __init__(self):
        super().__init__(daemon=True)
        self.armed = 0
        self.stop = threading.Event()
        self.bus = can.Bus(interface="socketcan", channel=IFACE)

    def run(self):
        while not self.stop.is_set():
            data = STATUS.encode(dict(armed=self.armed, climb_rate_control=1, vz_setpoint_valid=1, in_transition=0,
                                      airspeed_valid=0, takeoff_state=0, vehicle_type=1, vz_setpoint=0.0,
                                      airspeed=0.0))
            self.bus.send(can.Message(arbitration_id=STATUS.frame_id, is_extended_id=False, data=data))
            self.stop.wait(0.1)
        self.bus.shutdown()


class Node:
    def __init__(self, store: Path, log: Path, key_store: Path = None):
        self.log = log
        self.err = open(log, "ab")
        keys = [] if key_store is None else ["--key-store", str(key_store)]
        self.proc = subprocess.Popen([str(LANDD), "--iface", IFACE, "--param-store", str(store), *keys],
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self.err)
        end = time.monotonic() + 20
        while "input IDs filtered" not in self.text() and time.monotonic() < end:
            assert self.proc.poll() is None, self.text()
            time.sleep(0.05)
        assert "input IDs filtered" in self.text(), self.text()

    def text(self):
        return self.log.read_text(errors="replace")

    def stop(self, sig=signal.SIGTERM):
        self.proc.send_signal(sig)
        self.proc.wait(timeout=20)
        self.err.close()


@pytest.fixture
def rig(tmp_path):
    status = Status()
    status.start()
    bus = can.Bus(interface="socketcan", channel=IFACE)
    nodes = []
    key, key_store = tmp_path / "vehicle.key", tmp_path / "node.keystore"
    secure.generate(key)
    subprocess.run([str(LANDD), "--provision-key", str(key), "--key-id", "1", "--key-store", str(key_store)],
                   check=True, capture_output=True)

    def start(store=tmp_path / "store.params", key_store=key_store):
        n = Node(store, tmp_path / f"landd-{len(nodes)}.err", key_store)
        nodes.append(n)
        time.sleep(0.3)               # a fresh vehicle_status reaches it
        return n
    client = paramclient.Client(bus, key_file=key)
    yield status, client, start, tmp_path / "store.params"
    for n in nodes:
        if n.proc.poll() is None:
            n.stop()
    status.stop.set()
    status.join()
    bus.shutdown()


def test_protocol_get_set_and_refusals_on_the_wire(rig, capsys):
    status, c, start, store = rig
    start()
    assert c.get("COM_DISARM_LAND").value == 2.0                     # by name (get_by_name)
    r = c.get(str(c.index["MPC_THR_HOVER"]))                          # by index
    assert (r.ok, r.name, r.value) == (True, "MPC_THR_HOVER", pytest.approx(0.5))
    r = c.set("COM_DISARM_LAND", 3.5)
    assert (r.ok, r.value) == (True, 3.5)
    assert c.get("COM_DISARM_LAND").value == 3.5
    refusals = {("COM_DISARM_LAND", 50): "out_of_range", ("MPC_USE_HTE", 0.5): "not_integer",
                ("MPC_THR_MIN", 0.6): "rule_thr_min_below_hover", ("COM_DISARM_LAND", float("nan")): "not_finite"}
    for (name, value), why in refusals.items():
        r = c.set(name, value)
        assert r.status == why, (name, value, r)
    assert "MPC_THR_MIN must be below MPC_THR_HOVER" in c.explain(c.set("MPC_THR_MIN", 0.6), 0.6)
    status.armed = 1
    time.sleep(0.3)
    r = c.set("COM_DISARM_LAND", 0.5)
    assert (r.status, r.value) == ("not_disarmed", 3.5)                # the value in effect stays
    status.armed = 0
    time.sleep(0.3)
    assert c.get("COM_DISARM_LAND").value == 3.5
    blob = store.read_bytes()  # runtime/node/param_blob.h: name (16 bytes, NUL-padded), float bits
    assert b"COM_DISARM_LAND\0" + struct.pack("<f", 3.5) in blob and b"MPC_THR_MIN" not in blob
    # The command line, in this process (a python start costs seconds in the VM).
    assert landparam.main(["--iface", IFACE, "--key-file", str(c.sender.key_file), "set", "COM_DISARM_LAND", "99"]) == 1
    assert "out of range (-1 to 20 s)" in capsys.readouterr().err
    assert landparam.main(["--iface", IFACE, "list"]) == 0
    rows = dict(line.split()[1:3] for line in capsys.readouterr().out.splitlines())
    assert len(rows) == len(c.names) and rows["COM_DISARM_LAND"] == "3.5", rows


def test_a_store_that_cannot_be_written_refuses_the_set(rig, tmp_path):
    status, c, start, _ = rig
    start(tmp_path / "no-such-dir" / "store.params")      # missing: an empty store at start
    r = c.set("COM_DISARM_LAND", 4.0)
    assert (r.status, r.value) == ("store_failed", 2.0)
    assert c.get("COM_DISARM_LAND").value == 2.0                       # not applied either


def test_sets_survive_restarts_even_one_in_the_middle_of_a_write(rig):
    status, c, start, store = rig
    node = start()
    assert c.set("LNDMC_Z_VEL_MAX", 0.2).ok
    node.stop()
    node = start()
    assert "1 parameter from the store" in node.text()
    assert c.get("LNDMC_Z_VEL_MAX").value == pytest.approx(0.2)

    # Sets back to back from another thread; the node is killed at a random moment.
    values = [0.1 + 0.01 * k for k in range(1, 15)]
    def sets():
        try:
            for v in values * 20:
                c.set("LNDMC_Z_VEL_MAX", v)
        except paramclient.ProtocolError:
            pass                      # the node is gone: what matters is what it left on disk
    flood = threading.Thread(target=sets, daemon=True)
    flood.start()
    time.sleep(random.uniform(0.2, 0.6))
    node.stop(signal.SIGKILL)
    flood.join(timeout=60)
    node = start()
    assert "parameter store ignored" not in node.text() and "1 parameter from the store" in node.text(), node.text()
    got = c.get("LNDMC_Z_VEL_MAX").value
    assert any(abs(got - v) < 1e-6 for v in values + [0.2]), got

    # A damaged store (cut short): reported, none of it applied, the spec default in effect.
    store.write_bytes(store.read_bytes()[:-6])
    node.stop()
    node = start()
    assert re.search(r"parameter store ignored, .*truncated.*using the spec defaults", node.text()), node.text()
    assert c.get("LNDMC_Z_VEL_MAX").value == pytest.approx(0.25)


def test_secured_sets_without_the_key_are_refused_counted_and_said(rig, tmp_path):
    status, c, start, _ = rig
    node = start(key_store=None)
    assert "every set will be refused (no_key)" in node.text()
    r = c.set("COM_DISARM_LAND", 3.5)
    assert r.status == "no_key" and c.get("COM_DISARM_LAND").value == 2.0
    node.stop()
    assert re.search(r"secured sets: 0 accepted; refused: 0 mac, 0 freshness, 1 no-key", node.text()), node.text()
    # The node has its key; a sender with another one gets nothing done, and no reply.
    node = start()
    assert "key ID 1 provisioned" in node.text()
    other = tmp_path / "other.key"
    secure.generate(other)
    bus = can.Bus(interface="socketcan", channel=IFACE)
    try:
        with pytest.raises(paramclient.ProtocolError, match="no authenticated reply"):
            paramclient.Client(bus, key_file=other).set("COM_DISARM_LAND", 3.5)
    finally:
        bus.shutdown()
    assert c.get("COM_DISARM_LAND").value == 2.0
    assert c.set("COM_DISARM_LAND", 3.5).ok                              # the owner's key still works
    node.stop()
    assert re.search(rf"secured sets: 1 accepted; refused: {paramclient.RETRIES} mac,", node.text()), node.text()


def test_landmon_once_shows_the_running_node(rig, capsys):
    status, c, start, store = rig
    start()
    assert landmon.main(["--iface", IFACE, "--once", "--duration", "2.5"]) == 0
    out = capsys.readouterr().out
    assert "node: land_state" in out and "no land_state frame" not in out
    assert "vehicle: disarmed" in out
    assert re.search(r"vehicle_status\s+fresh", out) and re.search(r"local_velocity\s+never", out)
    assert re.search(r"lost \(as landd sees them\): local_velocity distance", out)
    assert "node_status: rx_frames=" in out and "node_health: uptime=" in out
    assert "auto-disarm after 2 s landed (the node says)" in out        # asked over the parameter protocol
