"""The generated DroneCAN codecs (gen/landd_dronecan.c) and the transport
(runtime/dronecan/) byte for byte against the dronecan package, an implementation that is
not the project's:

- every input binding: random messages of its type packed by dronecan, decoded by the C
  decoder; each signal must be what the binding makes of dronecan's own view of the
  fields (its float16 decoding included), bit for bit, NaN where "not available". The
  message object is built once per worker and each sample draws new bit patterns into its
  value objects (_filler): dronecan's setters would round a float to float16 at 60 us a
  value, and random patterns reach what they never make (NaN payloads, every subnormal);
- every output: random values encoded by the C encoder must be the bytes dronecan packs
  from the same values, and decode (dronecan) to them; dronecan's bytes decode (C) to them;
- the transport: transfers split into frames by dronecan (multi-frame, interleaved from
  several sources, transfer IDs wrapping) reassembled by the C transport, and transfers
  the C transport split decoded by dronecan's (which checks the CRC and toggles).

DRONECAN_SAMPLES (default 100000) messages of each type; DRONECAN_HARNESS names the C
harness (make test-dronecan builds it). The packing runs on every core, one worker pool
for the module."""
import functools
import math
import os
import random
import struct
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


@functools.lru_cache(maxsize=None)
def _model():
    """The spec's DroneCAN bindings, loaded once per process (half a second each time)."""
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


def _bits_source(t):
    """Random bit patterns of one primitive, as dronecan's value objects hold them: any pattern
    the field can carry (float16: all 65536, NaN payloads and subnormals included, which
    dronecan's own setter never makes); float32 half uniform bits, half _rand_float's values."""
    n = t.bitlen
    fmt = f"0{n}b"
    if t.kind == PrimitiveType.KIND_FLOAT and n == 32:
        def f32(rng):
            if rng.random() < 0.5:
                return format(rng.getrandbits(32), fmt)
            return format(struct.unpack("<I", struct.pack("<f", _rand_float(rng, 32)))[0], fmt)
        return f32
    if t.kind == PrimitiveType.KIND_FLOAT and n not in (16, 64):
        raise ValueError(f"float{n}")
    return lambda rng: format(rng.getrandbits(n), fmt)


def _filler(obj):
    """fill(rng) that gives the dronecan message object `obj` random contents for the next
    sample: its value objects (and a pool of items per variable array) are built once by
    dronecan and only their bits change, a random length per variable array. dronecan still
    packs every sample (its layout: bit order, array lengths, tail-array optimisation) and its
    getters still read every bound field (its float16/float32/integer decoding)."""
    from dronecan.transport import ArrayValue, CompoundValue, PrimitiveValue, VoidValue
    prims, dyn = [], []

    def walk(v):
        if isinstance(v, PrimitiveValue):
            prims.append((v, _bits_source(v._type)))
        elif isinstance(v, CompoundValue):
            assert not v._is_union, f"{v._type.full_name}: unions are not filled"
            for f in v._fields.values():
                walk(f)
        elif isinstance(v, ArrayValue):
            if v._type.mode == ArrayType.MODE_STATIC:
                for item in v._ArrayValue__items:
                    walk(item)
            else:
                pool = [v.new_item() for _ in range(v._type.max_size)]
                sub = [_filler(item) if isinstance(item, CompoundValue) else None for item in pool]
                src = None if isinstance(pool[0], CompoundValue) else _bits_source(pool[0]._type)
                dyn.append((v, pool, sub, src))
        else:
            assert isinstance(v, VoidValue), type(v)

    walk(obj)

    def fill(rng):
        for v, src in prims:
            v._bits = src(rng)
        for arr, pool, sub, src in dyn:
            n = rng.randint(0, len(pool))
            for k in range(n):
                if src is None:
                    sub[k](rng)
                else:
                    pool[k]._bits = src(rng)
            arr._ArrayValue__items = pool[:n]
    return fill


@functools.lru_cache(maxsize=None)
def _path(path):
    """A binding's field path ("ned_velocity[2]", "a.b") as (name, index or None) steps."""
    steps = []
    for part in path.split("."):
        name, _, idx = part.partition("[")
        steps.append((name, int(idx[:-1]) if idx else None))
    return tuple(steps)


def _get(obj, path):
    """dronecan's view of a field: (value, present)."""
    for name, i in _path(path):
        obj = getattr(obj, name)
        if i is not None:
            if i >= len(obj):
                return None, False
            obj = obj[i]
    return obj, True


def _hex(bits):
    """bytes_from_bits(bits).hex(): dronecan's bit string, zero-padded to whole bytes, first bit
    most significant, in one int() where dronecan calls int() per byte (a fifth of a Fix2's
    packing time; test_hex_is_dronecans_bytes_from_bits holds the two equal)."""
    n = (len(bits) + 7) // 8
    return (int(bits, 2) << (8 * n - len(bits))).to_bytes(n, "big").hex() if n else ""


