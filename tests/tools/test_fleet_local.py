"""Fleet replay on this machine (landtools/fleet): parallel workers, a row for every log even
when it fails, a timeout that kills a hung log, progress, and resume."""
import os
import time

import pytest

import fleet_logs as F
from landtools.fleet import pool, progress, settings as fsettings


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    F.harness()
    return F.archive(str(tmp_path_factory.mktemp("fleet") / "logs"))


def test_every_log_gets_a_row_and_good_ones_match_the_sequential_replay(logs, tmp_path):
    r = F.replay(["--jobs", "2", "--no-png", "--out", str(tmp_path / "o"), "--json", str(tmp_path / "r.json"), logs])
    assert r.returncode == 0, r.stdout + r.stderr
    res = F.results(tmp_path / "r.json")
    assert set(res) == set(F.GOOD) | set(F.BAD)
    assert res["junk"]["error"].startswith("not a readable ULog") and "\n" not in res["junk"]["error"]
    assert res["cut"]["error"] and "\n" not in res["cut"]["error"]
    for n in F.GOOD:
        assert "error" not in res[n], res[n]
        # take-off then landing, as PX4's recorded detector saw it
        assert [v for _, v in res[n]["timeline"]["landed"]] == [0, 1], n
    # the table: a row per log, the failed ones with their reason
    lines = {ln.split()[0]: ln for ln in r.stdout.splitlines() if ln.split()}
    assert "error: not a readable ULog" in lines["junk"] and "error:" in lines["cut"]
    # the same numbers as the sequential path (one log after another) on the same logs
    s = F.replay(["--no-png", "--out", str(tmp_path / "s"), "--json", str(tmp_path / "s.json"), logs])
    seq = F.results(tmp_path / "s.json")
    for n in F.GOOD:
        assert res[n]["offline"] == seq[n]["offline"], n
    assert s.returncode == 0, s.stderr


def test_resume_reuses_unchanged_logs_and_replays_a_touched_one(logs, tmp_path):
    args = ["--jobs", "2", "--no-png", "--out", str(tmp_path / "o"), "--json", str(tmp_path / "r.json"), logs]
    first = F.replay(args)
    assert first.returncode == 0, first.stderr
    a = F.results(tmp_path / "r.json")
    assert not any(r["reused"] for r in a.values())
    second = F.replay(args)
    b = F.results(tmp_path / "r.json")
    assert all(r["reused"] for r in b.values()), second.stderr
    assert {n: F.without_timings(r) for n, r in a.items()} == {n: F.without_timings(r) for n, r in b.items()}
    time.sleep(0.01)
    os.utime(os.path.join(logs, "b_115.ulg"))
    F.replay(args)
    c = F.results(tmp_path / "r.json")
    assert [n for n, r in sorted(c.items()) if not r["reused"]] == ["b_115"]
    # --no-resume replays all of them
    F.replay(["--no-resume"] + args)
    assert not any(r["reused"] for r in F.results(tmp_path / "r.json").values())


def test_a_changed_spec_or_option_makes_every_row_stale(logs, tmp_path):
    s = fsettings.make(str(tmp_path), F.REPLAY, os.path.join(F.ROOT, "gen", "landd.dbc"), os.path.join(F.ROOT, "spec"))
    import shutil
    spec = tmp_path / "spec"
    shutil.copytree(os.path.join(F.ROOT, "spec"), spec)
    same = fsettings.make(str(tmp_path), F.REPLAY, s["dbc"], str(spec))
    assert same["static_key"] == s["static_key"]   # the tree's contents count, not where it is
    with open(spec / "params.yaml", "a") as f:
        f.write("# an edit\n")
    assert fsettings.make(str(tmp_path), F.REPLAY, s["dbc"], str(spec))["static_key"] != s["static_key"]
    assert fsettings.make(str(tmp_path), F.REPLAY, s["dbc"], s["spec"], interp="none")["static_key"] != s["static_key"]
    pf = tmp_path / "p.params"
    pf.write_text("LNDMC_TRIG_TIME=2.0\n")
    assert fsettings.make(str(tmp_path), F.REPLAY, s["dbc"], s["spec"], params_file=str(pf))["static_key"] != \
        s["static_key"]


def test_a_hanging_harness_is_killed_at_the_timeout_and_the_run_goes_on(logs, tmp_path):
    fake = tmp_path / "hang.sh"
    fake.write_text("#!/bin/sh\nsleep 600\n")
    fake.chmod(0o755)
    t = time.monotonic()
    r = F.replay(["--jobs", "2", "--no-png", "--timeout", "3", "--replay", str(fake), "--out", str(tmp_path / "o"),
                  "--json", str(tmp_path / "r.json"), logs], timeout=120)
    took = time.monotonic() - t
    res = F.results(tmp_path / "r.json")
    assert set(res) == set(F.GOOD) | set(F.BAD)
    for n in F.GOOD:
        assert res[n]["error"].startswith("timed out"), res[n]
    assert res["junk"]["error"].startswith("not a readable ULog")
    assert r.returncode == 1   # a harness that hung is a failure of the run
    assert took < 60, took     # 3 hung logs on 2 workers: two rounds of 3 s, not 600 s


