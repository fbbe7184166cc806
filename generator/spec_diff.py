"""What a spec edit changes, in words a reviewer reads.

    python3 -m generator.spec_diff [REF] [--spec DIR] [--old DIR]      (make spec-diff REF=main)

Compares the spec at git revision REF (default HEAD; or the folder --old) with the spec in
DIR (default spec/, the working tree), both loaded by the generator, so what is compared is
what the generator makes of them: parameters, rules, input groups and signals, CAN frames
and their layouts, reported states and conditions, each vehicle's constants and elements
(expressions as written), and each vehicle's state diagram (gen/landd_<vehicle>.dot) edge
by edge; then every field of the spec's YAML files that changed, as written (file: key path:
old -> new), so that an edit no summary above knows of (node.backup_step, the parameter
protocol's IDs, an E2E field...) is never "no change". Prints "no change" when there is none.
Exit 0, or 1 when either spec does not load (the generator's errors are printed) or REF is not
a revision whose spec/ can be taken out.
"""
import argparse
import os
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
    # A revision never starts with "-" (git check-ref-format): such a REF is refused, not
    # handed to git as an option; --end-of-options keeps anything else a revision too.
    if ref.startswith("-"):
        raise SystemExit(f"spec-diff: {ref!r} is not a git revision (it would be read as an option)")
    r = subprocess.run(["git", "rev-parse", "--verify", "--quiet", "--end-of-options", f"{ref}^{{commit}}"],
                       cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"spec-diff: {ref!r} is not a git revision")
    sha = r.stdout.strip()
    try:
        tar = subprocess.run(["git", "archive", "--format=tar", sha, "spec"], cwd=ROOT, check=True,
                             capture_output=True).stdout
    except subprocess.CalledProcessError as e:
        raise SystemExit(f"spec-diff: git archive {ref} spec: {e.stderr.decode().strip()}")
    with tarfile.open(fileobj=BytesIO(tar)) as t:
        for m in t.getmembers():
            # what the data filter refuses, said as one line: a link out of spec/ names a file of
            # another machine, not of the revision
            if m.issym():
                target = os.path.normpath(os.path.join(os.path.dirname(m.name), m.linkname))
                if os.path.isabs(m.linkname) or not (target == "spec" or target.startswith("spec/")):
                    raise SystemExit(f"spec-diff: {ref}: {m.name} is a link to {m.linkname}, outside spec/: "
                                     "the revision's spec cannot be taken out")
            elif not (m.isfile() or m.isdir() or m.islnk()):
                raise SystemExit(f"spec-diff: {ref}: {m.name} is not a file or a folder")
        try:
            t.extractall(into, filter="data") if hasattr(tarfile, "data_filter") else t.extractall(into)
        except (tarfile.TarError, OSError) as e:
            raise SystemExit(f"spec-diff: {ref}: its spec/ cannot be taken out: {e}")
    return Path(into) / "spec"


# --- every field as written --------------------------------------------------------------
def _item_key(item, i, siblings):
    """How a list item is named in a key path: by its name (`name:`, or the value of its first
    key, as a vehicle's `- let: widened`) when that is unique in the list, else by index."""
    def ident(x):
        if isinstance(x, dict) and x:
            if isinstance(x.get("name"), (str, int)):
                return str(x["name"])
            k, v = next(iter(x.items()))
            if isinstance(v, (str, int)) and not isinstance(v, bool):
                return f"{k} {v}"
        return None
    me = ident(item)
    if me is not None and sum(1 for s in siblings if ident(s) == me) == 1:
        return f"[{me}]"
    return f"[{i}]"


def _leaves(x, path, out):
    if isinstance(x, dict) and x:
        for k, v in x.items():
            _leaves(v, f"{path}.{k}" if path else str(k), out)
    elif isinstance(x, list) and any(isinstance(v, (dict, list)) for v in x):
        for i, v in enumerate(x):
            _leaves(v, path + _item_key(v, i, x), out)
    else:   # a scalar, or a list of scalars (states, a chain) compared whole
        out[path] = x


def fields_of(docs):
    """{"file: key.path": value} of every leaf of docs ({file: parsed YAML})."""
    out = {}
    for rel, doc in docs.items():
        leaves = {}
        _leaves(doc, "", leaves)
        out.update({f"{rel}: {k}" if k else rel: v for k, v in leaves.items()})
    return out


def fields(spec_dir):
    """fields_of the spec's YAML files (named relative to the spec folder)."""
    import yaml
    root = Path(spec_dir)
    return fields_of({p.relative_to(root).as_posix(): yaml.safe_load(p.read_text())
                      for p in sorted(root.rglob("*.yaml"))})


def _shown(v):
    if isinstance(v, list):
        return "[" + ", ".join(_shown(x) for x in v) + "]"
    return " ".join(_num(v).split()) if not isinstance(v, str) else " ".join(v.split())


def diff_fields(old, new):
    """Lines for every field that changed between two fields() maps."""
    lines = []
    for k in new:
        if k not in old:
            lines.append(f"  + {k}: {_shown(new[k])}")
        elif old[k] != new[k] or type(old[k]) is not type(new[k]):
            lines.append(f"  ~ {k}: {_shown(old[k])} -> {_shown(new[k])}")
    lines += [f"  - {k} (removed): was {_shown(old[k])}" for k in old if k not in new]
    return (["spec fields, as written (file: key path):"] + lines) if lines else []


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
        lines = diff(old[0], old[1], new[0], new[1]) + diff_fields(fields(old_dir), fields(args.spec))
    print(f"spec-diff: {args.old or args.ref} -> {args.spec}")
    print("\n".join(lines) if lines else "no change")
    return 0


if __name__ == "__main__":
    sys.exit(main())
