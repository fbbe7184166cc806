"""Loads spec/frames.yaml: how each input group and each output travels on CAN.

Checked against spec/inputs.yaml (an input frame carries exactly one group, whose ranges
its encoding must cover) and spec/landd.yaml (output sources name its states). Like
model.py, every problem is collected with file:line:column, key path and what was expected.
"""
import re
from dataclasses import dataclass, field
from fractions import Fraction
from math import ceil, floor

from . import paramproto
from .yamlpos import Map

# Limits; the C ones mirror runtime/core/landd_codec.h.
MAX_STD_ID = 0x7FF            # 11-bit identifier
MAX_EXT_ID = 0x1FFFFFFF       # 29-bit identifier
CLASSIC_MAX_DLC = 8
FD_LENGTHS = tuple(range(9)) + (12, 16, 20, 24, 32, 48, 64)   # the payload sizes a CAN FD DLC encodes
MAX_BITS = 64                 # LANDD_CODEC_MAX_BITS: a raw field is one uint64_t
MAX_VALUE_BITS = 32           # LANDD_CODEC_MAX_VALUE_BITS: input fields are decoded to float
MAX_FIELDS = 64               # LANDD_CODEC_MAX_FIELDS: one bit each in the bad mask
COUNTER_BITS = 8              # the rolling counter is passed as a uint8_t
NODE_BITS = 32                # node counters are uint32_t
MAX_NODE_COUNTERS = 255       # indexed by a uint8_t
MAX_NAME = 32                 # DBC tools truncate longer names
MAX_PERIOD_MS = 65535         # GenMsgCycleTime range declared in the DBC
MAX_BACKUP_STEP = 10.0        # s
BYTE_ORDERS = ("little_endian", "big_endian")
CODEC_ABI = 3                 # must equal LANDD_CODEC_ABI; gen/landd_frames.h #errors otherwise
DBC_EXTENDED_FLAG = 0x80000000   # DBC marks a 29-bit identifier with bit 31
MAX_DATA_ID = 0xFFFF          # E2E data IDs are 16 bits (both bytes enter the CRC)
E2E_MAX_DELTA = 14            # LANDD_E2E_COUNTER_MODULO - 1: a larger step cannot be told from a repeat
E2E_MIN_DLC = 2               # a CRC byte and a counter byte
E2E_NIBBLES = {"low": 0, "high": 4}
E2E_SIGNALS = ("e2e_counter", "e2e_crc")   # the names the DBC gives the protection's own fields
SECURE_SIGNALS = ("key_id", "freshness", "mac")   # the DBC's names of a secured frame's authentication fields
MAX_SECURE_OUT = 8            # PARAM_SECURE_MAX_OUT: the key slot keeps one reserve per secured output
SOURCES = ("spec/frames.yaml", "spec/inputs.yaml", "spec/landd.yaml")
LOST_GROUPS = "lost_groups"   # the node field the node sets a bit in for each input group not fresh
LOST_PREFIX = "lost_"         # its bits' DBC names: lost_<group>
# Node fields that are a bitmask with one bit per input group: field -> (the DBC name prefix
# of its bits, what a bit set means). disarm_waits: required groups never received, which
# the take-off rule (runtime/node/node.h) waits for.
GROUP_MASKS = {
    LOST_GROUPS: (LOST_PREFIX, "input group {} lost"),
    "disarm_waits": ("waits_", "auto-disarm waits for required input group {}: never received"),
}
NOT_AVAILABLE = "not_available"   # the DBC value name of an input's invalid_raw
# DBC node names: landd, and the flight controller that feeds it and reads its outputs.
DBC_NODE, DBC_PEER = "landd", "flight_controller"

_FRAME_KEYS = {
    "in": (("direction", "id", "dlc", "period", "group", "signals"), ("extended", "fd", "description", "e2e")),
    "out": (("direction", "id", "dlc", "send", "signals"),
            ("period", "extended", "fd", "description", "e2e", "secure")),
}
_SIGNAL_KEYS = {
    "in": (("start", "length"), ("byte_order", "signed", "scale", "offset", "invalid_raw")),
    "out": (("start", "length", "source"), ("byte_order", "values", "unit", "description")),
}
_RISING = re.compile(r"on_rising\(state\.([A-Za-z_][A-Za-z0-9_]*)\)\Z")
_SOURCE = re.compile(r"(state|node|const)\.(.*)\Z")


@dataclass
class Field:
    name: str
    where: tuple
    start: int
    length: int
    order: str                    # little_endian | big_endian
    signed: bool = False
    scale: float = 1.0
    offset: float = 0.0
    invalid_raw: object = None    # int, or None
    signal: object = None         # input: the model.Signal carried
    source: str = ""              # output: source text
    kind: str = ""                # output: state, conditions, counter, node or const
    arg: int = 0                  # output: state bit, node counter index or constant
    values: dict = field(default_factory=dict)   # output: member -> raw
    unit: str = ""
    description: str = ""
    raw_min: int = 0              # raws that decode inside the signal's range (input) / the field (output)
    raw_max: int = 0
    index: int = 0                # row in the frame's C table
    flag_names: list = field(default_factory=list)   # a bitmask: one name per bit, LSB first (DBC: a 1-bit signal each)
    group_mask: str = ""  # a GROUP_MASKS node field: one bit per input group
    optional_groups: list = field(default_factory=list)  # with group_mask: the optional ones
    comment: str = ""             # one line for the DBC and frames.md

    @property
    def wraps(self):
        return self.kind in ("counter", "node")

    @property
    def physical_range(self):
        """[min, max] as the DBC states it: the input signal's range, or the raw range."""
        if self.signal is not None:
            return self.signal.min, self.signal.max
        return float(self.raw_min), float(self.raw_max)