def test_hex_is_dronecans_bytes_from_bits():
    rng = random.Random(5)
    for k in range(3000):
        bits = "".join(rng.choice("01") for _ in range(k % 300))
        assert _hex(bits) == bytes_from_bits(bits).hex(), bits


def _f32_bits(x):
    with np.errstate(over="ignore", invalid="ignore"):
        return int(np.array([x], dtype=np.float64).astype(np.float32).view(np.uint32)[0])


NAN = None      # expected "not available"


def _f32_array(raws):
    """Fields' values as the C reads them: float16/32 exactly, an integer rounded once."""
    if all(isinstance(r, float) for r in raws):
        return np.array(raws, dtype=np.float64).astype(np.float32)
    if all(r < 2 ** 63 for r in raws):
        return np.array(raws, dtype=np.int64).astype(np.float32)
    return np.array(raws, dtype=np.uint64).astype(np.float32)


def _raw(o, msg):
    """What signal o needs of one message, read through dronecan's getters: None for "not
    available", else the field's value (a reduction: the values of its index range)."""
    if o.avail_field:
        a, _ = _get(msg, o.avail_field)
        if (int(a) in o.avail_in) == o.avail_negate:
            return None
    if o.how == "reduce":
        _, first, last = o.reduce
        arr = list(_get(msg, o.field)[0])[first:last + 1]
        return arr or None
    raw, present = _get(msg, o.field)
    if not present or (o.invalid and int(raw) in o.invalid):
        return None
    if o.how == "test":
        return 1.0 if int(raw) in o.test else 0.0
    return raw


def _scaled(x, o):
    """raw * scale + offset in float32, two roundings, as the generated C does it."""
    return (x * np.float32(o.scale)).astype(np.float32) + np.float32(o.offset)


def _reduce(rows, op):
    """The generated C's float32 reduction, element by element in its order, every row at once."""
    lens = np.array([len(r) for r in rows])
    width = int(lens.max())
    x = np.zeros((len(rows), width), dtype=np.float32)
    for k, r in enumerate(rows):
        x[k, :len(r)] = _f32_array(r)
    acc = np.zeros(len(rows), dtype=np.float32)
    for j in range(width):
        live = j < lens
        if op == "mean":
            acc = np.where(live, acc + x[:, j], acc)
        else:
            better = (x[:, j] < acc) if op == "min" else (x[:, j] > acc)
            acc = np.where(live & ((j == 0) | better), x[:, j], acc)
    if op == "mean":
        acc = acc / lens.astype(np.float32)
    return acc.astype(np.float32)


def expected(binding, raws):
    """What the binding makes of dronecan's fields, every sample at once: (float32 bits, "not
    available") arrays, one column per signal. raws[k]: signal k's _raw of each sample."""
    n = len(raws[0]) if raws else 0
    want = np.zeros((n, len(binding.signals)), dtype=np.uint32)
    nan = np.zeros((n, len(binding.signals)), dtype=bool)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for k, o in enumerate(binding.signals):
            if o.how == "absent":
                nan[:, k] = True
                continue
            if o.how == "const":
                want[:, k] = _f32_bits(o.const)
                continue
            col = raws[k]
            ok = np.array([r is not None for r in col], dtype=bool)
            v = np.full(n, np.nan, dtype=np.float32)
            if ok.any():
                live = [r for r in col if r is not None]
                if o.how == "reduce":
                    x = _reduce(live, o.reduce[0])
                else:
                    x = _f32_array(live)
                v[ok] = x if o.how == "test" else _scaled(x, o)
            nan[:, k] = np.isnan(v)
            want[:, k] = v.view(np.uint32)
    return want, nan


def _input_batch(args):
    """Hex payloads and, per binding index, dronecan's view of each signal's field(s), for n
    random messages of one type."""
    type_name, indexes, n, seed = args
    dc = _dsdl()
    model = _model()
    t = dc.TYPENAMES[type_name]
    rng = random.Random(seed)
    msg = t()
    fill = _filler(msg)
    sigs = [(i, k, o) for i in indexes for k, o in enumerate(model.inputs[i].signals)
            if o.how not in ("absent", "const")]
    payloads = []
    raws = {i: [[] for _ in model.inputs[i].signals] for i in indexes}
    for _ in range(n):
        fill(rng)
        payloads.append(_hex(msg._pack(tao=True)))
        for i, k, o in sigs:
            raws[i][k].append(_raw(o, msg))
    return payloads, raws


