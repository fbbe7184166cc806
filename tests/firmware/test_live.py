"""Live: scripted flights played at the firmware in QEMU over its SLCAN link, in real time,
judged by the expectations of the vcan scenarios (tests/vcan/test_scenarios.py).

The firmware (build/firmware/landd-fw.elf) runs in qemu-system-arm -M mps2-an386 with its
UART0 on a loopback TCP port (tools/landtools/fwqemu.py); python-can's slcan interface
(pyserial's socket:// URL) is the bus: landtools/flight.py's player sends the flight on it and a
thread reads the node's frames from it. No CAN in the kernel is needed, so this runs
natively.

Time. QEMU runs without -icount, so its virtual clock is the host's, and the firmware's
clock (the CMSDK timer 0 counter, firmware/clock_systick.c) reads it on every call: the
guest keeps real time however busy the host is. (Counting SysTick interrupts, as the
firmware first did, lost 8 % idle and 20 % during a flight here; -icount shift=0 and
shift=auto did not keep real time either, the latter erratically on a loaded machine.)

The expectations are those of the vcan tests, judged the same way on the bus side: a
duration runs from a phase's first tick (stamped by the player just before and just after
it went out) to the node's frame, lower bounds against the first stamp, upper against the
second, with the same EARLY/LATE margins. What the vcan tests read in the Linux node's log
(its own clock) the firmware does not print: those checks have no counterpart here. Frame
times are python-can's receive times (the slcan interface stamps a frame as it reads it).

Run with `make test-firmware-live` (mk/firmware-live.mk). This file holds what passes here:
the guest keeps real time. The flights (normal, bounce, sensor loss, bad-frame storm) are in
tests/firmware/live_flights.py, `make test-firmware-live-flights`: on this machine (2 shared
cores, load 7-9) they fail, because QEMU's CMSDK UART takes the SLCAN lines more slowly
than the flight sends them (~8.3 KB/s): every frame arrives, but up to ~1 s late, so the
landing stages, the bounce and the disarm come late on the bus.
"""
import os
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import pytest

from fwpaths import ELF, ROOT

from landtools.fwqemu import Firmware

import flight  # noqa: E402  (tools/ is on the path through fwpaths)

ICOUNT = False  # see the docstring: real time, not instruction time
DBC = os.path.join(ROOT, "gen", "landd.dbc")
# The margins of tests/vcan/test_scenarios.py (its docstring says why each is what it is).
EARLY = 0.05
LATE = 0.6
IMMEDIATE = 0.25
PERIOD = 1.0
STATES = ("ground_contact", "maybe_landed", "landed", "freefall", "in_ground_effect", "disarm_request")


@dataclass
class Out:
    t: float
    id: int
    sig: Dict[str, int]


@dataclass
class Run:
    codec: flight.Codec
    frames: List[Out]
    res: flight.PlayResult
    marks: Dict[str, float] = field(default_factory=dict)
    caught_up: Optional[float] = None  # s after the flight's end at which the node had read every frame sent
    status: Dict[str, str] = field(default_factory=dict)  # the firmware's "!S" counters after the flight

    def ev(self, name):
        assert name in self.res.events, f"the flight never reached phase {name!r}"
        return self.res.events[name]

    def since(self, name, t, lo, hi, what):
        assert t is not None, f"{what}: never happened"
        d0 = t - self.ev(name)
        d1 = t - self.res.events_after.get(name, self.ev(name))
        assert d0 >= lo and d1 <= hi, f"{what}: {d0:.3f} s after {name}, expected {lo:.3f} .. {hi:.3f} s"
        return d0

    def of(self, frame, t_from=float("-inf"), t_to=float("inf")):
        fid = self.codec.frame_id(frame)
        return [f for f in self.frames if f.id == fid and t_from <= f.t <= t_to]

    def land(self, t_from=float("-inf"), t_to=float("inf")):
        return self.of("land_state", t_from, t_to)

    def first(self, state, value, after, before=float("inf")):
        return next((f.t for f in self.land(after, before) if f.sig[state] == value), None)

    def state_at(self, t):
        before = [f for f in self.land() if f.t <= t]
        return before[-1].sig if before else None


