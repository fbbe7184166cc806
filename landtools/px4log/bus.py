"""The bus path: converted logs played through build/landd on vcan0, its frames recorded.

Host side (run_all): writes a job file, runs this module inside scripts/with-vcan (natively
when the kernel has vcan, else in a VM), and maps each recording back to log time.
Inside (main): per chain of logs, starts the node, records vcan0 with candump (every frame:
ours and the node's, kernel-timestamped), plays the frames at the log's pace with canplayer
(or python-can), stops the node.

Mapping to log time: the k-th local_velocity frame on the bus is the k-th trigger of the
converted logs; every frame the node sent is placed at that trigger's log time plus the
wall time since it was on the bus (so the node's latency counts, as it would on a vehicle).

Real time only: the node times its dwells with the frames' receive times, so a faster
replay would shorten every dwell.
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

from pathlib import Path

from .. import candump, checkout
from ..frame import Frame
from .frames import read_data_frames

# The folder that holds the landtools package (a checkout, or site-packages): the module is
# run from it inside scripts/with-vcan, whose python may not have the package installed.
PACKAGE_PARENT = str(Path(__file__).resolve().parents[2])

TRIGGER_ID = 0x100


def _wait_for(path, text, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            with open(path) as f:
                if text in f.read():
                    return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def _rt(cmd):
    """Real-time priority for the player, the recorder and the node where allowed (root in the
    VM): the guest's own scheduling then never delays a frame."""
    import shutil
    if os.geteuid() == 0 and shutil.which("chrt"):
        return ["chrt", "-f", "50"] + cmd
    return cmd


def play_chain(chain, node, channel="vcan0", player="canplayer", settle_s=1.0, tail_s=0.5, log=sys.stderr,
               scratch=None):
    """chain: {"vehicle", "params", "inputs": [paths], "recording", "node_log"}. The recorder is
    candump (kernel timestamps); the player canplayer (C: keeps the pace even in a slow VM)
    or python-can (frames.play). Inputs, recording and the node's log live in a scratch
    directory while playing (in a VM the repository is a slow 9p mount: a recorder writing
    there falls behind and the kernel drops frames) and are copied back afterwards."""
    import shutil
    import tempfile
    scratch = scratch or tempfile.mkdtemp(prefix="landd-bus-")
    local_in = []
    for i, path in enumerate(chain["inputs"]):
        dst = os.path.join(scratch, f"in{i}.log")
        shutil.copyfile(path, dst)
        local_in.append(dst)
    params = os.path.join(scratch, "params")
    shutil.copyfile(chain["params"], params)
    rec_path = os.path.join(scratch, "recording.log")
    node_log = os.path.join(scratch, "node.txt")
    cmd = [node, "--iface", channel, "--vehicle", chain["vehicle"], "--params", params]
    with open(node_log, "w") as nl, open(rec_path, "w") as rf:
        dump = subprocess.Popen(_rt(["candump", "-L", "-r", str(8 << 20), channel]), stdout=rf,
                                stderr=subprocess.DEVNULL)
        proc = subprocess.Popen(_rt(cmd), stderr=nl, stdout=nl)
        try:
            if not _wait_for(node_log, "initial:", 60.0) or proc.poll() is not None:
                raise RuntimeError(f"{' '.join(cmd)} did not start: see {node_log}")
            time.sleep(settle_s)
            for path, name in zip(local_in, chain["names"]):
                t = time.monotonic()
                if player == "canplayer":
                    subprocess.run(_rt(["canplayer", "-I", path, f"{channel}=vcan0"]), check=True)
                else:
                    from .frames import play
                    play(read_data_frames(path), channel=channel, speed=1.0)
                print(f"bus: {name}: played in {time.monotonic() - t:.1f} s", file=log)
            time.sleep(tail_s)
        finally:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            time.sleep(0.5)
            dump.send_signal(signal.SIGINT)
            try:
                dump.wait(timeout=10)
            except subprocess.TimeoutExpired:
                dump.kill()
    rec = read_data_frames(rec_path)
    late, _ = pace(rec, local_in, chain.get("windows"))
    late_all, _ = pace(rec, local_in)
    print(f"bus: {chain['names'][0]}: playback up to {'?' if late_all is None else f'{late_all / 1000:.1f}'} ms "
          f"late overall", file=log)
    shutil.copyfile(rec_path, chain["recording"])
    shutil.copyfile(node_log, chain["node_log"])
    shutil.rmtree(scratch, ignore_errors=True)
    return late


