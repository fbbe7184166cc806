"""landtools/candump.py, the one candump -l reader and writer: what it writes it reads
back to the same text, it reads what candump and canplayer use, and it reads the captures
of other tools (Vector .asc/.blf) through python-can into the same frames."""
import io

from landtools import candump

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
