"""The generator's contract under every family of spec mutation (spec_mutations.py):
either a clean refusal (non-zero exit, only `file:line:column: key: message` lines and the
summary, no traceback, gen/ untouched, within seconds) or an output that compiles under
-Werror against the real runtime and carries no spec text into code.

A sample of each family runs by default; LANDD_MUTATIONS=all (or a number per family)
runs more, LANDD_MUTATION_SEED another sample."""
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, snapshot
import spec_mutations as sm
import generator_run  # tests/common

ERROR_LINE = re.compile(r"^[^\s:][^:\n]*:\d+:\d+: \S+: .+$")
SUMMARY = re.compile(r"^generator: \d+ error\(s\)|^generator: 1 error;")
# "Within a few seconds": a spec is checked in well under one; the margin is for a loaded machine.
TIME_LIMIT_S = 10.0
CFLAGS = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def _per_family():
    v = os.environ.get("LANDD_MUTATIONS", "3")
    return None if v == "all" else int(v)


MUTATIONS = sm.sample(sm.all_mutations(os.path.join(ROOT, "spec")), _per_family(),
                      seed=int(os.environ.get("LANDD_MUTATION_SEED", "12")))


def _code_only(c_text):
    """C text with comments and string/char literals blanked: what the compiler sees as code."""
    pattern = re.compile(r'//[^\n]*|/\*.*?\*/|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', re.S)
    return pattern.sub(" ", c_text)


def check_contract(spec_dir, gen_dir, mutation=None):
    """Runs the generator on spec_dir into gen_dir and asserts the contract; returns the
    completed process."""
    before = snapshot(gen_dir)
    start = time.monotonic()
    try:
        r = generator_run.run(["--spec", spec_dir, "--out", gen_dir], timeout=3 * TIME_LIMIT_S)
    except subprocess.TimeoutExpired:
        pytest.fail("the generator did not finish")
    took = time.monotonic() - start
    assert "Traceback" not in r.stderr, r.stderr[-3000:]
    assert took < TIME_LIMIT_S, f"took {took:.1f} s"
    if mutation is not None and mutation.same_output:
        assert r.returncode == 0, "refused a spec that only its encoding changed:\n" + r.stderr[-2000:]
        assert snapshot(gen_dir) == before, "the same spec in another encoding generated other code"
    if r.returncode != 0:
        lines = r.stderr.splitlines()
        assert lines and SUMMARY.match(lines[-1]), r.stderr[-2000:]
        bad = [l for l in lines[:-1] if not ERROR_LINE.match(l)]
        assert not bad, f"not file:line:col: key: message: {bad[:3]}"
        assert snapshot(gen_dir) == before, "gen/ changed although the spec was refused"
        if mutation is not None and mutation.typo:
            typo, meant = mutation.typo
            unknown = [l for l in lines if f"unknown key {typo!r}" in l]
            if unknown:
                assert f"did you mean {meant!r}?" in unknown[0], unknown[0]
                assert len(lines) == 2, "a typo is one error, not a cascade:\n" + r.stderr
        return r
    assert not (mutation and mutation.must_refuse), "accepted a spec it must refuse"
    assert r.stderr == "", r.stderr
    _compiles(gen_dir)
    return r


def _compiles(gen_dir):
    sources = sorted(str(p) for p in Path(gen_dir).glob("*.c"))
    core = [os.path.join(ROOT, "runtime", "core", n) for n in ("landd.c", "landd_codec.c", "landd_e2e.c")]
    r = subprocess.run(["gcc", *CFLAGS, "-fsyntax-only", f"-I{os.path.join(ROOT, 'runtime', 'core')}",
                        f"-I{gen_dir}", *sources, *core], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    for p in sorted(Path(gen_dir).glob("*.[ch]")):
        assert sm.MARKER not in _code_only(p.read_text()), f"spec text escaped into the code of {p.name}"
    import cantools
    for p in sorted(Path(gen_dir).glob("*.dbc")):
        db = cantools.database.load_file(str(p), strict=True)
        assert not any(sm.MARKER in m.name for m in db.messages), f"spec text became a message of {p.name}"


@pytest.fixture
def mutated(tmp_path):
    shutil.copytree(os.path.join(ROOT, "spec"), tmp_path / "spec")
    shutil.copytree(os.path.join(ROOT, "gen"), tmp_path / "gen")
    return tmp_path


@pytest.mark.parametrize("family", sm.FAMILIES, ids=[f.__name__ for f in sm.FAMILIES])
def test_every_family_still_finds_its_sites(family):
    """A family whose sites vanished from the shipped spec would pass by testing nothing."""
    produced = {m.family for m in family(os.path.join(ROOT, "spec"))}
    assert produced and produced <= {m.family for m in MUTATIONS}, family.__name__


@pytest.mark.parametrize("mutation", MUTATIONS, ids=[m.id for m in MUTATIONS])
def test_mutation(mutated, mutation):
    mutation.apply(mutated / "spec")
    check_contract(mutated / "spec", mutated / "gen", mutation)
