"""End-to-end tests of build/landd on a real SocketCAN interface (vcan0).

Each test starts the node as a subprocess, plays a scripted flight from landtools/flight.py
(frames encoded from gen/landd.dbc with cantools, sent with python-can), captures the
node's output frames with a python-can bus in a thread, decodes them with cantools, and
checks them against the spec: LNDMC_TRIG_TIME / 3 per stage, landed one trigger time
after touchdown, one disarm COM_DISARM_LAND after landed (docs/semantics.md).

Timing. These tests also run inside a QEMU VM without KVM, where code runs many times
slower and other jobs compete for the host's CPUs. Every duration is measured between
two events, never against an absolute clock, and judged against the spec's value:
  - on the bus: from a phase's first tick (stamped by the player just before and just
    after it went out) to the node's frame (stamped by the capture socket's kernel). The
    lower bound uses the first stamp, the upper the second, so a stalled player cannot
    fail a test. Slowness can only make the node late, so windows are tight below
    (EARLY: a few 10 ms steps) and generous above (LATE);
  - in the node's own clock: landd logs each transition with the kernel receive time
    of the frame that caused it, so the stage-to-stage dwells and the landed-to-disarm
    time are checked tightly (NODE_CLOCK) whatever the scheduling;
  - decision times: a starved node sends late (0.5 s was seen under load), which would
    make it look slow on the bus. Matching its k-th "S -> v" line to the k-th change of S
    in its land_state frames gives the offset of its clock (the smallest bus-minus-log
    difference: some send was not delayed), and so the wall time of each decision;
    the windows after a phase start judge that, not the send.

Run them where vcan0 exists: `scripts/with-vcan tests/vcan/run` (or make test-vcan).
Without vcan0 the module fails at collection, with the reason: a missing bus is a broken
test set-up, not a reason to pass.
"""
from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, ContextManager, Dict, List, Optional, Tuple

import pytest

ROOT = Path(__file__).resolve().parents[2]
IFACE = os.environ.get("LANDD_VCAN_IFACE", "vcan0")
LANDD = Path(os.environ.get("LANDD_NODE") or ROOT / "build" / "landd")  # LANDD_NODE: another build (ASan)
DBC = ROOT / "gen" / "landd.dbc"


def _setup_problems() -> List[str]:
    p = []
    if not Path(f"/sys/class/net/{IFACE}").exists():
        p.append(f"{IFACE} is absent: run these tests where it exists, e.g. `scripts/with-vcan tests/vcan/run`")
    if not os.access(LANDD, os.X_OK):
        p.append(f"{LANDD.relative_to(ROOT)} is missing: build it with `make node`")
    if not DBC.is_file():
        p.append(f"{DBC.relative_to(ROOT)} is missing: generate it with `make gen`")
    return p


_problems = _setup_problems()
if _problems:
    pytest.fail("vcan tests cannot run: " + "; ".join(_problems), pytrace=False)

import can  # noqa: E402  (after the check: its import is slow in a VM, and pointless without a bus)

from landtools import flight, spec as landspec  # noqa: E402
from landtools.codec import Codec  # noqa: E402
from landtools.commands import flight as flight_command  # noqa: E402

from expectations import (DISARM_REQUEST_MATCH, EARLY, IMMEDIATE, LATE, LOST_CLEARED, NODE_CLOCK,  # noqa: E402,F401
                          PERIOD, RELATIVE, TAKEOFF_RAMP, window)
REPORT = os.environ.get("LANDD_VCAN_REPORT")  # a file to append measurements to


def report(test: str, text: str) -> None:
    """Measured margins, so a slow machine's headroom is visible without a failure."""
    if REPORT:
        with open(REPORT, "a") as f:
            f.write(f"{test}: {text}\n")


def between(value: Optional[float], lo: float, hi: float, what: str) -> float:
    assert value is not None, f"{what}: never happened"
    assert lo <= value <= hi, f"{what}: {value:.3f} s, expected {lo:.3f} .. {hi:.3f} s"
    return value


# --------------------------------------------------------------------------------------
# Capturing the node's frames


@dataclass
class Out:
    t: float  # kernel receive time on the capture socket (time.time() clock)
    id: int
    sig: Dict[str, int]
    data: bytes = b""  # the payload as received (E2E checks read it)


@contextlib.contextmanager
def _player_priority():
    """The player stands for the vehicle's other devices, each with its own CPU on a real
    bus: where it may (root, as in the VM), its thread runs at nice -10 for the flight, so
    that neither the node under test nor a flood generator on the same CPUs delays its
    schedule. Elsewhere it plays at its own priority, and a late flight is still void."""
    tid = threading.get_native_id()
    before = os.getpriority(os.PRIO_PROCESS, tid)
    try:
        os.setpriority(os.PRIO_PROCESS, tid, -10)
    except OSError:
        yield
        return
    try:
        yield
    finally:
        os.setpriority(os.PRIO_PROCESS, tid, before)


class Capture:
    """Every output frame of the node, decoded, from a python-can bus in a thread. Kernel
    filters keep the 460 input frames a second out of this process."""

    def __init__(self, codec: Codec, raw: Tuple[str, ...] = ()):
        self.codec = codec
        ids = [codec.frame_id(n) for n in codec.spec.output_frames]
        self.raw_ids = {codec.frame_id(n) for n in raw}  # inputs kept undecoded, for their times
        self.bus = can.Bus(interface="socketcan", channel=IFACE,
                           can_filters=[{"can_id": i, "can_mask": 0x7FF, "extended": False}
                                        for i in ids + sorted(self.raw_ids)])
        self.frames: List[Out] = []
        self.raw: List[Tuple[float, int, bytes]] = []
        self.errors = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="capture", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                m = self.bus.recv(timeout=0.1)
            except can.CanError:
                # The link test takes the interface down: the socket reports it once and
                # works again when the link is back.
                self.errors += 1
                time.sleep(0.05)
                continue
            if m is None or m.is_error_frame or m.is_remote_frame:
                continue
            if m.arbitration_id in self.raw_ids:
                self.raw.append((m.timestamp, m.arbitration_id, bytes(m.data)))
                continue
            try:
                sig = self.codec.decode(m.arbitration_id, m.data)
            except Exception:  # a frame the DBC cannot decode is kept, for the assertion to name it
                sig = {"undecodable": 1}
            self.frames.append(Out(m.timestamp, m.arbitration_id, sig, bytes(m.data)))

    def since(self, t: float) -> List[Out]:
        return [f for f in list(self.frames) if f.t >= t]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.bus.shutdown()


# --------------------------------------------------------------------------------------
# The node


