"""Equivalence, deterministic: the firmware in QEMU (build/firmware/replay) sends exactly the
frames build/replay does, for every scripted flight and every PX4 log in ../shared/logs.

Both are run with the same arguments (the scenario's vehicle and --param; a log's profile
vehicle and the parameters taken from it). land_state and disarm must be byte-identical;
the other output frames (node_status, node_health, parameter replies) are compared too and
reported separately. Without ../shared/logs the PX4 log case is skipped and says so.
"""
import glob
import json
import os
import subprocess
import sys

import pytest

from fwpaths import FW_REPLAY, LOGS, REPLAY
import paths  # tests/common

from landtools import flight

LAND_STATE, DISARM = "180", "181"  # gen/landd_frames.h: LANDD_FRAME_LAND_STATE_ID, _DISARM_ID


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{' '.join(cmd)} exited {r.returncode}:\n{r.stderr}"
    return r


def frame_id(line):
    return line.split()[2].split("#")[0]


def compare(tmp_path, name, args, log):
    ref, fw = tmp_path / f"{name}.replay.log", tmp_path / f"{name}.firmware.log"
    run([REPLAY] + args + ["-o", str(ref), str(log)])
    run([FW_REPLAY] + args + ["-o", str(fw), str(log)])
    a, b = ref.read_text().splitlines(), fw.read_text().splitlines()
    assert a, f"{name}: build/replay sent nothing: nothing would be compared"
    safety = [(x, y) for x, y in zip([l for l in a if frame_id(l) in (LAND_STATE, DISARM)],
                                      [l for l in b if frame_id(l) in (LAND_STATE, DISARM)])]
    n_a = sum(frame_id(l) in (LAND_STATE, DISARM) for l in a)
    n_b = sum(frame_id(l) in (LAND_STATE, DISARM) for l in b)
    first = next((p for p in safety if p[0] != p[1]), None)
    assert n_a == n_b and first is None, (
        f"{name}: land_state/disarm differ: {n_a} vs {n_b} frames; first difference {first}")
    other = next(((i, x, y) for i, (x, y) in enumerate(zip(a, b)) if x != y), None)
    assert len(a) == len(b) and other is None, (
        f"{name}: land_state/disarm agree, the other frames do not: {len(a)} vs {len(b)} lines, "
        f"first difference {other}")
    return len(a)


@pytest.mark.parametrize("name", sorted(flight.SCENARIOS))
def test_scripted_flight(tmp_path, name):
    sc = flight.SCENARIOS[name]
    log = tmp_path / f"{name}.in.log"
    with open(log, "w") as f:
        subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", name],
                       stdout=f, stderr=subprocess.DEVNULL, check=True)
    args = ["--vehicle", sc.vehicle]
    for p in sc.node_params:
        args += ["--param", p]
    compare(tmp_path, name, args, log)


ULOGS = sorted(glob.glob(os.path.join(LOGS, "*.ulg")))


@pytest.mark.parametrize("ulog", ULOGS or ["none"], ids=os.path.basename)
def test_px4_log(tmp_path, ulog):
    if not ULOGS:
        paths.px4_logs(LOGS)  # fails (or, with NO_PX4_LOGS=1, skips) saying there are none
    name = os.path.splitext(os.path.basename(ulog))[0]
    out = tmp_path / f"{name}.in.log"
    run([sys.executable, "-m", "landtools", "ulog2can", ulog, "-o", str(out), "--params-from-log", "-q"])
    meta = json.loads(out.with_suffix(".json").read_text())
    # landtools replay (tools/replay-all before): the profile's vehicle and the parameters the converter took from the log.
    args = ["--vehicle", meta["vehicle"], "--params", str(out.with_suffix(".params"))]
    compare(tmp_path, name, args, out)