@dataclass
class E2E:
    """End-to-end protection of a frame (runtime/core/landd_e2e.h, AUTOSAR E2E Profile 1 style)."""
    where: tuple
    data_id: int
    crc_byte: int
    counter_byte: int
    counter_shift: int            # 0: low nibble, 4: high nibble
    max_delta: int

    @property
    def counter_start(self):
        return 8 * self.counter_byte + self.counter_shift


@dataclass
class Frame:
    name: str
    index: int
    where: tuple
    direction: str                # in | out
    id: int
    extended: bool
    fd: bool
    dlc: int
    period: object                # seconds, or None
    send: str                     # received | periodic | on_change | on_rising
    trigger: object               # on_rising: state name
    group: object                 # input: model.Group
    fields: list                  # in file order (the layout)
    table: list                   # in C table order: input frames follow the group's signal order
    description: str = ""
    e2e: object = None            # E2E, or None: the frame is not protected
    secure: object = None         # paramproto.Secure, or None: the frame is not authenticated
    secure_where: tuple = None    # where its `secure:` key is
    secure_key_at: tuple = None   # ... and its key_id

    @property
    def wire_dlc(self):
        """The length sent: in_frame authentication data follow the payload in the frame."""
        if self.secure is not None and self.secure.placement == "in_frame":
            return self.dlc + paramproto.KEY_ID_BYTES + (self.secure.freshness_bits + self.secure.mac_bits) // 8
        return self.dlc


@dataclass
class Node:
    step_on: Frame
    backup_step: float
    counters: list                # node.<field> names, in first-use order
    users: dict                   # counter -> ["frame.signal", ...]
    where: tuple


def _is_c_name(s):
    return isinstance(s, str) and s != "" and s.replace("_", "a").isalnum() and s.isascii() and not s[0].isdigit()


def _lower_name(s):
    return _is_c_name(s) and s.lower() == s and len(s) <= MAX_NAME


def _exact(x):
    """The decimal the spec author wrote (0.01 is 1/100, not the nearest binary float)."""
    return Fraction(repr(float(x))) if isinstance(x, float) else Fraction(x)


def bit_positions(start, length, order):
    """Payload bit numbers a field occupies (DBC numbering), least significant first for
    little endian, most significant first for big endian."""
    if order == "little_endian":
        return [start + i for i in range(length)]
    out, pos = [], start
    for _ in range(length):
        out.append(pos)
        pos = pos + 15 if pos % 8 == 0 else pos - 1     # bit 0 of a byte continues at bit 7 of the next
    return out


def field_range(length, signed):
    return (-(1 << (length - 1)), (1 << (length - 1)) - 1) if signed else (0, (1 << length) - 1)


