"""Mutations of the shipped spec, by family, for test_spec_mutations.py.

Each mutation edits a copy of spec/ as text (so that YAML oddities survive) and says
whether the generator must refuse it. `families(spec_dir)` yields them all; the test
samples them. The sites come from the shipped spec's own YAML nodes, so a new key or
file in the spec is mutated without a change here."""
import os
import random
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

# Injected into text fields: if this appears in generated C outside a comment or a
# string literal, the text escaped into code.
MARKER = "landd_injected_marker"


@dataclass
class Mutation:
    family: str
    name: str
    apply: object               # callable(spec_dir: Path)
    must_refuse: bool = False
    typo: tuple = ()            # (misspelt key, the key): if refused as unknown, say which was meant
    same_output: bool = False   # must be accepted, generating exactly the shipped gen/

    @property
    def id(self):
        return f"{self.family}:{self.name}"


def _files(spec_dir):
    return sorted(p.relative_to(spec_dir).as_posix() for p in Path(spec_dir).rglob("*.yaml"))


def _replace_span(rel, start, end, new):
    def apply(spec_dir):
        p = Path(spec_dir) / rel
        text = p.read_text()
        p.write_text(text[:start] + new + text[end:])
    return apply


def _edit(rel, fn):
    def apply(spec_dir):
        p = Path(spec_dir) / rel
        old = p.read_text()
        new = fn(old)
        assert new != old, f"the mutation no longer applies to {rel}: update spec_mutations.py"
        p.write_text(new)
    return apply


def _sites(spec_dir):
    """(file, path, key node, value node) for every mapping entry of every spec file."""
    for rel in _files(spec_dir):
        text = (Path(spec_dir) / rel).read_text()
        root = yaml.compose(text)
        stack = [(root, rel.replace("/", ".")[:-5])]
        while stack:
            node, path = stack.pop()
            if isinstance(node, yaml.MappingNode):
                for k, v in node.value:
                    yield rel, text, f"{path}.{k.value}", k, v
                    stack.append((v, f"{path}.{k.value}"))
            elif isinstance(node, yaml.SequenceNode):
                for i, v in enumerate(node.value):
                    stack.append((v, f"{path}[{i}]"))


def _single_line(node):
    return isinstance(node, yaml.ScalarNode) and node.start_mark.line == node.end_mark.line and not node.style == "|"


def _text_fields(spec_dir):
    for rel, text, path, k, v in _sites(spec_dir):
        if k.value in ("description", "reason", "unit", "comment") and _single_line(v):
            yield rel, text, path, v


def wrong_types(spec_dir):
    for rel, text, path, k, v in _sites(spec_dir):
        if not _single_line(v):
            continue
        s, e = v.start_mark.index, v.end_mark.index
        yield Mutation("list-for-scalar", path, _replace_span(rel, s, e, f"[{v.value or 'x'}]"), must_refuse=True)
        yield Mutation("map-for-scalar", path, _replace_span(rel, s, e, "{a: 1}"), must_refuse=True)
        for new in ("~", "true", "7", "-3.5", "word", "''"):
            yield Mutation("other-scalar", f"{path}={new}", _replace_span(rel, s, e, new))


def key_typos(spec_dir):
    for rel, text, path, k, v in _sites(spec_dir):
        if k.style or not k.value.isidentifier() or len(k.value) < 3:
            continue
        typo = k.value + k.value[-1]
        yield Mutation("key-typo", path, _replace_span(rel, k.start_mark.index, k.end_mark.index, typo),
                       typo=(typo, k.value))


def text_breakers(spec_dir):
    breakers = {
        "comment-end": f"x */ int {MARKER}; /* y",
        "quote": f'say "{MARKER}" twice',
        "backslash": "ends in a backslash \\\\",
        "newline": f"first\\n{MARKER} = 1;",
        "trigraph": "what??/",
        "line-comment": f"a // b ??/\\n int {MARKER};",
        "dbc-quote": f'x"; BO_ 1 {MARKER}: 8 Vector__XXX',
        "markdown-pipe": "a | b | c",
        "non-ascii": "Höhe über Grund",
    }
    for rel, text, path, v in _text_fields(spec_dir):
        for bname, b in breakers.items():
            quoted = '"' + b.replace('"', '\\"') + '"'
            yield Mutation("text-breaker", f"{path}:{bname}",
                           _replace_span(rel, v.start_mark.index, v.end_mark.index, quoted))


def _expr_sites(spec_dir):
    for rel, text, path, k, v in _sites(spec_dir):
        if k.value in ("expr", "set", "rise", "fall", "check", "value", "when", "only_if") \
                and rel.startswith(("vehicles", "params")) and _single_line(v):
            yield rel, path, k, v


