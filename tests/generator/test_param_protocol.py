"""spec/frames.yaml param_protocol (generator/paramproto.py): its checks, and that the
generated DBC lays the frames out as runtime/node/param_proto.c reads them."""
import os
import re
import struct
import zlib

import cantools
from conftest import ROOT, run_generator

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
