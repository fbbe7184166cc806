import os
import shutil

import pytest

import generator_run  # tests/common

from paths import GEN, SPEC  # tests/common: the checkout's spec/ and gen/, or an edited copy's

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def run_generator(spec, out, *extra):
    return generator_run.run(["--spec", spec, "--out", out, *extra])


def snapshot(folder):
    """Every file's bytes and mode: what 'unchanged' means."""
    result = {}
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        with open(path, "rb") as f:
            result[name] = (f.read(), os.stat(path).st_mode)
    return result


@pytest.fixture
def workspace(tmp_path):
    """A copy of spec/ and of the committed gen/ (or of the edited copy's, tests/common/paths.py),
    to break and regenerate freely."""
    shutil.copytree(SPEC, tmp_path / "spec")
    shutil.copytree(GEN, tmp_path / "gen")
    return tmp_path
