"""Each kind of spec error: one line file:line:column: key: what is expected, a non-zero
exit, and gen/ byte-for-byte unchanged.

The cases are the corpus in spec_errors/, one small file per case (add a regression by
adding a file): `file` (under spec/), `replace` (text that occurs once there) and `with`,
and `expect`, the first error line exactly. Line numbers in `expect` are written
relative to the spec, so that an unrelated edit of the spec does not break a case:
{line} is the first line the edit changed ({line+N}, {line-N} near it), and each name
under `lines:` is the line where that text starts in the edited file."""
import re
from pathlib import Path

import pytest

from conftest import run_generator, snapshot

CORPUS = Path(__file__).with_name("spec_errors")
CASES = sorted(CORPUS.glob("*.yaml"))
CASE_KEYS = {"file", "replace", "with", "lines", "expect"}


def _load(path):
    import yaml
    case = yaml.safe_load(path.read_text())
    assert isinstance(case, dict) and set(case) <= CASE_KEYS and {"file", "replace", "with", "expect"} <= set(case), \
        f"{path.name}: expected keys {sorted(CASE_KEYS)}"
    return case


def _apply(spec_dir, file, old, new):
    path = spec_dir / file
    text = path.read_text()
    assert text.count(old) == 1, f"the case's anchor text must occur once in {file}: {old!r}"
    path.write_text(text.replace(old, new))
    before = text[: text.index(old)]
    # the first line that differs: what {line} means
    return before.count("\n") + 1 + next((i for i, (a, b) in enumerate(zip(old.split("\n"), new.split("\n"))) if a != b), 0)


def _expected(case, edited_text, changed_line):
    lines = {"line": changed_line}
    for name, text in (case.get("lines") or {}).items():
        assert edited_text.count(text) == 1, f"lines.{name} must occur once in the edited {case['file']}: {text!r}"
        lines[name] = edited_text[: edited_text.index(text)].count("\n") + 1

    def sub(m):
        return str(lines[m.group(1)] + int(m.group(2) or 0))
    return re.sub(r"\{(\w+)([+-]\d+)?\}", sub, case["expect"])


def test_corpus_is_large_enough():
    assert len(CASES) >= 30, f"only {len(CASES)} malformed specs in {CORPUS}"


def _check_case(workspace, path):
    case = _load(path)
    changed_line = _apply(workspace / "spec", case["file"], case["replace"], case["with"])
    expected = _expected(case, (workspace / "spec" / case["file"]).read_text(), changed_line)
    before = snapshot(workspace / "gen")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    assert r.returncode != 0
    lines = [l for l in r.stderr.splitlines() if not l.startswith("generator:")]
    assert lines, r.stderr
    assert re.match(r"^spec/[\w/.]+:\d+:\d+: \S+: .+$", lines[0]), f"not file:line:col: key: message: {lines[0]!r}"
    assert lines[0] == expected
    assert snapshot(workspace / "gen") == before, "gen/ changed although the spec was refused"
    assert r.stderr.rstrip().endswith("left unchanged")


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_spec_error(workspace, path):
    _check_case(workspace, path)


SHIFT = "".join(f"# an unrelated comment line {i}\n" for i in range(5))


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_spec_error_survives_an_unrelated_edit(workspace, path):
    """Every case still holds when every spec file gains lines at the top: no case may
    depend on absolute line numbers of the shipped spec (issue 16)."""
    for f in sorted((workspace / "spec").rglob("*.yaml")):
        f.write_text(SHIFT + f.read_text())
    _check_case(workspace, path)


def test_column_points_into_the_expression(workspace):
    _apply(workspace / "spec", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX",
           "expr: norm(vx, vy) <= LNDMC_XY_VELMAX")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    line = r.stderr.splitlines()[0]
    col = int(line.split(":")[2])
    text = (workspace / "spec" / "vehicles" / "mc.yaml").read_text().split("\n")[int(line.split(":")[1]) - 1]
    assert text[col - 1:].startswith("LNDMC_XY_VELMAX"), (line, text)


def test_every_error_is_reported(workspace):
    _apply(workspace / "spec", "params.yaml", "    default: 0.25\n", "    default: fast\n")
    _apply(workspace / "spec", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX",
           "expr: norm(vx, vy) <= NOPE")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    assert r.returncode != 0
    # both files are checked in one pass
    errors = [l for l in r.stderr.splitlines() if not l.startswith("generator:")]
    assert any("params.yaml" in l for l in errors)
    assert any("mc.yaml" in l for l in errors)
