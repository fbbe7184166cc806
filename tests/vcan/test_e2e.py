"""End-to-end protection on a real bus: the node built from the E2E variant spec
(tests/e2e/make_spec.py, make e2e-node) flies the hover-hold flight with every frame that
has room protected, and faults injected into the protected frames during the hold:

  - one of each: a corrupted byte, a repeated frame, two frames lost, two frames swapped,
    a frame protected with another frame's data ID, a counter of 15 with a good CRC; and
    a corrupted vehicle_status;
  - 2 s of corrupted angular_rate frames, four times its group's 0.5 s timeout.

Asserted: no landing state in the air, the angular_rate group reported lost during the
long fault and back after it, the landing and its one disarm on time, node_e2e counting
exactly what landtools/e2e.py (a receiver written separately from the C one) makes
of the very frames sent, and every land_state and disarm frame the node sent passing that
receiver in sequence.
"""
from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Dict, List, Tuple

import pytest
from test_scenarios import (LATE, ROOT, check_in_air, check_landing, check_one_disarm, fly, group_bit,  # noqa: F401
                            report, running_nodes)

from landtools import e2e, flight, spec as landspec
from landtools.codec import Codec

VARIANT = Path(os.environ.get("LANDD_E2E_DIR") or ROOT / "build" / "e2e")
NODE = VARIANT / "build" / "landd"
FAULT_FRAME = "angular_rate"
LONG_FAULT = 200  # frames: 2 s at 100 Hz, so that a 1 s heartbeat falls in the lost part
LONG_FAULT_AT = 450  # the 450th frame of the 7 s hold: after the node's 10 s settle time


@pytest.fixture(scope="module")
def vcodec():
    assert NODE.is_file() and os.access(NODE, os.X_OK), f"{NODE}: not built (make e2e-node)"
    return Codec(landspec.load(VARIANT / "gen" / "landd.dbc", VARIANT / "spec"))


@pytest.fixture
def e2e_landd(tmp_path):
    yield from running_nodes(tmp_path, NODE)


def _frames_in(sched: flight.Schedule, name: str, phase: str) -> List[Tuple[int, int]]:
    """(tick, position) of each frame `name` in the phase, in order."""
    t0, t1 = sched.events[phase], sched.phase_ends[phase]
    return [(k, i) for k, tk in enumerate(sched.ticks) if t0 <= tk.t < t1
            for i, f in enumerate(tk.frames) if f.name == name]


def _with_faults(sched: flight.Schedule, codec: Codec) -> Tuple[flight.Schedule, Dict[str, float]]:
    """A copy of the schedule with the faults of the module docstring put into the hold.
    Returns it and, for the checks, when the long fault starts and ends (schedule s)."""
    s = copy.deepcopy(sched)
    cfg = codec.e2e[FAULT_FRAME]
    at = _frames_in(s, FAULT_FRAME, "hold")
    assert len(at) > 500, f"only {len(at)} {FAULT_FRAME} frames in the hold"

    def frame(n):
        k, i = at[n]
        return s.ticks[k].frames[i]

    def corrupt(f, byte=0):
        d = bytearray(f.data)
        d[byte] ^= 0x01
        f.data = bytes(d)

    corrupt(frame(20))
    k, i = at[40]
    s.ticks[k].frames.insert(i + 1, copy.copy(frame(40)))                 # repeated
    at = _frames_in(s, FAULT_FRAME, "hold")                                # positions moved
    for n in (61, 60):                                                     # two lost
        k, i = at[n]
        del s.ticks[k].frames[i]
    at = _frames_in(s, FAULT_FRAME, "hold")
    frame(80).data, frame(81).data = frame(81).data, frame(80).data        # swapped
    other = e2e.Config(codec.e2e["vehicle_status"].data_id, cfg.length, cfg.crc_byte, cfg.counter_byte,
                       cfg.counter_shift, cfg.max_delta)
    frame(100).data = other.protect(frame(100).data, cfg.counter(frame(100).data))   # another data ID
    d = bytearray(frame(120).data)                                         # counter 15, good CRC
    d[cfg.counter_byte] |= 0xF << cfg.counter_shift
    d[cfg.crc_byte] = cfg.crc(bytes(d))
    frame(120).data = bytes(d)
    vs = _frames_in(s, "vehicle_status", "hold")
    k, i = vs[5]
    corrupt(s.ticks[k].frames[i], byte=3)
    first, last = LONG_FAULT_AT, LONG_FAULT_AT + LONG_FAULT - 1            # the long fault
    for n in range(first, last + 1):
        corrupt(frame(n), byte=n % 6)
    t_fault = (s.ticks[at[first][0]].t, s.ticks[at[last][0]].t)
    return s, {"fault_start": t_fault[0], "fault_end": t_fault[1]}


