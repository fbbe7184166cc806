"""The generator refuses a spec beyond the core's capacity itself (generator/model.py
MAX_*), before any C is built: its limits must lie within the ceilings runtime/core/landd.h
allows for the LANDD_MAX_* it derives from the spec (gen/landd_limits.h), and its longest
dwell must be the core's."""
import re
from pathlib import Path

from conftest import ROOT
from generator import expr, model

HEADER = (Path(ROOT) / "runtime" / "core" / "landd.h").read_text()


def _define(name):
    m = re.search(rf"#define {name} (\d+)u?\b", HEADER)
    assert m, f"{name} not found in runtime/core/landd.h"
    return int(m.group(1))


def _ceiling(name):
    """N of the core's `#if ... name > N ...` refusal of a limit too large for its types."""
    m = re.search(rf"{name} > (\d+)", HEADER)
    assert m, f"no ceiling for {name} in runtime/core/landd.h"
    return int(m.group(1))


def test_capacity_limits_are_within_the_cores():
    for mine, theirs in (("MAX_PARAMS", "LANDD_MAX_PARAMS"), ("MAX_GROUPS", "LANDD_MAX_GROUPS"),
                         ("MAX_TIMERS", "LANDD_MAX_TIMERS"), ("MAX_HOLDS", "LANDD_MAX_HOLDS"),
                         ("MAX_SIGNALS", "LANDD_MAX_SIGNALS"), ("MAX_FLAGS", "LANDD_MAX_FLAGS")):
        assert 1 <= getattr(model, mine) <= _ceiling(theirs), mine
    # The node's masks of parameters (param_blob, the store) and groups are 32-bit.
    assert model.MAX_PARAMS <= 32 and model.MAX_GROUPS <= 32
    assert model.MAX_DWELL_S == _define("LANDD_MAX_DWELL_S")


def test_float_limits_are_ieee_single():
    import struct
    assert struct.unpack("<f", struct.pack("<I", 0x7F7FFFFF))[0] == expr.FLT_MAX
    assert struct.unpack("<f", struct.pack("<I", 0x00800000))[0] == expr.FLT_MIN
