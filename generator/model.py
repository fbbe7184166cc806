"""Loads spec/ and checks it, producing the model the templates render.

Every problem is collected with its file:line:column and key; nothing is rendered
unless the whole spec is clean.
"""
import difflib
import os
import re
from dataclasses import dataclass, field

from . import expr as ex
from .compile import BOOL, NUM, Compiler, constant_problems, evaluate, try_evaluate
from .errors import Collector, SpecError
from . import cnames, dronecan, paramproto
from .frames import GROUP_MASKS, load_frames
from .yamlpos import Map, Seq, load, read_text

# The core's capacity (runtime/core/landd.h, LANDD_MAX_*; tests/generator/test_spec_mutations.py
# checks that they agree): a spec beyond it is refused here, not by an #error in the build.
MAX_FLAGS = 64          # flag bits per vehicle (uint64_t)
MAX_SIGNALS = 64        # signal bits (uint64_t)
MAX_PARAMS = 32
MAX_EXACT_INT = 2**24   # the largest whole number a float32 (a parameter's value) holds exactly, and all below
MAX_GROUPS = 16
MAX_TIMERS = 16
MAX_HOLDS = 16
# More elements than flags, timers and holds together can hold: refused before any work
# that grows with their number.
MAX_ELEMENTS = 4 * MAX_FLAGS
MAX_DWELL_S = 3600      # LANDD_MAX_DWELL_S: timers clamp longer dwells
MAX_SPEC_VERSION = 2**31 - 1    # LANDD_SPEC_VERSION is printed and compared as an int
# MAVLink's PARAM_VALUE and QGC carry at most 16 characters; a longer name would be saved
# and then refused at the next start, reverting every tuned value.
MAX_PARAM_NAME = 16
# Names become C identifiers with a prefix (C11 guarantees 63 significant characters) and
# file names (landd_vehicle_<name>.c).
MAX_NAME = 40
MAX_VEHICLE_NAME = 24
# Lets are written out wherever they are read (C, model, diagrams): an expression that grows
# beyond this many nodes once its lets are written out is refused, so that lets that read
# each other twice cannot grow the output exponentially.
MAX_EXPANDED_NODES = 4000
# ... and nested no deeper than this: the back ends recurse over the written-out expression.
MAX_EXPANDED_DEPTH = 150
MAX_OUTPUT_BITS = 32    # states and reported conditions (uint32_t)
ELEMENT_KINDS = ("let", "condition", "timer", "state", "hold", "filter")


@dataclass
class Param:
    name: str
    index: int
    type: str
    unit: str
    default: float
    min: float
    max: float
    description: str
    where: tuple


@dataclass
class Rule:
    name: str
    index: int
    check: object
    reason: str
    where: tuple
    c: str = ""


@dataclass
class Signal:
    name: str
    index: int
    group: object
    type: str
    unit: str
    min: float
    max: float
    valid_by: object
    values: dict
    description: str
    where: tuple


@dataclass
class Group:
    name: str
    index: int
    timeout: float
    description: str
    signals: list
    where: tuple
    optional: bool = False   # may be absent: the node's take-off rule does not wait for it


@dataclass
class Constant:
    name: str
    value: float
    unit: str
    description: str
    where: tuple


@dataclass
class Element:
    kind: str
    name: str
    spec_index: int
    where: tuple
    fields: dict                  # key -> parsed expression (or literal for on_lost/initial flags)
    field_at: dict                # key -> position of the value
    raw: dict                     # key -> source text
    type: str = BOOL
    flag: int = -1
    slot: int = -1
    state_bit: int = -1
    report_bit: int = -1
    c: dict = field(default_factory=dict)
    needs: dict = field(default_factory=dict)
    source_kind: str = ""          # as written in the spec (a filter is run as a hold)

    def __post_init__(self):
        self.source_kind = self.source_kind or self.kind


@dataclass
class Vehicle:
    name: str
    description: str
    file: str
    constants: dict
    elements: list                 # evaluation order, lets removed
    lets: list
    n_flags: int = 0
    n_timers: int = 0
    n_holds: int = 0
    params_used: list = field(default_factory=list)
    chain: list = field(default_factory=list)      # states, each entered only within the one before


@dataclass
class Spec:
    version: int
    default_vehicle: str
    states: list
    conditions: list
    params: list
    rules: list
    groups: list
    signals: list
    vehicles: list
    sources: list
    frames: list = field(default_factory=list)   # spec/frames.yaml (generator/frames.py)
    node: object = None
    param_protocol: object = None                # spec/frames.yaml param_protocol (generator/paramproto.py)
    dronecan: object = None                      # spec/dronecan.yaml, optional (generator/dronecan.py)


# ---------------------------------------------------------------------------
class _Checker:
    def __init__(self, errs):
        self.errs = errs

    def keys(self, m, path, required, optional=()):
        if not isinstance(m, Map):
            self.errs.add(getattr(m, "where", None), path,
                          f"expected a mapping with keys {', '.join(required)}, got {ex.describe(m)}")
            return False
        ok = True
        unknown = [k for k in m if k not in required and k not in optional]
        for k in unknown:
            self.errs.add(m.key_at[k], f"{path}.{k}", unknown_key_message(k, list(required) + list(optional)))
            ok = False
        for k in required:
            # a misspelt required key is reported once, as the misspelling
            if k not in m and not any(_close(u, k) for u in unknown):
                self.errs.add(m.where, f"{path}.{k}", "missing required key")
                ok = False
            elif k not in m:
                ok = False
        return ok

    def number(self, m, key, path, default=None):
        if key not in m:
            return default
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.errs.add(m.value_at[key], f"{path}.{key}", f"expected a number, got {v!r}{_yaml11_hint(v)}")
            return default
        try:
            f = float(v)
        except OverflowError:           # an integer beyond any float
            f = float("inf") if v > 0 else float("-inf")
        problem = ex.float_problem(f)
        if problem:
            self.errs.add(m.value_at[key], f"{path}.{key}", "expected a finite number" if f != f or
                          abs(f) == float("inf") else f"expected a number a float holds: {problem}")
            return default
        return f

    def text(self, m, key, path, default=""):
        if key not in m:
            return default
        v = m[key]
        if not isinstance(v, str):
            self.errs.add(m.value_at[key], f"{path}.{key}", f"expected text, got {ex.describe(v)}")
            return default
        return v

    def boolean(self, m, key, path, default):
        if key not in m:
            return default
        v = m[key]
        if not isinstance(v, bool):
            self.errs.add(m.value_at[key], f"{path}.{key}", f"expected true or false, got {ex.describe(v)}")
            return default
        return v


