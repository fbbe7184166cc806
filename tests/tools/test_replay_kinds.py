"""Fixed wing and VTOL in the log replay (landtools/px4log): the profile picked from
vehicle_status, the fixed-wing inputs (airspeed, velocity validity, the acceleration
source), the estimator period from timestamp_sample, and a fixed-wing flight through the
offline harness. On ULogs these tests write themselves (landtools/px4log/ulogwriter.py)."""
import math
import os
import subprocess

import numpy as np
import pytest

from landtools import candump
from landtools.px4log import agreement, convert, frames, inputs, params, profiles
from landtools.px4log.ulog import Log, Version
from small_ulog import small_log  # tests/common

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REPLAY = os.path.join(ROOT, "build", "replay")

R_1_13_3 = 0x010D03FF
R_1_11_2 = 0x010B0200
R_1_15_0 = 0x010F00FF

LPOS = [("uint64_t", "timestamp"), ("uint64_t", "timestamp_sample"), ("float", "vx"), ("float", "vy"),
        ("float", "vz"), ("float", "z_deriv"), ("bool", "v_xy_valid"), ("bool", "v_z_valid"), ("bool", "z_valid")]
STATUS = [("uint64_t", "timestamp"), ("uint8_t", "arming_state"), ("uint8_t", "nav_state"),
          ("uint8_t", "vehicle_type"), ("bool", "is_vtol"), ("bool", "in_transition_mode")]
AIRSPEED = [("uint64_t", "timestamp"), ("float", "true_airspeed_m_s")]
ACC = [("uint64_t", "timestamp"), ("float", 3, "xyz")]
SC = [("uint64_t", "timestamp"), ("float", 3, "gyro_rad"), ("float", 3, "accelerometer_m_s2")]


def write(path, release, topics, params_=None):
    return Log(small_log(path, release, topics, params_))


def status(vehicle_type, is_vtol=False, t=1_000_000):
    return ("vehicle_status", STATUS, [{"timestamp": t, "arming_state": 2, "vehicle_type": vehicle_type,
                                         "is_vtol": is_vtol}])


def lpos(n=30, dt=100_000, jitter=0, vx=0.0, valid=True, period=None):
    """Logged every dt, or (period given) every 9, 10 or 11 estimator periods as a logger
    decimating to 10 Hz does; the publication time jitters by up to `jitter` µs (scheduling)
    while timestamp_sample keeps the estimator's own grid."""
    rng = np.random.default_rng(1)
    rows = []
    ts = 1_000_000
    for i in range(n):
        if i:
            ts += dt if period is None else int(rng.choice([9, 10, 11], p=[0.25, 0.5, 0.25])) * period
        rows.append({"timestamp": ts + 400 + int(rng.integers(-jitter, jitter + 1)), "timestamp_sample": ts,
                     "vx": vx(i) if callable(vx) else vx, "v_xy_valid": valid, "v_z_valid": valid, "z_valid": True})
    return ("vehicle_local_position", LPOS, rows)


# --- which vehicle ----------------------------------------------------------------------------
@pytest.mark.parametrize("vehicle_type,is_vtol,kind", [(2, False, "fw"), (1, True, "vtol"), (2, True, "vtol"),
                                                       (1, False, "mc")])
def test_vehicle_kind_from_vehicle_status(tmp_path, vehicle_type, is_vtol, kind):
    log = write(tmp_path / "k.ulg", R_1_13_3, [lpos(), status(vehicle_type, is_vtol)])
    assert profiles.vehicle_kind(log)[0] == kind


def test_a_log_without_vehicle_status_is_a_multicopter(tmp_path):
    log = write(tmp_path / "k.ulg", R_1_13_3, [lpos()])
    assert profiles.vehicle_kind(log)[0] == "mc"


def test_pre_1_9_fixed_wing_from_is_rotary_wing(tmp_path):
    log = write(tmp_path / "k.ulg", 0x010802FF, [lpos(), ("vehicle_status", [("uint64_t", "timestamp"),
                ("bool", "is_rotary_wing")], [{"timestamp": 1_000_000, "is_rotary_wing": False}])])
    assert profiles.vehicle_kind(log)[0] == "fw"


@pytest.mark.parametrize("version,kind,vehicle,cadence,flags,warn", [
    ((1, 13, 3), "fw", "fw", "lpos", False, False), ((1, 15, 0), "fw", "fw", "lpos", True, False),
    ((1, 9, 0), "fw", "fw", "fixed", False, False), ((1, 11, 2), "vtol", "vtol_px4v1_11", "lpos", True, False),
    ((1, 14, 0), "vtol", "vtol", "lpos", True, False), ((1, 13, 3), "vtol", "vtol", "lpos", True, True),
    ((1, 13, 3), "mc", "mc_px4v1_12", "lpos", True, False)])
