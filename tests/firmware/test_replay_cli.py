"""build/firmware/replay takes build/replay's arguments and exits as it does: the same
status for a parameter or usage error (2), a bad input line (1, the rest still replayed),
a missing input (1); the firmware refuses a configuration the host could not have sent."""
import os
import subprocess
import sys

import pytest

from fwpaths import FW_REPLAY, REPLAY, ROOT

sys.path.insert(0, os.path.join(ROOT, "firmware", "host"))

GOOD = "(1.000000) vcan0 105#0000000000000000\n(1.010000) vcan0 100#0000000000000000\n"


def both(args, tmp_path):
    out = []
    for exe in (REPLAY, FW_REPLAY):
        o = tmp_path / "out.log"
        r = subprocess.run([exe] + args + ["-o", str(o)], capture_output=True, text=True, timeout=120)
        out.append((r.returncode, o.read_text() if o.exists() else None, r.stderr))
        if o.exists():
            o.unlink()
    return out


@pytest.mark.parametrize("args, status", [
    (["--param", "COM_DISARM_LAND=99"], 2),   # out of range
    (["--param", "NO_SUCH=1"], 2),            # unknown parameter
    (["--vehicle", "submarine"], 2),          # unknown vehicle
    (["--bogus"], 2),                         # unknown option
])
def test_configuration_errors(tmp_path, args, status):
    log = tmp_path / "in.log"
    log.write_text(GOOD)
    (ra, _, ea), (rb, _, eb) = both(args + [str(log)], tmp_path)
    assert ra == status, ea
    assert rb == status, eb


def test_bad_line_still_replays_the_rest(tmp_path):
    log = tmp_path / "in.log"
    log.write_text("this is not a frame\n" + GOOD)
    (ra, oa, ea), (rb, ob, eb) = both([str(log)], tmp_path)
    assert (ra, rb) == (1, 1), (ea, eb)
    assert "in.log:1: not a candump -l frame line" in eb
    assert oa == ob and oa, "the frames after the bad line are replayed the same"


def test_missing_input(tmp_path):
    (ra, _, _), (rb, _, eb) = both([str(tmp_path / "none.log")], tmp_path)
    assert (ra, rb) == (1, 1), eb


def test_firmware_refuses_a_bad_configuration(tmp_path):
    """A blob the firmware's own check refuses (as if damaged on the way): nothing runs."""
    import replay as m  # firmware/host/replay.py, what make installs as build/firmware/replay
    log = tmp_path / "in.log"
    log.write_text(GOOD)
    stream, frames, status = m.build_stream("mc", "4C445053" + "00" * 8, [str(log)], sys.stderr)
    with open(tmp_path / "out.log", "w") as out:
        written, refused, st = m.run_firmware(stream, out, "vcan0")
    assert written == 0
    assert refused[0] != "refused" and len(refused) == 1 + 2 * frames, refused  # the blob, each @ and frame
    assert st["frames"] == "0"
