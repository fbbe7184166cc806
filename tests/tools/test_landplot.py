"""landplot on a log written by landtools/flight.py: the input-only log goes through build/replay
(the node's logic), and the timeline shows the states where the flight puts them."""
import io
import os
import subprocess
import sys

import pytest

from landtools import candump, flight, spec as landspec, timeline
from landtools.commands import plot as cli

SPEC = landspec.load()
LANDPLOT = [sys.executable, "-m", "landtools", "plot"]


@pytest.fixture(scope="module")
def normal_log(tmp_path_factory):
    sched = flight.build("normal")
    path = tmp_path_factory.mktemp("landplot") / "normal.log"
    with open(path, "w") as f:
        flight.write_log(sched, f)
    return path, sched


def test_png_from_an_input_only_log(normal_log, tmp_path):
    log, _ = normal_log
    out = tmp_path / "normal.png"
    r = subprocess.run([*LANDPLOT, str(log), "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "1 disarm(s)" in r.stdout and "land_state frames" in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and 5_000 < len(data) < 150_000


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_under_landd_build_the_replay_is_built_there(normal_log, tmp_path):
    """An edited copy's tools (LANDD_BUILD, as make test-spec-edit sets it) run that copy's
    build/replay: when it is missing, landplot builds it there, not in the checkout."""
    log, _ = normal_log
    build = tmp_path / "build"
    env = dict(os.environ, LANDD_BUILD=str(build))
    r = subprocess.run([*LANDPLOT, str(log), "-o", str(tmp_path / "n.png")], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 0, r.stderr
    assert (build / "replay").is_file(), "landplot did not build the replay harness in LANDD_BUILD"
    assert "1 disarm(s)" in r.stdout


def test_timeline_puts_landing_and_disarm_after_touchdown(normal_log):
    log, sched = normal_log
    inputs = candump.read_file(log)
    frames = sorted(inputs + cli.replayed(inputs, []), key=lambda f: f.t)
    tl = timeline.build(frames, SPEC)
    ev = sched.events                                  # phase start times, s from the log's start
    touchdown, disarmed = ev["touchdown"], ev["disarmed"]
    landed = [a for a, b in tl.states["landed"] if a > ev["takeoff"]]
    assert len(landed) == 1 and touchdown < landed[0] < touchdown + 2.0
    assert len(tl.disarms) == 1
    assert tl.disarms[0] == pytest.approx(landed[0] + float(SPEC.params["COM_DISARM_LAND"]["default"]), abs=0.1)
    assert tl.armed and tl.armed[0][0] == pytest.approx(ev["arm"], abs=0.11) and tl.armed[0][1] <= disarmed + 0.11
    xs, ys = tl.series[("distance", "dist_bottom")]
    assert max(ys) > 4.0 and len(xs) > 100
    assert not tl.states["freefall"]


def test_a_log_with_the_nodes_frames_is_plotted_as_captured(tmp_path):
    lines = ["(100.000000) vcan0 180#0700000000000000", "(101.000000) vcan0 180#0000000000000001",
             "(101.500000) vcan0 181#0102"]
    log = tmp_path / "cap.log"
    log.write_text("\n".join(lines) + "\n")
    tl = timeline.build(list(candump.read(io.StringIO(log.read_text()))), SPEC)
    assert tl.states["landed"] == [(0.0, 1.0)] and tl.disarms == [1.5]
    r = subprocess.run([*LANDPLOT, str(log), "-o", str(tmp_path / "c.png")], capture_output=True, text=True)
    assert r.returncode == 0 and "2 land_state frames, 1 disarm(s)" in r.stdout   # not replayed


def test_live_capture_on_a_python_can_bus(normal_log, tmp_path):
    """--iface on python-can's in-process virtual bus: what a sender puts on it is plotted."""
    import threading
    import time

    import can
    log, _ = normal_log
    node_frames = cli.replayed(candump.read_file(log), [])[:40]             # the node's first frames (~1.5 s of them)
    sender = can.Bus(interface="virtual", channel="landplot-test")

    def send():
        # Only once landplot's bus is on the channel (python-can's virtual bus keeps one
        # queue a bus): frames sent before it would be lost, and a busy machine may take
        # longer than any fixed delay to get there.
        from can.interfaces import virtual
        end = time.monotonic() + 10
        while len(virtual.channels.get("landplot-test", ())) < 2 and time.monotonic() < end:
            time.sleep(0.01)
        for f in node_frames:
            sender.send(can.Message(arbitration_id=f.id, is_extended_id=False, data=f.data))
    th = threading.Thread(target=send)
    th.start()
    out = tmp_path / "live.png"
    rc = cli.main(["--iface", "landplot-test", "--bustype", "virtual", "--duration", "1.5", "--replay", "never",
                   "--save-log", str(tmp_path / "live.log"), "-o", str(out)])
    th.join()
    sender.shutdown()
    assert rc == 0 and out.read_bytes()[:4] == b"\x89PNG"
    saved = list(candump.read(open(tmp_path / "live.log")))
    assert [(f.id, f.data) for f in saved] == [(f.id, f.data) for f in node_frames]