def test_kind_picks_the_vehicle_version_keeps_cadence_and_topics(version, kind, vehicle, cadence, flags, warn):
    p, w = profiles.choose(Version(*version), kind)
    base, _ = profiles.choose(Version(*version))
    assert p.vehicle == vehicle and p.cadence == cadence and p.velocity_flags == flags
    assert (w is not None) == warn        # a VTOL on rules without a VTOL vehicle of their own
    assert p.thrust_from_actuator_controls == base.thrust_from_actuator_controls  # VTOL's hover half reads it
    assert p.setpoint_topics == base.setpoint_topics
    assert p.fastest_acceleration == (kind == "fw")


def test_convert_runs_a_fixed_wing_log_as_fw(tmp_path):
    log = write(tmp_path / "f.ulg", R_1_13_3, [lpos(), status(2)])
    c = convert.convert(log)
    assert c.profile.vehicle == "fw" and c.meta()["vehicle"] == "fw"
    assert any("fw (from vehicle_status.vehicle_type" in n for n in c.notes)
    assert convert.convert(log, profile="vtol").profile.vehicle == "vtol"   # an explicit choice wins
    assert convert.convert(log, profile="vtol_px4v1_11").profile.setpoint_topics[0] == \
        "vehicle_local_position_setpoint"                                   # with its release's topics


# --- fixed-wing inputs ------------------------------------------------------------------------
def test_airspeed_validated_preferred_nan_is_not_available_and_it_stales(tmp_path):
    log = write(tmp_path / "a.ulg", R_1_13_3, [lpos(), status(2),
        ("airspeed_validated", AIRSPEED, [{"timestamp": 1_000_000, "true_airspeed_m_s": 12.0},
                                          {"timestamp": 1_200_000, "true_airspeed_m_s": float("nan")},
                                          {"timestamp": 1_400_000, "true_airspeed_m_s": 3.0}]),
        ("airspeed", AIRSPEED, [{"timestamp": 1_000_000, "true_airspeed_m_s": 99.0}])])
    m = inputs.map_signals(log, profiles.choose(log.version, "fw")[0], interp="none")
    a, ok = m.signals["airspeed"], m.signals["airspeed_valid"]
    assert a.source.startswith("airspeed_validated.true_airspeed_m_s")
    t = np.array([1_100_000, 1_300_000, 1_500_000, 2_500_000])
    got = a.at(t)
    assert got[0] == pytest.approx(12.0) and math.isnan(got[1]) and got[2] == pytest.approx(3.0)
    assert math.isnan(got[3])                       # 1.1 s after the last message: stale
    assert list(ok.at(t)[:3]) == [1.0, 0.0, 1.0]


def test_raw_airspeed_topic_when_no_airspeed_validated(tmp_path):
    log = write(tmp_path / "a.ulg", 0x010A01FF, [lpos(), status(2),
        ("airspeed", AIRSPEED, [{"timestamp": 1_000_000, "true_airspeed_m_s": 7.5}])])
    m = inputs.map_signals(log, profiles.choose(log.version, "fw")[0], interp="none")
    assert m.signals["airspeed"].source.startswith("airspeed.true_airspeed_m_s")
    assert m.signals["airspeed"].at(np.array([1_500_000]))[0] == pytest.approx(7.5)


@pytest.mark.parametrize("release,heeded", [(R_1_13_3, False), (R_1_15_0, True)])
def test_fixed_wing_velocity_validity_as_the_release_read_it(tmp_path, release, heeded):
    """Before 1.15 the fixed-wing detector filtered any finite velocity (a dead-reckoned one
    with v_xy_valid false included): the flags are sent as "finite". A multicopter keeps them."""
    log = write(tmp_path / "v.ulg", release, [lpos(vx=15.0, valid=False), status(2)])
    g = np.array([1_500_000])
    fw = inputs.map_signals(log, profiles.choose(log.version, "fw")[0], interp="none")
    assert fw.signals["v_xy_valid"].at(g)[0] == (0.0 if heeded else 1.0)
    assert fw.signals["v_z_valid"].at(g)[0] == (0.0 if heeded else 1.0)
    mc = inputs.map_signals(log, profiles.choose(log.version)[0], interp="none")
    assert mc.signals["v_xy_valid"].at(g)[0] == 0.0


def test_fixed_wing_takes_the_faster_logged_acceleration(tmp_path):
    fast = [{"timestamp": 1_000_000 + 5_000 * i, "accelerometer_m_s2": [float(i % 7), 0.0, -9.8]} for i in range(200)]
    slow = [{"timestamp": 1_000_000 + 50_000 * i, "xyz": [1.0, 0.0, -9.8]} for i in range(20)]
    log = write(tmp_path / "acc.ulg", R_1_13_3, [lpos(), status(2), ("sensor_combined", SC, fast),
                                                  ("vehicle_acceleration", ACC, slow)])
    fw = inputs.map_signals(log, profiles.choose(log.version, "fw")[0], interp="none")
    assert fw.signals["ax"].source == "sensor_combined.accelerometer_m_s2[0]"
    assert fw.signals["ax"].at(np.array([1_015_000]))[0] == pytest.approx(3.0)
    mc = inputs.map_signals(log, profiles.choose(log.version)[0], interp="none")
    assert mc.signals["ax"].source == "vehicle_acceleration.xyz[0]"   # what the multicopter read


