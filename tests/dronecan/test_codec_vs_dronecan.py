"""The generated DroneCAN codecs (gen/landd_dronecan.c) and the transport
(runtime/dronecan/) byte for byte against the dronecan package, an implementation that is
not the project's:

- every input binding: random messages of its type packed by dronecan, decoded by the C
  decoder; each signal must be what the binding makes of dronecan's own view of the
  fields (its float16 rounding included), bit for bit, NaN where "not available";
- every output: random values encoded by the C encoder must be the bytes dronecan packs
  from the same values, and decode (dronecan) to them; dronecan's bytes decode (C) to them;
- the transport: transfers split into frames by dronecan (multi-frame, interleaved from
  several sources, transfer IDs wrapping) reassembled by the C transport, and transfers
  the C transport split decoded by dronecan's (which checks the CRC and toggles).

DRONECAN_SAMPLES (default 100000) messages of each type; DRONECAN_HARNESS names the C
harness (make test-dronecan builds it). The packing runs on every core."""
import math
import os
import random
import subprocess
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SPEC = os.environ.get("LANDD_SPEC", os.path.join(ROOT, "spec"))
HARNESS = os.environ.get("DRONECAN_HARNESS", os.path.join(ROOT, "build", "tests", "dronecan_harness"))
SAMPLES = int(os.environ.get("DRONECAN_SAMPLES", "100000"))
TRANSFERS = max(2000, SAMPLES // 20)
OUR_NODE = 42

import dronecan  # noqa: E402
from dronecan.transport import bits_from_bytes, bytes_from_bits  # noqa: E402
from dronecan.dsdl.parser import ArrayType, PrimitiveType, Type  # noqa: E402

_loaded = []


def _dsdl():
    """The dronecan package with landd's DSDL beside its own (once per process)."""
    if not _loaded:
        dronecan.load_dsdl(os.path.join(ROOT, "dsdl", "landd"))
        _loaded.append(True)
    return dronecan


def _model():
    from generator.model import load_spec
    return load_spec(SPEC).dronecan


def _harness(mode, lines, *args):
    assert os.access(HARNESS, os.X_OK), f"{HARNESS} missing: make test-dronecan builds it"
    r = subprocess.run([HARNESS, mode, *args], input="".join(l + "\n" for l in lines), capture_output=True,
                       text=True, check=True)
    return r.stdout.splitlines()


# --- random messages ------------------------------------------------------------------
def _rand_float(rng, bits):
    r = rng.random()
    if r < 0.05:
        return rng.choice([float("nan"), float("inf"), float("-inf"), 0.0, -0.0])
    if bits == 16:
        return rng.uniform(-70000.0, 70000.0) if r < 0.5 else rng.uniform(-2.0, 2.0)
    e = rng.randint(-40, 40)
    return rng.uniform(-1.0, 1.0) * 2.0 ** e


def _rand_prim(rng, t):
    if t.kind == PrimitiveType.KIND_BOOLEAN:
        return rng.getrandbits(1)
    if t.kind == PrimitiveType.KIND_UNSIGNED_INT:
        return rng.getrandbits(t.bitlen)
    if t.kind == PrimitiveType.KIND_SIGNED_INT:
        return rng.getrandbits(t.bitlen) - (1 << (t.bitlen - 1))
    return _rand_float(rng, t.bitlen)


def _fill(rng, obj, t):
    for f in t.fields:
        if not f.name:
            continue
        ft = f.type
        if ft.category == Type.CATEGORY_PRIMITIVE:
            setattr(obj, f.name, _rand_prim(rng, ft))
        elif ft.category == Type.CATEGORY_COMPOUND:
            _fill(rng, getattr(obj, f.name), ft)
        elif ft.category == Type.CATEGORY_ARRAY:
            n = ft.max_size if ft.mode == ArrayType.MODE_STATIC else rng.randint(0, ft.max_size)
            vt = ft.value_type
            if vt.category == Type.CATEGORY_PRIMITIVE:
                setattr(obj, f.name, [_rand_prim(rng, vt) for _ in range(n)])
            else:
                arr = getattr(obj, f.name)
                del arr[:]
                for _ in range(n):
                    item = arr.new_item()
                    _fill(rng, item, vt)
                    arr.append(item)


def _get(obj, path):
    """dronecan's view of a field: (value, present)."""
    for part in path.split("."):
        name, _, idx = part.partition("[")
        obj = getattr(obj, name)
        if idx:
            i = int(idx[:-1])
            if i >= len(obj):
                return None, False
            obj = obj[i]
    return obj, True


def _f32_bits(x):
    with np.errstate(over="ignore", invalid="ignore"):
        return int(np.array([x], dtype=np.float64).astype(np.float32).view(np.uint32)[0])


NAN = None      # expected "not available"


def _f32(raw):
    """A field's value as the C reads it: float16/32 exactly, an integer rounded once."""
    if isinstance(raw, float):
        return np.float32(raw)
    return np.float32(np.int64(raw)) if raw < 2 ** 63 else np.float32(np.uint64(raw))


def _scaled(x, o):
    """raw * scale + offset in float32, two roundings, as the generated C does it."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.float32(np.float32(x * np.float32(o.scale)) + np.float32(o.offset))


def expected(binding, msg):
    """What the binding makes of dronecan's fields: the float32 bits of each signal, or NAN."""
    with np.errstate(over="ignore", invalid="ignore"):
        return _expected(binding, msg)


def _expected(binding, msg):
    out = []
    for o in binding.signals:
        if o.how == "absent":
            out.append(NAN)
            continue
        if o.how == "const":
            out.append(_f32_bits(o.const))
            continue
        if o.avail_field:
            a, _ = _get(msg, o.avail_field)
            if (int(a) in o.avail_in) == o.avail_negate:
                out.append(NAN)
                continue
        if o.how == "reduce":
            op, first, last = o.reduce
            arr = list(_get(msg, o.field)[0])[first:last + 1]
            if not arr:
                out.append(NAN)
                continue
            # float32 throughout, in the generated C's order: the node computes in float
            acc = np.float32(0.0)
            for i, x in enumerate(_f32(v) for v in arr):
                if op == "mean":
                    acc = np.float32(acc + x)
                elif i == 0 or (x < acc if op == "min" else x > acc):
                    acc = x
            if op == "mean":
                acc = np.float32(acc / np.float32(len(arr)))
            v = _scaled(acc, o)
            out.append(NAN if math.isnan(v) else _f32_bits(v))
            continue
        raw, present = _get(msg, o.field)
        if not present or (o.invalid and int(raw) in o.invalid):
            out.append(NAN)
            continue
        if o.how == "test":
            out.append(_f32_bits(1.0 if int(raw) in o.test else 0.0))
            continue
        v = _scaled(_f32(raw), o)
        out.append(NAN if math.isnan(v) else _f32_bits(v))
    return out


def _input_batch(args):
    """(hex payload, {binding index: expected}) for n random messages of one type."""
    type_name, indexes, n, seed = args
    dc = _dsdl()
    model = _model()
    t = dc.TYPENAMES[type_name]
    rng = random.Random(seed)
    msg = t()
    rows = []
    for _ in range(n):
        _fill(rng, msg, t)
        payload = bytes(bytes_from_bits(msg._pack(tao=True)))
        rows.append((payload.hex(), {i: expected(model.inputs[i], msg) for i in indexes}))
    return rows


def _parallel(fn, jobs):
    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as ex:
        return [r for rows in ex.map(fn, jobs) for r in rows]


def _chunks(total, parts):
    return [total // parts + (1 if k < total % parts else 0) for k in range(parts)]


@pytest.fixture(scope="module")
def model():
    return _model()


def _input_types(model):
    by_type = {}
    for i, b in enumerate(model.inputs):
        by_type.setdefault(b.type_name, []).append(i)
    return by_type


@pytest.mark.parametrize("type_index", range(6))
def test_decoders_match_dronecan(model, type_index):
    types = sorted(_input_types(model).items())
    if type_index >= len(types):
        assert type_index >= len(types) == len({b.type_name for b in model.inputs})
        return
    type_name, indexes = types[type_index]
    parts = 4 * (os.cpu_count() or 1)
    rows = _parallel(_input_batch, [(type_name, indexes, n, 1000 * type_index + k)
                                    for k, n in enumerate(_chunks(SAMPLES, parts))])
    assert len(rows) == SAMPLES
    for i in indexes:
        got = _harness("decode", [f"{i} {p or '-'}" for p, _ in rows])
        assert len(got) == len(rows)
        for (payload, exp), line in zip(rows, got):
            fields = line.split()
            assert fields[0] == "0", f"{model.inputs[i].name}: status {fields[0]} for {payload}"
            vals = [int(x, 16) for x in fields[1:]]
            for o, want, have in zip(model.inputs[i].signals, exp[i], vals):
                if want is NAN:
                    assert math.isnan(np.uint32(have).view(np.float32)), \
                        f"{model.inputs[i].name}.{o.name}: expected not available, got {have:08x} for {payload}"
                else:
                    assert have == want, f"{model.inputs[i].name}.{o.name}: {have:08x} != {want:08x} for {payload}"


def test_every_bound_type_is_covered(model):
    assert len(_input_types(model)) <= 6, "add parametrize cases to test_decoders_match_dronecan"
    assert {b.type_name for b in model.inputs} >= {
        "uavcan.equipment.gnss.Fix2", "uavcan.equipment.range_sensor.Measurement", "uavcan.equipment.esc.RawCommand",
        "uavcan.equipment.safety.ArmingStatus", "uavcan.equipment.ahrs.RawIMU"}


def test_truncated_payloads_are_refused(model):
    """Every payload cut short of a field a decoder needs is refused, never read past."""
    rows = _input_batch(("uavcan.equipment.gnss.Fix2", [], 50, 7))
    i = next(k for k, b in enumerate(model.inputs) if b.type_name == "uavcan.equipment.gnss.Fix2")
    need = 43   # through status: 264 + 96 + 8 bits
    lines = [f"{i} {p[:2 * k] or '-'}" for p, _ in rows for k in range(0, need)]
    got = _harness("decode", lines)
    assert all(line == "1" for line in got), [l for l in got if l != "1"][:3]


def _rand_out_value(rng, f):
    if f.kind == "bool":
        return rng.getrandbits(1)
    if f.kind == "uint":
        return rng.getrandbits(f.bits)
    if f.kind == "int":
        return rng.getrandbits(f.bits) - (1 << (f.bits - 1))
    return _rand_float(rng, f.bits)


def _output_batch(args):
    oi, n, seed = args
    dc = _dsdl()
    o = _model().outputs[oi]
    t = dc.TYPENAMES[o.type_name]
    rng = random.Random(seed)
    msg = t()
    rows = []
    for _ in range(n):
        vals = [_rand_out_value(rng, f) for f in o.fields if not f.void]
        for f, v in zip([f for f in o.fields if not f.void], vals):
            setattr(msg, f.name, v)
        rows.append((vals, bytes(bytes_from_bits(msg._pack(tao=True))).hex()))
    return rows


def _unpack(t, payload_hex):
    m = t()
    m._unpack(bits_from_bytes(bytes.fromhex(payload_hex)), True)
    return m


@pytest.mark.parametrize("output_index", range(2))
def test_encoders_match_dronecan(model, output_index):
    assert len(model.outputs) == 2, "one parametrize case per output"
    o = model.outputs[output_index]
    dc = _dsdl()
    t = dc.TYPENAMES[o.type_name]
    parts = 4 * (os.cpu_count() or 1)
    rows = _parallel(_output_batch, [(output_index, n, 5000 + 100 * output_index + k)
                                     for k, n in enumerate(_chunks(SAMPLES, parts))])
    fields = [f for f in o.fields if not f.void]
    # C encodes: the very bytes dronecan packs from the same values
    got = _harness("encode", [" ".join([o.name] + [str(v) for v in vals]) for vals, _ in rows])
    for (vals, want), have in zip(rows, got):
        assert have == want, f"{o.name} {vals}: C {have} != dronecan {want}"
    # dronecan decodes C's bytes to the values (a sample: its decoding is the slow part)
    for (vals, _), have in list(zip(rows, got))[:2000]:
        m = _unpack(t, have)
        assert [int(getattr(m, f.name)) for f in fields] == [int(v) for v in vals]
    # C decodes dronecan's bytes to the values
    back = _harness("decode-out", [f"{o.name} {want}" for _, want in rows])
    for (vals, _), line in zip(rows, back):
        st, *vs = line.split()
        assert st == "0" and [int(v) for v in vs] == [int(v) for v in vals], (vals, line)


# --- the transport ----------------------------------------------------------------------
def _transfer_batch(args):
    n, seed = args
    dc = _dsdl()
    rng = random.Random(seed)
    t = dc.TYPENAMES["uavcan.equipment.gnss.Fix2"]
    msg = t()
    out = []
    for k in range(n):
        _fill(rng, msg, t)
        src = rng.randint(1, 127)
        while src == OUR_NODE:
            src = rng.randint(1, 127)
        tr = dc.transport.Transfer(payload=msg, source_node_id=src, transfer_id=rng.randint(0, 31),
                                   transfer_priority=rng.randint(0, 31))
        out.append((src, tr.transfer_id, bytes(tr.payload).hex(),
                    [(f.message_id, bytes(f.bytes).hex()) for f in tr.to_frames()]))
    return out


def test_transport_reassembles_dronecan_frames():
    """Fix2 transfers (up to 32 frames) from four sources at once, interleaved frame by frame."""
    rows = _parallel(_transfer_batch, [(n, 9000 + k) for k, n in enumerate(_chunks(TRANSFERS, 8))])
    assert any(len(fr) > 20 for *_, fr in rows) and all(len(fr) > 1 for *_, fr in rows)
    lines, expect = [], []
    rng = random.Random(3)
    for start in range(0, len(rows), 4):
        group = [r for r in rows[start:start + 4]]
        srcs = [g[0] for g in group]
        if len(set(srcs)) != len(srcs):      # one transfer per source at a time
            group = [g for k, g in enumerate(group) if g[0] not in srcs[:k]]
        queues = [list(g[3]) for g in group]
        while any(queues):
            q = rng.choice([q for q in queues if q])
            cid, data = q.pop(0)
            lines.append(f"{cid:08x} {data}")
        expect += [(1063, g[0], g[1], g[2]) for g in group]
    got = _harness("rx", lines, str(OUR_NODE))
    assert got[-1] == "R" + " 0" * 12, got[-1]
    transfers = sorted(tuple(int(x) if i < 3 else x for i, x in enumerate(line.split()[1:])) for line in got[:-1])
    assert transfers == sorted(expect)


def test_dronecan_decodes_transport_frames(model):
    """Transfers the C transport split, checked by dronecan's reassembly (CRC, toggles, tail)."""
    dc = _dsdl()
    rng = random.Random(11)
    types = [dc.TYPENAMES["uavcan.equipment.gnss.Fix2"], dc.TYPENAMES["uavcan.equipment.esc.RawCommand"]] + \
        [dc.TYPENAMES[o.type_name] for o in model.outputs]
    seeds = {t[0]: t[2] for t in model.rx_types}
    seeds.update({o.type_id: o.crc_seed for o in model.outputs})
    cases, lines = [], []
    for k in range(max(500, TRANSFERS // 4)):
        t = types[k % len(types)]
        m = t()
        _fill(rng, m, t)
        payload = bytes(bytes_from_bits(m._pack(tao=True)))
        src, tid, prio = rng.randint(1, 127), rng.randint(0, 31), rng.randint(0, 31)
        cases.append((t, src, tid, prio, payload))
        lines.append(f"{t.default_dtid} {src} {tid} {seeds[t.default_dtid]} {prio} {payload.hex() or '-'}")
    got = _harness("tx", lines)
    for (t, src, tid, prio, payload), line in zip(cases, got):
        parts = line.split()
        frames = [dc.transport.Frame(int(parts[i], 16), bytes.fromhex(parts[i + 1])) for i in range(0, len(parts), 2)]
        tr = dc.transport.Transfer()
        tr.from_frames(frames)          # raises on a bad CRC, toggle or tail byte
        assert bytes(bytes_from_bits(tr.payload._pack(tao=True))) == payload
        assert (tr.source_node_id, tr.transfer_id, tr.transfer_priority, tr.data_type_id) == \
            (src, tid, prio, t.default_dtid)
