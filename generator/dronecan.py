"""Loads spec/dronecan.yaml: input groups bound to DroneCAN (UAVCAN v0) messages, and
landd's outputs as messages of its own DSDL types (dsdl/landd/).

The DSDL is read with the `dronecan` package's parser (the DroneCAN project's own: its
standard `uavcan` namespace, data type signatures, bit lengths); from it each binding
becomes a list of decode steps (generator/templates/landd_dronecan.c.j2 turns them into C).
The wire rules follow the package's encoder (dronecan/transport.py), which the byte-exact
test (tests/dronecan/test_codec_vs_dronecan.py) holds the C to: fields are packed
back to back, a scalar's bytes least significant first with the bits of each byte most
significant first; a variable array carries its length in ceil(log2(max+1)) bits, except
the tail array (the last field, down through the last fields of nested types) of
elements of 8 bits or more, whose length is what the payload leaves.

The file is optional: a spec without it has no DroneCAN side. Every problem is collected
with file:line:column, key path and what was expected, as model.py does.
"""
import os
import re
import struct
from dataclasses import dataclass, field

from .yamlpos import Map, Seq

FILE = "dronecan.yaml"
SOURCE = "spec/dronecan.yaml"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROJECT_DSDL = os.path.join(ROOT, "dsdl")       # vendor namespaces shipped with landd
VENDOR_IDS = (20000, 21999)     # DroneCAN's vendor range of message data type IDs
MAX_MSG_ID = 0xFFFF             # a message's data type ID is 16 bits in the CAN ID
MAX_NODE_ID = 127
MAX_PRIORITY = 31               # 5 bits; lower is more urgent
DEFAULT_PRIORITY = 16           # the middle of the range, as DroneCAN nodes publish telemetry
DEFAULT_TIMEOUT = 2.0           # s; DroneCAN's transfer-ID timeout
DEFAULT_SESSIONS = 8
MAX_SESSIONS = 255
MAX_PAYLOAD = 0xFFFF            # bytes; the transport's lengths are uint16_t
FRAME_DATA = 7                  # classic CAN: 8 bytes, one of them the tail byte
CRC_BYTES = 2                   # a multi-frame transfer starts with its CRC
MAX_READ_BITS = 64
REDUCTIONS = ("mean", "min", "max")

_TOP_KEYS = (("inputs", "outputs"), ("rx_sessions", "transfer_timeout", "description"))
_IN_KEYS = (("type", "group", "signals"), ("source_node", "type_id", "description"))
_SIG_KEYS = ("field", "const", "reduce", "range", "scale", "offset", "in", "invalid", "available_if")
_OUT_KEYS = (("type", "fields"), ("type_id", "priority", "description"))
_STEP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[([0-9]+)\])?\Z")
_OUT_SOURCE = re.compile(r"(state|node|const)\.(.+)\Z")


@dataclass
class Skip:
    bits: int
    is_skip: bool = True


@dataclass
class Read:
    """One value the decoder takes from the payload: a scalar, or a variable array's
    elements (for its indexed elements and reductions)."""
    var: str
    path: str
    kind: str            # bool | uint | int | float
    bits: int
    array: str = ""      # "" | "prefix" | "tail"
    len_bits: int = 0
    max_size: int = 0
    indexes: list = field(default_factory=list)
    reductions: list = field(default_factory=list)   # (var, op, first, last)
    is_skip: bool = False
    fixed: bool = False  # at a fixed bit offset, before any variable array: checked once


@dataclass
class SignalOut:
    index: int
    name: str
    how: str             # absent | const | value | test | reduce
    var: str = ""
    const: float = 0.0
    scale: float = 1.0
    offset: float = 0.0
    test: list = field(default_factory=list)          # raw values meaning true
    invalid: list = field(default_factory=list)       # raw values meaning "not available"
    avail_var: str = ""
    avail_in: list = field(default_factory=list)
    avail_negate: bool = False
    present: str = ""    # C expression: the value is in the payload
    field: str = ""      # as the spec names them (docs, tests)
    reduce: tuple = ()   # (op, first, last)
    avail_field: str = ""


@dataclass
class InputBinding:
    name: str
    type_name: str
    type_id: int
    signature: int
    crc_seed: int
    max_bytes: int
    group: object
    source_node: int     # 0: any
    steps: list
    signals: list
    where: tuple
    used_int: set = field(default_factory=set)    # vars whose raw integer the outputs test
    used_val: set = field(default_factory=set)    # vars whose value the outputs take
    fixed_end: int = 0   # bits the fixed-offset reads need: one length check for them all


@dataclass
class OutField:
    name: str
    kind: str
    bits: int
    ctype: str
    saturated: bool
    source: str
    void: bool = False
    at: int = 0          # bit offset: every output field's is fixed
    fast: str = ""       # "byte": within one byte; "bytes": whole bytes from a byte boundary; "": landd_dc_put


@dataclass
class OutputBinding:
    name: str
    type_name: str
    type_id: int
    signature: int
    crc_seed: int
    max_bytes: int
    priority: int
    fields: list
    where: tuple


@dataclass
class DroneCAN:
    inputs: list
    outputs: list
    rx_types: list       # distinct (type_id, crc_seed, max_bytes, name) the node receives
    rx_sessions: int
    timeout_us: int
    rx_payload_max: int
    tx_payload_max: int
    tx_frames_max: int


