"""The spin models: a correct spec proves its properties, and a broken one is caught."""
import os
import shutil
import subprocess

import pytest

from conftest import ROOT, run_generator

# make check leaves these out (make test runs them): pyproject.toml's `slow` marker.
pytestmark = pytest.mark.slow

assert shutil.which("spin"), "spin is missing: run scripts/install-deps"


def verify(model):
    return subprocess.run([os.path.join(ROOT, "scripts", "verify"), str(model)], capture_output=True, text=True,
                          timeout=600)


def broken(workspace, file, old, new):
    path = workspace / "spec" / file
    text = path.read_text()
    assert text.count(old) == 1
    path.write_text(text.replace(old, new))
    out = workspace / "out"
    r = run_generator(str(workspace / "spec"), str(out))
    assert r.returncode == 0, r.stderr
    return out


def test_fixed_wing_model_holds():
    r = verify(os.path.join(ROOT, "gen", "landd_fw.pml"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "all properties hold" in r.stdout


def test_landed_skipping_maybe_landed_is_caught(workspace):
    out = broken(workspace, "vehicles/mc.yaml", "    expr: disarmed or maybe_landed\n",
                 "    expr: disarmed or ground_contact\n")
    r = verify(out / "landd_mc.pml")
    assert r.returncode != 0
    assert "f_landed" in r.stderr and "f_maybe_landed" in r.stderr


def test_disarm_without_its_dwell_is_caught(workspace):
    out = broken(workspace, "vehicles/common.yaml", "    rise: COM_DISARM_LAND\n", "    rise: 0\n")
    r = verify(out / "landd_fw.pml")
    assert r.returncode != 0
    assert "f_disarm_request" in r.stderr


def test_disarm_with_negative_parameter_is_caught(workspace):
    out = broken(workspace, "vehicles/common.yaml", "set: COM_DISARM_LAND > 0 and armed",
                 "set: COM_DISARM_LAND != 0 and armed")
    r = verify(out / "landd_fw.pml")
    assert r.returncode != 0
    assert "P_COM_DISARM_LAND<0" in r.stderr.replace(" ", "")


def test_disarm_on_a_lost_input_is_caught(workspace):
    """The loss branch is searched only where it changes the value: a request that a lost
    input sets to true must still be found true while disarmed (generator/promela.py)."""
    text = (workspace / "spec" / "vehicles" / "common.yaml").read_text()
    block = text[text.index("  - state: disarm_request"):]
    assert block.count("    on_lost: false\n") == 1
    (workspace / "spec" / "vehicles" / "common.yaml").write_text(
        text.replace(block, block.replace("    on_lost: false\n", "    on_lost: true\n")))
    out = workspace / "out"
    r = run_generator(str(workspace / "spec"), str(out))
    assert r.returncode == 0, r.stderr
    r = verify(out / "landd_fw.pml")
    assert r.returncode != 0
    assert "f_disarm_request" in r.stderr
