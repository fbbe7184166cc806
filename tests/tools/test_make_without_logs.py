"""The real-log checks in make fail when their PX4 logs are missing, and say so; only
NO_PX4_LOGS=1 leaves them out, loudly (never a silent pass)."""
import subprocess

import pytest

import paths  # tests/common

ABSENT = "/nonexistent/px4-logs"


def make(*args):
    return subprocess.run(["make", "-s", "-C", str(paths.ROOT), *paths.make_vars(), *args],
                          capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("target,var", [("test-replay", "LOGS"), ("test-replay-generations", "LOGS_GEN"),
                                        ("test-replay-dronecan", "LOGS"), ("test-replay-dronecan", "LOGS_GEN")])
def test_missing_logs_fail_the_check(target, var):
    r = make(target, f"{var}={ABSENT}")
    assert r.returncode != 0, r.stdout + r.stderr
    assert f"{target}: no {ABSENT}" in r.stderr and "PX4 logs are needed" in r.stderr, r.stderr


@pytest.mark.parametrize("target,var", [("test-replay", "LOGS"), ("test-replay-generations", "LOGS_GEN"),
                                        ("test-replay-dronecan", "LOGS"), ("test-replay-dronecan", "LOGS_GEN")])
def test_no_px4_logs_leaves_them_out_loudly(target, var):
    r = make(target, f"{var}={ABSENT}", "NO_PX4_LOGS=1")
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{target}: NOT CHECKED" in r.stdout, r.stdout
