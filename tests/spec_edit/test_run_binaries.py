"""tests/run-binaries counts the shipped detector's checks apart from the machinery."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "tests" / "run-binaries"
SHIPPED = [l.strip() for l in (ROOT / "tests" / "shipped-detector").read_text().splitlines() if l.strip() and not l.startswith("#")]


def fake(tmp_path, name, ok):
    d = tmp_path / ("ok" if ok else "bad")
    d.mkdir(exist_ok=True)
    p = d / name
    p.write_text(f"#!/bin/sh\nexit {0 if ok else 1}\n")
    p.chmod(0o755)
    return str(p)


def run(*args):
    r = subprocess.run([str(RUN), *args], capture_output=True, text=True)
    return r.returncode, r.stdout.splitlines()


def test_the_list_names_built_tests():
    assert SHIPPED and all(any((ROOT / "tests" / d / f"{n}.c").is_file() for d in ("core", "node")) for n in SHIPPED), SHIPPED


def test_counts_apart(tmp_path):
    bins = [fake(tmp_path, SHIPPED[0], False), fake(tmp_path, SHIPPED[1], True), fake(tmp_path, "test_codec", True)]
    rc, out = run(*bins)
    assert rc == 1
    assert out[0].startswith("shipped-detector checks: 1 passed, 1 failed")
    assert "machinery: 1 passed, 0 failed" in out
    assert out[-1] == "binaries: 2 passed, 1 failed"
    rc, out = run("--shipped-may-fail", *bins)
    assert rc == 0 and out[-1] == "binaries: 1 passed, 0 failed"


def test_a_machinery_failure_fails_even_when_shipped_may_fail(tmp_path):
    rc, out = run("--shipped-may-fail", fake(tmp_path, SHIPPED[0], True), fake(tmp_path, "test_node", False))
    assert rc == 1 and "machinery: 0 passed, 1 failed" in out and out[-1] == "binaries: 0 passed, 1 failed"
