"""LANDD_SECURE_SETS (runtime/node/param_secure.h; the firmware's FW_SECURE): a build states
whether it secures parameter sets, and the compiler refuses it where that disagrees with the
spec, so an edited spec never makes a node serve unsigned sets, nor silently drops the
statement. With 0 (from a spec without param_protocol.secure, as bench/secure/run's flash row
builds it), the node loop's secured path is left out."""
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
CC = os.environ.get("CC", "cc")


@pytest.fixture(scope="module")
def nosec_gen(tmp_path_factory):
    d = tmp_path_factory.mktemp("nosec")
    subprocess.run([sys.executable, "bench/secure/spec_without_secure.py", "spec", str(d / "spec")], cwd=ROOT,
                   check=True)
    doc = yaml.safe_load((d / "spec" / "frames.yaml").read_text())
    assert "secure" not in doc["param_protocol"]
    subprocess.run([sys.executable, "-m", "generator", "--spec", str(d / "spec"), "--out", str(d / "gen")], cwd=ROOT,
                   check=True, capture_output=True)
    return d / "gen"


def _compile(tmp_path, gen, value):
    obj = tmp_path / f"node_loop-{value}.o"
    r = subprocess.run([CC, "-std=c11", "-c", "-Iruntime/core", "-Iruntime/node", "-Iruntime/dronecan", f"-I{gen}",
                        f"-DLANDD_SECURE_SETS={value}", "runtime/node/node_loop.c", "-o", str(obj)], cwd=ROOT,
                       capture_output=True, text=True)
    return r, obj


def _undefined(obj):
    return subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout


def test_the_shipped_spec_refuses_a_build_without_the_secure_code(tmp_path):
    r, _ = _compile(tmp_path, ROOT / "gen", 0)
    assert r.returncode != 0 and "LANDD_SECURE_SETS=0 but the spec secures sets" in r.stderr, r.stderr
    r, obj = _compile(tmp_path, ROOT / "gen", 1)
    assert r.returncode == 0, r.stderr
    assert "param_secure_frame" in _undefined(obj)


def test_a_spec_without_secured_sets_refuses_a_build_that_says_it_secures_them(tmp_path, nosec_gen):
    r, _ = _compile(tmp_path, nosec_gen, 1)
    assert r.returncode != 0 and "LANDD_SECURE_SETS=1 but the spec does not secure sets" in r.stderr, r.stderr
    r, obj = _compile(tmp_path, nosec_gen, 0)
    assert r.returncode == 0, r.stderr
    assert "param_secure" not in _undefined(obj), "the secured path is still compiled in"


def test_only_0_or_1(tmp_path):
    r, _ = _compile(tmp_path, ROOT / "gen", 2)
    assert r.returncode != 0 and "must be 0 or 1" in r.stderr, r.stderr