class Node:
    def __init__(self, workdir: Path, params: Tuple[str, ...], tag: str, vehicle: Optional[str] = None,
                 binary: Path = LANDD, options: Tuple[str, ...] = ()):
        self.tag = tag
        self.err_path = workdir / f"landd-{tag}.stderr"
        self.params = params
        args = [str(binary), "--iface", IFACE, *options] + (["--vehicle", vehicle] if vehicle else [])
        for p in params:
            args += ["--param", p]
        self.t_start = time.time()
        with open(self.err_path, "w") as err:
            self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err)
        self.t_end: Optional[float] = None
        self.rc: Optional[int] = None

    @property
    def stderr(self) -> str:
        return self.err_path.read_text(errors="replace")

    def wait_ready(self, cap: Capture, timeout: float = 30.0) -> None:
        """Ready once its first frames are on the bus (it steps and sends 50 ms after start)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if cap.since(self.t_start):
                return
            if self.proc.poll() is not None:
                pytest.fail(f"landd ({self.tag}) exited with {self.proc.returncode} at start:\n{self.stderr}")
            time.sleep(0.02)
        pytest.fail(f"landd ({self.tag}) sent nothing within {timeout} s:\n{self.stderr}")

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 20.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                pytest.fail(f"landd ({self.tag}) ignored signal {sig} for {timeout} s")
        self.t_end = self.t_end or time.time()
        self.rc = self.proc.returncode
        return self.rc

    def kill(self) -> None:
        self.proc.kill()
        self.proc.wait()
        self.t_end = time.time()
        self.rc = self.proc.returncode


def node_starter(tmp_path, binary: Path = LANDD):
    """The landd fixture's start(): its nodes are in start.nodes."""
    started: List[Node] = []

    def start(params: Tuple[str, ...] = (), tag: Optional[str] = None, vehicle: Optional[str] = None,
              options: Tuple[str, ...] = ()) -> Node:
        n = Node(tmp_path, tuple(params), tag or f"n{len(started)}", vehicle, binary, tuple(options))
        started.append(n)
        return n

    start.nodes = started
    return start


def running_nodes(tmp_path, binary: Path = LANDD):
    """The body of a node fixture: yields start(); kills whatever still runs at the end."""
    start = node_starter(tmp_path, binary)
    yield start
    for n in start.nodes:
        if n.alive():
            n.kill()


@pytest.fixture
def landd(tmp_path):
    """Starts nodes; whatever is still running at the end of a test is killed."""
    yield from running_nodes(tmp_path)


def group_bit(group: str, spec: Optional[landspec.Spec] = None) -> Tuple[int, float]:
    """An input group's bit in lost_groups, and its timeout (s), from spec/inputs.yaml."""
    spec = spec or landspec.load(DBC, ROOT / "spec")
    return 1 << spec.groups.index(group), spec.group_timeout[group]


@pytest.fixture(scope="session")
def codec():
    return Codec(landspec.load(DBC, ROOT / "spec"))


_schedules: Dict[Tuple[int, str], flight.Schedule] = {}


def schedule(codec, name: str) -> flight.Schedule:
    key = (id(codec), name)  # another codec (the E2E variant's) lays the frames out differently
    if key not in _schedules:
        _schedules[key] = flight.build(name, 1.0, codec)
    return _schedules[key]


# --------------------------------------------------------------------------------------
# A run: one flight played at one or more nodes, and what came out


STATES = ("ground_contact", "maybe_landed", "landed", "freefall", "in_ground_effect", "disarm_request")


@dataclass
class Run:
    codec: Codec
    frames: List[Out]
    events: Dict[str, float]  # phase -> wall time just before its first tick went out
    t0: float
    end: float
    nodes: List[Node]
    sent: Dict[str, int] = field(default_factory=dict)
    send_errors: int = 0
    max_lag: float = 0.0
    marks: Dict[str, float] = field(default_factory=dict)  # what the test did, when
    events_after: Dict[str, float] = field(default_factory=dict)  # ... and just after

    def since(self, name: str, t: Optional[float], lo: float, hi: float, what: str) -> float:
        """t - phase start within [lo, hi]: lo against the stamp before the phase's first
        tick, hi against the one after (the node saw the tick in between)."""
        assert t is not None, f"{what}: never happened"
        d0 = t - self.ev(name)
        d1 = t - self.events_after.get(name, self.ev(name))
        assert d0 >= lo and d1 <= hi, \
            f"{what}: {d0:.3f} s after {name} (its first tick took {d0 - d1:.3f} s to send), " \
            f"expected {lo:.3f} .. {hi:.3f} s"
        return d0

    def node_at(self, t: float) -> "Node":
        """The node that was running at wall time t."""
        alive = [n for n in self.nodes if n.t_start <= t and (n.t_end is None or t <= n.t_end)]
        assert alive, f"no node running at {t - self.t0:.3f} s"
        return alive[-1]

    def decided(self, t_bus: Optional[float], state: str) -> Optional[float]:
        """The wall time the node decided the change of `state` that its land_state frame
        at t_bus carries (see the module docstring); t_bus if it cannot be matched."""
        if t_bus is None:
            return None
        node = self.node_at(t_bus)
        table = self._decisions(node)
        return table["map"].get((t_bus, state), t_bus)

    def node_offset(self, node: "Node") -> Optional[float]:
        return self._decisions(node)["offset"]

    def _decisions(self, node: "Node") -> Dict:
        cache = self.__dict__.setdefault("_dec_cache", {})
        if node.tag in cache:
            return cache[node.tag]
        frames = self.land(node.t_start, node.t_end or float("inf"))
        bus: Dict[str, List[Tuple[float, int]]] = {st: [] for st in STATES}
        for a, b in zip(frames, frames[1:]):  # the first frame is the initial state: no log line
            for st in STATES:
                if a.sig[st] != b.sig[st]:
                    bus[st].append((b.t, b.sig[st]))
        logged: Dict[str, List[Tuple[float, int]]] = {st: [] for st in STATES}
        for t, st, v in node_log(node):
            if st in logged:
                logged[st].append((t, v))
        pairs = []
        for st in STATES:
            for (tb, vb), (tn, vn) in zip(bus[st], logged[st]):
                if vb != vn:
                    break  # a change missed on the bus (link down): stop matching this state
                pairs.append((st, tb, tn))
        offset = min((tb - tn for _, tb, tn in pairs), default=None)
        table = {"offset": offset,
                 "map": {} if offset is None else {(tb, st): tn + offset for st, tb, tn in pairs}}
        cache[node.tag] = table
        return table

    def rises(self, state: str, node: "Node") -> List[float]:
        """Times of the 0 -> 1 changes of a state in one node's land_state frames."""
        out, prev = [], 0
        for f in self.land(node.t_start, node.t_end or float("inf")):
            if f.sig[state] and not prev:
                out.append(f.t)
            prev = f.sig[state]
        return out

    def of(self, frame: str, t_from: float = float("-inf"), t_to: float = float("inf")) -> List[Out]:
        fid = self.codec.frame_id(frame)
        return [f for f in self.frames if f.id == fid and t_from <= f.t <= t_to]

    def land(self, t_from=float("-inf"), t_to=float("inf")) -> List[Out]:
        return self.of("land_state", t_from, t_to)

    def disarms(self, t_from=float("-inf"), t_to=float("inf")) -> List[Out]:
        return self.of("disarm", t_from, t_to)

    def state_at(self, t: float) -> Optional[Dict[str, int]]:
        before = [f for f in self.land() if f.t <= t]
        return before[-1].sig if before else None

    def first(self, state: str, value: int, after: float, before: float = float("inf")) -> Optional[float]:
        for f in self.land(after, before):
            if f.sig[state] == value:
                return f.t
        return None

    def transitions(self, t_from: float, t_to: float) -> List[Tuple[float, Tuple[int, ...]]]:
        """(time, states) at t_from and at every change of a state bit up to t_to."""
        out: List[Tuple[float, Tuple[int, ...]]] = []
        start = self.state_at(t_from)
        if start is not None:
            out.append((t_from, tuple(start[s] for s in STATES)))
        for f in self.land(t_from, t_to):
            st = tuple(f.sig[s] for s in STATES)
            if not out or out[-1][1] != st:
                out.append((f.t, st))
        return out

    def ev(self, name: str) -> float:
        assert name in self.events, f"the flight never reached phase {name!r} (got {list(self.events)})"
        return self.events[name]


