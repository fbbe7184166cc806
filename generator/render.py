"""Renders the checked model into file texts (pure), and writes them all-or-nothing."""
import os
import shutil
import struct
import tempfile

import jinja2

from . import CORE_ABI, VERSION, promela
from . import docs, dronecan, paramproto
from .compile import c_float
from .frames import SOURCES as FRAME_SOURCES, template_context as frames_context

TEMPLATES = os.path.join(os.path.dirname(__file__), "templates")


def _c_f32(v):
    """A C float literal of v rounded to float32 first: the literal is then that float32
    value's shortest double repr, which the compiler cannot round to a neighbour (a double's
    repr rounded straight to float could land on the other side of a float tie)."""
    return c_float(struct.unpack("<f", struct.pack("<f", float(v)))[0])


def _at(where):
    return f"{where[0]}:{where[1]}" if where else "?"


def _cstr(text):
    """The body of a C string literal that holds exactly text: no quote or backslash
    ends or escapes it, no line break splits it, no trigraph (??/ and friends, live in
    C11) rewrites it."""
    out = []
    for c in str(text):
        if c in '"\\':
            out.append("\\" + c)
        elif c == "?" and out and out[-1] == "?":
            out.append("\\?")
        elif ord(c) < 0x20 or ord(c) == 0x7f:
            out.append(f"\\{ord(c):03o}")
        else:
            out.append(c)
    return "".join(out)


def one_line(text):
    """Text for a one-line comment (C, DOT): line breaks and control characters become
    blanks, so that nothing after them leaves the comment."""
    return "".join(" " if ord(c) < 0x20 or ord(c) == 0x7f or c in "\u2028\u2029\x85" else c for c in str(text))


def _ccomment(text):
    """Text inside /* ... */ that cannot end the comment, open a nested one (-Wcomment),
    form a trigraph or splice a line."""
    t = one_line(text)
    while "*/" in t or "/*" in t or "??" in t:
        t = t.replace("*/", "* /").replace("/*", "/ *").replace("??", "? ?")
    return t.rstrip("\\")


_ENV = []


def environment():
    """One environment per process, its compiled templates kept in jinja2's per-user cache
    folder (checked against each template's source): compiling the templates was most of a
    generator run, and the tests run the generator hundreds of times. The output does not
    depend on the cache."""
    if _ENV:
        return _ENV[0]
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True,
                             undefined=jinja2.StrictUndefined, autoescape=False,
                             bytecode_cache=_bytecode_cache())
    env.filters.update(g=lambda v: f"{v:g}", cf=c_float, dbl=lambda v: repr(float(v)), f32=_c_f32, at=_at, cstr=_cstr, cc=_ccomment, line=one_line,
                       regex_omit=lambda name: f"defined(LANDD_OMIT_VEHICLE_{name})")
    _ENV.append(env)
    return env


def _bytecode_cache():
    """jinja2's cache in its own safe per-user temporary folder; none where that cannot be
    made (a read-only or foreign-owned temporary folder): slower, same output."""
    try:
        return jinja2.FileSystemBytecodeCache()
    except (OSError, RuntimeError):
        return None


_RT_KIND = {"condition": "CONDITION", "timer": "TIMER", "state": "TIMER", "hold": "HOLD"}


class _Fn:
    def __init__(self, key):
        self.key = key
        self.same_as = None  # another element's function with the same body: this one is not emitted


class _Segment:
    """The conditions and holds up to a timer (run as one generated function), and that timer."""
    def __init__(self, index):
        self.name = f"segment_{index}"
        self.elements = []
        self.timer = None


def _guarded(c, needs, on_lost):
    """The C value of a flag expression that takes on_lost when a signal it needs is lost."""
    return c if needs == "0u" else f"(OK({needs}) ? {c} : {on_lost})"


