"""build/firmware/replay takes build/replay's arguments and exits as it does: the same
status for a parameter or usage error (2), a bad input line (1, the rest still replayed),
a missing input (1); the firmware refuses a configuration the host could not have sent.
The host half is build/replay's own C code (replay-prep), so the messages are its too."""
import subprocess

import pytest

from fwpaths import ELF, FW_REPLAY, REPLAY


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
    said = [l for l in ea.splitlines() if ":1: " in l]
    assert said and said == [l for l in eb.splitlines() if ":1: " in l], (ea, eb)  # the same message
    assert oa == ob and oa, "the frames after the bad line are replayed the same"


def test_error_frames_reach_the_firmware(tmp_path):
    """An error frame (CAN_ERR_FLAG) goes over as "!F": the node counts it either way."""
    log = tmp_path / "in.log"
    ts = [1_020_000 + 10_000 * i for i in range(120)]
    log.write_text(GOOD + "".join(f"({t // 1_000_000}.{t % 1_000_000:06d}) vcan0 20000004#0000000000000000\n"
                                  for t in ts))
    (ra, oa, ea), (rb, ob, eb) = both([str(log)], tmp_path)
    assert (ra, rb) == (0, 0), (ea, eb)
    assert oa == ob and oa, "the same frames, node_health's error count included"
    assert "frames=122" in eb, eb


def test_missing_input(tmp_path):
    (ra, _, _), (rb, _, eb) = both([str(tmp_path / "none.log")], tmp_path)
    assert (ra, rb) == (1, 1), eb


def test_firmware_refuses_a_bad_configuration(tmp_path):
    """A blob the firmware's own check refuses (as if damaged on the way): nothing runs."""
    from landtools.fwqemu import run_stream, stream_loader
    frames = [b"@00000000000F4240\r", b"t1058" + b"00" * 8 + b"\r", b"@00000000000F6950\r", b"t1008" + b"00" * 8 + b"\r"]
    stream = b"!R\r!Vmc\r!B4C445053" + b"00" * 8 + b"\r!A\rO\r" + b"".join(frames)
    path = tmp_path / "stream.bin"
    stream_loader(str(path), stream)
    with open(tmp_path / "out.log", "w") as out:
        written, refused, st = run_stream(str(path), out, "vcan0", ELF)
    assert written == 0
    assert refused[0] != "refused" and len(refused) == 1 + len(frames), refused  # the blob, each @ and frame
    assert st["frames"] == "0"