LOG_TRANSITION = re.compile(r"^landd: \[\s*([0-9.]+)\] (\w+) -> ([01]) ", re.M)
LOG_INITIAL = re.compile(r"^landd: \[\s*([0-9.]+)\] initial:.* landed=([01])", re.M)  # its first step


def node_log(node: "Node") -> List[Tuple[float, str, int]]:
    """landd's transition lines: (node time, state, value); node time is the kernel
    receive time of the frame that stepped it, from the node's start."""
    return [(float(a), b, int(c)) for a, b, c in LOG_TRANSITION.findall(node.stderr)]


def _show(tr) -> str:
    return "\n".join(f"  {t:10.3f}  " + " ".join(f"{s}={v}" for s, v in zip(STATES, st) if v) for t, st in tr)


# A flight that did not happen as scheduled is no evidence either way (a starved VM beside
# make test's host steps): its player fell so far behind that some input group may have
# gone stale that the flight never let go stale (a lag past the group's timeout less its
# frame's period, spec/inputs.yaml and spec/frames.yaml, less VOID_MARGIN_S); or a hook that
# interrupts the inputs (a restart, the link) ran so late that the node could not have its
# settle time (flight.SETTLE_S) again before the landing. Such a flight is void, reported
# and flown again, at most VOID_REFLIGHTS times; then the test fails.
VOID_REFLIGHTS = 3
VOID_MARGIN_S = 0.05  # the kernel's and the node's own delays on top of the player's
SETTLE_SLACK_S = 0.5  # the node's own reaction to the hook's end (a link poll, its start-up)


def void_lag(codec) -> float:
    import yaml
    frames = yaml.safe_load((ROOT / "spec" / "frames.yaml").read_text())["frames"]
    slack = [codec.spec.group_timeout[f["group"]] - float(f["period"]) for f in frames.values()
             if f.get("group") in codec.spec.group_timeout and f.get("period")]
    assert slack, "no input frame with a group and a period in spec/frames.yaml"
    return min(slack) - VOID_MARGIN_S


def lag_reason(max_lag: float, codec) -> Optional[str]:
    if max_lag > void_lag(codec):
        return f"the player fell {max_lag * 1000:.0f} ms behind its schedule (void above {void_lag(codec) * 1000:.0f} ms)"
    return None


def until_valid(name: str, attempt: Callable[[int], object], why: Callable[[object], Optional[str]],
                on_void: Optional[Callable[[object], None]] = None):
    """attempt(k) flies flight k; the first that why() finds valid is returned, a void one is
    reported (and handed to on_void) and flown again, at most VOID_REFLIGHTS times."""
    reasons = []
    for k in range(1 + VOID_REFLIGHTS):
        got = attempt(k)
        reason = why(got)
        if reason is None:
            return got
        if on_void is not None:
            on_void(got)
        reasons.append(reason)
        report(name, f"void flight: {reason}; flown again")
    pytest.fail(f"{name}: {len(reasons)} flights did not happen as scheduled, this machine cannot run the flight in "
                "real time: " + "; ".join(reasons))


def void_reason(run: "Run", codec, settle_from: Optional[str]) -> Optional[str]:
    lag = lag_reason(run.max_lag, codec)
    if lag is not None:
        return lag
    if settle_from is not None and settle_from in run.marks:
        landed = run.ev("touchdown") + codec.spec.defaults["LNDMC_TRIG_TIME"]
        fresh = landed - run.marks[settle_from]
        if fresh < flight.SETTLE_S + SETTLE_SLACK_S:
            return (f"the hook's '{settle_from}' came only {fresh:.1f} s before the landing: the node needs "
                    f"{flight.SETTLE_S:g} s of inputs after it to count the take-off")
    return None


def fly(landd, codec, name: str, params: Tuple[str, ...] = (), hooks: Optional[Dict[str, Callable]] = None,
        extra: Optional[Callable[[], None]] = None, sched: Optional[flight.Schedule] = None,
        options: Tuple[str, ...] = (), settle_from: Optional[str] = None,
        each: Optional[Callable[[], ContextManager]] = None) -> Run:
    """Starts a node, plays scenario `name` (or a schedule made from it, with faults put
    in), and collects everything. A hook runs (in its own thread, so the player keeps
    time) when its phase starts and gets the run being built, to restart the node or take
    the link down; settle_from names the mark after which the node must settle again
    before the landing (see void_reason); each() gives a context entered around every
    flight flown, void ones included (a recording of the bus: only the last one counts)."""
    def attempt(_k: int) -> Run:
        with (each() if each is not None else contextlib.nullcontext()):
            return _fly_once(landd, codec, name, params, hooks, extra, sched, options)

    return until_valid(name, attempt, lambda run: void_reason(run, codec, settle_from))


def _fly_once(landd, codec, name: str, params: Tuple[str, ...], hooks: Optional[Dict[str, Callable]],
              extra: Optional[Callable[[], None]], sched: Optional[flight.Schedule], options: Tuple[str, ...]) -> Run:
    sched = sched or schedule(codec, name)
    params = tuple(params) or sched.node_params
    cap = Capture(codec)
    try:
        node = landd(params, vehicle=sched.scenario.vehicle, **({"options": options} if options else {}))
        node.wait_ready(cap)
        run = Run(codec, [], {}, 0.0, 0.0, [node])
        threads = []

        def on_event(ev, _wall):
            if hooks and ev in hooks:
                th = threading.Thread(target=hooks[ev], args=(run,), name=f"hook-{ev}", daemon=True)
                th.start()
                threads.append(th)

        bus = can.Bus(interface="socketcan", channel=IFACE)
        try:
            with _player_priority():
                res = flight.play(sched, bus, on_event)
        finally:
            bus.shutdown()
        for th in threads:
            th.join(timeout=30)
        if extra:
            extra()
        # One more node_status after the last input (they come every second).
        time.sleep(PERIOD + 0.3)
        run.frames = cap.since(node.t_start)
        run.events, run.events_after, run.t0, run.end = res.events, res.events_after, res.t0, res.end
        run.sent, run.send_errors, run.max_lag = res.sent, res.send_errors, res.max_lag
        for n in run.nodes:
            if n.alive():
                rc = n.stop()
                assert rc == 0, f"landd ({n.tag}) exited with {rc} on SIGTERM:\n{n.stderr}"
                assert "landd: exit:" in n.stderr, f"landd ({n.tag}) printed no summary line:\n{n.stderr}"
        return run
    finally:
        cap.close()


# --------------------------------------------------------------------------------------
# Checks shared by the tests


def check_in_air(run: Run, t_from: float, t_to: float, why: str) -> None:
    """No landing state, no disarm request and no disarm frame in [t_from, t_to]."""
    for f in run.land(t_from, t_to):
        on = [s for s in ("ground_contact", "maybe_landed", "landed", "disarm_request") if f.sig[s]]
        assert not on, f"{why}: {', '.join(on)} at {f.t - run.t0:.3f} s into the flight"
    d = run.disarms(t_from, t_to)
    assert not d, f"{why}: disarm frame at {d[0].t - run.t0:.3f} s into the flight"