# YAML 1.1 (PyYAML) takes 1e3 or 5E-1 for text: its floats need a '.' in the mantissa.
_EXPONENT_WITHOUT_DOT = re.compile(r"^[-+]?[0-9]+[eE][-+]?[0-9]+$")


def _yaml11_hint(v):
    if isinstance(v, str) and _EXPONENT_WITHOUT_DOT.match(v.strip()):
        return f" (YAML reads a number with an exponent but no '.' as text: write {v.replace('e', '.0e').replace('E', '.0E')})"
    return ""


def _close(a, b):
    return difflib.SequenceMatcher(None, a, b).ratio() >= 0.75


def unknown_key_message(key, allowed):
    near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.75)
    if near:
        return f"unknown key {key!r}, did you mean {near[0]!r}?"
    return f"unknown key {key!r} (expected one of: {', '.join(allowed)})"


def _is_c_name(s):
    return (isinstance(s, str) and s.isascii() and s != "" and s.replace("_", "a").isalnum()
            and not s[0].isdigit())


class _Sources:
    """Raw file text, to place an error inside a quoted expression."""

    def __init__(self):
        self.lines = {}

    def add(self, display, text):
        self.lines[display] = text.split("\n")

    def at(self, where, offset):
        f, line, col = where
        text = self.lines.get(f, [])
        quoted = 0 < line <= len(text) and text[line - 1][col - 1:col] in ("'", '"')
        return (f, line, col + offset + (1 if quoted else 0))


def _load_all(spec_dir, errs, sources):
    files = {}
    main = ["landd.yaml", "params.yaml", "inputs.yaml", "frames.yaml"]
    vdir = os.path.join(spec_dir, "vehicles")
    vehicle_files = sorted(f for f in os.listdir(vdir) if f.endswith(".yaml")) if os.path.isdir(vdir) else []
    for name in main + [os.path.join("vehicles", f) for f in vehicle_files]:
        path = os.path.join(spec_dir, name)
        display = os.path.join(os.path.basename(os.path.normpath(spec_dir)), name)
        if not os.path.exists(path):
            errs.add((display, 0, 0), "<file>", "missing spec file")
            continue
        try:
            text = read_text(path, display)
            sources.add(display, text)
            data = load(path, display, text)
        except SpecError as e:
            errs.errors.append(e)
            continue
        if not isinstance(data, Map):
            errs.add((display, 1, 1), "<file>", "expected a mapping at the top level")
            continue
        files[name] = data
    return files, [os.path.join("spec", n) for n in main] + [os.path.join("spec", "vehicles", f) for f in vehicle_files]


# ---------------------------------------------------------------------------
def _params(doc, ck, errs, names):
    params = []
    if not ck.keys(doc, "params.yaml", ("parameters",), ("rules",)):
        if "parameters" not in doc:
            return params
    pm = doc.get("parameters")
    if not isinstance(pm, Map):
        errs.add(doc.where, "parameters", "expected a mapping of parameter names")
        return params
    for name, p in pm.items():
        path = f"parameters.{name}"
        if not (_is_c_name(name) and name.upper() == name):
            errs.add(pm.key_at[name], path, "parameter names are upper-case C names (PX4 style)")
            continue
        if len(name) > MAX_PARAM_NAME:
            errs.add(pm.key_at[name], path, f"{len(name)} characters; MAVLink and QGC carry at most "
                     f"{MAX_PARAM_NAME}, a longer name could be saved but not loaded again")
            continue
        if not ck.keys(p, path, ("type", "default", "min", "max", "description"), ("unit",)):
            continue
        t = p["type"]
        if not isinstance(t, str) or t not in ("float", "int", "bool"):
            errs.add(p.value_at["type"], f"{path}.type", f"expected float, int or bool, got {ex.describe(t)}")
            continue
        d, lo, hi = (ck.number(p, k, path) for k in ("default", "min", "max"))
        if None in (d, lo, hi):
            continue
        if lo > hi:
            errs.add(p.value_at["min"], f"{path}.min", f"min {lo:g} is above max {hi:g}")
            continue
        if not lo <= d <= hi:
            errs.add(p.value_at["default"], f"{path}.default", f"expected a value in [{lo:g}, {hi:g}], got {d:g}")
        # each at the key that holds it: a wrong max is not reported at `default`
        for k, v in (("default", d), ("min", lo), ("max", hi)):
            if t != "float" and v != int(v):
                errs.add(p.value_at[k], f"{path}.{k}", f"a {t} parameter needs whole numbers")
            elif t == "int" and abs(v) > MAX_EXACT_INT:
                errs.add(p.value_at[k], f"{path}.{k}", f"{v:.0f} is beyond 2^24 = {MAX_EXACT_INT}: parameters are "
                         "float32 on the node and on the bus, which hold whole numbers exactly only up to there")
        if t == "bool":
            for k, v, want in (("min", lo, 0), ("max", hi, 1)):
                if v != want:
                    errs.add(p.value_at[k], f"{path}.{k}", "a bool parameter has min 0 and max 1")
        if name in names:
            errs.add(pm.key_at[name], path, f"duplicate name (already a {names[name]})")
            continue
        names[name] = "parameter"
        params.append(Param(name, len(params), t, ck.text(p, "unit", path), d, lo, hi,
                            ck.text(p, "description", path), pm.key_at[name]))
    if len(params) > MAX_PARAMS:
        errs.add(pm.key_at[params[MAX_PARAMS].name], f"parameters.{params[MAX_PARAMS].name}",
                 f"{len(params)} parameters; the core holds at most {MAX_PARAMS} (LANDD_MAX_PARAMS)")
    return params


