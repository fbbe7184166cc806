"""landmon (landtools monitor): live terminal view of a landd node on a CAN bus.

    landtools monitor --iface vcan0            # any python-can interface: --bustype socketcan|pcan|...
    landtools monitor --iface can0 --once --duration 3   # listen 3 s, print one view, exit (tests, docs)
    landtools monitor --log capture.log [more.log] [--at T]   # captures instead of a bus (candump -l, .asc, .blf, .trc, .csv, .mf4)
    landtools monitor --log bus.log --frames   # every DroneCAN frame and transfer decoded, a line each, then the view

Shows each state and how long it has held, the conditions bitmask as names, the auto-disarm
countdown (armed and landed: COM_DISARM_LAND minus the time landed), node_status and
node_health counters, how fresh each input group is on the bus, and the secured parameter
sets it sees, refused by cause (--key-file). Decoding: cantools with gen/landd.dbc
(landtools/monitor.py). 29-bit frames that are not the spec's own are
DroneCAN: reassembled and decoded by the dronecan package (landtools/dronecan_rx.py), the
last transfer of each type and node shown with the fields spec/dronecan.yaml binds and the
signals they feed; a bound message keeps its input group fresh as its classic frame does."""
import argparse
import sys
import time
from pathlib import Path

from .. import canbus, checkout, candump, monitor, secure, spec as landspec


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landmon", description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--log", type=Path, nargs="+",
                     help="read captures (candump -l, .asc, .blf, .trc, .csv, .mf4; merged by time) instead of a bus")
    canbus.add_args(ap, group=src)
    ap.add_argument("--once", action="store_true", help="print one view after --duration and exit")
    ap.add_argument("--duration", type=float, help="stop after this many seconds (--once: default 2)")
    ap.add_argument("--at", type=float, help="--log: the view at this log time (s from the first frame)")
    ap.add_argument("--frames", action="store_true",
                    help="print each DroneCAN frame (CAN ID fields, tail byte) and each transfer's fields as they "
                         "come, instead of refreshing the screen")
    ap.add_argument("--refresh", type=float, default=0.25, help="screen refresh period in s (default 0.25)")
    ap.add_argument("--disarm-after", type=float, help="COM_DISARM_LAND the node runs with "
                    "(default: asked from the node over the parameter protocol, else the spec default)")
    ap.add_argument("--dbc", type=Path, help="landd's DBC (default: gen/landd.dbc of the landd clone, else the package's copy)")
    ap.add_argument("--spec", type=Path, help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    ap.add_argument("--key-file", type=Path, help="the secured sets' key (landtools key generate): landmon then "
                    "judges every signed set it sees as the node does and counts the refusals by cause (MAC, "
                    "freshness, no key, layout); without it only no key and layout. The node's own counts (its exit "
                    "summary, the firmware's !S line) are not on the bus: these are what landmon sees, from when "
                    "it started listening, the freshness baseline being the first set it sees")
    a = ap.parse_args(argv)
    try:
        key = None if a.key_file is None else secure.read_key(a.key_file)
        if key is not None:
            secure.mac(key, 0, 0, b"", 1)    # the cryptography package missing: said now, not mid-run
        mon = monitor.Monitor(landspec.load(a.dbc, a.spec), a.disarm_after, key)
    except FileNotFoundError as e:
        print(f"landmon: {e}", file=sys.stderr)
        return 2
    except secure.SecureError as e:
        print(f"landmon: {e}", file=sys.stderr)
        return 2
    if a.log:
        return from_log(mon, a)
    return from_bus(mon, a)


def from_log(mon, a):
    frames = []
    for path in a.log:
        frames += candump.read_file(path)
    frames.sort(key=lambda fr: fr.t)
    if not frames:
        print(f"landmon: {' '.join(map(str, a.log))}: no frames", file=sys.stderr)
        return 1
    t0 = frames[0].t
    end = frames[-1].t - t0 if a.at is None else a.at
    for fr in frames:
        if fr.t - t0 > end:
            break
        if not fr.rtr:
            what = mon.feed(fr.t - t0, fr.id, fr.data, fr.extended)
            if a.frames:
                print_frame(mon, fr.t - t0, fr.id, fr.extended, what)
    sys.stdout.write(monitor.render(mon.view(end), f"landmon {a.log[0].name}"))
    return 0


def print_frame(mon, t, can_id, extended, what):
    """--frames: a DroneCAN frame's line (and its transfer's, when it completes one)."""
    from ..dronecan_rx import transfer_lines
    info = mon.last_frame
    if not extended or can_id in mon.extended_ids or info is None:
        return              # a classic frame: the screen shows those
    sys.stdout.write(f"{t:10.6f} {can_id:08X} {info.text()}\n")
    if info.transfer is not None:
        sys.stdout.write("".join(f"{'':11}{ln}\n" for ln in transfer_lines(info.transfer)))


def ask_disarm_time(bus, mon):
    """One get_by_name of COM_DISARM_LAND (parameter protocol); the reply, if the node
    answers, arrives in the receive loop like any frame. No answer: the spec default."""
    import can
    from .. import paramclient
    db = mon.spec.params_db
    if db is None:
        return
    req = db.get_message_by_name("param_request")
    data = req.encode(dict(op="get_by_name", seq=0, index=0, check=0,
                           name_crc=paramclient.name_crc("COM_DISARM_LAND")))
    try:
        bus.send(can.Message(arbitration_id=req.frame_id, is_extended_id=False, data=data))
    except can.CanError:
        pass                          # a listen-only bus: the default stays


def from_bus(mon, a):
    import can
    try:
        bus = canbus.open_bus(a)
    except Exception as e:                      # python-can raises many kinds; all mean "no bus"
        print(f"landmon: {canbus.describe(a)}: {e}", file=sys.stderr)
        return 1
    duration = a.duration if a.duration is not None else (2.0 if a.once else None)
    if a.disarm_after is None:
        ask_disarm_time(bus, mon)
    tty = sys.stdout.isatty() and not a.once
    t0 = time.monotonic()
    next_draw = t0
    title = f"landmon {canbus.describe(a)}"
    try:
        while duration is None or time.monotonic() - t0 < duration:
            msg = bus.recv(timeout=min(a.refresh, 0.1))
            now = time.monotonic() - t0
            if msg is not None and not msg.is_error_frame and not msg.is_remote_frame:
                what = mon.feed(now, msg.arbitration_id, msg.data, msg.is_extended_id)
                if a.frames:
                    print_frame(mon, now, msg.arbitration_id, msg.is_extended_id, what)
                    sys.stdout.flush()
            if not a.once and not a.frames and time.monotonic() >= next_draw:
                text = monitor.render(mon.view(now), title)
                sys.stdout.write(("\x1b[H\x1b[J" if tty else "") + text + ("" if tty else "\n"))
                sys.stdout.flush()
                next_draw += a.refresh
    except KeyboardInterrupt:
        pass
    finally:
        bus.shutdown()
    if a.once:
        sys.stdout.write(monitor.render(mon.view(time.monotonic() - t0), title))
    return 0