def _expected_counters(sched: flight.Schedule, codec: Codec) -> Dict[str, int]:
    """What a receiver makes of every protected frame as sent, in order."""
    rx = {n: e2e.Receiver(c) for n, c in codec.e2e.items() if n in codec.spec.input_frames}
    by = {s: 0 for s in (e2e.OK, e2e.OK_SOME_LOST, e2e.INITIAL, e2e.REPEATED, e2e.WRONG_SEQUENCE, e2e.WRONG_CRC,
                         e2e.BAD_COUNTER)}
    for tk in sched.ticks:
        for f in tk.frames:
            if f.name in rx and not f.rtr and len(f.data) == rx[f.name].cfg.length:
                by[rx[f.name].receive(f.data)] += 1
    return {"e2e_accepted": by[e2e.OK] + by[e2e.OK_SOME_LOST] + by[e2e.INITIAL],
            "e2e_lost": sum(r.lost for r in rx.values()),
            "rejected_e2e_crc": by[e2e.WRONG_CRC], "rejected_e2e_repeated": by[e2e.REPEATED],
            "rejected_e2e_sequence": by[e2e.WRONG_SEQUENCE], "rejected_e2e_counter": by[e2e.BAD_COUNTER]}


def test_protected_frames_with_injected_faults(e2e_landd, vcodec):
    t = "e2e"
    base = flight.build("hover_hold", 1.0, vcodec)
    sched, marks = _with_faults(base, vcodec)
    expect = _expected_counters(sched, vcodec)
    # The faults are there and each kind is seen (a sanity check of the injection itself).
    assert expect["rejected_e2e_crc"] >= LONG_FAULT + 3 and expect["rejected_e2e_repeated"] >= 1
    assert expect["rejected_e2e_sequence"] >= 1 and expect["rejected_e2e_counter"] == 1 and expect["e2e_lost"] >= 2
    run = fly(e2e_landd, vcodec, "hover_hold", sched=sched)

    # Lost input: every report (land_state, node_health) says the group is lost from its
    # timeout (+ a backup step and LATE) into the long fault to the fault's end, none says
    # so before the timeout, and the last before the touchdown has it back. Nothing lands.
    f0, f1 = run.t0 + marks["fault_start"], run.t0 + marks["fault_end"]
    bit, timeout = group_bit(FAULT_FRAME, vcodec.spec)

    def reports(a, b):
        return sorted(run.land(a, b) + run.of("node_health", a, b), key=lambda f: f.t)

    during = reports(f0 + timeout + 0.05 + LATE, f1)
    assert during, "no land_state or node_health during the long fault"
    assert all(f.sig["lost_groups"] & bit for f in during), \
        f"{FAULT_FRAME} not reported lost throughout {LONG_FAULT} corrupted frames"
    assert not any(f.sig["lost_groups"] & bit for f in reports(run.ev("hold"), f0 + timeout - 0.02)), \
        f"{FAULT_FRAME} reported lost before the long fault reached its timeout (a single bad frame did it?)"
    after = reports(f1 + 0.3, run.ev("touchdown"))
    assert after and not after[-1].sig["lost_groups"] & bit, f"{FAULT_FRAME} still lost after the fault"
    check_in_air(run, run.ev("hold"), run.ev("touchdown"), "E2E faults in the hold")

    # The landing and its one disarm, on time, as without faults.
    t_l = check_landing(run, "touchdown", vcodec.spec.defaults["LNDMC_TRIG_TIME"] / 3, t)
    check_one_disarm(run, t_l, vcodec.spec.defaults["COM_DISARM_LAND"], t)

    # Every protected frame counted as the independent receiver judged it.
    st = run.of("node_e2e", run.end)
    assert st, "no node_e2e after the flight"
    got = st[-1].sig
    widths = {s.name: s.length for s in vcodec.msg["node_e2e"].signals}
    for k, v in expect.items():
        assert got[k] == v % (1 << widths[k]), f"node_e2e {k} = {got[k]}, expected {v} ({got})"
    total = sum(len(tk.frames) for tk in sched.ticks)
    status = run.of("node_status", run.end)[-1].sig
    assert status["rx_frames"] == total % (1 << 16), f"node_status rx_frames {status['rx_frames']}, sent {total}"

    # The node's protected outputs pass the receiver in sequence: nothing lost, repeated or
    # corrupted between the node and the bus.
    outs = 0
    for name in ("land_state", "disarm"):
        rx = e2e.Receiver(vcodec.e2e[name])
        frames = run.of(name)
        assert frames, f"no {name} frame"
        for n, f in enumerate(frames):
            status_ = rx.receive(f.data)
            assert status_ == (e2e.INITIAL if n == 0 else e2e.OK), f"{name} #{n}: {status_}"
            outs += 1
    first_lost = next(f.t for f in reports(f0, f1) if f.sig["lost_groups"] & bit)
    report(t, f"node_e2e {got}; {outs} protected outputs checked; {FAULT_FRAME} first reported lost "
              f"{first_lost - f0:.3f} s into a {f1 - f0:.2f} s fault")
