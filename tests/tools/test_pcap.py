"""python3 -m landtools.pcap: candump logs merged into one pcap in time order."""
import struct

from landtools import pcap


def _times(path):
    data = path.read_bytes()
    off, out = 24, []
    while off < len(data):
        sec, usec, incl, _ = struct.unpack_from("<IIII", data, off)
        out.append(sec * 1_000_000 + usec)
        off += 16 + incl
    return out


def test_logs_merge_in_time_order_even_one_out_of_order(tmp_path):
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    a.write_text("(2.000000) vcan0 123#11\n(1.000000) vcan0 124#22\n")   # out of order within it
    b.write_text("(1.500000) vcan0 125#33\n")
    out = tmp_path / "c.pcap"
    assert pcap.main([str(a), str(b), "-o", str(out)]) == 0
    assert _times(out) == [1_000_000, 1_500_000, 2_000_000]


def test_a_missing_log_writes_nothing(tmp_path, capsys):
    a = tmp_path / "a.log"
    a.write_text("(1.000000) vcan0 123#11\n")
    out = tmp_path / "c.pcap"
    assert pcap.main([str(a), str(tmp_path / "none.log"), "-o", str(out)]) == 1
    assert "none.log: No such file or directory" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == [a]
