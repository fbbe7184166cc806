"""landtools/candump.py, the one candump -l reader and writer: what it writes it reads
back to the same text, and it reads what candump and canplayer use."""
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
