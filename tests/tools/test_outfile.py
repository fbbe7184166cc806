"""landtools/outfile.py: the tools' output files are replaced whole or not at all."""
import os
import signal
import subprocess
import sys

import pytest

from landtools import outfile

import paths  # tests/common

ROOT = str(paths.ROOT)


def _hidden(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_the_file_appears_whole_when_the_block_ends(tmp_path):
    out = tmp_path / "out.json"
    with outfile.replaced(out) as f:
        f.write("first half ")
        assert not out.exists(), "the target appeared before the block ended"
        f.write("second half\n")
    assert out.read_text() == "first half second half\n"
    assert _hidden(tmp_path) == []
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def test_an_error_in_the_block_leaves_what_was_there(tmp_path):
    out = tmp_path / "out.log"
    out.write_text("the last good run\n")
    with pytest.raises(ZeroDivisionError):
        with outfile.replaced(out) as f:
            f.write("half")
            1 / 0
    assert out.read_text() == "the last good run\n"
    assert _hidden(tmp_path) == []


def test_a_link_keeps_pointing_at_the_new_file(tmp_path):
    real, link = tmp_path / "real.log", tmp_path / "link.log"
    real.write_text("old\n")
    os.symlink(real.name, link)
    with outfile.replaced(link) as f:
        f.write("new\n")
    assert link.is_symlink() and real.read_text() == "new\n"


def test_a_device_is_written_where_it_is(tmp_path):
    with outfile.replaced("/dev/null") as f:
        f.write("gone\n")
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")


def test_a_full_disk_is_an_error(tmp_path):
    with pytest.raises(OSError):
        with outfile.replaced("/dev/full") as f:
            f.write("x" * 100_000)


def _umask():
    m = os.umask(0)
    os.umask(m)
    return m


def test_a_sigterm_while_writing_leaves_what_was_there_and_no_temporary(tmp_path):
    """Python dies on a SIGTERM without unwinding; while a file is being replaced it exits
    through SystemExit instead, so the temporary file goes (a fleet timeout, a kill)."""
    out = tmp_path / "out.json"
    out.write_text("the last good run\n")
    writer = ("import sys, time\n"
              "from landtools import outfile\n"
              "with outfile.replaced(sys.argv[1]) as f:\n"
              "    f.write('half'); f.flush(); print('writing', flush=True); time.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", writer, str(out)], stdout=subprocess.PIPE, text=True,
                         cwd=ROOT, env={**os.environ, "PYTHONPATH": ROOT})
    try:
        assert p.stdout.readline() == "writing\n"
        assert len(_hidden(tmp_path)) == 1, "no temporary file while writing: the test shows nothing"
        p.send_signal(signal.SIGTERM)
        assert p.wait(timeout=20) == 128 + signal.SIGTERM
    finally:
        p.kill()
    assert out.read_text() == "the last good run\n"
    assert _hidden(tmp_path) == []


def test_sigterm_has_its_default_again_after_the_block(tmp_path):
    with outfile.replaced(tmp_path / "a.txt") as f:
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
        f.write("x")
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_missing_folder_is_named_by_the_file_asked_for(tmp_path):
    out = tmp_path / "no-such-folder" / "out.png"
    with pytest.raises(FileNotFoundError) as e:
        with outfile.replaced(out, binary=True) as f:
            f.write(b"x")
    assert e.value.filename == str(out)


def test_binary_output(tmp_path):
    out = tmp_path / "out.bin"
    with outfile.replaced(out, binary=True) as f:
        f.write(b"\x00\xff")
    assert out.read_bytes() == b"\x00\xff"


LONGEST = 255   # NAME_MAX: the longest legal file name, in bytes


@pytest.mark.parametrize("length", [250, LONGEST])
def test_a_legal_long_name_is_written(tmp_path, length):
    """The temporary file beside it is named from it, cut short: not ENAMETOOLONG."""
    target = tmp_path / ("é" * ((length - 4) // 2) + "x" * ((length - 4) % 2) + ".txt")
    assert len(os.fsencode(target.name)) == length
    with outfile.replaced(target) as f:
        f.write("whole")
    assert target.read_text() == "whole" and _hidden(tmp_path) == []


@pytest.mark.parametrize("length", [250, LONGEST])
def test_the_harness_writes_a_legal_long_name(tmp_path, length):
    r = subprocess.run(["make", "-s", "-C", ROOT, *paths.make_vars(), paths.make_target("replay")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    log = tmp_path / "in.log"
    log.write_text("")
    out = tmp_path / ("y" * (length - 4) + ".log")
    r = subprocess.run([str(paths.BUILD / "replay"), "--vehicle", "mc", "-o", str(out), str(log)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.exists() and _hidden(tmp_path) == []
