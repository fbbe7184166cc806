"""QGroundControl parity for parameters: one .params format (QGC's header and layout)
written by build/landd --save-params and by landtools (px4log/params.write_qgc), read back
by both with the same checks; landparam save/load through it; landplot and landtools replay
taking the .params that ulog2can wrote beside a log unless told otherwise."""
import re
import threading

import can
import pytest

from landtools import paramclient, secure, spec as landspec
from landtools.commands import param as param_cmd
from landtools.px4log import params
from paths import ROOT

LANDD = ROOT / "build" / "landd"
QGC_HEAD = ["# Onboard parameters for Vehicle 1", "#", "# Stack: landd"]


def header(text):
    lines = text.splitlines()
    return lines[:lines.index("# Vehicle-Id Component-Id Name Value Type") + 1]


def test_landd_and_landtools_write_qgcs_header(tmp_path):
    import subprocess
    out = tmp_path / "landd.params"
    r = subprocess.run([str(LANDD), "--vehicle", "fw", "--save-params", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    c_head = header(out.read_text())
    assert c_head[:3] == QGC_HEAD and c_head[3] == "# Vehicle: fw" and c_head[4].startswith("# Version: landd ")
    assert c_head[5:] == ["#", "# Vehicle-Id Component-Id Name Value Type"]
    py = tmp_path / "py.params"
    params.write_qgc(py, {"COM_DISARM_LAND": 2.5, "MPC_USE_HTE": 1}, vehicle="mc")
    p_head = header(py.read_text())
    assert p_head[:3] == QGC_HEAD and p_head[3] == "# Vehicle: mc" and p_head[4].startswith("# Version: landtools ")
    assert p_head[5:] == c_head[5:]
    # QGC's value layout: floats with 18 decimals, integers as integers.
    assert "1\t1\tCOM_DISARM_LAND\t2.500000000000000000\t9\n" in py.read_text()
    assert "1\t1\tMPC_USE_HTE\t1\t6\n" in py.read_text()


def test_read_qgc_checks_a_file_as_landd_does(tmp_path):
    import subprocess
    out = tmp_path / "landd.params"
    r = subprocess.run([str(LANDD), "--param", "COM_DISARM_LAND=3.25", "--save-params", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    spec = landspec.load().params
    values, unknown = params.read_qgc(out, spec)
    assert values["COM_DISARM_LAND"] == 3.25 and len(values) == len(spec) and unknown == []
    # Edited after landd wrote it: its CRC line no longer matches.
    edited = tmp_path / "edited.params"
    edited.write_text(out.read_text().replace("3.250000000000000000", "4.250000000000000000"))
    with pytest.raises(params.ParamsFileError, match=r"edited.params:\d+: landd-crc32 .* does not match"):
        params.read_qgc(edited, spec)
    # Without that line (QGC's own file), read as it is; another autopilot's names are listed.
    qgc = tmp_path / "qgc.params"
    qgc.write_text("\n".join(l for l in edited.read_text().splitlines() if not l.startswith("# landd-crc32"))
                   + "\n1\t1\tSYS_AUTOSTART\t4001\t6\n")
    values, unknown = params.read_qgc(qgc, spec)
    assert values["COM_DISARM_LAND"] == 4.25 and unknown == ["SYS_AUTOSTART"]
    for line, why in (("1\t1\tCOM_DISARM_LAND\t2\t6", "type 6 (an integer) but landd's COM_DISARM_LAND is a float"),
                      ("1\t1\tMPC_USE_HTE\t0.5\t6", "has a fraction"),
                      ("1 1 COM_DISARM_LAND 2 9", "expected 5 tab-separated fields"),
                      ("1\t1\tCOM_DISARM_LAND\tnan\t9", "not a finite value")):
        bad = tmp_path / "bad.params"
        bad.write_text("# Onboard parameters for Vehicle 1\n" + line + "\n")
        with pytest.raises(params.ParamsFileError, match=f"bad.params:2: .*{re.escape(why)}"):
            params.read_qgc(bad, spec)


class FakeNode(threading.Thread):
    """The node's side of the parameter protocol on python-can's virtual bus: values by
    index, range checked on set (landd's own checks are tests/node/test_param_proto.c's).
    Sets are secured as the shipped spec says (landtools/secure.py; the node's own C is
    tests/secoc's): a set counts once its authentication frame verifies, and each reply to
    one is followed by the node's own."""

    def __init__(self, channel, key_file):
        super().__init__(daemon=True)
        spec = landspec.load()
        self.db = spec.params_db
        self.req, self.rep = self.db.get_message_by_name("param_request"), self.db.get_message_by_name("param_reply")
        self.names = {int(k): str(v) for k, v in self.req.get_signal_by_name("index").choices.items()}
        self.info = spec.params
        self.values = {n: float(self.info[n]["default"]) for n in self.names.values()}
        self.sets = []
        self.channel = channel
        self.bus = can.Bus(interface="virtual", channel=channel)
        self.stop = threading.Event()
        self.layouts = secure.layouts(spec.param_protocol)
        self.key = secure.read_key(key_file)
        self.rx_last, self.tx = 0, 0
        self.held = None

    def run(self):
        while not self.stop.is_set():
            m = self.bus.recv(timeout=0.05)
            if m is None:
                continue
            if self.layouts and m.arbitration_id == self.layouts["set_request"].auth_id and self.held is not None:
                fv = secure.verify(self.key, self.layouts["set_request"], self.req.frame_id, self.held,
                                   bytes(m.data), self.rx_last)
                data, self.held = self.held, None
                if fv is not None:
                    self.rx_last = fv
                    self.serve(data)
                continue
            if m.arbitration_id != self.req.frame_id:
                continue
            if self.layouts and m.data[0] == 3:
                self.held = bytes(m.data)
                continue
            self.serve(bytes(m.data))

    def serve(self, raw):
        v = self.req.decode(raw, decode_choices=False)
        op, i, status = int(v["op"]), int(v["index"]), 0
        if op == 2:
            i = next(k for k, n in self.names.items() if paramclient.name_crc(n) == int(v["name_crc"]))
        name = self.names[i]
        if op == 3:
            lo, hi = self.info[name]["min"], self.info[name]["max"]
            if lo <= v["value"] <= hi:
                self.values[name] = float(v["value"])
                self.sets.append(name)
            else:
                status = 5
        data = self.rep.encode(dict(op=op, seq=int(v["seq"]), index=i, status=status, value=self.values[name]))
        self.bus.send(can.Message(arbitration_id=self.rep.frame_id, is_extended_id=False, data=data))
        if self.layouts and op == 3:
            self.tx += 1
            lay = self.layouts["set_reply"]
            auth = secure.auth_frame(self.key, lay, self.rep.frame_id, data, self.tx)
            self.bus.send(can.Message(arbitration_id=lay.auth_id, is_extended_id=False, data=auth))


@pytest.fixture
def key_file(tmp_path):
    k = tmp_path / "vehicle.key"
    secure.generate(k)
    return k


@pytest.fixture
def node(request, key_file):
    n = FakeNode(f"qgc-{request.node.name}", key_file)
    n.start()
    yield n
    n.stop.set()
    n.join()
    n.bus.shutdown()


def test_landparam_saves_and_loads_a_qgc_file(node, key_file, tmp_path, capsys):
    ch = ["-i", "virtual", "-c", node.channel, "--key-file", str(key_file)]
    node.values["COM_DISARM_LAND"] = 3.0
    saved = tmp_path / "vehicle.params"
    assert param_cmd.main([*ch, "save", str(saved)]) == 0
    values, _ = params.read_qgc(saved)
    assert values["COM_DISARM_LAND"] == 3.0 and len(values) == len(node.names)
    assert header(saved.read_text())[:3] == QGC_HEAD
    # A QGC file with another value, and a name landd does not know: set, and listed.
    text = saved.read_text().replace("COM_DISARM_LAND\t3.000000000000000000", "COM_DISARM_LAND\t4.500000000000000000")
    (tmp_path / "edit.params").write_text(text + "1\t1\tSYS_AUTOSTART\t4001\t6\n")
    node.sets.clear()
    assert param_cmd.main([*ch, "load", str(tmp_path / "edit.params")]) == 0
    assert node.values["COM_DISARM_LAND"] == 4.5 and len(node.sets) == len(node.names)
    err = capsys.readouterr().err
    assert "SYS_AUTOSTART" in err and f"{len(node.names)} of {len(node.names)} parameters" in err
    # A damaged file sets nothing.
    (tmp_path / "bad.params").write_text(text.replace("\t4.500000000000000000", "\tfour"))
    node.sets.clear()
    assert param_cmd.main([*ch, "load", str(tmp_path / "bad.params")]) == 2
    assert node.sets == [] and "bad.params:" in capsys.readouterr().err
    # A refused value is named; the others are still set; exit 1.
    (tmp_path / "range.params").write_text(text.replace("COM_DISARM_LAND\t4.500000000000000000",
                                                        "COM_DISARM_LAND\t99.000000000000000000"))
    assert param_cmd.main([*ch, "load", str(tmp_path / "range.params")]) == 1
    assert "COM_DISARM_LAND=99 refused" in capsys.readouterr().err
    assert node.values["COM_DISARM_LAND"] == 4.5


def _run(args, cwd):
    import subprocess
    import sys
    import os
    # From another folder too: this tree's package, not whichever one is installed.
    return subprocess.run([sys.executable, "-m", "landtools", *args], cwd=ROOT if cwd is None else cwd,
                          capture_output=True, text=True, timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_landplot_uses_the_params_beside_the_log_unless_told_otherwise(tmp_path):
    from landtools import flight
    log = tmp_path / "normal.log"
    with open(log, "w") as f:
        flight.write_log(flight.build("normal"), f)
    r = _run(["plot", str(log), "-o", str(tmp_path / "a.png")], None)
    assert r.returncode == 0 and "1 disarm(s)" in r.stdout and "spec's default parameters" in r.stderr, r.stderr
    # ulog2can's .params beside the log: COM_DISARM_LAND -1 never disarms.
    params.write_qgc(tmp_path / "normal.params", {"COM_DISARM_LAND": -1.0})
    r = _run(["plot", str(log), "-o", str(tmp_path / "b.png")], None)
    assert r.returncode == 0 and "0 disarm(s)" in r.stdout, r.stdout + r.stderr
    assert f"parameters of {tmp_path / 'normal.params'} (beside the log" in r.stderr
    # An explicit choice wins, and is said.
    r = _run(["plot", str(log), "-o", str(tmp_path / "c.png"), "--params", "none"], None)
    assert r.returncode == 0 and "1 disarm(s)" in r.stdout and "spec's default" in r.stderr, r.stderr
    params.write_qgc(tmp_path / "other.params", {"COM_DISARM_LAND": 2.0})
    r = _run(["plot", str(log), "-o", str(tmp_path / "d.png"), "--params", str(tmp_path / "other.params")], None)
    assert r.returncode == 0 and "1 disarm(s)" in r.stdout and "other.params" in r.stderr, r.stderr
    r = _run(["plot", str(log), "-o", str(tmp_path / "e.png"), "--node-arg=--param=COM_DISARM_LAND=3"], None)
    # a --param goes over the file beside the log (-1: never) as over any --params
    assert r.returncode == 0 and "1 disarm(s)" in r.stdout, r.stdout + r.stderr


def test_replay_uses_the_params_beside_the_log_unless_told_otherwise(tmp_path):
    from landtools.px4log import synth
    synth.flight(str(tmp_path / "my.ulg"))
    params.write_qgc(tmp_path / "my.params", {"COM_DISARM_LAND": 7.5})
    r = _run(["replay", str(tmp_path / "my.ulg"), "--out", str(tmp_path / "res"), "--no-png"], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    used, _ = params.read_qgc(tmp_path / "res" / "logs" / "my" / "inputs.params")
    assert used["COM_DISARM_LAND"] == 7.5 and len(used) > 1     # the file's value over the log's own
    assert f"parameters of {tmp_path / 'my.params'}" in r.stdout and "parameters from" in r.stderr
    r = _run(["replay", str(tmp_path / "my.ulg"), "--out", str(tmp_path / "res2"), "--no-png", "--params", "log"],
             tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    used, _ = params.read_qgc(tmp_path / "res2" / "logs" / "my" / "inputs.params")
    assert used["COM_DISARM_LAND"] != 7.5 and "my.params" not in r.stdout
    r = _run(["replay", str(tmp_path / "my.ulg"), "--out", str(tmp_path / "res3"), "--params", "nope.params"],
             tmp_path)
    assert r.returncode == 2 and "nope.params" in r.stderr