def crc16(data, crc=0xFFFF):
    """CRC-16-CCITT-FALSE, as DroneCAN's transfer CRC."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def crc_seed(signature):
    """The transfer CRC's start value: the CRC of the signature's 8 bytes, little endian."""
    return crc16(struct.pack("<Q", signature))


def frames_for(n_bytes):
    """Frames a transfer of n_bytes takes on classic CAN."""
    return 1 if n_bytes <= FRAME_DATA else -(-(n_bytes + CRC_BYTES) // FRAME_DATA)


def parse_path(text):
    """'a.b[2].c' -> [('a', None), ('b', 2), ('c', None)], or None."""
    if not isinstance(text, str) or not text:
        return None
    steps = []
    for part in text.split("."):
        m = _STEP.match(part)
        if not m:
            return None
        steps.append((m.group(1), int(m.group(2)) if m.group(2) is not None else None))
    return steps


def c_name(type_name):
    return type_name.replace(".", "_")


# --- the dronecan package's DSDL ------------------------------------------------------
_PARSER = []


def _package_dir():
    """The dronecan package's folder, found without importing it."""
    import importlib.util
    spec = importlib.util.find_spec("dronecan")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("No module named 'dronecan' (pip install dronecan: the DSDL parser "
                                  "spec/dronecan.yaml needs)")
    return list(spec.submodule_search_locations)[0]


def _dsdl():
    """The dronecan package's DSDL parser (dronecan/dsdl/), loaded on its own. Importing the
    package itself parses every bundled DSDL file first (about 2.5 s), and the generator runs
    hundreds of times in the tests; the parser needs of the package only its base exception,
    which a stand-in gives while the parser's modules load (sys.modules is restored after, so a
    later `import dronecan` gets the real package)."""
    if _PARSER:
        return _PARSER[0]
    import importlib
    import importlib.util
    import sys
    import types
    folder = os.path.join(_package_dir(), "dsdl")
    name = "_landd_dronecan_dsdl"
    saved = sys.modules.get("dronecan")
    stand_in = types.ModuleType("dronecan")
    stand_in.UAVCANException = type("UAVCANException", (Exception,), {})
    sys.modules["dronecan"] = stand_in
    try:
        spec = importlib.util.spec_from_file_location(name, os.path.join(folder, "__init__.py"),
                                                      submodule_search_locations=[folder])
        pkg = importlib.util.module_from_spec(spec)
        sys.modules[name] = pkg
        spec.loader.exec_module(pkg)
        _PARSER.append(importlib.import_module(name + ".parser"))
    finally:
        if saved is None:
            del sys.modules["dronecan"]
        else:
            sys.modules["dronecan"] = saved
    return _PARSER[0]


def dsdl_roots():
    standard = os.path.join(_package_dir(), "dsdl_specs")
    roots = [os.path.join(standard, "uavcan")]
    if os.path.isdir(PROJECT_DSDL):
        roots += [os.path.join(PROJECT_DSDL, d) for d in sorted(os.listdir(PROJECT_DSDL))
                  if os.path.isdir(os.path.join(PROJECT_DSDL, d))]
    return roots


def find_type(full_name, roots, cache):
    """The parsed CompoundType of full_name, or a str saying why not."""
    if full_name in cache:
        return cache[full_name]
    P = _dsdl()
    result = f"unknown DroneCAN type {full_name!r}"
    parts = full_name.split(".") if isinstance(full_name, str) else []
    if len(parts) >= 2 and all(_STEP.match(p) and "[" not in p for p in parts):
        for root in roots:
            if os.path.basename(root) != parts[0]:
                continue
            folder = os.path.join(root, *parts[1:-1])
            if not os.path.isdir(folder):
                continue
            for f in sorted(os.listdir(folder)):
                if f == f"{parts[-1]}.uavcan" or re.fullmatch(rf"[0-9]+\.{re.escape(parts[-1])}\.uavcan", f):
                    try:
                        result = P.Parser(roots).parse(os.path.join(folder, f))
                    except Exception as e:      # the package's DsdlException: its message is the point
                        result = f"DSDL of {full_name} does not parse: {e}"
                    break
    cache[full_name] = result
    return result


def bundled_ids(cache):
    """{message data type ID: full name} of every type the dronecan package carries (the
    standard and its vendors' namespaces): what a node on a DroneCAN bus may already use."""
    if "<ids>" not in cache:
        base = os.path.join(_package_dir(), "dsdl_specs")
        ids = {}
        for root, _dirs, files in os.walk(base):
            for f in files:
                m = re.fullmatch(r"([0-9]+)\.([A-Za-z0-9_]+)\.uavcan", f)
                if m:
                    ns = os.path.relpath(root, base).replace(os.sep, ".")
                    ids.setdefault(int(m.group(1)), f"{ns}.{m.group(2)}")
        cache["<ids>"] = ids
    return cache["<ids>"]


def _kind(t):
    P = _dsdl()
    return {P.PrimitiveType.KIND_BOOLEAN: "bool", P.PrimitiveType.KIND_UNSIGNED_INT: "uint",
            P.PrimitiveType.KIND_SIGNED_INT: "int", P.PrimitiveType.KIND_FLOAT: "float"}[t.kind]


def _category(t):
    P = _dsdl()
    return {P.Type.CATEGORY_PRIMITIVE: "primitive", P.Type.CATEGORY_ARRAY: "array",
            P.Type.CATEGORY_COMPOUND: "compound", P.Type.CATEGORY_VOID: "void"}[t.category]


def _fixed(t):
    return t.get_min_bitlen() == t.get_max_bitlen()


