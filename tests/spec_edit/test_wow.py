"""The worked example of docs/adding-a-sensor.md, flown on the offline harness.

tests/spec_edit/wow_edit.py applies the document's edits (a weight-on-wheels switch as the
optional input group landing_gear, frame 0x106, the condition wow_or_unknown in the
multicopter's ground contact) to a copy of spec/ in build/spec-edit; `make
test-spec-edit` regenerates that copy's gen/ and builds its node there (this test runs
make for what is missing). Then one scripted flight (landtools flight "normal", take-off,
hover, descent, touchdown, 5 s armed on the ground) goes through the edited node's
build/replay three ways:
  - switch open throughout the flight: ground contact is held off, so no landing, no disarm;
  - switch closed on the ground, open in the air: lands and disarms;
  - no landing_gear frame at all (the group is optional): the same states at the same
    times, and the same disarm, as the shipped detector (build/replay) on the same log.
"""
import csv
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

from landtools import flight, spec as landspec
from landtools.codec import Codec
from landtools.frame import Frame

BUILD = Path(os.environ.get("BUILD", ROOT / "build"))
EDIT = BUILD / "spec-edit"
LANDING_GEAR_ID = 0x106     # the document's frame
DISARM_ID = 0x181           # spec/frames.yaml disarm
GC, LANDED = 1 << 0, 1 << 2  # spec/landd.yaml outputs.states order


