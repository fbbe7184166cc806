"""Compare landd's states with PX4's own vehicle_land_detected in a log.

  landtools compare LOG.ulg OURS.log [--meta CONV.json] [--png OUT.png] [--json OUT.json]
             [--zoom A:B [--show topic.field,...] [--limit VALUE:LABEL]...]

OURS.log: the node's output frames in log time (`candump -l`), as tools/replay writes
them (or the bus path, mapped back to log time by landtools replay). Prints, per state,
the time agreement, the transitions on each side and the offset of every matched one.
"""
import argparse
import json
import sys

from .. import checkout, outfile, spec as landspec
from ..codec import Codec
from ..px4log import agreement
from ..px4log.ulog import Log


def report(res, out=sys.stdout):
    print(f"{res.name}: {(res.t1 - res.t0) / 1e6:.1f} s compared", file=out)
    for s, r in res.states.items():
        offs = r.offsets_ms
        o = (" offsets ms: " + " ".join(f"{x:+.1f}" for x in offs)) if offs else ""
        print(f"  {s:15s} agree {100 * r.agree:7.3f}%  px4 {len(r.px4):3d}  ours {len(r.ours):3d}  "
              f"matched {len(r.pairs):3d}  missed {len(r.missed):2d}  extra {len(r.extra):2d}{o}", file=out)


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landtools compare", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("ours")
    ap.add_argument("--meta", help="the converter's JSON (gives the log's first step: the pre-roll is not compared)")
    ap.add_argument("--png")
    ap.add_argument("--json")
    ap.add_argument("--window-ms", type=float, default=agreement.WINDOW_US / 1000)
    ap.add_argument("--zoom", help="A:B (s since the compared start): also a detail PNG (--png with -zoom)")
    ap.add_argument("--show", default="vehicle_local_position.z_deriv,vehicle_local_position.vz",
                    help="topic.field,... for the detail plot")
    ap.add_argument("--limit", action="append", default=[], help="VALUE[:LABEL] horizontal line in the detail plot")
    ap.add_argument("--dbc", help="landd DBC (default: gen/landd.dbc of the landd clone, else the package's copy)")
    ap.add_argument("--spec", help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    a = ap.parse_args(argv)
    try:
        codec = Codec(landspec.load(a.dbc, a.spec))
    except FileNotFoundError as e:
        print(f"landtools compare: {e}", file=sys.stderr)
        return 2
    log = Log(a.log)
    t0 = t1 = None
    if a.meta:
        with open(a.meta) as f:
            meta = json.load(f)
        t0, t1 = meta["first_step_us"], meta["last_step_us"]
    ours = agreement.read_our_tracks(a.ours, codec)
    res = agreement.compare(log, ours, t0=t0, t1=t1, window_us=int(a.window_ms * 1000))
    report(res)
    if a.png:
        agreement.plot(log, ours, res, a.png)
        if a.zoom:
            z0, z1 = (float(x) for x in a.zoom.split(":"))
            lines = [(float(x.split(":")[0]), x.split(":", 1)[1] if ":" in x else x) for x in a.limit]
            agreement.plot_detail(log, ours, res, a.png.replace(".png", "-zoom.png"), z0, z1,
                                fields=a.show.split(","), hlines=lines)
    if a.json:
        with outfile.replaced(a.json) as f:
            json.dump(res.as_dict(), f, indent=1)
    return 0

