"""generator/spec_diff.py (make spec-diff): every field of the spec shows in the diff when it
changes, and a REF it cannot use is one line, not a traceback or a git option."""
import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import ROOT
from paths import SPEC  # tests/common
from generator import spec_diff


def _docs(spec_dir):
    return {p.relative_to(spec_dir).as_posix(): yaml.safe_load(p.read_text())
            for p in sorted(Path(spec_dir).rglob("*.yaml"))}


def _changed(v):
    if isinstance(v, bool):
        return not v
    if isinstance(v, (int, float)):
        return v + 1
    if isinstance(v, str):
        return v + "_edited"
    if isinstance(v, list):
        return v + ["edited"]
    return 1   # None


def _leaves(x, trail=()):
    """(trail of keys and indexes, the last dict key on it) of every scalar or list of scalars."""
    if isinstance(x, dict) and x:
        for k, v in x.items():
            yield from _leaves(v, trail + (k,))
    elif isinstance(x, list) and any(isinstance(v, (dict, list)) for v in x):
        for i, v in enumerate(x):
            yield from _leaves(v, trail + (i,))
    else:
        yield trail


def _set(doc, trail, value):
    for k in trail[:-1]:
        doc = doc[k]
    doc[trail[-1]] = value


def edited_keys(item):
    """The key that names a list item ("- let: widened"): its first."""
    return list(item)[:1] if isinstance(item, dict) else []


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_every_field_of_the_spec_is_in_the_diff_when_it_changes():
    """Walks every key of every spec file (a field added later is walked too): changing it alone
    gives one line naming its file and its key."""
    docs = _docs(SPEC)
    base = spec_diff.fields_of(docs)
    walked = 0
    for rel, doc in docs.items():
        for trail in _leaves(doc):
            if not trail:
                continue
            edited = copy.deepcopy(docs)
            node = edited[rel]
            for k in trail[:-1]:
                node = node[k]
            node[trail[-1]] = _changed(node[trail[-1]])
            lines = spec_diff.diff_fields(base, spec_diff.fields_of(edited))
            key = [k for k in trail if isinstance(k, str)][-1]
            # one line; or, where the field names its list item (a rule's name), the item removed and added
            assert lines[1:] and all(ln.startswith((f"  ~ {rel}: ", f"  + {rel}: ", f"  - {rel}: "))
                                     for ln in lines[1:]), (rel, trail, lines)
            assert any(key in ln for ln in lines[1:]) and (len(lines) == 2 or trail[-1] in ("name", *edited_keys(node))), \
                (rel, trail, lines)
            walked += 1
    assert walked > 300   # the walk reached the spec's fields, not a few of them


def spec_diff_cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "generator.spec_diff", *args], cwd=cwd, capture_output=True,
                          text=True)


def test_edits_that_change_the_node_are_named(tmp_path):
    """The fields the summaries above the field list do not cover, through the command itself:
    the parameter protocol's IDs and codes, how the node steps, an E2E field besides the data ID."""
    old, new = tmp_path / "old", tmp_path / "new"
    r = subprocess.run([sys.executable, "tests/e2e/make_spec.py", str(SPEC), str(old)], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    shutil.copytree(old, new)
    doc = yaml.safe_load((new / "frames.yaml").read_text())
    pp = doc["param_protocol"]
    pp["request"], pp["reply"] = pp["request"] + 0x10, pp["reply"] + 0x10   # clear of the secured sets' auth IDs
    pp["rule_base"] += 1
    doc["node"]["backup_step"] = 0.02
    doc["node"]["step_on"] = "angular_rate"
    e2e = next(f["e2e"] for f in doc["frames"].values() if "e2e" in f)
    e2e["max_delta"] += 1
    e2e["counter_nibble"] = "high" if e2e["counter_nibble"] == "low" else "low"
    (new / "frames.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    r = spec_diff_cli("--old", str(old), "--spec", str(new))
    assert r.returncode == 0, r.stderr
    assert "no change" not in r.stdout
    for key in ("param_protocol.request", "param_protocol.reply", "param_protocol.rule_base", "node.backup_step",
                "node.step_on", ".e2e.max_delta", ".e2e.counter_nibble"):
        assert key in r.stdout, (key, r.stdout)


@pytest.mark.parametrize("ref", ["-x", "--output=written-by-git.tar", "--remote=/nonexistent"])
def test_a_ref_that_looks_like_an_option_is_refused_in_one_line(ref, tmp_path):
    """As make spec-diff REF=... hands it over (after "--": always the revision)."""
    r = subprocess.run(["make", "-s", "-C", str(ROOT), "spec-diff", f"REF={ref}"], capture_output=True, text=True)
    assert r.returncode != 0
    ours = [ln for ln in r.stderr.splitlines() if not ln.startswith("make")]
    assert "Traceback" not in r.stderr and len(ours) == 1, r.stderr
    assert "not a git revision" in ours[0]
    assert not (Path(ROOT) / "written-by-git.tar").exists()


@pytest.mark.parametrize("link", ["/etc/hostname", "../../outside.yaml"])
def test_a_revision_whose_spec_holds_a_link_out_of_it_is_one_line(tmp_path, link):
    """In a repository of its own (generator/ and spec/ copied, a link committed in spec/)."""
    repo = tmp_path / "repo"
    shutil.copytree(os.path.join(ROOT, "generator"), repo / "generator",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(SPEC, repo / "spec")
    os.symlink(link, repo / "spec" / "evil.yaml")
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t"]
    for cmd in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "a link"]):
        subprocess.run(git[:3] + git[3:] + cmd, check=True, capture_output=True)
    (repo / "spec" / "evil.yaml").unlink()
    r = spec_diff_cli("HEAD", cwd=repo)
    assert r.returncode != 0
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "evil.yaml" in r.stderr and link in r.stderr
