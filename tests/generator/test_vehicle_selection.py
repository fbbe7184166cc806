"""Build-time vehicle selection: `make VEHICLES="..."` leaves the other vehicles' tables out
of the build, and the node then refuses them by name."""
import os
import subprocess

import pytest

from conftest import ROOT

# make check leaves these out (make test runs them): pyproject.toml's `slow` marker.
pytestmark = pytest.mark.slow


def _build(tmp_path, vehicles):
    build = tmp_path / "build"
    r = subprocess.run(["make", "-s", f"BUILD={build}", f"VEHICLES={vehicles}", f"{build}/landd"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return build


def _landd(build, *args):
    return subprocess.run([str(build / "landd"), *args], capture_output=True, text=True, timeout=30)


def test_a_build_without_a_vehicle_refuses_it_by_name(tmp_path):
    build = _build(tmp_path, "mc vtol")
    r = _landd(build, "--iface", "vcan0", "--vehicle", "fw")
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, f"expected one line, got: {r.stderr}"
    assert "unknown vehicle" in lines[0] and "--vehicle fw" in lines[0], lines[0]
    assert _known(lines[0]) == {"mc", "vtol"}, lines[0]
    # The help lists what the build holds, and only that.
    h = _landd(build, "--help")
    assert h.returncode == 0
    assert _known(h.stdout) == {"mc", "vtol"}, h.stdout


def _known(text):
    """The vehicle names after 'known:' up to the closing parenthesis."""
    part = text.split("known:", 1)[1].split(")", 1)[0]
    return {w.strip(" ,;\n") for w in part.replace(",", " ").split()}


def test_the_omitted_tables_are_not_linked(tmp_path):
    only_mc = _build(tmp_path / "a", "mc")
    everything = _build(tmp_path / "b", " ".join(sorted(
        f[len("landd_vehicle_"):-2] for f in os.listdir(os.path.join(ROOT, "gen"))
        if f.startswith("landd_vehicle_") and f.endswith(".c"))))
    sym = subprocess.run(["nm", str(only_mc / "landd")], capture_output=True, text=True).stdout
    assert "landd_vehicle_mc" in sym
    assert "landd_vehicle_fw" not in sym and "landd_vehicle_vtol" not in sym
    assert os.path.getsize(only_mc / "liblandd.a") < os.path.getsize(everything / "liblandd.a")


def test_a_build_with_no_vehicle_is_a_compile_error(tmp_path):
    build = tmp_path / "build"
    r = subprocess.run(["make", "-s", f"BUILD={build}", "VEHICLES=none", f"{build}/liblandd.a"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0
    assert "#error" in r.stderr or "error:" in r.stderr
