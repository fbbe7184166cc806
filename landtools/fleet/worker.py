"""The work on one log, as a function that never raises: replay_one(log_path, settings) -> row.

A row is a plain dict (JSON and pickle safe, so the same function runs in a forked local
worker or on a Dask worker): the log's conversion facts, the offline comparison with PX4's
vehicle_land_detected, our transitions (landed, disarm request...), the PNG, the cache key,
or {"error": "<one line>"} when any step failed. Results are also stored as
OUT/logs/<name>/row.json (names.folder); a later run whose key for the log is the same reuses
that row, when it is whole (a row damaged since is replayed again).
"""
import hashlib
import json
import os
import subprocess
import time

from .. import outfile
from . import names

# Our tracks kept per row: what a regression compares (landed and disarm timelines) and the
# states the table shows.
TIMELINE_STATES = ("landed", "maybe_landed", "ground_contact", "freefall", "disarm_request")
ROW_VERSION = 1   # bump when the row's layout changes: old cached rows are then replayed

_ENCODERS = {}    # (dbc, spec) -> frames.Encoders, once per worker process


def log_name(path):
    """A log given by itself is named by its file name, less the extension."""
    return names.find([path])[0][0]


def one_line(e):
    text = f"{type(e).__name__}: {e}" if not isinstance(e, str) else e
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return (lines[0] if lines else type(e).__name__)[:300]


def file_key(path):
    """size, mtime and content hash of a log: touching a file replays it again."""
    st = os.stat(path)
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return f"{st.st_size}:{st.st_mtime_ns}:{h.hexdigest()}"


def params_used(path, settings):
    """The .params file whose values go over the log's own (settings.make's params), or None."""
    mode = settings.get("params")
    if mode == "log":
        return None
    if mode is not None:
        return mode
    beside = os.path.splitext(path)[0] + ".params"
    return beside if os.path.isfile(beside) else None


def cache_key(path, settings):
    used = params_used(path, settings)
    extra = f"|params:{used}:{file_key(used)}" if used else ""
    return hashlib.sha256(f"{ROW_VERSION}|{settings['static_key']}|{file_key(path)}{extra}".encode()).hexdigest()


def read_params_override(path):
    """NAME=VALUE strings from a params file: QGC's 'vehicle component NAME VALUE type' lines
    (what the harness and landd --params read), or 'NAME VALUE' / 'NAME=VALUE' lines."""
    out = []
    with open(path) as f:
        for ln in f:
            ln = ln.split("#", 1)[0].strip()
            if not ln:
                continue
            if "=" in ln:
                name, value = (x.strip() for x in ln.split("=", 1))
            else:
                cells = ln.split()
                if len(cells) >= 5:
                    name, value = cells[2], cells[3]
                elif len(cells) == 2:
                    name, value = cells
                else:
                    raise ValueError(f"{path}: cannot read the line {ln!r}")
            out.append(f"{name}={value}")
    return out


def _encoders(settings):
    from ..codec import Codec
    from .. import spec as landspec
    from ..px4log import frames
    k = (settings["dbc"], settings["spec"])
    if k not in _ENCODERS:
        _ENCODERS[k] = frames.Encoders(Codec(landspec.load(settings["dbc"], settings["spec"])))
    return _ENCODERS[k]


