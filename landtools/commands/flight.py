"""landtools flight: the built-in scripted flights (landtools/flight.py), listed, written as a
candump -l log, or played on a SocketCAN interface."""
import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence

from .. import canbus, candump, checkout, outfile
from ..codec import Codec
from ..flight import SCENARIOS, build, log_frames, play, write_log
from ..spec import load


def _cmd_list(_args) -> int:
    # One column as wide as the longest name, so every description starts in the same place.
    width = max(len(n) for n in SCENARIOS)
    for s in SCENARIOS.values():
        extra = f" [landd {' '.join('--param ' + p for p in s.node_params)}]" if s.node_params else ""
        print(f"{s.name:{width}}  {s.description}{extra}")
    return 0


def _cmd_log(args) -> int:
    sched = build(args.scenario, args.speed, Codec(load(args.dbc, args.spec)))
    if args.output and Path(args.output).suffix.lower() in candump.PYTHON_CAN_FORMATS:
        n = candump.write_file(args.output, log_frames(sched, args.iface, args.start))
    else:
        with outfile.replaced(args.output or "-") as out:
            n = write_log(sched, out, args.iface, args.start)
    print(f"# {args.scenario}: {n} frames, {sched.duration:.2f} s; events (s from start): " +
          ", ".join(f"{e} {t:.2f}" for e, t in sched.events.items()), file=sys.stderr)
    if sched.node_params:
        print(f"# note: run landd with {' '.join('--param ' + p for p in sched.node_params)}", file=sys.stderr)
    return 0


def _cmd_play(args) -> int:
    sched = build(args.scenario, args.speed, Codec(load(args.dbc, args.spec)))
    if sched.node_params:
        print(f"note: this scenario is meant for landd {' '.join('--param ' + p for p in sched.node_params)}",
              file=sys.stderr)
    t_start = [0.0]

    def on_event(name, wall):
        if not t_start[0]:
            t_start[0] = wall
        if not args.quiet:
            print(f"{wall - t_start[0]:8.3f} s  {name}", flush=True)

    with canbus.open_bus(args) as bus:
        res = play(sched, bus, on_event)
    print(f"{res.end - res.t0:8.3f} s  end: {sum(res.sent.values())} frames sent "
          f"({', '.join(f'{k} {v}' for k, v in res.sent.items() if v)}), {res.send_errors} send errors, "
          f"worst lag {res.max_lag * 1000:.1f} ms", flush=True)
    return 0 if res.send_errors == 0 else 1


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landtools flight", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="the built-in scenarios")
    for name, hlp in (("play", "play a scenario on a SocketCAN interface"),
                      ("log", "write a scenario as a candump -l log (-o FILE, or standard output)")):
        p = sub.add_parser(name, help=hlp)
        p.add_argument("--scenario", default="normal", choices=sorted(SCENARIOS))
        p.add_argument("--speed", type=float, default=1.0, help="in-air phases X times faster (default 1)")
        p.add_argument("--dbc", type=Path, help="the DBC to encode with (default: gen/landd.dbc of the landd clone, else the package's copy)")
        p.add_argument("--spec", type=Path,
                       help="spec folder the DBC was generated from (its e2e: keys say which frames to protect)")
        if name == "play":
            canbus.add_args(p)
            p.add_argument("--quiet", action="store_true", help="no line per phase")
        else:
            p.add_argument("--iface", default="vcan0", help="interface name written in the log (default vcan0)")
            p.add_argument("--start", type=float, default=0.0, help="timestamp of the first frame (default 0)")
            p.add_argument("-o", "--output", help="the log to write, whole or not at all (default: standard output): "
                           "candump -l, or by its suffix .asc, .blf, .trc, .csv, .mf4 through python-can")
    args = ap.parse_args(argv)
    try:
        return {"list": _cmd_list, "log": _cmd_log, "play": _cmd_play}[args.cmd](args)
    except OSError as e:
        from ..cli import os_error_text
        print(f"landtools flight: {os_error_text(e)}", file=sys.stderr)
        return 2 if isinstance(e, checkout.NoCheckout) else 1
    except (KeyError, ValueError) as e:
        print(f"landtools flight: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
