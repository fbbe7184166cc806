"""A Promela model of each vehicle's state machine, for the spin model checker.

Abstraction: one loop iteration is one detector step. Flags (conditions, timers, states)
are kept exactly; whatever depends on a number that is not a parameter — a comparison of
signals, a hold, an ok() — becomes a free boolean chosen anew each step, and so does the
loss of a needed signal (the element may take its on_lost value any step). Parameters
that appear in parameter-only expressions take every integer value of a small range;
a dwell time is a parameter in ticks when it is one, else any of 0..MAX_DWELL ticks, chosen
each step (one choice per distinct dwell expression, as the same expression is the same
number in C) -- and chosen only where it can matter, at the first timer in the step that
is pending and has waited less than MAX_DWELL, so that a model with many timers does not
branch on the idle ones. This over-approximates every behaviour of the C, so a property proved here
holds there. The properties are written in the template; names come from the spec.
"""
import re

from .compile import BOOL

PASSES = 4           # model-building passes (each merges more single-use free booleans)
MAX_DWELL = 1        # ticks a non-parameter dwell may take
PARAM_RANGE = (-1, 2)


class _Model:
    def __init__(self, spec, vehicle):
        self.spec, self.v = spec, vehicle
        self.params = {p.name: p for p in spec.params}
        self.signals = {s.name: s for s in spec.signals}
        self.lets = {el.name: el for el in vehicle.lets}
        self.elements = {el.name: el for el in vehicle.elements}
        self.atoms = {}          # expression text -> free boolean name
        self.dwells = {}         # dwell expression text -> free dwell name
        self.used_params = set()
        self.bool_signals = set()
        self.uses = {}           # atom key -> times used (from a first pass)
        self.counted = {}        # atom key -> times used in this pass
        self.once = set()        # conditions that are a lone free boolean read exactly once

    # -- classification ---------------------------------------------------
    def param_only(self, n):
        if n.op in ("num", "bool"):
            return True
        if n.op == "name":
            if n.value in self.params:
                return True
            let = self.lets.get(n.value)
            return let is not None and self.param_only(let.fields["expr"])
        if n.op == "call":
            return False
        return all(self.param_only(a) for a in n.args)

    def atom(self, n, text):
        key = text
        if key not in self.atoms:
            self.atoms[key] = f"a{len(self.atoms)}"
        self.counted[key] = self.counted.get(key, 0) + 1
        return self.atoms[key]

    def single_use(self, name):
        key = next((k for k, v in self.atoms.items() if v == name), None)
        return key is not None and self.uses.get(key, 0) == 1

    def is_free(self, text):
        """An expression of free booleans used nowhere else: it may take either value, so it
        is one free boolean (branching over its parts would only repeat the same outcomes)."""
        if re.search(r"\b[fsP]_\w+|\btrue\b|\bfalse\b", text):
            return False
        atoms = re.findall(r"\ba\d+\b", text)
        return bool(atoms) and len(set(atoms)) == len(atoms) and all(self.single_use(a) for a in atoms)

    def free_or(self, text):
        if text in self.atoms.values() or not self.is_free(text):
            return text
        return self.atom(None, f"free({text})")

    def chain(self, n, op, text_of):
        """An and/or chain; free booleans used nowhere else merge into one (fewer branches)."""
        items = []

        def flatten(x):
            if x.op == "bin" and x.value == op:
                flatten(x.args[0])
                flatten(x.args[1])
            else:
                items.append(x)
        flatten(n)
        parts = [self.free_or(self.pb(x, text_of)) for x in items]
        lone = [p for p in parts if p in self.atoms.values() and self.single_use(p)]
        if len(lone) >= 2:
            merged = self.atom(None, f"{op}(" + ",".join(sorted(lone)) + ")")
            parts = [p for p in parts if p not in lone] + [merged]
        o = "&&" if op == "and" else "||"
        return parts[0] if len(parts) == 1 else "(" + f" {o} ".join(parts) + ")"

    # -- parameter-only integers ------------------------------------------
    def pint(self, n):
        if n.op == "num":
            if n.value != int(n.value):
                return None
            return str(int(n.value))
        if n.op == "bool":
            return "1" if n.value else "0"
        if n.op == "name":
            if n.value in self.params:
                self.used_params.add(n.value)
                return f"P_{n.value}"
            return self.pint(self.lets[n.value].fields["expr"])
        if n.op == "neg":
            a = self.pint(n.args[0])
            return None if a is None else f"(-{a})"
        if n.op == "bin" and n.value in ("+", "-", "*", "/"):
            a, b = self.pint(n.args[0]), self.pint(n.args[1])
            return None if a is None or b is None else f"({a} {n.value} {b})"
        return None

    def structural(self, n):
        """Whether n's truth depends on a flag or a bool signal through logic alone. A
        comparison of numbers does not: the free numbers on one side make it free anyway."""
        if n.op == "name":
            el = self.elements.get(n.value)
            if el is not None and el.kind != "hold":
                return True
            let = self.lets.get(n.value)
            if let is not None and let.type == BOOL:
                return self.structural(let.fields["expr"])
            sig = self.signals.get(n.value)
            return sig is not None and sig.type == "bool"
        if n.op == "call":
            return n.value == "prev"
        if n.op in ("not",) or (n.op == "bin" and n.value in ("and", "or")):
            return any(self.structural(a) for a in n.args)
        if n.op == "ternary":
            return any(self.structural(a) for a in n.args)
        if n.op == "bin" and n.value in ("==", "!="):
            return self.structural(n.args[0]) and self.structural(n.args[1])
        return False

    # -- flags ------------------------------------------------------------
    def pb(self, n, text_of):
        if not self.structural(n) and not (self.param_only(n) and n.op not in ("num",)):
            return self.atom(n, text_of(n))
        op = n.op
        if op == "bool":
            return "true" if n.value else "false"
        if op == "name":
            name = n.value
            if name in self.once:
                return self.atom(n, f"cond:{name}")
            if name in self.elements and self.elements[name].kind != "hold":
                return f"f_{name}"
            if name in self.lets and self.lets[name].type == BOOL:
                return f"({self.pb(self.lets[name].fields['expr'], text_of)})"
            sig = self.signals.get(name)
            if sig is not None and sig.type == "bool":
                # A bool input read once is a free boolean like any other (armed is kept:
                # the properties read it).
                key = f"sig:{name}"
                if name != "armed" and self.uses.get(key, 0) == 1:
                    return self.atom(n, key)
                self.counted[key] = self.counted.get(key, 0) + 1
                self.bool_signals.add(name)
                return f"s_{name}"
            return self.atom(n, text_of(n))
        if op == "not":
            return f"(!{self.pb(n.args[0], text_of)})"
        if op == "call" and n.value == "prev":
            return f"f_{n.args[0].value}"
        if op == "ternary":
            c, a, b = n.args
            pc, pa, pb = self.pb(c, text_of), self.pb(a, text_of), self.pb(b, text_of)
            # Either branch a free boolean used nowhere else: whichever c picks, the value is
            # free, so the whole is one free boolean.
            if pa != pb and all(p in self.atoms.values() and self.single_use(p) for p in (pa, pb)):
                return self.atom(None, f"ternary({pa},{pb})")
            return f"({pc} -> {pa} : {pb})"
        if op == "bin" and n.value in ("and", "or"):
            return self.chain(n, n.value, text_of)
        if op == "bin" and n.value in ("<", "<=", ">", ">=", "==", "!="):
            a, b = n.args
            if self.param_only(a) and self.param_only(b):
                ia, ib = self.pint(a), self.pint(b)
                if ia is not None and ib is not None:
                    return f"({ia} {n.value} {ib})"
        return self.atom(n, text_of(n))

    def dwell(self, n, text_of):
        if n.op == "num" and n.value == 0:
            return "0"
        if n.op == "name" and n.value in self.params:
            self.used_params.add(n.value)
            return f"(P_{n.value} > 0 -> P_{n.value} : 0)"
        key = text_of(n)
        if key not in self.dwells:
            self.dwells[key] = f"d{len(self.dwells)}"
        return self.dwells[key]


