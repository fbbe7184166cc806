"""The live flights against the firmware over SLCAN (tests/firmware/test_live.py has the
harness and says how time is judged): the vcan scenarios normal landing and disarm, bounce,
sensor loss and a bad-frame storm, with their expectations and margins
(tests/common/expectations.py), and two of the firmware's own: a restart while armed (its
reset command in a hover, then a landing) and a parameter set over CAN followed by a reset
(the stored COM_DISARM_LAND times the disarm).

The flights go out at every input's rate capped at 25 Hz (test_live.MIN_PERIOD): the
full rates are more than QEMU's UART carries (firmware/README.md). The node then steps
every 40 ms instead of 10 ms, so each upper bound is the vcan test's plus one step
(test_live.STEP), and nothing else is widened. Each flight also checks that the link kept
up: every frame sent counted by the node (node_status rx_frames), none later than
test_live.LAG_MAX.
"""
import os
import time

import pytest

from fwpaths import fw_key

from test_live import (EARLY, IMMEDIATE, LATE, MIN_PERIOD, ROOT, STEP, check_counters, check_in_air,  # noqa: F401
                       check_landing, check_link, check_one_disarm, codec, live)
from expectations import LOST_CLEARED, PERIOD, TAKEOFF_RAMP

from landtools import flight

pytestmark = pytest.mark.realtime


def test_normal_landing_and_disarm(live, codec):
    run = live.fly("normal")
    check_link(run)
    stage = codec.spec.defaults["LNDMC_TRIG_TIME"] / 3
    # Landed on the pad, left at take-off. (The vcan test also times landed on the pad, one
    # stage after the flight's first tick, from a node started just before the flight; the
    # firmware here has been up since its boot, before the bus opened, so that time differs.)
    t_l0 = run.first("landed", 1, run.ev("pad"), run.ev("takeoff"))
    assert t_l0 is not None, "not landed on the pad before take-off"
    t_air = run.first("landed", 0, run.ev("takeoff"))
    run.since("takeoff", t_air, 0.0, TAKEOFF_RAMP + LATE + STEP, "landed left at take-off")
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE + STEP, run.ev("touchdown"), "in the air")
    st = run.state_at(run.ev("final_descent"))
    assert st and st["in_ground_effect"], "not in ground effect while descending"
    t_l = check_landing(run, "touchdown", stage)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"])
    t_off = run.first("disarm_request", 0, run.ev("disarmed"))
    run.since("disarmed", t_off, 0.0, IMMEDIATE + STEP, "disarm_request ends once disarmed")
    assert all(f.sig["landed"] for f in run.land(t_l, run.res.end)), "landed lost on the ground"
    # 1 Hz status frames, and every frame the player sent reached the node as good.
    n = len(run.of("node_status", run.res.t0, run.res.end))
    assert abs(n - (run.res.end - run.res.t0) / PERIOD) <= 1.5, f"{n} node_status frames in the flight"
    check_counters(run, {"rx_frames": run.res.sent["good"], "rejected_dlc": 0, "rejected_unknown": 0,
                         "rejected_rtr": 0, "rejected_range": 0, "rejected_invalid": 0})


def test_bounce_cancels_the_pending_disarm(live, codec):
    run = live.fly("bounce")
    check_link(run)
    stage = codec.spec.defaults["LNDMC_TRIG_TIME"] / 3
    t_l1 = check_landing(run, "touchdown", stage)
    t_b = run.ev("bounce")
    assert t_b - t_l1 < codec.spec.defaults["COM_DISARM_LAND"] - LATE, "the flight bounced too late to test this"
    t_up = run.first("landed", 0, t_b)
    run.since("bounce", t_up, 0.0, IMMEDIATE + STEP, "landed left after the bounce")
    check_in_air(run, t_up, run.ev("touchdown2"), "after the bounce")
    t_l2 = check_landing(run, "touchdown2", stage)
    check_one_disarm(run, t_l2, codec.spec.defaults["COM_DISARM_LAND"])


