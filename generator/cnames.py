"""The C identifiers the spec's names become, checked for collisions before rendering.

Names are mapped (upper-cased, prefixed, suffixed) into one preprocessor namespace, so two
different spec names can meet there (`flight` and `FLIGHT`, a group `a` and a group
`a_count`, a parameter `PROTO_H` and the include guard LANDD_PARAM_PROTO_H): the spec is
refused rather than rendered into a header that redefines a macro."""
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))
_DEFINE = re.compile(r"^\s*#\s*define\s+(LANDD_[A-Z0-9_]+)\b", re.M)


def reserved():
    """Macros the templates and the core headers define under fixed names."""
    names = set()
    folders = [os.path.join(HERE, "templates"), os.path.join(HERE, "..", "runtime", "core")]
    for folder in folders:
        for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else ():
            if name.endswith((".h", ".h.j2", ".c.j2")):
                with open(os.path.join(folder, name), encoding="utf-8") as f:
                    names |= set(_DEFINE.findall(f.read()))
    return names


def claims(params, rules, groups, signals, states, conditions, frames=(), node=None):
    """(C identifier, where, key) for every identifier a spec name becomes."""
    for p in params:
        yield f"LANDD_PARAM_{p.name}", p.where, f"parameters.{p.name}"
    for r in rules:
        yield f"LANDD_RULE_{r.name.upper()}", r.where, f"rules.{r.name}"
    for g in groups:
        yield f"LANDD_GROUP_{g.name.upper()}", g.where, f"groups.{g.name}"
        yield f"LANDD_GROUP_{g.name.upper()}_COUNT", g.where, f"groups.{g.name}"
    for s in signals:
        yield f"LANDD_SIG_{s.name.upper()}", s.where, f"signals.{s.name}"
        for m in s.values:
            yield f"LANDD_{s.name.upper()}_{m.upper()}", s.where, f"signals.{s.name}.values.{m}"
    for s in states:
        yield f"LANDD_STATE_{s.upper()}", None, f"outputs.states.{s}"
    for c in conditions:
        yield f"LANDD_COND_{c.upper()}", None, f"outputs.conditions.{c}"
    for fr in frames:
        base = f"LANDD_FRAME_{fr.name.upper()}"
        for suffix in ("", "_ID", "_EXTENDED", "_DLC", "_PERIOD_US", "_E2E_DATA_ID", "_GROUP"):
            yield base + suffix, fr.where, f"frames.{fr.name}"
        for fl in fr.table:
            yield f"LANDD_FIELD_{fr.name.upper()}_{fl.name.upper()}", fl.where, f"frames.{fr.name}.signals.{fl.name}"
    for c in (node.counters if node is not None else ()):
        yield f"LANDD_NODE_{c.upper()}", node.where, f"node.{c}"


def vehicle_claims(v, where):
    """(C identifier, where, key) of the macros a vehicle's own C file defines (LANDD_<VEHICLE>_
    K_/F_/H_...): they share the namespace of landd_gen.h, which that file includes, so a
    vehicle named `sig` with a flag `x` meets a signal `f_x` (LANDD_SIG_F_X). Reported at the
    vehicle's name: the name is what puts its macros there."""
    p = f"LANDD_{v.name.upper()}"
    for c in v.constants.values():
        yield f"{p}_K_{c.name}", where, f"vehicle {v.name}: constant {c.name}"
    for el in v.elements:
        if el.flag >= 0:
            yield f"{p}_F_{el.name.upper()}", where, f"vehicle {v.name}: flag {el.name}"
        if el.kind == "hold":
            yield f"{p}_H_{el.name.upper()}", where, f"vehicle {v.name}: hold {el.name}"


def check(claimed, errs, taken=None):
    """Reports each identifier claimed twice, or claimed although reserved."""
    taken = dict(taken or {})
    fixed = reserved()
    for ident, where, key in claimed:
        if ident in fixed:
            errs.add(where, key, f"becomes the C name {ident}, which the generated code already defines: rename it")
        elif ident in taken and taken[ident][1] != key:
            other_where, other = taken[ident]
            at = f" (line {other_where[1]})" if other_where else ""
            errs.add(where, key, f"becomes the C name {ident}, as {other}{at} does: rename one of them")
        else:
            taken.setdefault(ident, (where, key))
    return taken
