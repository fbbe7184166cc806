"""What a spec edit changes, in words a reviewer reads.

    python3 -m generator.spec_diff [REF] [--spec DIR] [--old DIR]      (make spec-diff REF=main)

Compares the spec at git revision REF (default HEAD; or the folder --old) with the spec in
DIR (default spec/, the working tree), both loaded by the generator, so what is compared is
what the generator makes of them: parameters, rules, input groups and signals, CAN frames
and their layouts, reported states and conditions, each vehicle's constants and elements
(expressions as written), and each vehicle's state diagram (gen/landd_<vehicle>.dot) edge
by edge. Prints "no change" when there is none. Exit 0, or 1 when either spec does not load
(the generator's errors are printed).
"""
import argparse
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

from .errors import SpecError, SpecErrors
from .model import load_spec
from .render import render

ROOT = Path(__file__).resolve().parent.parent


def _load(spec_dir, label):
    try:
        spec = load_spec(str(spec_dir))
        return spec, render(spec)
    except SpecErrors as e:
        errs = e.errors
    except SpecError as e:
        errs = [e]
    for err in errs:
        print(f"{label}: {err}", file=sys.stderr)
    raise SystemExit(1)


def _spec_at(ref, into):
    """spec/ at git revision ref, extracted into the folder into."""
    try:
        tar = subprocess.run(["git", "archive", "--format=tar", ref, "spec"], cwd=ROOT, check=True,
                             capture_output=True).stdout
    except subprocess.CalledProcessError as e:
        raise SystemExit(f"spec-diff: git archive {ref} spec: {e.stderr.decode().strip()}")
    with tarfile.open(fileobj=BytesIO(tar)) as t:
        t.extractall(into, filter="data") if hasattr(tarfile, "data_filter") else t.extractall(into)
    return Path(into) / "spec"


