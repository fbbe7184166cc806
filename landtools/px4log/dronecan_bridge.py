"""A DroneCAN bus log read as spec/dronecan.yaml's bindings read it, re-sent as landd's
classic input frames.

The `dronecan` package reassembles and decodes every transfer (its CRC, toggle and tail
checks); each binding of spec/dronecan.yaml then turns its message into its group's values
exactly as the generated C decoders do (field paths, reductions over the variable array,
scale and offset, `in`, `invalid`, `available_if`, `const`; a signal the binding leaves out
is not available), and the classic encoder (frames.FrameEncoder) sends them as the group's
frame, at the transfer's last frame's time. So the offline harness that knows only the
classic frames replays what the stock bus carries, and a test can compare the bus with the
conversion it came from. The node's own DroneCAN intake (runtime/node) reads the same
bindings from the same spec.
"""
import math
from pathlib import Path

import numpy as np
import yaml

from ..frame import Frame


class BindingError(ValueError):
    pass


def load_bindings(spec_dir):
    path = Path(spec_dir) / "dronecan.yaml"
    if not path.is_file():
        raise BindingError(f"{path}: no DroneCAN bindings (spec/dronecan.yaml)")
    return yaml.safe_load(path.read_text()).get("inputs", {})


def _path(msg, path):
    v = msg
    for part in path.split("."):
        name, _, rest = part.partition("[")
        v = getattr(v, name)
        while rest:
            i, _, rest = rest.partition("]")
            v = v[int(i)]
            rest = rest.lstrip("[")
    return v


def _values(msg, items):
    out = set()
    for x in items:
        out.add(int(getattr(msg, x)) if isinstance(x, str) else int(x))
    return out


def _signal(msg, b):
    if "const" in b:
        return float(b["const"])
    af = b.get("available_if")
    if af is not None:
        v = int(_path(msg, af["field"]))
        if "in" in af and v not in _values(msg, af["in"]):
            return math.nan
        if "not_in" in af and v in _values(msg, af["not_in"]):
            return math.nan
    try:
        raw = _path(msg, b["field"])
    except IndexError:          # an element beyond a variable array's length: not in this message
        return math.nan
    if "reduce" in b:
        items = [float(x) for x in raw]
        lo, hi = b.get("range", [0, len(items) - 1])
        items = items[int(lo):int(hi) + 1]
        if not items:
            return math.nan
        if b["reduce"] == "mean":
            raw = np.mean(items)
        else:
            # in element order, as the generated C decoders: a NaN first element stays, a
            # later one never wins a comparison
            raw = items[0]
            for x in items[1:]:
                if (x < raw) if b["reduce"] == "min" else (x > raw):
                    raw = x
    # "invalid" first: a raw value meaning "not available" is that for a test too (as the
    # generated C decoders read it)
    if "invalid" in b and int(raw) in _values(msg, b["invalid"]):
        return math.nan
    if "in" in b:
        return 1.0 if int(raw) in _values(msg, b["in"]) else 0.0
    return float(raw) * float(b.get("scale", 1.0)) + float(b.get("offset", 0.0))


signal_value = _signal      # one signal of a binding from a decoded message (landtools.dronecan_rx too)


def decode_bus(frames, bindings):
    """[(t_us, binding name, group, {signal: value})] for every complete transfer of a bound
    type, in the order their last frames came; also the count of transfers the dronecan
    package refused (bad CRC, toggle...) or that no binding takes."""
    import dronecan
    by_type = {}
    for name, b in bindings.items():
        by_type.setdefault(b["type"], []).append((name, b))
    dtids = {int(b.get("type_id", dronecan.TYPENAMES[b["type"]].default_dtid))
             for b in bindings.values() if b.get("type") in dronecan.TYPENAMES}
    pending, out, refused, unbound = {}, [], 0, 0
    for f in frames:
        if not f.extended or not f.data:
            continue
        if f.id & 0x80 or (f.id >> 8 & 0xFFFF) not in dtids:
            # a service frame, or a message no binding takes: the node counts it, reads nothing
            if f.data[-1] & 0x40:
                unbound += 1
            continue
        tail = f.data[-1]
        key = (f.id & 0x7F, (f.id >> 8) & 0xFFFF, f.id & 0x80)   # source, type / service, service flag
        if tail & 0x80:
            pending[key] = []
        if key not in pending:
            continue
        pending[key].append(dronecan.transport.Frame(f.id, f.data))
        if not tail & 0x40:
            continue
        parts = pending.pop(key)
        tr = dronecan.transport.Transfer()
        try:
            tr.from_frames(parts)
        except Exception:   # dronecan's TransferError and kin: a transfer the node would drop too
            refused += 1
            continue
        if tr.service_not_message:
            continue
        name_ = tr.payload._type.full_name
        if name_ not in by_type:
            unbound += 1
            continue
        src = f.id & 0x7F
        for name, b in by_type[name_]:
            if b.get("source_node") not in (None, src):
                continue
            vals = {s: _signal(tr.payload, sb) for s, sb in b.get("signals", {}).items()}
            out.append((f.t_us, name, b["group"], vals))
    return out, refused, unbound


