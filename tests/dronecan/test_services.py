"""The node's DroneCAN services and outputs against the dronecan package, byte for byte.

The requests are packed and split into frames by the dronecan package (an implementation
that is not the project's), fed to the node loop through tests/dronecan/node_harness.c (no
bus), and every response and message the node sends is reassembled and decoded by the
dronecan package (CRC, toggles, tail bytes checked by its from_frames). `make test-dronecan`.
"""
import os
import subprocess

import pytest

dronecan = pytest.importorskip("dronecan")
from dronecan.transport import bytes_from_bits  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
HARNESS = os.environ.get("DRONECAN_NODE_HARNESS", os.path.join(ROOT, "build", "tests", "dronecan_node_harness"))
NODE = 42
PEER = 7
T0 = 1_000_000
_loaded = []


def _dc():
    if not _loaded:
        dronecan.load_dsdl(os.path.join(ROOT, "dsdl", "landd"))
        _loaded.append(True)
    return dronecan


def _params():
    """landd's parameters from the generated table: name, default, min, max, type."""
    import re
    rows = []
    with open(os.path.join(ROOT, "gen", "landd_spec.c")) as f:
        for line in f:
            m = re.match(r'\s*\{LANDD_NAME\("(\w+)"\), LANDD_NAME\("[^"]*"\), ([-\d.e]+)f, ([-\d.e]+)f, ([-\d.e]+)f, '
                         r'LANDD_PTYPE_(\w+)\}', line)
            if m:
                rows.append((m[1], float(m[2]), float(m[3]), float(m[4]), m[5]))
    assert rows
    return rows


def _request_lines(req, tid, t_us=T0 + 500_000, dest=NODE):
    tr = _dc().transport.Transfer(payload=req, source_node_id=PEER, dest_node_id=dest, transfer_id=tid,
                                  transfer_priority=30, service_not_message=True, request_not_response=True)
    return [f"F {t_us} {f.message_id:08X} {bytes(f.bytes).hex()}" for f in tr.to_frames()]


def _run(lines, disarmed=True, boots=None):
    """The harness fed lines: the frames it sent ("S" lines) and (restarts, saves); boots, a
    list, gets the node ID of each start ("B" lines: the first, and one per granted restart)."""
    assert os.access(HARNESS, os.X_OK), f"{HARNESS} missing: make test-dronecan builds it"
    head = [f"D {T0} {0 if disarmed else 1}"]
    r = subprocess.run([HARNESS, str(NODE)], input="\n".join(head + lines) + "\n", capture_output=True, text=True,
                       check=True)
    out = r.stdout.splitlines()
    assert out[-1].startswith("R ")
    if boots is not None:
        boots.extend(int(x.split()[1]) for x in out if x.startswith("B "))
    return [x for x in out[:-1] if x.startswith("S ")], tuple(int(x) for x in out[-1].split()[1:])


def _transfers(sent):
    """The node's frames reassembled by dronecan, one transfer per (CAN ID) run."""
    dc = _dc()
    runs, cur = [], []
    for line in sent:
        _, t, cid, data = line.split()
        f = dc.transport.Frame(int(cid, 16), bytes.fromhex(data))
        cur.append(f)
        if bytes.fromhex(data)[-1] & 0x40:      # end of transfer
            runs.append(cur)
            cur = []
    assert not cur, "a transfer left unfinished"
    out = []
    for fr in runs:
        tr = dc.transport.Transfer()
        tr.from_frames(fr)                      # raises on a bad CRC, toggle or tail
        raw = b"".join(bytes(f.bytes)[:-1] for f in fr)
        raw = raw[2:] if len(fr) > 1 else raw   # a multi-frame transfer starts with its CRC
        # byte-exact: what the node sent is what dronecan packs for the values it decoded
        assert bytes(bytes_from_bits(tr.payload._pack(tao=True))) == raw, tr.payload
        out.append(tr)
    return out


def _responses(sent, name):
    dc = _dc()
    dtid = dc.TYPENAMES[name].default_dtid
    return [t for t in _transfers(sent) if t.service_not_message and t.data_type_id == dtid]


def test_crc_seeds_are_the_dsdl_signatures():
    from generator.dronecan import crc_seed
    dc = _dc()
    head = open(os.path.join(ROOT, "runtime", "node", "node_dc_svc.h")).read() + \
        open(os.path.join(ROOT, "runtime", "node", "node_dc.h")).read()
    for name, macro in [("uavcan.protocol.GetNodeInfo", "NODE_DC_GET_NODE_INFO"),
                        ("uavcan.protocol.RestartNode", "NODE_DC_RESTART_NODE"),
                        ("uavcan.protocol.param.ExecuteOpcode", "NODE_DC_EXECUTE_OPCODE"),
                        ("uavcan.protocol.param.GetSet", "NODE_DC_GET_SET"),
                        ("uavcan.protocol.NodeStatus", "NODE_DC_STATUS")]:
        t = dc.TYPENAMES[name]
        want = f"#define {macro}_CRC_SEED 0x{crc_seed(t.get_data_type_signature()):04X}u"
        assert want in head, want