def _rules(doc, params, ck, errs, sources):
    rules = []
    rl = doc.get("rules", Seq())
    if not isinstance(rl, Seq):
        errs.add(doc.value_at.get("rules"), "rules", "expected a list of rules")
        return rules
    scope = {p.name: ("param", p) for p in params}
    pm = doc.get("parameters")
    refused = (set(pm) if isinstance(pm, Map) else set()) - set(scope)
    comp = Compiler(scope, "LANDD")
    defaults = {p.name: p.default for p in params}
    seen = set()
    for i, r in enumerate(rl):
        path = f"rules[{i}]"
        if not ck.keys(r, path, ("name", "check", "reason")):
            continue
        name = r["name"]
        if not _is_c_name(name):
            errs.add(r.value_at["name"], f"{path}.name", f"expected a C name, got {name!r}")
            continue
        if name in seen:
            errs.add(r.value_at["name"], f"{path}.name", f"duplicate rule name {name!r}")
            continue
        seen.add(name)
        try:
            node = ex.parse(r["check"])
            read = [n for n, _, _ in ex.names(node)]
            if any(n in refused for n in read):
                continue            # that parameter's own error says it all
            if not read:
                raise ex.ExprError(0, "reads no parameter: it would always hold, or never")
            _parameters_only(node)
            comp.want(node, BOOL, "a rule")
            constant_problems(node, {})
            code = comp.c(node)
            holds = evaluate(node, defaults)
        except ex.ExprError as e:
            errs.add(sources.at(r.value_at["check"], e.offset), f"{path}.check", str(e))
            continue
        rule = Rule(name, len(rules), node, ck.text(r, "reason", path), r.value_at["check"], code)
        rule.text = str(r["check"])
        if not holds:
            errs.add(r.value_at["check"], f"{path}.check",
                     f"the defaults violate rule {name!r} ({r['check']}): {rule.reason}")
        rules.append(rule)
    return rules


def _parameters_only(node):
    """A rule is checked when a parameter changes, with nothing but parameters at hand."""
    stack = [node]
    while stack:
        n = stack.pop()
        if n.op == "call" and n.value in ("ok", "prev"):
            raise ex.ExprError(n.offset, f"{n.value}() reads inputs or elements; a rule reads parameters only")
        stack.extend(n.args)


def _inputs(doc, ck, errs, names):
    groups, signals = [], []
    if not ck.keys(doc, "inputs.yaml", ("groups",)):
        return groups, signals
    gm = doc["groups"]
    if not isinstance(gm, Map):
        errs.add(doc.value_at["groups"], "groups", "expected a mapping of group names")
        return groups, signals
    pending_valid = []
    for gname, g in gm.items():
        path = f"groups.{gname}"
        if not (_is_c_name(gname) and gname.lower() == gname and len(gname) <= MAX_NAME):
            errs.add(gm.key_at[gname], path, f"group names are lower-case C names of at most {MAX_NAME} characters")
            continue
        if not ck.keys(g, path, ("timeout", "signals"), ("description", "optional")):
            continue
        optional = g.get("optional", False)
        if not isinstance(optional, bool):
            errs.add(g.value_at["optional"], f"{path}.optional", f"expected true or false, got {optional!r}")
            optional = False
        timeout = ck.number(g, "timeout", path)
        if timeout is not None and not 0 < timeout <= 3600:
            errs.add(g.value_at["timeout"], f"{path}.timeout", f"expected seconds in (0, 3600], got {timeout:g}")
        if gname in names:
            errs.add(gm.key_at[gname], path, f"duplicate name (already a {names[gname]})")
            continue
        names[gname] = "group"
        group = Group(gname, len(groups), timeout or 1.0, ck.text(g, "description", path), [], gm.key_at[gname],
                      optional)
        groups.append(group)
        sm = g["signals"]
        if not isinstance(sm, Map) or not sm:
            errs.add(g.value_at["signals"], f"{path}.signals", "expected a mapping of signal names")
            continue
        for sname, s in sm.items():
            spath = f"{path}.signals.{sname}"
            if not (_is_c_name(sname) and sname.lower() == sname and len(sname) <= MAX_NAME):
                errs.add(sm.key_at[sname], spath, f"signal names are lower-case C names of at most {MAX_NAME} characters")
                continue
            if not isinstance(s, Map) or "type" not in s:
                errs.add(sm.value_at[sname], spath, "expected a mapping with a type")
                continue
            t = s["type"] if isinstance(s["type"], str) else None
            opt = {"float": ("unit", "valid_by", "description"), "bool": ("description",),
                   "enum": ("description",)}.get(t)
            req = {"float": ("type", "min", "max"), "bool": ("type",), "enum": ("type", "values")}.get(t)
            if req is None:
                errs.add(s.value_at["type"], f"{spath}.type", f"expected float, bool or enum, got {ex.describe(s['type'])}")
                continue
            if not ck.keys(s, spath, req, opt):
                continue
            values = {}
            if t == "float":
                lo, hi = ck.number(s, "min", spath), ck.number(s, "max", spath)
                if lo is not None and hi is not None and lo > hi:
                    errs.add(s.value_at["min"], f"{spath}.min", f"min {lo:g} is above max {hi:g}")
            elif t == "bool":
                lo, hi = 0.0, 1.0
            else:
                vm = s["values"]
                if not isinstance(vm, Map) or not vm:
                    errs.add(s.value_at["values"], f"{spath}.values", "expected a mapping of member names to integers")
                    continue
                for k, v in vm.items():
                    if not (_is_c_name(k) and len(k) <= MAX_NAME):
                        errs.add(vm.key_at[k], f"{spath}.values.{k}", f"member names are C names of at most {MAX_NAME} characters")
                    elif isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 255:
                        errs.add(vm.value_at[k], f"{spath}.values.{k}", f"expected an integer 0..255, got {v!r}")
                    elif v in values.values():
                        errs.add(vm.value_at[k], f"{spath}.values.{k}", f"value {v} is used twice")
                    else:
                        values[k] = v
                lo, hi = 0.0, float(max(values.values(), default=0))
            if sname in names:
                errs.add(sm.key_at[sname], spath, f"duplicate name (already a {names[sname]})")
                continue
            names[sname] = "signal"
            sig = Signal(sname, len(signals), group, t, ck.text(s, "unit", spath), lo, hi, None, values,
                         ck.text(s, "description", spath), sm.key_at[sname])
            signals.append(sig)
            group.signals.append(sig)
            if "valid_by" in s:
                pending_valid.append((sig, s, spath))
    by_name = {s.name: s for s in signals}
    written = {n for g in gm.values() if isinstance(g, Map) and isinstance(g.get("signals"), Map) for n in g["signals"]}
    for sig, s, spath in pending_valid:
        flag = by_name.get(s["valid_by"]) if isinstance(s["valid_by"], str) else None
        if flag is None and s["valid_by"] in written:
            continue                # a signal refused for its own fault, reported there
        if flag is None:
            errs.add(s.value_at["valid_by"], f"{spath}.valid_by", f"undefined signal {ex.describe(s['valid_by'])}")
        elif flag.type != "bool" or flag.group is not sig.group:
            errs.add(s.value_at["valid_by"], f"{spath}.valid_by", "expected a bool signal of the same group")
        else:
            sig.valid_by = flag
    if len(signals) > MAX_SIGNALS:
        errs.add(doc.where, "groups", f"{len(signals)} signals; at most {MAX_SIGNALS}")
    if len(groups) > MAX_GROUPS:
        errs.add(groups[MAX_GROUPS].where, f"groups.{groups[MAX_GROUPS].name}",
                 f"{len(groups)} groups; the core holds at most {MAX_GROUPS} (LANDD_MAX_GROUPS)")
    return groups, signals


