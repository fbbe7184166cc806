"""landtools/candump.py, the one candump -l reader and writer: what it writes it reads
back to the same text, it reads what candump and canplayer use, and it reads the captures
of other tools (Vector .asc/.blf) through python-can into the same frames."""
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from landtools import candump
from paths import ROOT

LOG = """(1700000000.123456) vcan0 180#0102030405060708
(0000000001.000001) can1 12345678#DEAD
(0000000002.500000) vcan0 101#R3
(0000000003.000000) vcan0 105#R
(0000000004.000000) vcan0 105#
# a comment
(0000000005.000000) vcan0 123##1AB
(0000000006.000000) vcan0 100#ABC
"""


def test_reads_data_extended_rtr_and_empty_frames_and_skips_the_rest():
    got = list(candump.read(io.StringIO(LOG)))
    assert [(f.t_us, f.iface, f.id, f.extended, f.data, f.rtr, f.dlc) for f in got] == [
        (1_700_000_000_123_456, "vcan0", 0x180, False, bytes(range(1, 9)), False, None),
        (1_000_001, "can1", 0x12345678, True, b"\xde\xad", False, None),
        (2_500_000, "vcan0", 0x101, False, b"", True, 3),
        (3_000_000, "vcan0", 0x105, False, b"", True, None),
        (4_000_000, "vcan0", 0x105, False, b"", False, None),
    ]  # CAN FD (##), an odd number of hex digits and comments are not frames
    assert got[0].t == 1700000000.123456


def test_what_it_writes_it_reads_back_as_the_same_text():
    frames = list(candump.read(io.StringIO(LOG)))
    out = io.StringIO()
    assert candump.write(out, frames) == 5
    assert out.getvalue() == "".join(line + "\n" for line in LOG.splitlines()[:5])
    assert list(candump.read(io.StringIO(out.getvalue()))) == frames


def test_a_short_fraction_means_what_it_says():
    (f,) = candump.read(io.StringIO("(12.5) vcan0 100#00\n"))
    assert f.t_us == 12_500_000


def _captured(frames, writer_cls, path):
    """Frames written by one of python-can's log writers, as another tool's capture would be."""
    import can
    w = writer_cls(str(path))
    for f in frames:
        w.on_message_received(can.Message(timestamp=f.t, arbitration_id=f.id, is_extended_id=f.extended,
                                          is_remote_frame=f.rtr, dlc=f.dlc if f.rtr else len(f.data),
                                          data=f.data, channel=0))
    w.stop()


def test_other_tools_captures_are_read_through_python_can(tmp_path):
    import can
    frames = list(candump.read(io.StringIO(LOG)))[1:4] + [candump.parse("(0000000009.250000) vcan0 184#00FF")]
    assert len(frames) == 4 and any(f.extended for f in frames) and any(f.rtr for f in frames)
    # .trc is read by the same path; python-can's TRCWriter cannot make the test file (it
    # drops remote frames and writes an 11-bit ID so that it reads back as a 29-bit one).
    for suffix, writer in ((".asc", can.ASCWriter), (".blf", can.BLFWriter)):
        path = tmp_path / f"capture{suffix}"
        _captured(frames, writer, path)
        got = candump.read_file(path)
        assert [(f.id, f.extended, f.rtr, f.data) for f in got] == \
            [(f.id, f.extended, f.rtr, f.data) for f in frames], suffix
        assert [f.t_us - got[0].t_us for f in got] == [f.t_us - frames[0].t_us for f in frames], suffix


def test_a_candump_log_is_read_by_read_file_whatever_its_name(tmp_path):
    path = tmp_path / "capture.txt"
    path.write_text(LOG)
    assert candump.read_file(path) == list(candump.read(io.StringIO(LOG)))


def _flight_frames():
    from landtools import flight
    from landtools.frame import Frame
    frames = list(flight.log_frames(flight.build("normal"), "vcan0", 1_700_000_000.0))[:300]
    t = frames[-1].t_us
    return frames + [Frame(0x1A0, b"", t + 10, "vcan0", rtr=True, dlc=4), Frame(0x1A0, b"", t + 20, "vcan0", rtr=True),
                     Frame(0x1FFFFFFF, b"\x00\xff", t + 30, "vcan0", extended=True),
                     Frame(0x7FF, b"", t + 40, "vcan0")]


def _same(got, want, suffix, exact_times):
    assert [(f.id, f.extended, f.rtr, f.data, f.dlc) for f in got] == \
        [(f.id, f.extended, f.rtr, f.data, f.dlc) for f in want], suffix
    if exact_times:
        assert [f.t_us for f in got] == [f.t_us for f in want], suffix
    else:   # .asc: times from its first frame (python-can writes the start to the millisecond)
        assert [f.t_us - got[0].t_us for f in got] == [f.t_us - want[0].t_us for f in want], suffix


