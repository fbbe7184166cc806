"""make demo: build/landd on vcan0 through one scripted flight, and what it said.

Run it where vcan0 exists: `scripts/with-vcan python3 -m landtools.demo` (it brings
nothing up). Starts build/landd and `candump -L` for the node's output IDs, plays the
built-in flight of landtools/flight.py (take-off, 5 m hover, descent, touchdown, armed on the
ground), then prints the land-state timeline and the disarm frame as candump showed
them, decoded with cantools from gen/landd.dbc, and landd's own transition lines.

Exit status 0 only if the node landed after the touchdown and sent exactly one disarm,
COM_DISARM_LAND after landed; 1 if not; 2 if it could not run.

    python3 -m landtools.demo [--scenario NAME] [--speed X] [--param NAME=VALUE]...

One Python process does everything: each interpreter start costs 15-25 s in the VM
that scripts/with-vcan falls back to, and the whole demo has two minutes.
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import checkout

IFACE = os.environ.get("LANDD_VCAN_IFACE", "vcan0")
STATES = ("ground_contact", "maybe_landed", "landed", "freefall", "in_ground_effect", "disarm_request")
FLIGHT_TIMEOUT_S = 75.0  # the built-in flight takes ~21 s; a hung node must not hang make


def fail(msg, code=2):
    print(f"landd-demo: {msg}", file=sys.stderr)
    sys.exit(code)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m landtools.demo", description="landd on vcan0 through a scripted flight")
    ap.add_argument("--scenario", default="normal")
    ap.add_argument("--speed", type=float, default=1.0, help="in-air phases X times faster (default 1)")
    ap.add_argument("--param", action="append", default=[], help="passed to landd")
    args = ap.parse_args(argv)
    try:
        root = checkout.root()
    except checkout.NoCheckout as e:
        fail(str(e))
    landd, dbc = root / "build" / "landd", root / "gen" / "landd.dbc"
    if not Path(f"/sys/class/net/{IFACE}").exists():
        fail(f"{IFACE} does not exist: run me as scripts/with-vcan python3 -m landtools.demo")
    if not os.access(landd, os.X_OK):
        fail(f"{landd} is missing: make node")

    t_begin = time.monotonic()
    import can  # the slow imports, after the checks
    from . import flight
    from .codec import Codec
    from .spec import load

    codec = Codec(load(dbc, root / "spec"))
    try:
        sched = flight.build(args.scenario, args.speed, codec)
    except (KeyError, ValueError) as e:
        fail(str(e))
    params = list(args.param) or list(sched.node_params)
    disarm_delay = codec.spec.defaults["COM_DISARM_LAND"]
    for p in params:
        name, _, value = p.partition("=")
        if name == "COM_DISARM_LAND":
            disarm_delay = float(value)
    out_ids = {codec.frame_id(n): n for n in codec.spec.output_frames}
    work = Path(tempfile.mkdtemp(prefix="landd-demo."))
    dump_path, err_path = work / "candump.log", work / "landd.stderr"

    print(f"landd-demo: {IFACE} ({os.environ.get('LANDD_VCAN_MODE', 'native?')}), scenario {args.scenario} "
          f"({sched.duration:.1f} s, speed {args.speed:g}), landd {' '.join(params) or '(default parameters)'}")
    filt = ",".join(f"{i:03X}:7FF" for i in sorted(out_ids))
    with open(dump_path, "w") as dump_out, open(err_path, "w") as err_out:
        dump = subprocess.Popen(["candump", "-L", f"{IFACE},{filt}"], stdout=dump_out, stderr=subprocess.DEVNULL)
        node = subprocess.Popen([str(landd), "--iface", IFACE, "--vehicle", sched.scenario.vehicle]
                                + [x for p in params for x in ("--param", p)],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err_out)
    try:
        # Ready once candump shows the node's first frames (its first step is 50 ms in).
        deadline = time.monotonic() + 30
        while dump_path.stat().st_size == 0:
            if node.poll() is not None:
                fail(f"landd exited with {node.returncode}:\n{err_path.read_text()}", 1)
            if time.monotonic() > deadline:
                fail("landd sent nothing within 30 s", 1)
            time.sleep(0.05)
        print(f"landd-demo: node up; flying (phase starts, s from the first frame):")
        t0 = [None]

        def on_event(name, wall):
            t0[0] = t0[0] or wall
            print(f"  {wall - t0[0]:7.2f}  {name}", flush=True)

        timer = _Watchdog(FLIGHT_TIMEOUT_S)
        with can.Bus(interface="socketcan", channel=IFACE) as bus:
            res = flight.play(sched, bus, on_event, stop=timer.expired)
        if timer.expired():
            fail(f"the flight took over {FLIGHT_TIMEOUT_S:.0f} s: stopped", 1)
        time.sleep(1.2)  # the last frames after the flight
    finally:
        for p, sig in ((node, signal.SIGTERM), (dump, signal.SIGINT)):
            if p.poll() is None:
                p.send_signal(sig)
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()

    # candump -L lines: "(seconds.micro) vcan0 180#0700..."
    frames = []
    for line in dump_path.read_text().splitlines():
        try:
            stamp, _ifc, body = line.split()
            cid, data = body.split("#", 1)
            frames.append((float(stamp.strip("()")), int(cid, 16), bytes.fromhex(data), line))
        except ValueError:
            continue
    ref = res.t0
    print("\nland-state timeline and disarm frames, as candump -L showed them (t: s from the first input "
          "frame), decoded with cantools from gen/landd.dbc:")
    landed_at, disarms, prev, events = None, [], None, sorted(res.events.items(), key=lambda kv: kv[1])
    ev_i = 0
    # The touchdown that counts: the one the scenario expects its disarm after.
    touchdown = sched.scenario.disarm_after or "touchdown"
    t_td = res.events.get(touchdown)
    after = 0
    for t, cid, data, line in frames:
        name = out_ids.get(cid)
        if name not in ("land_state", "disarm"):
            continue
        if t > res.end + 0.3:
            after += 1  # the inputs stopped: what the node does then is not the flight's
            continue
        sig = codec.decode(cid, data)
        if name == "land_state":
            st = tuple(sig[s] for s in STATES)
            if st == prev:
                continue  # heartbeat, nothing changed
            prev = st
            if sig["landed"] and landed_at is None and t_td is not None and t > t_td:
                landed_at = t
            text = "land_state " + (" ".join(s for s in STATES if sig[s]) or "(all states false)") + \
                f"  conditions=0x{sig['conditions']:02x} lost_groups=0x{sig['lost_groups']:02x}"
        else:
            disarms.append(t)
            text = f"DISARM reason={sig['reason']} (1 = landed) counter={sig['counter']}"
        while ev_i < len(events) and events[ev_i][1] <= t:
            print(f"  {events[ev_i][1] - ref:7.3f}  --- flight: {events[ev_i][0]}")
            ev_i += 1
        print(f"  {t - ref:7.3f}  {line}\n           -> {text}")
    print(f"  {res.end - ref:7.3f}  --- flight: end, the inputs stop" +
          (f" ({after} later land_state frames not shown: the inputs time out)" if after else ""))

    err = err_path.read_text(errors="replace").splitlines()
    print("\nlandd's stderr (transitions, disarm, summary):")
    for line in err:
        if "->" in line or "disarm" in line or "exit:" in line or "initial:" in line or "link" in line:
            print(f"  {line}")

    # The verdict: landed after the touchdown, then one disarm COM_DISARM_LAND later.
    ok, why = True, []
    if t_td is None:
        ok = False
        why.append(f"the flight has no phase {touchdown}")
    elif landed_at is None:
        ok = False
        why.append(f"never landed after {touchdown}")
    else:
        trig = codec.spec.defaults["LNDFW_TRIG_TIME" if sched.scenario.vehicle == "fw" else "LNDMC_TRIG_TIME"]
        why.append(f"landed {landed_at - t_td:.3f} s after {touchdown} (spec "
                   f"{trig * sched.scenario.dwell_factor:g} s after the conditions hold)")
    expect_disarm = disarm_delay > 0 and sched.scenario.disarm_after is not None
    if expect_disarm:
        if len(disarms) != 1:
            ok = False
            why.append(f"{len(disarms)} disarm frames, expected exactly one")
        elif landed_at is not None:
            dt = disarms[0] - landed_at
            why.append(f"disarm {dt:.3f} s after landed (COM_DISARM_LAND {disarm_delay:g} s)")
            if not (disarm_delay - 0.25 <= dt <= disarm_delay + 1.0):
                ok = False
                why.append("disarm not COM_DISARM_LAND after landed")
    elif disarms:
        ok = False
        why.append(f"{len(disarms)} disarm frames, expected none (COM_DISARM_LAND {disarm_delay:g})")
    else:
        why.append("no disarm, as expected")
    if node.returncode != 0:
        ok = False
        why.append(f"landd exited with {node.returncode}")
    print(f"\nlandd-demo: {'OK' if ok else 'FAILED'}: " + "; ".join(why) +
          f" ({time.monotonic() - t_begin:.0f} s)")
    return 0 if ok else 1


class _Watchdog:
    def __init__(self, seconds):
        self.end = time.monotonic() + seconds

    def expired(self):
        return time.monotonic() > self.end


if __name__ == "__main__":
    sys.exit(main())