def pace(recording, inputs, windows=None):
    """How far the played trigger frames strayed from the log's pace: (worst late, worst
    early) in µs, each input log relative to its own first frame (they are played one after
    the other), or (None, None) when frames were lost. windows: [(first, last)] trigger
    indices (over all inputs) to look at; default all."""
    sent = [[f.t_us for f in read_data_frames(path) if f.id == TRIGGER_ID] for path in inputs]
    seen = [f.t_us for f in recording if f.id == TRIGGER_ID]
    if not seen or len(seen) != sum(len(x) for x in sent):
        return None, None
    d, k = [], 0
    for seg in sent:
        if seg:
            w0, s0 = seen[k], seg[0]
            d.extend((seen[k + i] - w0) - (seg[i] - s0) for i in range(len(seg)))
            k += len(seg)
    if windows is not None:
        d = [d[i] for lo, hi in windows for i in range(max(lo, 0), min(hi, len(d) - 1) + 1)] or [0]
    return max(d), min(d)


def critical_windows(inputs, transitions_us, before_us=1_500_000, after_us=50_000):
    """Trigger indices within [t - before, t + after] of each transition (log time): the
    steps whose timing decides those transitions (every dwell is shorter than `before`)."""
    import bisect
    trig = [f.t_us for path in inputs for f in read_data_frames(path) if f.id == TRIGGER_ID]
    out = []
    for t in sorted(transitions_us):
        lo = bisect.bisect_left(trig, t - before_us)
        hi = bisect.bisect_right(trig, t + after_us) - 1
        if hi >= lo:
            out.append((lo, hi))
    return out


def to_log_time(recording, inputs):
    """The node's frames of a recording, in log time (see the module docstring)."""
    trig_log = [f.t_us for path in inputs for f in read_data_frames(path) if f.id == TRIGGER_ID]
    out, k, last_wall = [], -1, None
    sent_ids = {f.id for path in inputs[:1] for f in read_data_frames(path)}
    for f in recording:
        if f.id == TRIGGER_ID:
            k += 1
            last_wall = f.t_us
            continue
        if f.id in sent_ids or k < 0 or k >= len(trig_log):
            continue
        out.append(Frame(f.id, f.data, trig_log[k] + (f.t_us - last_wall), f.iface))
    return out, k + 1, len(trig_log)