def check_landing(run: Run, touchdown: str, stage: float, test: str) -> float:
    """The three stages after a touchdown, a stage dwell apart; returns landed's time."""
    t_td = run.ev(touchdown)
    st = run.state_at(t_td)
    assert st is not None and not st["landed"] and not st["ground_contact"], \
        f"already landed before {touchdown}: {st}"
    t_gc = run.first("ground_contact", 1, t_td)
    t_ml = run.first("maybe_landed", 1, t_td)
    t_l = run.first("landed", 1, t_td)
    assert None not in (t_gc, t_ml, t_l), f"no complete landing after {touchdown}: gc {t_gc} ml {t_ml} l {t_l}"
    assert t_gc <= t_ml <= t_l, "stages out of order"
    d_gc = run.since(touchdown, run.decided(t_gc, "ground_contact"), *window(stage), f"ground contact after {touchdown}")
    d_ml = run.since(touchdown, run.decided(t_ml, "maybe_landed"), *window(2 * stage), f"maybe landed after {touchdown}")
    d_l = run.since(touchdown, run.decided(t_l, "landed"), *window(3 * stage), f"landed after {touchdown}")
    sent_late = t_l - run.decided(t_l, "landed")
    # The same landing in the node's clock: the node's k-th landed rise on the bus is
    # its k-th "landed -> 1" line.
    node = run.node_at(t_l)
    k = run.rises("landed", node).index(t_l)
    log = node_log(node)
    landed_log = [t for t, s, v in log if s == "landed" and v == 1]
    assert k < len(landed_log), f"landd logged {len(landed_log)} landings, the bus shows more:\n{node.stderr}"
    n_l = landed_log[k]
    n_ml = max((t for t, s, v in log if s == "maybe_landed" and v == 1 and t <= n_l), default=None)
    n_gc = max((t for t, s, v in log if s == "ground_contact" and v == 1 and t <= n_l), default=None)
    assert n_ml is not None and n_gc is not None, f"landd logged no stages before landed:\n{node.stderr}"
    between(n_ml - n_gc, stage - EARLY, stage + NODE_CLOCK, "node clock: ground contact to maybe landed")
    between(n_l - n_ml, stage - EARLY, stage + NODE_CLOCK, "node clock: maybe landed to landed")
    spread = run.ev(touchdown) - run.events_after.get(touchdown, run.ev(touchdown))
    report(test, f"{touchdown}: ground contact +{d_gc:.3f} s, maybe landed +{d_ml:.3f} s, "
                 f"landed +{d_l:.3f} s (spec {stage:.3f}/{2 * stage:.3f}/{3 * stage:.3f}; its tick took "
                 f"{-spread * 1000:.1f} ms to send; landed sent {sent_late * 1000:.0f} ms after the "
                 f"decision); node clock {n_ml - n_gc:.3f} + {n_l - n_ml:.3f} s")
    return t_l


def check_one_disarm(run: Run, t_landed: float, delay: float, test: str) -> float:
    d = run.disarms()
    # landd's stderr says why a disarm was held back or when it was sent: without it a
    # missing disarm cannot be told from a lost frame.
    assert len(d) == 1, f"expected exactly one disarm frame, got {len(d)} at " + \
        ", ".join(f"{f.t - run.t0:.3f} s" for f in d) + \
        "".join(f"\nlandd ({n.tag}) stderr:\n{n.stderr}" for n in run.nodes)
    assert d[0].sig["reason"] == 1, f"disarm reason {d[0].sig['reason']}, expected 1 (landed)"
    # Both ends are the node's frames, and either may leave late: loose here, tight below.
    dt = between(d[0].t - t_landed, delay - IMMEDIATE, delay + LATE, "disarm after landed")
    t_req = run.first("disarm_request", 1, t_landed)
    between(t_req and abs(t_req - d[0].t), 0.0, DISARM_REQUEST_MATCH, "land_state disarm_request vs the disarm frame")
    # landd's own account, in its clock: "disarm sent (landed for X s, ...)".
    node = run.node_at(d[0].t)
    m = re.findall(r"disarm sent \(landed for ([0-9.]+) s", node.stderr)
    assert len(m) == 1, f"landd logged {len(m)} disarms:\n{node.stderr}"
    between(float(m[0]), delay - EARLY, delay + NODE_CLOCK, "node clock: landed to disarm")
    report(test, f"disarm {dt:.3f} s after landed, node clock {float(m[0]):.3f} s (COM_DISARM_LAND {delay:g} s)")
    return d[0].t


def check_takeoff(run: Run, test: str) -> None:
    """Landed on the pad (disarmed: one stage dwell), still landed when armed, left at take-off."""
    t_pad, t_to = run.ev("pad"), run.ev("takeoff")
    t_l = run.first("landed", 1, t_pad)
    stage = run.codec.spec.defaults["LNDMC_TRIG_TIME"] / 3
    run.since("pad", run.decided(t_l, "landed"), *window(stage), "landed on the pad (disarmed)")
    for f in run.land(t_l, t_to):
        assert f.sig["landed"], f"landed lost on the pad at {f.t - run.t0:.3f} s"
    t_air = run.first("landed", 0, t_to)
    d = run.since("takeoff", run.decided(t_air, "landed"), 0.0, TAKEOFF_RAMP + LATE,
                  "landed left after take-off (thrust ramp 0.5 s)")
    report(test, f"take-off: landed left {d:.3f} s after the ramp-up began")


def check_node_counters(run: Run, expect: Dict[str, int], test: str) -> Dict[str, int]:
    """The last node_status (after the flight) against frames sent, modulo the field widths."""
    st = run.of("node_status", run.end)
    assert st, "no node_status after the flight"
    last = st[-1].sig
    widths = {s.name: s.length for s in run.codec.msg["node_status"].signals}
    for k, v in expect.items():
        assert last[k] == v % (1 << widths[k]), f"node_status {k} = {last[k]}, expected {v}"
    report(test, "node_status " + ", ".join(f"{k}={v}" for k, v in last.items()))
    return last


def check_steady_rate(run: Run, frame: str, t_from: float, t_to: float) -> float:
    """A periodic frame (node_status, node_health) keeps a steady rate: the n-th frame
    comes n periods after the first, not drifting. The grid is anchored on the least
    delayed frame (any frame, the first included, may leave late); every frame must sit
    within LATE after its grid point, and the mean period must be the spec's."""
    fr = run.of(frame, t_from, t_to)
    assert len(fr) >= 3, f"only {len(fr)} {frame} frames in {t_to - t_from:.1f} s"
    origin = min(f.t - n * PERIOD for n, f in enumerate(fr))
    worst = 0.0
    for n, f in enumerate(fr):
        dev = f.t - (origin + n * PERIOD)
        assert dev <= LATE, f"{frame} #{n} is {dev:+.3f} s behind its 1 s grid (at {f.t - run.t0:.3f} s into the flight)"
        worst = max(worst, dev)
    mean = (fr[-1].t - fr[0].t) / (len(fr) - 1)
    slack = LATE / (len(fr) - 1)  # two late ends spread over the run
    between(mean, PERIOD - slack, PERIOD + slack, f"{frame} mean period")
    return worst


def check_every_change_sent(run: Run, node: "Node") -> float:
    """Each transition landd logged is a change on the bus, in the same order, sent when
    it was decided (a one-node run with the link up throughout). Returns the worst delay."""
    frames = run.land(node.t_start, node.t_end or float("inf"))
    bus = [(st, b.sig[st]) for a, b in zip(frames, frames[1:]) for st in STATES if a.sig[st] != b.sig[st]]
    logged = [(st, v) for _, st, v in node_log(node) if st in STATES]
    for st in STATES:  # per state: one step's changes are one frame but several log lines
        on_bus, in_log = [v for s, v in bus if s == st], [v for s, v in logged if s == st]
        assert on_bus == in_log, f"{st}: changes on the bus {on_bus}, landd logged {in_log}"
    worst = 0.0
    for a, b in zip(frames, frames[1:]):
        for st in STATES:
            if a.sig[st] != b.sig[st]:
                late = b.t - run.decided(b.t, st)
                assert late <= LATE, f"{st} -> {b.sig[st]} sent {late:.3f} s after the node decided it"
                worst = max(worst, late)
    return worst