class _Loader:
    def __init__(self, doc, groups, states, conditions, ck, errs):
        self.doc, self.ck, self.errs = doc, ck, errs
        self.groups = {g.name: g for g in groups}
        self.states, self.conditions = states, conditions
        self.counters, self.users = [], {}
        self.carrier = {}   # input group -> the frame that carries it

    # -- small typed readers ------------------------------------------------
    def integer(self, m, key, path, lo=None, hi=None, what=None):
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, int):
            self.errs.add(m.value_at[key], f"{path}.{key}", f"expected an integer, got {v!r}")
            return None
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            self.errs.add(m.value_at[key], f"{path}.{key}", f"expected {what or f'{lo}..{hi}'}, got {v}")
            return None
        return v

    def mapping(self, parent, key, path, what):
        v = parent[key]
        if not isinstance(v, Map) or not v:
            self.errs.add(parent.value_at[key], path, f"expected {what}")
            return None
        return v

    # -- frames ---------------------------------------------------------------
    def load(self):
        doc, ck = self.doc, self.ck
        if not ck.keys(doc, "frames.yaml", ("node", "frames"), ("param_protocol",)):   # generator/paramproto.py
            return [], None
        fm = self.mapping(doc, "frames", "frames", "a mapping of frame names")
        if fm is None:
            return [], None
        frames, ids = [], {}
        for name, f in fm.items():
            frame = self.frame(name, f, fm)
            if frame is None:
                continue
            key = (frame.id, frame.extended)
            if key in ids:
                other = ids[key]
                self.errs.add(f.value_at["id"], f"frames.{name}.id",
                              f"CAN ID 0x{frame.id:X} ({'extended' if frame.extended else 'standard'}) is already "
                              f"used by frame {other.name} (line {other.where[1]})")
                continue
            ids[key] = frame
            frame.index = len(frames)
            frames.append(frame)
        self.macro_clashes(frames, fm)
        self.data_ids(frames, fm)
        self.secures(frames, fm)
        node = self.node(doc, frames, set(fm))
        return frames, node

    def frame(self, name, f, fm):
        path = f"frames.{name}"
        if not _lower_name(name):
            self.errs.add(fm.key_at[name], path, f"frame names are lower-case C names of at most {MAX_NAME} characters")
            return None
        if not isinstance(f, Map):
            self.errs.add(fm.value_at[name], path, "expected a mapping with direction, id, dlc and signals")
            return None
        if "direction" not in f:
            self.errs.add(f.where, f"{path}.direction", "missing required key (in or out)")
            return None
        direction = f["direction"]
        if direction not in _FRAME_KEYS:
            self.errs.add(f.value_at["direction"], f"{path}.direction", f"expected in or out, got {direction!r}")
            return None
        if direction == "in" and "secure" in f:
            self.errs.add(f.key_at["secure"], f"{path}.secure", "input frames are not secured: every sender would "
                          "need the key (docs/security.md, threat model); secure: is for output frames")
            return None
        if not self.ck.keys(f, path, *_FRAME_KEYS[direction]):
            return None
        n_errors = len(self.errs.errors)
        extended = self.ck.boolean(f, "extended", path, False)
        fd = self.ck.boolean(f, "fd", path, False)
        top = MAX_EXT_ID if extended else MAX_STD_ID
        can_id = self.integer(f, "id", path, 0, top,
                              f"an {'29' if extended else '11'}-bit identifier 0..0x{top:X}"
                              + ("" if extended else " (or extended: true)"))
        dlc = self.dlc(f, path, fd)
        period = self.period(f, path)
        if None in (can_id, dlc) or (period is None and "period" in f):
            return None
        desc = self.ck.text(f, "description", path)
        if len(self.errs.errors) != n_errors:
            return None
        frame = Frame(name, -1, fm.key_at[name], direction, can_id, extended, fd, dlc, period, "received",
                      None, None, [], [], desc)
        if direction == "in":
            frame.group = self.groups.get(f["group"]) if isinstance(f["group"], str) else None
            if frame.group is None:
                self.errs.add(f.value_at["group"], f"{path}.group",
                              f"unknown input group {f['group']!r} (spec/inputs.yaml defines: "
                              f"{', '.join(self.groups) or 'none'})")
                return None
            if frame.group.name in self.carrier:
                # the node keeps one table row per group: a second frame's values would overwrite
                # the first's, their ages mixed, each frame's counters half of the group's
                self.errs.add(f.value_at["group"], f"{path}.group",
                              f"input group {frame.group.name} is already carried by frame "
                              f"{self.carrier[frame.group.name]}: one input frame per group")
                return None
            self.carrier[frame.group.name] = name
            if period >= frame.group.timeout:
                self.errs.add(f.value_at["period"], f"{path}.period",
                              f"a period of {period:g} s reaches the group's {frame.group.timeout:g} s timeout: "
                              "the group would be lost between frames")
            frame.description = desc or frame.group.description
            if frame.group.optional:
                frame.description = (f"{frame.description} Optional (spec/inputs.yaml): may be absent; its signals "
                                     "are then lost and auto-disarm does not wait for it.").lstrip()
        elif not self.send(frame, f, path):
            return None
        sm = self.mapping(f, "signals", f"{path}.signals", "a mapping of signal names")
        if sm is None:
            return None
        if len(sm) > MAX_FIELDS:
            self.errs.add(f.value_at["signals"], f"{path}.signals", f"{len(sm)} signals; at most {MAX_FIELDS}")
            return None
        for sname, s in sm.items():
            fl = self.signal(frame, sname, s, sm, f"{path}.signals.{sname}")
            if fl is not None:
                frame.fields.append(fl)
        if direction == "in":
            self.group_complete(frame, f, path)
        if "e2e" in f:
            frame.e2e = self.e2e(frame, f, path)
            if frame.e2e is None:
                return None
        self.overlaps(frame, path)
        if not self.dbc_names(frame, path):
            return None
        for fl in frame.fields:
            fl.comment = self.comment(fl)
        frame.table = (sorted(frame.fields, key=lambda x: x.signal.index) if direction == "in" else list(frame.fields))
        for i, fl in enumerate(frame.table):
            fl.index = i
        return frame

    def e2e(self, frame, f, path):
        """The frame's `e2e:` mapping: data ID, where the CRC byte and the counter nibble sit,
        and how many frames may be lost between two accepted ones."""
        m, epath = f["e2e"], f"{path}.e2e"
        if not isinstance(m, Map):
            self.errs.add(f.value_at["e2e"], epath, "expected a mapping with data_id, crc_byte and counter_byte")
            return None
        if not self.ck.keys(m, epath, ("data_id", "crc_byte", "counter_byte"), ("counter_nibble", "max_delta")):
            return None
        if frame.dlc < E2E_MIN_DLC:
            self.errs.add(f.value_at["dlc"], f"{path}.dlc",
                          f"a protected frame needs at least {E2E_MIN_DLC} bytes (a CRC and a counter), got {frame.dlc}")
            return None
        last = frame.dlc - 1
        data_id = self.integer(m, "data_id", epath, 0, MAX_DATA_ID, f"a 16-bit data ID 0..0x{MAX_DATA_ID:X}")
        crc = self.integer(m, "crc_byte", epath, 0, last, f"a byte index 0..{last} (dlc {frame.dlc})")
        counter = self.integer(m, "counter_byte", epath, 0, last, f"a byte index 0..{last} (dlc {frame.dlc})")
        max_delta = self.integer(m, "max_delta", epath, 1, E2E_MAX_DELTA) if "max_delta" in m else 1
        nibble = m.get("counter_nibble", "low")
        if nibble not in E2E_NIBBLES:
            self.errs.add(m.value_at["counter_nibble"], f"{epath}.counter_nibble", f"expected low or high, got {nibble!r}")
            return None
        if None in (data_id, crc, counter, max_delta):
            return None
        if crc == counter:
            self.errs.add(m.value_at["counter_byte"], f"{epath}.counter_byte",
                          f"the counter needs a byte of its own: byte {crc} is the CRC")
            return None
        for fl in frame.fields:
            if fl.name in E2E_SIGNALS:
                self.errs.add(fl.where, f"{path}.signals.{fl.name}",
                              f"{fl.name} is the name of the protection's own field in the DBC: rename the signal")
                return None
        return E2E(m.where, data_id, crc, counter, E2E_NIBBLES[nibble], max_delta)

    def secures(self, frames, fm):
        """Output frames' `secure:` (landd's outputs authenticated, docs/security.md), checked by
        the parameter protocol's own layout check once every frame's ID is known, so that an
        authentication frame's ID collides with none."""
        used = {fr.id: fr.name for fr in frames if not fr.extended}
        n = 0
        for fr in frames:
            f = fm[fr.name]
            if "secure" not in f:
                continue
            path = f"frames.{fr.name}.secure"
            if fr.fd:
                self.errs.add(f.key_at["secure"], path, "a secured frame must be classic CAN (the MAC covers 8 "
                              "payload bytes): remove fd: true")
                continue
            n += 1
            if n > MAX_SECURE_OUT:
                self.errs.add(f.key_at["secure"], path, f"at most {MAX_SECURE_OUT} secured output frames "
                              "(PARAM_SECURE_MAX_OUT: one freshness reserve each in the key slot)")
                continue
            fr.secure_where = f.key_at["secure"]
            if isinstance(f["secure"], Map) and "key_id" in f["secure"]:
                fr.secure_key_at = f["secure"].value_at["key_id"]
            fr.secure = paramproto.secure_layout(
                f["secure"], path, self.ck, self.errs, used, CLASSIC_MAX_DLC - fr.dlc,
                f"frame {fr.name} uses {fr.dlc} of {CLASSIC_MAX_DLC} payload bytes (dlc)")
            if fr.secure is not None:
                for fl in fr.fields:
                    if fl.name in SECURE_SIGNALS:
                        self.errs.add(fl.where, f"frames.{fr.name}.signals.{fl.name}", f"{fl.name} is the name of "
                                      "the authentication's own field in the DBC: rename the signal")

    def data_ids(self, frames, fm):
        seen = {}
        for fr in frames:
            if fr.e2e is None:
                continue
            other = seen.get(fr.e2e.data_id)
            if other is not None:
                self.errs.add(fm[fr.name]["e2e"].value_at["data_id"], f"frames.{fr.name}.e2e.data_id",
                              f"data ID 0x{fr.e2e.data_id:04X} already protects frame {other.name}: each protected "
                              "frame needs its own, or one could pass for the other")
            else:
                seen[fr.e2e.data_id] = fr

    def dlc(self, f, path, fd):
        if fd:
            dlc = self.integer(f, "dlc", path)
            if dlc is not None and dlc not in FD_LENGTHS:
                self.errs.add(f.value_at["dlc"], f"{path}.dlc",
                              f"expected a CAN FD payload size ({', '.join(map(str, FD_LENGTHS))}), got {dlc}")
                return None
            return dlc
        return self.integer(f, "dlc", path, 0, CLASSIC_MAX_DLC,
                            f"0..{CLASSIC_MAX_DLC} bytes (up to 64 needs fd: true)")

    def period(self, f, path):
        p = self.ck.number(f, "period", path)
        if p is None:
            return None
        if not 0 < p <= MAX_PERIOD_MS / 1000:
            self.errs.add(f.value_at["period"], f"{path}.period", f"expected seconds in (0, {MAX_PERIOD_MS / 1000:g}], got {p:g}")
            return None
        if abs(p * 1000 - round(p * 1000)) > 1e-9:
            self.errs.add(f.value_at["period"], f"{path}.period",
                          f"expected a whole number of milliseconds (DBC GenMsgCycleTime), got {p:g} s")
            return None
        return p

    def send(self, frame, f, path):
        text = f["send"]
        m = _RISING.match(text) if isinstance(text, str) else None
        if text in ("periodic", "on_change"):
            frame.send = text
            if frame.period is None:
                self.errs.add(f.where, f"{path}.period", f"a frame sent {text} needs a period (seconds)")
                return False
            return True
        if m is None:
            self.errs.add(f.value_at["send"], f"{path}.send",
                          f"expected on_change, periodic or on_rising(state.<name>), got {text!r}")
            return False
        if m.group(1) not in self.states:
            self.errs.add(f.value_at["send"], f"{path}.send",
                          f"unknown state {m.group(1)!r} (spec/landd.yaml outputs.states: {', '.join(self.states)})")
            return False
        if frame.period is not None:
            self.errs.add(f.value_at["period"], f"{path}.period",
                          "an on_rising frame is sent only when its state rises: remove the period")
            return False
        frame.send, frame.trigger = "on_rising", m.group(1)
        return True

    # -- signals --------------------------------------------------------------
    def signal(self, frame, sname, s, sm, spath):
        if not _lower_name(sname):
            self.errs.add(sm.key_at[sname], spath, f"signal names are lower-case C names of at most {MAX_NAME} characters")
            return None
        if not isinstance(s, Map):
            self.errs.add(sm.value_at[sname], spath, "expected a mapping such as {start: 0, length: 8}")
            return None
        if not self.ck.keys(s, spath, *_SIGNAL_KEYS[frame.direction]):
            return None
        start = self.integer(s, "start", spath, 0, 8 * max(frame.dlc, 1) - 1,
                             f"a bit number 0..{8 * max(frame.dlc, 1) - 1} (dlc {frame.dlc})")
        top = MAX_VALUE_BITS if frame.direction == "in" else MAX_BITS
        length = self.integer(s, "length", spath, 1, top,
                              f"1..{top} bits" + (" (input signals are decoded into a float)" if top < MAX_BITS else ""))
        order = s.get("byte_order", "little_endian")
        if order not in BYTE_ORDERS:
            self.errs.add(s.value_at["byte_order"], f"{spath}.byte_order",
                          f"expected little_endian or big_endian, got {order!r}")
            return None
        if None in (start, length):
            return None
        fl = Field(sname, sm.key_at[sname], start, length, order)
        bits = bit_positions(start, length, order)
        if max(bits) >= 8 * frame.dlc:
            self.errs.add(sm.key_at[sname], spath,
                          f"bits {_bit_span(bits)} do not fit in the {8 * frame.dlc}-bit payload (dlc {frame.dlc})")
            return None
        fl.bits = bits
        if frame.direction == "in":
            return fl if self.input_signal(frame, fl, s, spath) else None
        return fl if self.output_signal(frame, fl, s, spath) else None

    def input_signal(self, frame, fl, s, spath):
        ck, n_errors = self.ck, len(self.errs.errors)
        sig = next((x for x in frame.group.signals if x.name == fl.name), None)
        if sig is None:
            self.errs.add(fl.where, spath, f"group {frame.group.name} has no signal {fl.name!r} "
                                           f"(it has: {', '.join(x.name for x in frame.group.signals)})")
            return False
        fl.signal, fl.unit, fl.description = sig, sig.unit, sig.description
        fl.signed = ck.boolean(s, "signed", spath, False)
        fl.scale = ck.number(s, "scale", spath, 1.0)
        fl.offset = ck.number(s, "offset", spath, 0.0)
        if "invalid_raw" in s:
            fl.invalid_raw = self.integer(s, "invalid_raw", spath)
            if fl.invalid_raw is None:
                return False
        if len(self.errs.errors) != n_errors:
            return False
        if fl.scale == 0:
            self.errs.add(s.value_at["scale"], f"{spath}.scale", "expected a non-zero scale")
            return False
        if fl.signed and fl.length == 1:
            self.errs.add(s.value_at["signed"], f"{spath}.signed", "a signed field needs at least 2 bits")
            return False
        lo, hi = field_range(fl.length, fl.signed)
        if fl.invalid_raw is not None and not lo <= fl.invalid_raw <= hi:
            self.errs.add(s.value_at["invalid_raw"], f"{spath}.invalid_raw",
                          f"expected a raw value of the field, {lo}..{hi}, got {fl.invalid_raw}")
            return False
        if sig.type == "bool":
            return self.bool_layout(fl, s, spath)
        if sig.type == "enum":
            return self.enum_layout(fl, s, spath, sig)
        return self.covers(fl, s, spath, sig, lo, hi)

    def bool_layout(self, fl, s, spath):
        for key, bad in (("length", fl.length != 1), ("signed", fl.signed), ("scale", fl.scale != 1),
                         ("offset", fl.offset != 0), ("invalid_raw", fl.invalid_raw is not None)):
            if bad:
                self.errs.add(s.value_at[key], f"{spath}.{key}",
                              f"{fl.name} is a bool: a 1-bit unsigned field with scale 1, offset 0 and no invalid_raw")
                return False
        fl.raw_min, fl.raw_max = 0, 1
        return True

    def enum_layout(self, fl, s, spath, sig):
        for key, bad in (("scale", fl.scale != 1), ("offset", fl.offset != 0)):
            if bad:
                self.errs.add(s.value_at[key], f"{spath}.{key}",
                              f"{fl.name} is an enum: its raw value is the member's number (scale 1, offset 0)")
                return False
        top = int(sig.max)
        lo, hi = field_range(fl.length, fl.signed)
        if top > hi:
            self.errs.add(s.value_at["length"], f"{spath}.length",
                          f"enum {fl.name} has values up to {top}; {fl.length} bits hold at most {hi}")
            return False
        if fl.invalid_raw is not None and 0 <= fl.invalid_raw <= top:
            self.errs.add(s.value_at["invalid_raw"], f"{spath}.invalid_raw",
                          f"invalid_raw {fl.invalid_raw} is inside the enum's values 0..{top}")
            return False
        if fl.invalid_raw is not None and NOT_AVAILABLE in (sig.values or {}):
            self.errs.add(s.value_at["invalid_raw"], f"{spath}.invalid_raw",
                          f"enum {fl.name} has a member named {NOT_AVAILABLE}, the DBC's name for invalid_raw: "
                          "rename the member or drop invalid_raw")
            return False
        fl.raw_min, fl.raw_max = 0, top
        return True

    def covers(self, fl, s, spath, sig, lo, hi):
        """The raws that decode inside [min, max] must all be encodable, and not be invalid_raw."""
        scale, offset = _exact(fl.scale), _exact(fl.offset)
        a, b = (_exact(sig.min) - offset) / scale, (_exact(sig.max) - offset) / scale
        if a > b:
            a, b = b, a
        need_lo, need_hi = ceil(a), floor(b)

        def phys(raw):
            return f"{float(raw * scale + offset):g}"

        if need_lo > need_hi or need_lo < lo or need_hi > hi:
            p = sorted((phys(lo), phys(hi)), key=float)
            self.errs.add(fl.where, spath,
                          f"{fl.length} {'signed' if fl.signed else 'unsigned'} bits with scale {fl.scale:g} and offset "
                          f"{fl.offset:g} encode [{p[0]}, {p[1]}]{' ' + sig.unit if sig.unit else ''}; "
                          f"spec/inputs.yaml {sig.name} needs [{sig.min:g}, {sig.max:g}]")
            return False
        if fl.invalid_raw is not None and need_lo <= fl.invalid_raw <= need_hi:
            self.errs.add(s.value_at["invalid_raw"], f"{spath}.invalid_raw",
                          f"invalid_raw {fl.invalid_raw} decodes to {phys(fl.invalid_raw)}, inside {sig.name}'s range "
                          f"[{sig.min:g}, {sig.max:g}]: pick a raw value outside {need_lo}..{need_hi}")
            return False
        fl.raw_min, fl.raw_max = need_lo, need_hi
        return True

    def group_complete(self, frame, f, path):
        laid = {fl.name for fl in frame.fields}
        declared = set(f["signals"])
        for sig in frame.group.signals:
            if sig.name not in declared:
                self.errs.add(f.value_at["signals"], f"{path}.signals.{sig.name}",
                              f"group {frame.group.name} signal {sig.name} is not laid out: every group signal needs a field")
        if len(laid) != len(frame.group.signals):
            frame.fields = []          # incomplete: keep the frame out of later checks

    def output_signal(self, frame, fl, s, spath):
        n_errors = len(self.errs.errors)
        fl.unit = self.ck.text(s, "unit", spath)
        fl.description = self.ck.text(s, "description", spath)
        if len(self.errs.errors) != n_errors:
            return False
        fl.raw_min, fl.raw_max = field_range(fl.length, False)
        if not self.source(frame, fl, s, spath):
            return False
        if "values" in s:
            return self.value_names(fl, s, spath)
        return True

    def source(self, frame, fl, s, spath):
        text = s["source"]
        at, key = s.value_at["source"], f"{spath}.source"
        m = _SOURCE.match(text) if isinstance(text, str) else None
        if text in ("conditions", "counter"):
            fl.kind = text
        elif m is None:
            self.errs.add(at, key, f"expected state.<name>, conditions, counter, node.<field> or const.<N>, got {text!r}")
            return False
        else:
            fl.kind = m.group(1)
        fl.source = text
        if fl.kind == "state":
            if m.group(2) not in self.states:
                self.errs.add(at, key, f"unknown state {m.group(2)!r} (spec/landd.yaml outputs.states: "
                                       f"{', '.join(self.states)})")
                return False
            fl.arg = self.states.index(m.group(2))
        elif fl.kind == "conditions":
            need = len(self.conditions)
            if not need <= fl.length <= NODE_BITS:
                self.errs.add(s.value_at["length"], f"{spath}.length",
                              f"the conditions bitmask needs {need}..{NODE_BITS} bits (one per spec/landd.yaml "
                              f"outputs.conditions entry), got {fl.length}")
                return False
            fl.flag_names = list(self.conditions)
        elif fl.kind == "counter":
            if fl.length > COUNTER_BITS:
                self.errs.add(s.value_at["length"], f"{spath}.length",
                              f"the rolling counter is a uint8_t: at most {COUNTER_BITS} bits, got {fl.length}")
                return False
        elif fl.kind == "node":
            name = m.group(2)
            if not (_is_c_name(name) and name.lower() == name):
                self.errs.add(at, key, f"expected node.<field> with a lower-case C name, got {text!r}")
                return False
            if fl.length > NODE_BITS:
                self.errs.add(s.value_at["length"], f"{spath}.length",
                              f"node counters are uint32_t: at most {NODE_BITS} bits, got {fl.length}")
                return False
            if name in GROUP_MASKS:
                if fl.length < len(self.groups):
                    self.errs.add(s.value_at["length"], f"{spath}.length",
                                  f"the {name} bitmask needs {len(self.groups)}..{NODE_BITS} bits (one per "
                                  f"spec/inputs.yaml group), got {fl.length}")
                    return False
                fl.flag_names = [GROUP_MASKS[name][0] + g for g in self.groups]
                fl.group_mask = name
                fl.optional_groups = [g for g in self.groups if self.groups[g].optional]
            if name not in self.counters:
                if len(self.counters) >= MAX_NODE_COUNTERS:
                    self.errs.add(at, key, f"at most {MAX_NODE_COUNTERS} node counters")
                    return False
                self.counters.append(name)
            self.users.setdefault(name, []).append(f"{frame.name}.{fl.name}")
            fl.arg = self.counters.index(name)
        else:
            n = m.group(2)
            top = min(fl.raw_max, (1 << NODE_BITS) - 1)
            if not re.fullmatch(r"[0-9]+", n) or int(n) > top:
                self.errs.add(at, key, f"expected const.<N> with a whole number N in 0..{top} "
                                       f"({fl.length} bits), got {text!r}")
                return False
            fl.arg = int(n)
        return True

    def value_names(self, fl, s, spath):
        vm = s["values"]
        if not isinstance(vm, Map) or not vm:
            self.errs.add(s.value_at["values"], f"{spath}.values", "expected a mapping of member names to raw values")
            return False
        seen = {}
        for k, v in vm.items():
            if not _is_c_name(k):
                self.errs.add(vm.key_at[k], f"{spath}.values.{k}", "member names are C names")
                return False
            if isinstance(v, bool) or not isinstance(v, int) or not fl.raw_min <= v <= fl.raw_max:
                self.errs.add(vm.value_at[k], f"{spath}.values.{k}",
                              f"expected a raw value {fl.raw_min}..{fl.raw_max}, got {v!r}")
                return False
            if v in seen:
                self.errs.add(vm.value_at[k], f"{spath}.values.{k}", f"value {v} is already {seen[v]}")
                return False
            seen[v] = k
        fl.values = dict(vm)
        return True

    def comment(self, fl):
        if fl.signal is not None:
            sig, notes = fl.signal, [fl.signal.description or fl.name]
            if sig.valid_by is not None:
                notes.append(f"valid when {sig.valid_by.name}")
            if fl.invalid_raw is not None:
                notes.append(f"raw {fl.invalid_raw}: not available")
            return "; ".join(notes)
        wrap = f"wraps modulo 2^{fl.length}"
        auto = {
            "state": f"state {self.states[fl.arg] if fl.kind == 'state' else ''} (landd_output_t.states bit {fl.arg})",
            "conditions": "conditions bitmask: " + ", ".join(f"bit {i} {c}" for i, c in enumerate(self.conditions)),
            "counter": f"rolling counter, {wrap}",
            "node": ((("lost input groups" if fl.group_mask == LOST_GROUPS else "auto-disarm waits for groups")
                      + " bitmask: " + ", ".join(f"bit {i} {g}{' (optional)' if self.groups[g].optional else ''}"
                                                 for i, g in enumerate(self.groups)))
                     if fl.flag_names else f"node counter {self.counters[fl.arg] if fl.kind == 'node' else ''}, {wrap}"),
            "const": f"constant {fl.arg}",
        }[fl.kind]
        return f"{fl.description}; {auto}" if fl.description else auto

    def dbc_names(self, frame, path):
        """A bitmask is one DBC signal per bit: those names must not clash with the frame's
        other signals (a DBC reader keeps one of two same-named signals) nor outgrow MAX_NAME."""
        seen = {n: "the E2E protection's own field" for n in (E2E_SIGNALS if frame.e2e else ())}
        for fl in frame.fields:
            for n in fl.flag_names or [fl.name]:
                what = f"{n}, bit signal of {fl.name}" if fl.flag_names else n
                if len(n) > MAX_NAME:
                    self.errs.add(fl.where, f"{path}.signals.{fl.name}",
                                  f"the DBC signal {what} is longer than {MAX_NAME} characters: rename it")
                    return False
                if n in seen:
                    self.errs.add(fl.where, f"{path}.signals.{fl.name}",
                                  f"the DBC signal {what} clashes with {seen[n]}: rename one of them")
                    return False
                seen[n] = what
        return True

    def overlaps(self, frame, path):
        owner = {}
        if frame.e2e is not None:     # the protection's own fields, which no signal may overlap
            e = frame.e2e
            for name, start, length in (("the E2E CRC", 8 * e.crc_byte, 8), ("the E2E counter", e.counter_start, 4)):
                own = Field(name, e.where, start, length, "little_endian")
                own.bits = bit_positions(start, length, "little_endian")
                owner.update(dict.fromkeys(own.bits, own))
        for fl in frame.fields:
            for b in fl.bits:
                if b in owner:
                    other = owner[b]
                    self.errs.add(fl.where, f"{path}.signals.{fl.name}",
                                  f"bits {_bit_span(fl.bits)} overlap {other.name} (bits {_bit_span(other.bits)}) "
                                  f"at bit {b}")
                    break
            else:
                for b in fl.bits:
                    owner[b] = fl

    def macro_clashes(self, frames, fm):
        """Names that would collide in gen/landd_frames.h (e.g. frame a_b signal c vs frame a signal b_c)."""
        fixed = {"LANDD_N_FRAMES", "LANDD_FRAMES_MAX_DLC", "LANDD_FRAMES_MAX_VALUES", "LANDD_NODE_STEP_FRAME",
                 "LANDD_NODE_BACKUP_STEP_US", "LANDD_N_NODE_COUNTERS"}
        seen = {m: "a fixed name" for m in fixed}
        for fr in frames:
            names = [f"LANDD_FRAME_{fr.name.upper()}"]
            names += [f"LANDD_FRAME_{fr.name.upper()}_{s}" for s in ("ID", "EXTENDED", "DLC", "PERIOD_US", "GROUP")]
            names += [f"LANDD_FIELD_{fr.name.upper()}_{fl.name.upper()}" for fl in fr.fields]
            for n in names:
                if n in seen:
                    self.errs.add(fm.key_at[fr.name], f"frames.{fr.name}",
                                  f"the generated name {n} clashes with {seen[n]}: rename the frame or signal")
                    break
                seen[n] = f"frame {fr.name}"
        for c in self.counters:
            n = f"LANDD_NODE_{c.upper()}"
            if n in seen:
                self.errs.add(fm.where, "frames", f"node counter {c}: the generated name {n} clashes with {seen[n]}")
            seen[n] = f"node counter {c}"

    # -- node -------------------------------------------------------------------
    def node(self, doc, frames, declared):
        nm = doc["node"]
        if not isinstance(nm, Map):
            self.errs.add(doc.value_at["node"], "node", "expected a mapping with step_on and backup_step")
            return None
        if not self.ck.keys(nm, "node", ("step_on", "backup_step")):
            return None
        by_name = {f.name: f for f in frames}
        step = by_name.get(nm["step_on"])
        if step is None and nm["step_on"] in declared:
            return None                 # a broken frame, already reported
        if step is None or step.direction != "in":
            inputs = ", ".join(f.name for f in frames if f.direction == "in")
            what = "is an output frame" if step is not None else "is not a frame"
            self.errs.add(nm.value_at["step_on"], "node.step_on",
                          f"{nm['step_on']!r} {what}: expected an input frame ({inputs})")
            return None
        backup = self.ck.number(nm, "backup_step", "node")
        if backup is None:
            return None
        if not 0 < backup <= MAX_BACKUP_STEP:
            self.errs.add(nm.value_at["backup_step"], "node.backup_step",
                          f"expected seconds in (0, {MAX_BACKUP_STEP:g}], got {backup:g}")
            return None
        if backup <= step.period:
            self.errs.add(nm.value_at["backup_step"], "node.backup_step",
                          f"the backup step ({backup:g} s) must be longer than {step.name}'s period "
                          f"({step.period:g} s), or it would step between regular frames")
            return None
        return Node(step, backup, self.counters, self.users, doc.key_at["node"])