def _outputs(doc, ck, errs):
    if not ck.keys(doc, "landd.yaml", ("spec_version", "default_vehicle", "outputs")):
        return 0, "", [], []
    out = doc["outputs"]
    lists = []
    if ck.keys(out, "outputs", ("states", "conditions")):
        for key in ("states", "conditions"):
            lst = out[key]
            if not isinstance(lst, Seq) or not all(_is_c_name(x) for x in lst):
                errs.add(out.value_at[key], f"outputs.{key}", "expected a list of names")
                lists.append([])
                continue
            if len(lst) > MAX_OUTPUT_BITS:
                errs.add(out.value_at[key], f"outputs.{key}", f"at most {MAX_OUTPUT_BITS} entries")
            for i, x in enumerate(lst):
                if lst.index(x) != i:
                    errs.add(lst.item_at[i], f"outputs.{key}[{i}]", f"duplicate entry {x!r}")
            lists.append(list(lst))
    else:
        lists = [[], []]
    version = doc["spec_version"]
    if isinstance(version, bool) or not isinstance(version, int) or not 1 <= version <= MAX_SPEC_VERSION:
        errs.add(doc.value_at["spec_version"], "spec_version",
                 f"expected an integer 1..{MAX_SPEC_VERSION} (a C int), got {ex.describe(version)}")
        version = 1
    return version, doc["default_vehicle"], lists[0], lists[1]


# ---------------------------------------------------------------------------
_ELEMENT_FIELDS = {
    "let": ((("expr", NUM),), ()),
    "condition": ((("expr", BOOL),), (("only_if", BOOL), ("on_lost", "literal"))),
    "timer": ((("set", BOOL),), (("rise", NUM), ("fall", NUM), ("on_lost", "literal"), ("initial", "literal"))),
    "hold": ((("value", NUM), ("when", BOOL)), (("initial", NUM),)),
    # y = decay * y + gain * input each step `when` holds; reset_to while reset_when holds
    "filter": ((("input", NUM), ("decay", NUM), ("gain", NUM)),
               (("when", BOOL), ("reset_when", BOOL), ("reset_to", NUM), ("initial", NUM))),
}
_ELEMENT_FIELDS["state"] = _ELEMENT_FIELDS["timer"]


def _written_names(files):
    """Every parameter and signal name the spec writes, whether or not it was accepted."""
    out = set()
    pm = files["params.yaml"].get("parameters")
    out |= set(pm) if isinstance(pm, Map) else set()
    gm = files["inputs.yaml"].get("groups")
    for g in (gm.values() if isinstance(gm, Map) else ()):
        sm = g.get("signals") if isinstance(g, Map) else None
        out |= set(sm) if isinstance(sm, Map) else set()
    return out


