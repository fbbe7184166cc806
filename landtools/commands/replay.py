"""Replay every PX4 log of a folder through landd and compare with PX4's own detector.

  landtools replay [--bus] [--out DIR] [--replay BIN] [--node BIN] LOGS_DIR|LOG.ulg...

For each log: convert it (as landtools ulog2can: input frames, parameters from the log, the
profile its PX4 version and vehicle_status need: multicopter, fw, vtol), run the offline
harness (build/replay: the node's logic without a bus), and with --bus also play it
through build/landd on vcan0 (scripts/with-vcan: natively or in a VM; real time).
Compares with vehicle_land_detected, writes a PNG timeline per log, and prints one table.
Logs of one boot (same autopilot, one after the other in boot time) are replayed as one
run, the detector's state carried over.

The detector's parameters are the log's own (as PX4 recorded them), with the values of a
.params file over them: --params FILE for every log; else LOG.params beside LOG.ulg when
there is one (what `landtools ulog2can LOG.ulg -o LOG.log --params-from-log` writes, edited or
not); --params log uses the log's own only. Each log's row says which file was used.

A log that lacks what a replay needs (no vehicle_local_position to step on, no
vehicle_land_detected to compare with, not a readable ULog) gets a one-line reason as its
row, and the run goes on.

Exit status: 0 when every replayable log ran (the figures are a benchmark, not pass/fail);
1 when the harness failed on a log; with --check, 1 also when a target is missed.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys

from .. import candump, checkout, cli, outfile, spec as landspec
from ..fleet import names
from ..codec import Codec
from ..px4log import agreement, convert, dronecan_bridge, frames, params
from ..px4log.ulog import Log, UnreadableLog, boots

# The targets (benchmark): per log, and over all logs.
TARGET_LANDED = 0.998
TARGET_MAYBE = 0.998
TARGET_GC = 0.993
TARGET_MEDIAN_MS = 20.0
TARGET_P90_MS = 40.0
# Issue 22's target on the stock DroneCAN bus (--transport dronecan --check), multicopter logs:
# landed agreement at least this, every PX4 landed transition matched (agreement.WINDOW_US,
# 0.5 s), none extra. Other vehicles are reported: the stock-bus profile is the multicopter's.
STOCK_LANDED_MIN = 99.0


def find_logs(args):
    """The logs' paths (fleet.names.find: folders walked, any case of .ulg)."""
    return [p for _, p in names.find(args)]


def params_beside(log):
    """LOG.params beside LOG.ulg (ulog2can's, when its output sat beside the log), or None."""
    p = os.path.splitext(log)[0] + ".params"
    return p if os.path.isfile(p) else None


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(shlex.quote(c) for c in cmd)} failed ({r.returncode}):\n{r.stderr}")
    return r


def fmt_pct(x):
    return "   -  " if x is None else f"{100 * x:6.2f}"


