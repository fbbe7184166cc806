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
          "not_disarmed", "no_store", "store_failed", "bad_request", "no_key")
DLC = 8
MAX_STD_ID = 0x7FF
# Secured frames (runtime/node/param_secure.h): which frames, and the authentication layout.
SECURE_FRAMES = ("set_request", "set_reply")
SECURE_KEYS = ("key_id", "mac_bits", "freshness_bits", "window", "placement")
PLACEMENTS = ("in_frame", "following")
KEY_ID_BYTES = 1
MIN_MAC_BITS = 24          # SecOC's shortest practical truncation; shorter is forgeable by trial
MAX_FRESHNESS_BITS = 32    # the full counter's width


@dataclass
class Secure:
    key_id: int
    mac_bits: int
    freshness_bits: int
    window: int
    placement: str
    auth_id: object        # the authentication frame's CAN ID (placement: following); None: in_frame


@dataclass
class ParamProtocol:
    request: int
    reply: int
    ops: dict          # name -> code
    status: dict       # name -> code
    rule_base: int
    name_crc: list     # per parameter, CRC-32 of its name
    where: tuple
    secure: dict = None  # "set_request"/"set_reply" -> Secure; None: sets unsecured


def name_crc(name):
    return zlib.crc32(name.encode("ascii")) & 0xFFFFFFFF


def _outputs_need_the_slot(frames, secure, errs):
    """Secured outputs are signed with the key of the parameter protocol's key slot (one key
    per node, runtime/node/param_secure.h): they need it, under the same key ID."""
    req = (secure or {}).get("set_request")
    for f in frames:
        if f.secure is None:
            continue
        if req is None:
            errs.add(f.secure_where, f"frames.{f.name}.secure", "a secured output needs param_protocol.secure: its key "
                     "slot holds the key that signs it (docs/security.md)")
        elif f.secure.key_id != req.key_id:
            errs.add(f.secure_key_at or f.secure_where, f"frames.{f.name}.secure.key_id", f"key ID {f.secure.key_id}, but the node's key slot "
                     f"holds key ID {req.key_id} (param_protocol.secure): one key per node")


def load(doc, params, rules, frames, ck, errs):
    if "param_protocol" not in doc:
        _outputs_need_the_slot(frames, None, errs)
        return None
    pm = doc["param_protocol"]
    path = "param_protocol"
    if not ck.keys(pm, path, ("request", "reply", "ops", "status", "rule_base"), ("secure",)):
        return None
    used = {f.id: f.name for f in frames if not f.extended}
    used.update({f.secure.auth_id: f"{f.name}_auth (frames.{f.name}.secure)" for f in frames
                 if f.secure is not None and f.secure.auth_id is not None})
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
    secure = _secure(pm, path, used, ck, errs) if "secure" in pm else None
    if "secure" not in pm or secure is not None:     # a broken block is reported as such
        _outputs_need_the_slot(frames, secure, errs)
    if len(ids) != 2 or len(codes) != 2 or not isinstance(base, int) or isinstance(base, bool):
        return None
    return ParamProtocol(ids["request"], ids["reply"], codes["ops"], codes["status"], base,
                         [name_crc(p.name) for p in params], pm.where if isinstance(pm, Map) else None, secure)


def _int(m, key, path, lo, hi, errs, step=1, what=""):
    v = m[key]
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi or v % step:
        errs.add(m.value_at[key], f"{path}.{key}", f"expected {what or f'an integer {lo}..{hi}'}, got {v!r}")
        return None
    return v