def _set_value(rel, v, new):
    return _replace_span(rel, v.start_mark.index, v.end_mark.index, f'"{new}"')


def numbers(spec_dir):
    for rel, text, path, k, v in _sites(spec_dir):
        if not (_single_line(v) and v.tag == "tag:yaml.org,2002:float" or
                _single_line(v) and v.tag == "tag:yaml.org,2002:int"):
            continue
        for new in ("1e999", "-1e999", ".nan", ".inf", "1e39", "-1e39", "99999999999999999999999", "1e-50"):
            must = new in ("1e999", "-1e999", ".nan", ".inf", "1e39", "-1e39")
            yield Mutation("number", f"{path}={new}", _replace_span(rel, v.start_mark.index, v.end_mark.index, new),
                           must_refuse=must)
    for rel, path, k, v in _expr_sites(spec_dir):
        for new in ("1e999", "1e39", "0 * 1e999"):
            yield Mutation("number-in-expr", f"{path}={new}", _set_value(rel, v, f"{new} > 0" if k.value in (
                "expr", "set", "check", "when", "only_if") else new), must_refuse=True)


def dwells(spec_dir):
    for rel, path, k, v in _expr_sites(spec_dir):
        if k.value in ("rise", "fall"):
            for new in ("1/0", "0/0", "-1", "-0.5 * 2", "1e39"):
                yield Mutation("dwell", f"{path}={new}", _set_value(rel, v, new), must_refuse=True)
        if k.value == "check":
            yield Mutation("rule-divides-by-zero", path, _set_value(rel, v, "LNDMC_TRIG_TIME / 0 > 0"),
                           must_refuse=True)
            yield Mutation("ok-in-rule", path, _set_value(rel, v, "ok(LNDMC_TRIG_TIME)"), must_refuse=True)
            yield Mutation("prev-in-rule", path, _set_value(rel, v, "prev(LNDMC_TRIG_TIME)"), must_refuse=True)
        if k.value in ("expr", "set"):
            yield Mutation("divides-by-zero", path, _set_value(rel, v, "1 / 0 > 0"), must_refuse=True)


def nesting(spec_dir):
    n = 5000
    deep = {
        "parens": "(" * n + "1" + ")" * n + " > 0",
        "not": "not " * n + "true",
        "minus": "-" * n + "1 > 0",
        "calls": "abs(" * n + "1" + ")" * n + " > 0",
    }
    for name, e in deep.items():
        yield Mutation("deep-expr", name, _edit("vehicles/mc.yaml", lambda t, e=e: t.replace(
            "expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX", f'expr: "{e}"')), must_refuse=True)
    lets = "".join(f"  - let: deep_{i}\n    expr: deep_{i - 1} + deep_{i - 1}\n" for i in range(1, 60))
    yield Mutation("shared-lets", "doubling", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "elements:\n", "elements:\n  - let: deep_0\n    expr: 1\n" + lets + "  - condition: deep_use\n"
        "    expr: deep_59 > 0\n", 1)))
    chain = "".join(f"  - let: chain_{i}\n    expr: chain_{i - 1} + 1\n" for i in range(1, 3000))
    yield Mutation("shared-lets", "long-chain", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "elements:\n", "elements:\n  - let: chain_0\n    expr: 1\n" + chain + "  - condition: chain_use\n"
        "    expr: chain_2999 > 0\n", 1)))
    yield Mutation("deep-yaml", "lists", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "description: Multicopter (and a VTOL in hover)", "description: " + "[" * n + "]" * n)), must_refuse=True)
    yield Mutation("deep-yaml", "maps", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "description: Multicopter (and a VTOL in hover)", "description: " + "{a: " * n + "1" + "}" * n)),
        must_refuse=True)


def extends(spec_dir):
    yield Mutation("extends", "self", _edit("vehicles/mc.yaml", lambda t: t.replace("extends: common", "extends: mc")),
                   must_refuse=True)
    yield Mutation("extends", "two-cycle", _both(
        _edit("vehicles/mc.yaml", lambda t: t.replace("extends: common", "extends: fw")),
        _edit("vehicles/fw.yaml", lambda t: t.replace("extends: common", "extends: mc"))), must_refuse=True)
    yield Mutation("extends", "common-extends-mc", _edit("vehicles/common.yaml", lambda t: t.replace(
        "abstract: true", "abstract: true\nextends: mc")), must_refuse=True)
    for rel in ("vehicles/mc.yaml", "vehicles/fw.yaml"):
        yield Mutation("extends", f"{rel}:list", _edit(rel, lambda t: t.replace("extends: common", "extends: [common]")),
                       must_refuse=True)
        yield Mutation("extends", f"{rel}:vehicle-list", _edit(rel, lambda t: re.sub(
            r"(?m)^vehicle: (\w+)", r"vehicle: [\1]", t)), must_refuse=True)