def dbc_number(x):
    """Shortest text that reads back as the same float, without a needless ".0"."""
    x = float(x)
    return str(int(x)) if x == int(x) and abs(x) < 1e15 else repr(x)


def _bit_span(bits):
    return f"{min(bits)}..{max(bits)}"


def load_frames(doc, groups, states, conditions, ck, errs):
    """Returns (frames, node) from the parsed frames.yaml; problems go to errs."""
    return _Loader(doc, groups, states, conditions, ck, errs).load()


# ---------------------------------------------------------------------------
# What the frame templates (landd_frames.h/.c, landd.dbc, frames.md) are given.
def _dbc_text(text):
    # DBC strings have no escapes, but readers (cantools) take a backslash as one
    return str(text).replace('"', "'").replace("\\", "/").replace("\r", " ").replace("\n", " ")


def _lua_text(text):
    """Text inside a Lua double-quoted string: a raw line break there ends it with an error."""
    out = str(text).replace("\\", "\\\\").replace('"', '\\"')
    return "".join(c if c >= " " else f"\\{ord(c):03d}" for c in out)


def _md_cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def _can_id(frame):
    return f"0x{frame.id:08X}" if frame.extended else f"0x{frame.id:03X}"


def _sent(frame):
    return {"received": "-", "periodic": "periodic", "on_change": "on change of a state, else periodic",
            "on_rising": f"when `{frame.trigger}` rises"}[frame.send]