def _cone(steps, targets):
    """Only what the checked flags depend on, in their original order."""
    need, by_name = set(targets), {s["name"]: s for s in steps}
    changed = True
    while changed:
        changed = False
        for name in list(need):
            s = by_name.get(name)
            if s is None:
                continue
            for r in re.findall(r"\bf_(\w+)", s["expr"]):
                if r not in need:
                    need.add(r)
                    changed = True
    return [s for s in steps if s["name"] in need]


def _text(n):
    if n.op == "num":
        return repr(n.value)
    if n.op == "bool":
        return str(n.value)
    if n.op == "name":
        return n.value
    return f"{n.op}:{n.value}(" + ",".join(_text(a) for a in n.args) + ")"


def build(spec, vehicle):
    """The view the template renders: one step as Promela statements, in C's order.

    Built a few times: each pass learns which free booleans are used only once, so the
    next can merge them (a model with fewer free choices per step checks much faster)."""
    uses, once = {}, set()
    protected = set(vehicle.chain) | {"disarm_request", "landed"}
    for _ in range(PASSES):
        result = _build(spec, vehicle, uses, once)
        uses = dict(result["_model"].counted)
        refs = {}
        for s in result["steps"]:
            for r in re.findall(r"\bf_(\w+)", s["expr"]):
                refs[r] = refs.get(r, 0) + 1
        atoms = set(result["_model"].atoms.values())
        # Conditions that are one free boolean, read once by a later element, never by prev().
        once |= {s["name"] for s in result["steps"] if s["kind"] == "condition" and s["expr"] in atoms
                 and not s["may_be_lost"] and refs.get(s["name"], 0) == 1 and s["name"] not in result["prev_read"]
                 and s["name"] not in protected}
        for name in once:
            uses[f"cond:{name}"] = 1
    result["steps"] = [s for s in result["steps"] if s["name"] not in once]
    result["transient"] = [c for c in result["transient"] if c not in once]
    result["flags"] = [f for f in result["flags"] if f not in once]
    result.pop("_model")
    result.pop("prev_read")
    return result


