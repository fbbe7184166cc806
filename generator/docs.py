"""What the documentation templates (params.md, landd_<vehicle>.dot) are given.

Small pure functions over the checked model: expression text with lets written out,
which parameters each element reads, which states each parameter reaches, and the
edges of a vehicle's state diagram. Nothing here reads files or knows about C.
"""
import textwrap

from . import expr as ex

WRAP = 56          # characters per line in a diagram label


def expand(text, lets, _depth=0):
    """The expression as written, each let replaced by its own (expanded) text, so a
    reader sees parameters and conditions instead of intermediate names."""
    text = str(text)
    if _depth > len(lets):          # lets cannot be cyclic (the model rejects it); be safe anyway
        return text
    out, last = [], 0
    for kind, tok, pos in ex.tokenize(text):
        if kind == "name" and tok in lets:
            out.append(text[last:pos])
            out.append("(" + expand(lets[tok], lets, _depth + 1) + ")")
            last = pos + len(tok)
    out.append(text[last:])
    return "".join(out)


def let_texts(v):
    return {el.name: str(el.raw["expr"]) for el in v.lets}


def _reads(node):
    """Names an expression reads now (not through prev())."""
    return {n for n, _, via_prev in ex.names(node) if not via_prev}


def direct_reads(v):
    """element name -> names its fields read now, with lets resolved (lets are not elements)."""
    lets = {el.name: el.fields["expr"] for el in v.lets}

    def resolve(names, seen):
        out = set()
        for n in names:
            if n in lets and n not in seen:
                out |= resolve(_reads(lets[n]), seen | {n})
            elif n not in lets:
                out.add(n)
        return out

    return {el.name: resolve(set().union(*[_reads(f) for f in el.fields.values() if isinstance(f, ex.Node)]),
                             set())
            for el in v.elements}


def states_reached(v, start_names, reads=None):
    """The states whose value follows from start_names (parameters or elements), through any
    chain of conditions, timers and holds but not through another state. reads: v's
    direct_reads, when the caller has them (they cost more than the walk)."""
    reads = direct_reads(v) if reads is None else reads
    kind = {el.name: el.kind for el in v.elements}
    hit = set()
    for el in (e for e in v.elements if e.kind == "state"):
        seen, todo = set(), [el.name]
        while todo:
            name = todo.pop()
            if name in seen:
                continue
            seen.add(name)
            if reads[name] & start_names:
                hit.add(el.name)
                break
            todo += [n for n in reads[name] if n in reads and (kind[n] != "state")]
    return hit


def param_usage(spec):
    """parameter -> [(vehicle, [states], [other elements that read it directly])], vehicles in spec order."""
    usage = {p.name: [] for p in spec.params}
    for v in spec.vehicles:
        reads = direct_reads(v)
        for p in spec.params:
            readers = sorted(n for n, r in reads.items() if p.name in r)
            if not readers:         # not read, or only by a let no element uses
                continue
            states = sorted(states_reached(v, {p.name}, reads))
            usage[p.name].append((v.name, states, readers))
    return usage


def rules_for(spec, name):
    return [r for r in spec.rules if name in _reads(r.check)]


# ---------------------------------------------------------------------------
def _positive_reads(node, lets, elements, seen=frozenset(), negated=False):
    """What a flag waits for: the states and timers read under an even number of negations
    (not one it waits to be gone), through lets and the main field of conditions and holds.
    A read through prev() comes back as "prev:NAME" (the value one step before)."""
    out = set()
    op = node.op
    if op == "name":
        n = node.value
        if n in lets and n not in seen:
            out |= _positive_reads(lets[n], lets, elements, seen | {n}, negated)
        elif n in elements and elements[n].kind in ("condition", "hold") and n not in seen:
            el = elements[n]
            main = el.fields.get({"condition": "expr", "hold": "value"}[el.kind])
            if isinstance(main, ex.Node):
                out |= _positive_reads(main, lets, elements, seen | {n}, negated)
        elif not negated:
            out.add(n)
        return out
    if op == "call" and node.value == "prev":
        n = node.args[0].value
        return {f"prev:{n}"} if not negated and elements.get(n) and elements[n].kind in ("state", "timer") else out
    if op == "not":
        return _positive_reads(node.args[0], lets, elements, seen, not negated)
    args = node.args[1:] if op == "ternary" else node.args      # a ternary's test chooses, it is not waited for
    for a in args:
        out |= _positive_reads(a, lets, elements, seen, negated)
    return out