def _bits(fl):
    return f"{fl.start}\\|{fl.length} {'LE' if fl.order == 'little_endian' else 'BE'}"


def _value_names(fl):
    names = fl.values or (fl.signal.values if fl.signal is not None else {})
    return sorted((v, k) for k, v in names.items())


@dataclass
class DbcSignal:
    """One signal as the DBC and the Wireshark dissector describe it. A bitmask field is
    one 1-bit signal per bit; the protection's counter and CRC are signals too."""
    name: str
    start: int
    length: int
    order: str
    signed: bool
    scale: float
    offset: float
    minimum: float
    maximum: float
    unit: str
    comment: str
    values: list          # [(raw, name)], raw ascending: enum members and "not available"
    na: object = None     # the raw value meaning "not available", or None


def _e2e_signals(frame):
    e = frame.e2e
    return [DbcSignal("e2e_counter", e.counter_start, 4, "little_endian", False, 1, 0, 0, 14, "",
                      "E2E (AUTOSAR Profile 1 style) counter 0..14, +1 per frame; at most "
                      f"{e.max_delta} step(s) between accepted frames", []),
            DbcSignal("e2e_crc", 8 * e.crc_byte, 8, "little_endian", False, 1, 0, 0, 255, "",
                      f"E2E CRC-8 SAE J1850 over data ID 0x{e.data_id:04X} (low byte first) and every other "
                      "payload byte", [])]


