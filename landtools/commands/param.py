"""landparam (landtools param): read and tune a running landd's parameters over CAN (no reflashing).

    landtools param --iface vcan0 list
    landtools param --iface vcan0 get COM_DISARM_LAND      # or an index: get 10
    landtools param --iface vcan0 set COM_DISARM_LAND 3.5

A set is checked by landd like any parameter change (range, whole numbers, the
cross-parameter rules), only while the vehicle is disarmed, and kept in landd's
--param-store file, so it survives a restart. Exit status: 0 done, 1 refused, 2 usage,
3 no reply. Any python-can interface: --bustype (default socketcan)."""
import argparse
import sys
from pathlib import Path

from .. import canbus, checkout, paramclient, spec as landspec


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landparam", description=__doc__.split("\n\n")[0])
    canbus.add_args(ap)
    ap.add_argument("--dbc", type=Path, help="landd's DBC (default: the checkout's gen/landd.dbc; "
                    "landd_params.dbc is read from beside it)")
    ap.add_argument("--spec", type=Path, help="the spec folder (default: the checkout's spec/)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="every parameter and its value")
    g = sub.add_parser("get", help="one parameter, by name or index")
    g.add_argument("param")
    s = sub.add_parser("set", help="set one parameter")
    s.add_argument("param")
    s.add_argument("value")
    a = ap.parse_args(argv)
    if a.cmd == "set":
        try:
            value = float(a.value)
        except ValueError:
            ap.error(f"value {a.value!r} is not a number")
    try:
        spec = landspec.load(a.dbc, a.spec)
    except FileNotFoundError as e:
        print(f"landparam: {e}", file=sys.stderr)
        return 2
    import can
    try:
        bus = canbus.open_bus(a)
    except Exception as e:            # python-can raises many kinds; all mean "no bus"
        print(f"landparam: {canbus.describe(a)}: {e}", file=sys.stderr)
        return 3
    try:
        c = paramclient.Client(bus, spec)
        if a.cmd == "list":
            for i in sorted(c.names):
                r = c.get(str(i))
                if not r.ok:
                    print(f"landparam: #{i} {c.names[i]}: {r.status}", file=sys.stderr)
                    return 1
                print(f"{i:3}  {r.name:18} {paramclient.fmt(r.value)}")
            return 0
        r = c.get(a.param) if a.cmd == "get" else c.set(a.param, value)
        if not r.ok:
            print(f"landparam: {c.explain(r, value if a.cmd == 'set' else None)}", file=sys.stderr)
            return 1
        print(f"{r.name} = {paramclient.fmt(r.value)}")
        return 0
    except KeyError as e:
        print(f"landparam: {e.args[0]}", file=sys.stderr)
        return 2
    except paramclient.ProtocolError as e:
        print(f"landparam: {e}", file=sys.stderr)
        return 3
    finally:
        bus.shutdown()

