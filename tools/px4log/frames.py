"""landd's CAN frames (gen/landd.dbc, via cantools), candump -l logs, and replay on a bus."""
import math
import os
import re
import time
from dataclasses import dataclass

from landtools import candump

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DEFAULT_DBC = os.path.join(ROOT, "gen", "landd.dbc")

NOT_AVAILABLE = "not_available"   # the DBC's value-table name for an input's "not available" raw value
_VALID_BY = re.compile(r"valid when (\w+)")


@dataclass
class SignalCodec:
    name: str
    scale: float
    offset: float
    raw_lo: int
    raw_hi: int
    invalid_raw: object     # int or None
    valid_by: object        # name of the flag signal or None
    integral: bool


class FrameCodec:
    """Encodes a group's physical values into one frame; decodes frames back."""

    def __init__(self, message):
        self.m = message
        self.name = message.name
        self.id = message.frame_id
        self.length = message.length
        self.signals = []
        for s in message.signals:
            comment = s.comment or ""
            inv = next((int(r) for r, n in (s.choices or {}).items() if str(n) == NOT_AVAILABLE), None)
            vb = _VALID_BY.search(comment)
            scale = float(s.scale)
            offset = float(s.offset)
            lo = math.ceil((float(s.minimum) - offset) / scale - 1e-9) if s.minimum is not None else None
            hi = math.floor((float(s.maximum) - offset) / scale + 1e-9) if s.maximum is not None else None
            bits_lo = -(1 << (s.length - 1)) if s.is_signed else 0
            bits_hi = (1 << (s.length - 1)) - 1 if s.is_signed else (1 << s.length) - 1
            lo = bits_lo if lo is None else max(lo, bits_lo)
            hi = bits_hi if hi is None else min(hi, bits_hi)
            enum = s.choices is not None and scale == 1 and offset == 0
            self.signals.append(SignalCodec(s.name, scale, offset, lo, hi, inv,
                                            vb.group(1) if vb else None, s.length == 1 or enum))
        self.names = [s.name for s in self.signals]
        self.last_good = {}

    def encode(self, values):
        """bytes, or None when a value without a validity flag is missing and was never
        known (the frame would be refused whole by the node). A missing flagged value
        clears its flag; out-of-range values are clamped to the range; a missing unflagged
        value repeats its last one. Returns (data or None, notes)."""
        notes = []
        vals = dict(values)
        # A validity flag the caller left unknown (NaN) says whether what it validates is
        # known; a flagged value that is unknown clears its flag.
        flagged = {}
        for s in self.signals:
            if s.valid_by is not None:
                flagged.setdefault(s.valid_by, []).append(s.name)
        for flag, names in flagged.items():
            finite = all(math.isfinite(float(vals.get(n, math.nan))) for n in names)
            f = float(vals.get(flag, math.nan))
            vals[flag] = (1.0 if finite else 0.0) if math.isnan(f) else (f if finite else 0.0)
        raw = {}
        for s in self.signals:
            v = vals.get(s.name, math.nan)
            v = float(v)
            flag_false = s.valid_by is not None and float(vals.get(s.valid_by, 0.0)) < 0.5
            if flag_false and s.invalid_raw is not None:
                raw[s.name] = s.invalid_raw
                continue
            if math.isnan(v) or math.isinf(v):
                if s.name in self.last_good:
                    raw[s.name] = self.last_good[s.name]
                    notes.append(f"{s.name}: not finite, repeated")
                    continue
                return None, [f"{s.name}: not known yet"]
            r = int(round((v - s.offset) / s.scale))
            if r < s.raw_lo or r > s.raw_hi:
                notes.append(f"{s.name}: {v:g} clamped")
                r = min(max(r, s.raw_lo), s.raw_hi)
            raw[s.name] = r
            self.last_good[s.name] = r
        return bytes(self.m.encode(raw, scaling=False, padding=False, strict=False)), notes

    def decode(self, data):
        """{name: physical or NaN for 'not available'}."""
        raw = self.m.decode(bytes(data), decode_choices=False, scaling=False)
        out = {}
        for s in self.signals:
            r = int(raw[s.name])
            out[s.name] = math.nan if (s.invalid_raw is not None and r == s.invalid_raw) else r * s.scale + s.offset
        return out


class Codec:
    """Every frame of gen/landd.dbc."""

    def __init__(self, dbc_path=DEFAULT_DBC):
        try:
            import cantools
        except ImportError as e:  # pragma: no cover
            raise RuntimeError("cantools is not installed (pip install cantools)") from e
        if not os.path.exists(dbc_path):
            raise RuntimeError(f"{dbc_path} not found: run `make gen` (python3 -m generator) first")
        self.db = cantools.database.load_file(dbc_path)
        self.frames = {m.name: FrameCodec(m) for m in self.db.messages}
        self.by_id = {f.id: f for f in self.frames.values()}

    def inputs(self):
        """Input frames (sent to landd): their names are the input groups."""
        return {n: f for n, f in self.frames.items() if "landd" not in (self.db.get_message_by_name(n).senders or [])}

    def group_signals(self):
        return {n: list(f.names) for n, f in self.inputs().items()}


# --- candump -l ----------------------------------------------------------------------
@dataclass
class CanFrame:
    t_us: int
    id: int
    data: bytes
    iface: str = "vcan0"


def format_candump(f):
    return candump.format_line(f.t_us, f.iface, f.id, f.data) + "\n"


def write_candump(path, frames):
    with open(path, "w") as out:
        for f in frames:
            out.write(format_candump(f))


def read_candump(path):
    """Data frames of a candump -l log (landtools/candump.py reads it)."""
    with open(path) as f:
        return [CanFrame(fr.t_us, fr.id, fr.data, fr.iface) for fr in candump.read(f) if not fr.rtr]


# --- python-can replay ---------------------------------------------------------------
def play(frames, channel="vcan0", speed=1.0, interface="socketcan", bus=None, on_sent=None):
    """Sends frames at their log times (scaled by 1/speed; speed <= 0: as fast as possible).
    Returns (sent, worst lateness in µs)."""
    import can
    own = bus is None
    if own:
        bus = can.Bus(interface=interface, channel=channel)
    worst = 0
    try:
        if not frames:
            return 0, 0
        t0 = frames[0].t_us
        w0 = time.perf_counter_ns() // 1000 + 20_000
        for i, f in enumerate(frames):
            if speed > 0:
                due = w0 + int((f.t_us - t0) / speed)
                while True:
                    now = time.perf_counter_ns() // 1000
                    left = due - now
                    if left <= 0:
                        break
                    time.sleep(left / 1e6 - 0.0005 if left > 1500 else 0)
                worst = max(worst, time.perf_counter_ns() // 1000 - due)
            msg = can.Message(arbitration_id=f.id, data=f.data, is_extended_id=f.id > 0x7FF)
            for attempt in range(100):
                try:
                    bus.send(msg, timeout=0.2)
                    break
                except can.CanError:
                    time.sleep(0.001)
            if on_sent is not None:
                on_sent(i, f)
        return len(frames), worst
    finally:
        if own:
            bus.shutdown()