def dot_text(text):
    """A DOT quoted-string body, wrapped into left-justified lines."""
    lines = []
    for para in str(text).split("\n"):
        indent = " " * (len(para) - len(para.lstrip(" ")) + 4)     # continuation lines stand out
        lines += textwrap.wrap(para, WRAP, break_long_words=False, break_on_hyphens=False,
                               subsequent_indent=indent) or [""]
    return "".join(line.replace("\\", "\\\\").replace('"', '\\"') + "\\l" for line in lines)


def state_diagram(spec, v):
    """Nodes and edges of one vehicle's state diagram. An edge P -> S: S becomes true once
    its condition has held for its dwell, and the condition waits for P (a state, or a timer
    shown because a state waits for it; dashed: P's value one step before). A flag that
    waits for no other is entered from `in_air` (the start)."""
    lets = {el.name: el.fields["expr"] for el in v.lets}
    lets_text = let_texts(v)
    elements = {el.name: el for el in v.elements}
    order = {s: i for i, s in enumerate(spec.states)}
    flags = {el.name for el in v.elements if el.kind in ("state", "timer")}
    # The states, then the timers they wait for (directly or through other timers).
    shown = sorted((el for el in v.elements if el.kind == "state"), key=lambda e: order[e.name])
    sources = {}
    i = 0
    while i < len(shown):
        el = shown[i]
        i += 1
        if el.raw["set"] is False:
            sources[el.name] = []
            continue
        reads = _positive_reads(el.fields["set"], lets, elements)
        found = [(r.split(":")[-1], r.startswith("prev:")) for r in sorted(reads) if r.split(":")[-1] in flags]
        sources[el.name] = [(n, prev) for n, prev in found if n != el.name]
        for n, _ in sources[el.name]:
            if all(n != e.name for e in shown):
                shown.append(elements[n])
    rank = {e.name: k for k, e in enumerate(shown)}
    nodes, edges = [], []
    for el in shown:
        rise = expand(el.raw.get("rise", "0"), lets_text)
        fall = expand(el.raw.get("fall", "0"), lets_text)
        never = el.raw["set"] is False          # a state this vehicle does not have (YAML `set: false`)
        nodes.append(dict(name=el.name, timer=el.kind == "timer", initial=bool(el.fields.get("initial")),
                          never=never, leave="at once" if fall.strip() in ("0", "0.0") else f"after {fall} s",
                          on_lost=bool(el.fields.get("on_lost"))))
        if never:
            continue
        cond = expand(el.raw["set"], lets_text)
        dwell = "at once" if rise.strip() in ("0", "0.0") else f"held for {rise} s"
        for src, prev in sorted(sources[el.name], key=lambda sp: rank[sp[0]]) or [("in_air", False)]:
            edges.append(dict(src=src, dst=el.name, prev=prev, label=f"{cond}\n[{dwell}]"))
    in_diagram = {n["name"] for n in nodes}
    conditions = [(el.name, expand(el.raw["expr"], lets_text)
                   + (f"  (applies only if {expand(el.raw['only_if'], lets_text)})" if "only_if" in el.raw else "")
                   + ("  (lost: true)" if el.fields.get("on_lost") else "  (lost: false)"))
                  for el in v.elements if el.kind == "condition"]
    timers = [(el.name, f"{expand(el.raw['set'], lets_text)} held for {expand(el.raw.get('rise', '0'), lets_text)} s"
               + (f", released after {expand(el.raw['fall'], lets_text)} s" if "fall" in el.raw else ""))
              for el in v.elements if el.kind == "timer" and el.name not in in_diagram]
    holds = [(el.name, _hold_text(el, lets_text)) for el in v.elements if el.kind == "hold"]
    constants = [(c.name, f"{c.value:g}{(' ' + c.unit) if c.unit else ''}") for c in v.constants.values()]
    return dict(nodes=nodes, edges=edges, conditions=conditions, timers=timers, holds=holds, constants=constants)


def _hold_text(el, lets_text):
    r = {k: expand(t, lets_text) for k, t in el.raw.items()}
    if el.source_kind == "filter":
        text = f"filter: {r['decay']} * itself + {r['gain']} * {r['input']}"
        text += f" while {r['when']}" if "when" in r else ""
        text += f"; {r.get('reset_to', '0')} while {r['reset_when']}" if "reset_when" in r else ""
    else:
        text = f"{r['value']}, sampled while {r['when']}"
    return text + f" (initially {r.get('initial', '0')})"


def template_context(spec):
    return dict(param_usage=param_usage(spec), rules_for=lambda n: rules_for(spec, n),
                diagram=lambda v: state_diagram(spec, v), dot=dot_text,
                md=lambda t: str(t).replace("|", "\\|").replace("\n", " "))
