"""The generator refuses a spec beyond the core's capacity itself (generator/model.py
MAX_*), so its limits must be the core's (runtime/core/landd.h LANDD_MAX_*)."""
import re
from pathlib import Path

from conftest import ROOT
from generator import expr, model

HEADER = (Path(ROOT) / "runtime" / "core" / "landd.h").read_text()


def _define(name):
    m = re.search(rf"#define {name} (\d+)u?\b", HEADER)
    assert m, f"{name} not found in runtime/core/landd.h"
    return int(m.group(1))


def test_capacity_limits_are_the_cores():
    for mine, theirs in (("MAX_PARAMS", "LANDD_MAX_PARAMS"), ("MAX_GROUPS", "LANDD_MAX_GROUPS"),
                         ("MAX_TIMERS", "LANDD_MAX_TIMERS"), ("MAX_HOLDS", "LANDD_MAX_HOLDS"),
                         ("MAX_SIGNALS", "LANDD_MAX_SIGNALS"), ("MAX_FLAGS", "LANDD_MAX_FLAGS"),
                         ("MAX_DWELL_S", "LANDD_MAX_DWELL_S")):
        assert getattr(model, mine) == _define(theirs), mine


def test_float_limits_are_ieee_single():
    import struct
    assert struct.unpack("<f", struct.pack("<I", 0x7F7FFFFF))[0] == expr.FLT_MAX
    assert struct.unpack("<f", struct.pack("<I", 0x00800000))[0] == expr.FLT_MIN
