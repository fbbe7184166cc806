"""The ULog -> CAN converter (landtools ulog2can, landtools/px4log/) on small logs these tests
write themselves (landtools/px4log/ulogwriter.py, synth.py); never on ../shared/logs."""
import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from landtools import candump
from landtools.frame import Frame
from landtools.px4log import convert, frames, inputs, params, profiles, synth
from landtools.px4log.ulog import Log, Version, parse_release
from small_ulog import small_log  # tests/common

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

DBC = os.path.join(ROOT, "gen", "landd.dbc")


@pytest.fixture(scope="module")
def codec():
    return frames.Encoders()


# --- versions and profiles ------------------------------------------------------------------
def test_release_word_is_decoded():
    v = parse_release(0x010E0080)
    assert (v.major, v.minor, v.patch) == (1, 14, 0) and str(v) == "1.14.0-beta"
    assert str(parse_release(0x010802FF)) == "1.8.2"


@pytest.mark.parametrize("version,vehicle,warn", [
    ((1, 15, 0), "mc", False), ((1, 14, 3), "mc", False), ((1, 9, 0), "mc_px4v1_9", False),
    ((1, 8, 2), "mc_px4v1_9", False), ((1, 12, 3), "mc_px4v1_12", False), ((1, 13, 3), "mc_px4v1_12", False),
    ((1, 11, 2), "mc_px4v1_11", False), ((1, 10, 1), "mc_px4v1_10", False), ((1, 7, 0), "mc_px4v1_9", True)])
def test_profile_follows_the_version(version, vehicle, warn):
    p, w = profiles.choose(Version(*version))
    assert p.vehicle == vehicle
    assert (w is not None) == warn


def test_every_profile_vehicle_is_in_the_spec():
    import yaml
    names = set()
    vdir = os.path.join(ROOT, "spec", "vehicles")
    for f in os.listdir(vdir):
        with open(os.path.join(vdir, f)) as fh:
            names.add(yaml.safe_load(fh)["vehicle"])
    for p in profiles.PROFILES:
        assert p.vehicle in names, p
    for v in list(profiles.VTOL_BY_BASE.values()) + ["fw"]:
        assert v in names, v


# --- topic and field renames -----------------------------------------------------------------
LPOS = [("uint64_t", "timestamp"), ("float", "vx"), ("float", "vy"), ("float", "vz"), ("float", "z_deriv"),
        ("bool", "v_xy_valid"), ("bool", "v_z_valid"), ("bool", "z_valid")]


def lpos_rows(t0=1_000_000, n=30, dt=100_000, vz=0.0):
    return [{"timestamp": t0 + i * dt, "vz": vz, "z_deriv": vz, "v_xy_valid": True, "v_z_valid": True,
             "z_valid": True} for i in range(n)]


def test_modern_sources(tmp_path):
    p = small_log(tmp_path / "m.ulg", topics=[
        ("vehicle_local_position", LPOS, lpos_rows()),
        ("vehicle_thrust_setpoint", [("uint64_t", "timestamp"), ("float", 3, "xyz")],
         [{"timestamp": 1_000_000, "xyz": [0, 0, -0.42]}]),
        ("trajectory_setpoint", [("uint64_t", "timestamp"), ("float", 3, "velocity")],
         [{"timestamp": 1_000_000, "velocity": [0, 0, 0.7]}]),
        ("takeoff_status", [("uint64_t", "timestamp"), ("uint8_t", "takeoff_state")],
         [{"timestamp": 1_000_000, "takeoff_state": 5}]),
        ("actuator_armed", [("uint64_t", "timestamp"), ("bool", "armed")], [{"timestamp": 1_000_000, "armed": True}]),
    ])
    log = Log(str(p))
    m = inputs.map_signals(log, profiles.choose(log.version)[0], interp="none")
    grid = np.array([1_500_000])
    assert m.signals["thrust"].source == "-vehicle_thrust_setpoint.xyz[2]"
    assert m.signals["thrust"].at(grid)[0] == pytest.approx(0.42)
    assert m.signals["vz_setpoint"].source == "trajectory_setpoint.velocity[2]"
    assert m.signals["vz_setpoint"].at(grid)[0] == pytest.approx(0.7)
    # PX4's takeoff_state counts from uninitialized = 0: flight (5) is the spec's flight (4)
    assert m.signals["takeoff_state"].at(grid)[0] == 4
    assert m.signals["armed"].source == "actuator_armed.armed"
    assert m.signals["hte_valid"].at(grid)[0] == 0  # no hover_thrust_estimate logged


