"""spec/frames.yaml param_protocol (generator/paramproto.py): its checks, and that the
generated DBC lays the frames out as runtime/node/param_proto.c reads them."""
import os
import re
import struct
import zlib

import cantools
from conftest import ROOT, run_generator
import pytest

HEADER = open(os.path.join(ROOT, "gen", "landd_param_proto.h"), encoding="utf-8").read()
DB = cantools.database.load_file(os.path.join(ROOT, "gen", "landd_params.dbc"))


def define(name):
    return int(re.search(rf"#define {name} (0x[0-9A-F]+|\d+)u", HEADER).group(1), 0)


def test_dbc_layout_is_the_c_layout():
    req, rep = DB.get_message_by_name("param_request"), DB.get_message_by_name("param_reply")
    assert (req.frame_id, rep.frame_id) == (define("LANDD_PP_REQUEST_ID"), define("LANDD_PP_REPLY_ID"))
    data = req.encode(dict(op="set", seq=7, index=10, check=0xAB, value=3.5))
    assert data == bytes([define("LANDD_PP_OP_SET"), 7, 10, 0xAB]) + struct.pack("<f", 3.5)
    data = req.encode(dict(op="get_by_name", seq=1, index=0, check=0, name_crc=0xDEADBEEF))
    assert data[0] == define("LANDD_PP_OP_GET_BY_NAME") and data[4:] == struct.pack("<I", 0xDEADBEEF)
    v = rep.decode(bytes([1, 7, 10, define("LANDD_PP_RULE_BASE") + 1]) + struct.pack("<f", 0.25))
    assert v["status"] == "rule_thr_min_below_hover" and v["index"] == "COM_DISARM_LAND" and v["value"] == 0.25


def test_name_checks_are_the_crc32_of_the_names():
    names = [str(v) for _, v in sorted(DB.get_message_by_name("param_request").get_signal_by_name("index")
                                       .choices.items())]
    crcs = [int(x, 16) for x in re.findall(r"0x([0-9a-f]{8})u, /\* \w+ \*/", HEADER)]
    assert crcs == [zlib.crc32(n.encode()) for n in names] and len(names) == len(set(crcs)) == 20


def edit(workspace, old, new):
    p = workspace / "spec" / "frames.yaml"
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new))
    return run_generator(str(workspace / "spec"), str(workspace / "gen"))


def test_an_id_used_by_a_frame_is_refused(workspace):
    r = edit(workspace, "  request: 0x1A0\n", "  request: 0x180\n")
    assert r.returncode == 1 and "param_protocol.request: CAN ID 0x180 is already used by frame land_state" in r.stderr


def test_codes_must_be_distinct_and_complete(workspace):
    r = edit(workspace, "    no_store: 8 ", "    no_store: 7 ")
    assert r.returncode == 1 and "param_protocol.status.no_store: code 7 is also not_disarmed" in r.stderr
    r = edit(workspace, "    bad_request: 10 ", "    bad_request: 33 ")
    assert r.returncode == 1 and "rule codes overlap a status code" in r.stderr


def test_a_missing_status_is_refused(workspace):
    r = edit(workspace, "    store_failed: 9             # the store could not be written: nothing changed\n", "")
    assert r.returncode == 1 and "param_protocol.status.store_failed: missing required key" in r.stderr


SECURE = """  rule_base: 32
  secure:
    set_request: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A2}
    set_reply:   {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A3}
"""


# The shipped spec's own secure block: taken out first where a test puts in its own.
SHIPPED_SECURE = re.search(r"\n  secure:.*\n    set_request:.*\n    set_reply:.*(?=\n)",
                           open(os.path.join(ROOT, "spec", "frames.yaml"), encoding="utf-8").read()).group(0)


def unsecure(workspace):
    p = workspace / "spec" / "frames.yaml"
    p.write_text(p.read_text().replace(SHIPPED_SECURE, "", 1))