def _vehicle_view(v):
    """Adds what the tables need: the segments and their C, the dwell functions, the report bits."""
    initial = 0
    segments = [_Segment(0)]
    for el in v.elements:
        el.rt_kind = _RT_KIND[el.kind]
        on_lost = "true" if el.fields.get("on_lost") else "false"
        el.fns = []
        if el.kind == "condition":
            value = _guarded(el.c["expr"], el.needs["expr"], on_lost)
            if "only_if" in el.fields:   # a condition that does not apply holds
                applies = el.c["only_if"]
                if el.needs["only_if"] != "0u":
                    applies = f"(!OK({el.needs['only_if']}) || {applies})"
                value = f"(!({applies}) || {value})"
            el.rt_value = value
            segments[-1].elements.append(el)
        elif el.kind in ("timer", "state"):
            el.rt_request = _guarded(el.c["set"], el.needs["set"], on_lost)
            el.fns = [_Fn("rise"), _Fn("fall")]
            el.rt_rise, el.rt_fall = f"{el.name}_rise", f"{el.name}_fall"
            if el.fields.get("initial"):
                initial |= 1 << el.flag
            segments[-1].timer = el
            segments.append(_Segment(len(segments)))
        else:
            needs = [m for m in dict.fromkeys((el.needs["when"], el.needs["value"]))
                     if m != "0u" and f"OK({m})" != el.c["when"]]   # `when: ok(x)` checks x itself
            el.rt_when = " && ".join([f"OK({m})" for m in needs] + [f"({el.c['when']})"])
            segments[-1].elements.append(el)
    if not segments[-1].elements and len(segments) > 1:
        segments.pop()
    _share_functions(v)
    v.segments = segments
    v.initial_flags = f"(landd_flags_t)0x{initial:016x}ULL"
    v.state_flags = [el for el in v.elements if el.state_bit >= 0]
    v.report_flags = [el for el in v.elements if el.report_bit >= 0]
    return v


def _share_functions(v):
    """Dwell functions with the same body (dwells of 0, the stage dwell every stage uses) are
    emitted once and the segment table points every user at the first: the same code, less
    flash."""
    first = {}
    for el in v.elements:
        for fn in el.fns:
            name = f"{el.name}_{fn.key}"
            owner = first.setdefault(el.c[fn.key], name)
            if owner != name:
                fn.same_as = owner
                setattr(el, f"rt_{fn.key}", owner)


def limits(spec):
    """The capacity limits of runtime/core/landd.h fitted to the spec: its counts, and the
    largest vehicle's (each at least 1: the core declares an array of each)."""
    def most(attr):
        return max([getattr(v, attr) for v in spec.vehicles] + [1])
    return [("PARAMS", max(len(spec.params), 1), "parameters"),
            ("SIGNALS", max(len(spec.signals), 1), "input signals"),
            ("GROUPS", max(len(spec.groups), 1), "input groups"),
            ("FLAGS", most("n_flags"), "conditions and timers of the largest vehicle"),
            ("TIMERS", most("n_timers"), "timers of the largest vehicle"),
            ("HOLDS", most("n_holds"), "holds of the largest vehicle")]


def version_parts(version):
    """"1.2.3" -> (1, 2): the leading digits of the first two parts, each at most 255 (a
    DroneCAN software version's uint8 fields), 0 where a part has none."""
    parts = [0, 0]
    for i, text in enumerate(version.split(".")[:2]):
        digits = len(text) - len(text.lstrip("0123456789"))
        parts[i] = min(int(text[:digits]), 255) if digits else 0
        if digits < len(text):
            break            # a part that goes on past its digits ends the version
    return tuple(parts)