def _replay(path, settings, d, row):
    from .. import candump
    from ..px4log import agreement, convert, params
    from ..px4log.ulog import Log
    try:
        L = Log(path)
    except Exception as e:   # pyulog raises whatever a damaged file makes it raise
        raise RuntimeError(f"not a readable ULog: {one_line(str(e))}")
    if L.topic("vehicle_land_detected") is None:
        raise RuntimeError("no vehicle_land_detected: nothing to compare with")
    enc = _encoders(settings)
    conv = convert.convert(L, cadence=settings.get("cadence"), fixed_hz=settings.get("hz"), encoders=enc,
                           preroll_s=2.0, interp=settings.get("interp"), transport=settings.get("transport", "classic"))
    values = dict(conv.params)
    used = params_used(path, settings)
    if used:
        try:
            over, _ = params.read_qgc(used, enc.codec.spec.params)
        except params.ParamsFileError as e:
            raise RuntimeError(f"parameters: {one_line(str(e))}")
        except OSError as e:
            raise RuntimeError(f"parameters: {used}: {e.strerror or e}")
        values.update(over)
        conv.notes.append(f"parameters: the log's own, with those of {used} over them")
        row["params_file"] = used
    from ..px4log import dronecan_bridge
    given, how, extra = dronecan_bridge.harness_inputs(conv, enc, settings["replay"])
    if how:
        conv.notes.append(how)
        candump.write_file(os.path.join(d, "inputs-dronecan.log"), conv.frames)
    row["meta"] = conv.meta()
    candump.write_file(os.path.join(d, "inputs.log"), given)
    conv.write_meta(os.path.join(d, "inputs.json"))
    params.write_qgc(os.path.join(d, "inputs.params"), values, enc.codec.spec.params)
    out = os.path.join(d, "offline.log")
    cmd = [settings["replay"], "--vehicle", conv.profile.vehicle, "--params", os.path.join(d, "inputs.params")] + extra
    for a in settings.get("param_assign") or ():   # a params file's values over the log's
        cmd += ["--param", a]
    cmd += ["-o", out, os.path.join(d, "inputs.log")]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=settings.get("timeout"))
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"timed out: the harness ran over {settings.get('timeout')} s")
    if r.returncode != 0:
        raise RuntimeError(f"offline harness failed ({r.returncode}): {one_line(r.stderr or r.stdout or '')}")
    from ..px4log.frames import read_data_frames
    mine = read_data_frames(out)
    have = {sg.name for sg in enc.codec.msg["land_state"].signals}
    states = tuple(s for s in TIMELINE_STATES if s in have)
    tracks = agreement.our_tracks(mine, enc.codec, states=states)
    t1 = int(conv.grid.t[-1])
    res = agreement.compare(L, tracks, t0=conv.grid.start_us, t1=t1, name=L.name)
    row["offline"] = res.as_dict()
    row["timeline"] = {s: [[int(t), int(v)] for t, v in tracks[s].changes(res.t0, res.t1)] for s in states}
    if not settings.get("no_png"):
        png = os.path.join(d, "timeline.png")
        agreement.plot(L, {s: tracks[s] for s in agreement.STATES if s in tracks}, res, png)
        row["png"] = png


def _is_list_of(x, kind, n=None):
    return isinstance(x, list) and all(isinstance(v, kind) and (n is None or len(v) == n) for v in x)


def _whole(old, name, key):
    """Whether a stored row is one replay_one made for this log under these settings, in
    the layout the table, the page and a regression read: a row edited, cut or replaced
    since (null, a list, a field of another type) is not reused but replayed again."""
    if not isinstance(old, dict) or old.get("key") != key or old.get("name") != name or old.get("timed_out"):
        return False
    if "error" in old:
        return isinstance(old["error"], str)
    num = (int, float)
    offline, timeline = old.get("offline"), old.get("timeline")
    if not isinstance(old.get("meta"), dict) or not isinstance(offline, dict) or not isinstance(timeline, dict):
        return False
    if not all(_is_list_of(v, list, 2) and all(_is_list_of(p, int) for p in v) for v in timeline.values()):
        return False
    states = offline.get("states")
    if not isinstance(states, dict) or not all(isinstance(v, dict) for v in states.values()):
        return False
    ld = states.get("landed")
    if ld is not None and not (isinstance(ld.get("agree"), num) and _is_list_of(ld.get("px4_transitions"), list)
                               and _is_list_of(ld.get("our_transitions"), list)
                               and _is_list_of(ld.get("matched"), dict)
                               and all(isinstance(m.get("offset_ms"), num) for m in ld["matched"])):
        return False
    return old.get("png") is None or (isinstance(old["png"], str) and os.path.isfile(old["png"]))


def replay_one(log_path, settings, name=None):
    """Replay one log (or reuse its stored row); never raises. name: the log's name in the
    run (names.find: its path below the folder given), by default its file name."""
    t_start = time.monotonic()
    name = name if name is not None else log_name(log_path)
    row = {"name": name, "log": os.path.abspath(log_path)}
    d = names.folder(settings["out"], name)
    try:
        row["key"] = key = cache_key(log_path, settings)
        stored = os.path.join(d, "row.json")
        if settings.get("resume", True) and os.path.exists(stored):
            try:
                with open(stored) as f:
                    old = json.load(f)
                if _whole(old, name, key):
                    old["reused"] = True
                    return old
            except (OSError, ValueError):
                pass   # a row cut short by a kill: replay the log again
        os.makedirs(d, exist_ok=True)
        _replay(log_path, settings, d, row)
    except Exception as e:
        # RuntimeError carries our own reason; anything else is named by its type
        row["error"] = one_line(str(e)) if isinstance(e, RuntimeError) else one_line(e)
    row["reused"] = False
    row["seconds"] = round(time.monotonic() - t_start, 3)
    store(row, settings)
    return row


def store(row, settings):
    """OUT/logs/<name>/row.json, written whole (a rename) so that a killed run leaves no half row."""
    d = names.folder(settings["out"], row["name"])
    try:
        os.makedirs(d, exist_ok=True)
        with outfile.replaced(os.path.join(d, "row.json")) as f:
            json.dump(row, f, indent=1, sort_keys=True)
    except OSError:
        pass   # the row still goes back to the run; only its reuse is lost