class Live:
    """The firmware in QEMU and a python-can slcan bus on its UART, frames captured."""

    def __init__(self, codec):
        self.codec = codec
        self.fw = Firmware(ELF, icount=ICOUNT)
        self.fw.start()
        self.fw.release()
        self.bus = None
        self.frames: List[Out] = []
        self._stop = threading.Event()
        self.marks_reset = None  # when reset() last ran
        self.open_bus()

    def open_bus(self):
        import can
        self.bus = can.ThreadSafeBus(interface="slcan", channel=self.fw.url, bitrate=500000)
        self.resume_capture()

    def pause_capture(self):
        """Stops the capture thread, so that another reader (paramclient) gets every frame."""
        self._stop.set()
        self._thread.join(timeout=5)

    def resume_capture(self):
        self._stop.clear()
        self._thread = threading.Thread(target=self._capture, daemon=True)
        self._thread.start()

    def close_bus(self):
        self.pause_capture()
        self.bus.shutdown()
        self.bus = None

    def _capture(self):
        outputs = {self.codec.frame_id(n) for n in self.codec.outputs}
        while not self._stop.is_set():
            try:
                m = self.bus.recv(timeout=0.1)
            except Exception:  # a line python-can cannot parse (the boot line after a reset)
                continue
            if m is None or m.arbitration_id not in outputs or m.is_remote_frame:
                continue
            self.frames.append(Out(m.timestamp, m.arbitration_id, self.codec.decode(m.arbitration_id, m.data)))

    def reset(self):
        """The firmware's reset command (!X) on the same serial line, then the channel opened
        again (a reset closes it): what a power cycle of the node in flight looks like."""
        self.marks_reset = time.time()
        self.bus.serialPortOrig.write(b"\r!X\r")
        time.sleep(0.2)
        self.bus.open()

    def fly(self, name, hooks=None):
        sched = flight.build(name, 1.0, self.codec)
        assert not sched.node_params, f"{name} needs node parameters {sched.node_params}"
        run = Run(self.codec, [], flight.PlayResult(0.0, {}))
        if self.marks_reset is not None:
            run.marks["reset"] = self.marks_reset
        threads = []

        def on_event(ev, _wall):
            if hooks and ev in hooks:
                th = threading.Thread(target=hooks[ev], args=(run,), daemon=True)
                th.start()
                threads.append(th)

        res = flight.play(sched, self.bus, on_event)
        for th in threads:
            th.join(timeout=30)
        # Node_status after the last input (they come every second; the vcan tests wait
        # PERIOD + 0.3 s). The serial link may still hold frames the node has not read:
        # wait (up to 30 s) for a node_status that counts every frame sent, so that a link
        # that cannot keep up shows as that, not as a late landing.
        time.sleep(PERIOD + 0.3)
        # After a reset the node counts only what came after it: then the link is drained
        # when rx_frames stops moving across two node_status frames.
        if self.marks_reset is not None:
            run.marks["reset"] = self.marks_reset
        total = None if run.marks.get("reset") else sum(res.sent.values())  # no kernel filter: all reach it
        fid = self.codec.frame_id("node_status")
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            st = [f for f in self.frames if f.id == fid and f.t > res.end]
            if total is not None and st and st[-1].sig["rx_frames"] == total % (1 << 16):
                run.caught_up = st[-1].t - res.end
                break
            if total is None and len(st) >= 2 and st[-1].sig["rx_frames"] == st[-2].sig["rx_frames"]:
                run.caught_up = st[-2].t - res.end
                break
            time.sleep(0.2)
        time.sleep(PERIOD + 0.1)  # one node_status more after it
        run.res = res
        run.frames = [f for f in self.frames if f.t >= res.t0 - 0.5]
        self.close_bus()
        self.fw.reconnect()
        run.status = self.fw.status()
        return run

    def stop(self):
        if self.bus is not None:
            self.close_bus()
        self.fw.stop()


@pytest.fixture(scope="module")
def codec():
    return flight.Codec(DBC)


@pytest.fixture
def live(codec):
    lv = Live(codec)
    try:
        yield lv
    finally:
        lv.stop()


def window(nominal):
    return nominal - EARLY, nominal + LATE


