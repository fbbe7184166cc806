"""A vehicle's own C file defines LANDD_<VEHICLE>_F_/_H_/_K_ macros beside landd_gen.h's: a
vehicle whose name makes one of them a name the shared headers define (a parameter, a signal,
a group...) is a spec error at its name, not generated C that does not build."""
import re

import pytest
import yaml

from conftest import run_generator, snapshot


def _fw_names(spec):
    doc = yaml.safe_load((spec / "vehicles" / "fw.yaml").read_text())
    flags = [next(iter(el.values())) for el in doc["elements"]
             if next(iter(el)) in ("state", "condition", "timer")]
    holds = [el["hold"] for el in doc["elements"] if "hold" in el]
    return flags, holds, list(doc.get("constants") or {})


def _add_param(spec, name):
    p = spec / "params.yaml"
    text = p.read_text()
    assert "\nparameters:\n" in text
    p.write_text(text.replace("\nparameters:\n", f"\nparameters:\n  {name}:\n    type: float\n    default: 0.0\n"
                                                 f"    min: 0.0\n    max: 1.0\n    description: clash\n", 1))


@pytest.mark.parametrize("kind", ["F", "H", "K"])
def test_a_vehicle_whose_macros_meet_a_parameters_is_refused_at_its_name(workspace, kind):
    spec = workspace / "spec"
    flags, holds, consts = _fw_names(spec)
    member = {"F": flags, "H": holds, "K": consts}[kind]
    if not member:
        pytest.fail(f"fw.yaml has no {kind} element to test with")
    name = f"{kind}_{member[0].upper()}"[:16]
    if len(f"{kind}_{member[0].upper()}") > 16:
        pytest.fail(f"{kind}_{member[0]} is too long for a parameter name")
    _add_param(spec, name)
    fw = spec / "vehicles" / "fw.yaml"
    text = fw.read_text()
    assert text.count("\nvehicle: fw\n") == 1
    fw.write_text(text.replace("\nvehicle: fw\n", "\nvehicle: param\n"))
    line = text[: text.index("\nvehicle: fw\n")].count("\n") + 2
    before = snapshot(workspace / "gen")
    r = run_generator(str(spec), str(workspace / "gen"))
    assert r.returncode != 0, "generated although LANDD_PARAM_" + name + " is defined twice"
    first = r.stderr.splitlines()[0]
    assert re.match(rf"^spec/vehicles/fw\.yaml:{line}:10: vehicle: 'param': its \w+ {re.escape(member[0])} becomes "
                    rf"the C name LANDD_PARAM_{re.escape(name)}, as parameters\.{name} \(line \d+\) does: rename "
                    r"the vehicle$", first), first
    assert snapshot(workspace / "gen") == before
