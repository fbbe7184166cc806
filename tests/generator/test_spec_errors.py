"""Each kind of spec error: one line file:line:column: key: what is expected, a non-zero
exit, and gen/ byte-for-byte unchanged.

The cases are the corpus in spec_errors/, one small file per case (add a regression by
adding a file): `file` (under spec/), `replace` (text that occurs once there) and `with`,
optionally `more`, a list of further {replace, with} in the same file (so that no anchor
spans two places a user may edit between),
and `expect`, the first error line exactly. Line numbers in `expect` are written
relative to the spec, so that an unrelated edit of the spec does not break a case:
{line} is the first line the edit changed ({line+N}, {line-N} near it), and each name
under `lines:` is the line where that text starts in the edited file. Nor may a case
spell out what the spec it runs on defines (make test-spec-edit runs the corpus on an
edited copy, tests/common/paths.py): {groups} is spec/inputs.yaml's input groups, as the
generator lists them, {vehicles} its concrete vehicles, and {element} the generator's index
of the vehicle element the edit changed (the elements of the vehicles it `extends` first,
then the file's own)."""
import re
from pathlib import Path

import pytest

from conftest import run_generator, snapshot

CORPUS = Path(__file__).with_name("spec_errors")
CASES = sorted(CORPUS.glob("*.yaml"))
CASE_KEYS = {"file", "replace", "with", "more", "lines", "expect"}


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


def _groups(spec_dir):
    import yaml
    return ", ".join(yaml.safe_load((spec_dir / "inputs.yaml").read_text())["groups"])


def _vehicles(spec_dir):
    """The concrete vehicles, as the generator lists them (by file name, abstract ones left out)."""
    import yaml
    docs = [yaml.safe_load(p.read_text()) for p in sorted((spec_dir / "vehicles").glob("*.yaml"))]
    return ", ".join(str(d["vehicle"]) for d in docs if not d.get("abstract"))


def _element(spec_dir, file, changed_line):
    """The index the generator gives the element of vehicle `file` that holds changed_line."""
    import yaml
    vehicles = spec_dir / "vehicles"
    doc = yaml.safe_load((spec_dir / file).read_text())
    text = (spec_dir / file).read_text().split("\n")
    # the file's own items of `elements`: lines "  - ..." after "elements:"
    start = text.index("elements:")
    own = sum(1 for ln in text[start:changed_line - 1] if ln.startswith("  - ")) - 1
    base, inherited = doc.get("extends"), 0
    while base:
        bdoc = yaml.safe_load((vehicles / f"{base}.yaml").read_text())
        inherited += len(bdoc.get("elements") or [])
        base = bdoc.get("extends")
    return inherited + own


def _expected(case, edited_text, changed_line, spec_dir=None):
    lines = {"line": changed_line}
    if spec_dir is not None and "{groups}" in case["expect"]:
        return _expected(dict(case, expect=case["expect"].replace("{groups}", _groups(spec_dir))),
                         edited_text, changed_line, spec_dir)
    if spec_dir is not None and "{vehicles}" in case["expect"]:
        return _expected(dict(case, expect=case["expect"].replace("{vehicles}", _vehicles(spec_dir))),
                         edited_text, changed_line, spec_dir)
    if spec_dir is not None and "{element}" in case["expect"]:
        lines["element"] = _element(spec_dir, case["file"], changed_line)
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
    for more in case.get("more") or []:      # further edits of the same file, each anchored alone
        _apply(workspace / "spec", case["file"], more["replace"], more["with"])
    expected = _expected(case, (workspace / "spec" / case["file"]).read_text(), changed_line, workspace / "spec")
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


@pytest.mark.slow   # each case runs once in make check (test_spec_error), twice in make test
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
