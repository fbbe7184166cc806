"""`candump -l` logs, read and written: "(1700000000.123456) vcan0 180#0102030405060708".

The one reader and writer of the format for every tool here (landmon, landplot, the
scripted flight, the PX4 log replay), so that what one writes the others read. Times are
kept as whole microseconds, as candump writes them, so a log read and written again is
the same text.

read_file() and write_file() are the one entry point for every capture format, picked by the
file's suffix: the formats python-can has (Vector .asc and .blf, PEAK .trc, python-can's .csv,
ASAM .mf4 with the asammdf package: landtools[mf4]) go through can.LogReader and can.Logger;
anything else (.log, the default) is a candump -l log. What python-can's formats cannot hold
is refused rather than dropped (a remote frame in .trc); .asc times are relative to its first
frame (python-can writes the start at millisecond resolution).
"""
import re
from pathlib import Path
from typing import Iterable, Iterator, List, Optional, TextIO, Union

from . import outfile
from .frame import Frame

_LINE = re.compile(r"\((\d+)\.(\d{1,6})\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R[0-9A-Fa-f]?|[0-9A-Fa-f]*)\s*$")
# Suffixes read and written through python-can; everything else is taken as a candump -l log.
PYTHON_CAN_FORMATS = (".asc", ".blf", ".trc", ".csv", ".mf4")
OTHER_FORMATS = PYTHON_CAN_FORMATS
# Formats python-can handles only with another package: suffix -> (module, landtools extra).
NEEDS = {".mf4": ("asammdf", "mf4")}


def _python_can(path: Path) -> bool:
    """Whether path is one of python-can's formats; raises MissingExtra (one line naming the
    extra) when its package is missing."""
    suffix = path.suffix.lower()
    if suffix not in PYTHON_CAN_FORMATS:
        return False
    if suffix in NEEDS:
        from .cli import need
        module, extra = NEEDS[suffix]
        need(module, extra, f"{path}: a {suffix} file")
    return True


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
    if not _python_can(path):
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
                             m.is_extended_id, m.is_remote_frame, (m.dlc or None) if m.is_remote_frame else None))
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
    """Writes the log in the format its suffix names (candump -l unless it is one of
    python-can's), whole or not at all: a frame it cannot write (a time out of range, a
    frame the format cannot hold) raises before anything is in place of path."""
    if str(path) != "-" and _python_can(Path(path)):
        return _write_python_can(Path(path), frames)
    with outfile.replaced(path) as out:
        n = write(out, frames)
    return n


def _write_python_can(path: Path, frames: Iterable[Frame]) -> int:
    import can
    n = 0
    with outfile.replaced_path(path) as tmp:
        with can.Logger(tmp) as w:
            for f in frames:
                if f.rtr and path.suffix.lower() == ".trc":
                    raise ValueError(f"{path}: a .trc file cannot hold the remote frame 0x{f.id:X} "
                                     "(python-can's TRC writer drops them); write .log, .asc, .blf or .csv")
                w.on_message_received(can.Message(
                    timestamp=f.t_us / 1e6, arbitration_id=f.id, is_extended_id=f.extended,
                    is_remote_frame=f.rtr, dlc=(f.dlc or 0) if f.rtr else len(f.data),
                    data=b"" if f.rtr else bytes(f.data), channel=f.iface))
                n += 1
        outfile.fsync_path(tmp)
    return n
