"""pcap files of SocketCAN frames (LINKTYPE_CAN_SOCKETCAN), which Wireshark and tshark read
with the dissector gen/landd.lua; frames as landtools.candump reads them.

    python3 -m landtools.pcap in.log [more.log ...] -o capture.pcap

Several logs are merged in time order (the scripted flight's inputs and landd's outputs,
say). Each record is Linux's struct can_frame / canfd_frame: the CAN ID with its flags in
network byte order, the payload length, the CAN FD flags, two reserved bytes, the payload
(8 bytes, or 64 for CAN FD)."""
import argparse
import struct
import sys
from typing import BinaryIO, Iterable

from . import candump, outfile
from .cli import os_error_text
from .frame import Frame

LINKTYPE_CAN_SOCKETCAN = 227
CAN_EFF_FLAG, CAN_RTR_FLAG = 0x80000000, 0x40000000
CANFD_FDF = 0x04               # canfd_frame.flags: an FD frame (Linux 5.14+ sets it; Wireshark reads it)
CAN_MAX_DLEN, CANFD_MAX_DLEN = 8, 64
_MAGIC_US = 0xA1B2C3D4         # classic pcap, microsecond timestamps: candump's resolution


def record(f: Frame) -> bytes:
    fd = len(f.data) > CAN_MAX_DLEN
    can_id = f.id | (CAN_EFF_FLAG if f.extended else 0) | (CAN_RTR_FLAG if f.rtr else 0)
    length = (f.dlc or 0) if f.rtr else len(f.data)
    return (struct.pack(">IBBBB", can_id, length, CANFD_FDF if fd else 0, 0, 0)
            + bytes(f.data).ljust(CANFD_MAX_DLEN if fd else CAN_MAX_DLEN, b"\0"))


def write(out: BinaryIO, frames: Iterable[Frame]) -> int:
    """Writes a pcap header and one record per frame; returns how many."""
    out.write(struct.pack("<IHHiIII", _MAGIC_US, 2, 4, 0, 0, 8 + CANFD_MAX_DLEN, LINKTYPE_CAN_SOCKETCAN))
    n = 0
    for f in frames:
        rec = record(f)
        out.write(struct.pack("<IIII", f.t_us // 1_000_000, f.t_us % 1_000_000, len(rec), len(rec)) + rec)
        n += 1
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(prog="landtools pcap", description=__doc__.split("\n\n")[0])
    ap.add_argument("logs", nargs="+", help="captures: candump -l logs, or .asc .blf .trc .csv .mf4 (python-can)")
    ap.add_argument("-o", "--out", required=True, help="pcap file to write")
    a = ap.parse_args(argv)
    try:
        # Sorted whole (stable): a log a little out of order still comes out in time order.
        frames = sorted((fr for p in a.logs for fr in candump.read_file(p)), key=lambda fr: fr.t_us)
        with outfile.replaced(a.out, binary=True) as out:
            n = write(out, frames)
    except OSError as e:
        print(f"landtools pcap: {os_error_text(e)}", file=sys.stderr)
        return 1
    print(f"{a.out}: {n} frames", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