def _input_rows(type_name, indexes, total, seed0):
    """_input_batch over every core: payloads, {binding index: (want, nan)}."""
    model = _model()
    parts = _parallel_raw(_input_batch, [(type_name, indexes, n, seed0 + k)
                                        for k, n in enumerate(_chunks(total, 4 * (os.cpu_count() or 1)))])
    payloads = [p for ps, _ in parts for p in ps]
    exp = {}
    for i in indexes:
        cols = [[r for _, raws in parts for r in raws[i][k]] for k in range(len(model.inputs[i].signals))]
        exp[i] = expected(model.inputs[i], cols)
    return payloads, exp


_pool = []


def _parallel_raw(fn, jobs):
    """fn over jobs on every core, by one pool for the module: each worker loads the DSDL and
    the spec once (a second), not once per test."""
    if not _pool:
        _pool.append(ProcessPoolExecutor(max_workers=os.cpu_count() or 1))
    return list(_pool[0].map(fn, jobs))


def _parallel(fn, jobs):
    return [r for rows in _parallel_raw(fn, jobs) for r in rows]


@pytest.fixture(scope="module", autouse=True)
def _pool_closed():
    yield
    while _pool:
        _pool.pop().shutdown()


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


def _harness_words(mode, lines, width, *args):
    """The harness's answer to each line as `width` hex words after a "0" status, as an array;
    any other status fails with its line."""
    got = _harness(mode, lines, *args)
    assert len(got) == len(lines)
    bad = next((k for k, line in enumerate(got) if not line.startswith("0")), None)
    assert bad is None, f"status {got[bad]} for {lines[bad]}"
    words = " ".join(got).split()
    assert len(words) == len(lines) * (1 + width)
    return np.array([int(w, 16) for w in words], dtype=np.uint64).reshape(len(lines), 1 + width)[:, 1:] \
        .astype(np.uint32)


@pytest.mark.parametrize("type_index", range(6))
def test_decoders_match_dronecan(model, type_index):
    types = sorted(_input_types(model).items())
    if type_index >= len(types):
        assert type_index >= len(types) == len({b.type_name for b in model.inputs})
        return
    type_name, indexes = types[type_index]
    payloads, exp = _input_rows(type_name, indexes, SAMPLES, 1000 * type_index)
    assert len(payloads) == SAMPLES
    for i in indexes:
        b = model.inputs[i]
        have = _harness_words("decode", [f"{i} {p or '-'}" for p in payloads], len(b.signals))
        want, nan = exp[i]
        wrong = np.where(nan, ~np.isnan(have.view(np.float32)), have != want)
        if wrong.any():
            r, k = (int(x) for x in np.argwhere(wrong)[0])
            what = "not available" if nan[r, k] else f"{int(want[r, k]):08x}"
            pytest.fail(f"{b.name}.{b.signals[k].name}: {int(have[r, k]):08x}, expected {what}, for "
                        f"{payloads[r]} ({int(wrong.sum())} of {wrong.size} values wrong)")


def test_every_bound_type_is_covered(model):
    assert len(_input_types(model)) <= 6, "add parametrize cases to test_decoders_match_dronecan"
    assert {b.type_name for b in model.inputs} >= {
        "uavcan.equipment.gnss.Fix2", "uavcan.equipment.range_sensor.Measurement", "uavcan.equipment.esc.RawCommand",
        "uavcan.equipment.safety.ArmingStatus", "uavcan.equipment.ahrs.RawIMU"}


def test_truncated_payloads_are_refused(model):
    """Every payload cut short of a field a decoder needs is refused, never read past."""
    payloads, _ = _input_batch(("uavcan.equipment.gnss.Fix2", [], 50, 7))
    i = next(k for k, b in enumerate(model.inputs) if b.type_name == "uavcan.equipment.gnss.Fix2")
    need = 43   # through status: 264 + 96 + 8 bits
    lines = [f"{i} {p[:2 * k] or '-'}" for p in payloads for k in range(0, need)]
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
    """n random value sets of one output, each set through dronecan's setters and packed by it,
    and dronecan's decoding of the bytes it packed."""
    oi, n, seed = args
    dc = _dsdl()
    o = _model().outputs[oi]
    t = dc.TYPENAMES[o.type_name]
    rng = random.Random(seed)
    msg, back = t(), t()        # built once: dronecan's constructor is a quarter of the time
    fields = [f for f in o.fields if not f.void]
    rows = []
    for _ in range(n):
        vals = [_rand_out_value(rng, f) for f in fields]
        for f, v in zip(fields, vals):
            setattr(msg, f.name, v)
        payload = _hex(msg._pack(tao=True))
        back._unpack(bits_from_bytes(bytes.fromhex(payload)), True)
        rows.append((vals, payload, [int(getattr(back, f.name)) for f in fields]))
    return rows