def check_heartbeat(run: Run, frame: str, t_from: float, t_to: float) -> List[float]:
    """An on-change frame's heartbeat (land_state): a period of quiet after each send.
    The node times it from the step that sent the last one, the bus sees when the send
    happened; a late send shortens the next gap as much as it lengthened its own, so each
    gap gets slack both ways and their mean a tight window."""
    fr = run.of(frame, t_from, t_to)
    gaps = [b.t - a.t for a, b in zip(fr, fr[1:])]
    assert gaps, f"no two {frame} frames between {t_from - run.t0:.2f} and {t_to - run.t0:.2f} s"
    for g in gaps:
        between(g, PERIOD - IMMEDIATE, PERIOD + LATE, f"{frame} heartbeat")
    between(sum(gaps) / len(gaps), PERIOD - EARLY / 2, PERIOD + LATE / 2, f"{frame} mean heartbeat")
    return gaps


def compare_transitions(a: Run, ta: float, a_end: float, b: Run, tb: float, b_end: float, what: str) -> None:
    """Same sequence of land states, each at the same time relative to the take-off."""
    tra, trb = a.transitions(ta, a_end), b.transitions(tb, b_end)
    ra, rb = a.first("landed", 0, a.ev("takeoff")), b.first("landed", 0, b.ev("takeoff"))
    assert [s for _, s in tra] == [s for _, s in trb], \
        f"{what}: different land-state transitions\nreference:\n{_show(tra)}\n{what}:\n{_show(trb)}"
    assert ra is not None and rb is not None, "no take-off in one of the runs"
    for (t1, s), (t2, _) in zip(tra[1:], trb[1:]):
        assert abs((t1 - ra) - (t2 - rb)) <= RELATIVE, \
            f"{what}: transition to {s} at {t2 - rb:+.3f} s from take-off, reference {t1 - ra:+.3f} s"


# --------------------------------------------------------------------------------------
# Module-wide runs, shared by several tests


@pytest.fixture(scope="module")
def normal_run(codec, tmp_path_factory):
    """The normal flight, recorded with `candump -l` while it plays (for the replay test).
    The recording keeps only the input IDs: replaying the node's own frames into the next
    node would mix two nodes' outputs on the bus."""
    inputs = sorted(codec.frame_id(n) for n in codec.spec.input_frames)
    filt = ",".join(f"{i:03X}:7FF" for i in inputs)
    logs: List[Path] = []

    @contextlib.contextmanager
    def recording():
        # One recording per flight flown: a void flight's frames must not be in the log.
        work = tmp_path_factory.mktemp("normal")
        dump = subprocess.Popen(["candump", "-l", f"{IFACE},{filt}"], cwd=work, stdin=subprocess.DEVNULL,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 20
            while not list(work.glob("candump-*.log")) and time.monotonic() < deadline:
                time.sleep(0.05)
            assert list(work.glob("candump-*.log")), "candump -l created no log file"
            yield
        finally:
            dump.send_signal(signal.SIGINT)
            dump.wait(timeout=20)
        logs.append(next(work.glob("candump-*.log")))

    started: List[Node] = []
    holder = _Factory(tmp_path_factory.mktemp("normal-nodes"), started)
    try:
        run = fly(holder, codec, "normal", each=recording)
    finally:
        for n in started:
            if n.alive():
                n.kill()
    return run, logs[-1]


class _Factory:
    """The landd fixture's start(), for module-scoped runs."""

    def __init__(self, work: Path, started: List[Node]):
        self.work, self.nodes = work, started

    def __call__(self, params=(), tag=None, vehicle=None):
        n = Node(self.work, tuple(params), tag or f"n{len(self.nodes)}", vehicle)
        self.nodes.append(n)
        return n


@pytest.fixture(scope="module")
def no_disarm_run(codec, tmp_path_factory):
    started: List[Node] = []
    try:
        return fly(_Factory(tmp_path_factory.mktemp("nodisarm"), started), codec, "no_auto_disarm",
                   params=("COM_DISARM_LAND=-1",))
    finally:
        for n in started:
            if n.alive():
                n.kill()


# --------------------------------------------------------------------------------------
# The tests


def test_flights_give_the_node_its_settle_time():
    """flight.py keeps SETTLE_S of uninterrupted inputs before a landing that should end in
    a disarm; that is only right while the node needs no more (runtime/node/node.h)."""
    text = (ROOT / "runtime" / "node" / "node.h").read_text()
    m = re.search(r"#define\s+NODE_SETTLE_US\s+(\d+)", text)
    assert m, "NODE_SETTLE_US not found in runtime/node/node.h"
    assert int(m.group(1)) <= flight.SETTLE_S * 1e6, \
        f"landd now needs {int(m.group(1)) / 1e6:g} s of inputs before a take-off counts; " \
        f"landtools/flight.py SETTLE_S is {flight.SETTLE_S:g} s"


def test_normal_landing(normal_run, codec):
    run, _ = normal_run
    t = "normal"
    check_takeoff(run, t)
    # Climb, hover, descent: nothing of a landing, in ground effect only while descending.
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE, run.ev("touchdown"), "in the air")
    st = run.state_at(run.ev("final_descent"))
    assert st and st["in_ground_effect"], "not in ground effect while descending (in_descend and not moving xy)"
    st = run.state_at(run.ev("descent"))
    assert st and not st["in_ground_effect"], "in ground effect while hovering at 5 m"
    t_l = check_landing(run, "touchdown", run.codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, run.codec.spec.defaults["COM_DISARM_LAND"], t)
    # The flight controller disarms: the request ends at once, the vehicle stays landed.
    t_d = run.ev("disarmed")
    t_off = run.first("disarm_request", 0, t_d)
    run.since("disarmed", run.decided(t_off, "disarm_request"), 0.0, IMMEDIATE, "disarm_request ends once disarmed")
    assert all(f.sig["landed"] for f in run.land(t_l, run.end)), "landed lost on the ground"
    # 1 Hz status frames throughout, and every frame the player sent reached the node.
    drift = [check_steady_rate(run, f, run.t0, run.end) for f in ("node_status", "node_health")]
    check_node_counters(run, {"rx_frames": run.sent["good"], "rejected_dlc": 0, "rejected_unknown": 0,
                              "rejected_rtr": 0, "rejected_error": 0, "rejected_range": 0,
                              "rejected_invalid": 0}, t)
    assert run.send_errors == 0
    err = run.nodes[0].stderr
    for line in ("landed -> 1", "landed -> 0", "disarm sent"):
        assert line in err, f"no '{line}' line on landd's stderr:\n{err}"
    report(t, f"worst player lag {run.max_lag * 1000:.1f} ms; node_status/node_health at most "
              f"{max(drift) * 1000:.0f} ms behind their 1 s grid")


def test_com_disarm_land_minus_one_never_disarms(no_disarm_run):
    run = no_disarm_run
    t_l = check_landing(run, "touchdown", run.codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, "no_auto_disarm")
    assert run.disarms() == [], "a disarm frame with COM_DISARM_LAND=-1"
    assert all(not f.sig["disarm_request"] for f in run.land()), "disarm_request with COM_DISARM_LAND=-1"
    # 4 s landed and armed: twice COM_DISARM_LAND's default, and nothing happened.
    assert run.ev("disarmed") - t_l > 2 * run.codec.spec.defaults["COM_DISARM_LAND"] - LATE
    assert "disarm sent" not in run.nodes[0].stderr


