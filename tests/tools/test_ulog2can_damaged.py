"""landtools ulog2can on ULog files that are cut, damaged or not ULogs at all, made here from a
log of the test's own (landtools/px4log/synth.py): each is converted, or refused with exactly
one line naming the file and a non-zero exit - never a traceback, never a half-written output.
The damage comes by family: cuts, flipped bytes, wrong message sizes, unregistered message
ids, non-UTF-8 format strings, junk appended, an empty file, a text file."""
import os
import random
import struct
import time

import pytest

from landtools import candump
from landtools.commands import ulog2can
from landtools.px4log import synth, ulog

HEADER_LEN = 16


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    path = tmp_path_factory.mktemp("ulog") / "good.ulg"
    synth.flight(str(path), "1.14")
    return path.read_bytes()


def messages(data):
    """(offset, size, type) of each message after the header."""
    out, i = [], HEADER_LEN
    while i + 3 <= len(data):
        size, kind = struct.unpack_from("<HB", data, i)
        out.append((i, size, chr(kind)))
        i += 3 + size
    return out


def damaged(good):
    r = random.Random(33)
    msgs = messages(good)
    by_kind = lambda k: [m for m in msgs if m[2] == k]
    cases = {}
    for k in range(12):
        cut = r.randrange(1, len(good))
        cases[f"cut at {cut}"] = good[:cut]
    for k in range(8):
        b = bytearray(good)
        for _ in range(r.randrange(1, 40)):
            b[r.randrange(HEADER_LEN, len(b))] = r.randrange(256)
        cases[f"flipped bytes, seed {k}"] = bytes(b)
    for k, (off, size, kind) in enumerate(r.sample(msgs, 6)):
        b = bytearray(good)
        struct.pack_into("<H", b, off, [0, 0xFFFF, size + 7][k % 3])
        cases[f"size of a {kind} message at {off}"] = bytes(b)
    for off, size, kind in r.sample(by_kind("D"), 3):
        b = bytearray(good)
        struct.pack_into("<H", b, off + 3, 0x7777)
        cases[f"unregistered id in the data at {off}"] = bytes(b)
    for off, size, kind in by_kind("F")[:3]:
        b = bytearray(good)
        b[off + 3 + size // 2] = 0xFF
        cases[f"non-UTF-8 format at {off}"] = bytes(b)
    cases["junk appended"] = good + bytes(r.randrange(256) for _ in range(5000))
    cases["empty"] = b""
    cases["header only"] = good[:HEADER_LEN]
    cases["not a ULog"] = b"# a text file\n" * 50
    return cases


@pytest.mark.slow  # make check leaves it out; make test runs it
def test_every_damaged_log_is_converted_or_refused_in_one_line(good, tmp_path, capsys, monkeypatch):
    # One of these (seed 33: flipped bytes) sends pyulog round for ever; the reader's deadline
    # ends it. A small log reads in well under a second, so the deadline is made short here.
    monkeypatch.setattr(ulog, "READ_S_BASE", 3.0)
    cases = damaged(good)
    refused = set()
    for name, data in cases.items():
        src, out = tmp_path / "in.ulg", tmp_path / "out.log"
        src.write_bytes(data)
        out.unlink(missing_ok=True)
        rc = ulog2can.main([str(src), "-o", str(out), "--params-from-log", "-q"])  # an exception fails the test
        err = capsys.readouterr().err.strip().splitlines()
        if rc == 0:
            lines = out.read_text().splitlines()
            frames = [candump.parse(l) for l in lines]
            assert lines and all(f is not None and f.t_us >= 0 for f in frames), name
        else:
            refused.add(name)
            assert rc == 1, (name, rc)
            assert len(err) == 1 and err[0].startswith(f"landtools ulog2can: {src}: "), (name, err)
            assert not out.exists(), f"{name}: refused, but an output was written"
    # pyulog reads a damaged log up to the damage, so many still convert; these cannot.
    assert {"empty", "header only", "not a ULog"} <= refused, refused


def test_the_good_log_converts(good, tmp_path):
    src = tmp_path / "in.ulg"
    src.write_bytes(good)
    assert ulog2can.main([str(src), "-o", str(tmp_path / "out.log"), "-q"]) == 0


def test_what_is_no_file_is_refused_at_once(tmp_path, capsys):
    """A FIFO would block the read for ever (until the read deadline), a folder is no log:
    each is one line naming it, before anything is read."""
    fifo, folder = tmp_path / "fifo.ulg", tmp_path / "folder.ulg"
    os.mkfifo(fifo)
    folder.mkdir()
    for path, why in ((fifo, "not a regular file"), (folder, "not a regular file"),
                      (tmp_path / "absent.ulg", "No such file or directory")):
        t0 = time.monotonic()
        assert ulog2can.main([str(path), "-o", str(tmp_path / "out.log"), "-q"]) == 1
        assert time.monotonic() - t0 < 5, f"{path.name}: not refused at once"
        assert capsys.readouterr().err.strip() == f"landtools ulog2can: {path}: {why}"
