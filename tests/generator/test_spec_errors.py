"""Each kind of spec error: one line file:line:column: key: what is expected, a non-zero
exit, and gen/ byte-for-byte unchanged."""
import re

import pytest

from conftest import run_generator, snapshot

# (id, file, text to replace, replacement, key expected in the message, words expected)
CASES = [
    ("yaml-syntax", "params.yaml", "    default: 1.0\n    min: 0.1\n    max: 10.0\n    description: Total", "    default: [1.0\n    min: 0.1\n    max: 10.0\n    description: Total", "<yaml>", "YAML syntax"),
    ("unknown-key", "params.yaml", "  LNDMC_TRIG_TIME:\n    type: float\n    unit: s\n", "  LNDMC_TRIG_TIME:\n    type: float\n    defualt: 1.0\n    unit: s\n",
     "parameters.LNDMC_TRIG_TIME.defualt", "unknown key"),
    ("wrong-type", "params.yaml", "    default: 0.25\n", "    default: fast\n", "parameters.LNDMC_Z_VEL_MAX.default",
     "expected a number"),
    ("missing-key", "params.yaml", "    unit: m/s\n    default: 1.5\n", "    unit: m/s\n", "parameters.LNDMC_XY_VEL_MAX.default",
     "missing required key"),
    ("default-out-of-range", "params.yaml", "    default: 1.0\n    min: 0.1\n    max: 10.0\n    description: Total", "    default: 20.0\n    min: 0.1\n    max: 10.0\n    description: Total",
     "parameters.LNDMC_TRIG_TIME.default", "[0.1, 10]"),
    ("min-above-max", "params.yaml", "    min: 0.1\n    max: 10.0\n    description: Total", "    min: 11.0\n    max: 10.0\n    description: Total",
     "parameters.LNDMC_TRIG_TIME.min", "above max"),
    ("violated-rule", "params.yaml", "    default: 0.3\n    min: 0.1\n", "    default: 0.2\n    min: 0.1\n",
     "rules[0].check", "violate rule 'crawl_faster_than_zvel'"),
    ("rule-not-a-flag", "params.yaml", "check: MPC_THR_MIN < MPC_THR_HOVER", "check: MPC_THR_MIN + MPC_THR_HOVER",
     "rules[1].check", "needs a flag"),
    ("rule-undefined-param", "params.yaml", "check: MPC_THR_MIN < MPC_THR_HOVER", "check: MPC_THR_MINN < MPC_THR_HOVER",
     "rules[1].check", "undefined name 'MPC_THR_MINN'"),
    ("duplicate-yaml-key", "params.yaml", "  LNDMC_TRIG_TIME:\n    type: float\n    unit: s\n", "  LNDMC_TRIG_TIME:\n    type: float\n    unit: s\n    unit: s\n",
     "unit", "duplicate key"),
    ("bad-param-name", "params.yaml", "  LNDMC_ROT_MAX:\n", "  lndmc_rot_max:\n", "parameters.lndmc_rot_max",
     "upper-case"),
    ("int-param-fraction", "params.yaml", "  MPC_USE_HTE:\n    type: bool\n    unit: \"\"\n    default: 1\n",
     "  MPC_USE_HTE:\n    type: int\n    unit: \"\"\n    default: 0.5\n", "parameters.MPC_USE_HTE.default", "whole numbers"),
    ("bad-param-type", "params.yaml", "  MPC_USE_HTE:\n    type: bool\n", "  MPC_USE_HTE:\n    type: boolean\n", "parameters.MPC_USE_HTE.type",
     "float, int or bool"),
    ("group-timeout", "inputs.yaml", "    timeout: 0.5\n    description: Body angular rate", "    timeout: 0\n    description: Body angular rate",
     "groups.angular_rate.timeout", "(0, 3600]"),
    ("valid-by-undefined", "inputs.yaml", "valid_by: v_z_valid, description: Down", "valid_by: vz_valid, description: Down",
     "groups.local_velocity.signals.vz.valid_by", "undefined signal 'vz_valid'"),
    ("valid-by-other-group", "inputs.yaml", "valid_by: v_z_valid, description: Down", "valid_by: hte_valid, description: Down",
     "groups.local_velocity.signals.vz.valid_by", "same group"),
    ("signal-duplicate", "inputs.yaml", "      wz: {", "      wx: {", "wx", "duplicate key"),
    ("signal-bad-type", "inputs.yaml", "ax: {type: float", "ax: {type: double", "groups.acceleration.signals.ax.type",
     "float, bool or enum"),
    ("undefined-name", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX", "expr: norm(vx, vy) <= LNDMC_XY_VELMAX",
     "elements.no_horizontal_movement.expr", "undefined name 'LNDMC_XY_VELMAX'"),
    ("expr-syntax", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX", "expr: norm(vx, vy) <= <= LNDMC_XY_VEL_MAX",
     "elements.no_horizontal_movement.expr", "expected a number"),
    ("unknown-function", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX", "expr: hypot(vx, vy) <= LNDMC_XY_VEL_MAX",
     "elements.no_horizontal_movement.expr", "unknown function 'hypot'"),
    ("type-error", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX", "expr: norm(vx, vy) + LNDMC_XY_VEL_MAX",
     "elements.no_horizontal_movement.expr", "expected a flag, got a number"),
    ("cycle", "vehicles/mc.yaml", 'expr: "thrust <= (climb_rate_control', 'expr: "maybe_landed and thrust <= (climb_rate_control',
     "elements.", "dependency cycle"),
    ("self-reference", "vehicles/mc.yaml", "  - condition: in_descend\n    expr: climb_rate_control and",
     "  - condition: in_descend\n    expr: in_descend and climb_rate_control and", "elements.in_descend.expr", "reads itself"),
    ("prev-of-hold", "vehicles/mc.yaml", "when: not prev(in_descend) or hte_recent", "when: not prev(in_descend) or prev(hover_estimate) > 0",
     "elements.hte_in_use.when", "prev() needs a condition"),
    ("duplicate-name", "vehicles/mc.yaml", "  - timer: minimum_thrust_long\n", "  - timer: no_horizontal_movement\n",
     "elements.no_horizontal_movement", "duplicate name"),
    ("name-clash-with-param", "vehicles/mc.yaml", "  HTE_RECENT_TIME:", "  MPC_THR_MIN:", "constants.MPC_THR_MIN",
     "duplicate name (already a param"),
    ("state-not-an-output", "vehicles/mc.yaml", "  - timer: minimum_thrust_long\n", "  - state: minimum_thrust_long\n",
     "elements.minimum_thrust_long", "outputs.states"),
    ("output-state-missing", "vehicles/mc.yaml", "  - state: freefall\n", "  - timer: freefall\n",
     "elements.freefall", "must be a 'state'"),
    ("dwell-reads-signal", "vehicles/mc.yaml", "    rise: FREEFALL_TIME\n", "    rise: FREEFALL_TIME * thrust\n",
     "elements.freefall.rise", "must not depend on signals"),
    ("hold-initial-reads-signal", "vehicles/mc.yaml", "    initial: MPC_THR_HOVER\n", "    initial: thrust\n",
     "elements.hover_estimate.initial", "must not read signals"),
    ("two-kinds", "vehicles/mc.yaml", "  - condition: no_rotation\n", "  - condition: no_rotation\n    timer: spin\n",
     "elements[", "exactly one of"),
    ("enum-member-unknown", "vehicles/mc.yaml", "takeoff_state == takeoff_state.rampup", "takeoff_state == takeoff_state.ramp",
     "elements.in_ground_effect.set", "has no member 'ramp'"),
    ("on-lost-not-bool", "vehicles/common.yaml", "    on_lost: false             # arming unknown", "    on_lost: maybe             # arming unknown",
     "elements.disarmed.on_lost", "true or false"),
    ("unknown-default-vehicle", "landd.yaml", "default_vehicle: mc", "default_vehicle: blimp", "default_vehicle",
     "unknown vehicle 'blimp'"),
    ("bad-spec-version", "landd.yaml", "spec_version: 1", "spec_version: one", "spec_version", "positive integer"),
]