def check_in_air(run, t_from, t_to, why):
    for f in run.land(t_from, t_to):
        on = [s for s in ("ground_contact", "maybe_landed", "landed", "disarm_request") if f.sig[s]]
        assert not on, f"{why}: {', '.join(on)} at {f.t - run.res.t0:.3f} s into the flight"
    d = run.of("disarm", t_from, t_to)
    assert not d, f"{why}: disarm frame at {d[0].t - run.res.t0:.3f} s into the flight"


def check_landing(run, touchdown, stage):
    """The three stages after a touchdown, a stage dwell apart (bus side of the vcan check)."""
    t_td = run.ev(touchdown)
    st = run.state_at(t_td)
    assert st is not None and not st["landed"] and not st["ground_contact"], f"landed before {touchdown}: {st}"
    t_gc, t_ml, t_l = (run.first(s, 1, t_td) for s in ("ground_contact", "maybe_landed", "landed"))
    assert None not in (t_gc, t_ml, t_l), f"no complete landing after {touchdown}: {t_gc} {t_ml} {t_l}"
    assert t_gc <= t_ml <= t_l, "stages out of order"
    run.since(touchdown, t_gc, *window(stage), f"ground contact after {touchdown}")
    run.since(touchdown, t_ml, *window(2 * stage), f"maybe landed after {touchdown}")
    run.since(touchdown, t_l, *window(3 * stage), f"landed after {touchdown}")
    return t_l


def check_one_disarm(run, t_landed, delay):
    d = run.of("disarm")
    assert len(d) == 1, f"expected one disarm frame, got {len(d)} at " + \
        ", ".join(f"{f.t - run.res.t0:.3f} s" for f in d)
    assert d[0].sig["reason"] == 1, f"disarm reason {d[0].sig['reason']}, expected 1 (landed)"
    dt = d[0].t - t_landed
    assert delay - IMMEDIATE <= dt <= delay + LATE, f"disarm {dt:.3f} s after landed, expected {delay} s"
    t_req = run.first("disarm_request", 1, t_landed)
    assert t_req is not None and abs(t_req - d[0].t) <= 0.1, "land_state disarm_request vs the disarm frame"
    return d[0].t


def check_counters(run, expect):
    """The last node_status after the flight against what the player sent (field widths)."""
    st = run.of("node_status", run.res.end)
    assert st, "no node_status after the flight"
    last = st[-1].sig
    widths = {s.name: s.length for s in run.codec.msg["node_status"].signals}
    for k, v in expect.items():
        assert last[k] == v % (1 << widths[k]), f"node_status {k} = {last[k]}, expected {v}"


def check_link(run, boots="1"):
    """Every line the player sent reached the firmware whole, and it never restarted itself."""
    assert run.caught_up is not None, \
        f"the firmware never counted every frame sent (node_status rx_frames, 30 s after the flight): {run.status}"
    # How far behind the link was shows in the timings the tests check; printed for -s.
    print(f"link: every frame counted {run.caught_up:.2f} s after the flight's end (node_status at 1 Hz)")
    st = run.status
    if run.marks.get("reset"):
        # What the node counted is every frame the link delivered since the reset (the
        # firmware's "frames"; lines that came while the channel was still closed are "closed").
        last = run.of("node_status", run.res.end)[-1].sig["rx_frames"]
        assert last == int(st["frames"]) % (1 << 16), f"node rx_frames {last}, link {st}"
    bad = {k: v for k, v in st.items() if k.startswith("bad_") and v != "0"}
    assert not bad and st["uart_overruns"] == "0", f"the SLCAN link lost or damaged lines: {st}"
    assert st["boots"] == boots, f"the firmware restarted: {st}"
    assert run.res.send_errors == 0, f"{run.res.send_errors} frames could not be sent"


def test_guest_clock_keeps_real_time(live, codec):
    """node_status every second of the node's clock, on the host's clock: the first thing a
    real-time test needs. Counting SysTick interrupts ran 8 % slow here, idle."""
    live.frames.clear()
    time.sleep(10.5)
    st = [f.t for f in live.frames if f.id == codec.frame_id("node_status")]
    assert len(st) >= 9, f"{len(st)} node_status frames in 10.5 s"
    mean = (st[-1] - st[0]) / (len(st) - 1)
    assert abs(mean - PERIOD) <= 0.02 * PERIOD, f"node_status every {mean:.3f} s of host time (1 s of the node's)"