def _lost_guard(step):
    """The loss branch is taken only where it gives another value than the expression:
    where both give the same, spin would search the same successor twice (the same
    outcomes, so the same proof, at a fraction of the transitions)."""
    return f"({step['expr']})" if step["on_lost"] == "false" else f"!({step['expr']})"


def _build(spec, vehicle, uses, once):
    m = _Model(spec, vehicle)
    m.uses, m.once = uses, once
    steps = []
    for el in vehicle.elements:
        if el.kind == "hold":
            continue
        f = el.fields
        if el.kind == "condition":
            expr = m.pb(f["expr"], _text)
            if "only_if" in f:
                expr = m.free_or(f"(!{m.pb(f['only_if'], _text)} || {expr})")
            expr = m.free_or(expr)
            steps.append(dict(kind="condition", name=el.name, expr=expr,
                              may_be_lost=el.needs["expr"] != "0u" and expr not in m.atoms.values(),
                              on_lost="true" if f["on_lost"] else "false", where=el.where))
        else:
            req = m.pb(f["set"], _text)
            steps.append(dict(kind="timer", name=el.name, expr=req,
                              may_be_lost=el.needs["set"] != "0u" and req not in m.atoms.values(),
                              on_lost="true" if f["on_lost"] else "false",
                              rise=m.dwell(f["rise"], _text), fall=m.dwell(f["fall"], _text),
                              initial="true" if f.get("initial") else "false", where=el.where))
    for s in steps:
        s["lost_guard"] = _lost_guard(s)
    steps = _cone(steps, set(vehicle.chain) | {"disarm_request", "landed"})
    kept = {s["name"] for s in steps}
    persistent = set()
    for s in steps:
        persistent |= {w[2:] for w in re.findall(r"\bf_\w+", s["expr"])} & kept
    # A condition read only later in the same step need not survive the step (smaller state).
    order = [s["name"] for s in steps]
    for s in steps:
        reads = {w[2:] for w in re.findall(r"\bf_\w+", s["expr"])}
        s["reads"] = reads
    prev_read = set()
    for i, s in enumerate(steps):
        prev_read |= {r for r in s["reads"] if r in order[i:]}
    transient = [s["name"] for s in steps if s["kind"] == "condition" and s["name"] not in prev_read]
    used_atoms = set()
    for s in steps:
        used_atoms |= set(re.findall(r"\ba\d+\b", s["expr"]))
    used_dwells = {s[k] for s in steps if s["kind"] == "timer" for k in ("rise", "fall")}
    used_params = {p for p in m.used_params if any(f"P_{p}" in (s["expr"] + s.get("rise", "") + s.get("fall", ""))
                                                     for s in steps)} | ({"COM_DISARM_LAND"} & m.used_params)
    m.used_params = used_params
    params = []
    for name in sorted(m.used_params):
        p = m.params[name]
        lo = max(PARAM_RANGE[0], int(-(-p.min // 1)))
        hi = min(PARAM_RANGE[1], int(p.max // 1))
        params.append(dict(name=name, lo=lo, hi=max(lo, hi)))
    names = {el.name for el in vehicle.elements}
    signals_used = sorted(s for s in m.bool_signals if any(f"s_{s}" in st["expr"] for st in steps))
    return dict(steps=steps, atoms=sorted((a for a in m.atoms.values() if a in used_atoms), key=lambda a: int(a[1:])),
                dwells=sorted((d for d in m.dwells.values() if d in used_dwells), key=lambda d: int(d[1:])),
                params=params, transient=transient,
                bool_signals=sorted(set(signals_used) | ({"armed"} & m.bool_signals)), max_dwell=MAX_DWELL,
                tick_cap=max([MAX_DWELL] + [p["hi"] for p in params]) + 1,
                flags=[s["name"] for s in steps], timers=[s["name"] for s in steps if s["kind"] == "timer"],
                chain=[s for s in vehicle.chain if s in names], has=names, _model=m, prev_read=prev_read)
