"""`candump -l` logs, read and written: "(1700000000.123456) vcan0 180#0102030405060708".

The one reader and writer of the format for every tool here (landmon, landplot, the
scripted flight, the PX4 log replay), so that what one writes the others read. Times are
kept as whole microseconds, as candump writes them, so a log read and written again is
the same text.

Captures of other tools (Vector .asc and .blf, PEAK .trc) are read through python-can's
can.LogReader by read_file(), into the same frames; only candump logs are written.
"""
import re
from pathlib import Path
from typing import Iterable, Iterator, List, Optional, TextIO, Union

from . import outfile
from .frame import Frame

_LINE = re.compile(r"\((\d+)\.(\d{1,6})\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R[0-9A-Fa-f]?|[0-9A-Fa-f]*)\s*$")
# Suffixes python-can reads; everything else is taken as a candump -l log.
OTHER_FORMATS = (".asc", ".blf", ".trc")


def parse(line: str) -> Optional[Frame]:
    """One line, or None for a line that is not a classic CAN frame (comments, CAN FD ##, junk)."""
    m = _LINE.match(line.strip())
    if not m:
        return None
    sec, frac, iface, cid, body = m.groups()
    t_us = int(sec) * 1_000_000 + int((frac + "00000")[:6])
    ext = len(cid) == 8
    if body.startswith("R"):
        return Frame(int(cid, 16), b"", t_us, iface, ext, rtr=True, dlc=int(body[1:], 16) if body[1:] else None)
    if len(body) % 2:
        return None
    return Frame(int(cid, 16), bytes.fromhex(body), t_us, iface, ext)


def read(f: TextIO) -> Iterator[Frame]:
    """Frames of a candump -l log in file order; lines that are not frames are skipped."""
    for line in f:
        fr = parse(line)
        if fr is not None:
            yield fr


def read_file(path: Union[str, Path], iface: str = "can0") -> List[Frame]:
    """Every frame of a capture: candump -l, or .asc/.blf/.trc through python-can (error
    frames and CAN FD frames left out, as parse() leaves them out of a candump log). iface
    names the channel where the capture gives none."""
    path = Path(path)
    if path.suffix.lower() not in OTHER_FORMATS:
        # Bytes that are not UTF-8 make their line junk, skipped as any other, not an error.
        with open(path, errors="surrogateescape") as f:
            return list(read(f))
    import can
    out = []
    with can.LogReader(str(path)) as reader:
        for m in reader:
            if m.is_error_frame or m.is_fd:
                continue
            ch = str(m.channel) if m.channel not in (None, "") else iface
            out.append(Frame(m.arbitration_id, bytes(m.data), int(round(m.timestamp * 1e6)), ch,
                             m.is_extended_id, m.is_remote_frame, m.dlc if m.is_remote_frame else None))
    return out


# candump -l writes seconds with 10 digits.
MAX_T_US = 10**16 - 1


def format_line(t_us: int, iface: str, can_id: int, data: bytes = b"", extended: bool = False, rtr: bool = False,
                dlc: Optional[int] = None) -> str:
    """One frame as candump -l writes it (canplayer -I reads it back), without the newline.
    A time outside 0 .. MAX_T_US is refused (ValueError): candump has no sign, and a reader
    (strtoull) would take "-1.5" for a time near 2^64 and run its clock there."""
    if not 0 <= t_us <= MAX_T_US:
        raise ValueError(f"candump time {t_us} us is outside 0..{MAX_T_US}")
    cid = f"{can_id:08X}" if extended else f"{can_id:03X}"
    body = ("R" + (f"{dlc:X}" if dlc else "")) if rtr else data.hex().upper()
    return f"({t_us // 1_000_000:010d}.{t_us % 1_000_000:06d}) {iface} {cid}#{body}"


def write(out: TextIO, frames: Iterable[Frame]) -> int:
    """Writes frames, one line each; returns how many."""
    n = 0
    for f in frames:
        out.write(format_line(f.t_us, f.iface, f.id, f.data, f.extended, f.rtr, f.dlc) + "\n")
        n += 1
    return n


def write_file(path: Union[str, Path], frames: Iterable[Frame]) -> int:
    """Writes the log whole or not at all: a frame it cannot write (a time out of range)
    raises before anything is in place of path."""
    with outfile.replaced(path) as out:
        n = write(out, frames)
    return n
