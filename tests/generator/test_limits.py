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


def test_an_expression_tree_never_deeper_than_the_written_out_limit():
    """The parser's own limit is what model's expansion check allows: nothing it could
    generate is refused earlier."""
    assert expr.MAX_TREE_DEPTH == model.MAX_EXPANDED_DEPTH


MB = 1 << 20
OPS = ["+", "*", "-", "or", "and", "??", "not", "("]


def _huge(op, size=MB):
    if op == "-":
        return "-" * size + "vx"
    if op == "not":
        return "not " * (size // 4) + "landed"
    if op == "(":
        return "(" * (size // 2) + "vx" + ")" * (size // 2)
    return f" {op} ".join(["vx"] * (size // (len(op) + 4)))


import pytest  # noqa: E402


@pytest.mark.slow   # seconds each; the 64 KiB spec case below stays in make check
@pytest.mark.parametrize("op", OPS)
def test_a_megabyte_expression_is_an_expression_error(op):
    with pytest.raises(expr.ExprError):
        expr.parse(_huge(op))


@pytest.mark.parametrize("op,size", [pytest.param("+", MB, marks=pytest.mark.slow), ("??", 64 << 10)])
def test_a_huge_expression_in_the_spec_is_a_spec_error_not_a_recursion_error(workspace, op, size):
    from conftest import run_generator
    p = workspace / "spec" / "vehicles" / "mc.yaml"
    text = p.read_text()
    old = "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX"
    assert text.count(old) == 1
    p.write_text(text.replace(old, f"expr: \"{_huge(op, size)} <= LNDMC_XY_VEL_MAX\""))
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr[-2000:]
    first = r.stderr.splitlines()[0]
    assert re.match(r"^spec/vehicles/mc\.yaml:\d+:\d+: elements\.no_horizontal_movement\.expr: "
                    r"(more than 150 operations one inside the other|nested deeper than 64 levels)", first), first[:300]
