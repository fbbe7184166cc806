"""End-to-end protection of CAN frames as spec/frames.yaml `e2e:` defines it (docs/e2e.md):
a 4-bit counter 0..14 and a CRC-8 SAE J1850 over the 16-bit data ID (low byte first) and
every payload byte but the CRC's own, in the manner of AUTOSAR E2E Profile 1.

A second implementation, in Python, of runtime/core/landd_e2e.c: senders in the tests and
tools protect frames with it, and the tests check the node's outputs and counters with it,
so each implementation is checked against the other.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Mapping, Optional

MODULO = 15                 # counter values 0..14; 15 is never sent
SIGNALS = ("e2e_counter", "e2e_crc")   # the DBC's names for a protected frame's own two fields
POLY, INIT, XOR_OUT = 0x1D, 0xFF, 0xFF


def crc8_j1850(data: bytes, crc: int = INIT) -> int:
    """The running CRC over data, without the final XOR (continue it, then XOR_OUT)."""
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


@dataclass(frozen=True)
class Config:
    data_id: int
    length: int
    crc_byte: int
    counter_byte: int
    counter_shift: int      # 0: low nibble, 4: high nibble
    max_delta: int

    @classmethod
    def from_spec(cls, frame: Mapping) -> Optional["Config"]:
        """The config of one spec/frames.yaml frame (a parsed mapping), or None if unprotected."""
        e = frame.get("e2e")
        if e is None:
            return None
        return cls(int(e["data_id"]), int(frame["dlc"]), int(e["crc_byte"]), int(e["counter_byte"]),
                   4 if e.get("counter_nibble", "low") == "high" else 0, int(e.get("max_delta", 1)))

    def crc(self, data: bytes) -> int:
        rest = bytes(b for i, b in enumerate(data[: self.length]) if i != self.crc_byte)
        head = bytes((self.data_id & 0xFF, self.data_id >> 8))
        return crc8_j1850(head + rest) ^ XOR_OUT

    def counter(self, data: bytes) -> int:
        return (data[self.counter_byte] >> self.counter_shift) & 0xF

    def protect(self, data: bytes, counter: int) -> bytes:
        """data with the counter (mod 15) and then the CRC written in."""
        out = bytearray(data)
        mask = 0xF << self.counter_shift
        out[self.counter_byte] = (out[self.counter_byte] & ~mask & 0xFF) | ((counter % MODULO) << self.counter_shift)
        out[self.crc_byte] = self.crc(bytes(out))
        return bytes(out)


# What the receiver says of a frame; the same names as landd_e2e_status_t.
OK, OK_SOME_LOST, INITIAL = "ok", "ok_some_lost", "initial"
REPEATED, WRONG_SEQUENCE, WRONG_CRC, BAD_COUNTER, BAD_LENGTH = (
    "repeated", "wrong_sequence", "wrong_crc", "bad_counter", "bad_length")
ACCEPTED = (OK, OK_SOME_LOST, INITIAL)


class Receiver:
    """One frame's receiver: check() judges, only an accepted frame moves the state."""

    def __init__(self, cfg: Config):
        self.cfg = cfg
        self.last: Optional[int] = None
        self.lost = 0                    # frames the counter showed missing before accepted ones

    def check(self, data: bytes) -> str:
        cfg = self.cfg
        if len(data) != cfg.length:
            return BAD_LENGTH
        if data[cfg.crc_byte] != cfg.crc(data):
            return WRONG_CRC
        c = cfg.counter(data)
        if c >= MODULO:
            return BAD_COUNTER
        if self.last is None:
            return INITIAL
        step = (c - self.last) % MODULO
        if step == 0:
            return REPEATED
        if step == 1:
            return OK
        return OK_SOME_LOST if step <= cfg.max_delta else WRONG_SEQUENCE

    def receive(self, data: bytes) -> str:
        status = self.check(data)
        if status in ACCEPTED:
            if status == OK_SOME_LOST:
                self.lost += (self.cfg.counter(data) - self.last) % MODULO - 1
            self.last = self.cfg.counter(data)
        return status


def configs(spec_frames: Mapping[str, Mapping]) -> Dict[str, Config]:
    """Frame name -> Config for every protected frame of a parsed spec/frames.yaml `frames`."""
    out = {}
    for name, f in spec_frames.items():
        c = Config.from_spec(f)
        if c is not None:
            out[name] = c
    return out
