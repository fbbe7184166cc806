"""Live: scripted flights played at the firmware in QEMU over its SLCAN link, in real time,
judged by the expectations of the vcan scenarios (tests/common/expectations.py).

The firmware (build/firmware/landd-fw.elf) runs in qemu-system-arm -M mps2-an386 with its
UART0 on a loopback TCP port (landtools/fwqemu.py); python-can's slcan interface
(pyserial's socket:// URL) is the bus: landtools.flight's player sends the flight on it and
a thread reads the node's frames from it. No CAN in the kernel is needed, so this runs
natively.

Time. QEMU runs without -icount, so its virtual clock is the host's, and the firmware's
clock (the CMSDK timer 0 counter, firmware/clock_systick.c) reads it on every call: the
guest keeps real time however busy the host is. (Counting SysTick interrupts, as the
firmware first did, lost 8 % idle and 20 % during a flight here; -icount shift=0 and
shift=auto did not keep real time either, the latter erratically on a loaded machine.)

The link. QEMU's CMSDK UART takes one byte per main-loop iteration (firmware/README.md):
at the flight's full rates (~460 frames/s, ~10 KB/s of SLCAN) frames reached the node 1-4 s
late. The live flights therefore cap every input at 25 Hz (MIN_PERIOD; ~135 frames/s), and
each checks that the link kept up (check_link: every frame sent counted in node_status
rx_frames, and at no node_status a frame older than LAG_MAX not yet counted).
tests/firmware/link_capacity.py (make firmware-link-capacity) measures the link (the figures:
firmware/README.md).

The expectations are those of the vcan tests, judged the same way on the bus side: a
duration runs from a phase's first tick (stamped by the player just before and just after
it went out) to the node's frame, lower bounds against the first stamp, upper against the
second, with the same EARLY/LATE margins, the upper ones widened by STEP (one period of
the capped local_velocity, on which the node steps). What the vcan tests read in the Linux
node's log (its own clock) the firmware does not print: those checks have no counterpart
here. Frame times are python-can's receive times (the slcan interface stamps a frame as it
reads it).

Run with `make test-firmware-live` (mk/firmware-live.mk): this file (the harness, and that
the guest keeps real time) and tests/firmware/test_live_flights.py (the flights).
"""
import threading
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import pytest

from fwpaths import ELF, ROOT

from landtools.fwqemu import Firmware

from landtools import flight
from landtools.codec import Codec

# The vcan scenarios' margins and timings, from the one module both sets import
# (tests/common, on pytest's path by pyproject.toml).
from expectations import DISARM_REQUEST_MATCH, EARLY, IMMEDIATE, LATE, PERIOD, window  # noqa: F401

pytestmark = pytest.mark.realtime

ICOUNT = False  # see the docstring: real time, not instruction time
# The schedule the live flights use: every input at most at 25 Hz (landtools.flight.build's
# min_period), ~135 frames/s, ~3 KB/s of SLCAN, where the full rates (~460 frames/s,
# ~10 KB/s) are more than QEMU's UART carries here (firmware/README.md, "The live tests").
# The groups' timeouts (spec/inputs.yaml, 0.5-1.0 s) are 12-25 such periods.
MIN_PERIOD = 0.04
# The node steps on each local_velocity frame, now every MIN_PERIOD: a decision can come up
# to one such period later than on vcan (10 ms steps). Every window below widens by that,
# and only that, above; none below (a decimated input is never sent before its phase; the
# one time that runs from an input's last frame, a timeout, is counted from that frame).
STEP = MIN_PERIOD
# The link kept up: at each node_status of the flight, no frame sent that the node has not
# counted yet (rx_frames) may be older than this. Measured here at 25 Hz: at most ~0.06 s
# (firmware/README.md); at the full rates it was 1-4 s.
LAG_MAX = 0.25
STATES = ("ground_contact", "maybe_landed", "landed", "freefall", "in_ground_effect", "disarm_request")


@dataclass
class Out:
    t: float
    id: int
    sig: Dict[str, int]


