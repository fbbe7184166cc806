"""build/replay on hostile input: every line of a candump -l log is a frame or one error line
naming file:line; outputs never overwrite inputs; a timestamp far in the future costs a
bounded number of steps; bad arguments are usage errors (exit 2), bad lines exit 1."""
import os
import signal
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import paths  # tests/common: the checkout's build/, or an edited copy's

REPLAY = str(paths.BUILD / "replay")
GOOD = "(1700000000.100000) vcan0 105#0011223344556677"


@pytest.fixture(scope="module", autouse=True)
def built():
    r = subprocess.run(["make", "-s", "-C", ROOT, *paths.make_vars(), paths.make_target("replay")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def run(*args, timeout=30):
    return subprocess.run([REPLAY, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def frames_read(stderr):
    # the summary line: "replay: vehicle mc: N frames (...)"
    line = [l for l in stderr.splitlines() if " frames (" in l][-1]
    return int(line.split(": ")[2].split()[0])


# Mutations of one good line, by family: each must be refused with its line number.
BAD_LINES = {
    "spaces in data": "(1700000000.100000) vcan0 105# 6 0 0",
    "non-hex data": "(1700000000.100000) vcan0 105#00GG",
    "odd digit count": "(1700000000.100000) vcan0 105#001",
    "nine bytes": "(1700000000.100000) vcan0 105#001122334455667788",
    "negative time": "(-1700000000.100000) vcan0 105#00",
    "overflowing time": "(18446744073709.551615) vcan0 102#000000000000",
    "short microseconds": "(1700000000.1) vcan0 105#00",
    "no timestamp": "vcan0 105#00",
    "no interface": "(1700000000.100000) 105#00",
    "standard id above 0x7FF": "(1700000000.100000) vcan0 900#00",
    "id of 5 digits": "(1700000000.100000) vcan0 12345#00",
    "id of 9 digits": "(1700000000.100000) vcan0 123456789#00",
    "CAN FD": "(1700000000.100000) vcan0 105##10011",
    "text after RTR": "(1700000000.100000) vcan0 105#Rxyz",
    "binary junk": "(1700000000.100000) vcan0 105#00\x01\x02",
    "NUL byte": "(1700000000.100000) vcan0 105#00\x0011",  # a C string would end at it: 105#00
    "overlong": "(1700000000.100000) vcan0 105#" + "00" * 400,
}


@pytest.mark.parametrize("name", sorted(BAD_LINES))
def test_each_bad_line_is_one_error_naming_file_and_line(tmp_path, name):
    log = tmp_path / "in.log"
    log.write_text("\n".join([GOOD, BAD_LINES[name], GOOD]) + "\n")
    r = run(log)
    assert r.returncode == 1, r.stderr
    errors = [l for l in r.stderr.splitlines() if l.startswith(f"replay: {log}:")]
    assert len(errors) == 1 and errors[0].startswith(f"replay: {log}:2: "), r.stderr
    assert frames_read(r.stderr) == 2  # the good lines around it, nothing made of the bad one


def test_good_variants_are_frames(tmp_path):
    log = tmp_path / "in.log"
    log.write_text("\n".join([
        "# a comment", "",
        "(1700000000.100000) vcan0 105#",                  # no data
        "(1700000000.100001) can0 1ABCDEF0#00",            # extended
        "(1700000000.100002) vcan0 123#R",                 # remote request
        "(1700000000.100003) vcan0 123#R8",
        "(1700000000.100004) vcan0 20000004#0000000000000000",  # error frame
        "(1700000000.100005) vcan0 105#aAbBcCdDeEfF0011",  # either case of hex
    ]) + "\r\n")
    r = run(log)
    assert r.returncode == 0, r.stderr
    assert frames_read(r.stderr) == 6


def test_an_output_that_is_an_input_is_refused(tmp_path):
    log = tmp_path / "in.log"
    log.write_text(GOOD + "\n")
    for opt in ("-o", "--csv", "--trace"):
        r = run(opt, log, log)
        assert r.returncode == 2 and "is an input and an output" in r.stderr, (opt, r.stderr)
        assert log.read_text() == GOOD + "\n"
    link = tmp_path / "alias.log"
    os.symlink(log, link)
    assert run("-o", link, log).returncode == 2
    r = run("-o", tmp_path / "o.log", "--csv", tmp_path / "o.log", log)
    assert r.returncode == 2 and "given for two outputs" in r.stderr, r.stderr


def test_arguments_are_checked(tmp_path):
    log = tmp_path / "in.log"
    log.write_text(GOOD + "\n")
    assert run("--from", "soon", log).returncode == 2
    assert run("--from", "-5", log).returncode == 2
    assert run(tmp_path).returncode == 1  # a directory
    r = run(*([log] * 65))
    assert r.returncode == 2 and "at most 64" in r.stderr
    assert run(*([log] * 64)).returncode == 0


def test_a_far_future_timestamp_costs_bounded_steps(tmp_path):
    log, out = tmp_path / "in.log", tmp_path / "out.log"
    log.write_text(GOOD + "\n(999999999999.000000) vcan0 105#0011223344556677\n")
    t0 = time.monotonic()
    r = run("-o", out, log, timeout=60)
    assert r.returncode == 0, r.stderr
    assert time.monotonic() - t0 < 20
    steps = int(r.stderr.split(" steps (")[0].split()[-1])
    # at most an hour of backup steps at 50 ms, and one more: not 2e10 of them
    assert steps <= 3600 * 20 + 10, r.stderr
    assert out.stat().st_size < 5_000_000


# --- the outputs: replaced whole when the run is over, or left as they were -------------

STEP = "(1700000000.100000) vcan0 100#0000000000000000"  # local_velocity: the node steps and sends


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_a_write_error_is_an_error(tmp_path):
    log = tmp_path / "in.log"
    log.write_text(STEP + "\n")
    for opt in ("-o", "--csv", "--trace"):
        r = run(opt, "/dev/full", log)
        assert r.returncode == 1 and "/dev/full: write: No space left on device" in r.stderr, (opt, r.stderr)


def test_a_run_that_fails_leaves_the_outputs_as_they_were(tmp_path):
    log, out = tmp_path / "in.log", tmp_path / "out.log"
    log.write_text(STEP + "\n")
    out.write_text("the last good run\n")
    r = run("-o", out, "--csv", tmp_path / "new.csv", log, tmp_path / "missing.log")
    assert r.returncode == 1 and "missing.log" in r.stderr
    assert out.read_text() == "the last good run\n" and not (tmp_path / "new.csv").exists()
    assert _leftovers(tmp_path) == []
    r = run("-o", tmp_path, log)  # a folder
    assert r.returncode == 1 and _leftovers(tmp_path) == []


def test_outputs_replace_the_file_a_link_names(tmp_path):
    log, real, link = tmp_path / "in.log", tmp_path / "real.log", tmp_path / "link.log"
    log.write_text(STEP + "\n")
    real.write_text("old\n")
    os.symlink(real.name, link)
    assert run("-o", link, log).returncode == 0
    assert link.is_symlink() and real.read_text().startswith("(1700000000.")
    assert _leftovers(tmp_path) == []


def test_an_interrupted_run_leaves_the_output_as_it_was(tmp_path):
    """SIGTERM while it writes: the old file stays, the temporary one goes."""
    log, out = tmp_path / "in.log", tmp_path / "out.log"
    log.write_text((STEP + "\n") * 1_000_000)  # ~0.5 s of replay: time to stop it half-way
    out.write_text("the last good run\n")
    p = subprocess.Popen([REPLAY, "-o", str(out), str(log)], stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 20
    while not _leftovers(tmp_path) and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.001)
    p.send_signal(signal.SIGSTOP)  # half-way, held there
    assert _leftovers(tmp_path), "the replay finished before it could be interrupted"
    p.send_signal(signal.SIGTERM)
    p.send_signal(signal.SIGCONT)
    assert p.wait(timeout=20) == -signal.SIGTERM
    assert out.read_text() == "the last good run\n"
    assert _leftovers(tmp_path) == []
