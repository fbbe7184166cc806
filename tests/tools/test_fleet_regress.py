"""Regression between two detectors (landtools replay --against REF): a params file that moves
the landing, and a git revision whose spec is this tree's (nothing may move)."""
import json
import os

import pytest

import fleet_logs as F
from landtools.fleet import regress


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    F.harness()
    return F.archive(str(tmp_path_factory.mktemp("fleet") / "logs"))


def test_a_longer_trigger_time_moves_the_landing_of_the_modern_flights(logs, tmp_path):
    pf = tmp_path / "slow.params"
    # QGC's layout, as landd --params reads it: the trigger time 1.0 s of the logs -> 2.5 s
    pf.write_text("# reference\n1\t1\tLNDMC_TRIG_TIME\t2.5\t9\n")
    out = tmp_path / "o"
    r = F.replay(["--jobs", "2", "--against", str(pf), "--out", str(out), "--json", str(tmp_path / "r.json"), logs])
    assert r.returncode == 0, r.stdout + r.stderr
    reg = json.loads((out / "regression.json").read_text())
    changed = {c["name"]: c for c in reg["changed"]}
    # PX4 1.14/1.15 read LNDMC_TRIG_TIME; the 1.9 profile does not (its stages have fixed times)
    assert set(changed) == {"a_114", "b_115"}, reg
    for n in ("a_114", "b_115"):
        sh = [s for s in changed[n]["shifts"] if s["state"] == "landed" and s["to"] == 1]
        # landing comes 1.5 s sooner here than under the reference, give or take one 9 ms step
        assert len(sh) == 1 and -1500 - 20 <= sh[0]["shift_ms"] <= -1500 + 20, sh
        assert changed[n]["size_ms"] == max(abs(s["shift_ms"]) for s in changed[n]["shifts"])
        assert os.path.getsize(changed[n]["png"]) > 10_000   # the side-by-side PNG
    sizes = [c["size_ms"] for c in reg["changed"]]
    assert sizes == sorted(sizes, reverse=True)
    assert "regression against params slow.params: 2 flight(s)" in r.stdout
    # each changed row in results.json carries its change
    res = F.results(tmp_path / "r.json")
    assert "change" in res["a_114"] and "change" not in res["c_19"]


def test_against_a_git_revision_builds_its_harness_and_the_same_spec_changes_nothing(logs, tmp_path):
    out = tmp_path / "o"
    r = F.replay(["--jobs", "2", "--no-png", "--against", "HEAD", "--out", str(out), "--json",
                  str(tmp_path / "r.json"), logs], timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    built = [os.path.join(out, ".against", d, "build", "replay") for d in os.listdir(out / ".against")]
    assert len(built) == 1 and os.access(built[0], os.X_OK)
    assert json.loads((out / "regression.json").read_text())["changed"] == []
    # the reference's rows are those of this tree, log for log
    mine = F.results(tmp_path / "r.json")
    for n in F.GOOD:
        ref = json.loads((out / "against" / "logs" / n / "row.json").read_text())
        assert ref["timeline"] == mine[n]["timeline"] and ref["offline"] == mine[n]["offline"], n


def test_an_unknown_reference_is_an_error(logs, tmp_path):
    r = F.replay(["--jobs", "1", "--no-png", "--against", "no-such-rev-or-file", "--out", str(tmp_path), logs])
    assert r.returncode == 2 and "neither a file nor a git revision" in r.stderr, r.stderr


def row(landed, disarm=(), error=None):
    r = {"name": "x", "timeline": {"landed": [list(t) for t in landed], "disarm_request": [list(t) for t in disarm]}}
    if error:
        r["error"] = error
    return r


def test_diff_sorts_by_size_with_appeared_or_vanished_transitions_first():
    ref = {"a": row([(1000, 0), (9_000_000, 1)]), "b": row([(1000, 0), (9_000_000, 1)], [(11_000_000, 1)]),
           "c": row([(1000, 0), (9_000_000, 1)]), "d": row([(1000, 0)]), "e": row([(1000, 0)])}
    new = {"a": row([(1000, 0), (9_020_000, 1)]),                     # landed 20 ms later
           "b": row([(1000, 0), (9_000_000, 1)], [(11_300_000, 1)]),  # disarm 300 ms later
           "c": row([(1000, 0), (9_000_000, 1)]),                     # unchanged
           "d": row([(1000, 0), (5_000_000, 1)]),                     # a landing the reference lacks
           "e": row([], error="timed out: over 3 s")}                 # replayed there, failed here
    ch = regress.diff(new, ref)
    assert [n for n, _ in ch] == ["d", "e", "b", "a"]
    assert dict(ch)["b"]["shifts"] == [{"state": "disarm_request", "to": 1, "ref_us": 11_000_000,
                                        "new_us": 11_300_000, "shift_ms": 300.0}]
    assert dict(ch)["a"]["size_ms"] == 20.0
    assert dict(ch)["d"]["added"] == [{"state": "landed", "to": 1, "new_us": 5_000_000}]
    assert "timed out" in regress.describe(dict(ch)["e"])


@pytest.mark.parametrize("ref", ["-x", "--output=x.tar", "--git-dir=/nonexistent"])
def test_a_reference_that_looks_like_an_option_is_not_given_to_git(tmp_path, ref):
    from landtools.fleet import against
    with pytest.raises(against.AgainstError, match="neither a file nor a git revision"):
        against.reference(ref, F.ROOT, str(tmp_path))
    assert not os.path.exists(os.path.join(F.ROOT, "x.tar"))