def dbc_signals(frame):
    out = []
    for fl in frame.fields:
        if fl.flag_names:
            pos = bit_positions(fl.start, fl.length, fl.order)
            lsb_first = pos if fl.order == "little_endian" else pos[::-1]
            for i, n in enumerate(fl.flag_names):
                prefix, text = GROUP_MASKS.get(fl.group_mask, ("", ""))
                g = n[len(prefix):]
                what = (f"condition {n} holds" if fl.kind == "conditions" else
                        f"never set: {g} is an optional input group" if (
                            fl.group_mask != LOST_GROUPS and g in fl.optional_groups) else text.format(g))
                out.append(DbcSignal(n, lsb_first[i], 1, fl.order, False, 1, 0, 0, 1, "",
                                     f"{what} ({fl.name} bit {i}, packed at bits {fl.start}|{fl.length})", []))
            continue
        lo, hi = fl.physical_range
        out.append(DbcSignal(fl.name, fl.start, fl.length, fl.order, fl.signed, fl.scale, fl.offset, lo, hi,
                             fl.unit, fl.comment, _dbc_values(fl), fl.invalid_raw))
    out += _e2e_signals(frame) if frame.e2e else []
    if frame.secure is not None and frame.secure.placement == "in_frame":
        out += secure_signals(frame.secure, 8 * frame.dlc, frame.name)
    return out


