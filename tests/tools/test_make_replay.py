"""README's replay commands as a fresh clone runs them: `make replay LOGS=dir` with the results
folder (the default one under a new BUILD, or a new REPLAY_OUT, or HTML's folder) not made yet."""
import json
import os
import subprocess

import paths  # tests/common
from landtools.px4log import synth


def make(*args):
    return subprocess.run(["make", "-s", "-C", str(paths.ROOT), *paths.make_vars(), *args],
                          capture_output=True, text=True, timeout=600)


def _logs(tmp_path):
    d = tmp_path / "logs"
    d.mkdir()
    synth.flight(str(d / "one.ulg"), "1.14")
    return d


def _harness():
    r = make(paths.make_target("replay"))
    assert r.returncode == 0, r.stderr
    return str(paths.BUILD / "replay")


def test_make_replay_into_a_new_replay_out(tmp_path):
    _harness()
    out = tmp_path / "not" / "made" / "yet"
    html = tmp_path / "elsewhere" / "report.html"
    r = make("replay", f"LOGS={_logs(tmp_path)}", f"REPLAY_OUT={out}", f"HTML={html}", "JOBS=1")
    assert r.returncode == 0, r.stdout + r.stderr
    res = json.loads((out / "results.json").read_text())
    assert "error" not in res["one"], res["one"]
    assert html.is_file()


def test_make_replay_with_the_default_results_folder_of_a_fresh_build(tmp_path):
    """A fresh clone's BUILD has no replay-results/: the default REPLAY_OUT is made too. The
    harness already built is the one run (-o: not rebuilt for the new BUILD)."""
    harness = _harness()
    build = tmp_path / "build"
    r = make("-o", harness, "replay", f"BUILD={build}", f"REPLAY_BIN={harness}", f"LOGS={_logs(tmp_path)}",
             "JOBS=1")
    assert r.returncode == 0, r.stdout + r.stderr
    res = json.loads((build / "replay-results" / "results.json").read_text())
    assert "error" not in res["one"], res["one"]
    assert os.path.isfile(res["one"]["png"])