def test_pre_1_13_sources(tmp_path):
    """actuator_controls_0[3] merged with vehicle_rates_setpoint (latest of either), attitude
    rates, sensor_combined, arming and climb rate from vehicle_status, the position setpoint."""
    p = small_log(tmp_path / "o.ulg", release=0x010900FF, topics=[
        ("vehicle_local_position", LPOS, lpos_rows()),
        ("actuator_controls_0", [("uint64_t", "timestamp"), ("float", 8, "control")],
         [{"timestamp": 1_000_000, "control": [0, 0, 0, 0.3, 0, 0, 0, 0]},
          {"timestamp": 1_100_000, "control": [0, 0, 0, 0.2, 0, 0, 0, 0]}]),
        ("vehicle_rates_setpoint", [("uint64_t", "timestamp"), ("float", 3, "thrust_body")],
         [{"timestamp": 1_050_000, "thrust_body": [0, 0, -0.25]}]),
        ("vehicle_attitude", [("uint64_t", "timestamp"), ("float", "rollspeed"), ("float", "pitchspeed"),
                              ("float", "yawspeed")], [{"timestamp": 1_000_000, "rollspeed": 0.1, "yawspeed": -0.3}]),
        ("sensor_combined", [("uint64_t", "timestamp"), ("float", 3, "accelerometer_m_s2")],
         [{"timestamp": 1_000_000, "accelerometer_m_s2": [0, 0, -9.8]}]),
        ("vehicle_status", [("uint64_t", "timestamp"), ("uint8_t", "arming_state"), ("uint8_t", "nav_state"),
                            ("bool", "is_rotary_wing")],
         [{"timestamp": 1_000_000, "arming_state": 2, "nav_state": 0, "is_rotary_wing": True},
          {"timestamp": 2_000_000, "arming_state": 1, "nav_state": 2, "is_rotary_wing": True}]),
        ("vehicle_local_position_setpoint", [("uint64_t", "timestamp"), ("float", "vz")],
         [{"timestamp": 1_000_000, "vz": 0.9}]),
    ])
    log = Log(str(p))
    prof = profiles.choose(log.version)[0]
    assert prof.vehicle == "mc_px4v1_9"
    m = inputs.map_signals(log, prof, interp="none")
    th = m.signals["thrust"]
    assert th.at(np.array([1_020_000, 1_060_000, 1_150_000])) == pytest.approx([0.3, 0.25, 0.2])
    assert m.signals["wz"].source == "vehicle_attitude.yawspeed"
    assert m.signals["az"].at(np.array([1_500_000]))[0] == pytest.approx(-9.8)
    armed, crc = m.signals["armed"], m.signals["climb_rate_control"]
    assert list(armed.at(np.array([1_500_000, 2_500_000]))) == [1, 0]
    assert list(crc.at(np.array([1_500_000, 2_500_000]))) == [0, 1]  # MANUAL, then POSCTL
    assert m.signals["vz_setpoint"].source == "vehicle_local_position_setpoint.vz"
    # PX4 <= 1.9 ignores a position setpoint older than 0.5 s
    assert m.signals["vz_setpoint"].at(np.array([1_400_000]))[0] == pytest.approx(0.9)
    assert math.isnan(m.signals["vz_setpoint"].at(np.array([1_600_000]))[0])


