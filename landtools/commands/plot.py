"""landplot (landtools plot): a CAN capture to a PNG timeline of landd's states and the inputs behind them.

    landtools plot capture.log -o capture.png      # captured on a bus where landd ran (candump -l, .asc, .blf, .trc)
    landtools plot flight.log -o flight.png        # inputs only: replayed through the node first
    landtools plot --iface vcan0 --duration 20 -o live.png   # a live capture (any python-can bus)
    candump -l vcan0 ... ; landtools plot candump-*.log

A log with no land_state frame holds only inputs (landtools flight, landtools ulog2can): it is
run through build/replay (the node's own logic, no bus) and the node's frames are added,
so the plot shows what landd would have decided, with the parameters of the .params file
beside the log (LOG with .params, as ulog2can --params-from-log writes it) when there is
one, else the spec's defaults; --params FILE or --params none chooses, and the plot says
which. Decoding: cantools with gen/landd.dbc."""
import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from .. import canbus, candump, checkout, plot, spec as landspec, timeline
from ..frame import Frame

LAND_STATE_ID = 0x180


def replayed(frames, node_args):
    """The node's frames for input-only frames, from build/replay (checkout.replay_harness)."""
    try:
        replay = checkout.replay_harness()
    except checkout.NoCheckout as e:
        raise SystemExit(f"landplot: a log of inputs only is run through build/replay: {e}; "
                         "or plot it as it is with --replay never")
    with tempfile.TemporaryDirectory() as d:
        log, out = Path(d) / "in.log", Path(d) / "out.log"
        candump.write_file(log, frames)
        r = subprocess.run([str(replay), *node_args, "-o", str(out), str(log)], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"landplot: replay failed: {r.stderr.strip()}")
        return candump.read_file(out)


def params_for(a):
    """The .params file the replayed node reads: --params FILE; none for none (also when a
    --node-arg gives --params itself); else the one beside the log, when there is one."""
    if a.params is not None:
        if a.params == "none":
            return None
        if not Path(a.params).is_file():
            raise SystemExit(f"landplot: --params {a.params}: no such file")
        return Path(a.params)
    if any(x.startswith("--params") for x in a.node_arg):
        return None
    beside = a.log.with_suffix(".params")
    return beside if beside.is_file() else None


def capture(a, duration):
    """Frames received for duration seconds, stamped like candump -l (wall clock)."""
    import time
    bus = canbus.open_bus(a)
    iface = a.channel
    frames, end = [], time.monotonic() + duration
    try:
        while time.monotonic() < end:
            m = bus.recv(timeout=min(0.1, max(0.0, end - time.monotonic())))
            if m is not None and not m.is_error_frame:
                frames.append(Frame(m.arbitration_id, bytes(m.data), int(round((m.timestamp or time.time()) * 1e6)),
                                    iface, m.is_extended_id, m.is_remote_frame))
    finally:
        bus.shutdown()
    return frames


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landplot", description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("log", type=Path, nargs="?", help="capture: candump -l log, or .asc, .blf, .trc, .csv, .mf4")
    canbus.add_args(ap, group=src, channel_help="capture live from this CAN channel instead (with --duration)")
    ap.add_argument("--duration", type=float, default=30.0, help="--iface: seconds to capture (default 30)")
    ap.add_argument("--save-log", type=Path, help="--iface: also write the capture (candump -l, or by its suffix "
                    ".asc .blf .trc .csv .mf4 through python-can)")
    ap.add_argument("-o", "--out", type=Path, help="PNG to write (default: LOG with .png)")
    ap.add_argument("--replay", choices=("auto", "always", "never"), default="auto",
                    help="run the inputs through the node (default: when the log has no land_state)")
    ap.add_argument("--params", help="QGroundControl .params file for the replayed node (default: LOG with "
                    ".params when there is one, as ulog2can writes it beside its log; none: the spec's defaults)")
    ap.add_argument("--node-arg", action="append", default=[],
                    help="argument for the replayed node, e.g. --node-arg=--param=COM_DISARM_LAND=5")
    ap.add_argument("--title")
    ap.add_argument("--dbc", type=Path, help="landd's DBC (default: gen/landd.dbc of the landd clone, else the package's copy)")
    ap.add_argument("--spec", type=Path, help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    a = ap.parse_args(argv)
    try:
        spec = landspec.load(a.dbc, a.spec)
    except FileNotFoundError as e:
        print(f"landplot: {e}", file=sys.stderr)
        return 2
    if a.channel:
        frames = capture(a, a.duration)
        a.log = a.save_log or Path(f"landplot-{a.channel}.log")
        candump.write_file(a.log, frames)
    else:
        frames = candump.read_file(a.log)
    if not frames:
        print(f"landplot: {a.log}: no frames", file=sys.stderr)
        return 1
    has_node = any(f.id == LAND_STATE_ID for f in frames)
    note = "captured"
    if a.replay == "always" or (a.replay == "auto" and not has_node):
        inputs = [f for f in frames if f.id != LAND_STATE_ID]
        node_args, used = list(a.node_arg), params_for(a)
        if used:
            node_args = ["--params", str(used), *node_args]
        if used:
            what = f"the parameters of {used}" + (" (beside the log; --params FILE or none to choose)"
                                                  if a.params is None else "")
        else:
            what = "--node-arg's --params" if any(x.startswith("--params") for x in a.node_arg) and \
                a.params is None else "the spec's default parameters"
        print(f"landplot: replayed with {what}", file=sys.stderr)
        frames = sorted(inputs + replayed(inputs, node_args), key=lambda f: f.t)
        note = "inputs from the log, states from build/replay"
    tl = timeline.build(frames, spec)
    out = a.out or a.log.with_suffix(".png")
    plot.png(tl, str(out), a.title or f"{a.log.name} ({note})")
    print(f"landplot: {out}: {tl.end:.1f} s, {tl.land_state_frames} land_state frames, "
          f"{len(tl.disarms)} disarm(s)")
    return 0