@pytest.fixture(scope="module")
def replays():
    make = ["make", "--no-print-directory", f"BUILD={BUILD}"]
    subprocess.run(make + ["spec-edit-gen", f"{BUILD}/replay"], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    subprocess.run(make[:2] + [f"GEN={EDIT}/gen", f"BUILD={EDIT}/build", f"{EDIT}/build/replay"], cwd=ROOT,
                   check=True, stdout=subprocess.DEVNULL)
    return BUILD / "replay", EDIT / "build" / "replay"


@pytest.fixture(scope="module")
def flight_log():
    codec = Codec(landspec.load(EDIT / "gen" / "landd.dbc", EDIT / "spec"))
    assert "landing_gear" in codec.spec.input_frames, "the edited spec has no landing_gear frame: wow_edit.py did not apply"
    return flight.build("normal", 1.0, codec), codec


def log_with_switch(sched, codec, wow):
    """The flight as a candump log; wow(t) -> 0/1 for a landing_gear frame every 100 ms, or
    None for no such frame."""
    out = io.StringIO()
    for k, tk in enumerate(sched.ticks):
        frames = list(tk.frames)
        w = wow(tk.t)
        if w is not None and k % 10 == 0:
            data = codec.encode("landing_gear", {"wow": w})
            frames.insert(0, Frame(LANDING_GEAR_ID, data, name="landing_gear"))
        for j, f in enumerate(frames):
            out.write(flight.format_log_line(tk.t + j * 1e-6, "vcan0", f) + "\n")
    return out.getvalue()


def replay(binary, log_text, tmp_path, name):
    src, csv_out, frames_out = tmp_path / f"{name}.log", tmp_path / f"{name}.csv", tmp_path / f"{name}.out"
    src.write_text(log_text)
    subprocess.run([str(binary), "--csv", str(csv_out), "-o", str(frames_out), str(src)], check=True)
    rows = [(int(r["t_us"]), int(r["states"], 0), int(r["conditions"], 0))
            for r in csv.DictReader(csv_out.read_text().splitlines())]
    disarms = [line for line in frames_out.read_text().splitlines() if f" {DISARM_ID:03X}#" in line]
    return rows, disarms


def landed_at(rows, after_us):
    return next((t for t, s, _ in rows if t >= after_us and s & LANDED), None)


def test_switch_open_holds_off_ground_contact(replays, flight_log, tmp_path):
    sched, codec = flight_log
    _, edited = replays
    takeoff = sched.events["takeoff"]
    rows, disarms = replay(edited, log_with_switch(sched, codec, lambda t: 1 if t < takeoff else 0), tmp_path,
                           "open")
    # From touchdown until the pilot disarms (the flight's last phase; disarmed is ground
    # contact whatever the switch says): 5 s armed on the ground, never in ground contact.
    touchdown, disarmed = int(sched.events["touchdown"] * 1e6), int(sched.events["disarmed"] * 1e6)
    in_air = [s for t, s, _ in rows if int(takeoff * 1e6) < t < disarmed]
    assert in_air and not any(s & (GC | LANDED) for s in in_air)
    state_at_touchdown = [s for t, s, _ in rows if t <= touchdown][-1]
    assert not state_at_touchdown & GC
    assert disarms == []


def test_switch_closed_lets_ground_contact_through(replays, flight_log, tmp_path):
    sched, codec = flight_log
    _, edited = replays
    takeoff, touchdown = sched.events["takeoff"], sched.events["touchdown"]
    wow = lambda t: 1 if (t < takeoff or t >= touchdown) else 0  # noqa: E731
    rows, disarms = replay(edited, log_with_switch(sched, codec, wow), tmp_path, "closed")
    t_landed = landed_at(rows, int(touchdown * 1e6))
    assert t_landed is not None and t_landed < sched.events["disarmed"] * 1e6
    assert not any(s & LANDED for t, s, _ in rows if takeoff * 1e6 < t < touchdown * 1e6)
    assert len(disarms) == 1


def test_switch_absent_behaves_like_the_shipped_detector(replays, flight_log, tmp_path):
    sched, codec = flight_log
    shipped, edited = replays
    text = log_with_switch(sched, codec, lambda t: None)
    rows_e, disarms_e = replay(edited, text, tmp_path, "absent")
    rows_s, disarms_s = replay(shipped, text, tmp_path, "shipped")
    assert [(t, s) for t, s, _ in rows_e] == [(t, s) for t, s, _ in rows_s]
    assert len(rows_s) > 3 and landed_at(rows_s, int(sched.events["touchdown"] * 1e6)) is not None
    # The disarm frame's payload (reason, counter) and time are the same.
    assert disarms_e == disarms_s and len(disarms_s) == 1
    # The new condition reads "holds" (on_lost: true) all along: the reported bit is set.
    wow_bit = 1 << 7  # spec/landd.yaml outputs.conditions: wow_or_unknown appended 8th
    assert all(c & wow_bit for _, _, c in rows_e)


def test_the_dbc_and_frame_table_show_what_the_document_says(replays):
    import cantools
    db = cantools.database.load_file(str(EDIT / "gen" / "landd.dbc"), strict=True)
    lg = db.get_message_by_frame_id(LANDING_GEAR_ID)
    assert lg.name == "landing_gear" and lg.length == 1 and lg.senders == ["flight_controller"]
    assert "Optional (spec/inputs.yaml): may be absent" in lg.comment
    ls = db.get_message_by_name("land_state")
    bits = {s.name: s.start for s in ls.signals}
    assert (bits["wow_or_unknown"], bits["lost_landing_gear"], bits["waits_landing_gear"]) == (15, 30, 46)
    assert ls.get_signal_by_name("waits_landing_gear").comment.startswith("never set: landing_gear is an optional")
    assert ls.get_signal_by_name("waits_distance").comment.startswith("auto-disarm waits for required input group")
    md = (EDIT / "gen" / "frames.md").read_text()
    assert "| [landing_gear](#landing_gear) | 0x106 | 1 | 100 ms | in (to landd) | - |" in md
    assert "bit 6 landing_gear (optional)" in md


# ---- the same edit with the group required (wow_edit.py --required) ---------------------
REQ = BUILD / "spec-edit-required"


@pytest.fixture(scope="module")
def required():
    """The required variant's replay and codec (make spec-edit-gen made its copy and gen/)."""
    subprocess.run(["make", "--no-print-directory", f"BUILD={BUILD}", "spec-edit-gen"], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run(["make", "--no-print-directory", f"GEN={REQ}/gen", f"BUILD={REQ}/build", f"{REQ}/build/replay"],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    codec = Codec(landspec.load(REQ / "gen" / "landd.dbc", REQ / "spec"))
    assert "Optional" not in (codec.spec.db.get_message_by_frame_id(LANDING_GEAR_ID).comment or ""), \
        "wow_edit.py --required left the group optional"
    return REQ / "build" / "replay", codec


def _monitor_end(codec, tmp_path, log_text, replay_bin, name):
    """landmon's view of the replayed node's frames at the end of the flight."""
    from landtools import candump, monitor
    rows, disarms = replay(replay_bin, log_text, tmp_path, name)
    m = monitor.Monitor(codec.spec)
    with open(tmp_path / f"{name}.out") as f:
        for fr in candump.read(f):
            m.feed(fr.t_us / 1e6, fr.id, fr.data)
    return rows, disarms, m.view(rows[-1][0] / 1e6)


def test_required_switch_absent_turns_auto_disarm_off_and_says_so(required, tmp_path):
    binary, codec = required
    sched = flight.build("normal", 1.0, codec)
    rows, disarms, view = _monitor_end(codec, tmp_path, log_with_switch(sched, codec, lambda t: None), binary,
                                       "req-absent")
    # The detector itself still lands (wow_or_unknown holds while the switch is lost), but
    # the node never counted a take-off: no disarm frame, and land_state says why.
    assert landed_at(rows, int(sched.events["touchdown"] * 1e6)) is not None
    assert disarms == []
    assert view.disarm_waits == ["landing_gear"]
    from landtools import monitor
    assert "auto-disarm waits for: landing_gear (required" in monitor.render(view)


def test_required_switch_present_lets_auto_disarm_through(required, tmp_path):
    binary, codec = required
    sched = flight.build("normal", 1.0, codec)
    takeoff, touchdown = sched.events["takeoff"], sched.events["touchdown"]
    wow = lambda t: 1 if (t < takeoff or t >= touchdown) else 0  # noqa: E731
    rows, disarms, view = _monitor_end(codec, tmp_path, log_with_switch(sched, codec, wow), binary, "req-present")
    assert len(disarms) == 1
    assert view.disarm_waits == []
