"""landparam (landtools param): read and tune a running landd's parameters over CAN (no reflashing).

    landtools param --iface vcan0 list
    landtools param --iface vcan0 get COM_DISARM_LAND      # or an index: get 10
    landtools param --iface vcan0 set COM_DISARM_LAND 3.5
    landtools param --iface vcan0 save vehicle.params    # every parameter, a QGroundControl file
    landtools param --iface vcan0 load vehicle.params    # set each of a QGC file's landd parameters
    landtools param --iface vcan0 --key-file vehicle.key set COM_DISARM_LAND 3.5   # secured sets

Where the spec secures sets (docs/security.md), set and load sign each set with
--key-file's key (landtools key generate; the node holds the same key, landtools key
provision) and count a reply only once its signature verifies; the sender's freshness
counter is kept in KEYFILE.fresh beside it.

A set is checked by landd like any parameter change (range, whole numbers, the
cross-parameter rules), only while the vehicle is disarmed, and kept in landd's
--param-store file, so it survives a restart. After the parameters, list shows the node's
own setting CANNODE_NODE_ID (its DroneCAN node ID, 0: none), set like a parameter and in
effect from landd's next start (docs/dronecan.md "The node ID"); save leaves it out. Exit status: 0 done, 1 refused, 2 usage,
3 no reply. Any python-can interface: -i/--interface, -c/--channel (python-can's
configuration otherwise).

save and load use QGroundControl's .params format (the file build/landd --params reads and
--save-params writes): load checks the whole file first (as landd --params does: every line
well formed, each value of its parameter's type, landd's CRC line where there is one) and
sets nothing from a file that fails; parameters landd does not know (a whole autopilot's
export) are listed and left out."""
import argparse
import sys
from pathlib import Path

from .. import canbus, checkout, paramclient, secure, spec as landspec
from ..px4log import params as qgc


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landparam", description=__doc__.split("\n\n")[0])
    canbus.add_args(ap)
    ap.add_argument("--dbc", type=Path, help="landd's DBC (default: gen/landd.dbc of the landd clone, else the package's copy; "
                    "landd_params.dbc is read from beside it)")
    ap.add_argument("--spec", type=Path, help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    ap.add_argument("--key-file", type=Path, help="sign sets with this key file (secured sets, docs/security.md)")
    ap.add_argument("--timeout", type=float, metavar="S",
                    help=f"seconds to wait for each reply (default {paramclient.REPLY_TIMEOUT_S:g}, a set "
                         f"{paramclient.SET_REPLY_TIMEOUT_S:g}: a node stores a set before it answers, on flash "
                         "after an erase)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="every parameter and its value")
    g = sub.add_parser("get", help="one parameter, by name or index")
    g.add_argument("param")
    s = sub.add_parser("set", help="set one parameter")
    s.add_argument("param")
    s.add_argument("value")
    sv = sub.add_parser("save", help="every parameter to a QGroundControl .params file")
    sv.add_argument("file", type=Path)
    ld = sub.add_parser("load", help="set the parameters of a QGroundControl .params file")
    ld.add_argument("file", type=Path)
    a = ap.parse_args(argv)
    if a.timeout is not None and not a.timeout > 0:
        ap.error(f"--timeout {a.timeout:g}: must be more than 0 s")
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
    if a.cmd == "load":
        # Checked whole before the bus is opened: a damaged file sets nothing.
        try:
            values, unknown = qgc.read_qgc(a.file, spec.params)
        except qgc.ParamsFileError as e:
            print(f"landparam: {e}", file=sys.stderr)
            return 2
        if not values:
            print(f"landparam: {a.file}: none of landd's parameters in it", file=sys.stderr)
            return 2
    if a.cmd == "save" and a.file.parent != Path() and not a.file.parent.is_dir():
        print(f"landparam: {a.file}: no such folder to write it in", file=sys.stderr)
        return 2
    try:
        if a.cmd in ("set", "load"):
            paramclient.Client(None, spec, a.key_file).check_can_set()   # a missing key: said before the bus opens
    except secure.SecureError as e:
        print(f"landparam: {e}", file=sys.stderr)
        return 2
    try:
        bus = canbus.open_bus(a)
    except Exception as e:            # python-can raises many kinds; all mean "no bus"
        print(f"landparam: {canbus.describe(a)}: {e}", file=sys.stderr)
        return 3
    try:
        c = paramclient.Client(bus, spec, a.key_file if a.cmd in ("set", "load") else None, reply_timeout=a.timeout)
        if a.cmd == "list":
            for i in sorted(c.names):
                r = c.get(str(i))
                if not r.ok:
                    print(f"landparam: #{i} {c.names[i]}: {r.status}", file=sys.stderr)
                    return 1
                print(f"{i:3}  {r.name:18} {paramclient.fmt(r.value)}")
            return 0
        if a.cmd == "save":
            got = {}
            for i in sorted(c.detector):         # the node's own settings are not a vehicle's parameters
                r = c.get(str(i))
                if not r.ok:
                    print(f"landparam: #{i} {c.names[i]}: {r.status}; {a.file} not written", file=sys.stderr)
                    return 1
                got[r.name] = r.value
            qgc.write_qgc(a.file, got, spec.params)
            print(f"landparam: {len(got)} parameters saved to {a.file}")
            return 0
        if a.cmd == "load":
            return _load(c, a.file, values, unknown)
        r = c.get(a.param) if a.cmd == "get" else c.set(a.param, value)
        if not r.ok:
            print(f"landparam: {c.explain(r, value if a.cmd == 'set' else None)}", file=sys.stderr)
            return 1
        print(f"{r.name} = {paramclient.fmt(r.value)}")
        return 0
    except KeyError as e:
        print(f"landparam: {e.args[0]}", file=sys.stderr)
        return 2
    except secure.SecureError as e:
        print(f"landparam: {e}", file=sys.stderr)
        return 2
    except paramclient.ProtocolError as e:
        print(f"landparam: {e}", file=sys.stderr)
        return 3
    finally:
        bus.shutdown()



def _load(c, path, values, unknown):
    """Sets each value of the file (in the spec's order); a refusal is reported and the
    others still set, so the summary says what the node holds now."""
    if unknown:
        print(f"landparam: {path}: {len(unknown)} parameter(s) landd does not know left out "
              f"({', '.join(unknown[:5])}{', ...' if len(unknown) > 5 else ''})", file=sys.stderr)
    refused = 0
    for name in sorted(values, key=lambda n: c.index.get(n, 1 << 30)):
        if name not in c.index:
            print(f"landparam: {name}: not a parameter of the node's spec, left out", file=sys.stderr)
            refused += 1
            continue
        r = c.set(name, values[name])
        if r.ok:
            print(f"{r.name} = {paramclient.fmt(r.value)}")
        else:
            print(f"landparam: {c.explain(r, values[name])}", file=sys.stderr)
            refused += 1
    print(f"landparam: {len(values) - refused} of {len(values)} parameters of {path} set", file=sys.stderr)
    return 1 if refused else 0