def test_the_shipped_spec_secures_sets():
    assert "#define LANDD_PP_SECURED 1u" in HEADER
    assert "#define LANDD_PP_SECURE_SET_REQUEST_AUTH_ID 0x1A2u" in HEADER
    assert DB.get_message_by_frame_id(0x1A2) and DB.get_message_by_frame_id(0x1A3)


def test_a_secure_block_is_rendered_into_the_header_and_the_dbc(workspace):
    unsecure(workspace)
    r = edit(workspace, "  rule_base: 32", SECURE.rstrip("\n"))
    assert r.returncode == 0, r.stderr
    header = (workspace / "gen" / "landd_param_proto.h").read_text()
    assert "#define LANDD_PP_SECURED 1u" in header
    for name, aid in (("SET_REQUEST", "0x1A2"), ("SET_REPLY", "0x1A3")):
        for macro, value in (("AUTH_ID", aid), ("KEY_ID", "1"), ("FV_BYTES", "3"), ("MAC_BYTES", "4"),
                             ("WINDOW", "1000")):
            assert f"#define LANDD_PP_SECURE_{name}_{macro} {value}u" in header
    db = cantools.database.load_file(str(workspace / "gen" / "landd_params.dbc"))
    auth = db.get_message_by_frame_id(0x1A2)
    assert auth.length == 8 and [(s.name, s.start, s.length) for s in auth.signals] == \
        [("key_id", 0, 8), ("freshness", 8, 24), ("mac", 32, 32)]


def _line_of(workspace, text):
    lines = (workspace / "spec" / "frames.yaml").read_text().splitlines()
    return next(i + 1 for i, l in enumerate(lines) if text in l)


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_a_layout_that_does_not_fit_is_a_spec_error_at_its_line(workspace):
    cases = [
        ("placement: following, auth_id: 0x1A2}", "placement: in_frame}",
         "set_request.placement: in_frame needs 8 free payload bytes (key ID, 24-bit freshness, 32-bit MAC) "
         "but the frame's payload uses 8 of 8: use placement: following"),
        ("mac_bits: 32, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A2",
         "mac_bits: 48, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A2",
         "set_request.mac_bits: key ID, 24-bit freshness and 48-bit MAC take 10 bytes, more than the "
         "authentication frame's 8"),
        ("mac_bits: 32, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A2",
         "mac_bits: 16, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x1A2",
         "set_request.mac_bits: expected a multiple of 8 from 24 to 48, got 16"),
        ("window: 1000, placement: following, auth_id: 0x1A2", "window: 16777216, placement: following, auth_id: 0x1A2",
         "set_request.window: expected 1..16777215"),
        ("auth_id: 0x1A3}", "auth_id: 0x180}", "set_reply.auth_id: CAN ID 0x180 is already used by land_state"),
        ("auth_id: 0x1A3}", "auth_id: 0x1A2}", "set_reply.auth_id: CAN ID 0x1A2 is already used by "
         "param_protocol.secure.set_request"),
    ]
    spec = workspace / "spec" / "frames.yaml"
    original = spec.read_text()
    for old, new, message in cases:
        spec.write_text(original)
        unsecure(workspace)
        edit(workspace, "  rule_base: 32", SECURE.rstrip("\n"))
        line = _line_of(workspace, "set_request:" if message.startswith("set_request") else "set_reply:")
        r = edit(workspace, old, new)
        assert r.returncode == 1 and f"frames.yaml:{line}:" in r.stderr and message in r.stderr, (message, r.stderr)


def test_securing_only_one_direction_is_refused(workspace):
    one = "\n".join(l for l in SECURE.rstrip("\n").split("\n") if "set_reply" not in l)
    unsecure(workspace)
    r = edit(workspace, "  rule_base: 32", one)
    assert r.returncode == 1 and "param_protocol.secure.set_request: secure both set_request and set_reply" \
        in r.stderr, r.stderr