def test_land_state_on_change_and_every_second(no_disarm_run):
    """On every change (checked by the transition times elsewhere) and at 1 Hz while
    nothing changes: here the 4 s landed and armed with auto-disarm off."""
    run = no_disarm_run
    t_l = run.first("landed", 1, run.ev("touchdown"))
    assert t_l is not None
    quiet = run.land(t_l, run.ev("disarmed") - 0.02)
    assert quiet[0].t == t_l
    states = {tuple(f.sig[s] for s in STATES) for f in quiet}
    assert len(states) == 1, f"states changed while landed and armed: {states}"
    worst = check_every_change_sent(run, run.nodes[0])
    gaps = check_heartbeat(run, "land_state", t_l, run.ev("disarmed") - 0.02)
    assert len(gaps) >= 3, f"only {len(gaps)} heartbeats in {run.ev('disarmed') - t_l:.1f} s"
    # The rolling counter counts land_state frames: none lost, none doubled.
    cnt = [f.sig["counter"] for f in run.land()]
    assert all((b - a) % 256 == 1 for a, b in zip(cnt, cnt[1:])), f"land_state counter jumps: {cnt}"
    report("land_state_period", "gaps " + " ".join(f"{g:.3f}" for g in gaps) +
           f"; changes sent at most {worst * 1000:.0f} ms after the decision")


def test_bounce_cancels_the_pending_disarm(landd, codec):
    run = fly(landd, codec, "bounce")
    t = "bounce"
    stage = codec.spec.defaults["LNDMC_TRIG_TIME"] / 3
    t_l1 = check_landing(run, "touchdown", stage, t)
    t_b = run.ev("bounce")
    assert t_b - t_l1 < codec.spec.defaults["COM_DISARM_LAND"] - LATE, "the flight bounced too late to test this"
    t_up = run.first("landed", 0, t_b)
    d_up = run.since("bounce", run.decided(t_up, "landed"), 0.0, IMMEDIATE, "landed left after the bounce")
    check_in_air(run, t_up, run.ev("touchdown2"), "after the bounce")
    t_l2 = check_landing(run, "touchdown2", stage, t)
    # The first landing's wait was cancelled: the one disarm is a full COM_DISARM_LAND
    # after the second landing.
    check_one_disarm(run, t_l2, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"landed left {d_up:.3f} s after the bounce")


# --------------------------------------------------------------------------------------
# Fixed wing and VTOL (spec/vehicles/fw.yaml, vtol.yaml): the node runs other tables, the
# code is the same. Expected times come from the flight's own phases and the spec's
# defaults: a low-pass filter only delays a crossing, never advances it, so the raw
# signal's crossing is a hard lower bound and FILTER_LAG bounds the delay from above.

FILTER_LAG = 0.6  # s: the slowest LNDFW filter (0.97/0.03 per 10 ms step) on these ramps


def _phase(sched: flight.Schedule, name: str) -> flight.Phase:
    ph = [p for p in sched.scenario.make(sched.speed).phases if p.name == name]
    assert len(ph) == 1, f"scenario {sched.scenario.name} has {len(ph)} phases named {name}"
    return ph[0]


def _falls_below(ph: flight.Phase, sig: str, limit: float) -> float:
    """Seconds into a phase at which a linearly ramped signal drops below limit."""
    a, b = ph.values[sig]
    assert a >= limit > b, f"{ph.name}.{sig} ramps {a} -> {b}: it does not cross {limit}"
    return ph.duration * (a - limit) / (a - b)


def _rises_above(ph: flight.Phase, sig: str, limit: float) -> float:
    a, b = ph.values[sig]
    assert a <= limit < b, f"{ph.name}.{sig} ramps {a} -> {b}: it does not cross {limit}"
    return ph.duration * (limit - a) / (b - a)


def _fw_no_other_states(run: Run) -> None:
    """PX4's fixed-wing detector reports landed only."""
    for f in run.land():
        on = [s for s in ("ground_contact", "maybe_landed", "freefall", "in_ground_effect") if f.sig[s]]
        assert not on, f"fixed wing reported {', '.join(on)} at {f.t - run.t0:.3f} s"


def _fw_landing_window(run: Run, sched: flight.Schedule, phase: str, test: str) -> float:
    """Landed LNDFW_TRIG_TIME after airspeed and ground speed are both below their limits
    (the ramp's crossing, plus the filters' lag); never before."""
    d = run.codec.spec.defaults
    ph = _phase(sched, phase)
    slow = max(_falls_below(ph, "airspeed", d["LNDFW_AIRSPD_MAX"]), _falls_below(ph, "vx", d["LNDFW_VEL_XY_MAX"]))
    lo = slow + d["LNDFW_TRIG_TIME"]
    t_ph = run.ev(phase)
    check_in_air(run, t_ph - 1.0, t_ph + lo - EARLY, f"{phase}, still fast")
    t_l = run.first("landed", 1, t_ph)
    dl = run.since(phase, run.decided(t_l, "landed"), lo - EARLY, lo + FILTER_LAG + LATE, f"landed after {phase}")
    report(test, f"landed {dl:.3f} s into {phase}; speeds below their limits at {slow:.3f} s, "
                 f"LNDFW_TRIG_TIME {d['LNDFW_TRIG_TIME']:g} s")
    return t_l


def test_fixed_wing_roll_out_lands_only_when_slow(landd, codec):
    run = fly(landd, codec, "fw_landing")
    sched, d, t = schedule(codec, "fw_landing"), codec.spec.defaults, "fw_landing"
    assert run.state_at(run.ev("takeoff"))["landed"], "fixed wing not landed on the runway before take-off"
    # The take-off roll: landed ends once the airspeed passes LNDFW_AIRSPD_MAX.
    fast = _rises_above(_phase(sched, "takeoff"), "airspeed", d["LNDFW_AIRSPD_MAX"])
    t_air = run.first("landed", 0, run.ev("takeoff"))
    da = run.since("takeoff", run.decided(t_air, "landed"), fast - EARLY, fast + FILTER_LAG + LATE,
                   "landed left in the take-off roll")
    check_in_air(run, t_air, run.ev("rollout"), "fixed wing in the air")
    t_l = _fw_landing_window(run, sched, "rollout", t)
    check_one_disarm(run, t_l, d["COM_DISARM_LAND"], t)
    _fw_no_other_states(run)
    report(t, f"landed left {da:.3f} s into the take-off roll (airspeed over the limit at {fast:.3f} s)")