def _both(*fns):
    def apply(spec_dir):
        for f in fns:
            f(spec_dir)
    return apply


def encodings(spec_dir):
    def bad_byte(rel):
        def apply(d):
            p = Path(d) / rel
            data = p.read_bytes()
            p.write_bytes(data[:40] + b"\xff\xfe" + data[40:])
        return apply
    for rel in _files(spec_dir):
        yield Mutation("non-utf8", rel, bad_byte(rel), must_refuse=True)
    yield Mutation("non-ascii-name", "param", _edit("params.yaml", lambda t: t.replace(
        "  LNDMC_TRIG_TIME:", "  LNDMC_TRIG_TIMÉ:", 1)), must_refuse=True)
    yield Mutation("non-ascii-name", "element", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "- let: widened", "- let: widenéd").replace("widened ?", "widenéd ?")), must_refuse=True)
    yield Mutation("non-ascii-name", "vehicle", _edit("vehicles/fw.yaml", lambda t: t.replace(
        "vehicle: fw", "vehicle: fwé")), must_refuse=True)
    yield Mutation("non-ascii-name", "signal", _edit("inputs.yaml", lambda t: t.replace(
        "      vx:", "      vß:", 1)), must_refuse=True)
    yield Mutation("non-ascii-name", "fliess", _edit("params.yaml", lambda t: t.replace(
        "parameters:\n", "parameters:\n  FLIEß:\n    {type: float, default: 1, min: 0, max: 2, description: a}\n"
        "  FLIESS:\n    {type: float, default: 1, min: 0, max: 2, description: b}\n", 1)), must_refuse=True)


def files(spec_dir):
    def as_dir(rel):
        def apply(d):
            p = Path(d) / rel
            p.unlink()
            p.mkdir()
        return apply
    def as_fifo(rel):
        def apply(d):
            p = Path(d) / rel
            p.unlink()
            os.mkfifo(p)  # reading it would block: the generator must refuse it unread
        return apply
    for rel in ("landd.yaml", "params.yaml", "inputs.yaml", "frames.yaml", "vehicles/mc.yaml"):
        yield Mutation("file-is-directory", rel, as_dir(rel), must_refuse=True)
        yield Mutation("file-is-fifo", rel, as_fifo(rel), must_refuse=True)
        yield Mutation("file-missing", rel, lambda d, rel=rel: (Path(d) / rel).unlink(), must_refuse=True)
    yield Mutation("file-empty", "mc", _edit("vehicles/mc.yaml", lambda t: ""), must_refuse=True)
    yield Mutation("file-scalar", "mc", _edit("vehicles/mc.yaml", lambda t: "just text\n"), must_refuse=True)


def names(spec_dir):
    long = "v" * 300
    yield Mutation("long-name", "vehicle", _edit("vehicles/fw.yaml", lambda t: t.replace("vehicle: fw", f"vehicle: {long}")),
                   must_refuse=True)
    yield Mutation("long-name", "param-17", _edit("params.yaml", lambda t: t.replace(
        "parameters:\n", "parameters:\n  LNDMC_SEVENTEEN_C:\n    {type: float, default: 1, min: 0, max: 2, description: a}\n",
        1)), must_refuse=True)
    yield Mutation("long-name", "element", _edit("vehicles/mc.yaml", lambda t: t.replace(
        "- let: widened", "- let: " + "w" * 300).replace("widened ?", "w" * 300 + " ?")), must_refuse=True)
    collisions = {
        "enum-case": ("inputs.yaml", "flight: 4}", "flight: 4, FLIGHT: 5}"),
        "rule-case": ("params.yaml", "rules:\n", "rules:\n  - {name: lim, check: LNDMC_TRIG_TIME > 0, reason: a}\n"
                                                 "  - {name: LIM, check: LNDMC_TRIG_TIME > 0, reason: b}\n"),
        "enum-member-space": ("inputs.yaml", "flight: 4}", "flight: 4, in air: 5}"),
        "enum-member-digit": ("inputs.yaml", "flight: 4}", "flight: 4, 2nd: 5}"),
        "param-include-guard": ("params.yaml", "parameters:\n", "parameters:\n  PROTO_H:\n"
                                "    {type: float, default: 1, min: 0, max: 2, description: a}\n"),
        "group-count": ("inputs.yaml", "groups:\n", "groups:\n  vehicle_status_count:\n    timeout: 1\n    signals:\n"
                                                    "      zzz_extra: {type: bool}\n"),
    }
    for name, (rel, old, new) in collisions.items():
        yield Mutation("collision", name, _edit(rel, lambda t, old=old, new=new: t.replace(old, new, 1)), must_refuse=True)