def secure_layout(m, fpath, ck, errs, used, free, where_free, auth_dlc=DLC):
    """One secured frame's `secure:` mapping (key_id, mac_bits, freshness_bits, window,
    placement, auth_id for `following`): the one check of the layout, shared by the parameter
    protocol's frames and the output frames (generator/frames.py). free: payload bytes the
    frame leaves for in_frame; where_free says why in an error. An auth_id is recorded in used
    (CAN ID -> who) so that no two of anything share it."""
    if not ck.keys(m, fpath, SECURE_KEYS, ("auth_id",)):
        return None
    key_id = _int(m, "key_id", fpath, 0, 255, errs)
    mac = _int(m, "mac_bits", fpath, MIN_MAC_BITS, 8 * (auth_dlc - KEY_ID_BYTES - 1), errs, 8,
               f"a multiple of 8 from {MIN_MAC_BITS} to {8 * (auth_dlc - KEY_ID_BYTES - 1)}")
    fv = _int(m, "freshness_bits", fpath, 8, MAX_FRESHNESS_BITS, errs, 8,
              f"a multiple of 8 from 8 to {MAX_FRESHNESS_BITS}")
    window = None
    if fv is not None:
        window = _int(m, "window", fpath, 1, 2 ** fv - 1, errs,
                      what=f"1..{2 ** fv - 1} (below 2^freshness_bits: the truncated value must say where it is)")
    placement = m["placement"]
    if placement not in PLACEMENTS:
        errs.add(m.value_at["placement"], f"{fpath}.placement", f"expected one of {', '.join(PLACEMENTS)}, "
                 f"got {placement!r}")
        return None
    if None in (key_id, mac, fv, window):
        return None
    need = KEY_ID_BYTES + (fv + mac) // 8
    if placement == "in_frame":
        if need > free:
            errs.add(m.value_at["placement"], f"{fpath}.placement", f"in_frame needs {need} free payload bytes "
                     f"(key ID, {fv}-bit freshness, {mac}-bit MAC) but {where_free}: use placement: following")
            return None
        if "auth_id" in m:
            errs.add(m.key_at["auth_id"], f"{fpath}.auth_id", "placement: in_frame sends no authentication frame: "
                     "remove auth_id")
            return None
        return Secure(key_id, mac, fv, window, placement, None)
    if need > auth_dlc:
        errs.add(m.value_at["mac_bits"], f"{fpath}.mac_bits", f"key ID, {fv}-bit freshness and {mac}-bit MAC "
                 f"take {need} bytes, more than the authentication frame's {auth_dlc}")
        return None
    if "auth_id" not in m:
        errs.add(m.where, f"{fpath}.auth_id", "missing required key (placement: following needs the "
                 "authentication frame's CAN ID)")
        return None
    aid = m["auth_id"]
    if isinstance(aid, bool) or not isinstance(aid, int) or not 0 <= aid <= MAX_STD_ID:
        errs.add(m.value_at["auth_id"], f"{fpath}.auth_id", f"expected a standard CAN ID 0..0x7FF, got {aid!r}")
        return None
    if aid in used:
        errs.add(m.value_at["auth_id"], f"{fpath}.auth_id", f"CAN ID 0x{aid:X} is already used by {used[aid]}")
        return None
    used[aid] = fpath
    return Secure(key_id, mac, fv, window, placement, aid)


def _secure(pm, path, used, ck, errs):
    """param_protocol.secure: per secured frame, its key ID, MAC and freshness lengths, the
    receiver's window and where the authentication data sit. The protocol's frames carry 8
    payload bytes of 8, so only `following` (an authentication frame after the frame) fits."""
    sm, spath = pm["secure"], f"{path}.secure"
    if not ck.keys(sm, spath, (), SECURE_FRAMES):
        return None
    out = {}
    for name in SECURE_FRAMES:
        if name not in sm:
            continue
        sec = secure_layout(sm[name], f"{spath}.{name}", ck, errs, used, 0,
                            f"the frame's payload uses {DLC} of {DLC}")
        if sec is not None:
            out[name] = sec
    given = [n for n in SECURE_FRAMES if n in sm]
    if len(given) == 1:
        errs.add(sm.key_at[given[0]], f"{spath}.{given[0]}", f"secure both set_request and set_reply or neither: "
                 "the node signs the reply of each set it verified, and a reply alone proves nothing")
        return None
    return out or None