@pytest.mark.parametrize("output_index", range(2))
def test_encoders_match_dronecan(model, output_index):
    assert len(model.outputs) == 2, "one parametrize case per output"
    o = model.outputs[output_index]
    rows = _parallel(_output_batch, [(output_index, n, 5000 + 100 * output_index + k)
                                     for k, n in enumerate(_chunks(SAMPLES, 4 * (os.cpu_count() or 1)))])
    assert len(rows) == SAMPLES
    # C encodes: the very bytes dronecan packs from the same values
    got = _harness("encode", [" ".join([o.name] + [str(v) for v in vals]) for vals, _, _ in rows])
    assert len(got) == len(rows)
    for (vals, want, _), have in zip(rows, got):
        assert have == want, f"{o.name} {vals}: C {have} != dronecan {want}"
    # dronecan decodes C's bytes (the bytes it packed, every one equal to C's above) to the values
    for vals, want, back in rows:
        assert back == [int(v) for v in vals], f"{o.name} {vals}: dronecan decodes {want} to {back}"
    # C decodes dronecan's bytes to the values
    back = _harness("decode-out", [f"{o.name} {want}" for _, want, _ in rows])
    assert len(back) == len(rows)
    for (vals, _, _), line in zip(rows, back):
        st, *vs = line.split()
        assert st == "0" and [int(v) for v in vs] == [int(v) for v in vals], (vals, line)


# --- the transport ----------------------------------------------------------------------
def _transfer_batch(args):
    n, seed = args
    dc = _dsdl()
    rng = random.Random(seed)
    t = dc.TYPENAMES["uavcan.equipment.gnss.Fix2"]
    msg = t()
    fill = _filler(msg)
    out = []
    for k in range(n):
        fill(rng)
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


def _tx_cases(args):
    """n random transfers of the types dronecan reassembles in the test below, packed by it."""
    n, seed = args
    dc = _dsdl()
    model = _model()
    rng = random.Random(seed)
    names = ["uavcan.equipment.gnss.Fix2", "uavcan.equipment.esc.RawCommand"] + [o.type_name for o in model.outputs]
    msgs = [dc.TYPENAMES[name]() for name in names]
    fills = [_filler(m) for m in msgs]
    out = []
    for k in range(n):
        j = k % len(names)
        fills[j](rng)
        payload = _hex(msgs[j]._pack(tao=True))
        out.append((names[j], rng.randint(1, 127), rng.randint(0, 31), rng.randint(0, 31), payload))
    return out


def _tx_check(cases):
    """dronecan's reassembly of the C transport's frames: the case, or the reason it failed."""
    dc = _dsdl()
    bad = []
    for (name, src, tid, prio, payload), line in cases:
        t = dc.TYPENAMES[name]
        parts = line.split()
        frames = [dc.transport.Frame(int(parts[i], 16), bytes.fromhex(parts[i + 1])) for i in range(0, len(parts), 2)]
        tr = dc.transport.Transfer()
        try:
            tr.from_frames(frames)          # raises on a bad CRC, toggle or tail byte
        except Exception as e:              # noqa: BLE001 (reported with its case)
            bad.append((name, src, tid, prio, payload, line, repr(e)))
            continue
        if bytes_from_bits(tr.payload._pack(tao=True)).hex() != payload or \
                (tr.source_node_id, tr.transfer_id, tr.transfer_priority, tr.data_type_id) != \
                (src, tid, prio, t.default_dtid):
            bad.append((name, src, tid, prio, payload, line, "differs"))
    return [bad]


def test_dronecan_decodes_transport_frames(model):
    """Transfers the C transport split, checked by dronecan's reassembly (CRC, toggles, tail)."""
    dc = _dsdl()
    seeds = {t[0]: t[2] for t in model.rx_types}
    seeds.update({o.type_id: o.crc_seed for o in model.outputs})
    n = max(500, TRANSFERS // 4)
    parts = 4 * (os.cpu_count() or 1)
    cases = _parallel(_tx_cases, [(k, 11 + j) for j, k in enumerate(_chunks(n, parts))])
    assert len(cases) == n
    dtid = {name: dc.TYPENAMES[name].default_dtid for name in {c[0] for c in cases}}
    lines = [f"{dtid[name]} {src} {tid} {seeds[dtid[name]]} {prio} {payload or '-'}"
             for name, src, tid, prio, payload in cases]
    got = _harness("tx", lines)
    assert len(got) == len(cases)
    pairs = list(zip(cases, got))
    bad = _parallel(_tx_check, [pairs[k::parts] for k in range(parts)])
    assert not any(bad), [b for b in bad if b][0][:1]
