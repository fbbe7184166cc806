"""Generated documentation: the parameter reference and the state diagrams (generator/docs.py).

Freshness of gen/params.md and gen/landd_*.dot is test_output.py's (every file in gen/);
here: that they say what the spec says, that a spec edit shows in the diagram, and that
Debian's graphviz renders them deterministically."""
import os
import re
import shutil
import subprocess

import pytest
from conftest import ROOT, run_generator

from generator import docs
from generator.model import load_spec

import paths  # tests/common: the checkout's spec/ and gen/, or an edited copy's

SPEC = load_spec(str(paths.SPEC))
VEHICLES = {v.name: v for v in SPEC.vehicles}


def gen(name):
    return open(paths.GEN / name, encoding="utf-8").read()


def test_expand_replaces_whole_let_names_only():
    lets = {"dwell": "T / 3 * k", "k": "(lost ? 3 : 1)"}
    assert docs.expand("dwell + dwell_extra + x.dwell", lets) == "(T / 3 * ((lost ? 3 : 1))) + dwell_extra + x.dwell"
    assert docs.expand(0.3, lets) == "0.3"


def test_parameter_reaches_the_states_it_changes():
    u = {p: {v: (states, readers) for v, states, readers in rows} for p, rows in docs.param_usage(SPEC).items()}
    for v in VEHICLES:
        assert "disarm_request" in u["COM_DISARM_LAND"][v][0]
    assert u["LNDMC_TRIG_TIME"]["mc"][0] == ["ground_contact", "landed", "maybe_landed"]
    # through a condition, not through the state chain: landed reads maybe_landed, not the limit
    assert u["LNDMC_XY_VEL_MAX"]["mc"][0] == ["ground_contact", "in_ground_effect"]
    assert u["LNDMC_XY_VEL_MAX"]["mc"][1] == ["no_horizontal_movement"]
    assert "landed" in u["LNDFW_TRIG_TIME"]["fw"][0]
    assert "mc" not in u["LNDFW_TRIG_TIME"]          # a fixed-wing parameter, not read by the multicopter


def test_parameter_reference_lists_every_parameter_and_rule():
    text = gen("params.md")
    for p in SPEC.params:
        row = next(l for l in text.split("\n") if l.startswith(f"| [{p.name}]"))
        cells = [c.strip() for c in row.split("|")[1:-1]]
        assert cells[3:6] == [f"{p.default:g}", f"{p.min:g}", f"{p.max:g}"], p.name
        assert f"\n## {p.name}\n" in text
    for r in SPEC.rules:
        assert f"| `{r.name}` |" in text
        for name in re.findall(r"[A-Z][A-Z0-9_]+", r.text):       # every parameter of a rule cites it
            section = text.split(f"\n## {name}\n")[1].split("\n## ")[0]
            assert f"Rule `{r.name}`" in section


def edges(dot):
    return {(a, b) for a, b in re.findall(r"^  (\w+) -> (\w+) ", dot, re.M)}


def test_multicopter_diagram_is_the_landing_chain():
    dot = gen("landd_mc.dot")
    assert edges(dot) == {("in_air", "ground_contact"), ("ground_contact", "maybe_landed"),
                          ("maybe_landed", "landed"), ("landed", "disarm_request"),
                          ("in_air", "freefall"), ("in_air", "in_ground_effect"),
                          # the 8-second rule: maybe landed without a vertical estimate
                          ("in_air", "minimum_thrust_long"), ("minimum_thrust_long", "maybe_landed")}
    assert re.search(r"minimum_thrust_long \[shape=ellipse", dot)
    # dwell times are formulas of parameters, lets written out
    assert "[held for (LNDMC_TRIG_TIME / 3 * (dist_observable == 1" in dot
    assert "[held for COM_DISARM_LAND s]" in dot
    assert "FREEFALL_TIME = 0.3 s" in dot


def test_fixed_wing_diagram_marks_states_it_does_not_have():
    dot = gen("landd_fw.dot")
    assert edges(dot) == {("in_air", "landed"), ("landed", "disarm_request")}
    assert re.search(r"freefall \[[^\]]*dashed[^\]]*never true", dot)


def test_a_dwell_change_shows_in_the_diagram_diff(workspace):
    p = workspace / "spec" / "vehicles" / "common.yaml"
    p.write_text(p.read_text().replace("    rise: COM_DISARM_LAND\n", "    rise: COM_DISARM_LAND * 2\n"))
    shutil.rmtree(workspace / "gen")
    assert run_generator(str(workspace / "spec"), str(workspace / "gen")).returncode == 0
    before, after = gen("landd_mc.dot").split("\n"), (workspace / "gen" / "landd_mc.dot").read_text().split("\n")
    changed = [l for l in after if l not in before]
    assert len(changed) == 1 and "landed -> disarm_request" in changed[0] and "COM_DISARM_LAND * 2 s" in changed[0]


@pytest.mark.parametrize("vehicle", sorted(VEHICLES))
def test_graphviz_renders_every_diagram_deterministically(vehicle, tmp_path):
    assert shutil.which("dot"), "graphviz missing: scripts/install-deps installs it"
    src = os.path.join(paths.GEN, f"landd_{vehicle}.dot")
    outs = []
    for i in range(2):
        r = subprocess.run(["dot", "-Tsvg", src], capture_output=True)
        assert r.returncode == 0 and r.stderr == b"", r.stderr
        outs.append(r.stdout)
    assert outs[0] == outs[1]
    svg = outs[0].decode()
    for s in SPEC.states:
        assert f"<title>{s}</title>" in svg


def test_timer_chains_show_as_nodes_with_previous_step_edges():
    """PX4 1.8-1.9 ran its stages as timers reading each other's previous value: the diagram
    shows those timers, dashed where a stage reads the one before it through prev()."""
    dot = gen("landd_mc_px4v1_9.dot")
    assert {("ground_contact_h", "maybe_landed_h"), ("maybe_landed_h", "landed_h"), ("landed_h", "landed"),
            ("maybe_landed_h", "maybe_landed"), ("ground_contact_h", "ground_contact")} <= edges(dot)
    assert re.search(r"^  maybe_landed_h -> landed_h \[.*style=dashed\];$", dot, re.M)
    assert not re.search(r"^  landed_h -> landed \[.*style=dashed", dot, re.M)
