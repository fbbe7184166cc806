"""`candump -l` logs, read and written: "(1700000000.123456) vcan0 180#0102030405060708".

The one reader and writer of the format for every tool here (landmon, landplot, the
scripted flight, the PX4 log replay), so that what one writes the others read. Times are
kept as whole microseconds, as candump writes them, so a log read and written again is
the same text.
"""
import re
from dataclasses import dataclass
from typing import Iterable, Iterator, Optional, TextIO

_LINE = re.compile(r"\((\d+)\.(\d{1,6})\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R[0-9A-Fa-f]?|[0-9A-Fa-f]*)\s*$")


@dataclass
class LogFrame:
    t_us: int
    iface: str
    id: int
    extended: bool
    data: bytes
    rtr: bool = False
    dlc: Optional[int] = None   # an RTR frame's requested length, if the line gives one

    @property
    def t(self) -> float:
        return self.t_us / 1e6


def parse(line: str) -> Optional[LogFrame]:
    """One line, or None for a line that is not a classic CAN frame (comments, CAN FD ##, junk)."""
    m = _LINE.match(line.strip())
    if not m:
        return None
    sec, frac, iface, cid, body = m.groups()
    t_us = int(sec) * 1_000_000 + int((frac + "00000")[:6])
    if body.startswith("R"):
        return LogFrame(t_us, iface, int(cid, 16), len(cid) == 8, b"", True, int(body[1:], 16) if body[1:] else None)
    if len(body) % 2:
        return None
    return LogFrame(t_us, iface, int(cid, 16), len(cid) == 8, bytes.fromhex(body))


def read(f: TextIO) -> Iterator[LogFrame]:
    """Frames in file order; lines that are not frames are skipped."""
    for line in f:
        fr = parse(line)
        if fr is not None:
            yield fr


def format_line(t_us: int, iface: str, can_id: int, data: bytes = b"", extended: bool = False, rtr: bool = False,
                dlc: Optional[int] = None) -> str:
    """One frame as candump -l writes it (canplayer -I reads it back), without the newline."""
    cid = f"{can_id:08X}" if extended else f"{can_id:03X}"
    body = ("R" + (f"{dlc:X}" if dlc else "")) if rtr else data.hex().upper()
    return f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) {iface} {cid}#{body}"


def write(out: TextIO, frames: Iterable[LogFrame]) -> int:
    """Writes frames, one line each; returns how many."""
    n = 0
    for f in frames:
        out.write(format_line(f.t_us, f.iface, f.id, f.data, f.extended, f.rtr, f.dlc) + "\n")
        n += 1
    return n
