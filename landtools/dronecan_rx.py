"""DroneCAN (UAVCAN v0) frames as a tool on the bus sees them: each 29-bit frame's CAN ID
and tail byte, transfers reassembled (toggle, transfer ID, the CRC of a multi-frame one),
and each whole message decoded by the `dronecan` package with its DSDL and the project's
(dsdl/). For the types spec/dronecan.yaml binds, the fields the bindings read come with
the signal each feeds and its value in the signal's unit (the binding's scale, offset,
`in`, `available_if`, reductions: landtools.px4log.dronecan_bridge.signal_value, the same
rules the generated C decoders follow); landd's own outputs with their sources
(state.<name>, conditions as names...). Types the package and the project do not carry
are kept as their ID and raw payload. No bus, no clock: landtools/monitor.py feeds it."""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

TAIL_START, TAIL_END, TAIL_TOGGLE, TAIL_TID = 0x80, 0x40, 0x20, 0x1F
MAX_TRANSFER_BYTES = 4096   # a transfer longer than this is dropped (no DroneCAN type is near it)
NODE_STATUS = "uavcan.protocol.NodeStatus"
CONST = "(not on the bus)"   # a binding's const signals: the profile's stand-ins
REJECT_CAUSES = ("no_start", "toggle", "transfer_id", "crc", "oversize", "decode", "empty")


@dataclass(frozen=True)
class CanId:
    priority: int
    service: bool
    type_id: int               # message data type ID, service type ID, or an anonymous frame's 2 low bits
    source: int                # 0: anonymous
    dest: Optional[int] = None          # services only
    request: Optional[bool] = None      # services only
    discriminator: Optional[int] = None  # anonymous messages only

    def text(self):
        if self.service:
            return (f"prio {self.priority} {'request' if self.request else 'response'} {self.type_id} "
                    f"{self.source}->{self.dest}")
        if self.source == 0:
            return f"prio {self.priority} anonymous msg {self.type_id} disc 0x{self.discriminator:04X}"
        return f"prio {self.priority} msg {self.type_id} src {self.source}"


def parse_id(can_id: int) -> CanId:
    prio, service, src = can_id >> 24 & 0x1F, bool(can_id & 0x80), can_id & 0x7F
    if service:
        return CanId(prio, True, can_id >> 16 & 0xFF, src, dest=can_id >> 8 & 0x7F, request=bool(can_id & 0x8000))
    if src == 0:
        return CanId(prio, False, can_id >> 8 & 0x3, 0, discriminator=can_id >> 10 & 0x3FFF)
    return CanId(prio, False, can_id >> 8 & 0xFFFF, src)


@dataclass(frozen=True)
class Tail:
    start: bool
    end: bool
    toggle: int
    transfer_id: int

    def text(self):
        marks = [m for m, on in (("start", self.start), ("end", self.end)) if on]
        return f"tail {' '.join(marks) or 'middle'} toggle {self.toggle} tid {self.transfer_id}"


def parse_tail(byte: int) -> Tail:
    return Tail(bool(byte & TAIL_START), bool(byte & TAIL_END), int(bool(byte & TAIL_TOGGLE)), byte & TAIL_TID)


@dataclass
class Field:
    name: str                  # DSDL path: a.b, a[2]
    value: object              # number, or a list for an array left whole
    text: str                  # the value as shown (constant name, bits as names)
    feeds: List[str] = field(default_factory=list)   # "group.signal = value unit" or an output's source


@dataclass
class Transfer:
    t: float                   # s, the last frame's
    id: CanId
    transfer_id: int
    frames: int
    payload: bytes
    type_name: Optional[str]   # None: a type neither the dronecan package nor dsdl/ carries
    bound: List[str] = field(default_factory=list)   # spec/dronecan.yaml bindings of this type
    not_taken: List[str] = field(default_factory=list)   # bindings of the type for another source node
    fields: List[Field] = field(default_factory=list)
    error: Optional[str] = None   # decode failure (the raw payload is kept)

    @property
    def key(self) -> Tuple[bool, int, int]:
        return (self.id.service, self.id.type_id, self.id.source)

    def title(self):
        kind = ("request" if self.id.request else "response") if self.id.service else "msg"
        what = f"{self.type_name} ({self.id.type_id})" if self.type_name else f"type {self.id.type_id}"
        who = f"{self.id.source}->{self.id.dest}" if self.id.service else f"from {self.id.source}"
        return f"{kind} {what} {who}"