def secure_signals(sec, base, secured):
    """The authentication fields (runtime/node/param_secure.h) from bit base on: key ID, the
    freshness value's low bits, the CMAC's leading bits."""
    fv, mac = sec.freshness_bits, sec.mac_bits
    return [DbcSignal("key_id", base, 8, "little_endian", False, 1, 0, 0, 255, "",
                      f"SecOC key ID of the key that signed {secured}", []),
            DbcSignal("freshness", base + 8, fv, "little_endian", False, 1, 0, 0, 2 ** fv - 1, "",
                      f"the low {fv} bits of {secured}'s 32-bit freshness counter (the receiver rebuilds the rest, "
                      f"window {sec.window})", []),
            DbcSignal("mac", base + 8 + fv, mac, "little_endian", False, 1, 0, 0, 2 ** mac - 1, "",
                      f"leading {mac} bits of the AES-128-CMAC over CAN ID, key ID, {secured}'s payload and the full "
                      "freshness value", [])]


@dataclass
class AuthFrame:
    """The authentication frame that follows a secured frame (placement: following)."""
    name: str
    id: int
    dlc: int
    secures: str
    direction: str                # out: landd sends it; in: landd receives it
    signals: list
    description: str
    extended: bool = False
    e2e: object = None
    secure: object = None

    @property
    def wire_dlc(self):
        return self.dlc


