"""Reading `candump -l` logs: "(1700000000.123456) vcan0 180#0102030405060708"."""
import re
from dataclasses import dataclass
from typing import Iterator, TextIO

_LINE = re.compile(r"\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R\d?|[0-9A-Fa-f]*)\s*$")


@dataclass
class LogFrame:
    t: float
    iface: str
    id: int
    extended: bool
    data: bytes
    rtr: bool = False


def read(f: TextIO) -> Iterator[LogFrame]:
    """Frames in file order; lines that are not frames (comments, CAN FD ##, junk) are skipped."""
    for line in f:
        m = _LINE.match(line.strip())
        if not m:
            continue
        t, iface, cid, body = m.groups()
        rtr = body.startswith("R")
        if not rtr and len(body) % 2:
            continue
        yield LogFrame(float(t), iface, int(cid, 16), len(cid) == 8, b"" if rtr else bytes.fromhex(body), rtr)