def locate(ctype, path):
    """Walks path through ctype: (the leaf's DSDL type, its array step or None), or a str
    saying where the path fails."""
    t, done = ctype, []
    for i, (name, index) in enumerate(path):
        if _category(t) != "compound":
            return f"{'.'.join(done)} is not a compound type, it has no field {name!r}"
        if t.union:
            return f"{t.full_name} is a union: fields inside unions cannot be bound"
        names = [f.name for f in t.fields if f.name]
        if name not in names:
            return f"{t.full_name} has no field {name!r} (fields: {', '.join(names)})"
        t = next(f.type for f in t.fields if f.name == name)
        done.append(name)
        if index is not None:
            if _category(t) != "array":
                return f"{'.'.join(done)} is not an array"
            if index >= t.max_size:
                return f"{'.'.join(done)} holds at most {t.max_size} elements, index {index} is beyond"
            if t.mode != _dsdl().ArrayType.MODE_STATIC and i != len(path) - 1:
                return f"{'.'.join(done)} is a variable-length array: fields inside its elements cannot be bound"
            if t.mode == _dsdl().ArrayType.MODE_STATIC:
                t = t.value_type
            done[-1] += f"[{index}]"
    return t


def plan(ctype, wanted):
    """Decode steps for the message type ctype that reach every wanted path.

    wanted: {path text: "scalar" | ("element", index) | ("reduce", op, first, last)}; returns
    (steps, {path text: (var, element index or None)}) or a str saying why not. A step is
    ("skip", bits) or a Read. Steps after the last wanted value are left out."""
    steps, found = [], {}
    counter = [0]

    def new_var():
        counter[0] += 1
        return f"v{counter[0]}"

    def walk(t, prefix, tao):
        fields = [f for f in t.fields]
        for i, f in enumerate(fields):
            last = i == len(fields) - 1
            name = f"{prefix}{f.name}" if f.name else None
            ft, cat = f.type, _category(f.type)
            if cat == "void":
                steps.append(("skip", ft.bitlen))
            elif cat == "primitive":
                if name in wanted:
                    var = new_var()
                    steps.append(Read(var, name, _kind(ft), ft.bitlen))
                    found[name] = (var, None)
                else:
                    steps.append(("skip", ft.bitlen))
            elif cat == "compound":
                inner = [p for p in wanted if p.startswith(name + ".")]
                if ft.union:
                    if inner:
                        return f"{ft.full_name} is a union: fields inside unions cannot be bound"
                    if not _fixed(ft):
                        return f"cannot step over {name}: a union of variable size"
                    steps.append(("skip", ft.get_max_bitlen()))
                else:
                    err = walk(ft, name + ".", tao and last)
                    if err:
                        return err
            else:  # array
                err = array(ft, name, tao and last)
                if err:
                    return err
        return None

    def array(t, name, tao):
        P = _dsdl()
        vt, vcat = t.value_type, _category(t.value_type)
        if t.mode == P.ArrayType.MODE_STATIC:
            for k in range(t.max_size):
                elem = f"{name}[{k}]"
                if vcat == "primitive":
                    if elem in wanted:
                        var = new_var()
                        steps.append(Read(var, elem, _kind(vt), vt.bitlen))
                        found[elem] = (var, None)
                    else:
                        steps.append(("skip", vt.bitlen))
                elif vcat == "compound" and not vt.union:
                    err = walk(vt, elem + ".", tao and k == t.max_size - 1)
                    if err:
                        return err
                elif not _fixed(vt):
                    return f"cannot step over {name}: elements of variable size"
                else:
                    steps.append(("skip", vt.get_max_bitlen()))
            return None
        tail = tao and vt.get_min_bitlen() >= 8
        width = (t.max_size).bit_length()        # ceil(log2(max + 1))
        uses = {p: w for p, w in wanted.items() if p == name or p.startswith((name + "[", name + "#"))}
        if any(p.startswith(name + "[") and "." in p[len(name):] for p in wanted):
            return f"{name} is a variable-length array: fields inside its elements cannot be bound"
        if not uses:
            if tail:
                return None                       # nothing follows a tail array
            if vcat == "primitive" or _fixed(vt):
                steps.append(Read(new_var(), name, "skip", vt.get_max_bitlen(), "prefix", width, t.max_size))
                return None
            return ("after", name)
        if vcat != "primitive":
            return f"{name} is a variable-length array of {vt.full_name}: bind a primitive field"
        r = Read(new_var(), name, _kind(vt), vt.bitlen, "tail" if tail else "prefix", width, t.max_size)
        for p, w in uses.items():
            if w == "scalar":
                continue
            if w[0] == "element":
                var = new_var()
                r.indexes.append((var, w[1]))
                found[p] = (var, w[1])
            else:
                var = new_var()
                r.reductions.append((var, w[1], w[2], w[3]))
                found[p] = (var, None)
        steps.append(r)
        return None

    err = walk(ctype, "", True)
    if isinstance(err, tuple):        # a variable array of variable-size elements precedes what is wanted
        if any(p not in found for p in wanted):
            return f"cannot locate {', '.join(p for p in wanted if p not in found)}: it follows {err[1]}, " \
                   f"a variable-length array of variable-size elements"
        err = None
    if err:
        return err
    missing = [p for p in wanted if p not in found]
    if missing:
        return f"cannot locate {', '.join(missing)}"
    while steps and (isinstance(steps[-1], tuple) or steps[-1].kind == "skip"):
        steps.pop()
    return steps


def _fixed_prefix(steps):
    """Marks the scalar reads before the first variable array (their offsets are known
    here) and returns the bit where the last of them ends: a payload that long holds them
    all, since each ends after the one before, so one check stands for each read's."""
    at, end = 0, 0
    for s in steps:
        if isinstance(s, Skip):
            at += s.bits
        elif not s.array:
            s.fixed = True
            at += s.bits
            end = at
        else:
            break
    return end


