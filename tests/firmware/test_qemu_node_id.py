"""The firmware's DroneCAN node ID as a stored setting (CANNODE_NODE_ID, docs/dronecan.md
"The node ID") in QEMU, on the test image built as DroneCAN node 42 (FW_TEST_NODE_ID, the
default when the store holds none):

  - set over the bus (the secured classic protocol with landparam's client: the shipped
    spec secures sets, and DroneCAN's GetSet carries no MAC), saved by ExecuteOpcode SAVE
    and restarted by RestartNode, both packed by the dronecan package: the node comes back
    saying "!I DroneCAN node 43", and its NodeStatus comes from node 43, none from 42;
  - a power cut in the middle of the next set's save (the !T hook) leaves the stored ID whole:
    the node comes back as 43, not 44 and not the default.
"""
import os
import time

import pytest

from fwpaths import BUILD
from test_qemu_node import Slcan, _boot_info, vehicle_status_disarmed

from landtools.fwqemu import Firmware

dronecan = pytest.importorskip("dronecan")
can = pytest.importorskip("can")

DC_ELF = os.path.join(BUILD, "firmware", "landd-fw-test-dc.elf")
DEFAULT = 42         # mk/firmware.mk FW_TEST_NODE_ID
NEW = 43
PEER = 7
NAME = "CANNODE_NODE_ID"
NODE_STATUS = 341
# A secured set saves twice (tests/firmware/test_qemu_node.py "A secured set saves twice"):
# the key slot, an erase of 2048 byte operations and its blob, header and magic in 8-byte
# units; then the store, whose erase this cut falls in.
ERASE_OPS = 2048
KEY_SAVE_OPS = ERASE_OPS + 40 + 16 + 8
CUT_IN_STORE_ERASE = KEY_SAVE_OPS + ERASE_OPS // 2


def open_channel(fw):
    """The SLCAN channel closed (whatever python-can left), in step at V's answer, then open:
    a closed channel neither takes nor sends frames, and a reset closes it."""
    fw.send(b"C\rV\r")
    while fw.read_token(10.0)[0] != b"V1013":
        pass
    assert fw.ask(b"O\r") == (b"", b"\r")


def slcan_line(msg_id, data, extended):
    if extended:
        return b"T%08X%d%s\r" % (msg_id, len(data), data.hex().upper().encode())
    return b"t%03X%d%s\r" % (msg_id, len(data), data.hex().upper().encode())


def request(fw, req, tid, dest):
    """A DroneCAN service request from PEER to dest, split into frames by dronecan."""
    tr = dronecan.transport.Transfer(payload=req, source_node_id=PEER, dest_node_id=dest, transfer_id=tid,
                                     transfer_priority=30, service_not_message=True, request_not_response=True)
    for f in tr.to_frames():
        fw.send(slcan_line(f.message_id, bytes(f.bytes), True))


def boot_lines(fw, timeout=30.0):
    """Every token up to the boot line after a reset, and the information lines after it
    (until 2 s pass without one)."""
    before = []
    while True:
        tok, _ = fw.read_token(timeout)
        if tok.startswith(b"!BOOT"):
            break
        before.append(tok)
    return before, _boot_info(fw)


def node_status_sources(fw, n=3, timeout=30.0):
    """The source node IDs of the next n NodeStatus frames (29-bit SLCAN lines 'T...')."""
    out = []
    deadline = time.monotonic() + timeout
    while len(out) < n:
        tok, _ = fw.read_token(deadline - time.monotonic())
        if tok[:1] == b"T" and len(tok) >= 10:
            cid = int(tok[1:9], 16)
            service = (cid >> 7) & 1
            if not service and ((cid >> 8) & 0xFFFF) == NODE_STATUS:
                out.append(cid & 0x7F)
    return out


def test_node_id_set_saved_restarted_and_whole_after_a_cut_save():
    from landtools.paramclient import ProtocolError
    P = dronecan.uavcan.protocol
    with Firmware(elf=DC_ELF) as fw:
        info = _boot_info(fw)
        assert f"!I DroneCAN node {DEFAULT}" in info, info
        with Slcan(fw) as c:
            r = c.get(NAME)
            assert r.ok and r.value == DEFAULT, r                 # nothing stored: the build's
            r = c.set(NAME, 128)
            assert r.status == "out_of_range" and r.value == DEFAULT, r
            r = c.set(NAME, NEW)
            assert r.ok and r.value == NEW, r
            assert c.get(NAME).value == NEW                        # the stored (pending) value
        # still the running ID until the restart
        open_channel(fw)
        assert set(node_status_sources(fw, 2)) == {DEFAULT}
        request(fw, P.param.ExecuteOpcode.Request(opcode=P.param.ExecuteOpcode.Request().OPCODE_SAVE), 1, DEFAULT)
        fw.send(slcan_line(0x105, bytes(vehicle_status_disarmed().data), False))
        request(fw, P.RestartNode.Request(magic_number=P.RestartNode.Request().MAGIC_NUMBER), 2, DEFAULT)
        _, info = boot_lines(fw)
        assert f"!I DroneCAN node {NEW}" in info, info
        open_channel(fw)
        assert set(node_status_sources(fw, 3)) == {NEW}
        with Slcan(fw) as c:
            assert c.get(NAME).value == NEW

        # The next set's save cut in the store's erase: the board resets, the old ID is whole.
        assert fw.ask(b"!T%08X\r" % CUT_IN_STORE_ERASE) == (b"", b"\r")
        with Slcan(fw) as c:
            with pytest.raises(ProtocolError):
                c.set(NAME, NEW + 1)
        st = fw.status()
        assert (st["reset"], st["boots"], st["store_ignored"]) == ("reset", "3", "0"), st
        fw.send(b"!X\r")                                          # the boot's lines again, to read them
        _, info = boot_lines(fw)
        assert f"!I DroneCAN node {NEW}" in info and not any("store ignored" in i for i in info), info
        open_channel(fw)
        assert set(node_status_sources(fw, 2)) == {NEW}
        with Slcan(fw) as c:
            assert c.get(NAME).value == NEW
