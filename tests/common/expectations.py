"""The timing expectations of the scenario tests, in one place: tests/vcan/test_scenarios.py
(the Linux node on vcan0) and tests/firmware/test_live.py (the firmware over SLCAN) both
judge their flights by these; pytest finds it through pyproject.toml's pythonpath. It
imports nothing of the vcan set-up, so it can be imported where vcan0 does not exist. Why each margin is what it is: test_scenarios.py's
docstring."""
from typing import Tuple

EARLY = 0.05  # s: how much earlier than the spec a duration may come out (rounding, 10 ms steps)
LATE = 0.6  # s: how much later (a slow VM; still well under the shortest distinction tested)
NODE_CLOCK = 0.06  # s: the same, in the node's clock (steps every 10 ms, backup step 50 ms)
IMMEDIATE = 0.25  # s: "leaves the state immediately" must beat one stage dwell (0.333 s)
RELATIVE = 0.3  # s: the same transition in two runs of one flight
PERIOD = 1.0  # s: land_state heartbeat, node_status and node_health (spec/frames.yaml)

TAKEOFF_RAMP = 0.5  # s: landed is left within the thrust ramp-up (landtools.flight Profile.takeoff)
LOST_CLEARED = PERIOD + 0.35  # s after a group comes back by which no frame reports it lost
DISARM_REQUEST_MATCH = 0.1  # s: land_state's disarm_request and the disarm frame, apart at most


def window(nominal: float, step: float = 0.0) -> Tuple[float, float]:
    """(lo, hi) for a duration the spec says is `nominal`. `step`: the period at which the
    node steps beyond its 10 ms (a flight sent at lower rates, landtools.flight.build's
    min_period): a decision can come up to one such step later, never earlier."""
    return nominal - EARLY, nominal + LATE + step
