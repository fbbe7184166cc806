"""landtools.flight.build's min_period (the live firmware tests' slower schedule): every
input's period is floored at it and nothing else changes: the same phases at the same
ticks, the same values in the frames that remain, vehicle_status still on change."""
import pytest

from landtools import flight
from landtools.codec import Codec

CODEC = Codec()


def sends(sched, name):
    fid = CODEC.frame_id(name)
    return [(k, f.data) for k, tk in enumerate(sched.ticks) for f in tk.frames if f.id == fid]


@pytest.mark.parametrize("scenario", ["normal", "sensor_loss"])
def test_periods_floored_at_min_period(scenario):
    full = flight.build(scenario, 1.0, CODEC)
    slow = flight.build(scenario, 1.0, CODEC, min_period=0.04)
    assert slow.events == full.events and slow.duration == full.duration
    floor = 4  # ticks of 10 ms
    silent = {n for ph in flight.SCENARIOS[scenario].make(1.0).phases for n in ph.silent}
    for name in flight.SEND_ORDER:
        period = max(floor, round(CODEC.period(name) / flight.TICK_S))
        a, b = sends(full, name), sends(slow, name)
        assert b and len(b) < len(a) or period == round(CODEC.period(name) / flight.TICK_S), name
        gaps = {y[0] - x[0] for x, y in zip(b, b[1:])}
        if name in flight.ON_CHANGE:
            assert max(gaps) <= period, f"{name}: a gap of {max(gaps)} ticks"
        elif name in silent:
            assert min(gaps) == period, f"{name}: gaps {sorted(gaps)}"
        else:
            assert gaps == {period}, f"{name}: gaps {sorted(gaps)}, expected {period} ticks"
        # The frames that remain carry what the full schedule sent at that tick. (Payloads
        # with an E2E counter differ in the counter: it counts the frames actually sent.)
        if name not in CODEC.e2e:
            at = dict(a)
            assert all(at[k] == d for k, d in b), f"{name}: other values than the full schedule's"


def test_vehicle_status_still_sent_on_change():
    slow = flight.build("normal", 1.0, CODEC, min_period=0.04)
    ks = {k for k, _ in sends(slow, "vehicle_status")}
    assert round(slow.events["arm"] / flight.TICK_S) in ks  # arming goes out at once


def test_min_period_must_be_a_multiple_of_the_tick():
    for bad in (-0.01, 0.015):
        with pytest.raises(ValueError):
            flight.build("normal", 1.0, CODEC, min_period=bad)
