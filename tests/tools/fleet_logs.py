"""Small synthetic archives for the fleet replay tests (tests/tools/test_fleet_*.py): a few
short flights of different PX4 generations, a damaged copy and a file that is no ULog."""
import json
import os
import subprocess
import sys

from landtools.px4log import synth

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REPLAY = os.path.join(ROOT, "build", "replay")
GOOD = ("a_114", "b_115", "c_19")
BAD = ("junk", "cut")


def harness():
    """build/replay, built if missing; a test that needs it fails when it cannot be built."""
    if not os.path.exists(REPLAY):
        r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
        assert r.returncode == 0, f"build/replay cannot be built: {r.stderr}"
    return REPLAY


def archive(d):
    """Five logs in folder d: three flights (1.14, 1.15, 1.9), one not a ULog, one cut short."""
    os.makedirs(d, exist_ok=True)
    synth.flight(os.path.join(d, "a_114.ulg"), "1.14")
    synth.flight(os.path.join(d, "b_115.ulg"), "1.15", uuid="B2")
    synth.flight(os.path.join(d, "c_19.ulg"), "1.9", period_us=4000, uuid="C3")
    with open(os.path.join(d, "junk.ulg"), "wb") as f:
        f.write(b"this is not a ULog")
    with open(os.path.join(d, "a_114.ulg"), "rb") as f:
        data = f.read()
    with open(os.path.join(d, "cut.ulg"), "wb") as f:   # the header and definitions, then cut mid-data
        f.write(data[:len(data) // 50])
    return d


def replay(args, timeout=300, **kw):
    """landtools replay as make replay runs it; returns the CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "landtools", "replay", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT, **kw)


def results(path):
    with open(path) as f:
        return json.load(f)


def without_timings(row):
    """A row less what depends on the run rather than the log (timings, reuse, where its files went)."""
    return {k: v for k, v in row.items() if k not in ("seconds", "reused", "png")}
