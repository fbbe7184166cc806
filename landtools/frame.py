"""The one CAN frame type of the tools: what a candump log line holds, what the scripted
flight sends, what the PX4 log converter writes and the replay compares."""
from dataclasses import dataclass
from typing import Optional


@dataclass
class Frame:
    id: int
    data: bytes = b""
    t_us: int = 0                 # whole microseconds, as candump writes them
    iface: str = "vcan0"
    extended: bool = False        # a 29-bit identifier
    rtr: bool = False
    dlc: Optional[int] = None     # an RTR frame's requested length, if known; else len(data)
    kind: str = "good"            # a scripted flight's fault frames: dlc | rtr | unknown | range
    name: str = ""                # spec frame name where known, "" for an unknown ID

    @property
    def t(self) -> float:
        return self.t_us / 1e6