@dataclass
class FrameInfo:
    id: CanId
    tail: Optional[Tail]       # None: an empty frame (no tail byte)
    transfer: Optional[Transfer] = None   # the transfer this frame completed
    rejected: Optional[str] = None        # REJECT_CAUSES

    def text(self):
        out = f"{self.id.text()} {self.tail.text() if self.tail else 'no tail byte'}"
        if self.rejected:
            out += f" REJECTED ({self.rejected})"
        return out


def _dronecan():
    try:
        import dronecan
    except ImportError as e:     # pragma: no cover - a dependency of the package
        raise RuntimeError("the dronecan package is needed to decode DroneCAN frames (pip install dronecan)") from e
    return dronecan


def _flatten(value, prefix, out):
    """(path, leaf) of every primitive in a decoded CompoundValue, in DSDL order; an array
    of primitives is one entry per element, a string-like one of printable text one string."""
    T = _dronecan().transport
    if isinstance(value, T.CompoundValue):
        items = list(value._fields.items())
        if value._is_union:
            items = [(value._union_field, value._fields[value._union_field])] if value._union_field else []
        for name, v in items:
            if not name.startswith("_void_"):
                _flatten(v, f"{prefix}.{name}" if prefix else name, out)
    elif isinstance(value, T.ArrayValue):
        if value._type.is_string_like and len(value) and all(32 <= int(b) < 127 for b in value):
            out.append((prefix, value.decode("ascii")))
            return
        for i, v in enumerate(value):
            _flatten(v, f"{prefix}[{i}]", out)
    elif isinstance(value, T.PrimitiveValue):
        out.append((prefix, value.value))
    else:
        out.append((prefix, value))


def _number(v):
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