def to_classic(frames, encoders, spec_dir, iface="vcan0"):
    """The classic input frames the bus means (Frame list), and notes."""
    bindings = load_bindings(spec_dir)
    decoded, refused, unbound = decode_bus(frames, bindings)
    groups = encoders.group_signals()
    out, skipped = [], 0
    for t, _, group, vals in decoded:
        enc = encoders.frames[group]
        full = {s: vals.get(s, math.nan) for s in groups[group]}
        data, _ = enc.encode(full)
        if data is None:
            skipped += 1
            continue
        out.append(Frame(enc.id, data, t, iface, name=group))
    notes = [f"DroneCAN bus read through spec/dronecan.yaml's bindings: {len(decoded)} bound transfers, "
             f"{unbound} of unbound types, {refused} refused by the dronecan package"]
    if skipped:
        notes.append(f"{skipped} bound transfers before their group's every signal was known (not sent)")
    return out, notes


_HARNESS = {}


def harness_has_dronecan(replay_bin):
    """Whether the offline harness reads DroneCAN frames itself (its --help names DroneCAN)."""
    import subprocess
    key = str(replay_bin)
    if key not in _HARNESS:
        try:
            r = subprocess.run([key, "--help"], capture_output=True, text=True, timeout=30)
            _HARNESS[key] = "dronecan" in (r.stdout + r.stderr).lower()
        except (OSError, subprocess.TimeoutExpired):
            _HARNESS[key] = False
    return _HARNESS[key]


# The harness's own node ID on the replayed bus: none of the bus's senders (dronecan_bus.NODES).
REPLAY_NODE_ID = 100


def harness_inputs(conv, encoders, replay_bin):
    """The frames to give the offline harness for a conversion, a note, and the harness's
    extra arguments: a DroneCAN bus as it is, with --node-id, when the harness has the node's
    DroneCAN intake; else read through the bindings here (to_classic) as classic frames."""
    if getattr(conv, "transport", "classic") != "dronecan":
        return conv.frames, None, []
    if harness_has_dronecan(replay_bin):
        return (conv.frames, f"DroneCAN bus replayed through the node's own DroneCAN intake (--node-id "
                f"{REPLAY_NODE_ID})", ["--node-id", str(REPLAY_NODE_ID)])
    out, notes = to_classic(conv.frames, encoders, encoders.codec.spec.spec_dir, iface=conv.frames[0].iface
                            if conv.frames else "vcan0")
    return out, ("DroneCAN bus read by landtools (spec/dronecan.yaml's bindings, the dronecan package's "
                 "reassembly) and replayed as classic frames: the harness has no DroneCAN intake; " + "; ".join(notes)), []


def land_states(frames, dsdl_dir=None):
    """[(t_us, {field: value})] of the landd.LandState transfers among frames (a harness or
    node that publishes its outputs on DroneCAN), decoded by the dronecan package with the
    project's DSDL (dsdl/landd of the clone)."""
    import dronecan
    from .. import checkout
    if dsdl_dir is None:
        root = checkout.find_root()
        dsdl_dir = None if root is None else Path(root) / "dsdl" / "landd"
    if dsdl_dir is None or not Path(dsdl_dir).is_dir():
        return []
    if "landd.LandState" not in dronecan.TYPENAMES:
        dronecan.load_dsdl(str(dsdl_dir))
    t = dronecan.TYPENAMES["landd.LandState"]
    want = [f for f in frames if f.extended and (f.id >> 8 & 0xFFFF) == t.default_dtid and not f.id & 0x80]
    out, pending = [], {}
    for f in want:
        key = f.id & 0x7F
        if f.data[-1] & 0x80:
            pending[key] = []
        if key not in pending:
            continue
        pending[key].append(dronecan.transport.Frame(f.id, f.data))
        if f.data[-1] & 0x40:
            tr = dronecan.transport.Transfer()
            try:
                tr.from_frames(pending.pop(key))
            except Exception:
                continue
            out.append((f.t_us, {fl.name: getattr(tr.payload, fl.name) for fl in t.fields if fl.name}))
    return out