def test_fixed_wing_hand_launch_with_launch_detection(landd, codec):
    run = fly(landd, codec, "fw_hand_launch")
    sched, d, t = schedule(codec, "fw_hand_launch"), codec.spec.defaults, "fw_hand_launch"
    assert "FW_LAUN_DETCN_ON=1" in sched.node_params
    runup = _phase(sched, "runup").values
    # The run-up alone would end landed (unit tests: test_fixed_wing.c); here it must not.
    assert runup["airspeed"] > d["LNDFW_AIRSPD_MAX"] and runup["vx"] > d["LNDFW_VEL_XY_MAX"], \
        "the run-up is not faster than the landed limits: it proves nothing"
    for f in run.land(run.ev("arm"), run.ev("throw")):
        assert f.sig["landed"], f"landed lost before the throw, at {f.t - run.t0:.3f} s"
    assert run.state_at(run.ev("throw"))["landed"]
    # The throw: over FW_LAUN_AC_THLD for FW_LAUN_AC_T, then not landed at once.
    assert _phase(sched, "throw").values["ax"] > d["FW_LAUN_AC_THLD"]
    t_air = run.first("landed", 0, run.ev("throw"))
    dl = run.since("throw", run.decided(t_air, "landed"), d["FW_LAUN_AC_T"] - EARLY,
                   d["FW_LAUN_AC_T"] + IMMEDIATE + LATE, "landed left after the throw")
    check_in_air(run, t_air, run.ev("belly_landing"), "hand-launched fixed wing in the air")
    t_l = _fw_landing_window(run, sched, "belly_landing", t)
    check_one_disarm(run, t_l, d["COM_DISARM_LAND"], t)
    _fw_no_other_states(run)
    report(t, f"landed left {dl:.3f} s after the throw began (FW_LAUN_AC_T {d['FW_LAUN_AC_T']:g} s)")


def test_vtol_back_transition_and_vertical_landing(landd, codec):
    run = fly(landd, codec, "vtol_back_transition")
    sched, d, t = schedule(codec, "vtol_back_transition"), codec.spec.defaults, "vtol"
    stage = d["LNDMC_TRIG_TIME"] / 3
    check_takeoff(run, t)
    # Hover, transitions and fixed-wing cruise: no stage of a landing. In the cruise every
    # multicopter thrust condition holds (the lift rotors idle), so only the mode rule
    # keeps maybe landed and landed false.
    assert _phase(sched, "fw_cruise").values["thrust"] <= d["MPC_THR_MIN"]
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE, run.ev("gust"), "VTOL in the air")
    for f in run.land(run.ev("front_transition"), run.ev("hover2")):
        assert not f.sig["freefall"], f"freefall in the transitions at {f.t - run.t0:.3f} s"
    # On the ground in a gust: the multicopter stages run, but an airspeed over
    # LNDFW_AIRSPD_MAX after flight holds landed off.
    gust = _phase(sched, "gust")
    assert gust.values["airspeed"] > d["LNDFW_AIRSPD_MAX"] and gust.duration > 3 * stage + LATE
    t_g = run.ev("gust")
    run.since("gust", run.decided(run.first("ground_contact", 1, t_g), "ground_contact"), *window(stage),
              "ground contact in the gust")
    run.since("gust", run.decided(run.first("maybe_landed", 1, t_g), "maybe_landed"), *window(2 * stage),
              "maybe landed in the gust")
    for f in run.land(t_g, run.ev("touchdown")):
        assert not f.sig["landed"], f"landed in the gust, {f.t - t_g:.3f} s after touchdown"
    # Calm: landed one stage after the filtered airspeed drops below the limit.
    t_l = run.first("landed", 1, run.ev("touchdown"))
    dl = run.since("touchdown", run.decided(t_l, "landed"), stage - EARLY, stage + FILTER_LAG + LATE,
                   "landed once the gust is over")
    check_one_disarm(run, t_l, d["COM_DISARM_LAND"], t)
    report(t, f"landed {dl:.3f} s after the gust ended (one stage {stage:.3f} s plus the airspeed filter)")


def test_velocity_loss_in_flight_neither_lands_nor_disarms(landd, codec):
    run = fly(landd, codec, "sensor_loss")
    t = "sensor_loss"
    t_loss, t_back = run.ev("velocity_loss"), run.ev("velocity_back")
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE, run.ev("touchdown"), "velocity lost in flight")
    # The node notices after the group's timeout (1 s, spec/inputs.yaml) and keeps stepping
    # on its backup timer: land_state heartbeats go on and say which group is lost.
    bit, timeout = group_bit("local_velocity")
    lost = [f for f in run.land(t_loss, t_back + 0.05) + run.of("node_health", t_loss, t_back + 0.05)
            if f.sig["lost_groups"] & bit]
    assert lost, "local_velocity never reported lost during the dropout"
    early = [f for f in lost if f.t < run.events_after["velocity_loss"] + timeout - EARLY]
    assert not early, f"local_velocity reported lost {early[0].t - t_loss:.3f} s into the dropout (timeout 1 s)"
    assert len(run.land(t_loss, t_back)) >= 2, "land_state heartbeats stopped with the velocity frames"
    after = [f for f in run.land(t_back + LOST_CLEARED, run.ev("touchdown")) if f.sig["lost_groups"] & bit]
    assert not after, "local_velocity still lost after it came back"
    # Then the flight lands and disarms as usual.
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"lost reported {min(f.t for f in lost) - t_loss:.3f} s into the dropout")


def test_range_finder_without_reading_triples_the_landing_time(landd, codec):
    run = fly(landd, codec, "range_out")
    t = "range_out"
    t_l = check_landing(run, "touchdown", 3 * codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)


def test_restart_in_the_air_disarms_only_after_a_complete_landing(landd, codec):
    """Kill the node in a hover (SIGKILL: no goodbye), start a new one: the new one must
    not claim a landing in the air, nor disarm before a complete landing after it."""

    def restart(run):
        time.sleep(0.5)
        run.nodes[0].kill()
        run.marks["killed"] = time.time()
        run.nodes.append(landd(tag="restarted"))
        run.marks["restarted"] = run.nodes[-1].t_start

    run = fly(landd, codec, "hover_hold", hooks={"hold": restart}, settle_from="restarted")
    t = "restart_in_air"
    assert len(run.nodes) == 2, "the node was not restarted"
    t_k, t_r = run.marks["killed"], run.marks["restarted"]
    assert not run.disarms(run.t0, t_k), "the first node disarmed in the air"
    new = [f for f in run.frames if f.t >= t_r]
    assert new, "the restarted node sent nothing"
    # From its very first frame to the touchdown: not landed, no request, no disarm.
    check_in_air(run, t_r, run.ev("touchdown"), "restarted node in the air")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"restarted node's first frame {new[0].t - t_r:.3f} s after its start")


def test_restart_on_the_ground_armed_never_disarms(landd, codec):
    """A node restarted while the vehicle sits armed on the ground has seen no take-off:
    it may report landed but must never disarm (docs/semantics.md, restart safety).

    Which way it comes to landed depends on its first step, and each way is checked for
    what it implies. If that step's frame finds every group in, the node keeps its initial
    states, PX4's landed (as PX4 at boot), and must hold landed from its first frame. If a
    group is still missing, every state goes false and the node runs a whole landing
    sequence: one trigger time in its own clock. CI has met both."""

    def restart(run):
        time.sleep(1.5)  # landed (~1 s) but the disarm (~3 s) not yet due
        run.nodes[0].kill()
        run.marks["killed"] = time.time()
        run.nodes.append(landd(tag="restarted"))
        run.marks["restarted"] = run.nodes[-1].t_start

    run = fly(landd, codec, "ground_hold", hooks={"touchdown": restart})
    t_td, t_r, t_off = run.ev("touchdown"), run.marks["restarted"], run.ev("disarmed")
    t_l = run.first("landed", 1, t_td, run.marks["killed"])
    assert t_l is not None, "the first node had not landed before it was killed"
    new = run.nodes[-1]
    t_l2 = run.first("landed", 1, t_r)
    assert t_l2 is not None, "the restarted node never reported landed:\n" + new.stderr
    first = LOG_INITIAL.search(new.stderr)
    assert first, "the restarted node logged no first step:\n" + new.stderr
    t_first = float(first.group(1))
    if int(first.group(2)) == 1:
        path = "kept PX4's initial landed (every group in at its first step)"
        assert run.first("landed", 0, t_r, t_off) is None, \
            "a land_state frame said not landed between the restart and the disarm:\n" + new.stderr
        between(t_l2 - t_r, 0.0, 1.0, "restarted node: start to its first land_state (landed) on the bus")
    else:
        path = "ran a landing sequence (a group missing at its first step)"
        rises = [t for t, s, v in node_log(new) if s == "landed" and v == 1]
        assert rises, "the restarted node logged no landing:\n" + new.stderr
        trig = codec.spec.defaults["LNDMC_TRIG_TIME"]
        between(rises[0] - t_first, trig - EARLY, 2.5, "restarted node: first step to landed, node clock")
        between(t_l2 - t_r, trig - EARLY, 2.5, "restarted node: start to landed on the bus")
    assert t_off - t_l2 > codec.spec.defaults["COM_DISARM_LAND"] + LATE, "flight too short to tell"
    assert run.disarms() == [], "a disarm frame from a node that never saw a take-off:\n" + new.stderr
    report("restart_on_ground", f"restarted node {path}: landed {t_l2 - t_r:.3f} s after its start on the bus, "
                                f"{t_off - t_l2:.1f} s armed on the ground without a disarm")