def test_sensor_combined_without_a_gyro_is_no_angular_rate(tmp_path):
    """The last fallback for the angular rate is sensor_combined's gyro; a log with that topic
    but only its accelerometer has no angular rate, which the notes say, and converts."""
    p = small_log(tmp_path / "g.ulg", topics=[
        ("vehicle_local_position", LPOS, lpos_rows()),
        ("sensor_combined", [("uint64_t", "timestamp"), ("float", 3, "accelerometer_m_s2")],
         [{"timestamp": 1_000_000, "accelerometer_m_s2": [0, 0, -9.8]}]),
    ])
    log = Log(str(p))
    m = inputs.map_signals(log, profiles.choose(log.version)[0], interp="none")
    assert "wx" not in m.signals and "no angular rate in the log" in m.notes
    assert m.signals["az"].source == "sensor_combined.accelerometer_m_s2[2]"


def test_a_topic_without_a_field_it_needs_is_named(tmp_path):
    """vehicle_status logged without arming_state (and no actuator_armed): the error names
    the field, rather than calling a well-formed log damaged."""
    p = small_log(tmp_path / "a.ulg", topics=[
        ("vehicle_local_position", LPOS, lpos_rows()),
        ("vehicle_status", [("uint64_t", "timestamp"), ("uint8_t", "nav_state")],
         [{"timestamp": 1_000_000, "nav_state": 2}]),
    ])
    log = Log(str(p))
    with pytest.raises(inputs.MissingField, match="vehicle_status.arming_state.*not this field"):
        inputs.map_signals(log, profiles.choose(log.version)[0], interp="none")
    r = subprocess.run([sys.executable, "-m", "landtools", "ulog2can", str(p), "-o", str(tmp_path / "a.log")],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "arming_state" in r.stderr and "damaged" not in r.stderr, r.stderr
    assert not (tmp_path / "a.log").exists(), "a failed conversion left an output file"


def test_values_before_the_first_sample_are_the_first_sample():
    s = inputs.Series.of([10, 20], [1.0, 2.0])
    assert list(s.at(np.array([0, 10, 15, 25]))) == [1.0, 1.0, 1.0, 2.0]


def test_continuous_signals_are_interpolated_flags_held():
    s = inputs.Series.of([0, 100, 1_000_000], [0.0, 1.0, 5.0])
    s.interp_max_gap_us = 500_000
    assert s.at(np.array([50]))[0] == pytest.approx(0.5)
    assert s.at(np.array([500_000]))[0] == pytest.approx(1.0)  # a gap longer than 0.5 s is held
    s.interp_max_jump = 0.4
    assert s.at(np.array([50]))[0] == pytest.approx(0.0)  # a step, not a ramp: held
    assert set(inputs.parse_interp("continuous")) == set(inputs.CONTINUOUS)
    assert inputs.parse_interp("none") == {}
    assert "armed" not in inputs.CONTINUOUS and "hte_valid" not in inputs.CONTINUOUS


# --- the step grid ---------------------------------------------------------------------------
@pytest.mark.parametrize("period_us", [8000, 9000, 10650])
def test_estimator_period_rebuilt_from_logged_samples(tmp_path, period_us):
    path = tmp_path / "s.ulg"
    synth.flight(str(path), "1.14", period_us=period_us)
    log = Log(str(path))
    p, _ = inputs.estimate_period(log.topic("vehicle_local_position").t)
    assert p == pytest.approx(period_us, abs=2)
    g = inputs.build_grid(log, profiles.choose(log.version)[0], preroll_s=0)
    logged = log.topic("vehicle_local_position").t
    assert set(logged.tolist()) <= set(g.t.tolist())  # every logged sample is a step
    assert np.median(np.diff(g.t)) == pytest.approx(period_us, abs=2)


def test_fixed_grid_and_preroll(tmp_path):
    path = tmp_path / "o.ulg"
    synth.flight(str(path), "1.9", period_us=4000)
    log = Log(str(path))
    g = inputs.build_grid(log, profiles.choose(log.version)[0], preroll_s=1.0)
    assert g.kind == "fixed" and np.all(np.diff(g.t) == 20000)
    assert g.start_us == log.topic("vehicle_local_position").t[0]
    assert g.start_us - g.t[0] == 1_000_000


def test_preroll_never_starts_before_boot(tmp_path, codec):
    """Inputs 0.5 s after boot: the pre-roll is cut to what fits, said in a note, and no frame
    gets a negative time (written as "(-000000001.5...)" a reader took it for ~2^64 s)."""
    path = tmp_path / "early.ulg"
    synth.flight(str(path), "1.14", t0_us=500_000)
    conv = convert.convert(str(path), encoders=codec, preroll_s=2.0)
    assert conv.grid.t[0] >= 0 and min(f.t_us for f in conv.frames) >= 0
    assert conv.grid.start_us - conv.grid.t[0] <= 500_000
    assert conv.grid.start_us - conv.grid.t[0] > 400_000   # what fits is kept
    assert any(n.startswith("pre-roll 0.") for n in conv.notes), conv.notes
    candump.write_file(tmp_path / "early.log", conv.frames)  # every time is writable


def test_candump_refuses_a_time_it_cannot_write():
    with pytest.raises(ValueError):
        candump.format_line(-1, "vcan0", 0x100)
    with pytest.raises(ValueError):
        candump.format_line(candump.MAX_T_US + 1, "vcan0", 0x100)
    assert candump.format_line(0, "vcan0", 0x100, b"\x01") == "(0000000000.000000) vcan0 100#01"


# --- frames ----------------------------------------------------------------------------------
def test_frame_round_trip_and_invalid(codec):
    lv = codec.frames["local_velocity"]
    data, notes = lv.encode({"vx": 1.234, "vy": -0.5, "vz": math.nan, "z_deriv": 0.2, "v_xy_valid": 1,
                             "v_z_valid": 1, "z_valid": 1})
    d = lv.decode(data)
    assert d["vx"] == pytest.approx(1.23) and d["vy"] == pytest.approx(-0.5)
    assert math.isnan(d["vz"]) and d["v_z_valid"] == 0  # unknown value: its flag cleared
    assert d["z_deriv"] == pytest.approx(0.2) and d["z_valid"] == 1
    data, notes = lv.encode({"vx": 500.0, "vy": 0, "vz": 0, "z_deriv": 0, "v_xy_valid": 1, "v_z_valid": 1,
                             "z_valid": 1})
    assert lv.decode(data)["vx"] == pytest.approx(100.0) and any("clamped" in n for n in notes)


def test_flag_left_unknown_follows_its_value(codec):
    vs = codec.frames["vehicle_status"]
    base = {"armed": 1, "climb_rate_control": 1, "in_transition": 0, "takeoff_state": 4, "vehicle_type": 1,
            "airspeed": math.nan, "airspeed_valid": math.nan}
    d = vs.decode(vs.encode(dict(base, vz_setpoint=0.7, vz_setpoint_valid=math.nan))[0])
    assert d["vz_setpoint_valid"] == 1 and d["vz_setpoint"] == pytest.approx(0.7)
    d = vs.decode(vs.encode(dict(base, vz_setpoint=math.nan, vz_setpoint_valid=math.nan))[0])
    assert d["vz_setpoint_valid"] == 0 and math.isnan(d["vz_setpoint"]) and d["airspeed_valid"] == 0


def test_unflagged_value_never_known_drops_the_frame(codec):
    ar = codec.frames["angular_rate"]
    data, notes = frames.FrameEncoder(codec.codec, "angular_rate").encode({"wx": math.nan, "wy": 0, "wz": 0})
    assert data is None


def test_candump_format(tmp_path):
    f = [Frame(0x100, bytes.fromhex("E8FF01000000FEFF"), 1_710_773_350_346_000),
         Frame(0x105, b"\x01\x02", 5_000_001)]
    path = tmp_path / "x.log"
    candump.write_file(str(path), f)
    lines = path.read_text().splitlines()
    assert lines[0] == "(1710773350.346000) vcan0 100#E8FF01000000FEFF"
    assert re.fullmatch(r"\(\d+\.\d{6}\) vcan0 [0-9A-F]{3}#[0-9A-F]*", lines[1])
    back = frames.read_data_frames(str(path))
    assert [(x.t_us, x.id, x.data) for x in back] == [(x.t_us, x.id, x.data) for x in f]


# --- the whole conversion --------------------------------------------------------------------
def test_conversion_sends_every_group_and_steps_on_the_grid(tmp_path, codec):
    path = tmp_path / "s.ulg"
    synth.flight(str(path), "1.14")
    conv = convert.convert(str(path), encoders=codec)
    ids = {f.id for f in conv.frames}
    assert ids == {codec.frames[g].id for g in codec.group_signals()}
    trig = [f.t_us for f in conv.frames if f.id == codec.frames["local_velocity"].id]
    assert trig == conv.grid.t.tolist()
    # every burst ends with its trigger; frames are in time order
    t = [f.t_us for f in conv.frames]
    assert t == sorted(t)
    for a, b in zip(conv.frames, conv.frames[1:]):
        if b.t_us != a.t_us:
            assert a.id == codec.frames["local_velocity"].id
    # a group is repeated at least every 100 ms (well within every input timeout)
    vs = [f.t_us for f in conv.frames if f.id == codec.frames["vehicle_status"].id]
    assert max(np.diff(vs)) <= 100_000 + conv.grid.period_us


def test_cli_writes_candump_meta_and_params(tmp_path):
    path = tmp_path / "s.ulg"
    synth.flight(str(path), "1.9", period_us=4000)
    out = tmp_path / "s.log"
    r = subprocess.run([sys.executable, "-m", "landtools", "ulog2can", str(path), "-o", str(out),
                        "--params-from-log"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "s.json").read_text())
    assert meta["vehicle"] == "mc_px4v1_9" and meta["cadence"] == "fixed" and meta["px4_version"] == "1.9.0"
    text = (tmp_path / "s.params").read_text()
    assert "\tLNDMC_Z_VEL_MAX\t0.500000000000000000\t9" in text    # QGC's 18 decimals
    assert "\tMPC_LAND_CRWL\t0.699999988079071045\t9" in text  # no crawl speed before 1.10: MPC_LAND_SPEED
    assert out.read_text().startswith("(")


def test_params_from_log(tmp_path):
    p = small_log(tmp_path / "p.ulg", params_={"LNDMC_Z_VEL_MAX": 0.5, "MPC_LAND_CRWL": 0.3, "MPC_LAND_SPEED": 0.7,
                                               "MPC_THR_HOVER": 0.9, "SOMETHING_ELSE": 1},
                  topics=[("vehicle_local_position", LPOS, lpos_rows(n=3))])
    log = Log(str(p))
    values, notes = params.from_log(log, profiles.choose(log.version)[0])
    assert values["LNDMC_Z_VEL_MAX"] == pytest.approx(0.25)  # PX4 1.13+ caps it at min(crawl, land)/1.2
    assert values["MPC_THR_HOVER"] == pytest.approx(0.8)  # landd's range
    assert "SOMETHING_ELSE" not in values
    assert any("capped" in n for n in notes) and any("clamped" in n for n in notes)


def test_python_can_replay_on_a_virtual_bus(codec):
    can = pytest.importorskip("can")
    sent = [Frame(0x100 + (i % 2), bytes([i]), 1000 * i) for i in range(20)]
    rx = can.Bus(interface="virtual", channel="t")
    tx = can.Bus(interface="virtual", channel="t")
    try:
        n, late = frames.play(sent, speed=0, bus=tx)
        got = [rx.recv(timeout=1) for _ in range(n)]
    finally:
        rx.shutdown()
        tx.shutdown()
    assert n == 20 and [(m.arbitration_id, bytes(m.data)) for m in got] == [(f.id, f.data) for f in sent]
