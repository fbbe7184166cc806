"""landtools/px4log/agreement.py, boot chaining, and the offline harness end to end (tools/replay.c) on
synthetic logs. The benchmark on ../shared/logs runs only when those logs and the built
harness exist (an extra check: nothing here depends on them)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from landtools import candump
from landtools.codec import Codec
from landtools.frame import Frame
from landtools.px4log import agreement, convert, params, synth
from landtools.px4log.ulog import Log, boots

import paths  # tests/common

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

REPLAY = os.path.join(ROOT, "build", "replay")
SHARED_LOGS = os.path.join(os.path.dirname(ROOT), "shared", "logs")
DBC = os.path.join(ROOT, "gen", "landd.dbc")


def need_replay():
    """Builds build/replay if it is not there (make test builds it first anyway)."""
    if not os.path.exists(REPLAY):
        r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
        assert r.returncode == 0, f"build/replay cannot be built: {r.stderr}"


# --- agreement ---------------------------------------------------------------------------------
def T(pairs):
    return agreement.Track(np.array([p[0] for p in pairs], dtype=np.int64), np.array([p[1] for p in pairs]))


def test_agreement_holds_values_between_samples():
    px4 = T([(0, 1), (1000, 0), (3000, 1)])
    ours = T([(0, 1), (1100, 0), (3000, 1)])
    assert agreement.agreement(px4, ours, 0, 4000) == pytest.approx(1 - 100 / 4000)
    assert agreement.agreement(px4, px4, 0, 4000) == 1.0


def test_matching_is_one_to_one_same_direction_closest_first():
    px4 = [(1000, 0), (5000, 1)]
    ours = [(990, 0), (1200, 0), (5030, 1), (9000, 0)]
    pairs, missed, extra = agreement.match(px4, ours, window_us=500)
    assert pairs == [(1000, 990, 0), (5000, 5030, 1)]
    assert missed == [] and extra == [(1200, 0), (9000, 0)]
    pairs, missed, extra = agreement.match([(1000, 1)], [(1010, 0)], window_us=500)
    assert pairs == [] and missed == [(1000, 1)] and extra == [(1010, 0)]


def test_our_tracks_from_land_state_frames():
    codec = Codec()
    ls = codec.msg["land_state"]

    def frame(t, landed):
        data = ls.encode({**{s.name: 0 for s in ls.signals},
                          "ground_contact": landed, "maybe_landed": landed, "landed": landed})
        return Frame(ls.frame_id, bytes(data), t)
    tr = agreement.our_tracks([frame(0, 1), frame(500, 0), Frame(0x100, bytes(8), 600)], codec)
    assert tr["landed"].changes(0, 10_000) == [(500, 0)]


# --- boots -----------------------------------------------------------------------------------
def test_logs_of_one_boot_are_chained_others_not(tmp_path):
    tl = synth.Timeline()
    a = synth.flight(str(tmp_path / "log_1_2023-6-14-11-00-00.ulg"), "1.14", t0_us=10_000_000, uuid="AB")
    # 60 s later in boot time, and 60 s later by the file name's clock: the same boot
    synth.flight(str(tmp_path / "log_2_2023-6-14-11-01-00.ulg"), "1.14", t0_us=70_000_000, uuid="AB")
    # a later boot time but the clock says it booted anew
    synth.flight(str(tmp_path / "log_3_2023-6-14-12-00-00.ulg"), "1.14", t0_us=90_000_000, uuid="AB")
    # another autopilot
    synth.flight(str(tmp_path / "log_4_2023-6-14-11-02-00.ulg"), "1.14", t0_us=130_000_000, uuid="CD")
    assert a is not None and tl is not None
    logs = [Log(str(p)) for p in sorted(tmp_path.glob("*.ulg"))]
    chains = [[L.name.split("_")[1] for L in c] for c in boots(logs)]
    assert ["1", "2"] in chains and ["3"] in chains and ["4"] in chains


# --- end to end ------------------------------------------------------------------------------
def run_offline(tmp_path, style, **kw):
    path = tmp_path / f"s{style}.ulg"
    tl = synth.flight(str(path), style, **kw)
    conv = convert.convert(str(path))
    d = tmp_path / style
    d.mkdir()
    candump.write_file(str(d / "in.log"), conv.frames)
    params.write_qgc(str(d / "in.params"), conv.params)
    r = subprocess.run([REPLAY, "--vehicle", conv.profile.vehicle, "--params", str(d / "in.params"), "-o",
                        str(d / "out.log"), "--csv", str(d / "out.csv"), str(d / "in.log")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    tracks = agreement.read_our_tracks(str(d / "out.log"))
    t0 = conv.grid.start_us
    return tl, conv, tracks, t0, d


def test_offline_replay_of_a_synthetic_1_14_flight(tmp_path):
    need_replay()
    tl, conv, tracks, t0, d = run_offline(tmp_path, "1.14")
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    takeoff, landing = [(t - t0) / 1e6 for t, _ in ch]
    # take-off: thrust passes the minimum-thrust limit (0.12 + 0.1 * 0.38) during the spool-up
    assert tl.spool < takeoff < tl.liftoff
    # landing: with the hover-thrust estimate (0.5) in use, low thrust is 0.12 + 0.6 * 0.38 =
    # 0.348, which the thrust ramp (0.5 -> 0.05 in 0.5 s) passes 0.169 s after touchdown;
    # then three stages of LNDMC_TRIG_TIME / 3, each ending on the first 9 ms step after it
    late = landing - (tl.touchdown + 0.5 * (0.5 - 0.348) / 0.45 + 1.0)
    assert 0.0 <= late <= 4 * 0.009
    # the harness stepped on every trigger and wrote the first step and every change
    lines = (d / "out.csv").read_text().splitlines()
    assert lines[0] == "t_us,states,conditions,lost_groups" and len(lines) > 3


def test_offline_replay_of_a_synthetic_1_9_flight_is_exclusive(tmp_path):
    need_replay()
    tl, conv, tracks, t0, d = run_offline(tmp_path, "1.9", period_us=4000)
    assert conv.profile.vehicle == "mc_px4v1_9"
    grid = np.arange(t0, t0 + int(tl.end * 1e6), 10_000)
    on = sum(tracks[s].at(grid) for s in ("landed", "maybe_landed", "ground_contact", "freefall"))
    assert on.max() <= 1  # PX4 <= 1.9: one state at a time
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    landing = (ch[1][0] - t0) / 1e6
    # descend intent (0.7 >= 0.9 * 0.7) and no vertical movement at touchdown: ground contact
    # after 0.35 s, maybe landed 0.25 s and landed 0.3 s later, each read a 50 Hz step after
    # the stage before it rose (PX4 <= 1.10 updated the stages last to first)
    late = landing - (tl.touchdown + 0.35 + 0.25 + 0.3 + 2 * 0.02)
    assert 0.0 <= late <= 3 * 0.02


def test_offline_replay_of_a_synthetic_1_10_flight_publishes_every_flag(tmp_path):
    """PX4 1.10 (mc_px4v1_10): 1.9's 50 Hz timer and stage times, every flag published."""
    need_replay()
    tl, conv, tracks, t0, d = run_offline(tmp_path, "1.10", period_us=4000)
    assert conv.profile.vehicle == "mc_px4v1_10" and conv.grid.kind == "fixed"
    end = t0 + int(tl.end * 1e6) - 100_000
    assert all(tracks[s].at(np.array([end]))[0] == 1 for s in ("landed", "maybe_landed", "ground_contact"))
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    late = (ch[1][0] - t0) / 1e6 - (tl.touchdown + 0.35 + 0.25 + 0.3 + 2 * 0.02)
    assert 0.0 <= late <= 3 * 0.02