def _vehicle(file, doc, global_scope, outputs, ck, errs, sources, refused=frozenset()):
    states_out, conds_out = outputs
    path0 = file
    if not ck.keys(doc, path0, ("vehicle", "elements"), ("description", "constants", "extends", "abstract", "chain")):
        return None
    vname = doc["vehicle"]
    if not (_is_c_name(vname) and vname.lower() == vname):
        errs.add(doc.value_at["vehicle"], "vehicle", f"expected a lower-case C name, got {ex.describe(vname)}")
        return None
    if len(vname) > MAX_VEHICLE_NAME:
        errs.add(doc.value_at["vehicle"], "vehicle", f"at most {MAX_VEHICLE_NAME} characters, got {len(vname)}")
        return None
    if not isinstance(doc.get("description", ""), str):
        errs.add(doc.value_at["description"], "description", f"expected text, got {ex.describe(doc['description'])}")
        return None
    scope = dict(global_scope)
    # Names refused for a fault of their own (constants and elements here, parameters and
    # signals given in refused): what reads them is not reported again.
    broken = set(refused)
    constants = {}
    cm = doc.get("constants", Map())
    if not isinstance(cm, Map):
        errs.add(doc.value_at["constants"], "constants", "expected a mapping of constant names")
        cm = Map()
    for cname, c in cm.items():
        path = f"constants.{cname}"
        if not (_is_c_name(cname) and cname.upper() == cname and len(cname) <= MAX_NAME):
            errs.add(cm.key_at[cname], path, f"constant names are upper-case C names of at most {MAX_NAME} characters")
            continue
        if not ck.keys(c, path, ("value",), ("unit", "description")):
            broken.add(cname)
            continue
        v = ck.number(c, "value", path)
        if v is None:
            broken.add(cname)
            continue
        if cname in scope:
            errs.add(cm.key_at[cname], path, f"duplicate name (already a {scope[cname][0]})")
            continue
        constants[cname] = Constant(cname, v, ck.text(c, "unit", path), ck.text(c, "description", path), cm.key_at[cname])
        scope[cname] = ("const", constants[cname])

    el_list = doc["elements"]
    if not isinstance(el_list, Seq):
        errs.add(doc.value_at["elements"], "elements", "expected a list of elements")
        return None
    if len(el_list) > MAX_ELEMENTS:
        errs.add(el_list.item_at[MAX_ELEMENTS], "elements", f"more than {MAX_ELEMENTS} elements")
        return None
    elements = []
    for i, e in enumerate(el_list):
        path = f"elements[{i}]"
        if not isinstance(e, Map):
            errs.add(el_list.item_at[i], path, "expected a mapping such as {condition: name, expr: ...}")
            continue
        kinds = [k for k in e if k in ELEMENT_KINDS]
        if len(kinds) != 1:
            misspelt = [k for k in e if difflib.get_close_matches(k, ELEMENT_KINDS, n=1, cutoff=0.75)]
            if not kinds and misspelt:
                errs.add(e.key_at[misspelt[0]], f"{path}.{misspelt[0]}", unknown_key_message(misspelt[0], ELEMENT_KINDS))
                broken.add(str(e[misspelt[0]]))
            else:
                errs.add(e.where, path, f"expected exactly one of {', '.join(ELEMENT_KINDS)}")
            continue
        kind = kinds[0]
        name = e[kind]
        path = f"elements.{name}" if isinstance(name, str) else path
        req, opt = _ELEMENT_FIELDS[kind]
        if not ck.keys(e, path, (kind,) + tuple(k for k, _ in req), tuple(k for k, _ in opt)):
            broken.add(str(name))
            continue
        if not (_is_c_name(name) and name.lower() == name and len(name) <= MAX_NAME):
            errs.add(e.value_at[kind], f"{path}", f"element names are lower-case C names of at most {MAX_NAME} "
                     f"characters, got {ex.describe(name)}")
            continue
        if name in scope:
            errs.add(e.value_at[kind], path, f"duplicate name (already a {scope[name][0]})")
            continue
        el = Element(kind, name, i, e.value_at[kind], {}, {}, {})
        bad = False
        for key, want in req + opt:
            if key not in e:
                continue
            el.field_at[key] = e.value_at[key]
            el.raw[key] = e[key]
            if want == "literal":
                if not isinstance(e[key], bool):
                    errs.add(e.value_at[key], f"{path}.{key}", f"expected true or false, got {ex.describe(e[key])}")
                    bad = True
                el.fields[key] = e[key]
                continue
            try:
                el.fields[key] = ex.parse(e[key])
            except ex.ExprError as err:
                errs.add(sources.at(e.value_at[key], err.offset), f"{path}.{key}", str(err))
                bad = True
        if bad:
            broken.add(name)
            continue
        defaults = {"condition": {"on_lost": True}, "timer": {"on_lost": False, "initial": False},
                    "state": {"on_lost": False, "initial": False}, "hold": {}}.get(kind, {})
        for k, v in defaults.items():
            el.fields.setdefault(k, v)
        for k in ("rise", "fall"):
            if kind in ("timer", "state"):
                el.fields.setdefault(k, ex.Node("num", 0, 0.0))
        if kind == "filter":
            _filter_as_hold(el)
        if el.kind == "hold":
            el.fields.setdefault("initial", ex.Node("num", 0, 0.0))
        scope[name] = ({"let": "let", "hold": "hold"}.get(el.kind, "flag"), el)
        elements.append(el)

    # Output states must be declared as `state`, and every `state` must be an output.
    defined = {el.name: el for el in elements}
    for s in states_out:
        el = defined.get(s)
        if el is None and s in broken:
            continue
        if el is None:
            errs.add(doc.where, f"elements.{s}", "spec/landd.yaml lists this output state; the vehicle must define it as a state")
        elif el.kind != "state":
            errs.add(el.where, f"elements.{s}", f"an output state must be a 'state', not a '{el.kind}'")
    for el in elements:
        if el.kind == "state" and el.name not in states_out:
            errs.add(el.where, f"elements.{el.name}", "a 'state' must be listed in spec/landd.yaml outputs.states (or be a 'timer')")
        if el.name in conds_out and el.kind != "condition":
            errs.add(el.where, f"elements.{el.name}", "a reported condition must be a 'condition'")

    order = _order(elements, scope, errs, sources, broken)
    if order is None:
        return None
    _check_expansion(order, errs)
    if errs.errors:
        return None
    comp = Compiler(scope, f"LANDD_{vname.upper()}")
    # Types: lets first in evaluation order so that a let's type is known where it is used.
    for el in order:
        for key, want in (_ELEMENT_FIELDS[el.kind][0] + _ELEMENT_FIELDS[el.kind][1]):
            if want == "literal" or key not in el.fields:
                continue
            node = el.fields[key]
            try:
                t = comp.type_of(node)
                if el.kind == "let":
                    el.type = t
                elif t != want:
                    raise ex.ExprError(node.offset, f"expected a {want}, got a {t}")
            except ex.ExprError as err:
                at = sources.at(el.field_at[key], err.offset) if key in el.field_at else el.where
                errs.add(at, f"elements.{el.name}.{key}", str(err))
    if errs.errors:
        return None
    _check_values(order, scope, errs, sources)
    if errs.errors:
        return None

    runtime = [el for el in order if el.kind != "let"]
    flags = timers = holds = 0
    for el in runtime:
        if el.kind in ("condition", "timer", "state"):
            el.flag, flags = flags, flags + 1
        if el.kind in ("timer", "state"):
            el.slot, timers = timers, timers + 1
        if el.kind == "hold":
            el.slot, holds = holds, holds + 1
        if el.kind == "state":
            el.state_bit = states_out.index(el.name)
        if el.kind == "condition" and el.name in conds_out:
            el.report_bit = conds_out.index(el.name)
    # Flag bits: the output states at their bits, then the reported conditions at theirs (so
    # the step's outputs are two shifts and masks of the flags), then the other flags.
    flags = len(states_out) + len(conds_out)
    for el in runtime:
        if el.state_bit >= 0:
            el.flag = el.state_bit
        elif el.report_bit >= 0:
            el.flag = len(states_out) + el.report_bit
        elif el.flag >= 0:
            el.flag, flags = flags, flags + 1
    for count, limit, what in ((flags, MAX_FLAGS, "flag elements (conditions, timers, states)"),
                               (timers, MAX_TIMERS, "timers and states (LANDD_MAX_TIMERS)"),
                               (holds, MAX_HOLDS, "holds and filters (LANDD_MAX_HOLDS)")):
        if count > limit:
            errs.add(doc.where, "elements", f"{count} {what}; the core holds at most {limit}")
    if errs.errors:
        return None

    for el in runtime:
        for key in el.fields:
            node = el.fields[key]
            if not isinstance(node, ex.Node):
                continue
            needs = comp.needs(node)
            if key in ("rise", "fall") and needs:
                errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.{key}",
                         f"a dwell time must not depend on signals that can be lost ({', '.join(sorted(needs))})")
            if el.kind == "hold" and key == "initial" and needs:
                errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.initial",
                         "a hold's initial value must not read signals")
            el.needs[key] = comp.mask(needs)
            el.c[key] = comp.c(node)
    used = set()
    for el in order:
        for node in el.fields.values():
            if isinstance(node, ex.Node):
                used |= {n for n, _, _ in ex.names(node) if scope.get(n, ("",))[0] == "param"}
    params_used = sorted(used)
    chain = doc.get("chain", Seq())
    if not isinstance(chain, Seq) or any(defined.get(s) is None or defined[s].kind != "state" for s in chain):
        errs.add(doc.value_at.get("chain", doc.where), "chain", "expected a list of this vehicle's states")
        return None
    twice = sorted({s for s in chain if chain.count(s) > 1})
    if twice:  # "x entered only within x" is a property no state can have (make verify)
        errs.add(doc.value_at.get("chain", doc.where), "chain",
                 f"each state at most once: {', '.join(twice)} is listed more than once")
        return None
    return Vehicle(vname, doc.get("description", ""), file, constants, runtime,
                   [el for el in order if el.kind == "let"], flags, timers, holds, params_used, list(chain))


