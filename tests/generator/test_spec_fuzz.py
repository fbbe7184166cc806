"""Hypothesis over the spec's YAML structure: any value (scalar, list, mapping, odd
text, huge or non-finite number) at any place of the shipped spec, a key removed or an
unknown one added. The generator must keep its contract (test_spec_mutations.py):
a clean refusal or output that compiles.

Derandomized, so a run is reproducible; LANDD_FUZZ_EXAMPLES raises the count."""
import contextlib
import io
import os
import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import ROOT, snapshot
from test_spec_mutations import ERROR_LINE, SUMMARY, _compiles
from generator.__main__ import main as generator_main

# make check leaves these out (make test runs them): pyproject.toml's `slow` marker.
pytestmark = pytest.mark.slow

SPEC = Path(ROOT) / "spec"
FILES = sorted(p.relative_to(SPEC).as_posix() for p in SPEC.rglob("*.yaml"))
DOCS = {f: yaml.safe_load((SPEC / f).read_text()) for f in FILES}


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


PATHS = [(f, p) for f in FILES for p in _paths(DOCS[f]) if p]

texts = st.one_of(
    st.sampled_from(["", "x", "*/", "\\", "??/", '"', "\n", "in air", "FLIGHT", "fließ", "1/0", "ok(x)",
                     "prev(landed)", "not", "(", "a ?? b", "1e999", "-", "landed", "LNDMC_TRIG_TIME"]),
    st.text(max_size=12))
scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                    st.floats(allow_nan=True, allow_infinity=True), texts)
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                        st.dictionaries(texts, inner, max_size=3)), max_leaves=8)


def _set(doc, path, value):
    node = doc
    for k in path[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


# Where a name, a kind or a number the rest of the spec depends on is written: half the
# edits go there, or a few dozen examples would mostly change descriptions.
HOT = {"vehicle", "extends", "abstract", "type", "group", "name", "default", "min", "max", "rise", "fall", "expr",
       "set", "check", "value", "when", "values", "valid_by", "direction", "id", "dlc", "step_on", "chain",
       "states", "conditions", "default_vehicle", "source", "start", "length", "timeout", "period"}
HOT_PATHS = [(f, p) for f, p in PATHS if any(k in HOT for k in p if isinstance(k, str))
             and isinstance(p[-1], str) and p[-1] in HOT or isinstance(p[-1], int)]

_DELETE = object()
edits = st.tuples(st.one_of(st.sampled_from(HOT_PATHS), st.sampled_from(PATHS)),
                  st.one_of(values, st.just(_DELETE)))


def _run(spec_dir, gen_dir):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = generator_main(["--spec", str(spec_dir), "--out", str(gen_dir)])
    return rc, err.getvalue()


@settings(max_examples=int(os.environ.get("LANDD_FUZZ_EXAMPLES", "25")), derandomize=True, deadline=None,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.lists(edits, min_size=1, max_size=3))
def test_generator_keeps_its_contract(tmp_path_factory, edit_list):
    work = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(SPEC, work / "spec")
    shutil.copytree(Path(ROOT) / "gen", work / "gen")
    docs = {f: yaml.safe_load((SPEC / f).read_text()) for f in FILES}
    touched = set()
    for (f, path), value in edit_list:
        try:
            _set(docs[f], path, value)
        except (KeyError, IndexError, TypeError):
            continue                # an earlier edit removed or replaced the place
        touched.add(f)
    for f in touched:
        (work / "spec" / f).write_text(yaml.safe_dump(docs[f], sort_keys=False, allow_unicode=True))
    before = snapshot(work / "gen")
    rc, err = _run(work / "spec", work / "gen")
    if rc != 0:
        lines = err.splitlines()
        assert lines and SUMMARY.match(lines[-1]), err
        assert all(ERROR_LINE.match(l) for l in lines[:-1]), err
        assert snapshot(work / "gen") == before
    else:
        assert err == ""
        _compiles(work / "gen")
