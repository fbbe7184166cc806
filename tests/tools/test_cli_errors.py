"""Bad files on the command line get one line saying which and why, never a traceback:
a missing or unreadable file, a folder, bytes that are not text, a log that is not a
ULog, an output folder that does not exist."""
import os
import subprocess
import sys

import pytest

import paths  # tests/common

ROOT = str(paths.ROOT)


def landtools(*args, cwd):
    return subprocess.run([sys.executable, "-m", "landtools", *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd, env={**os.environ, "PYTHONPATH": ROOT})


@pytest.fixture
def files(tmp_path):
    (tmp_path / "random.log").write_bytes(bytes(range(256)) * 8)
    (tmp_path / "frames.log").write_text("(1700000000.000000) vcan0 123#11\n")
    (tmp_path / "folder").mkdir()
    return tmp_path


CASES = {
    "monitor-missing": (["monitor", "--log", "{d}/none.log"], "{d}/none.log: No such file or directory"),
    "monitor-folder": (["monitor", "--log", "{d}/folder"], "{d}/folder: Is a directory"),
    "monitor-binary": (["monitor", "--log", "{d}/random.log"], "{d}/random.log: no frames"),
    "plot-missing": (["plot", "{d}/none.log", "-o", "{d}/p.png"], "{d}/none.log: No such file or directory"),
    "plot-binary": (["plot", "{d}/random.log", "-o", "{d}/p.png"], "{d}/random.log: no frames"),
    "plot-no-folder": (["plot", "{d}/frames.log", "-o", "{d}/none/p.png"], "{d}/none/p.png: No such file or directory"),
    "compare-not-ulog": (["compare", "{d}/random.log", "{d}/random.log"], "{d}/random.log: not a readable ULog"),
    "ulog2can-missing": (["ulog2can", "{d}/none.ulg", "-o", "{d}/o.log"], "{d}/none.ulg: No such file or directory"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_bad_file_is_one_clear_line(files, case):
    args, said = CASES[case]
    r = landtools(*[a.format(d=files) for a in args], cwd=files)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    assert said.format(d=files) in r.stderr, r.stderr
    assert not (files / "p.png").exists() and not (files / "o.log").exists()
    assert not [p for p in os.listdir(files) if p.startswith(".")], "a temporary file left behind"


@pytest.mark.parametrize("flag", ["--json", "--html"])
def test_replay_refuses_an_output_without_a_folder_before_it_starts(files, flag):
    """A long replay is not run to be lost at the end for want of a folder."""
    (files / "a.ulg").write_bytes(b"not read: the check comes first")
    r = landtools("replay", flag, files / "none" / "out", files / "a.ulg", cwd=files)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{files}/none/out: no such folder to write it in" in r.stderr
    assert "a: read" not in r.stderr, "the replay started"


@pytest.fixture(scope="module")
def flight_files(tmp_path_factory):
    """A PX4 log, its frames and the node's output for it: inputs every command accepts."""
    d = tmp_path_factory.mktemp("outputs")
    from landtools.px4log import synth
    synth.flight(str(d / "my.ulg"))
    r = landtools("ulog2can", d / "my.ulg", "-o", d / "my.log", "--params-from-log", cwd=d)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(paths.ROOT / "build" / "replay"), "--params", str(d / "my.params"), "-o",
                        str(d / "out.log"), str(d / "my.log")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return d


OUTPUTS = {
    "flight-log": ["flight", "log", "-o", "{o}.log"],
    "flight-log-asc": ["flight", "log", "-o", "{o}.asc"],
    "ulog2can": ["ulog2can", "{d}/my.ulg", "-o", "{o}.log"],
    "ulog2can-blf": ["ulog2can", "{d}/my.ulg", "-o", "{o}.blf"],
    "ulog2can-params-out": ["ulog2can", "{d}/my.ulg", "-o", "{d}/x.log", "--params-from-log", "--params-out",
                            "{o}.params"],
    "plot": ["plot", "{d}/my.log", "-o", "{o}.png"],
    "pcap": ["pcap", "{d}/my.log", "-o", "{o}.pcap"],
    "compare-json": ["compare", "{d}/my.ulg", "{d}/out.log", "--json", "{o}.json"],
    "compare-png": ["compare", "{d}/my.ulg", "{d}/out.log", "--png", "{o}.png"],
    "replay-json": ["replay", "{d}/my.ulg", "--no-png", "--out", "{d}/res", "--json", "{o}.json"],
    "replay-html": ["replay", "{d}/my.ulg", "--out", "{d}/res", "--html", "{o}.html"],
}


@pytest.mark.parametrize("case", sorted(OUTPUTS))
def test_a_missing_output_folder_is_named_as_the_output_not_as_the_input(flight_files, case):
    d = flight_files
    out = d / "none" / "out"
    r = landtools(*[a.format(d=d, o=out) for a in OUTPUTS[case]], cwd=d)
    assert r.returncode in (1, 2), r.stdout + r.stderr
    errors = [l for l in r.stderr.splitlines() if l.startswith(("landtools", "landplot"))
              and ("No such file" in l or "no such folder" in l)]
    assert len(errors) == 1 and "Traceback" not in r.stderr, r.stderr
    assert errors[0].split(": ", 1)[1].startswith(f"{out}."), errors[0]      # the output first
    assert "my.ulg" not in errors[0] and "my.log" not in errors[0], errors[0]  # not as the input
    assert not (d / "none").exists()


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_a_damaged_logs_reason_is_said_once(tmp_path):
    (tmp_path / "junk.ulg").write_bytes(b"not a ULog at all")
    for args in (["replay", tmp_path / "junk.ulg", "--out", tmp_path / "res", "--no-png"],
                 ["ulog2can", tmp_path / "junk.ulg", "-o", tmp_path / "x.log"],
                 ["compare", tmp_path / "junk.ulg", tmp_path / "junk.ulg"]):
        r = landtools(*args, cwd=tmp_path)
        said = [l for l in (r.stdout + r.stderr).splitlines() if "not a readable ULog" in l]
        assert said and all(l.count("not a readable ULog") == 1 for l in said), said
        assert all(l.count("junk.ulg") <= 1 for l in said), said


def test_flight_list_columns_are_aligned():
    r = landtools("flight", "list", cwd=ROOT)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    from landtools.flight import SCENARIOS
    assert [l.split()[0] for l in lines] == list(SCENARIOS)
    starts = {len(l) - len(l[len(l.split()[0]):].lstrip()) for l in lines}
    assert len(starts) == 1, starts      # every description starts in the same column
    assert min(len(l) - len(l.lstrip()) for l in lines) == 0