def _expanded(node, lets):
    """(nodes, depth) of node once the lets it reads are written out; lets: name -> (nodes, depth)."""
    size, depth = 1, 1
    if node.op == "name" and node.value in lets:
        return lets[node.value]
    for a in node.args:
        s, d = _expanded(a, lets)
        size, depth = size + s, max(depth, d + 1)
    return size, depth


def _check_expansion(order, errs):
    """Lets are written out where they are read; refuse what would grow beyond the limits
    (each let reading the one before twice doubles the size), in evaluation order so that
    each let is measured once."""
    lets = {}
    for el in order:
        for key, node in el.fields.items():
            if not isinstance(node, ex.Node):
                continue
            size, depth = _expanded(node, lets)
            if size > MAX_EXPANDED_NODES or depth > MAX_EXPANDED_DEPTH:
                errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.{key}",
                         f"with the lets it reads written out, {size} nodes nested {depth} deep; at most "
                         f"{MAX_EXPANDED_NODES} nodes and {MAX_EXPANDED_DEPTH} levels (read fewer lets, or a hold)")
                return
            if el.kind == "let":
                lets[el.name] = (size, depth)


def _check_values(order, scope, errs, sources):
    """What the spec fixes must be meaningful: no division by a constant zero, no constant
    beyond a float, and dwell times that are finite, >= 0 and within the core's limit for
    the default parameters (a dwell the timers clamp would not mean what it says)."""
    fixed = {n: (e if k == "enum" else e.value) for n, (k, e) in scope.items() if k in ("enum", "const")}
    defaults = dict(fixed)
    defaults.update({n: e.default for n, (k, e) in scope.items() if k == "param"})
    for el in order:
        for key, node in el.fields.items():
            if not isinstance(node, ex.Node):
                continue
            at = el.field_at.get(key, el.where)
            try:
                constant_problems(node, fixed)
            except ex.ExprError as err:
                errs.add(sources.at(at, err.offset) if key in el.field_at else at, f"elements.{el.name}.{key}", str(err))
                continue
            if key in ("rise", "fall"):
                v = try_evaluate(node, defaults)
                if v is not None and not 0 <= v <= MAX_DWELL_S:
                    errs.add(at, f"elements.{el.name}.{key}",
                             f"a dwell time in [0, {MAX_DWELL_S}] s, got {v:g} for the default parameters")
        if el.kind == "let":
            v = try_evaluate(el.fields["expr"], defaults)
            if v is not None:
                defaults[el.name] = v