def _apply(spec_dir, file, old, new):
    path = spec_dir / file
    text = path.read_text()
    assert text.count(old) == 1, f"the case's anchor text must occur once in {file}: {old!r}"
    path.write_text(text.replace(old, new))
    before = text[: text.index(old)]
    # the first line that differs: where the error should point (or later, for cross-references)
    return before.count("\n") + 1 + next((i for i, (a, b) in enumerate(zip(old.split("\n"), new.split("\n"))) if a != b), 0)


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_spec_error(workspace, case):
    _, file, old, new, key, words = case
    changed_line = _apply(workspace / "spec", file, old, new)
    before = snapshot(workspace / "gen")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    assert r.returncode != 0
    lines = [l for l in r.stderr.splitlines() if not l.startswith("generator:")]
    assert lines, r.stderr
    first = lines[0]
    m = re.match(r"^(spec/[\w/.]+):(\d+):(\d+): (\S+): (.+)$", first)
    assert m, f"not file:line:col: key: message: {first!r}"
    assert m.group(1) == f"spec/{file}", first
    assert key in m.group(4) or key in first, first
    assert words in m.group(5), first
    line = int(m.group(2))
    # The error points at the edited line; a few point at what the edit breaks instead:
    # YAML notices a syntax error on a later line, a missing key is reported at its mapping,
    # a violated rule at the rule, a cycle at an element in it.
    if case[0] in ("yaml-syntax", "missing-key", "int-param-fraction"):
        assert abs(line - changed_line) <= 3, f"{first!r}: expected near line {changed_line}"
    elif case[0] not in ("cycle", "violated-rule", "unknown-default-vehicle", "two-kinds"):
        assert line == changed_line, f"{first!r}: expected line {changed_line}"
    assert int(m.group(3)) >= 1
    assert snapshot(workspace / "gen") == before, "gen/ changed although the spec was refused"
    assert r.stderr.rstrip().endswith("left unchanged")


def test_column_points_into_the_expression(workspace):
    _apply(workspace / "spec", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX",
           "expr: norm(vx, vy) <= LNDMC_XY_VELMAX")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    line = r.stderr.splitlines()[0]
    col = int(line.split(":")[2])
    text = (workspace / "spec" / "vehicles" / "mc.yaml").read_text().split("\n")[int(line.split(":")[1]) - 1]
    assert text[col - 1:].startswith("LNDMC_XY_VELMAX"), (line, text)


def test_every_error_is_reported(workspace):
    _apply(workspace / "spec", "params.yaml", "    default: 0.25\n", "    default: fast\n")
    _apply(workspace / "spec", "vehicles/mc.yaml", "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX",
           "expr: norm(vx, vy) <= NOPE")
    r = run_generator(str(workspace / "spec"), str(workspace / "gen"))
    assert r.returncode != 0
    # both files are checked in one pass
    errors = [l for l in r.stderr.splitlines() if not l.startswith("generator:")]
    assert any("params.yaml" in l for l in errors)
    assert any("mc.yaml" in l for l in errors)