def percentile_abs(xs, q):
    import numpy as np
    return float(np.percentile(np.abs(xs), q)) if len(xs) else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(epilog=checkout.HELP, prog="landtools replay", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+")
    ap.add_argument("--out", help="results folder (default: build/replay-results of the landd clone; installed and "
                    "outside a clone, ./replay-results)")
    ap.add_argument("--replay", help="the offline harness (default: build/replay of the landd clone, found as "
                    "below; installed and outside a clone, compiled from the package's sources into "
                    "~/.cache/landtools on first use)")
    ap.add_argument("--params", metavar="FILE|log", help="a QGroundControl .params file whose values replace the "
                    "log's own, for every log (default: LOG.params beside LOG.ulg when there is one, as ulog2can "
                    "writes it; log: the log's own parameters only)")
    ap.add_argument("--node", help="the node for --bus (default: build/landd of the landd clone; --bus needs a clone)")
    ap.add_argument("--bus", action="store_true", help="also replay through build/landd on vcan0 (real time)")
    ap.add_argument("--bus-tries", type=int, default=3,
                    help="replays of a log whose playback stalled more than 30 ms in the 1.5 s before a "
                    "transition (a busy host); the best kept")
    ap.add_argument("--cadence", choices=("lpos", "fixed", "logged", "ld"), help="override the profiles' cadence")
    ap.add_argument("--hz", type=float)
    ap.add_argument("--interp", help="what to interpolate between logged samples: continuous (default), none, "
                    "or name[:max_gap_s[:max_jump]],...")
    ap.add_argument("--transport", choices=("classic", "dronecan"), default="classic",
                    help="the bus the log becomes: classic (landd's own frames, default) or dronecan (what a "
                    "stock DroneCAN bus carries, from the log's sensor topics: landtools ulog2can --transport)")
    ap.add_argument("--no-png", action="store_true")
    ap.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    ap.add_argument("--targets", help="a logs folder's README whose table gives each log's targets (the "
                    "'model' landed agreement, the PX4 landed transitions): checked instead of the fixed targets")
    ap.add_argument("--floors", help="with --targets, or --check on --transport dronecan: a YAML file of logs held "
                    "to a documented floor below their target (tools/replay-floors.yaml, "
                    "tools/replay-floors-dronecan.yaml: the measured figure, the reason, the plot)")
    ap.add_argument("--json", help="write all results here")
    ap.add_argument("--dbc", help="landd DBC (default: gen/landd.dbc of the landd clone, else the package's copy)")
    ap.add_argument("--spec", help="the spec folder (default: spec/ of the landd clone, else the package's copy)")
    fl = ap.add_argument_group("fleet replay (landtools/fleet; docs/replay.md): each log on its own, in parallel, "
                               "resumable; any of these options selects it")
    fl.add_argument("--jobs", type=int, help="logs replayed at once (0: all cores)")
    fl.add_argument("--timeout", type=float, default=300.0, help="seconds per log before it is killed (default 300)")
    fl.add_argument("--no-resume", action="store_true", help="replay every log again, even one whose stored "
                    "result was made from the same log, spec, parameters, harness and converter")
    fl.add_argument("--against", metavar="REF", help="also replay under REF (a git revision of spec/, or a params "
                    "file) and list the flights whose landed or disarm timeline changes")
    fl.add_argument("--html", metavar="FILE", help="write the results as one self-contained HTML page")
    fl.add_argument("--dask", metavar="ADDR", help="run on the Dask cluster at ADDR (tcp://host:8786)")
    a = ap.parse_args(argv)
    fleet = a.jobs is not None or a.dask or a.against or a.html or a.no_resume
    if a.bus and a.transport != "classic":
        # the bus path maps the node's frames to log time by the classic trigger frame
        print("landtools replay: --bus plays the classic transport only; --transport dronecan is offline "
              "(and the fleet path)", file=sys.stderr)
        return 2
    if a.targets and a.transport != "classic":
        print("landtools replay: --targets are a README's figures for landd's own frames; on --transport dronecan "
              "--check holds each log to the stock bus's target (and --floors)", file=sys.stderr)
        return 2
    if a.floors and not (a.targets or (a.check and a.transport == "dronecan")):
        print("landtools replay: --floors goes with --targets, or with --check on --transport dronecan",
              file=sys.stderr)
        return 2
    if a.dask:
        cli.need("distributed", "dask", "--dask")
    if a.against and not os.path.isfile(a.against):
        cli.need("jinja2", "against", "--against REV (a spec revision, rendered by the generator)")
        checkout.clone()      # git and the generator: only a clone has them
    try:
        a.out = a.out or str(checkout.build("replay-results"))
        a.replay = a.replay or str(checkout.replay_harness())
        a.node = a.node or str(checkout.build("landd"))
        encoders = frames.Encoders(Codec(landspec.load(a.dbc, a.spec)))
    except FileNotFoundError as e:
        print(f"landtools replay: {e}", file=sys.stderr)
        return 2
    for out in (a.json, a.html):
        # Before the replay, not after it: a run of many logs lost for want of a folder. The
        # results folder itself is made by the run, so a file in it is not refused.
        folder = os.path.dirname(os.path.abspath(out)) if out else None
        if out and out != "-" and not os.path.isdir(folder) and folder != os.path.abspath(a.out):
            print(f"landtools replay: {out}: no such folder to write it in", file=sys.stderr)
            return 2
    named = names.unique(names.find(a.logs))
    if not named:
        print(f"landtools replay: no .ulg logs in {names.shown(' '.join(a.logs))}", file=sys.stderr)
        return 1
    if a.params not in (None, "log") and not os.path.isfile(a.params):
        print(f"landtools replay: --params {a.params}: no such file", file=sys.stderr)
        return 2
    # Results are kept by log name (OUT/logs/<name>/, --json): two logs of one name would
    # overwrite each other's, so such a run is refused before anything is replayed.
    twice = names.twice(named)
    for n, ps in sorted(twice.items()):
        print(f"landtools replay: two logs named {names.shown(n)}: {names.shown(', '.join(ps))} (their results "
              "would overwrite each other's: rename one, or replay them in separate runs)", file=sys.stderr)
    if twice:
        return 2
    paths = [p for _, p in named]
    name_of = {p: n for n, p in named}
    if fleet:
        if a.bus or a.check or a.targets:
            print("landtools replay: --bus, --check and --targets are the sequential path's (one log after "
                  "another); not with --jobs, --dask, --against, --html or --no-resume", file=sys.stderr)
            return 2
        from ..fleet import run as fleet_run
        a.dbc = str(checkout.dbc(a.dbc))
        a.spec = str(checkout.spec_dir(a.spec))
        root = str(checkout.find_root() or os.getcwd())
        os.makedirs(a.out, exist_ok=True)
        return fleet_run.main(a, named, root)
    os.makedirs(a.out, exist_ok=True)
    # A log that cannot be replayed or compared gets a one-line reason (its row in the table)
    # and the run goes on with the others.
    skipped = {}   # log name -> reason
    logs = []

    def progress(k, name, what):
        # One line a log and stage on stderr as the run goes (the table comes at the end).
        print(f"landtools replay: [{k}/{len(paths)}] {names.shown(name)}: {names.shown(what)}", file=sys.stderr,
              flush=True)

    for k, p in enumerate(paths, 1):
        name = name_of[p]
        try:
            L = Log(p)
            L.name = name   # its path below the folder given, as the fleet path names it
            logs.append(L)
            progress(k, name, "read")
        except UnreadableLog as e:   # says "PATH: not a readable ULog (why)": the row names the log
            skipped[name] = str(e).removeprefix(f"{p}: ")
            progress(k, name, "not readable")
        except Exception as e:  # pyulog raises whatever a damaged file makes it raise
            skipped[name] = f"not a readable ULog: {e}"
            progress(k, name, "not readable")
    chains = boots(logs)
    jobs = []   # per chain: [(log, conv, dir)]
    for chain in chains:
        job = []
        for k, L in enumerate(chain):
            d = names.folder(a.out, L.name)
            os.makedirs(d, exist_ok=True)
            pre = 2.0
            if job:  # the gap between logs of one boot: the pre-roll must stay inside it
                pre = min(2.0, (L.start_us - job[-1][0].last_us) / 2e6)
            if L.topic("vehicle_land_detected") is None:
                skipped[L.name] = "no vehicle_land_detected: nothing to compare with"
                continue
            try:
                conv = convert.convert(L, cadence=a.cadence, fixed_hz=a.hz, encoders=encoders, preroll_s=pre,
                                       interp=a.interp, transport=a.transport)
            except ValueError as e:   # the log lacks what the conversion needs
                skipped[L.name] = str(e).replace(f"{L.path}: ", "")
                continue
            used = None if a.params == "log" else (a.params or params_beside(L.path))
            values = dict(conv.params)
            if used:
                try:
                    over, _ = params.read_qgc(used, encoders.codec.spec.params)
                except (params.ParamsFileError, OSError) as e:
                    skipped[L.name] = f"parameters: {cli.os_error_text(e) if isinstance(e, OSError) else e}"
                    continue
                values.update(over)
                conv.notes.append(f"parameters: the log's own, with those of {used} over them")
            conv.params_file = used
            progress(paths.index(L.path) + 1 if L.path in paths else "?", L.name,
                     f"parameters from {used}" if used else "the log's own parameters")
            given, how, conv.harness_args = dronecan_bridge.harness_inputs(conv, encoders, a.replay)
            if how:
                conv.notes.append(how)
                candump.write_file(os.path.join(d, "inputs-dronecan.log"), conv.frames)
            candump.write_file(os.path.join(d, "inputs.log"), given)
            conv.write_meta(os.path.join(d, "inputs.json"))
            params.write_qgc(os.path.join(d, "inputs.params"), values, encoders.codec.spec.params,
                             vehicle=conv.profile.vehicle)
            job.append((L, conv, d))
        if job:
            jobs.append(job)

    # Offline: one harness run per chain (state carried over), outputs split per log.
    results = {}
    failed = False
    for job in jobs:
        L0, conv0, d0 = job[0]
        out_all = os.path.join(d0, "offline-chain.log") if len(job) > 1 else os.path.join(d0, "offline.log")
        cmd = [a.replay, "--vehicle", conv0.profile.vehicle, "--params", os.path.join(d0, "inputs.params"),
               *getattr(conv0, "harness_args", []), "-o", out_all] + [os.path.join(d, "inputs.log") for _, _, d in job]
        try:
            run(cmd, timeout=600)
            for L, _, _ in job:
                progress(paths.index(L.path) + 1 if L.path in paths else "?", L.name, "replayed offline")
        except (RuntimeError, subprocess.TimeoutExpired) as e:
            for L, _, _ in job:
                skipped[L.name] = f"offline harness failed: {str(e).splitlines()[0]}"
            failed = True
            continue
        allf = frames.read_data_frames(out_all)
        for L, conv, d in job:
            mine = [f for f in allf if conv.grid.t[0] <= f.t_us <= conv.grid.t[-1]]
            if len(job) > 1:
                candump.write_file(os.path.join(d, "offline.log"), mine)
            try:
                tracks = agreement.our_tracks(mine, encoders.codec)
            except ValueError as e:
                skipped[L.name] = f"offline harness: {e}"
                failed = True
                continue
            res = agreement.compare(L, tracks, t0=conv.grid.start_us, t1=int(conv.grid.t[-1]), name=L.name)
            results[L.name] = {"log": L, "conv": conv, "dir": d, "offline": res, "offline_tracks": tracks}

    jobs = [j for j in jobs if all(L.name in results for L, _, _ in j)]
    if a.bus and jobs:
        from ..px4log import bus
        try:
            bus_results, paces = bus.run_all(jobs, node=a.node, out=a.out, tries=a.bus_tries, codec=encoders.codec,
                                             offline={n: r["offline_tracks"] for n, r in results.items()})
        except (RuntimeError, FileNotFoundError) as e:
            print(f"landtools replay: bus path not run: {e}", file=sys.stderr)
            bus_results, paces = {}, {}
        for name, tracks in bus_results.items():
            r = results[name]
            r["bus_tracks"] = tracks
            r["bus_pace"] = paces.get(name)
            r["bus"] = agreement.compare(r["log"], tracks, t0=r["conv"].grid.start_us, t1=int(r["conv"].grid.t[-1]),
                                       name=name)

    if not a.no_png:
        for name, r in results.items():
            extra = {"bus": r["bus_tracks"]} if "bus_tracks" in r else None
            agreement.plot(r["log"], r["offline_tracks"], r["offline"], os.path.join(r["dir"], "timeline.png"),
                         extra_tracks=extra)
    ok = print_table(results, a.bus, sys.stdout, skipped)
    if a.targets:
        ok = check_targets(results, read_targets(a.targets), sys.stdout, skipped,
                           read_floors(a.floors) if a.floors else None, a.out)
    elif a.transport == "dronecan" and a.check:
        ok = check_targets(results, stock_bus_targets(results, skipped), sys.stdout, skipped,
                           read_floors(a.floors) if a.floors else None, a.out, title=STOCK_TITLE,
                           label="stock DroneCAN bus targets")
    if a.json:
        with outfile.replaced(a.json) as f:
            json.dump({n: {"meta": r["conv"].meta(), "offline": r["offline"].as_dict(),
                           **({"bus": r["bus"].as_dict(), "bus_pace_ms": (r["bus_pace"] or 0) / 1000,
                               "bus_vs_offline": r.get("bus_vs_offline")} if "bus" in r else {})}
                       for n, r in results.items()} | {n: {"not_replayed": why} for n, why in skipped.items()},
                      f, indent=1)
    return 1 if (failed or (a.check and not ok)) else 0


def print_table(results, with_bus, out, skipped=None):
    import numpy as np
    hdr = (f"{'log':34s} {'PX4':11s} {'profile':12s} {'cad ms':>6s} {'path':7s} | "
           f"{'landed %':>8s} {'px4/ours/match':>14s} {'med ms':>6s} {'p90 ms':>6s} | "
           f"{'maybe %':>7s} {'tr':>9s} | {'gc %':>6s} {'tr':>9s} | {'ff %':>6s} {'tr':>5s}")
    print(hdr, file=out)
    print("-" * len(hdr), file=out)
    paths = ["offline"] + (["bus"] if with_bus else [])
    summary = {p: {"landed": [], "maybe_landed": [], "ground_contact": [], "offs": [], "px4": 0, "matched": 0,
                   "extra": 0} for p in paths}
    ok = True
    for name, r in results.items():
        m = r["conv"].meta()
        for p in paths:
            if p not in r:
                continue
            res = r[p]
            st = res.states

            def tr(s):
                x = st.get(s)
                return f"{len(x.px4)}/{len(x.ours)}/{len(x.pairs)}" if x else "-"
            ld = st["landed"]
            offs = ld.offsets_ms
            med = f"{np.median(offs):+6.1f}" if offs else "     -"
            p90 = f"{percentile_abs(offs, 90):6.1f}" if offs else "     -"
            print(f"{names.shown(name)[:34]:34s} {str(m['px4_version'])[:11]:11s} {m['profile'][:12]:12s} "
                  f"{m['period_us'] / 1000:6.2f} {p:7s} | {fmt_pct(ld.agree):>8s} {tr('landed'):>14s} {med} {p90} | "
                  f"{fmt_pct(st['maybe_landed'].agree):>7s} {tr('maybe_landed'):>9s} | "
                  f"{fmt_pct(st['ground_contact'].agree):>6s} {tr('ground_contact'):>9s} | "
                  f"{fmt_pct(st['freefall'].agree if 'freefall' in st else None):>6s} {tr('freefall'):>5s}",
                  file=out)
            if p == "offline":
                if getattr(r["conv"], "params_file", None):
                    print(f"{'':34s} note: parameters of {r['conv'].params_file} over the log's own", file=out)
                for n in r["conv"].grid.notes:   # e.g. a pre-roll cut short
                    print(f"{'':34s} note: {n}", file=out)
                for w in r["conv"].warnings:     # an input the log lacks: the figure's cause
                    print(f"{'':34s} warning: {w}", file=out)
            s = summary[p]
            for k in ("landed", "maybe_landed", "ground_contact"):
                s[k].append(st[k].agree)
            s["offs"].extend(offs)
            s["px4"] += len(ld.px4)
            s["matched"] += len(ld.pairs)
            s["extra"] += len(ld.extra)
            if ld.agree < TARGET_LANDED or st["maybe_landed"].agree < TARGET_MAYBE or \
                    st["ground_contact"].agree < TARGET_GC or ld.missed or ld.extra:
                ok = False
    for name, reason in sorted((skipped or {}).items()):
        print(f"{names.shown(name)[:34]:34s} not replayed: {names.shown(reason)}", file=out)
        ok = False  # "on every log": a log left out is not a log that met them
    print("-" * len(hdr), file=out)
    for p in paths:
        s = summary[p]
        if not s["landed"]:
            continue
        offs = np.array(s["offs"])
        within = float(np.mean(np.abs(offs) <= TARGET_P90_MS)) if len(offs) else float("nan")
        print(f"{p}: landed agreement mean {100 * np.mean(s['landed']):.2f}% median {100 * np.median(s['landed']):.2f}% "
              f"min {100 * np.min(s['landed']):.2f}%; maybe landed min {100 * np.min(s['maybe_landed']):.2f}%; "
              f"ground contact min {100 * np.min(s['ground_contact']):.2f}%", file=out)
        # without a matched transition there is no offset to sum up (not "+nan ms")
        offsets = (f"offsets median {np.median(offs):+.1f} ms, {100 * within:.0f}% within {TARGET_P90_MS:.0f} ms, "
                   f"p90 |offset| {percentile_abs(offs, 90):.1f} ms" if len(offs) else "no offsets (none matched)")
        print(f"{p}: landed transitions: PX4 {s['px4']}, matched {s['matched']}, extra {s['extra']}; {offsets}",
              file=out)
        if len(offs) and (abs(np.median(offs)) > TARGET_MEDIAN_MS or percentile_abs(offs, 90) > TARGET_P90_MS):
            ok = False
    if with_bus:
        print("bus vs offline (same transitions within one step?):", file=out)
        for name, r in results.items():
            if "bus_tracks" not in r:
                print(f"  {names.shown(name)[:34]:34s} bus path not run", file=out)
                continue
            step = r["conv"].grid.period_us
            res = r["offline"]
            parts, worst, beyond, unmatched = [], 0.0, 0, 0
            for s in agreement.STATES:
                a = r["offline_tracks"][s].changes(res.t0, res.t1)
                b = r["bus_tracks"][s].changes(res.t0, res.t1)
                pairs, missed, extra = agreement.match(a, b)
                d = [abs(tb - ta) for ta, tb, _ in pairs]
                worst = max([worst] + d)
                beyond += sum(1 for x in d if x > step + 1000)
                unmatched += len(missed) + len(extra)
                parts.append(f"{s} {len(pairs)}/{len(a)}")
            r["bus_vs_offline"] = {"worst_ms": worst / 1000, "beyond_one_step": beyond, "unmatched": unmatched}
            verdict = "yes" if beyond == 0 and unmatched == 0 else "NO"
            pace = r.get("bus_pace")
            pace_txt = f"; playback up to {pace / 1000:.0f} ms late near transitions" if pace is not None else ""
            print(f"  {names.shown(name)[:34]:34s} {verdict:3s} worst {worst / 1000:6.1f} ms, {beyond} beyond one step, "
                  f"{unmatched} unmatched ({', '.join(parts)}){pace_txt}", file=out)
    print(f"targets (landed >= {100 * TARGET_LANDED:.1f}%, maybe >= {100 * TARGET_MAYBE:.1f}%, "
          f"gc >= {100 * TARGET_GC:.1f}% on every log, every landed transition matched, none extra, "
          f"median <= {TARGET_MEDIAN_MS:.0f} ms, 90% within {TARGET_P90_MS:.0f} ms): {'met' if ok else 'NOT met'}"
          + (f" ({len(skipped)} of {len(skipped) + len(results)} logs not replayed)" if skipped else ""), file=out)
    return ok



# --- per-log targets from a logs folder's README (../shared/logs-generations) -----------------
MODEL_MARGIN = 0.2   # points: landd's landed agreement may be this far below the model's


def read_targets(path):
    """{log name: {"vehicle", "model": (landed, maybe, gc) % or None, "transitions": int or None}}
    from the README's table rows (| `file.ulg` | source | hardware | PX4 | what | vehicle |
    model: landed / maybe / gc % | PX4 landed transitions |)."""
    import re
    out = {}
    with open(path) as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 8 or not cells[0].startswith("`") or not cells[0].endswith(".ulg`"):
                continue
            name = os.path.splitext(cells[0].strip("`"))[0]
            nums = [float(x) for x in re.findall(r"\d+(?:\.\d+)?", cells[-2])]
            out[name] = {"vehicle": cells[-3], "model": tuple(nums[:3]) if len(nums) >= 3 else None,
                         "transitions": int(cells[-1]) if cells[-1].isdigit() else None}
    return out


STOCK_TITLE = (f"stock DroneCAN bus targets: on a multicopter log landed >= {STOCK_LANDED_MIN:.1f} %, every PX4 "
               f"landed transition matched within {agreement.WINDOW_US / 1e6:g} s, none extra")


def stock_bus_targets(results, skipped=None):
    """check_targets' targets for --transport dronecan: STOCK_LANDED_MIN on a multicopter log;
    a fixed-wing or VTOL log reported only. A log that could not be replayed is a miss."""
    out = {name: {"vehicle": "?", "model": None, "transitions": None, "landed_min": STOCK_LANDED_MIN}
           for name in (skipped or {})}
    for name, r in results.items():
        v = r["conv"].meta()["vehicle"]
        mc = v.startswith("mc")
        out[name] = {"vehicle": v, "model": None, "transitions": None,
                     "landed_min": STOCK_LANDED_MIN if mc else None, "reported_only": not mc}
    return out


def read_floors(path):
    """{log name: {"landed": min %, "missed": max unmatched PX4 landed transitions, "extra":
    max extra ones, "reason": why, "plot": the PNG the run writes}} (tools/replay-floors.yaml)."""
    import yaml
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    out = {}
    for name, v in doc.items():
        if not isinstance(v, dict) or "landed" not in v or not str(v.get("reason", "")).strip():
            raise ValueError(f"{path}: {name}: a floor needs landed (the measured %) and a reason")
        out[name] = {"landed": float(v["landed"]), "missed": int(v.get("missed", 0)), "extra": int(v.get("extra", 0)),
                     "reason": " ".join(str(v["reason"]).split()), "plot": v.get("plot", "timeline.png")}
    return out


README_TITLE = (f"targets from the README: landed >= model - {MODEL_MARGIN} points, every PX4 landed transition "
                "matched, none extra")


def check_targets(results, targets, out, skipped=None, floors=None, results_dir=None, title=README_TITLE,
                  label="README targets"):
    """Each log with a model figure: landed agreement >= model - MODEL_MARGIN points (or the
    target's landed_min, stock_bus_targets) and every PX4 landed transition matched, none
    extra. Logs without either figure (fixed wing, VTOL): every PX4 landed transition
    matched, none extra, their agreement reported; a reported_only target is never a miss.
    A log in `floors` is held to its documented floor instead where that is lower (a miss
    explained, not fixed: a regression below the floor still fails); its plot must have been
    written. Returns whether every checked target is met."""
    ok = True
    floors = floors or {}
    print(title, file=out)
    for name in sorted(set(floors) - set(targets)):
        print(f"  {names.shown(name)[:40]:40s} NOT MET: a floor for a log the targets do not list", file=out)
        ok = False
    for name in sorted(targets):
        t = targets[name]
        if name in (skipped or {}):
            print(f"  {names.shown(name)[:40]:40s} NOT MET: not replayed ({names.shown(skipped[name])})", file=out)
            ok = False
            continue
        if name not in results:
            continue
        ld = results[name]["offline"].states["landed"]
        got = 100 * ld.agree
        if t.get("reported_only"):
            print(f"  {names.shown(name)[:40]:40s} reported ({t['vehicle']}: not a target): landed {got:.2f} %, "
                  f"transitions {len(ld.pairs)}/{len(ld.px4)} matched, {len(ld.extra)} extra", file=out)
            continue
        fl = floors.get(name)
        why, held = [], []
        need = t.get("landed_min")
        need_txt = f"{need:.2f}" if need is not None else ""
        if t["model"] is not None:
            need, need_txt = t["model"][0] - MODEL_MARGIN, f"{t['model'][0]:.2f} - {MODEL_MARGIN}"
        if need is not None:
            if got < need - 1e-9:
                if fl is not None and got >= fl["landed"] - 1e-9:
                    held.append(f"landed {got:.2f} % < {need_txt}, held to its floor {fl['landed']:.2f} %")
                else:
                    why.append(f"landed {got:.2f} % < {need_txt}" +
                               (f" and below its floor {fl['landed']:.2f} %" if fl else ""))
        elif fl is not None and got < fl["landed"] - 1e-9:
            why.append(f"landed {got:.2f} % below its floor {fl['landed']:.2f} %")
        missed_ok = fl["missed"] if fl else 0
        extra_ok = fl["extra"] if fl else 0
        if len(ld.missed) > missed_ok or len(ld.extra) > extra_ok:
            why.append(f"landed transitions missed {len(ld.missed)}, extra {len(ld.extra)}")
        elif ld.missed or ld.extra:
            held.append(f"landed transitions missed {len(ld.missed)}, extra {len(ld.extra)}, held to its floor")
        if t["transitions"] is not None and len(ld.px4) != t["transitions"]:
            why.append(f"{len(ld.px4)} PX4 landed transitions in the compared time, README says {t['transitions']}")
        if fl is not None:
            plot = os.path.join(results[name]["dir"], fl["plot"]) if results_dir else fl["plot"]
            if not os.path.isfile(plot):
                why.append(f"its floor's plot {plot} was not written")
            elif held:
                held.append(f"why: {fl['reason']}; plot {plot}")
        ok = ok and not why
        model = (f"model {t['model'][0]:.2f}" if t["model"] is not None else
                 f"target {need:.2f}" if need is not None else f"{t['vehicle']}: no model figure")
        verdict = "NOT MET" if why else ("met at its floor" if held else "met")
        print(f"  {names.shown(name)[:40]:40s} {verdict}: landed {got:.2f} % ({model}), transitions "
              f"{len(ld.pairs)}/{len(ld.px4)} matched, {len(ld.extra)} extra"
              f"{'; ' + '; '.join(why + held) if why or held else ''}", file=out)
    print(f"{label}: {'met' if ok else 'NOT met'}", file=out)
    return ok