def render(spec):
    """Returns {relative file name: text}; no file is touched."""
    env = environment()
    common = dict(version=VERSION, version_parts=version_parts(VERSION), abi=CORE_ABI, spec=spec)
    for r in spec.rules:
        r.check_text = _source_text(r)
    files = {}
    frames_ctx = frames_context(spec)
    docs_ctx = docs.template_context(spec)
    files["landd_limits.h"] = env.get_template("landd_limits.h.j2").render(
        sources=["spec/inputs.yaml", "spec/params.yaml"] + [os.path.join("spec", v.file) for v in spec.vehicles],
        limits=limits(spec), **common)
    files["landd_gen.h"] = env.get_template("landd_gen.h.j2").render(
        sources=["spec/landd.yaml", "spec/params.yaml", "spec/inputs.yaml"], **common)
    files["landd_spec.c"] = env.get_template("landd_spec.c.j2").render(
        sources=["spec/landd.yaml", "spec/params.yaml", "spec/inputs.yaml"], **common)
    for v in spec.vehicles:
        files[f"landd_vehicle_{v.name}.c"] = env.get_template("vehicle.c.j2").render(
            sources=[os.path.join("spec", v.file)], v=_vehicle_view(v), P=f"LANDD_{v.name.upper()}", **common)
    for v in spec.vehicles:
        model = promela.build(spec, v)
        files[f"landd_{v.name}.pml"] = env.get_template("model.pml.j2").render(
            sources=[os.path.join("spec", v.file)], v=v, m=model,
            has_disarm={"disarm_request", "landed"} <= model["has"], **common)
    # CAN frames (spec/frames.yaml, generator/frames.py); the dissector decodes the DroneCAN
    # bindings' messages too (generator/dronecan.py lua_context)
    dc_lua = dronecan.lua_context(spec.dronecan, spec.groups, [getattr(c, "name", c) for c in spec.conditions]) \
        if spec.dronecan is not None else None
    dc_sources = [dronecan.SOURCE, "dsdl/"] if spec.dronecan is not None else []
    for name, template in (("landd_frames.h", "landd_frames.h.j2"), ("landd_frames.c", "landd_frames.c.j2"),
                           ("landd.dbc", "landd.dbc.j2"), ("frames.md", "frames.md.j2"),
                           ("landd.lua", "landd.lua.j2")):
        extra = dict(sources=list(FRAME_SOURCES) + dc_sources, dc_lua=dc_lua) if name == "landd.lua" else \
            dict(sources=list(FRAME_SOURCES))
        files[name] = env.get_template(template).render(has_dronecan=spec.dronecan is not None, **extra,
                                                        **frames_ctx, **common)
    # Documentation: parameter reference and one state diagram per vehicle (generator/docs.py)
    files["params.md"] = env.get_template("params.md.j2").render(
        sources=["spec/params.yaml"] + [os.path.join("spec", v.file) for v in spec.vehicles],
        **docs_ctx, **common)
    if spec.param_protocol is not None:      # spec/frames.yaml param_protocol (generator/paramproto.py)
        pp = dict(pp=spec.param_protocol, dlc=paramproto.DLC, sources=["spec/frames.yaml", "spec/params.yaml"])
        files["landd_param_proto.h"] = env.get_template("landd_param_proto.h.j2").render(**pp, **common)
        files["landd_params.dbc"] = env.get_template("landd_params.dbc.j2").render(**pp, **common)
    if spec.dronecan is not None:            # spec/dronecan.yaml (generator/dronecan.py)
        dc = dict(sources=[dronecan.SOURCE, "spec/inputs.yaml", "dsdl/"], **dronecan.template_context(spec.dronecan))
        for name in ("landd_dronecan.h", "landd_dronecan.c"):
            files[name] = env.get_template(name + ".j2").render(**dc, **common)
    for v in spec.vehicles:
        files[f"landd_{v.name}.dot"] = env.get_template("state_diagram.dot.j2").render(
            sources=[os.path.join("spec", v.file)], v=v, **docs_ctx, **common)
    return files


def _source_text(rule):
    return rule.text


def differences(files, out_dir):
    """Names of files that would change (added, changed or removed) if files were written."""
    present = set(os.listdir(out_dir)) if os.path.isdir(out_dir) else set()
    changed = sorted(n for n in files if n not in present or _read(os.path.join(out_dir, n)) != files[n])
    removed = sorted(present - set(files))
    return changed + removed


def _read(path):
    try:
        with open(path, encoding="utf-8", newline="") as f:
            return f.read()
    except (OSError, UnicodeDecodeError):
        return None


def write_all(files, out_dir):
    """Replaces out_dir by exactly `files`, or leaves it untouched on any failure."""
    if not differences(files, out_dir):
        return False
    parent = os.path.dirname(os.path.abspath(out_dir))
    base = os.path.basename(os.path.abspath(out_dir))
    old = os.path.join(parent, f".{base}.old")
    if os.path.isdir(old):
        shutil.rmtree(old)
    tmp = tempfile.mkdtemp(prefix=f".{base}.new-", dir=parent)
    try:
        for name, text in files.items():
            with open(os.path.join(tmp, name), "w", encoding="utf-8", newline="") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
        os.chmod(tmp, 0o755)
        if os.path.isdir(out_dir):
            os.rename(out_dir, old)
        os.rename(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if os.path.isdir(old) and not os.path.isdir(out_dir):
            os.rename(old, out_dir)
        raise
    shutil.rmtree(old, ignore_errors=True)
    return True
