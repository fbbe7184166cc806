"""landtools/outfile.py: the tools' output files are replaced whole or not at all."""
import os

import pytest

from landtools import outfile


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
