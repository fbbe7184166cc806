"""landd --save-params: the parameters in effect as a QGroundControl file, read back by
--params to the same bytes; no bus needed; a failed write leaves nothing behind."""
import os
import subprocess

import pytest

import paths  # tests/common

LANDD = str(paths.BUILD / "landd")


@pytest.fixture(scope="module", autouse=True)
def node():
    paths.built("landd")


def landd(*args):
    return subprocess.run([LANDD, *args], capture_output=True, text=True, timeout=30)


def test_round_trip_is_byte_for_byte(tmp_path):
    a, b = tmp_path / "a.params", tmp_path / "b.params"
    r = landd("--vehicle", "fw", "--param", "COM_DISARM_LAND=3.25", "--param", "FW_LAUN_DETCN_ON=1",
              "--param", "MPC_THR_HOVER=0.123456789", "--save-params", str(a))
    assert r.returncode == 0, r.stderr
    text = a.read_text()
    assert "1\t1\tCOM_DISARM_LAND\t3.250000000000000000\t9\n" in text
    assert "1\t1\tFW_LAUN_DETCN_ON\t1\t6\n" in text
    assert len([l for l in text.splitlines() if not l.startswith("#")]) == 20
    r = landd("--vehicle", "fw", "--params", str(a), "--save-params", str(b))
    assert r.returncode == 0, r.stderr
    assert b.read_bytes() == a.read_bytes()           # float32 values survive the decimal text exactly
    assert sorted(os.listdir(tmp_path)) == ["a.params", "b.params"]      # no temporary file left


def test_unwritable_target_fails_cleanly(tmp_path):
    r = landd("--save-params", str(tmp_path / "missing-dir" / "x.params"))
    assert r.returncode == 1 and "--save-params" in r.stderr and "No such file or directory" in r.stderr


def test_a_bad_parameter_saves_nothing(tmp_path):
    out = tmp_path / "x.params"
    r = landd("--param", "COM_DISARM_LAND=99", "--save-params", str(out))
    assert r.returncode == 2 and "out of range" in r.stderr and not out.exists()
