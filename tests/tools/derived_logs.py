"""PX4 logs derived from ../shared/logs-generations for cases no shared log shows: the same
flight with topics left out, as a logger profile that did not log them
(make test-replay-generations; docs/replay.md "Results on ../shared/logs-generations").

python3 tests/tools/derived_logs.py LOGS_GEN OUT_DIR: replays each case and the log it comes
from, and fails unless the derived one agrees with PX4 as its original does."""
import json
import os
import subprocess
import sys

from pyulog import ULog

# (the log in LOGS_GEN, topics left out, what the case shows)
CASES = (
    ("mengchaoheng_PX4_ulog_plottools_test3", ("actuator_controls_0",),
     "a 1.12-1.13 log without the thrust its detector read: the thrust from vehicle_rates_setpoint"),
    ("SkyRats_SkyanalysisTools_log_29_2021-7-9-16-25-06", ("actuator_controls_0",),
     "a 1.11 log without it"),
)
# The derived log may lose at most this much landed agreement against its original (points):
# the fallback topic carries the same command, a few ms earlier.
MAX_LOSS_POINTS = 0.05


def strip(src, dst, topics):
    u = ULog(src)
    u._data_list = [d for d in u.data_list if d.name not in topics]  # pyulog writes what it holds
    u.write_ulog(dst)


def replay(logs, out, root):
    js = os.path.join(out, "results.json")
    os.makedirs(out, exist_ok=True)
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--out", out, "--json", js, *logs],
                       cwd=root, capture_output=True, text=True)
    if r.returncode not in (0, 1) or not os.path.exists(js):
        sys.exit(f"derived_logs: replay failed: {r.stderr.strip()}")
    with open(js) as f:
        return json.load(f)


def main(argv):
    logs_gen, out = argv
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    os.makedirs(out, exist_ok=True)
    paths = []
    for name, topics, _ in CASES:
        dst = os.path.join(out, f"{name}_without_{'_'.join(topics)}.ulg")
        strip(os.path.join(logs_gen, name + ".ulg"), dst, topics)
        paths += [os.path.join(logs_gen, name + ".ulg"), dst]
    res = replay(paths, os.path.join(out, "results"), root)
    bad = 0
    for name, topics, what in CASES:
        a = res[name]["offline"]["states"]["landed"]
        d_name = f"{name}_without_{'_'.join(topics)}"
        d = res[d_name]["offline"]["states"]["landed"]
        warn = res[d_name]["meta"]["warnings"]
        ok = (d["agree"] >= a["agree"] - MAX_LOSS_POINTS / 100 and len(d["matched"]) == len(a["matched"])
              and len(d["our_transitions"]) == len(a["our_transitions"]) and not warn)
        bad += not ok
        print(f"  {d_name[:60]:60s} {'met' if ok else 'NOT MET'}: landed {100 * d['agree']:.2f} % "
              f"(with the topic {100 * a['agree']:.2f} %), transitions {len(d['matched'])}/{len(d['px4_transitions'])} "
              f"matched, {len(d['our_transitions']) - len(d['matched'])} extra; thrust from "
              f"{res[d_name]['meta']['sources'].get('thrust')}{'; warnings: ' + '; '.join(warn) if warn else ''} ({what})")
    print(f"derived logs: {'met' if not bad else 'NOT met'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