def test_bad_frames_change_nothing_and_are_counted(landd, codec, normal_run):
    ref, _ = normal_run
    run = fly(landd, codec, "bad_frames")
    t = "bad_frames"
    sent = run.sent
    assert sum(sent[k] for k in ("dlc", "rtr", "unknown", "range")) > 100, f"too few bad frames sent: {sent}"
    compare_transitions(ref, ref.t0, ref.end + 0.3, run, run.t0, run.end + 0.3, "with bad frames")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    # Every frame reached the node and was counted under its cause. Unknown IDs never get
    # there: the node's kernel filter passes only the input IDs (runtime/linux/socketcan.h).
    check_node_counters(run, {"rx_frames": sent["good"] + sent["dlc"] + sent["rtr"] + sent["range"],
                              "rejected_dlc": sent["dlc"], "rejected_rtr": sent["rtr"],
                              "rejected_range": sent["range"], "rejected_unknown": 0,
                              "rejected_error": 0, "rejected_invalid": 0}, t)
    assert re.search(rf"{sent['dlc']} wrong-dlc, 0 unknown-id, {sent['rtr']} rtr, 0 error-frame, "
                     rf"{sent['range']} out-of-range", run.nodes[0].stderr), \
        "landd's exit summary does not count the bad frames:\n" + run.nodes[0].stderr.splitlines()[-1]


def _ip_link(state: str) -> None:
    cmd = ["ip", "link", "set", IFACE, state]
    if os.geteuid() != 0:
        cmd = ["sudo", "-n"] + cmd
    subprocess.run(cmd, check=True, timeout=30)


def test_link_down_and_up_mid_flight(landd, codec):
    """ip link set vcan0 down for 1.5 s in a hover: the node keeps running, says so on
    stderr, reopens its socket and carries on to a normal landing and disarm."""

    def bounce_link(run):
        time.sleep(0.5)
        run.marks["down"] = time.time()
        _ip_link("down")
        try:
            time.sleep(1.5)
        finally:
            _ip_link("up")
            run.marks["up"] = time.time()

    try:
        run = fly(landd, codec, "hover_hold", hooks={"hold": bounce_link}, settle_from="up")
    finally:
        _ip_link("up")  # whatever happened, leave the bus up for the next test
    t = "link"
    node = run.nodes[0]
    err = node.stderr
    assert node.rc == 0, "landd did not survive the link going down"
    assert re.search(rf"{IFACE}: link down", err), f"no 'link down' on landd's stderr:\n{err}"
    assert re.search(rf"{IFACE}: link up", err), f"no 'link up' on landd's stderr:\n{err}"
    t_down, t_up = run.marks["down"], run.marks["up"]
    back = run.land(t_up)
    assert back, "no land_state after the link came back"
    check_in_air(run, run.ev("takeoff") + TAKEOFF_RAMP + LATE, run.ev("touchdown"), "around the link outage")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], t)
    report(t, f"down {t_up - t_down:.2f} s, first land_state {back[0].t - t_up:.3f} s after up, "
              f"{run.send_errors} player sends failed meanwhile")


def _replay(landd, codec, log: Path, tag: str) -> Run:
    """Plays a candump log of the normal flight into a fresh node with canplayer. The
    capture also keeps thrust_status, sent once in every tick: its n-th frame is tick n,
    so each phase gets the exact time its first tick reached the bus."""
    sched = schedule(codec, "normal")
    cap = Capture(codec, raw=("thrust_status",))
    try:
        node = landd(tag=tag)
        node.wait_ready(cap)
        subprocess.run(["canplayer", "-I", str(log), f"{IFACE}={IFACE}"], check=True, timeout=120)
        end = time.time()
        time.sleep(PERIOD + 0.3)
        assert node.stop() == 0, node.stderr
        ticks = [t for t, _, _ in cap.raw]
        assert len(ticks) == len(sched.ticks), \
            f"{len(ticks)} thrust_status frames replayed, the flight has one in each of {len(sched.ticks)} ticks"
        run = Run(codec, cap.since(node.t_start), {}, ticks[0], end, [node])
        for e, t in sched.events.items():
            i = int(round(t / flight.TICK_S))
            run.events[e] = ticks[i]
            run.events_after[e] = ticks[i] + 0.002  # local_velocity follows within the tick
        return run
    finally:
        cap.close()


def test_candump_recording_replays_with_canplayer(landd, codec, normal_run):
    live, log = normal_run
    assert log.stat().st_size > 0
    lines = log.read_text().splitlines()
    assert len(lines) >= live.sent["good"] * 0.99, f"candump -l recorded {len(lines)} of {live.sent['good']}"
    run = _replay(landd, codec, log, "replay")
    compare_transitions(live, live.t0, live.end + 0.3, run, run.t0, run.end + 0.3, "canplayer replay of candump -l")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, "candump_replay")
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], "candump_replay")


def test_flight_log_command_replays_with_canplayer(landd, codec, normal_run, tmp_path, capsys):
    """`landtools flight log` (run in-process: another interpreter costs 20 s in the VM) writes a
    candump -l file that canplayer -I plays into the node like the live flight."""
    live, _ = normal_run
    log = tmp_path / "normal.log"
    with open(log, "w") as f:
        old, sys.stdout = sys.stdout, f
        try:
            assert flight_command.main(["log", "--scenario", "normal", "--iface", IFACE]) == 0
        finally:
            sys.stdout = old
    run = _replay(landd, codec, log, "flightlog")
    compare_transitions(live, live.t0, live.end + 0.3, run, run.t0, run.end + 0.3,
                        "canplayer replay of landtools flight log")
    t_l = check_landing(run, "touchdown", codec.spec.defaults["LNDMC_TRIG_TIME"] / 3, "flight_log_replay")
    check_one_disarm(run, t_l, codec.spec.defaults["COM_DISARM_LAND"], "flight_log_replay")


def test_sigint_exits_cleanly_with_a_summary(landd, codec):
    cap = Capture(codec)
    try:
        node = landd(tag="sigint")
        node.wait_ready(cap)
        rc = node.stop(signal.SIGINT)
    finally:
        cap.close()
    assert rc == 0, f"landd exited with {rc} on SIGINT:\n{node.stderr}"
    assert "SIGINT" in node.stderr and "landd: exit:" in node.stderr, node.stderr
