"""Which spec/, gen/ and build/ the pytest suites test: the checkout's by default, or an
edited copy's when LANDD_SPEC, LANDD_GEN and LANDD_BUILD name one (make test-spec-edit
runs the machinery's tests on the worked example's spec that way). The landtools package
honours the same variables (landtools/checkout.py), so a tool run by a test decodes with
the spec the node under test was built from. pytest finds this module through
pyproject.toml's pythonpath."""
import glob
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = Path(os.environ.get("LANDD_SPEC") or ROOT / "spec")
GEN = Path(os.environ.get("LANDD_GEN") or ROOT / "gen")
BUILD = Path(os.environ.get("LANDD_BUILD") or ROOT / "build")
# True when the suites run on such a copy: a test whose subject is the shipped spec's
# text itself (its committed gen/, exact names of the shipped vehicles) is not for it.
EDITED = SPEC.resolve() != (ROOT / "spec").resolve()


def make_vars():
    """make's GEN= and BUILD= for the folders above (to build what a test needs there);
    none for the checkout's own, so make builds exactly what `make` alone would."""
    return [f"GEN={GEN}", f"BUILD={BUILD}"] if EDITED else []


def make_target(under_build):
    """The make target that builds BUILD/under_build: make's rules name the checkout's own
    as build/..., relative (an absolute path would match no rule on a fresh clone, where
    the file is not there yet), and an edited copy's by the absolute BUILD= make_vars gives."""
    return str(BUILD / under_build) if EDITED else f"build/{under_build}"


def built(under_build):
    """BUILD/under_build as a str, made by make first (from this tree's sources, never a
    binary an earlier run left); a failed build fails the calling test with make's errors."""
    import subprocess
    r = subprocess.run(["make", "-s", "-C", str(ROOT), *make_vars(), make_target(under_build)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return str(BUILD / under_build)


def px4_logs(folder):
    """The .ulg files in folder, for a test that checks landd against real PX4 logs. Without
    them the test fails, saying so (CI has ../shared beside the clone): it is skipped only
    when NO_PX4_LOGS=1 asks for that (make's NO_PX4_LOGS=1 does the same for make's checks)."""
    found = sorted(glob.glob(os.path.join(str(folder), "*.ulg")))
    if found:
        return found
    if os.environ.get("NO_PX4_LOGS") == "1":
        pytest.skip(f"NO_PX4_LOGS=1: no PX4 logs in {folder}, real-log agreement not checked")
    pytest.fail(f"no PX4 logs in {folder} (LOGS=dir; NO_PX4_LOGS=1 leaves this check out)")
