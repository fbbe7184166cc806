"""A log's group values as landd's input frames (encoded with landtools.codec and the
spec's signal facts), and replay of frames on a bus with python-can."""
import math
import time
from typing import Optional

from .. import candump
from ..codec import Codec


# Signals rounded up to their frame's step instead of to the nearest. Every comparison the
# spec makes on thrust is `thrust <= limit` (tests/tools/test_replay_kinds.py checks), and
# PX4 compared the float: with a limit on the step grid (MPC_MANTHR_MIN + 0.01 = 0.0900),
# v <= limit exactly when ceil(v / step) * step <= limit. To the nearest, 0.090040 went out as
# 0.0900, "still low" to the node where PX4 had left it (luk8426 log_57: 99 ms late). The
# frame still carries no more than its step: a bridge on a vehicle may round the same way.
ROUND_UP = frozenset({"thrust"})
# A float32 setpoint that is the limit itself reads as up to ~1e-7 above it: not a step up.
ROUND_UP_SLACK = 1e-3   # of a step


class FrameEncoder:
    """Encodes a group's physical values into one frame, as a log conversion must: with
    the signals' facts of landtools.spec, clamping, and memory of the last good value."""

    def __init__(self, codec: Codec, name: str):
        self.codec = codec
        self.m = codec.msg[name]
        self.name = name
        self.id = self.m.frame_id
        self.length = self.m.length
        self.signals = list(codec.spec.signals[name].values())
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
            x = (v - s.offset) / s.scale
            r = int(math.ceil(x - ROUND_UP_SLACK)) if s.name in ROUND_UP else int(round(x))
            if r < s.raw_lo or r > s.raw_hi:
                notes.append(f"{s.name}: {v:g} clamped")
                r = min(max(r, s.raw_lo), s.raw_hi)
            raw[s.name] = r
            self.last_good[s.name] = r
        return bytes(self.m.encode(raw, scaling=False, padding=False, strict=False)), notes


    def decode(self, data):
        """{name: physical or NaN for 'not available'}: what the node reads of encode()'s frame."""
        return self.codec.physical(self.id, data)


class Encoders:
    """One FrameEncoder per input frame (its name is the input group), over one Codec;
    shared by the logs of a run, as their last good values are."""

    def __init__(self, codec: Optional[Codec] = None):
        self.codec = codec or Codec()
        self.frames = {n: FrameEncoder(self.codec, n) for n in self.codec.spec.input_frames}

    def group_signals(self):
        return {n: list(f.names) for n, f in self.frames.items()}


def read_data_frames(path):
    """The data frames of a candump -l log (RTR frames left out)."""
    return [f for f in candump.read_file(path) if not f.rtr]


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
            msg = can.Message(arbitration_id=f.id, data=f.data, is_extended_id=f.extended)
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