def test_vtol_mode_and_transition_from_vehicle_status(tmp_path):
    """PX4's VTOL detector reads vehicle_status.vehicle_type (the current mode: fixed wing in
    forward flight); in_transition_mode goes to in_transition. vtol_vehicle_status is not
    what the detector read."""
    rows = [{"timestamp": 1_000_000, "arming_state": 2, "vehicle_type": 1, "is_vtol": True},
            {"timestamp": 1_500_000, "arming_state": 2, "vehicle_type": 1, "is_vtol": True, "in_transition_mode": True},
            {"timestamp": 2_000_000, "arming_state": 2, "vehicle_type": 2, "is_vtol": True}]
    log = write(tmp_path / "vt.ulg", R_1_11_2, [lpos(), ("vehicle_status", STATUS, rows)])
    p, _ = profiles.choose(log.version, profiles.vehicle_kind(log)[0])
    assert p.vehicle == "vtol_px4v1_11"
    m = inputs.map_signals(log, p, interp="none")
    t = np.array([1_200_000, 1_700_000, 2_500_000])
    assert list(m.signals["vehicle_type"].at(t)) == [1, 1, 2]
    assert list(m.signals["in_transition"].at(t)) == [0, 1, 0]


# --- the estimator period ---------------------------------------------------------------------
def test_period_from_timestamp_sample_when_publication_jitters(tmp_path):
    """Publications ~100 ms apart ± 1 ms (a busy board): they fit no period within 300 µs
    and gave half of it (as on luk8426 log_55 and log_87); the estimator's own sample times
    give it exactly."""
    log = write(tmp_path / "p.ulg", 0x010E0080, [lpos(n=80, period=10_040, jitter=1000)])
    lp = log.topic("vehicle_local_position")
    p, residual, src = inputs.lpos_period(lp)
    assert src == "timestamp_sample" and residual == 0.0
    assert p == pytest.approx(10_040, abs=1)
    p_pub, residual_pub = inputs.estimate_period(lp.t)
    assert residual_pub > 0.05 and abs(p_pub - 10_040) > 1000   # the publication times alone: wrong


def test_a_wandering_period_fits_with_a_tolerance_relative_to_the_gap():
    """An estimator whose period alternates 10.00 / 10.10 ms in runs: gaps of 10 periods are
    100.0 or 101.0 ms (and 9: 90.9 ms), never within 300 µs of one period's multiples; the
    1 %-of-the-gap fallback finds ~10.05 ms, not a divisor of 100 ms."""
    rng = np.random.default_rng(2)
    d = rng.choice([100_000, 101_000, 90_900], size=300, p=[0.45, 0.45, 0.1])
    t = np.concatenate([[0], np.cumsum(d)])
    p, residual = inputs.estimate_period(t)
    assert 10_000 <= p <= 10_110 and residual <= 0.05


# --- a fixed-wing flight through the offline harness --------------------------------------------
def test_fixed_wing_flight_end_to_end(tmp_path):
    """A 1.13 fixed wing without GPS (v_xy_valid false, its velocity dead-reckoned): 5 s at
    15 m/s, then 8 s at rest. PX4 1.13 would have flown (its filter read the velocity) and
    landed 2 s after the filtered ground speed fell under 0.7 * LNDFW_VEL_XY_MAX."""
    r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    n = 140

    def vx(i):
        return 15.0 if 5 <= i < 55 else 0.0
    log = write(tmp_path / "fw.ulg", R_1_13_3, [lpos(n=n, vx=vx, valid=False), status(2),
        ("actuator_armed", [("uint64_t", "timestamp"), ("bool", "armed")], [{"timestamp": 1_000_000, "armed": True}])],
        params_={"LNDFW_VEL_XY_MAX": 5.0})
    enc = frames.Encoders()
    c = convert.convert(log, encoders=enc)
    assert c.profile.vehicle == "fw"
    inp, par, out = (str(tmp_path / x) for x in ("in.log", "in.params", "out.log"))
    candump.write_file(inp, c.frames)
    params.write_qgc(par, c.params, enc.codec.spec.params)
    subprocess.run([REPLAY, "--vehicle", "fw", "--params", par, "-o", out, inp], check=True, capture_output=True)
    ch = agreement.read_our_tracks(out, enc.codec)["landed"].changes(c.grid.start_us, int(c.grid.t[-1]))
    # Take-off: the filtered speed (3 % of the sample per 10 ms step) passes 3.5 m/s within
    # ~0.1 s of the speed-up at 1.5 s. Landing: it falls under 3.5 m/s about 0.5 s after the
    # stop at 6.5 s, then 2 s.
    assert [v for _, v in ch] == [0, 1]
    assert 1.5e6 < ch[0][0] < 1.7e6
    assert 8.8e6 < ch[1][0] < 9.2e6
