"""The converter rounds thrust up to its frame's step (landtools/px4log/frames.py ROUND_UP):
that keeps `thrust <= limit` as PX4 judged it for a limit on the step grid, which holds
only while every comparison the spec makes on thrust is `<=`."""
import glob
import os
import re

import numpy as np
import pytest
import yaml

from landtools.px4log import frames

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def enc():
    return frames.Encoders().frames["thrust_status"]


def thrust_out(enc, v):
    data, _ = enc.encode({"thrust": v, "hover_thrust": float("nan"), "hte_valid": 0.0})
    return enc.decode(data)["thrust"]


@pytest.mark.parametrize("v,limit", [(0.090040, 0.09), (0.09001, 0.09), (0.300001, 0.3), (0.5000999, 0.5)])
def test_above_a_limit_on_the_grid_stays_above(enc, v, limit):
    assert thrust_out(enc, v) > limit + 1e-9


@pytest.mark.parametrize("v", [0.09, 0.08999, 0.3, 0.0, 0.12345])
def test_at_or_below_stays_at_or_below_the_next_step(enc, v):
    limit = np.ceil(v / 0.0001 - 1e-3) * 0.0001     # the smallest grid value at or above v
    out = thrust_out(enc, v)
    assert out <= limit + 1e-9 and out >= v - 1e-9


def test_a_float32_limit_itself_is_not_a_step_up(enc):
    assert thrust_out(enc, float(np.float32(0.08) + np.float32(0.01))) == pytest.approx(0.09, abs=1e-9)


def test_every_spec_comparison_on_thrust_is_at_most():
    """A `thrust < x`, `>`, `>=` or `==` in a vehicle would make rounding up wrong for it."""
    seen = 0
    for path in glob.glob(os.path.join(ROOT, "spec", "vehicles", "*.yaml")):
        with open(path) as f:
            text = yaml.safe_dump(yaml.safe_load(f))
        for m in re.finditer(r"(?<![\w.])thrust(?![\w])\s*(<=|>=|==|!=|<|>)?", text):
            if m.group(1) is None:
                continue
            seen += 1
            assert m.group(1) == "<=", f"{os.path.basename(path)}: thrust {m.group(1)} ..."
        assert not re.search(r"(<=|>=|==|!=|<|>)\s*thrust(?![\w])", text), path
    assert seen >= 3   # mc: low_thrust, minimum_thrust; mc_px4v1_9: low_thrust