@dataclass
class Run:
    codec: Codec
    frames: List[Out]
    res: flight.PlayResult
    marks: Dict[str, float] = field(default_factory=dict)
    caught_up: Optional[float] = None  # s after the flight's end at which the node had read every frame sent
    lags: List[float] = field(default_factory=list)  # link lag at each node_status in the flight (s)
    sched: Optional[flight.Schedule] = None  # what the player sent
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
        outputs = {self.codec.frame_id(n) for n in self.codec.spec.output_frames}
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
        # The boot reads the store and the key slot before it takes commands: an "O" sent
        # sooner is lost and the channel stays closed (QEMU on a loaded host boots slowly).
        time.sleep(1.0)
        self.bus.open()

    def fly(self, name, hooks=None, min_period=MIN_PERIOD):
        sched = flight.build(name, 1.0, self.codec, min_period=min_period)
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
        run.lags = link_lags(run, sched, self.codec, self.frames)
        run.sched = sched
        self.close_bus()
        self.fw.reconnect()
        run.status = self.fw.status()
        return run

    def stop(self):
        if self.bus is not None:
            self.close_bus()
        self.fw.stop()


def link_lags(run, sched, codec, frames):
    """The link's lag at each node_status the node sent during the flight: the age of the
    oldest frame the player had sent (by the schedule) that the node had not counted yet
    (its rx_frames), 0 if it had counted all. Frames stamped by the player's schedule, the
    status by its arrival: both make the lag come out larger, never smaller. Up to a reset
    only (after one the node counts from 0 again, and what reached it while its channel
    was closed is not counted: that part is checked by the drain after the flight)."""
    fid = codec.frame_id("node_status")
    st = [f for f in frames if f.id == fid]
    before = [f for f in st if f.t < run.res.t0]
    base = before[-1].sig["rx_frames"] if before else 0
    t_stop = run.marks.get("reset", float("inf"))
    if t_stop < run.res.t0:
        t_stop = float("inf")  # a reset before the flight (the parameter test): base is after it
    cum, times = [], []
    n = 0
    for tk in sched.ticks:
        n += len(tk.frames)
        cum.append(n)
        times.append(run.res.t0 + tk.t)
    lags = []
    for f in st:
        if not (run.res.t0 < f.t < min(run.res.end, t_stop)):
            continue
        got = (f.sig["rx_frames"] - base) % (1 << 16)
        i = next((j for j, c in enumerate(cum) if c > got), None)  # tick of the oldest uncounted frame
        lags.append(0.0 if i is None or times[i] >= f.t else f.t - times[i])
    return lags


@pytest.fixture(scope="module")
def codec():
    return Codec()


@pytest.fixture
def live(codec):
    lv = Live(codec)
    try:
        yield lv
    finally:
        lv.stop()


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
    d = [run.since(touchdown, t, *window(k * stage, STEP), f"{what} after {touchdown}")
         for k, t, what in ((1, t_gc, "ground contact"), (2, t_ml, "maybe landed"), (3, t_l, "landed"))]
    print(f"{touchdown}: ground contact +{d[0]:.3f} s, maybe landed +{d[1]:.3f} s, landed +{d[2]:.3f} s "
          f"(spec {stage:.3f}/{2 * stage:.3f}/{3 * stage:.3f}, + {LATE} + step {STEP})")
    return t_l


def check_one_disarm(run, t_landed, delay):
    d = run.of("disarm")
    assert len(d) == 1, f"expected one disarm frame, got {len(d)} at " + \
        ", ".join(f"{f.t - run.res.t0:.3f} s" for f in d)
    assert d[0].sig["reason"] == 1, f"disarm reason {d[0].sig['reason']}, expected 1 (landed)"
    # Both ends are the node's decisions on its steps: the step period widens the upper bound.
    dt = d[0].t - t_landed
    assert delay - IMMEDIATE <= dt <= delay + LATE + STEP, f"disarm {dt:.3f} s after landed, expected {delay} s"
    print(f"disarm {dt:.3f} s after landed (COM_DISARM_LAND {delay:g} s)")
    t_req = run.first("disarm_request", 1, t_landed)
    assert t_req is not None and abs(t_req - d[0].t) <= DISARM_REQUEST_MATCH, \
        "land_state disarm_request vs the disarm frame"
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
    assert run.lags, "no node_status during the flight to measure the link's lag by"
    worst = max(run.lags)
    print(f"link: {sum(run.res.sent.values())} frames in {run.res.end - run.res.t0:.1f} s, lag at "
          f"{len(run.lags)} node_status: max {worst:.3f} s, mean {sum(run.lags) / len(run.lags):.3f} s; "
          f"player late by at most {run.res.max_lag:.3f} s; every frame counted {run.caught_up:.2f} s after the end")
    assert worst <= LAG_MAX, \
        f"the link fell behind: a frame sent {worst:.3f} s before a node_status was not counted in it (max {LAG_MAX} s)"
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