def _auth_frame(name, sec, secures, direction):
    return AuthFrame(name, sec.auth_id, paramproto.KEY_ID_BYTES + (sec.freshness_bits + sec.mac_bits) // 8, secures,
                     direction, secure_signals(sec, 0, secures),
                     f"Authentication frame following each {secures} (docs/security.md): key ID, freshness, MAC.")


def auth_frames(spec, params=True):
    """Every authentication frame: the secured outputs' and, with params, the parameter
    protocol's (those are in gen/landd_params.dbc, the dissector shows both)."""
    out = [_auth_frame(f"{fr.name}_auth", fr.secure, fr.name, "out") for fr in spec.frames
           if fr.secure is not None and fr.secure.placement == "following"]
    pp = spec.param_protocol
    if params and pp is not None and pp.secure:
        for name, sec in pp.secure.items():
            out.append(_auth_frame(f"param_{name}_auth", sec, f"param_{name.split('_')[1]}",
                                   "in" if name == "set_request" else "out"))
    return out


def _dbc_values(fl):
    named = _value_names(fl)
    if fl.invalid_raw is not None:
        named = sorted(named + [(fl.invalid_raw, NOT_AVAILABLE)])
    return named


def template_context(spec):
    frames = spec.frames
    return dict(
        frames=frames, node=spec.node, codec_abi=CODEC_ABI, max_period_ms=MAX_PERIOD_MS,
        e2e_frames=[f for f in frames if f.e2e is not None],
        secure_frames=[f for f in frames if f.secure is not None],
        auth_frames=auth_frames(spec, params=False), all_auth_frames=auth_frames(spec),
        auth_signals=lambda a: a.signals,
        max_dlc=max([f.dlc for f in frames] + [1]),
        max_values=max([len(f.table) for f in frames if f.direction == "in"] + [1]),
        any_fd=any(f.fd for f in frames),
        dbc=dbc_number, dbc_id=lambda f: f.id | (DBC_EXTENDED_FLAG if f.extended else 0),
        dbc_signals=dbc_signals, dbc_node=DBC_NODE, dbc_peer=DBC_PEER, not_available=NOT_AVAILABLE,
        luastr=_lua_text,
        sender=lambda f: DBC_NODE if f.direction == "out" else DBC_PEER,
        receiver=lambda f: DBC_PEER if f.direction == "out" else DBC_NODE,
        dbcstr=_dbc_text, mdcell=_md_cell, can_id=_can_id, sent=_sent, bits=_bits,
        value_names=_value_names, value_text=lambda fl: ", ".join(f"{v} {k}" for v, k in _value_names(fl)),
    )