class Decoder:
    """Reassembles and decodes the DroneCAN frames fed to it. spec_dir: spec/ (its
    dronecan.yaml and inputs.yaml; either may be absent); dsdl_dir: the project's DSDL
    (default: dsdl/ beside spec/)."""

    def __init__(self, spec_dir=None, states=(), conditions=(), groups=(), dsdl_dir=None):
        import yaml
        from .px4log import dronecan_bridge
        dc = _dronecan()
        self.dc = dc
        self.signal_value = dronecan_bridge.signal_value
        spec_dir = Path(spec_dir) if spec_dir is not None else None
        doc, units = {}, {}
        if spec_dir is not None and (spec_dir / "dronecan.yaml").is_file():
            doc = yaml.safe_load((spec_dir / "dronecan.yaml").read_text()) or {}
        if spec_dir is not None and (spec_dir / "inputs.yaml").is_file():
            for g, gd in (yaml.safe_load((spec_dir / "inputs.yaml").read_text()).get("groups") or {}).items():
                for s, sd in (gd.get("signals") or {}).items():
                    units[(g, s)] = (sd or {}).get("unit", "")
        if dsdl_dir is None and spec_dir is not None:
            dsdl_dir = spec_dir.parent / "dsdl"
        dirs = sorted(str(d) for d in Path(dsdl_dir).iterdir() if d.is_dir()) if dsdl_dir and Path(dsdl_dir).is_dir() else []
        if any(not any(n.startswith(Path(d).name + ".") for n in dc.TYPENAMES) for d in dirs):
            dc.load_dsdl(*dirs)
        self.units = units
        self.states, self.conditions, self.groups = list(states), list(conditions), list(groups)
        msg_kind = dc.dsdl.CompoundType.KIND_MESSAGE
        self.types = {(False, dtid): t for (dtid, kind), t in dc.DATATYPES.items() if kind == msg_kind}
        self.types.update({(True, dtid): t for (dtid, kind), t in dc.DATATYPES.items() if kind != msg_kind})
        self.inputs: Dict[str, List[Tuple[str, dict]]] = {}
        self.outputs: Dict[str, Tuple[str, dict]] = {}
        for kind in ("inputs", "outputs"):
            for name, b in (doc.get(kind) or {}).items():
                t = dc.TYPENAMES.get(b.get("type"))
                if t is None:
                    continue
                # a binding may move its type to another ID (type_id): decode that ID as it
                self.types[(False, int(b.get("type_id", t.default_dtid or 0)))] = t
                if kind == "inputs":
                    self.inputs.setdefault(t.full_name, []).append((name, b))
                else:
                    self.outputs[t.full_name] = (name, b)
        self.sessions: Dict[int, list] = {}
        self.rejected = {c: 0 for c in REJECT_CAUSES}
        self.landd_nodes = set()       # sources of landd's own outputs: their NodeStatus is landd's

    def feed(self, t: float, can_id: int, data: bytes) -> FrameInfo:
        cid = parse_id(can_id)
        data = bytes(data)
        if not data:
            self.rejected["empty"] += 1
            return FrameInfo(cid, None, rejected="empty")
        tail = parse_tail(data[-1])
        info = FrameInfo(cid, tail)
        key = can_id & 0x1FFFFFFF
        if tail.start:
            self.sessions[key] = [tail.transfer_id, 0, b""]
        sess = self.sessions.get(key)
        if sess is None:
            return self._reject(info, "no_start")
        if tail.transfer_id != sess[0]:
            del self.sessions[key]
            return self._reject(info, "transfer_id")
        if tail.toggle != sess[1] % 2:
            del self.sessions[key]
            return self._reject(info, "toggle")
        sess[1] += 1
        sess[2] += data[:-1]
        if len(sess[2]) > MAX_TRANSFER_BYTES:
            del self.sessions[key]
            return self._reject(info, "oversize")
        if not tail.end:
            return info
        del self.sessions[key]
        n, payload = sess[1], sess[2]
        dtype = self.types.get((cid.service, cid.type_id)) if cid.source != 0 or cid.service else None
        crc = None
        if n > 1:
            crc, payload = payload[0] | payload[1] << 8, payload[2:]
        tr = Transfer(t, cid, tail.transfer_id, n, payload, dtype.full_name if dtype else None)
        if dtype is not None and crc is not None and \
                self.dc.dsdl.crc16_from_bytes(payload, initial=dtype.base_crc) != crc:
            return self._reject(info, "crc")
        if dtype is not None:
            self._decode(tr, dtype)
        info.transfer = tr
        return info

    def _reject(self, info, cause):
        self.rejected[cause] += 1
        info.rejected = cause
        return info

    def _decode(self, tr, dtype):
        T = self.dc.transport
        try:
            if tr.id.service:
                msg = T.CompoundValue(dtype, _mode="request" if tr.id.request else "response")
            else:
                msg = T.CompoundValue(dtype)
            msg._unpack(T.bits_from_bytes(bytearray(tr.payload)), True)
        except Exception as e:      # the package's decoder refusing a payload: shown raw, counted
            tr.error = f"does not decode as {dtype.full_name}: {e}"
            self.rejected["decode"] += 1
            return
        leaves = []
        _flatten(msg, "", leaves)
        consts = {} if tr.id.service else {c.name: c.value for c in dtype.constants}
        fields = [Field(p, v, self._text(p, v, consts)) for p, v in leaves]
        by_name = {f.name: f for f in fields}
        if tr.type_name in self.inputs:
            self._inputs(tr, msg, by_name, fields)
        elif tr.type_name in self.outputs:
            self.landd_nodes.add(tr.id.source)
            name, b = self.outputs[tr.type_name]
            tr.bound = [name]
            for fname, source in (b.get("fields") or {}).items():
                f = by_name.get(fname)
                if f is not None:
                    f.feeds.append(str(source))
                    names = self._mask_names(str(source), f.value)
                    if names is not None:
                        f.text += f" ({' '.join(names) or '-'})"
            tr.fields = fields
        elif tr.type_name == NODE_STATUS:
            f = by_name.get("vendor_specific_status_code")
            if f is not None and tr.id.source in self.landd_nodes and self.groups:
                f.feeds.append("landd: lost input groups")
                f.text += f" ({' '.join(self._bits(f.value, self.groups)) or '-'})"
            tr.fields = fields
        else:
            tr.fields = fields

    def _inputs(self, tr, msg, by_name, fields):
        """The fields the bindings read (signals' and available_if's), each with what it feeds;
        a signal from a const or a reduction over an array shows under the array's name."""
        shown = []
        for name, b in self.inputs[tr.type_name]:
            if b.get("source_node") not in (None, tr.id.source):
                tr.not_taken.append(f"{name}: node {b['source_node']}'s only")
                continue
            tr.bound.append(name)
            group = b.get("group", "?")
            for sig, sb in (b.get("signals") or {}).items():
                try:
                    v = self.signal_value(msg, sb)
                except Exception as e:        # a binding the package's message lacks: say so, go on
                    v, err = math.nan, str(e)
                else:
                    err = None
                unit = self.units.get((group, sig), "")
                feed = f"{group}.{sig} = {'not available' if math.isnan(v) else _number(v)}" + \
                       (f" {unit}" if unit and not math.isnan(v) else "") + (f" ({err})" if err else "")
                if "const" in sb:
                    target = by_name.setdefault(CONST, Field(CONST, None, ""))
                    target.feeds.append(feed)
                elif "reduce" in sb:
                    key = sb["field"]
                    elems = [x for x in fields if x.name.startswith(key + "[")]
                    target = by_name.setdefault(key, Field(key, [e.value for e in elems],
                                                           "[" + ", ".join(e.text for e in elems) + "]"))
                    feed += f" ({sb['reduce']})"
                    target.feeds.append(feed)
                else:
                    target = by_name.get(sb.get("field"))
                    if target is None:
                        target = by_name.setdefault(sb.get("field"), Field(sb.get("field"), None, "absent"))
                    target.feeds.append(feed)
                if target not in shown:
                    shown.append(target)
                af = (sb.get("available_if") or {}).get("field")
                if af in by_name and by_name[af] not in shown:
                    shown.append(by_name[af])
        order = {f.name: i for i, f in enumerate(fields)}
        tr.fields = sorted(shown, key=lambda f: order.get(f.name, len(order)))

    def _text(self, path, v, consts):
        leaf = path.rsplit(".", 1)[-1]
        if isinstance(v, str):
            return repr(v)
        text = _number(v)
        if isinstance(v, int) and "[" not in leaf:
            names = [n for n, c in consts.items() if n.startswith(leaf.upper() + "_") and c == v]
            if names:
                text += f" ({names[0]})"
        return text

    def _mask_names(self, source, value):
        if not isinstance(value, int):
            return None
        if source == "conditions":
            return self._bits(value, self.conditions)
        if source in ("node.lost_groups", "node.disarm_waits"):
            return self._bits(value, self.groups)
        return None

    @staticmethod
    def _bits(value, names):
        return [n for i, n in enumerate(names) if int(value) >> i & 1]


def raw_text(payload: bytes) -> str:
    return payload.hex(" ") if payload else "(empty)"


def transfer_lines(tr: Transfer, indent: str = "    ") -> List[str]:
    """A transfer as text: its title, then a field a line with what it feeds."""
    head = f"{tr.title()}, tid {tr.transfer_id}, {tr.frames} frame{'s' if tr.frames != 1 else ''}"
    if tr.bound:
        head += f" [{', '.join(tr.bound)}]"
    if tr.not_taken:
        head += f" (not taken: {'; '.join(tr.not_taken)})"
    out = [head]
    if tr.type_name is None or tr.error:
        out.append(f"{indent}raw {raw_text(tr.payload)}" + (f" ({tr.error})" if tr.error else ""))
        return out
    for f in tr.fields:
        line = f"{indent}{f.name}" + (f" = {f.text}" if f.text else "")
        if f.feeds:
            line += " -> " + "; ".join(f.feeds)
        out.append(line)
    return out