def _place(fields):
    """Each output field's bit offset, and how the encoder stores it: "byte" when it lies
    within one byte, "bytes" when it is whole bytes from a byte boundary (a direct store
    each), "" for landd_dc_put's bit loop."""
    at = 0
    for f in fields:
        f.at = at
        if not f.void:
            f.fast = "byte" if at % 8 + f.bits <= 8 else ("bytes" if at % 8 == 0 and f.bits % 8 == 0 else "")
        at += f.bits


def _merge_skips(steps):
    """Adjacent fixed skips as one Skip."""
    out = []
    for s in steps:
        if isinstance(s, tuple) and out and isinstance(out[-1], Skip):
            out[-1].bits += s[1]
        else:
            out.append(Skip(s[1]) if isinstance(s, tuple) else s)
    return out


# --- spec/dronecan.yaml -----------------------------------------------------------------
class _Loader:
    def __init__(self, doc, groups, states, conditions, node_fields, ck, errs):
        self.doc, self.groups, self.states, self.conditions = doc, groups, states, conditions
        self.node_fields, self.ck, self.errs = node_fields, ck, errs
        self.roots = dsdl_roots()
        self.cache = {}

    def err(self, where, key, msg):
        self.errs.add(where, key, msg)

    def type_of(self, m, path):
        t = find_type(m["type"], self.roots, self.cache) if isinstance(m["type"], str) else "expected a type name"
        if isinstance(t, str):
            self.err(m.value_at["type"], f"{path}.type", t)
            return None
        if t.kind != t.KIND_MESSAGE:
            self.err(m.value_at["type"], f"{path}.type", f"{t.full_name} is a service, not a message")
            return None
        return t

    def integer(self, m, key, path, lo, hi, default):
        if key not in m:
            return default
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            self.err(m.value_at[key], f"{path}.{key}", f"expected an integer {lo}..{hi}, got {v!r}")
            return default
        return v

    def type_id(self, m, t, path, lo, hi):
        tid = self.integer(m, "type_id", path, lo, hi, t.default_dtid)
        if tid is None:
            self.err(m.value_at["type"], f"{path}.type", f"{t.full_name} has no default data type ID: give type_id")
        return tid

    def raw_values(self, m, key, path, t, ft):
        """A list of raw integers (or the type's constant names) for `in`/`invalid`."""
        v = m[key]
        items = v if isinstance(v, list) else [v]
        consts = {c.name: c.value for c in getattr(t, "constants", [])}
        out = []
        for i, item in enumerate(items):
            at = v.item_at[i] if isinstance(v, Seq) else m.value_at[key]
            if isinstance(item, str) and item in consts:
                item = consts[item]
            if isinstance(item, bool) or not isinstance(item, int):
                self.err(at, f"{path}.{key}", f"expected integers or constants of {t.full_name} "
                         f"({', '.join(consts) or 'none'}), got {item!r}")
                return None
            lo, hi = ft.value_range if hasattr(ft, "value_range") else (0, 1)
            if not lo <= item <= hi:
                self.err(at, f"{path}.{key}", f"{item} is outside the field's range {lo}..{hi}")
                return None
            out.append(int(item))
        return out

    def field_ref(self, m, key, path, t):
        """(path text, leaf DSDL type, index or None) of m[key], or None."""
        text = m[key]
        steps = parse_path(text)
        if steps is None:
            self.err(m.value_at[key], f"{path}.{key}", f"expected a field path such as a.b[2], got {text!r}")
            return None
        leaf = locate(t, steps)
        if isinstance(leaf, str):
            self.err(m.value_at[key], f"{path}.{key}", leaf)
            return None
        return text, leaf, steps[-1][1]

    def signal(self, b, sig, m, path, t, wanted):
        at = b.value_at[sig.name]
        if not isinstance(m, Map):
            self.err(at, path, f"expected a mapping with field or const, got {m!r}")
            return None
        bad = [k for k in m if k not in _SIG_KEYS]
        for k in bad:
            from .model import unknown_key_message
            self.err(m.key_at[k], f"{path}.{k}", unknown_key_message(k, list(_SIG_KEYS)))
        if bad:
            return None
        out = SignalOut(sig.index_in_group, sig.name, "absent")
        if "const" in m:
            if "field" in m:
                self.err(m.key_at["const"], f"{path}.const", "give field or const, not both")
                return None
            c = self.ck.number(m, "const", path)
            if c is None:
                return None
            if not sig.min_ok(c):
                self.err(m.value_at["const"], f"{path}.const", f"{c:g} is outside the signal's range")
                return None
            out.how, out.const = "const", c
            return out
        if "field" not in m:
            self.err(m.where, f"{path}.field", "missing required key (or const)")
            return None
        ref = self.field_ref(m, "field", path, t)
        if ref is None:
            return None
        text, leaf, index = ref
        out.field = text
        cat = _category(leaf)
        # locate() stops at a variable-length array for an indexed element of it (whether the
        # element is there depends on the length): the element is the field, not the array
        element_of_variable = cat == "array" and index is not None and leaf.mode != _dsdl().ArrayType.MODE_STATIC
        is_array = cat == "array" and not element_of_variable
        fpath = text
        if cat == "compound":
            self.err(m.value_at["field"], f"{path}.field", f"{text} is a {leaf.full_name}, not a number: bind one of its fields")
            return None
        if is_array and "reduce" not in m:
            self.err(m.value_at["field"], f"{path}.field",
                     f"{text} is an array ({leaf}): give an element ({text}[0]) or reduce: mean, min or max")
            return None
        if "reduce" in m and not is_array:
            self.err(m.value_at["reduce"], f"{path}.reduce", f"{text} is not an array: nothing to reduce")
            return None
        if "range" in m and "reduce" not in m:
            self.err(m.key_at["range"], f"{path}.range", "range applies to reduce only")
            return None
        elem = leaf.value_type if cat == "array" else leaf
        if _category(elem) != "primitive":
            self.err(m.value_at["field"], f"{path}.field", f"{text}'s elements are {elem}, not numbers")
            return None
        kind = _kind(elem)
        if elem.bitlen > MAX_READ_BITS:
            self.err(m.value_at["field"], f"{path}.field", f"{text} has {elem.bitlen} bits, more than {MAX_READ_BITS}")
            return None
        if kind == "float" and elem.bitlen > 32:
            # the node computes in float (the Cortex-M4's FPU has no double): a float64 field
            # would need a double conversion or a rounding of its own
            self.err(m.value_at["field"], f"{path}.field", f"{text} is {elem}: the node reads float16 and float32 fields only")
            return None
        # which kind of signal each field kind can become
        if sig.type == "bool":
            if "in" not in m and kind != "bool":
                self.err(m.value_at["field"], f"{path}.field",
                         f"{text} is {elem}, the signal is bool: bind a bool field or say which values are true (in: [...])")
                return None
            if "in" in m and kind not in ("uint", "int"):
                self.err(m.key_at["in"], f"{path}.in", f"in: compares integers, {text} is {elem}")
                return None
        elif "in" in m:
            self.err(m.key_at["in"], f"{path}.in", f"in: makes a bool signal, {sig.name} is {sig.type}")
            return None
        elif kind == "bool":
            self.err(m.value_at["field"], f"{path}.field", f"{text} is bool, the signal is {sig.type}: bind it to a bool signal")
            return None
        elif sig.type == "enum" and kind == "float":
            self.err(m.value_at["field"], f"{path}.field", f"{text} is {elem}, an enum signal needs an integer field")
            return None
        if sig.type != "float" and ("scale" in m or "offset" in m or "reduce" in m):
            k = next(k for k in ("scale", "offset", "reduce") if k in m)
            self.err(m.key_at[k], f"{path}.{k}", f"{k} applies to float signals, {sig.name} is {sig.type}")
            return None
        if "invalid" in m and kind not in ("uint", "int"):
            self.err(m.key_at["invalid"], f"{path}.invalid", f"invalid: lists integer raw values, {text} is {elem}")
            return None
        out.scale = self.ck.number(m, "scale", path, 1.0)
        out.offset = self.ck.number(m, "offset", path, 0.0)
        if out.scale == 0.0:
            self.err(m.value_at["scale"], f"{path}.scale", "expected a non-zero scale")
            return None
        if "in" in m:
            out.test = self.raw_values(m, "in", path, t, elem)
            if out.test is None:
                return None
            out.how = "test"
        else:
            out.how = "value"
        if "invalid" in m:
            out.invalid = self.raw_values(m, "invalid", path, t, elem)
            if out.invalid is None:
                return None
        if "reduce" in m:
            op = m["reduce"]
            if op not in REDUCTIONS:
                self.err(m.value_at["reduce"], f"{path}.reduce", f"expected one of {', '.join(REDUCTIONS)}, got {op!r}")
                return None
            first, last = 0, leaf.max_size - 1
            if "range" in m:
                r = m["range"]
                if not (isinstance(r, list) and len(r) == 2 and all(isinstance(x, int) and not isinstance(x, bool) for x in r)
                        and 0 <= r[0] <= r[1] < leaf.max_size):
                    self.err(m.value_at["range"], f"{path}.range",
                             f"expected [first, last] element indexes within 0..{leaf.max_size - 1}, got {r!r}")
                    return None
                first, last = r
            out.how = "reduce"
            out.reduce = (op, first, last)
            key = f"{text}#{op}:{first}:{last}"
            wanted[key] = ("reduce", op, first, last)
            fpath = key
        elif index is not None and "[" in text and _is_variable_leaf(t, text):
            wanted[text] = ("element", index)
        else:
            wanted[text] = "scalar"
        out.var = fpath
        if "available_if" in m:
            a = m["available_if"]
            apath = f"{path}.available_if"
            if not isinstance(a, Map) or "field" not in a or len([k for k in a if k in ("in", "not_in")]) != 1 \
                    or any(k not in ("field", "in", "not_in") for k in a):
                self.err(m.value_at["available_if"], apath, "expected {field: PATH, in: [VALUES]} or {field: PATH, not_in: [VALUES]}")
                return None
            aref = self.field_ref(a, "field", apath, t)
            if aref is None:
                return None
            atext, aleaf, _ = aref
            if _category(aleaf) != "primitive" or _kind(aleaf) not in ("uint", "int", "bool"):
                self.err(a.value_at["field"], f"{apath}.field", f"{atext} is {aleaf}: available_if tests an integer field")
                return None
            key = "in" if "in" in a else "not_in"
            vals = self.raw_values(a, key, apath, t, aleaf)
            if vals is None:
                return None
            wanted.setdefault(atext, "scalar")
            out.avail_var, out.avail_in, out.avail_negate = atext, vals, key == "not_in"
            out.avail_field = atext
        return out

    def input(self, name, b, path):
        if not self.ck.keys(b, path, *_IN_KEYS):
            return None
        t = self.type_of(b, path)
        group = next((g for g in self.groups if g.name == b["group"]), None) if isinstance(b["group"], str) else None
        if group is None:
            self.err(b.value_at["group"], f"{path}.group",
                     f"unknown input group {b['group']!r} (spec/inputs.yaml: {', '.join(g.name for g in self.groups)})")
            return None
        src = self.integer(b, "source_node", path, 1, MAX_NODE_ID, 0)
        if t is None:
            return None
        tid = self.type_id(b, t, path, 0, MAX_MSG_ID)
        sigs = b["signals"]
        if not isinstance(sigs, Map):
            self.err(b.value_at["signals"], f"{path}.signals", "expected a mapping signal: binding")
            return None
        by_name = {s.name: s for s in group.signals}
        outs, wanted, ok = {}, {}, True
        for sname, sm in sigs.items():
            spath = f"{path}.signals.{sname}"
            if sname not in by_name:
                self.err(sigs.key_at[sname], spath, f"group {group.name} has no signal {sname!r} "
                         f"(signals: {', '.join(by_name)})")
                ok = False
                continue
            sig = _SignalView(by_name[sname], group)
            o = self.signal(sigs, sig, sm, spath, t, wanted)
            if o is None:
                ok = False
            else:
                outs[sname] = o
        if not ok:
            return None
        steps = plan(t, wanted) if wanted else []
        if isinstance(steps, str):
            self.err(b.value_at["type"], f"{path}.type", steps)
            return None
        found = {}
        for s in steps:
            if isinstance(s, Read):
                found[s.path] = (s.var, "")
                for var, idx in s.indexes:
                    found[f"{s.path}[{idx}]"] = (var, f"{s.var}_n > {idx}u")
                for var, op, first, last in s.reductions:
                    found[f"{s.path}#{op}:{first}:{last}"] = (var, f"{var}_n > 0u")
        signals = []
        for i, s in enumerate(group.signals):
            o = outs.get(s.name) or SignalOut(i, s.name, "absent")
            o.index = i
            if o.how in ("value", "test", "reduce"):
                o.var, o.present = found[o.var]
            if o.avail_var:
                o.avail_var = found[o.avail_var][0]
            signals.append(o)
        used_int = {o.var for o in signals if o.how == "test" or o.invalid} | \
                   {o.avail_var for o in signals if o.avail_var}
        used_val = {o.var for o in signals if o.how in ("value", "reduce")}
        max_bytes = -(-t.get_max_bitlen() // 8)
        steps = _merge_skips(steps)
        return InputBinding(name, t.full_name, tid, t.get_data_type_signature(),
                            crc_seed(t.get_data_type_signature()), max_bytes, group, src,
                            steps, signals, b.where, used_int, used_val, _fixed_prefix(steps))

    def output(self, name, b, path):
        if not self.ck.keys(b, path, *_OUT_KEYS):
            return None
        t = self.type_of(b, path)
        if t is None:
            return None
        tid = self.type_id(b, t, path, VENDOR_IDS[0], VENDOR_IDS[1])
        if tid is not None and not VENDOR_IDS[0] <= tid <= VENDOR_IDS[1]:
            self.err(b.value_at["type"], f"{path}.type", f"{t.full_name}'s data type ID {tid} is outside the vendor "
                     f"range {VENDOR_IDS[0]}..{VENDOR_IDS[1]}: give type_id")
            tid = None
        clash = bundled_ids(self.cache).get(tid) if tid is not None else None
        if clash is not None:
            key = "type_id" if "type_id" in b else "type"
            self.err(b.value_at[key], f"{path}.{key}", f"data type ID {tid} is {clash}'s (the dronecan package's DSDL): "
                     f"choose a free one in {VENDOR_IDS[0]}..{VENDOR_IDS[1]}")
            tid = None
        prio = self.integer(b, "priority", path, 0, MAX_PRIORITY, DEFAULT_PRIORITY)
        fm = b["fields"]
        if not isinstance(fm, Map):
            self.err(b.value_at["fields"], f"{path}.fields", "expected a mapping DSDL field: source")
            return None
        fields, ok = [], True
        names = [f.name for f in t.fields if f.name]
        for k in fm:
            if k not in names:
                self.err(fm.key_at[k], f"{path}.fields.{k}", f"{t.full_name} has no field {k!r} (fields: {', '.join(names)})")
                ok = False
        for f in t.fields:
            cat = _category(f.type)
            if cat == "void":
                fields.append(OutField("", "void", f.type.bitlen, "", False, "", True))
                continue
            fpath = f"{path}.fields.{f.name}"
            if cat != "primitive" or (_kind(f.type) == "float" and f.type.bitlen != 32):
                self.err(b.value_at["type"], f"{path}.type",
                         f"{t.full_name}.{f.name} is {f.type}: landd's outputs carry bool, integer and float32 fields")
                ok = False
                continue
            if f.name not in fm:
                self.err(fm.where, fpath, "missing source for this DSDL field")
                ok = False
                continue
            src = self.out_source(fm, f.name, fpath, f.type)
            if src is None:
                ok = False
                continue
            kind = _kind(f.type)
            ctype = _ctype(kind, f.type.bitlen)
            fields.append(OutField(f.name, kind, f.type.bitlen, ctype,
                                   f.type.cast_mode == _dsdl().PrimitiveType.CAST_MODE_SATURATED, src))
        if not ok or tid is None:
            return None
        _place(fields)
        return OutputBinding(name, t.full_name, tid, t.get_data_type_signature(),
                             crc_seed(t.get_data_type_signature()), -(-t.get_max_bitlen() // 8), prio, fields, b.where)

    def out_source(self, fm, key, path, ft):
        text = fm[key]
        at = fm.value_at[key]
        kind = _kind(ft)
        m = _OUT_SOURCE.match(text) if isinstance(text, str) else None
        if text == "conditions":
            if kind != "uint" or ft.bitlen < len(self.conditions):
                self.err(at, path, f"conditions needs an unsigned field of at least {len(self.conditions)} bits, got {ft}")
                return None
            return text
        if m is None:
            self.err(at, path, f"expected state.<name>, conditions, node.<field> or const.<N>, got {text!r}")
            return None
        what, arg = m.groups()
        if what == "state":
            if arg not in self.states:
                self.err(at, path, f"unknown state {arg!r} (spec/landd.yaml: {', '.join(self.states)})")
                return None
            if kind != "bool":
                self.err(at, path, f"a state is a bool, the field is {ft}")
                return None
        elif what == "node":
            if arg not in self.node_fields:
                self.err(at, path, f"unknown node field {arg!r} (the node's, as spec/frames.yaml sends them: "
                         f"{', '.join(sorted(self.node_fields))})")
                return None
            need = len(self.groups) if arg in ("lost_groups", "disarm_waits") else 1
            if kind != "uint" or ft.bitlen < need:
                self.err(at, path, f"node.{arg} needs an unsigned field of at least {need} bits, got {ft}")
                return None
        else:
            try:
                v = int(arg, 0)
            except ValueError:
                v = None
            lo, hi = ft.value_range if kind != "bool" else (0, 1)
            if v is None or not lo <= v <= hi:
                self.err(at, path, f"const.{arg}: expected an integer within the field's range {lo}..{hi}")
                return None
        return text


def _is_variable_leaf(t, text):
    """Whether the indexed array at the end of text is a variable-length one."""
    steps = parse_path(text)
    leaf = locate(t, steps[:-1] + [(steps[-1][0], None)])
    return _category(leaf) == "array" and leaf.mode != _dsdl().ArrayType.MODE_STATIC


def _ctype(kind, bits):
    if kind == "bool":
        return "bool"
    if kind == "float":
        return "float"
    width = next(w for w in (8, 16, 32, 64) if bits <= w)
    return f"{'u' if kind == 'uint' else ''}int{width}_t"


class _SignalView:
    def __init__(self, s, group):
        self.name, self.type = s.name, s.type
        self.index_in_group = group.signals.index(s)
        self._s = s

    def min_ok(self, v):
        if self.type == "bool":
            return v in (0.0, 1.0)
        if self.type == "enum":
            return v in [float(x) for x in self._s.values.values()]
        return self._s.min <= v <= self._s.max


def load(spec_dir, groups, states, conditions, node_fields, ck, errs, sources):
    """The DroneCAN bindings of spec_dir/dronecan.yaml, None without the file."""
    from .yamlpos import load as load_yaml, read_text
    from .errors import SpecError
    path = os.path.join(spec_dir, FILE)
    if not os.path.exists(path):
        return None
    display = os.path.join(os.path.basename(os.path.normpath(spec_dir)), FILE)
    try:
        text = read_text(path, display)
        sources.add(display, text)
        doc = load_yaml(path, display, text)
    except SpecError as e:
        errs.errors.append(e)
        return None
    if not isinstance(doc, Map):
        errs.add((display, 1, 1), "<file>", "expected a mapping at the top level")
        return None
    if not ck.keys(doc, "dronecan", *_TOP_KEYS):
        return None
    ld = _Loader(doc, groups, states, conditions, node_fields, ck, errs)
    n = len(errs.errors)
    sessions = ld.integer(doc, "rx_sessions", "rx_sessions", 1, MAX_SESSIONS, DEFAULT_SESSIONS)
    timeout = ck.number(doc, "transfer_timeout", "transfer_timeout", DEFAULT_TIMEOUT)
    if timeout is not None and not 0.0 < timeout <= 60.0:
        errs.add(doc.value_at["transfer_timeout"], "transfer_timeout", f"expected 0 < s <= 60, got {timeout:g}")
    inputs, outputs = [], []
    for key, cls in (("inputs", ld.input), ("outputs", ld.output)):
        m = doc[key]
        if not isinstance(m, Map):
            errs.add(doc.value_at[key], key, "expected a mapping name: binding")
            continue
        for name, b in m.items():
            p = f"{key}.{name}"
            if not (isinstance(name, str) and re.fullmatch(r"[a-z][a-z0-9_]*", name)):
                errs.add(m.key_at[name], p, "binding names are lower-case C names")
                continue
            r = cls(name, b, p)
            if r is not None:
                (inputs if key == "inputs" else outputs).append(r)
    ids = {}
    for o in outputs:
        if o.type_id in ids:
            errs.add(o.where, f"outputs.{o.name}.type_id", f"data type ID {o.type_id} also used by outputs.{ids[o.type_id]}")
        ids[o.type_id] = o.name
    rx = {}
    for i in inputs:
        if i.type_id in ids:
            errs.add(i.where, f"inputs.{i.name}.type_id", f"data type ID {i.type_id} is landd's own outputs.{ids[i.type_id]}")
        prev = rx.get(i.type_id)
        if prev and prev[1] != i.signature:
            errs.add(i.where, f"inputs.{i.name}.type_id", f"data type ID {i.type_id} names another type in inputs.{prev[3]}")
        rx.setdefault(i.type_id, (i.type_id, i.signature, i.crc_seed, i.name, i.max_bytes, i.type_name))
    if len(errs.errors) != n:
        return None
    rx_types = sorted(rx.values())
    rx_max = max([t[4] for t in rx_types] + [1])
    tx_max = max([o.max_bytes for o in outputs] + [1])
    if rx_max > MAX_PAYLOAD or tx_max > MAX_PAYLOAD:
        errs.add(doc.where, "dronecan", f"a bound message exceeds {MAX_PAYLOAD} bytes")
        return None
    return DroneCAN(inputs, outputs, rx_types, sessions, int(round(timeout * 1e6)), rx_max, tx_max,
                    frames_for(tx_max))


def _widths(dc):
    """(raw, int) bits of the codecs' arithmetic: 32 unless a bound field needs 64 (a scalar
    over 32 bits, or an integer of 32 bits tested as a signed value), since the M4 does
    64-bit arithmetic in pairs of registers and libgcc calls."""
    fields = [(s.kind, s.bits) for b in dc.inputs for s in b.steps
              if not isinstance(s, Skip) and s.kind != "skip"]
    fields += [(f.kind, f.bits) for o in dc.outputs for f in o.fields if not f.void]
    raw = 64 if any(bits > 32 for _, bits in fields) else 32
    wide_int = any(kind in ("int", "uint") and bits >= 32 for kind, bits in fields)
    return raw, 64 if (raw == 64 or wide_int) else 32


def template_context(dc):
    raw_bits, int_bits = _widths(dc)
    need_put = any(not f.void and not f.fast for o in dc.outputs for f in o.fields)
    return dict(dc=dc, frames_for=frames_for, c_name=c_name, raw_bits=raw_bits, int_bits=int_bits, need_put=need_put)


# --- the Wireshark dissector (generator/templates/landd_dronecan.lua.j2) ------------------
# Types the dissector shows field by field besides the bound ones: the node's own status.
LUA_EXTRA_TYPES = ("uavcan.protocol.NodeStatus",)


def _value_names(ctype, field_name):
    """A field's DSDL constants by the naming convention (status -> STATUS_*): {value: name}."""
    prefix = field_name.upper() + "_"
    return {int(c.value): c.name for c in ctype.constants
            if c.name.startswith(prefix) and isinstance(c.value, (int, bool))}


def _fixed_fields(ctype, sources=None):
    """The top-level primitive fields of a message with a fixed layout (landd's outputs,
    NodeStatus), each with its bit offset: what the dissector reads; None past a field
    that is not a primitive (nothing after it has a fixed offset)."""
    out, bit = [], 0
    for f in ctype.fields:
        cat = _category(f.type)
        if cat == "void":
            bit += f.type.bitlen
            continue
        if cat != "primitive":
            break
        out.append(dict(name=f.name, bit=bit, bits=f.type.bitlen, kind=_kind(f.type),
                        source=(sources or {}).get(f.name, ""), names=_value_names(ctype, f.name)))
        bit += f.type.bitlen
    return out


def lua_context(dc, groups, conditions):
    """What the dissector template is given: per message data type ID the type's name,
    CRC seed and how to show it. A bound input type: the decode steps of each binding
    (the C decoders' own: skips, scalar reads, variable arrays with their length prefix or
    tail) and its signals; landd's outputs and NodeStatus: their fields at fixed offsets."""
    units = {(g.name, s.name): s.unit or "" for g in groups for s in g.signals}
    masks = {"conditions": list(conditions), "node.lost_groups": [g.name for g in groups],
             "node.disarm_waits": [g.name for g in groups]}
    roots, cache = dsdl_roots(), {}
    types = {}
    for b in dc.inputs:
        t = types.setdefault(b.type_id, dict(name=b.type_name, crc=b.crc_seed, bindings=[], fields=None))
        steps = []
        for s in b.steps:
            if s.is_skip:
                steps.append(dict(skip=s.bits))
            else:
                steps.append(dict(var=s.var, path=s.path, kind=s.kind, bits=s.bits, array=s.array,
                                  len_bits=s.len_bits, max=s.max_size,
                                  indexes=[dict(var=v, idx=i) for v, i in s.indexes],
                                  reductions=[dict(var=v, op=op, first=a, last=z) for v, op, a, z in s.reductions]))
        ctype = find_type(b.type_name, roots, cache)
        signals = []
        for o in b.signals:
            if o.how == "absent":
                continue
            field_name = o.field or ""
            names = {}
            if o.how == "test" and not isinstance(ctype, str):
                names = _value_names(ctype, field_name.split(".")[-1].split("[")[0])
            signals.append(dict(name=o.name, how=o.how, var=o.var, const=o.const, scale=o.scale, offset=o.offset,
                                test=list(o.test), invalid=list(o.invalid), avail_var=o.avail_var,
                                avail_in=list(o.avail_in), avail_negate=o.avail_negate, field=field_name,
                                reduce=o.reduce[0] if o.reduce else "", avail_field=o.avail_field,
                                unit=units.get((b.group.name, o.name), ""), names=names))
        t["bindings"].append(dict(name=b.name, group=b.group.name, source=b.source_node, steps=steps,
                                  signals=signals))
    for o in dc.outputs:
        ctype = find_type(o.type_name, roots, cache)
        fields = _fixed_fields(ctype, {f.name: f.source for f in o.fields if not f.void})
        for f in fields:
            f["flags"] = masks.get(f["source"], [])
        types[o.type_id] = dict(name=o.type_name, crc=o.crc_seed, bindings=[], fields=fields, output=o.name)
    for name in LUA_EXTRA_TYPES:
        ctype = find_type(name, roots, cache)
        if isinstance(ctype, str) or ctype.default_dtid in types:
            continue
        fields = _fixed_fields(ctype)
        for f in fields:
            f["flags"] = []
        types[ctype.default_dtid] = dict(name=name, crc=crc_seed(ctype.get_data_type_signature()), bindings=[],
                                         fields=fields, output=name.split(".")[-1].lower())
    return dict(types=sorted(types.items()))
