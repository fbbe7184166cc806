"""Convert a PX4 ULog into landd's input CAN frames.

  landtools ulog2can LOG.ulg -o OUT.log [--params-from-log] [--profile P] [--cadence C]
      writes OUT.log, a `candump -l` log canplayer can replay (canplayer -I OUT.log),
      OUT.json (what was mapped from where, the step grid, the profile) and, with
      --params-from-log, OUT.params (QGroundControl format, for landd/replay --params).
  landtools ulog2can LOG.ulg --play [--iface vcan0] [--speed 1]
      sends the frames on a SocketCAN bus with python-can, at the log's pace (x speed).

The profile (spec vehicle) follows the log's PX4 version and, for a fixed wing or VTOL, its
vehicle_status (landtools/px4log/profiles.py); the
cadence is PX4's: every local-position publication rebuilt from the logged ones (1.11+),
or the detector's 50 Hz timer (1.10 and older).

--transport dronecan writes instead the DroneCAN bus a stock vehicle would have carried, from
the log's sensor topics (sensor_gps, vehicle_air_data, actuator_motors / actuator_outputs,
actuator_armed, distance_sensor, sensor_combined): every message built and split into frames
by the dronecan package, at the publishers' rates, from their usual node IDs
(landtools/px4log/dronecan_bus.py; docs/semantics.md "DroneCAN: the stock-bus profile").
"""
import argparse
import os
import sys

from .. import canbus, checkout, candump, cli, spec as landspec
from ..codec import Codec
from ..px4log import convert, frames, params, profiles


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landtools ulog2can", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", help="PX4 ULog file (.ulg)")
    ap.add_argument("-o", "--output", help="the log to write: candump -l, or by its suffix .asc .blf .trc .csv .mf4 "
                    "through python-can")
    ap.add_argument("--params-from-log", action="store_true", help="take the detector's parameters from the log")
    ap.add_argument("--params-out", help="parameter file to write (default: OUTPUT with .params)")
    ap.add_argument("--profile", help="profile name or spec vehicle (default: from the log's PX4 version and "
                    "vehicle_status): " + ", ".join(f"{p.name} ({p.vehicle})" for p in profiles.PROFILES) +
                    "; fw, vtol (with the version's cadence and topics)")
    ap.add_argument("--cadence", choices=("lpos", "fixed", "logged", "ld"), help="detector step grid (default: profile's)")
    ap.add_argument("--hz", type=float, help="rate of the fixed cadence (default: the profile's, 50)")
    ap.add_argument("--interp", help="continuous signals interpolated between logged samples: continuous (default), "
                    "none (hold every input), or name[:max_gap_s[:max_jump]],...")
    ap.add_argument("--transport", choices=("classic", "dronecan"), default="classic",
                    help="classic: landd's own input frames (default); dronecan: the stock DroneCAN bus")
    ap.add_argument("--preroll", type=float, default=2.0, help="s of steps at the log's first inputs before it (default 2)")
    ap.add_argument("-c", "--channel", "--iface", dest="iface", default="vcan0",
                    help="CAN channel written into the log / played on (default vcan0)")
    ap.add_argument("-i", "--interface", "--bustype", dest="interface",
                    help="--play: python-can interface (default: python-can's configuration, else socketcan)")
    ap.add_argument("-b", "--bitrate", type=int, help="--play: bitrate in bit/s, for interfaces that set it")
    ap.add_argument("--dbc", help="landd DBC (default: gen/landd.dbc of the landd clone, else the package's copy)")
    ap.add_argument("--spec", help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    ap.add_argument("--play", action="store_true", help="send the frames on --iface with python-can")
    ap.add_argument("--speed", type=float, default=1.0, help="replay speed factor (0: as fast as possible)")
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)
    if not a.output and not a.play:
        ap.error("nothing to do: give -o OUTPUT and/or --play")
    try:
        spec = landspec.load(a.dbc, a.spec)
    except FileNotFoundError as e:
        print(f"landtools ulog2can: {e}", file=sys.stderr)
        return 2
    try:
        conv = convert.convert(a.log, profile=a.profile, cadence=a.cadence, fixed_hz=a.hz,
                               params_from_log=a.params_from_log, encoders=frames.Encoders(Codec(spec)),
                               iface=a.iface, preroll_s=a.preroll, interp=a.interp, transport=a.transport)
        if a.output:
            candump.write_file(a.output, conv.frames)
    except OSError as e:
        # The output named by the output (a missing folder), the log by the log.
        why = cli.os_error_text(e) if e.filename is not None else f"{a.log}: {e}"
        print(f"landtools ulog2can: {why}", file=sys.stderr)
        return 1
    except ValueError as e:
        # A log that cannot be read, lacks what the conversion needs or holds times no
        # candump log can: one line, and no output written.
        why = str(e) if str(e).startswith(a.log) else f"{a.log}: {e}"
        print(f"landtools ulog2can: {why}", file=sys.stderr)
        return 1
    m = conv.meta()
    if not a.quiet:
        print(f"{a.log}: PX4 {m['px4_version']} -> profile {m['profile']} (vehicle {m['vehicle']}), "
              f"cadence {m['cadence']} {m['period_us'] / 1000:.3f} ms, {m['steps']} steps, {m['frames']} frames",
              file=sys.stderr)
        for n in conv.notes:
            print(f"  note: {n}", file=sys.stderr)
    if a.output:
        base = os.path.splitext(a.output)[0]
        conv.write_meta(base + ".json")
        if a.params_from_log:
            params.write_qgc(a.params_out or base + ".params", conv.params, spec.params, vehicle=conv.profile.vehicle)
    if a.play:
        a.channel = a.iface
        with canbus.open_bus(a) as bus:
            sent, late = frames.play(conv.frames, speed=a.speed, bus=bus)
        if not a.quiet:
            print(f"played {sent} frames on {a.iface} (worst lateness {late / 1000:.1f} ms)", file=sys.stderr)
    return 0