def test_python_cans_formats_are_written_by_can_logger_and_read_back(tmp_path):
    """write_file and read_file pick the format by the suffix: python-can's own through
    can.Logger / can.LogReader, a candump -l log otherwise."""
    import can
    frames = _flight_frames()
    for suffix in (".asc", ".blf", ".csv"):
        path = tmp_path / f"out{suffix}"
        assert candump.write_file(path, frames) == len(frames)
        with can.LogReader(str(path)) as r:        # a file python-can itself reads, not candump text
            assert sum(1 for _ in r) == len(frames), suffix
        _same(candump.read_file(path), frames, suffix, exact_times=suffix != ".asc")
    # .trc: python-can's writer cannot hold a remote frame; refused, nothing written.
    with pytest.raises(ValueError, match="remote frame"):
        candump.write_file(tmp_path / "out.trc", frames)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.asc", "out.blf", "out.csv"]
    data = [f for f in frames if not f.rtr]
    candump.write_file(tmp_path / "out.trc", data)
    _same(candump.read_file(tmp_path / "out.trc"), data, ".trc", exact_times=True)
    # Anything else stays a candump -l log.
    candump.write_file(tmp_path / "out.log", frames)
    assert (tmp_path / "out.log").read_text().startswith("(1700000000.000000) vcan0 ")


# asammdf stays out of the test environment: python-can imports it (and pandas and sympy with
# it) on every `import can`, seconds for each of the hundreds of processes the tests start.
# Its absence is simulated here; the round trip with it runs in a venv of its own.
_NO_ASAMMDF = "import sys; sys.modules['asammdf'] = None\n"


def test_mf4_needs_asammdf_and_says_so(tmp_path):
    code = _NO_ASAMMDF + f"""
import pytest
from landtools import candump, cli
from test_candump import _flight_frames
frames = _flight_frames()
for call in (lambda: candump.write_file({str(tmp_path / "out.mf4")!r}, frames),
             lambda: candump.read_file({str(tmp_path / "out.mf4")!r})):
    with pytest.raises(cli.MissingExtra, match=r"landtools\\[mf4\\]"):
        call()
print("refused")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.path.dirname(__file__),
                                                                         os.path.join(str(ROOT), "tests", "common")])})
    assert r.returncode == 0 and r.stdout.split() == ["refused"], r.stdout + r.stderr
    assert list(tmp_path.iterdir()) == []
    r = subprocess.run([sys.executable, "-c", _NO_ASAMMDF + "import runpy, sys; sys.argv = ['landtools', 'flight', "
                        f"'log', '-o', {str(tmp_path / 'x.mf4')!r}]; runpy.run_module('landtools', run_name='__main__')"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "landtools[mf4]" in r.stderr, r.stderr
    assert not (tmp_path / "x.mf4").exists()


@pytest.mark.slow   # a venv and asammdf from the registry: make test, not make check
def test_mf4_round_trips_with_the_mf4_extra(tmp_path):
    """With asammdf (landtools[mf4]) a .mf4 capture is written and read back frame for frame,
    times exact. The venv sees this environment's packages and adds asammdf alone."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    pins = [ln.split('"')[1] for ln in (Path(ROOT) / "pyproject.toml").read_text().splitlines()
            if ln.strip().startswith('mf4 = [')]
    assert pins and pins[0].startswith("asammdf"), pins
    pip = subprocess.run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check", pins[0]],
                         capture_output=True, text=True)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    code = f"""
from landtools import candump
from test_candump import _flight_frames, _same
frames = _flight_frames()
candump.write_file({str(tmp_path / "out.mf4")!r}, frames)
_same(candump.read_file({str(tmp_path / "out.mf4")!r}), frames, ".mf4", exact_times=True)
print("round trip", len(frames))
"""
    r = subprocess.run([py, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.path.dirname(__file__),
                                                                         os.path.join(str(ROOT), "tests", "common")])})
    assert r.returncode == 0 and r.stdout.split()[:2] == ["round", "trip"] and int(r.stdout.split()[2]) >= 300, \
        r.stdout + r.stderr


def test_commands_write_the_format_their_output_names(tmp_path):
    r = subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "-o", str(tmp_path / "n.blf")],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    got = candump.read_file(tmp_path / "n.blf")
    assert len(got) > 9000 and (tmp_path / "n.blf").read_bytes()[:4] == b"LOGG"   # BLF's signature
