"""The settings every log of a run shares, and the part of the cache key they make.

A stored row is reused only when the log, the spec tree, the DBC, the harness binary, the
params files (--against FILE, --params FILE, the .params beside a log), the converter's source and the conversion options are all the
same as when it was made (worker.cache_key adds the log itself)."""
import hashlib
import os

from .. import px4log
from . import worker

OPTIONS = ("cadence", "hz", "interp", "no_png", "param_assign", "params", "transport")


def _hash_file(h, path):
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)


def _hash_tree(h, root):
    for d, dirs, files in os.walk(root):
        dirs.sort()
        for f in sorted(files):
            p = os.path.join(d, f)
            h.update(os.path.relpath(p, root).encode() + b"\0")
            _hash_file(h, p)
            h.update(b"\0")


def converter_files():
    """The conversion's and the row's code: a change to either makes old rows stale."""
    here = os.path.dirname(px4log.__file__)
    files = sorted(os.path.join(here, f) for f in os.listdir(here) if f.endswith(".py"))
    return files + [worker.__file__, os.path.join(os.path.dirname(here), "codec.py"),
                    os.path.join(os.path.dirname(here), "candump.py")]


def static_key(s):
    h = hashlib.sha256()
    for label, path in (("spec", s["spec"]),):
        h.update(label.encode())
        _hash_tree(h, path)
    for label, path in (("dbc", s["dbc"]), ("harness", s["replay"])):
        h.update(label.encode())
        _hash_file(h, path)
    for p in converter_files():
        h.update(os.path.basename(p).encode())
        _hash_file(h, p)
    h.update(repr([(k, s.get(k)) for k in OPTIONS]).encode())
    return h.hexdigest()


def make(out, replay, dbc, spec, cadence=None, hz=None, interp=None, no_png=False, timeout=300.0,
         params_file=None, resume=True, params=None, transport="classic"):
    """params: whose parameter values go over each log's own, as the sequential path's
    --params: None, the .params beside each log (when there is one); "log", none; a FILE, its
    values for every log. A params file's content is in each row's key (worker.cache_key)."""
    s = {"out": os.path.abspath(out), "replay": os.path.abspath(replay), "dbc": os.path.abspath(dbc),
         "spec": os.path.abspath(spec), "cadence": cadence, "hz": hz, "interp": interp, "no_png": bool(no_png), "transport": transport or "classic",
         "timeout": float(timeout) if timeout else None, "resume": resume,
         "param_assign": worker.read_params_override(params_file) if params_file else [],
         "params": params if params in (None, "log") else os.path.abspath(params)}
    # the timeout only bounds the run (OPTIONS leaves it out): a row made under another is as good
    s["static_key"] = static_key(s)
    return s
