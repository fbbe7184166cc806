"""Loads spec/frames.yaml `param_protocol`: the CAN parameter protocol (landparam).

The layout is fixed here (see the comment in spec/frames.yaml); the spec chooses the two
CAN IDs and the codes. Checked: IDs free (no frame uses them, standard 11-bit), every op
and status named exactly once with a distinct code, the rule codes fit a byte, and the
parameters' name CRCs are distinct (get_by_name finds one parameter)."""
import zlib
from dataclasses import dataclass

from .yamlpos import Map

OPS = ("get", "get_by_name", "set")
STATUS = ("ok", "unknown_index", "unknown_name", "name_check", "not_finite", "out_of_range", "not_integer",
          "not_disarmed", "no_store", "store_failed", "bad_request")
DLC = 8
MAX_STD_ID = 0x7FF


@dataclass
class ParamProtocol:
    request: int
    reply: int
    ops: dict          # name -> code
    status: dict       # name -> code
    rule_base: int
    name_crc: list     # per parameter, CRC-32 of its name
    where: tuple


def name_crc(name):
    return zlib.crc32(name.encode("ascii")) & 0xFFFFFFFF


def load(doc, params, rules, frames, ck, errs):
    if "param_protocol" not in doc:
        return None
    pm = doc["param_protocol"]
    path = "param_protocol"
    if not ck.keys(pm, path, ("request", "reply", "ops", "status", "rule_base")):
        return None
    used = {f.id: f.name for f in frames if not f.extended}
    ids = {}
    for key in ("request", "reply"):
        v = pm[key]
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= MAX_STD_ID:
            errs.add(pm.value_at[key], f"{path}.{key}", f"expected a standard CAN ID 0..0x7FF, got {v!r}")
            continue
        if v in used:
            errs.add(pm.value_at[key], f"{path}.{key}", f"CAN ID 0x{v:X} is already used by frame {used[v]}")
            continue
        used[v] = f"param_protocol.{key}"
        ids[key] = v
    codes = {}
    for key, names in (("ops", OPS), ("status", STATUS)):
        m = pm[key]
        if not ck.keys(m, f"{path}.{key}", names):
            continue
        seen = {}
        for n in names:
            c = m[n]
            if isinstance(c, bool) or not isinstance(c, int) or not 0 <= c <= 255:
                errs.add(m.value_at[n], f"{path}.{key}.{n}", f"expected a code 0..255, got {c!r}")
            elif c in seen:
                errs.add(m.value_at[n], f"{path}.{key}.{n}", f"code {c} is also {seen[c]}")
            else:
                seen[c] = n
        if all(isinstance(m[n], int) for n in names):    # only codes are compared with the rule codes
            codes[key] = {n: m[n] for n in names}
    base = pm["rule_base"]
    if isinstance(base, bool) or not isinstance(base, int) or not 0 <= base or base + len(rules) > 256:
        errs.add(pm.value_at["rule_base"], f"{path}.rule_base",
                 f"expected a code with room for {len(rules)} rules below 256, got {base!r}")
    elif "status" in codes and any(base <= c < base + len(rules) for c in codes["status"].values()):
        errs.add(pm.value_at["rule_base"], f"{path}.rule_base", "the rule codes overlap a status code")
    crcs = {}
    for p in params:
        c = name_crc(p.name)
        if c in crcs:
            errs.add(p.where, f"parameters.{p.name}", f"its name's CRC-32 equals {crcs[c]}'s: get_by_name "
                     "cannot tell them apart; rename one")
        crcs[c] = p.name
    if len(ids) != 2 or len(codes) != 2 or not isinstance(base, int) or isinstance(base, bool):
        return None
    return ParamProtocol(ids["request"], ids["reply"], codes["ops"], codes["status"], base,
                         [name_crc(p.name) for p in params], pm.where if isinstance(pm, Map) else None)
