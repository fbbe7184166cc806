"""scripts/test-steps, make test's runner: steps in order with the VM run beside them. A
failure on either side fails the run, the steps after --then start only once the run beside
has ended, and a stop takes the run beside down with it."""
import os
import subprocess
import time

from paths import ROOT

FAKE_MAKE = """#!/bin/bash
t=${@: -1}
echo "$t $(date +%s.%N)" >> "$TRACE"
echo "$t $(nice)" >> "$TRACE.nice"
case $t in
  bg-ok) sleep 1; echo bg-ran;;
  bg-two) echo bg-two-ran;;
  bg-fail) echo bg-failing; exit 3;;
  bg-slow) sleep 30; echo never;;
  fail) exit 1;;
esac
echo "done $t $(date +%s.%N)" >> "$TRACE"
"""


def run(tmp_path, *args):
    make = tmp_path / "make"
    make.write_text(FAKE_MAKE)
    make.chmod(0o755)
    trace = tmp_path / "trace"
    trace.write_text("")
    env = dict(os.environ, MAKE=str(make), BUILD=str(tmp_path / "build"), TRACE=str(trace))
    r = subprocess.run([str(ROOT / "scripts" / "test-steps"), *args], env=env, capture_output=True,
                       text=True, timeout=60)
    events = [line.split() for line in trace.read_text().splitlines()]
    nice_file = tmp_path / "trace.nice"
    run.niceness = dict(line.split() for line in nice_file.read_text().splitlines()) if nice_file.exists() else {}
    return r, events


def test_steps_pass_with_the_run_beside_and_then_steps_after_its_end(tmp_path):
    r, events = run(tmp_path, "--beside", "prep:bg-ok", "a", "--then", "b")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "bg-ran" in r.stdout and "all 4 steps passed" in r.stdout, r.stdout
    started = {e[0]: float(e[1]) for e in events if len(e) == 2}
    done = {e[1]: float(e[2]) for e in events if e[0] == "done"}
    assert started["prep"] < done["prep"] <= started["bg-ok"], "the run beside started before its build"
    assert started["b"] >= done["bg-ok"], "a --then step started before the run beside ended"
    base = os.nice(0)
    nice = {k: int(v) - base for k, v in run.niceness.items()}
    beside = min(10, 19 - base)  # nice 10 more, where the caller (make test's own step) leaves room
    assert nice["a"] == beside and nice["bg-ok"] == 0, f"beside the run the steps yield to it: {nice}"
    assert nice["prep"] == 0 and nice["b"] == 0, f"with no run beside the steps run at the caller's priority: {nice}"


def test_a_failed_run_beside_fails_the_run(tmp_path):
    r, _ = run(tmp_path, "--beside", "prep:bg-fail", "a", "b")
    assert r.returncode == 1 and "bg-fail FAILED" in r.stdout and "bg-failing" in r.stdout, r.stdout


def test_a_failed_step_stops_the_run_beside(tmp_path):
    t0 = time.monotonic()
    r, events = run(tmp_path, "--beside", "prep:bg-slow", "a", "fail", "c")
    assert r.returncode == 1 and "fail FAILED" in r.stdout, r.stdout
    assert time.monotonic() - t0 < 20, "the run waited for the run beside"
    assert "c" not in [e[0] for e in events], "a step ran after the failure"
    time.sleep(0.5)
    assert subprocess.run(["pgrep", "-f", "sleep 30"], capture_output=True).returncode != 0, \
        "the run beside outlived the stop"


def test_the_runs_beside_run_one_after_another(tmp_path):
    r, events = run(tmp_path, "--beside", "prep:bg-ok,bg-two", "a", "--then", "b")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "bg-ran" in r.stdout and "bg-two-ran" in r.stdout and "all 5 steps passed" in r.stdout, r.stdout
    started = {e[0]: float(e[1]) for e in events if len(e) == 2}
    done = {e[1]: float(e[2]) for e in events if e[0] == "done"}
    assert done["bg-ok"] <= started["bg-two"], "the second run beside started before the first ended"
    assert started["b"] >= done["bg-two"], "a --then step started before the chain ended"
    base = os.nice(0)
    nice = {k: int(v) - base for k, v in run.niceness.items()}
    assert nice["bg-ok"] == 0 and nice["bg-two"] == 0, nice


def test_a_failed_run_beside_ends_the_chain_and_the_run(tmp_path):
    r, events = run(tmp_path, "--beside", "prep:bg-fail,bg-two", "a", "b")
    assert r.returncode == 1 and "bg-fail FAILED" in r.stdout and "bg-failing" in r.stdout, r.stdout
    assert "bg-two" not in [e[0] for e in events], "the chain went on after a failed run"
    r, _ = run(tmp_path, "--beside", "prep:bg-ok,bg-fail", "a")
    assert r.returncode == 1 and "bg-fail FAILED" in r.stdout and "bg-ran" in r.stdout, r.stdout