def test_node_status_and_land_state_decoded_by_dronecan():
    dc = _dc()
    sent, _ = _run([f"A {T0 + 3_000_000}"])
    trs = _transfers(sent)
    st = [t for t in trs if not t.service_not_message and t.data_type_id == 341]
    assert len(st) >= 3
    assert [t.payload.uptime_sec for t in st][:3] == [0, 1, 2]
    assert all(t.payload.mode == dc.uavcan.protocol.NodeStatus().MODE_OPERATIONAL for t in st)
    assert st[-1].payload.health == 1              # WARNING: no input group is fresh
    assert st[-1].payload.vendor_specific_status_code != 0
    assert [t.transfer_id for t in st] == list(range(len(st)))
    ls = [t for t in trs if not t.service_not_message and t.data_type_id == 20870]
    assert ls and all(t.source_node_id == NODE for t in ls)
    assert dronecan.get_dronecan_data_type(ls[0].payload).full_name == "landd.LandState"


def test_get_node_info():
    dc = _dc()
    sent, _ = _run(_request_lines(dc.uavcan.protocol.GetNodeInfo.Request(), 5))
    (r,) = _responses(sent, "uavcan.protocol.GetNodeInfo")
    assert (r.source_node_id, r.dest_node_id, r.transfer_id, r.transfer_priority) == (NODE, PEER, 5, 30)
    assert not r.request_not_response
    p = r.payload
    assert bytes(p.name).decode() == "org.landd.detector"
    assert list(p.hardware_version.unique_id) == [0x10 * i + 1 for i in range(16)]
    assert (p.software_version.major, p.software_version.minor) == (0, 1)
    assert p.status.mode == 0
    assert len(_request_lines(dc.uavcan.protocol.GetNodeInfo.Request(), 5)) == 1


def _get_set(index=0, name="", value=None, kind="real_value", disarmed=True):
    dc = _dc()
    req = dc.uavcan.protocol.param.GetSet.Request(index=index, name=name.encode())
    if value is not None:
        setattr(req.value, kind, value)
    sent, counts = _run(_request_lines(req, 1), disarmed)
    (r,) = _responses(sent, "uavcan.protocol.param.GetSet")
    return r, counts


def _value(v):
    tag = dronecan.get_active_union_field(v)
    return None if tag == "empty" else getattr(v, tag)


def test_get_set_reads_every_parameter_by_index_and_by_name():
    for i, (name, default, lo, hi, ptype) in enumerate(_params()):
        for r, _ in (_get_set(index=i), _get_set(index=1000 + i % 7, name=name)):
            p = r.payload
            assert bytes(p.name).decode() == name
            want_tag = "real_value" if ptype == "FLOAT" else "integer_value"
            assert dronecan.get_active_union_field(p.value) == want_tag
            assert _value(p.default_value) == pytest.approx(default, rel=1e-6)
            assert _value(p.min_value) == pytest.approx(lo, rel=1e-6)
            assert _value(p.max_value) == pytest.approx(hi, rel=1e-6)
            assert _value(p.value) == pytest.approx(default, rel=1e-6)   # nothing set yet


def test_get_set_unknown_is_empty():
    for r, _ in (_get_set(index=len(_params()) + 1), _get_set(name="NO_SUCH")):   # past CANNODE_NODE_ID
        assert bytes(r.payload.name) == b""
        assert _value(r.payload.value) is None


def test_get_set_writes_and_refuses():
    r, (restarts, saves) = _get_set(name="LNDMC_Z_VEL_MAX", value=0.2)
    assert _value(r.payload.value) == pytest.approx(0.2) and saves == 1
    r, (_, saves) = _get_set(name="LNDMC_Z_VEL_MAX", value=99.0)        # above max
    assert _value(r.payload.value) == pytest.approx(0.25) and saves == 0
    r, (_, saves) = _get_set(name="LNDMC_Z_VEL_MAX", value=0.2, disarmed=False)
    assert _value(r.payload.value) == pytest.approx(0.25) and saves == 0
    r, (_, saves) = _get_set(name="MPC_USE_HTE", value=0, kind="integer_value")
    assert _value(r.payload.value) == 0 and saves == 1
    r, (_, saves) = _get_set(name="MPC_USE_HTE", value=1, kind="boolean_value")
    assert _value(r.payload.value) == 1 and saves == 1
    for big in (2**40, -2**40, 2**63 - 1):       # beyond int32: clamped, then out of range
        r, (_, saves) = _get_set(name="MPC_USE_HTE", value=big, kind="integer_value")
        assert _value(r.payload.value) == 1 and saves == 0