def run_all(jobs, node, out, player="canplayer", tries=3, max_late_us=30_000, offline=None, codec=None):
    """jobs: [[(log, conv, dir)]] per chain (landtools replay); offline: {log name: tracks} of
    the offline run (their transitions say where the playback's pace matters). Returns
    ({log name: tracks}, {log name: worst playback lateness near a transition, µs, or None}).
    codec: decodes the node's frames (default: the checkout's spec and DBC). Needs a
    checkout: the node runs inside its scripts/with-vcan."""
    from . import agreement
    from ..codec import Codec
    root = str(checkout.clone())
    if not os.path.exists(node):
        raise RuntimeError(f"{node} not built: make node")
    spec = []
    for job in jobs:
        L0, conv0, d0 = job[0]
        inputs_ = [os.path.join(d, "inputs.log") for _, _, d in job]
        trans = []
        for L, conv, _ in job:
            for tr in (offline or {}).get(L.name, {}).values():
                trans += [t for t, _ in tr.changes(conv.grid.start_us, int(conv.grid.t[-1]))]
        spec.append({"names": [L.name for L, _, _ in job], "vehicle": conv0.profile.vehicle,
                     "params": os.path.join(d0, "inputs.params"),
                     "inputs": inputs_,
                     "windows": critical_windows(inputs_, trans) if offline is not None else None,
                     "recording": os.path.join(d0, "bus-recording.log"),
                     "node_log": os.path.join(d0, "bus-node.txt")})
    job_file = os.path.join(out, "bus-jobs.json")
    with open(job_file, "w") as f:
        json.dump({"node": node, "chains": spec, "player": player, "tries": tries, "max_late_us": max_late_us}, f,
                  indent=1)
    env = dict(os.environ)
    env["PYTHONPATH"] = PACKAGE_PARENT + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("LANDD_VCAN_RWDIRS", "")
    if os.path.abspath(out) != out or not os.path.abspath(out).startswith(root):
        env["LANDD_VCAN_RWDIRS"] = (env["LANDD_VCAN_RWDIRS"] + " " + os.path.abspath(out)).strip()
    cmd = [os.path.join(root, "scripts", "with-vcan"), sys.executable, "-m", "landtools.px4log.bus", job_file]
    r = subprocess.run(cmd, cwd=root, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"bus replay failed ({r.returncode}): {' '.join(cmd)}")
    codec = codec or Codec()
    results, paces = {}, {}
    for chain, job in zip(spec, jobs):
        rec = read_data_frames(chain["recording"])
        late, early = pace(rec, chain["inputs"], chain.get("windows"))
        if late is not None:
            print(f"bus: {chain['names'][0]}: playback pace near transitions: up to {late / 1000:.1f} ms late, "
                  f"{-early / 1000:.1f} ms early", file=sys.stderr)
        mapped, seen, expected = to_log_time(rec, chain["inputs"])
        if seen != expected:
            print(f"bus: {chain['names'][0]}: {seen} trigger frames recorded of {expected} sent", file=sys.stderr)
        for L, conv, d in job:
            mine = [f for f in mapped if conv.grid.t[0] <= f.t_us <= conv.grid.t[-1] + 1_000_000]
            candump.write_file(os.path.join(d, "bus.log"), mine)
            results[L.name] = agreement.our_tracks(mine, codec)
            paces[L.name] = late
    return results, paces


def main(argv=None):
    ap = argparse.ArgumentParser(description="play converted logs through the node on vcan0 (run inside scripts/with-vcan)")
    ap.add_argument("jobs")
    ap.add_argument("--channel", default="vcan0")
    ap.add_argument("--player", choices=("canplayer", "python"), default=None)
    a = ap.parse_args(argv)
    with open(a.jobs) as f:
        job = json.load(f)
    # A run whose playback stalled where it matters -- in the 1.5 s before one of the offline
    # run's transitions (the VM's vCPU descheduled on a busy host: frames then reach the node
    # late and in bursts) -- measures the host, not the node: it is repeated, up to `tries`
    # times, and the best-paced run kept; its pace is reported either way.
    for chain in job["chains"]:
        best = None
        for attempt in range(int(job.get("tries", 3))):
            late = play_chain(chain, job["node"], channel=a.channel, player=a.player or job.get("player", "canplayer"))
            ok = late is not None and late <= job.get("max_late_us", 30_000)
            print(f"bus: {chain['names'][0]}: run {attempt + 1}: playback up to "
                  f"{'?' if late is None else f'{late / 1000:.1f}'} ms late in the 1.5 s before a transition"
                  f"{'' if ok else ' (stalled)'}", file=sys.stderr)
            if late is not None and (best is None or late < best[0]):
                best = (late, attempt)
                for k in ("recording", "node_log"):
                    shutil.copyfile(chain[k], chain[k] + ".best")
            if ok:
                break
        if best is not None:
            for k in ("recording", "node_log"):
                os.replace(chain[k] + ".best", chain[k])
    return 0


if __name__ == "__main__":
    sys.exit(main())
