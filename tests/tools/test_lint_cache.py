"""scripts/lint/tidy-cached: make lint's clang-tidy keeps each unit's findings, and must never
serve a stale one: an edit to the unit or to a header it includes is analysed again."""
import shutil
import subprocess
from pathlib import Path

import pytest

from paths import ROOT

TOOL = ROOT / "scripts" / "lint" / "tidy-cached"
CHECKS = "-*,clang-analyzer-core.NullDereference"
SAFE = "#define TARGET(p) (&(p))\n"
NULL = "#define TARGET(p) ((int *)0)\n"


def run(work, *files):
    if not shutil.which("clang-tidy"):
        pytest.fail("clang-tidy is missing: scripts/install-deps installs it")
    r = subprocess.run([str(TOOL), str(work / "cache"), CHECKS, *files, "--", "-std=c11", f"-I{work}"],
                       cwd=work, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_a_header_edit_is_analysed_again_and_an_unchanged_unit_is_served(tmp_path):
    (tmp_path / "probe.h").write_text(SAFE)
    (tmp_path / "a.c").write_text('#include "probe.h"\nint a(void) { int v = 1; return *TARGET(v); }\n')
    (tmp_path / "b.c").write_text("int b(void) { int *p = 0; return *p; }\n")
    first = run(tmp_path, "a.c", "b.c")
    assert "a.c" not in first and "b.c:1:" in first and "NullDereference" in first
    entries = sorted(p.name for p in (tmp_path / "cache").iterdir())
    assert run(tmp_path, "a.c", "b.c") == first
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == entries, "an unchanged unit ran again"
    (tmp_path / "probe.h").write_text(NULL)
    edited = run(tmp_path, "a.c", "b.c")
    assert "a.c:2:" in edited and "b.c:1:" in edited
    assert edited.index("a.c:") < edited.index("b.c:"), "findings out of argument order"
    (tmp_path / "probe.h").write_text(SAFE)
    assert run(tmp_path, "a.c", "b.c") == first
