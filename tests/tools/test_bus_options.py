"""Every bus command takes python-can's own options (-i/--interface, -c/--channel,
-b/--bitrate) and python-can's configuration for what is not given; frames go out with
their own extended flag. On python-can's virtual interface: no vcan needed."""
import os
import subprocess
import sys

import can

from landtools.frame import Frame
from landtools.px4log import frames as px4frames
from paths import ROOT
import pytest

LANDTOOLS = [sys.executable, "-m", "landtools"]


def run(args, **env):
    return subprocess.run([*LANDTOOLS, *args], cwd=ROOT, capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, **env))


def test_monitor_takes_python_can_options():
    r = run(["monitor", "-i", "virtual", "-c", "landtools-test", "-b", "500000", "--once", "--duration", "0.3"])
    assert r.returncode == 0, r.stderr
    assert "landmon landtools-test" in r.stdout


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_the_interface_comes_from_python_cans_configuration():
    # No -i: CAN_INTERFACE (python-can's configuration) chooses it; socketcan would fail on this channel.
    r = run(["monitor", "--channel", "no-such-socketcan-if", "--once", "--duration", "0.2"], CAN_INTERFACE="virtual")
    assert r.returncode == 0, r.stderr
    r = run(["monitor", "--channel", "no-such-socketcan-if", "--once", "--duration", "0.2"],
            CAN_INTERFACE="socketcan")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "no-such-socketcan-if" in r.stderr, r.stderr


def test_param_takes_python_can_options():
    # Nobody answers on the virtual bus: "no reply" (3), not a usage error (2).
    r = run(["param", "-i", "virtual", "-c", "landtools-param", "get", "COM_DISARM_LAND"])
    assert r.returncode == 3, r.stdout + r.stderr


def test_flight_play_and_ulog2can_take_python_can_options():
    for args in (["flight", "play", "--help"], ["ulog2can", "--help"]):
        h = run(args).stdout
        assert all(o in h for o in ("-i INTERFACE", "--interface", "-c", "--channel", "-b BITRATE")), (args, h)


def test_played_frames_keep_their_own_extended_flag():
    with can.Bus(interface="virtual", channel="landtools-ext") as rx, \
            can.Bus(interface="virtual", channel="landtools-ext") as tx:
        sent = [Frame(0x100, b"\x01", 0, extended=True), Frame(0x1ABCDEF, b"\x02", 10, extended=True),
                Frame(0x101, b"\x03", 20)]
        px4frames.play(sent, speed=0, bus=tx)
        got = [rx.recv(1.0) for _ in sent]
    assert [(m.arbitration_id, m.is_extended_id) for m in got] == [(f.id, f.extended) for f in sent]