def _bare_log(path, topics):
    from landtools.px4log.ulogwriter import ULogWriter
    w = ULogWriter(1_000_000)
    w.info("ver_sw_release", 0x010E00FF, "uint32_t")
    w.info("sys_name", "PX4")
    for name, fields, rows in topics:
        w.topic(name, fields)
        for r in rows:
            w.data(name, r)
    return w.save(str(path))


def test_logs_that_cannot_be_replayed_get_a_reason_and_the_run_goes_on(tmp_path):
    need_replay()
    logs = tmp_path / "logs"
    logs.mkdir()
    synth.flight(str(logs / "good.ulg"), "1.14")
    ld = [("uint64_t", "timestamp"), ("bool", "landed")]
    _bare_log(logs / "no_lpos.ulg", [("vehicle_land_detected", ld, [{"timestamp": 2_000_000, "landed": True}])])
    lp = [("uint64_t", "timestamp"), ("float", "vz")]
    _bare_log(logs / "no_ld.ulg", [("vehicle_local_position", lp,
                                    [{"timestamp": 1_000_000 + 10_000 * i, "vz": 0.0} for i in range(50)])])
    (logs / "junk.ulg").write_bytes(b"not a ulog at all")
    out = tmp_path / "r.json"
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--no-png", "--out", str(tmp_path / "o"),
                        "--json", str(out), str(logs)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = {ln.split()[0]: ln for ln in r.stdout.splitlines() if ln.split()}
    assert "not replayed: no vehicle_local_position" in rows["no_lpos"]
    assert "not replayed: no vehicle_land_detected" in rows["no_ld"]
    assert "not replayed: not a readable ULog" in rows["junk"]
    res = json.loads(out.read_text())
    # the others did not stop it: the good flight was replayed (its take-off and landing)
    assert [v for _, v in res["good"]["offline"]["states"]["landed"]["our_transitions"]] == [0, 1]
    assert set(res) == {"good", "no_lpos", "no_ld", "junk"}
    # progress as it goes: a line for each log read (or not), and for each one replayed
    said = [ln for ln in r.stderr.splitlines() if ln.startswith("landtools replay: [")]
    assert {ln.split("] ")[1].split(":")[0] for ln in said} == {"good", "no_lpos", "no_ld", "junk"}, r.stderr
    assert any(ln.endswith("good: replayed offline") for ln in said), r.stderr


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_check_fails_when_a_log_could_not_be_replayed(tmp_path):
    """--check holds the targets on every log: a log left out (damaged, missing) fails it,
    rather than leaving the good ones to pass it alone."""
    need_replay()
    logs = tmp_path / "logs"
    logs.mkdir()
    cmd = [sys.executable, "-m", "landtools", "replay", "--check", "--no-png", "--out", str(tmp_path / "o")]
    # A flight that meets the targets alone: its recorded landed is what landd makes of it.
    synth.flight(str(logs / "good.ulg"), "1.14")
    js = tmp_path / "first.json"
    subprocess.run(cmd + ["--json", str(js), str(logs)], capture_output=True, text=True, timeout=300)
    states = json.loads(js.read_text())["good"]["offline"]["states"]
    t0_us = 10_000_000  # synth.flight's default start; expected is in seconds from it
    ours = {s: [(0.0, True)] + [((t - t0_us) / 1e6, bool(v)) for t, v in states[s]["our_transitions"]]
            for s in ("landed", "maybe_landed", "ground_contact")}
    synth.flight(str(logs / "good.ulg"), "1.14", expected=ours.pop("landed"), stages=ours)
    r = subprocess.run(cmd + [str(logs)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "): met" in r.stdout, r.stdout + r.stderr
    (logs / "junk.ulg").write_bytes(b"not a ulog at all")
    r = subprocess.run(cmd + [str(logs)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "NOT met (1 of 2 logs not replayed)" in r.stdout, r.stdout
    r = subprocess.run(cmd + [str(tmp_path / "no-such.ulg")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "not replayed" in r.stdout, r.stdout + r.stderr


def test_harness_refuses_a_negative_time(tmp_path):
    """A signed time in an input log is an error, not a clock near 2^64 that the backup timer
    then steps towards for ever."""
    need_replay()
    p = tmp_path / "neg.log"
    p.write_text("(-000000001.500000) vcan0 100#0000000000000000\n")
    r = subprocess.run([REPLAY, "--vehicle", "mc", "-o", str(tmp_path / "o.log"), str(p)],
                       capture_output=True, text=True, timeout=20)
    assert r.returncode != 0 and f"{p}:1: timestamp" in r.stderr, r.stderr


# --- the benchmark (extra check, only where the shared logs are) -----------------------------------
@pytest.mark.slow  # make check leaves it out; make test runs it
def test_benchmark_on_shared_logs(tmp_path):
    paths.px4_logs(SHARED_LOGS)
    need_replay()
    out = tmp_path / "results.json"
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--no-png", "--out",
                        str(tmp_path), "--json", str(out), SHARED_LOGS], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    res = json.loads(out.read_text())
    offs = []
    for name, x in res.items():
        st = x["offline"]["states"]
        assert st["landed"]["agree"] >= 0.998, name
        assert st["maybe_landed"]["agree"] >= 0.998, name
        assert st["ground_contact"]["agree"] >= 0.993, name
        assert not st["landed"]["missed"] and not st["landed"]["extra"], name
        offs += [m["offset_ms"] for m in st["landed"]["matched"]]
    assert abs(np.median(offs)) <= 20 and np.mean(np.abs(offs) <= 40) >= 0.9


# --- the bus path's bookkeeping (no bus needed) ----------------------------------------------
def test_bus_recording_is_mapped_back_to_log_time(tmp_path):
    from landtools.px4log import bus
    sent = [Frame(0x100, bytes(8), 1_000_000 + 10_000 * k) for k in range(5)]
    candump.write_file(str(tmp_path / "in.log"), sent)
    wall = 50_000_000
    rec = []
    for k, f in enumerate(sent):
        late = 3000 if k == 3 else 0   # the fourth trigger played 3 ms late
        rec.append(Frame(0x100, bytes(8), wall + 10_000 * k + late))
        if k == 2:                     # the node answers 400 µs after the third trigger
            rec.append(Frame(0x180, bytes(8), wall + 10_000 * k + 400))
    mapped, seen, expected = bus.to_log_time(rec, [str(tmp_path / "in.log")])
    assert (seen, expected) == (5, 5)
    assert [(f.t_us, f.id) for f in mapped] == [(1_020_400, 0x180)]
    late, early = bus.pace(rec, [str(tmp_path / "in.log")])
    assert (late, early) == (3000, 0)
    w = bus.critical_windows([str(tmp_path / "in.log")], [1_040_000], before_us=15_000, after_us=0)
    assert w == [(3, 4)] and bus.pace(rec, [str(tmp_path / "in.log")], w)[0] == 3000
    assert bus.pace(rec[:-1], [str(tmp_path / "in.log")]) == (None, None)  # a trigger lost


# --- per-log targets from a logs folder's README ------------------------------------------------
def test_readme_targets_are_read_and_checked(tmp_path):
    from landtools.commands import replay
    readme = tmp_path / "README.md"
    readme.write_text(
        "| file | source | hardware | PX4 | what | vehicle | model: landed / maybe / gc % | PX4 landed transitions |\n"
        "|---|---|---|---|---|---|---|---|\n"
        "| `a.ulg` | x | FMU | 1.13.1 | hop | mc | 99.69 / 99.71 / 99.71 | 2 |\n"
        "| `b.ulg` | x | FMU | 1.14.0 | hop | mc | 99.50 / 99.50 / 99.50 | 2 |\n"
        "| `c.ulg` | x | FMU | 1.13.3 | plane | fw | — | 2 |\n")
    t = replay.read_targets(str(readme))
    assert t["a"] == {"vehicle": "mc", "model": (99.69, 99.71, 99.71), "transitions": 2}
    assert t["c"]["model"] is None and t["c"]["transitions"] == 2

    def result(agree, px4, pairs, missed=(), extra=()):
        ld = agreement.StateResult("landed", agree, list(px4), [], list(pairs), list(missed), list(extra))
        return {"offline": agreement.Result("x", 0, 1, {"landed": ld})}
    tr = [(1, 0), (2, 1)]
    pairs = [(1, 1, 0), (2, 2, 1)]
    import io
    out = io.StringIO()
    # a: 99.50 >= 99.69 - 0.2 and both matched; c (fw, no model figure): its transitions only
    assert replay.check_targets({"a": result(0.9950, tr, pairs), "c": result(0.5, tr, pairs)},
                                {k: t[k] for k in ("a", "c")}, out)
    assert "landed 50.00 % (fw: no model figure)" in out.getvalue()
    assert not replay.check_targets({"c": result(0.999, tr, pairs[:1], missed=[tr[1]])}, {"c": t["c"]},
                                    io.StringIO())
    # b: 0.01 point too low; a: a landed transition missed
    assert not replay.check_targets({"b": result(0.9929, tr, pairs)}, {"b": t["b"]}, io.StringIO())
    assert not replay.check_targets({"a": result(0.9990, tr, pairs[:1], missed=[tr[1]])}, {"a": t["a"]},
                                    io.StringIO())
    # a log the README lists that could not be replayed is a miss
    assert not replay.check_targets({}, {"a": t["a"]}, io.StringIO(), skipped={"a": "no vehicle_local_position"})


def test_floors_hold_an_explained_miss_and_still_fail_a_regression(tmp_path):
    from landtools.commands import replay
    import io
    floors = tmp_path / "floors.yaml"
    floors.write_text("b:\n  landed: 99.10\n  missed: 1\n  reason: explained\n  plot: timeline.png\n")
    fl = replay.read_floors(str(floors))
    assert fl["b"] == {"landed": 99.10, "missed": 1, "extra": 0, "reason": "explained", "plot": "timeline.png"}
    t = {"b": {"vehicle": "mc", "model": (99.5, 99.5, 99.5), "transitions": 2}}
    tr = [(1, 0), (2, 1)]

    def result(agree, pairs, missed=(), plot=True):
        d = tmp_path / ("with" if plot else "without")
        d.mkdir(exist_ok=True)
        if plot:
            (d / "timeline.png").write_bytes(b"png")
        ld = agreement.StateResult("landed", agree, list(tr), [], list(pairs), list(missed), [])
        return {"offline": agreement.Result("x", 0, 1, {"landed": ld}), "dir": str(d)}
    one = [(1, 1, 0)]
    out = io.StringIO()
    assert replay.check_targets({"b": result(0.9912, one, [tr[1]])}, t, out, floors=fl, results_dir=str(tmp_path))
    assert "met at its floor" in out.getvalue() and "explained" in out.getvalue()
    # below the floor, one more transition missed, or no plot written: fails
    assert not replay.check_targets({"b": result(0.9905, one, [tr[1]])}, t, io.StringIO(), floors=fl,
                                    results_dir=str(tmp_path))
    assert not replay.check_targets({"b": result(0.9912, [], tr)}, t, io.StringIO(), floors=fl,
                                    results_dir=str(tmp_path))
    assert not replay.check_targets({"b": result(0.9912, one, [tr[1]], plot=False)}, t, io.StringIO(),
                                    floors=fl, results_dir=str(tmp_path))
    # a floor without a reason, or for a log the README does not list, is refused
    (tmp_path / "bad.yaml").write_text("b:\n  landed: 99\n")
    with pytest.raises(ValueError):
        replay.read_floors(str(tmp_path / "bad.yaml"))
    assert not replay.check_targets({}, {}, io.StringIO(), floors=fl)


def test_the_shipped_floors_file_reads():
    from landtools.commands import replay
    fl = replay.read_floors(os.path.join(ROOT, "tools", "replay-floors.yaml"))
    assert fl and all(v["reason"] and v["plot"].endswith(".png") for v in fl.values())


def test_offline_replay_of_a_synthetic_1_11_flight_holds_ground_contact_through_the_idle_setpoint(tmp_path):
    """PX4 1.11's position controller answers ground contact with a setpoint of vz NaN and a
    100 m/s^2 downward acceleration, which its detector took as a commanded descent: ground
    contact must hold through it and the landing run on (without that, ground contact is
    lost 0.05 s after it rose and landed waits for the disarm)."""
    need_replay()
    tl, conv, tracks, t0, d = run_offline(tmp_path, "1.11")
    assert conv.profile.vehicle == "mc_px4v1_11" and conv.grid.kind == "lpos"
    assert "acceleration[2] >= 100" in conv.sources["vz_setpoint"]
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    gc = tracks["ground_contact"].changes(t0 + int(tl.descend * 1e6), t0 + int(tl.end * 1e6))
    assert [v for _, v in gc] == [1]   # found once at touchdown, never lost again
    # low thrust (0.12 + 0.3 * 0.38 = 0.234) 0.296 s into the thrust ramp after touchdown, then
    # 1.11's fixed stages: ground contact 0.35 s, maybe landed 0.25 s, landed 0.3 s
    late = (ch[1][0] - t0) / 1e6 - (tl.touchdown + 0.5 * (0.5 - 0.234) / 0.45 + 0.35 + 0.25 + 0.3)
    assert -0.02 <= late <= 4 * 0.009


def test_a_1_12_log_without_actuator_controls_takes_the_thrust_from_the_rates_setpoint(tmp_path):
    """PX4 1.12's logger did not always log actuator_controls_0: the thrust comes from the next
    topic that carries the same command, the conversion says which, and the flight lands."""
    need_replay()
    tl, conv, tracks, t0, d = run_offline(tmp_path, "1.12", omit=("actuator_controls_0",))
    assert conv.profile.vehicle == "mc_px4v1_12"
    assert conv.sources["thrust"].startswith("-vehicle_rates_setpoint.thrust_body[2]")
    assert any("actuator_controls_0" in n and "not in the log" in n for n in conv.notes)
    assert conv.warnings == []
    ch = tracks["landed"].changes(t0, t0 + int(tl.end * 1e6))
    assert [v for _, v in ch] == [0, 1]
    assert tl.touchdown < (ch[1][0] - t0) / 1e6 < tl.touchdown + 1.5


def test_an_input_the_log_lacks_is_a_warning_in_the_table_and_inputs_json(tmp_path):
    """No thrust topic at all: the row's figure comes with "thrust missing for 100 % of the
    flight", in the table and in inputs.json; a log with every input has no warning."""
    need_replay()
    logs = tmp_path / "logs"
    logs.mkdir()
    synth.flight(str(logs / "no_thrust.ulg"), "1.12",
                 omit=("actuator_controls_0", "vehicle_rates_setpoint"))
    synth.flight(str(logs / "whole.ulg"), "1.12")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--out", str(out), "--replay", REPLAY,
                        str(logs)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode in (0, 1), r.stderr
    lines = r.stdout.splitlines()
    row = next(i for i, x in enumerate(lines) if x.startswith("no_thrust"))
    assert "warning: thrust (thrust_status) missing for 100 % of the flight" in lines[row + 1]
    assert not any("warning:" in x for x in lines[next(i for i, x in enumerate(lines) if x.startswith("whole")):][:2])
    meta = json.loads((out / "logs" / "no_thrust" / "inputs.json").read_text())
    assert any(w.startswith("thrust (thrust_status) missing for 100 %") for w in meta["warnings"])
    assert json.loads((out / "logs" / "whole" / "inputs.json").read_text())["warnings"] == []


def test_stock_bus_targets_judge_multicopters_and_report_the_rest(tmp_path):
    """--transport dronecan --check: a multicopter log needs landed >= 99 % and every PX4
    landed transition; a fixed-wing log is reported, never a miss; a log not replayed is one;
    a floor holds an explained miss and still fails a regression."""
    from landtools.commands import replay
    import io
    tr = [(1, 0), (2, 1)]

    class Conv:
        def __init__(self, vehicle):
            self.vehicle = vehicle

        def meta(self):
            return {"vehicle": self.vehicle}

    def result(vehicle, agree, pairs, missed=()):
        (tmp_path / "timeline.png").write_bytes(b"png")
        ld = agreement.StateResult("landed", agree, list(tr), [], list(pairs), list(missed), [])
        return {"offline": agreement.Result("x", 0, 1, {"landed": ld}), "conv": Conv(vehicle), "dir": str(tmp_path)}

    both = [(1, 1, 0), (2, 2, 1)]

    def check(results, skipped=None, floors=None):
        out = io.StringIO()
        ok = replay.check_targets(results, replay.stock_bus_targets(results, skipped), out, skipped, floors,
                                  str(tmp_path), title=replay.STOCK_TITLE, label="stock")
        return ok, out.getvalue()

    ok, text = check({"a": result("mc_px4v1_11", 0.9901, both), "f": result("fw", 0.5, [], missed=tr)})
    assert ok and "reported (fw: not a target)" in text, text
    assert not check({"a": result("mc", 0.9899, both)})[0]
    assert not check({"a": result("mc", 0.9990, both[:1], missed=tr[1:])})[0]
    assert not check({}, skipped={"a": "no vehicle_local_position"})[0]
    fl = {"a": {"landed": 98.50, "missed": 1, "extra": 0, "reason": "1 Hz GNSS", "plot": "timeline.png"}}
    ok, text = check({"a": result("mc", 0.9860, both[:1], missed=tr[1:])}, floors=fl)
    assert ok and "met at its floor" in text and "1 Hz GNSS" in text, text
    assert not check({"a": result("mc", 0.9840, both[:1], missed=tr[1:])}, floors=fl)[0]
    assert not check({"b": result("mc", 0.9990, both)}, floors=fl)[0]     # a floor for a log not replayed


@pytest.mark.parametrize("args, said", [
    (["--transport", "dronecan", "--targets", "README.md"], "--targets are a README's figures"),
    (["--floors", "floors.yaml"], "--floors goes with --targets"),
    (["--check", "--floors", "floors.yaml"], "--floors goes with --targets"),   # classic: no stock target
])
def test_targets_and_floors_refused_where_they_would_judge_nothing(tmp_path, args, said):
    """The README's targets are figures for landd's own frames, and a floor lowers a target:
    without one to lower it would be read and silently ignored. Refused before any log is read."""
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--no-png", "--out", str(tmp_path / "o"),
                        *args, str(tmp_path / "none.ulg")], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and said in r.stderr, r.stdout + r.stderr
