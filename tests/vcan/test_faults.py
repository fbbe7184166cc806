"""Faults on the bus, with build/landd on vcan0: what the node does when the
bus misbehaves. Built on tests/vcan/test_scenarios.py's player, capture and checks; the
faults it already covers (link down and up, SIGKILL and restart in the air, velocity
loss, bad frames at 10 Hz) are not repeated here.

  - a flood of invalid frames at about the frame rate of a saturated 1 Mbit/s bus,
    across the final descent and the landing: every landing stage on time, one disarm,
    node_status and node_health on their 1 s grid throughout, and node_status counting
    every frame under its cause;
  - the interface deleted and created again under a running node: it goes on, on the
    new interface, through a whole flight;
  - a silent input: the gyro (angular_rate) stops in a hover for 2 s: reported lost after
    its timeout, no landing in the air, a normal landing once it is back;
  - the node held (SIGSTOP) in a hover while the bus goes on: let go, it steps through the
    frames the kernel queued in their receive order, and reports no group lost that was
    never silent on the bus.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time


import can
from test_scenarios import (IFACE, LATE, PERIOD, ROOT, Capture, Run, check_in_air, check_landing,  # noqa: F401
                            check_node_counters, check_one_disarm, check_steady_rate, codec, fly, flight,
                            group_bit, landd, report, schedule)

# The flood: three cangen streams on input IDs, each BURST frames every millisecond for
# FLOOD_N frames: a wrong DLC on local_velocity, RTR on distance, an out-of-range thrust
# (raw 0xFFFE > 10000, and not the "not available" 0xFFFF). 3 x 3 frames/ms is 9000
# frames/s: what a 1 Mbit/s bus carries at most of frames this short.
BURST = 3
FLOOD_N = 12000
FLOODS = {
    "dlc": ["-I", "100", "-L", "5", "-D", "0102030405"],
    "rtr": ["-I", "101", "-L", "3", "-R"],
    "range": ["-I", "104", "-L", "5", "-D", "FEFF000000"],
}


def _sudo(cmd):
    return cmd if os.geteuid() == 0 else ["sudo", "-n"] + cmd


def test_flood_of_invalid_frames_during_the_landing(landd, codec):
    assert shutil.which("cangen"), "cangen (can-utils) is missing: scripts/install-deps"

    def flood(run):
        run.marks["flood_start"] = time.time()
        # At nice 19: the flood takes what CPU the node and the player leave, so that the
        # player keeps its schedule (in the VM three cangens at nice 0 starved it by up to
        # 2.8 s, voiding the flight) while every frame cangen makes still reaches the node.
        procs = [subprocess.Popen(["nice", "-n", "19", "cangen", IFACE, "-g", "1", "-c", str(BURST), "-p", "10", "-n", str(FLOOD_N)] + a,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                 for a in FLOODS.values()]
        run.marks["flood_rc"] = [p.wait(timeout=120) for p in procs]
        run.marks["flood_end"] = time.time()

    run = fly(landd, codec, "normal", hooks={"final_descent": flood})
    t = "flood"
    assert run.marks["flood_rc"] == [0, 0, 0], f"cangen failed: {run.marks['flood_rc']}"
    t0, t1 = run.marks["flood_start"], run.marks["flood_end"]
    rate = len(FLOODS) * FLOOD_N / (t1 - t0)
    assert t1 > run.ev("touchdown") + 0.5, "the flood ended before the landing was under way"
    # No transition lost or late: the landing and its disarm as without the flood.
    check_in_air(run, run.ev("takeoff") + 0.5 + LATE, run.ev("touchdown"), "flooded")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    # It kept its rate: the periodic frames stay on their grid through the flood.
    for frame in ("node_status", "node_health"):
        check_steady_rate(run, frame, t0 - 2.0, t1 + 2.0)
    # Every frame reached the node and was counted under its cause (none dropped unseen).
    n = FLOOD_N
    check_node_counters(run, {"rx_frames": run.sent["good"] + 3 * n, "rejected_dlc": n, "rejected_rtr": n,
                              "rejected_range": n, "rejected_unknown": 0, "rejected_error": 0,
                              "rejected_invalid": 0}, t)
    report(t, f"{3 * n} invalid frames in {t1 - t0:.2f} s ({rate:.0f} frames/s) from "
              f"{t0 - run.ev('final_descent'):+.2f} s after the final descent began")


def _ip(*args):
    subprocess.run(_sudo(["ip", "link", *args]), check=True, timeout=30)


def _ensure_interface():
    if not os.path.exists(f"/sys/class/net/{IFACE}"):
        _ip("add", "dev", IFACE, "type", "vcan")
    _ip("set", IFACE, "up")


def test_interface_deleted_and_created_again(landd, codec):
    """The node runs while vcan0 is deleted and created anew (a new interface index: a
    socket bound to the old one hears nothing), then the normal flight is played on the
    new interface: the node must be on it, land on time and disarm once. The player's
    and the capture's sockets are opened after the re-creation (theirs die with it)."""
    node = landd(tag="recreate")
    cap = Capture(codec)
    try:
        node.wait_ready(cap)
    finally:
        cap.close()
    t_del = time.time()
    try:
        _ip("del", IFACE)
        time.sleep(1.0)
        _ip("add", "dev", IFACE, "type", "vcan")
        _ip("set", IFACE, "up")
    finally:
        _ensure_interface()  # whatever happened, leave the bus for the next test
    t_new = time.time()
    time.sleep(0.5)
    assert node.alive(), f"landd exited when {IFACE} was deleted:\n{node.stderr}"
    cap = Capture(codec)
    try:
        bus = can.Bus(interface="socketcan", channel=IFACE)
        try:
            res = flight.play(schedule(codec, "normal"), bus)
        finally:
            bus.shutdown()
        time.sleep(PERIOD + 0.3)
        run = Run(codec, cap.since(t_new), res.events, res.t0, res.end, [node])
        run.events_after, run.sent = res.events_after, res.sent
    finally:
        cap.close()
    rc = node.stop()
    t = "recreate"
    assert rc == 0, f"landd exited with {rc}:\n{node.stderr}"
    assert run.land(t_new), f"no land_state on the new {IFACE}:\n{node.stderr}"
    check_in_air(run, run.ev("takeoff") + 0.5 + LATE, run.ev("touchdown"), "after the re-creation")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"{IFACE} gone {t_new - t_del:.2f} s; first land_state {run.land(t_new)[0].t - t_new:.3f} s after")