def _filter_as_hold(el):
    """A first-order filter is a hold that reads its own previous value."""
    f = el.fields
    pos = f["input"].offset
    me = ex.Node("name", pos, el.name)
    step = ex.Node("bin", pos, "+", [ex.Node("bin", pos, "*", [f["decay"], me]),
                                      ex.Node("bin", pos, "*", [f["gain"], f["input"]])])
    if "reset_when" in f:
        step = ex.Node("ternary", pos, None, [f["reset_when"], f.get("reset_to", ex.Node("num", pos, 0.0)), step])
    el.fields = {"value": step, "when": f.get("when", ex.Node("bool", pos, True)),
                 "initial": f.get("initial", ex.Node("num", pos, 0.0))}
    el.field_at = {"value": el.field_at["input"], "when": el.field_at.get("when", el.field_at["input"]),
                   "initial": el.field_at.get("initial", el.where)}
    el.source_kind = "filter"
    el.kind = "hold"


def _order(elements, scope, errs, sources, broken=frozenset()):
    """Evaluation order: after what an element reads; before what it reads through prev()."""
    index = {el.name: i for i, el in enumerate(elements)}
    after = {i: set() for i in range(len(elements))}          # i must come after these
    for i, el in enumerate(elements):
        for key, node in el.fields.items():
            if not isinstance(node, ex.Node):
                continue
            try:
                refs = list(ex.names(node))
            except ex.ExprError as err:
                errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.{key}", str(err))
                continue
            for name, off, via_prev in refs:
                hit = scope.get(name)
                at = sources.at(el.field_at[key], off) if key in el.field_at else el.where
                if hit is None and (name in broken or name.split(".")[0] in broken):
                    continue
                if hit is None:
                    if name.count(".") == 1 and scope.get(name.split(".")[0], ("",))[0] == "signal":
                        errs.add(at, f"elements.{el.name}.{key}",
                                 f"{name!r}: {name.split('.')[0]} has no member {name.split('.')[1]!r}")
                    else:
                        errs.add(at, f"elements.{el.name}.{key}", f"undefined name {name!r}")
                    continue
                if name not in index:
                    continue
                j = index[name]
                if via_prev:
                    if elements[j].kind not in ("condition", "timer", "state"):
                        errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.{key}",
                                 f"prev() needs a condition, timer or state; {name!r} is a {elements[j].kind}")
                    elif j != i:
                        after[j].add(i)
                elif j == i and el.kind != "hold":
                    errs.add(el.field_at.get(key, el.where), f"elements.{el.name}.{key}",
                             f"{name!r} reads itself; use prev({name}) for the previous step's value")
                elif j != i:        # a hold reading itself sees its value before this step
                    after[i].add(j)
    if errs.errors:
        return None
    done, order = set(), []
    while len(order) < len(elements):
        ready = [i for i in range(len(elements)) if i not in done and after[i] <= done]
        if not ready:
            left = [i for i in range(len(elements)) if i not in done]
            cycle = _find_cycle(left, after)
            el = elements[cycle[0]]
            chain = " -> ".join(elements[k].name for k in cycle + [cycle[0]])
            errs.add(el.where, f"elements.{el.name}", f"dependency cycle: {chain} (break it with prev())")
            return None
        done.add(ready[0])
        order.append(elements[ready[0]])
    return order


def _find_cycle(left, after):
    start = left[0]
    path, seen = [start], {start}
    while True:
        nxt = min(j for j in after[path[-1]] if j in left)
        if nxt in seen:
            return path[path.index(nxt):]
        path.append(nxt)
        seen.add(nxt)


def _element_name(e):
    if isinstance(e, Map):
        kinds = [k for k in e if k in ELEMENT_KINDS]
        if len(kinds) == 1 and isinstance(e[kinds[0]], str):
            return kinds[0], e[kinds[0]]
    return None, None


def _resolve_extends(docs, errs, unresolved):
    """`extends: base` starts from base's constants and elements; an element of the same
    name replaces the base's (same kind), others are added. `abstract: true` vehicles are
    only bases. Returns the merged documents by file."""
    by_name = {d.get("vehicle"): k for k, d in docs.items() if isinstance(d, Map) and _is_c_name(d.get("vehicle"))}
    merged = {}

    def resolve(key, chain):
        """chain: the files extending this one, nearest last."""
        if key in merged:
            return merged[key]
        doc = docs[key]
        base_name = doc.get("extends")
        if base_name is None:
            merged[key] = doc
            return doc
        problem = None
        if not _is_c_name(base_name):
            problem = f"expected a vehicle name, got {ex.describe(base_name)}"
        elif base_name not in by_name:
            problem = f"unknown vehicle {base_name!r}"
        elif by_name[base_name] in chain + [key]:
            names = [str(docs[k].get("vehicle")) for k in chain + [key]]
            problem = f"extends cycle: {' -> '.join(names + [base_name])}"
        if problem is None and by_name[base_name] in unresolved:
            problem = ""                # the base's own extends is reported there
        if problem is not None:
            if problem:
                errs.add(doc.value_at["extends"], "extends", problem)
            unresolved.add(key)         # without its base it lacks what it inherits: no further errors
            merged[key] = doc
            return doc
        base = resolve(by_name[base_name], chain + [key])
        if by_name[base_name] in unresolved:
            unresolved.add(key)
        out = Map(doc)
        out.file, out.where, out.key_at, out.value_at = doc.file, doc.where, dict(doc.key_at), dict(doc.value_at)
        consts = Map(base.get("constants", Map()))
        consts.key_at = dict(getattr(base.get("constants"), "key_at", None) or {})
        consts.value_at = dict(getattr(base.get("constants"), "value_at", None) or {})
        consts.where = getattr(base.get("constants"), "where", doc.where)
        mine = doc.get("constants", Map())
        for k, v in (mine.items() if isinstance(mine, Map) else ()):
            consts[k] = v
            consts.key_at[k], consts.value_at[k] = mine.key_at[k], mine.value_at[k]
        out["constants"] = consts
        elements = Seq(base.get("elements", Seq()))
        elements.item_at = dict(getattr(base.get("elements"), "item_at", None) or {})
        elements.where = getattr(base.get("elements"), "where", doc.where)
        index = {_element_name(e)[1]: i for i, e in enumerate(elements) if _element_name(e)[1]}
        own = doc.get("elements", Seq())
        replaceable = set(index)        # the base's names; a name repeated in this file is a duplicate
        for i, e in enumerate(own if isinstance(own, Seq) else ()):
            kind, name = _element_name(e)
            if name in replaceable:
                replaceable.discard(name)
                base_kind = _element_name(elements[index[name]])[0]
                if base_kind != kind:
                    errs.add(own.item_at[i], f"elements.{name}", f"replaces {base_vehicle_label(base)}'s {base_kind} "
                             f"{name!r} with a {kind}; keep the kind")
                elements[index[name]] = e
                elements.item_at[index[name]] = own.item_at[i]
            else:
                index[name] = len(elements)
                elements.item_at[len(elements)] = own.item_at[i]
                elements.append(e)
        out["elements"] = elements
        for inherited in ("chain",):
            if inherited not in out and inherited in base:
                out[inherited] = base[inherited]
                out.value_at[inherited] = base.value_at[inherited]
        out.key_at.setdefault("elements", doc.where)
        out.value_at.setdefault("elements", doc.where)
        merged[key] = out
        return out

    def base_vehicle_label(base):
        return str(base.get("vehicle"))

    for key in sorted(docs):
        if isinstance(docs[key], Map):
            resolve(key, [])
    return merged, unresolved