def capacity(spec_dir):
    params = "".join(f"  LNDMC_EXTRA_{i}:\n    {{type: float, default: 1, min: 0, max: 2, description: x}}\n"
                     for i in range(40))
    yield Mutation("capacity", "params", _edit("params.yaml", lambda t: t.replace("parameters:\n", "parameters:\n" + params, 1)),
                   must_refuse=True)
    timers = "".join(f"  - timer: extra_{i}\n    set: armed\n    rise: 1\n" for i in range(20))
    yield Mutation("capacity", "timers", _edit("vehicles/mc.yaml", lambda t: t.replace("elements:\n", "elements:\n" + timers, 1)),
                   must_refuse=True)
    holds = "".join(f"  - hold: extra_{i}\n    value: 1\n    when: armed\n" for i in range(20))
    yield Mutation("capacity", "holds", _edit("vehicles/mc.yaml", lambda t: t.replace("elements:\n", "elements:\n" + holds, 1)),
                   must_refuse=True)
    conds = "".join(f"  - condition: extra_{i}\n    expr: armed\n" for i in range(10000))
    yield Mutation("capacity", "conditions", _edit("vehicles/mc.yaml", lambda t: t.replace("elements:\n", "elements:\n" + conds, 1)),
                   must_refuse=True)


def alias_bombs(spec_dir):
    levels = "".join(f"x{i}: &x{i} [*x{i - 1}, *x{i - 1}, *x{i - 1}, *x{i - 1}, *x{i - 1}, *x{i - 1}]\n"
                     for i in range(1, 12))
    bomb = "x0: &x0 [lol]\n" + levels

    for rel, text, path, v in list(_text_fields(spec_dir))[:1] + [("vehicles/mc.yaml", None, "description", None)]:
        def apply(d, rel=rel, v=v):
            p = Path(d) / rel
            t = p.read_text()
            if v is None:
                t = t.replace("description: Multicopter (and a VTOL in hover)", "description: *x11")
            else:
                t = t[:v.start_mark.index] + "*x11" + t[v.end_mark.index:]
            p.write_text(bomb + t)
        yield Mutation("alias-bomb", path, apply, must_refuse=True)


def yaml_1_1(spec_dir):
    """What YAML 1.1 (PyYAML) reads otherwise than it looks: keys it takes for booleans or
    null, numbers it takes for text (an exponent without a '.'), characters it refuses,
    and a file's byte-order mark or CRLF line ends, which must change nothing."""
    for rel, text, path, k, v in _sites(spec_dir):
        if k.style or not k.value.isidentifier():
            continue
        for new in ("on", "No", "null"):
            yield Mutation("yaml-1.1-key", f"{path}->{new}", _replace_span(rel, k.start_mark.index, k.end_mark.index, new),
                           must_refuse=True)
        if _single_line(v) and v.tag == "tag:yaml.org,2002:float" and not v.style:
            yield Mutation("yaml-1.1-exponent", path, _replace_span(rel, v.start_mark.index, v.end_mark.index, "5e-1"))
        if _single_line(v) and not v.style:
            for ch in ("\x00", "\x07", "\x1b"):
                yield Mutation("yaml-control-character", f"{path}:{ord(ch):02x}",
                               _replace_span(rel, v.end_mark.index, v.end_mark.index, ch), must_refuse=True)

    def bom(rel):
        return lambda d: (Path(d) / rel).write_bytes(b"\xef\xbb\xbf" + (Path(d) / rel).read_bytes())

    def crlf(rel):
        return lambda d: (Path(d) / rel).write_bytes((Path(d) / rel).read_bytes().replace(b"\n", b"\r\n"))
    for rel in _files(spec_dir):
        yield Mutation("yaml-byte-order-mark", rel, bom(rel), same_output=True)
        yield Mutation("yaml-crlf", rel, crlf(rel), same_output=True)


FAMILIES = (wrong_types, key_typos, text_breakers, numbers, dwells, nesting, extends, encodings, files, names,
            capacity, alias_bombs, yaml_1_1)


def all_mutations(spec_dir):
    out = []
    for fam in FAMILIES:
        out.extend(fam(spec_dir))
    return out


def sample(mutations, per_family, seed=12):
    """Up to per_family of each family (all with per_family=None), reproducibly."""
    by = {}
    for m in mutations:
        by.setdefault(m.family, []).append(m)
    rng = random.Random(seed)
    out = []
    for fam in sorted(by):
        ms = by[fam]
        out.extend(ms if per_family is None or len(ms) <= per_family else rng.sample(ms, per_family))
    return out


if __name__ == "__main__":
    ms = all_mutations(os.path.join(os.path.dirname(__file__), "..", "..", "spec"))
    fams = {}
    for m in ms:
        fams[m.family] = fams.get(m.family, 0) + 1
    print(len(ms), fams)