def _gyro_silent(speed: float) -> "flight.Profile":
    p = flight.Profile().pad().arm().takeoff().climb(5.0).hover(1.0)
    p.hover(0.5, "hold", timed=True)
    p.hover(2.0, "gyro_loss", timed=True, silent={"angular_rate"})
    p.hover(5.0, "gyro_back", timed=True)
    return flight._land_timed(p)


flight._register(flight.Scenario("gyro_silent", "angular_rate stops for 2 s in a hover (over its 0.5 s timeout)",
                                 _gyro_silent))


def test_silent_gyro_in_a_hover(landd, codec):
    run = fly(landd, codec, "gyro_silent")
    t = "gyro_silent"
    bit, timeout = group_bit("angular_rate")
    t_loss, t_back = run.ev("gyro_loss"), run.ev("gyro_back")
    check_in_air(run, run.ev("takeoff") + 0.5 + LATE, run.ev("touchdown"), "gyro silent in flight")
    lost = [f for f in run.land(t_loss, t_back + 0.05) + run.of("node_health", t_loss, t_back + 0.05)
            if f.sig["lost_groups"] & bit]
    assert lost, "angular_rate never reported lost while it was silent"
    early = [f for f in lost if f.t < run.events_after["gyro_loss"] + timeout - 0.05]
    assert not early, f"angular_rate reported lost {early[0].t - t_loss:.3f} s into the silence ({timeout} s timeout)"
    after = [f for f in run.land(t_back + 1.35, run.ev("touchdown")) if f.sig["lost_groups"] & bit]
    assert not after, "angular_rate still lost after it came back"
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"lost reported {min(f.t for f in lost) - t_loss:.3f} s into the silence")


# Longer than the node's frame batch at the flight's frame rate (runtime/linux/main.c
# RX_BATCH: 64 frames, 0.14 s here), shorter than what the socket's default receive buffer
# holds (about 0.6 s here: the kernel would drop the rest) and than the shortest group
# timeout (0.5 s: no group goes stale while the node is held).
HELD_S = 0.35
LOG_STEP = re.compile(r"^landd: \[ *([0-9.]+)\] step \((backup|trigger)\)", re.M)
LOG_RX = re.compile(r"^landd: \[ *([0-9.]+)\] rx ", re.M)
# A frame may come in between the node's drain of its socket and its clock read.
RACE_S = 0.02


def test_node_held_behind_its_queue_steps_in_receive_order(landd, codec):
    """The node held (SIGSTOP) in a hover for longer than its frame batch: let go, it steps
    through what the kernel queued in receive order, and its backup timer (which expired
    while it was held) takes no step ahead of frames received before it: such a step would
    judge their groups at a later time, stale on a slow enough machine."""
    def hold_node(run):
        time.sleep(0.5)
        node = run.nodes[0]
        node.proc.send_signal(signal.SIGSTOP)
        run.marks["held"] = time.time()
        try:
            time.sleep(HELD_S)
        finally:
            node.proc.send_signal(signal.SIGCONT)
            run.marks["let_go"] = time.time()

    run = fly(landd, codec, "hover_hold", hooks={"hold": hold_node}, options=("--verbose",))
    t = "held"
    node = run.nodes[0]
    err = node.stderr
    sent = sum(run.sent.values())
    m = re.search(r"exit: (\d+) frames received", err)
    assert m, f"no exit summary:\n{err[-3000:]}"
    assert int(m.group(1)) >= sent, \
        f"the kernel dropped frames while the node was held ({m.group(1)} received of {sent}): hold it shorter"
    # In the order the node logged them: no frame received before a backup step is
    # handled after it.
    events = sorted([(mm.start(), "step-" + mm.group(2), float(mm.group(1))) for mm in LOG_STEP.finditer(err)]
                    + [(mm.start(), "rx", float(mm.group(1))) for mm in LOG_RX.finditer(err)])
    assert any(k == "rx" for _, k, _ in events), "no rx lines: is --verbose still every frame?"
    last_backup = None
    for _, kind, tt in events:
        if kind == "step-backup":
            last_backup = tt
        elif kind == "rx" and last_backup is not None:
            assert tt >= last_backup - RACE_S, \
                f"a backup step at {last_backup:.3f} s ran ahead of a frame received at {tt:.3f} s (node clock)"
    lost = [f for f in run.land(run.marks["held"], run.ev("touchdown")) if f.sig["lost_groups"]]
    assert not lost, f"lost_groups {lost[0].sig['lost_groups']:#x} reported after the node was held: none went stale"
    check_in_air(run, run.ev("takeoff") + 0.5 + LATE, run.ev("touchdown"), "node held in flight")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"held {HELD_S} s: {m.group(1)} frames received of {sent} sent, none behind a backup step")