def test_a_log_hung_before_the_harness_is_killed_too(logs, tmp_path, monkeypatch):
    """A hang in the conversion (no subprocess to time out): the worker process is killed."""
    def fake(path, s, name=None):
        if "b_115" in path:
            time.sleep(600)
        return {"name": os.path.splitext(os.path.basename(path))[0], "reused": False}
    monkeypatch.setattr(pool, "replay_one", fake)   # forked children see the parent's module
    s = fsettings.make(str(tmp_path), F.REPLAY, os.path.join(F.ROOT, "gen", "landd.dbc"), os.path.join(F.ROOT, "spec"))
    paths = [os.path.join(logs, f"{n}.ulg") for n in F.GOOD]
    t = time.monotonic()
    rows = pool.run_local(paths, s, jobs=2, timeout=2)
    assert time.monotonic() - t < 30
    assert rows["b_115"]["error"] == "timed out: over 2 s"
    assert "error" not in rows["a_114"] and "error" not in rows["c_19"]


def test_progress_is_a_bar_on_a_terminal_and_a_line_per_log_elsewhere():
    import io
    out = io.StringIO()
    p = progress.Progress(2, out, tty=True)
    p.update({"name": "x", "reused": True})
    p.update({"name": "y", "error": "bad"})
    text = out.getvalue()
    assert text.count("\r[") == 2 and "2/2" in text and "1 failed 1 reused" in text and text.endswith("\n")
    out = io.StringIO()
    p = progress.Progress(2, out, tty=False)
    p.update({"name": "x", "reused": True})
    p.update({"name": "y", "error": "bad"})
    assert out.getvalue().splitlines() == ["landtools replay: [1/2] x: reused", "landtools replay: [2/2] y: error: bad"]


def test_two_logs_of_one_name_are_refused_before_anything_runs(logs, tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    (other / "b_115.ulg").write_bytes(open(os.path.join(logs, "b_115.ulg"), "rb").read())
    out = tmp_path / "o"
    r = F.replay(["--jobs", "2", "--no-png", "--out", str(out), "--json", str(tmp_path / "r.json"), logs, str(other)])
    assert r.returncode == 2, r.stdout + r.stderr
    assert "two logs named b_115" in r.stderr and str(other / "b_115.ulg") in r.stderr
    assert not (tmp_path / "r.json").exists() and not any(out.glob("logs/*/row.json")), "nothing half-written"


def test_an_input_the_log_lacks_is_a_warning_beside_its_row(tmp_path):
    """The fleet table and page say why a row's figure is what it is: a log without any thrust
    topic gets "thrust ... missing for 100 % of the flight" under its row, a whole log none."""
    from landtools.px4log import synth
    d = tmp_path / "logs"
    d.mkdir()
    synth.flight(str(d / "no_thrust.ulg"), "1.12", omit=("actuator_controls_0", "vehicle_rates_setpoint"))
    synth.flight(str(d / "whole.ulg"), "1.12", uuid="W1")
    html = tmp_path / "fleet.html"
    r = F.replay(["--jobs", "2", "--no-png", "--out", str(tmp_path / "o"), "--html", str(html), str(d)])
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("no_thrust"))
    assert "warning: thrust (thrust_status) missing for 100 % of the flight" in lines[i + 1]
    j = next(k for k, ln in enumerate(lines) if ln.startswith("whole"))
    assert "warning:" not in lines[j + 1]
    page = html.read_text()
    assert page.count("warning: thrust (thrust_status) missing for 100 %") == 1


def test_the_params_beside_a_log_are_used_as_the_sequential_path_uses_them(tmp_path):
    """LOG.params beside LOG.ulg (ulog2can's) goes over the log's own parameters on the fleet
    path too: the row says so, the result is the sequential path's, --params log leaves it out,
    and an edit of the .params makes the row stale."""
    from landtools import spec as landspec
    from landtools.px4log import params, synth
    d = tmp_path / "logs"
    d.mkdir()
    synth.flight(str(d / "slow_trigger.ulg"), "1.14")
    beside = d / "slow_trigger.params"
    names = landspec.load().params
    params.write_qgc(str(beside), {"LNDMC_TRIG_TIME": 3.0}, names)

    def run(*extra, out="o"):
        r = F.replay(["--jobs", "2", "--no-png", "--out", str(tmp_path / out), "--json", str(tmp_path / f"{out}.json"),
                      *extra, str(d)])
        assert r.returncode == 0, r.stdout + r.stderr
        return r, F.results(tmp_path / f"{out}.json")["slow_trigger"]

    def landed_at(row):
        return [t for t, v in row["timeline"]["landed"] if v == 1][0]

    r, used = run()
    assert used["params_file"] == str(beside) and not used["reused"]
    assert f"with those of {beside} over them" in r.stdout
    _, own = run("--params", "log", out="own")
    assert "params_file" not in own
    # the trigger time was 3 s instead of the spec's: landed 2 s later (two of its stages wait it)
    assert landed_at(used) - landed_at(own) > 1.5e6, (landed_at(used), landed_at(own))
    seq = F.replay(["--no-png", "--out", str(tmp_path / "s"), "--json", str(tmp_path / "s.json"), str(d)])
    assert seq.returncode == 0, seq.stderr
    assert F.results(tmp_path / "s.json")["slow_trigger"]["offline"] == used["offline"]
    _, again = run()
    assert again["reused"]
    params.write_qgc(str(beside), {"LNDMC_TRIG_TIME": 1.0}, names)
    _, edited = run()
    assert not edited["reused"] and landed_at(edited) < landed_at(used)