def test_execute_opcode_and_restart():
    dc = _dc()
    P = dc.uavcan.protocol
    lines = _request_lines(P.param.ExecuteOpcode.Request(opcode=0), 2) + \
        _request_lines(P.param.ExecuteOpcode.Request(opcode=1), 3, T0 + 600_000) + \
        _request_lines(P.RestartNode.Request(magic_number=P.RestartNode.Request().MAGIC_NUMBER), 4, T0 + 700_000)
    sent, (restarts, saves) = _run(lines)
    ops = _responses(sent, "uavcan.protocol.param.ExecuteOpcode")
    assert [bool(o.payload.ok) for o in ops] == [True, True] and saves == 2
    (rs,) = _responses(sent, "uavcan.protocol.RestartNode")
    assert rs.payload.ok and restarts == 1
    sent, (restarts, _) = _run(_request_lines(P.RestartNode.Request(magic_number=P.RestartNode.Request().MAGIC_NUMBER),
                                              4), disarmed=False)
    (rs,) = _responses(sent, "uavcan.protocol.RestartNode")
    assert not rs.payload.ok and restarts == 0


NODE_ID_NAME = "CANNODE_NODE_ID"


def test_node_id_reads_after_the_parameters_by_index_and_by_name():
    """CANNODE_NODE_ID, the node's own setting: right after the detector's parameters, an
    integer with its range 0..127 and the default (the harness's, as the firmware's build
    setting), decoded by dronecan."""
    for r, _ in (_get_set(index=len(_params())), _get_set(index=3, name=NODE_ID_NAME)):
        p = r.payload
        assert bytes(p.name).decode() == NODE_ID_NAME
        assert dronecan.get_active_union_field(p.value) == "integer_value"
        assert (_value(p.value), _value(p.default_value), _value(p.min_value), _value(p.max_value)) == \
            (NODE, NODE, 0, 127)


def _node_status_sources(sent):
    dtid = _dc().TYPENAMES["uavcan.protocol.NodeStatus"].default_dtid
    return [t.source_node_id for t in _transfers(sent) if not t.service_not_message and t.data_type_id == dtid]


def test_node_id_set_save_restart_runs_with_the_new_id():
    """Set by name (refused ones answered with the stored value), SAVE, RestartNode: the node
    answers as the old ID until it restarts, then starts as the new one; its NodeStatus and its
    responses come from it; ERASE and a restart bring the default back."""
    dc = _dc()
    P = dc.uavcan.protocol
    magic = P.RestartNode.Request().MAGIC_NUMBER
    gs = P.param.GetSet.Request
    new = 77

    def set_req(v, kind="integer_value"):
        req = gs(name=NODE_ID_NAME.encode())
        setattr(req.value, kind, v)
        return req
    lines = (_request_lines(set_req(128), 1, T0 + 100_000) + _request_lines(set_req(-3), 2, T0 + 110_000) +
             _request_lines(set_req(5.5, "real_value"), 3, T0 + 120_000) +
             _request_lines(set_req(new), 4, T0 + 130_000) +
             _request_lines(P.param.ExecuteOpcode.Request(opcode=0), 5, T0 + 140_000) +
             ["A 2200000", f"D {T0 + 1_250_000} 0"] +         # NodeStatus as the running ID; disarmed
             _request_lines(P.RestartNode.Request(magic_number=magic), 6, T0 + 1_300_000) +
             [f"D {T0 + 1_400_000} 0", "A 3500000"] +          # the new start's NodeStatus
             _request_lines(gs(name=NODE_ID_NAME.encode()), 7, T0 + 2_600_000, dest=new))
    boots = []
    sent, (restarts, saves) = _run(lines, boots=boots)
    assert boots == [NODE, new] and restarts == 1 and saves == 2
    rs = _responses(sent, "uavcan.protocol.param.GetSet")
    assert [_value(r.payload.value) for r in rs] == [NODE, NODE, NODE, new, new]
    assert [r.source_node_id for r in rs] == [NODE] * 4 + [new]
    (op,) = _responses(sent, "uavcan.protocol.param.ExecuteOpcode")
    assert op.payload.ok
    src = _node_status_sources(sent)
    assert NODE in src and new in src and src.index(new) > len(src) - 1 - src[::-1].index(NODE), src
    assert set(src) == {NODE, new}

    # ERASE, restart: the default again
    lines += (_request_lines(P.param.ExecuteOpcode.Request(opcode=1), 8, T0 + 2_700_000, dest=new) +
              [f"D {T0 + 2_750_000} 0"] +
              _request_lines(P.RestartNode.Request(magic_number=magic), 9, T0 + 2_800_000, dest=new))
    boots = []
    sent, (restarts, saves) = _run(lines, boots=boots)
    assert boots == [NODE, new, NODE] and restarts == 2 and saves == 3


def test_requests_for_another_node_get_no_answer():
    dc = _dc()
    sent, _ = _run(_request_lines(dc.uavcan.protocol.GetNodeInfo.Request(), 5, dest=NODE + 1))
    assert not [t for t in _transfers(sent) if t.service_not_message]