# ---------------------------------------------------------------------------
def load_spec(spec_dir):
    """Returns the checked Spec, or raises SpecErrors listing every problem."""
    errs, sources = Collector(), _Sources()
    ck = _Checker(errs)
    files, source_list = _load_all(spec_dir, errs, sources)
    errs.raise_if_any()
    names = {}
    version, default_vehicle, states_out, conds_out = _outputs(files["landd.yaml"], ck, errs)
    # Every vehicle is checked against the outputs: without them, only their own error.
    outputs_ok = not errs.errors
    params = _params(files["params.yaml"], ck, errs, names)
    rules = _rules(files["params.yaml"], params, ck, errs, sources)
    groups, signals = _inputs(files["inputs.yaml"], ck, errs, names)
    scope = {p.name: ("param", p) for p in params}
    for s in signals:
        scope[s.name] = ("signal", s)
        for member, v in s.values.items():
            scope[f"{s.name}.{member}"] = ("enum", float(v))
    taken = cnames.check(cnames.claims(params, rules, groups, signals, states_out, conds_out), errs)
    vehicles = []
    # Inputs with errors would make every vehicle and frame that reads them fail too:
    # report the cause only.
    inputs_ok = not errs.errors
    unresolved = set()
    docs, _ = _resolve_extends({k: d for k, d in files.items() if k.startswith("vehicles")}, errs, unresolved)
    failed = set()
    for key in sorted(docs) if outputs_ok else ():
        if docs[key].get("abstract") is True:
            continue
        if key in unresolved:
            failed.add(str(docs[key].get("vehicle")))
            continue
        v = _vehicle(key, docs[key], scope, (states_out, conds_out), ck, errs, sources,
                     _written_names(files) - set(scope))
        if v is None:
            failed.add(str(docs[key].get("vehicle")))
            continue
        if any(o.name == v.name for o in vehicles):
            errs.add(files[key].value_at["vehicle"], "vehicle", f"duplicate vehicle {v.name!r}")
        vehicles.append(v)
    if not vehicles and not errs.errors:
        errs.add(("spec/vehicles", 0, 0), "vehicles", "no vehicle defined")
    if vehicles and default_vehicle not in [v.name for v in vehicles] + list(failed):
        errs.add(files["landd.yaml"].value_at["default_vehicle"], "default_vehicle",
                 f"unknown vehicle {default_vehicle!r} (defined: {', '.join(v.name for v in vehicles)})")
    frames, node = [], None
    if inputs_ok:
        n_errors = len(errs.errors)
        frames, node = load_frames(files["frames.yaml"], groups, states_out, conds_out, ck, errs)
        if len(errs.errors) == n_errors:        # frames.py reports clashes among frames itself
            taken = cnames.check(cnames.claims((), (), (), (), (), (), frames, node), errs, taken)
    for v in vehicles:   # each against the shared names only: two vehicles' files never meet
        key = next(k for k in docs if str(docs[k].get("vehicle")) == v.name)
        where = files[key].value_at["vehicle"]
        for ident, _, what in cnames.vehicle_claims(v, where):
            if ident in taken and not taken[ident][1].startswith(f"vehicle {v.name}:"):
                other_where, other = taken[ident]
                at = f" (line {other_where[1]})" if other_where else ""
                errs.add(where, "vehicle", f"{v.name!r}: its {what.split(': ', 1)[1]} becomes the C name {ident}, as "
                         f"{other}{at} does: rename the vehicle")
                break
        else:
            cnames.check(cnames.vehicle_claims(v, where), errs, {})
    proto = paramproto.load(files["frames.yaml"], params, rules, frames, ck, errs) if inputs_ok else None
    # The DroneCAN bindings only once the rest is clean: what they name must stand first.
    dc = None
    if not errs.errors:
        # the node's bitmasks, and the counters the classic frames have it keep
        node_fields = set(GROUP_MASKS) | {f.source.split(".", 1)[1] for fr in frames if fr.direction == "out"
                                          for f in fr.fields if f.kind == "node"}
        dc = dronecan.load(spec_dir, groups, [s for s in states_out], conds_out, node_fields, ck, errs, sources)
        if dc is not None:
            source_list.append(dronecan.SOURCE)
    errs.raise_if_any()
    return Spec(version, default_vehicle, states_out, conds_out, params, rules, groups, signals,
                vehicles, source_list, frames=frames, node=node, param_protocol=proto, dronecan=dc)