def _num(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


def _compare(title, old, new, facts, out):
    """old/new: name -> object; facts(obj) -> {fact: text}. Appends lines to out."""
    lines = []
    for n in new:
        if n not in old:
            lines.append(f"  + {n}: " + ", ".join(f"{k} {v}" for k, v in facts(new[n]).items() if v != ""))
    for n in old:
        if n not in new:
            lines.append(f"  - {n} (removed)")
    for n in new:
        if n in old:
            a, b = facts(old[n]), facts(new[n])
            ch = [f"{k} {a.get(k, '-')} -> {b.get(k, '-')}" for k in dict.fromkeys(list(a) + list(b))
                  if a.get(k) != b.get(k)]
            if ch:
                lines.append(f"  ~ {n}: " + "; ".join(ch))
    if lines:
        out.append(f"{title}:")
        out.extend(lines)


def _param(p):
    return {"type": p.type, "default": _num(p.default), "range": f"[{_num(p.min)}, {_num(p.max)}]",
            "unit": p.unit or "-"}


def _group(g):
    return {"timeout": f"{_num(g.timeout)} s", "optional": "yes" if g.optional else "no",
            "signals": " ".join(s.name for s in g.signals)}


def _signal(s):
    return {"group": s.group.name, "type": s.type, "range": f"[{_num(s.min)}, {_num(s.max)}]",
            "unit": s.unit or "-", "valid_by": s.valid_by.name if s.valid_by else "-",
            "values": " ".join(f"{k}={v}" for k, v in s.values.items()) if s.values else ""}


def _frame(f):
    d = {"direction": f.direction, "id": f"0x{f.id:X}" + (" extended" if f.extended else ""),
         "dlc": str(f.dlc) + (" CAN FD" if f.fd else ""), "period": f"{_num(f.period)} s" if f.period else "-",
         "sent": f.send if f.direction == "out" else "-",
         "e2e": f"data ID 0x{f.e2e.data_id:04X}" if f.e2e else "no"}
    for fl in f.fields:
        layout = f"{fl.start}|{fl.length} {'BE' if fl.order == 'big_endian' else 'LE'}"
        if f.direction == "in":
            layout += (f"{' signed' if fl.signed else ''} scale {_num(fl.scale)} offset {_num(fl.offset)}"
                       f"{'' if fl.invalid_raw is None else f' n/a {fl.invalid_raw}'}")
        else:
            layout += f" {fl.source}"
        d[f"field {fl.name}"] = layout
    return d


def _element(el):
    return {"kind": el.source_kind, **{k: str(v) for k, v in sorted(el.raw.items())}}


def _edges(dot):
    """edge 'a -> b' -> its label (condition and dwell), one line."""
    out = {}
    for line in dot.splitlines():
        s = line.strip()
        if " -> " in s and s.endswith("];"):
            head, _, attrs = s.partition(" [")
            label = attrs.split('label="', 1)[1].rsplit('"', 1)[0] if 'label="' in attrs else attrs
            out[head] = " ".join(label.replace("\\l", " ").split())
    return out


def diff(old_spec, old_files, new_spec, new_files):
    out = []
    _compare("parameters", {p.name: p for p in old_spec.params}, {p.name: p for p in new_spec.params}, _param, out)
    _compare("parameter rules", {r.name: r for r in old_spec.rules}, {r.name: r for r in new_spec.rules},
             lambda r: {"check": r.c, "reason": r.reason}, out)
    _compare("input groups", {g.name: g for g in old_spec.groups}, {g.name: g for g in new_spec.groups}, _group, out)
    _compare("input signals", {s.name: s for s in old_spec.signals}, {s.name: s for s in new_spec.signals},
             _signal, out)
    _compare("CAN frames (spec/frames.yaml)", {f.name: f for f in old_spec.frames},
             {f.name: f for f in new_spec.frames}, _frame, out)
    _compare("reported states and conditions (spec/landd.yaml)",
             {"states": old_spec.states, "conditions": old_spec.conditions},
             {"states": new_spec.states, "conditions": new_spec.conditions},
             lambda bits: {"bits": " ".join(f"{i}:{n}" for i, n in enumerate(bits))}, out)
    ov, nv = {v.name: v for v in old_spec.vehicles}, {v.name: v for v in new_spec.vehicles}
    _compare("vehicles", ov, nv, lambda v: {"file": v.file, "description": v.description}, out)
    for name in nv:
        if name not in ov:
            continue
        a, b = ov[name], nv[name]
        _compare(f"vehicle {name}: constants", a.constants, b.constants,
                 lambda c: {"value": _num(c.value), "unit": c.unit or "-"}, out)
        _compare(f"vehicle {name}: elements", {e.name: e for e in a.elements + a.lets},
                 {e.name: e for e in b.elements + b.lets}, _element, out)
        dot = f"landd_{name}.dot"
        ea, eb = _edges(old_files.get(dot, "")), _edges(new_files.get(dot, ""))
        if ea != eb:
            out.append(f"vehicle {name}: state diagram (gen/{dot}), edge: condition [dwell]")
            for e in eb:
                if e not in ea:
                    out.append(f"  + {e}: {eb[e]}")
            for e in ea:
                if e not in eb:
                    out.append(f"  - {e} (removed): was {ea[e]}")
            for e in eb:
                if e in ea and ea[e] != eb[e]:
                    out.append(f"  ~ {e}\n      before: {ea[e]}\n      after:  {eb[e]}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="spec-diff", description=__doc__.split("\n\n")[0])
    ap.add_argument("ref", nargs="?", default="HEAD", help="git revision of the old spec (default HEAD)")
    ap.add_argument("--old", type=Path, help="the old spec as a folder (instead of REF)")
    ap.add_argument("--spec", type=Path, default=ROOT / "spec", help="the new spec (default spec/)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        old_dir = args.old or _spec_at(args.ref, tmp)
        old = _load(old_dir, f"old spec ({args.old or args.ref})")
        new = _load(args.spec, f"new spec ({args.spec})")
    lines = diff(old[0], old[1], new[0], new[1])
    print(f"spec-diff: {args.old or args.ref} -> {args.spec}")
    print("\n".join(lines) if lines else "no change")
    return 0


if __name__ == "__main__":
    sys.exit(main())
