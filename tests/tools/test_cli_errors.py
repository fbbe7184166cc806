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