def test_velocity_loss_in_flight_neither_lands_nor_disarms(live, codec):
    import yaml
    run = live.fly("sensor_loss")
    check_link(run)
    t_loss, t_back = run.ev("velocity_loss"), run.ev("velocity_back")
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE + STEP, run.ev("touchdown"), "velocity lost in flight")
    groups = yaml.safe_load(open(os.path.join(ROOT, "spec", "inputs.yaml")))["groups"]
    bit, timeout = 1 << list(groups).index("local_velocity"), float(groups["local_velocity"]["timeout"])
    lost = [f for f in run.land(t_loss, t_back + 0.05) + run.of("node_health", t_loss, t_back + 0.05)
            if f.sig["lost_groups"] & bit]
    assert lost, "local_velocity never reported lost during the dropout"
    # The timeout runs from the last local_velocity sent: on vcan one 10 ms tick before the
    # phase (the vcan test counts from the phase), here up to one STEP before it, so this
    # counts from that frame's scheduled time (it went out then or later, never earlier).
    fid = codec.frame_id("local_velocity")
    t_last = run.res.t0 + max(tk.t for tk in run.sched.ticks if tk.t < run.sched.events["velocity_loss"]
                              and any(f.id == fid for f in tk.frames))
    early = [f for f in lost if f.t < t_last + timeout - EARLY]
    assert not early, f"local_velocity reported lost {early[0].t - t_last:.3f} s after its last frame"
    print(f"local_velocity reported lost {min(f.t for f in lost) - t_last:.3f} s after its last frame "
          f"(timeout {timeout} s)")
    assert len(run.land(t_loss, t_back)) >= 2, "land_state heartbeats stopped with the velocity frames"
    after = [f for f in run.land(t_back + LOST_CLEARED + STEP, run.ev("touchdown")) if f.sig["lost_groups"] & bit]
    assert not after, "local_velocity still lost after it came back"
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"])


def test_bad_frame_storm_changes_nothing_and_is_counted(live, codec):
    run = live.fly("bad_frames")
    check_link(run)
    sent = run.res.sent
    assert sum(sent[k] for k in ("dlc", "rtr", "unknown", "range")) > 100, f"too few bad frames sent: {sent}"
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE + STEP, run.ev("touchdown"), "in the air, with bad frames")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"])
    # No kernel filter in front of the firmware: unknown IDs reach it and are counted too.
    check_counters(run, {"rx_frames": sum(sent.values()), "rejected_dlc": sent["dlc"], "rejected_rtr": sent["rtr"],
                         "rejected_range": sent["range"], "rejected_unknown": sent["unknown"],
                         "rejected_invalid": 0})


def test_restart_in_the_air_disarms_only_after_a_complete_landing(live, codec):
    """The firmware reset (!X) in a hover: the restarted node claims no landing in the air
    and disarms only after a complete landing (vcan: a SIGKILLed node started again)."""

    def restart(run):
        time.sleep(0.5)
        live.reset()

    run = live.fly("hover_hold", hooks={"hold": restart})
    check_link(run, boots="2")
    t_r = run.marks["reset"]  # Live.fly takes it from live.reset()
    assert not run.of("disarm", run.res.t0, t_r), "the node disarmed in the air before its reset"
    check_in_air(run, t_r, run.ev("touchdown"), "restarted node in the air")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"])


def test_parameter_set_then_reset_times_the_disarm(live, codec):
    """COM_DISARM_LAND set over CAN (paramclient, on the same slcan bus) while disarmed, the
    firmware reset, then the normal flight: the disarm comes the new value after landed."""
    import can
    from landtools.paramclient import Client
    new = codec.spec.defaults["COM_DISARM_LAND"] + 1.0  # the normal flight stays armed 4 s after landed
    status = next(f for f in flight.build("normal", 1.0, codec, min_period=MIN_PERIOD).ticks[0].frames if f.id == 0x105)
    live.bus.send(can.Message(arbitration_id=status.id, is_extended_id=False, data=status.data))  # disarmed
    live.pause_capture()  # the client reads its replies from the same bus
    try:
        # secured sets: the test key; the reply waits for two erases (the key slot, the store)
        r = Client(live.bus, key_file=fw_key(live), reply_timeout=3.0).set("COM_DISARM_LAND", new)
    finally:
        live.resume_capture()
    assert r.ok and r.value == new, r
    live.reset()
    time.sleep(1.0)
    run = live.fly("normal")
    check_link(run, boots="2")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3)
    assert run.res.events["disarmed"] - t_l > new + LATE, "the flight ends before the new disarm time"
    check_one_disarm(run, t_l, new)
