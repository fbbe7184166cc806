"""Physical values <-> frame payloads, with cantools and the spec's facts (landtools.spec).

The one codec of the tools: the scripted flight encodes its inputs with it, the PX4 log
converter builds its clamping encoder on its signals, landplot and the replay comparison
decode with it. NaN stands for "not available" both ways (the signal's invalid_raw)."""
import math
from typing import Dict, Optional, Tuple

from . import e2e
from .spec import packed, Spec, load


class Codec:
    def __init__(self, spec: Optional[Spec] = None):
        self.spec = spec or load()
        self.db = self.spec.db
        # Messages are found by ID, the wire contract, rather than by the DBC's names.
        self.msg = {n: self.db.get_message_by_frame_id(i) for n, i in self.spec.frame_ids.items()}
        self.by_id = {m.frame_id: n for n, m in self.msg.items()}
        # Frames with end-to-end protection: their sender writes the counter and CRC as it
        # sends them (landtools.flight.protect); here those two fields are encoded as 0.
        self.e2e = self.spec.e2e
        self._e2e_zero = {n: {s: 0 for s in e2e.SIGNALS} if n in self.e2e else {} for n in self.msg}
        self.names = {n: tuple(s.name for s in self.msg[n].signals if s.name not in e2e.SIGNALS)
                      for n in self.spec.input_frames}
        self._cache: Dict[Tuple, bytes] = {}

    def frame_id(self, name: str) -> int:
        return self.msg[name].frame_id

    def dlc(self, name: str) -> int:
        return self.msg[name].length

    def period(self, name: str) -> float:
        """s between an input frame's sends (the DBC's cycle time, else the spec's period)."""
        ms = self.msg[name].cycle_time
        return ms / 1000.0 if ms else float(self.spec.frames[name]["period"])

    def to_raw(self, frame: str, values: Dict[str, float]) -> Dict[str, int]:
        raw = dict(self._e2e_zero[frame])
        sigs = self.spec.signals[frame]
        for s in self.msg[frame].signals:
            if s.name in raw:
                continue
            v = values[s.name]
            raw[s.name] = sigs[s.name].invalid_raw if math.isnan(v) else int(s.conversion.numeric_scaled_to_raw(v))
        return raw

    def encode(self, frame: str, values: Dict[str, float]) -> bytes:
        """Physical values -> payload. NaN is sent as the signal's "not available" raw value;
        any other value outside the DBC's [min|max] raises (cantools strict)."""
        key = (frame,) + tuple(values[n] for n in self.names[frame])
        data = self._cache.get(key)  # most frames repeat: encoding is the slow part in a VM
        if data is None:
            m = self.msg[frame]
            if any(math.isnan(values[n]) for n in self.names[frame]):
                data = m.encode(self.to_raw(frame, values), scaling=False, strict=False)
            else:
                data = m.encode({**self._e2e_zero[frame], **{n: values[n] for n in self.names[frame]}},
                                scaling=True, strict=True)
            self._cache[key] = bytes(data)
            data = self._cache[key]
        return data

    def encode_raw(self, frame: str, raw: Dict[str, int]) -> bytes:
        return bytes(self.msg[frame].encode({**self._e2e_zero[frame], **raw}, scaling=False, strict=False))

    def decode(self, frame_id: int, data: bytes) -> Dict[str, float]:
        """Scaled values as cantools gives them (a "not available" field as its scaled raw
        value), and the bitmasks the DBC shows bit by bit as numbers too (conditions,
        lost_groups), for callers that look a group's bit up."""
        d = self.db.decode_message(frame_id, bytes(data), decode_choices=False)
        return {**d, **packed(d, self.spec.masks)}

    def physical(self, frame_id: int, data: bytes) -> Dict[str, float]:
        """{signal: physical value, NaN for "not available"}; raises on a payload of the wrong length."""
        name = self.by_id[frame_id]
        raw = self.msg[name].decode(bytes(data), decode_choices=False, scaling=False)
        sigs = self.spec.signals[name]
        return {n: sigs[n].physical(int(r)) for n, r in raw.items()}
