"""The detector's parameters as a log recorded them (--params-from-log)."""
from .. import outfile, spec as landspec


def spec_params():
    """spec/params.yaml's parameters (landtools.spec)."""
    return landspec.load().params


def from_log(log, profile, spec=None):
    """{name: value} for every spec parameter the log holds, adjusted as that PX4 release
    adjusted them itself; and notes on what was missing or changed. spec: the parameters
    (landtools.spec.Spec.params), default the checkout's."""
    spec = spec or spec_params()
    p = log.params
    out, notes = {}, []
    for name, info in spec.items():
        if name in p:
            v = float(p[name])
            if v < info["min"] or v > info["max"]:
                notes.append(f"{name}={v:g} outside landd's range [{info['min']:g}, {info['max']:g}]: clamped")
                v = min(max(v, info["min"]), info["max"])
            out[name] = v
    # PX4 before 1.10 had no MPC_LAND_CRWL: the last landing stage descended at
    # MPC_LAND_SPEED. landd's rule MPC_LAND_CRWL > LNDMC_Z_VEL_MAX needs a value.
    if "MPC_LAND_CRWL" not in out and "MPC_LAND_SPEED" in p:
        out["MPC_LAND_CRWL"] = float(p["MPC_LAND_SPEED"])
        notes.append(f"MPC_LAND_CRWL not in this release: MPC_LAND_SPEED ({float(p['MPC_LAND_SPEED']):g}) used")
    # PX4 1.13+: LNDMC_Z_VEL_MAX is capped at min(MPC_LAND_CRWL, MPC_LAND_SPEED) / 1.2 (its
    # _update_params), so a log may carry a larger value than the detector used.
    v = log.version
    modern = v is None or v.at_least(1, 13)
    # (a VTOL's detector is the multicopter's: the same adjustments for its vehicles)
    if profile.vehicle in ("mc", "mc_px4v1_12", "vtol") and modern and "LNDMC_Z_VEL_MAX" in out and \
            "MPC_LAND_CRWL" in p and "MPC_LAND_SPEED" in p:
        cap = min(float(p["MPC_LAND_CRWL"]), float(p["MPC_LAND_SPEED"])) / 1.2
        if out["LNDMC_Z_VEL_MAX"] > cap + 1e-6:
            notes.append(f"LNDMC_Z_VEL_MAX {out['LNDMC_Z_VEL_MAX']:g} capped to {cap:g} as PX4 does")
            out["LNDMC_Z_VEL_MAX"] = cap
    # PX4 1.11-1.12: LNDMC_Z_VEL_MAX is capped at MPC_LAND_SPEED (1.11's _update_params).
    if profile.vehicle in ("mc_px4v1_11", "mc_px4v1_12", "vtol_px4v1_11") and not modern and "LNDMC_Z_VEL_MAX" in out and \
            "MPC_LAND_SPEED" in p and out["LNDMC_Z_VEL_MAX"] > float(p["MPC_LAND_SPEED"]):
        notes.append(f"LNDMC_Z_VEL_MAX {out['LNDMC_Z_VEL_MAX']:g} capped to MPC_LAND_SPEED as PX4 does")
        out["LNDMC_Z_VEL_MAX"] = float(p["MPC_LAND_SPEED"])
    # Those profiles do not read MPC_LAND_CRWL; landd's rule MPC_LAND_CRWL > LNDMC_Z_VEL_MAX
    # (for its own vehicles) still needs a value that keeps the set consistent.
    if profile.vehicle in ("mc_px4v1_9", "mc_px4v1_10", "mc_px4v1_11", "mc_px4v1_12", "vtol_px4v1_11") and \
            "LNDMC_Z_VEL_MAX" in out and \
            out.get("MPC_LAND_CRWL", 0.0) <= out["LNDMC_Z_VEL_MAX"]:
        crwl = min(out["LNDMC_Z_VEL_MAX"] + 0.05, spec["MPC_LAND_CRWL"]["max"])
        notes.append(f"MPC_LAND_CRWL {out.get('MPC_LAND_CRWL', float('nan')):g} -> {crwl:g} (not read by "
                     f"{profile.vehicle}; landd's rule wants it above LNDMC_Z_VEL_MAX)")
        out["MPC_LAND_CRWL"] = crwl
    changed = sorted({n for _, n, _ in log.param_changes if n in spec})
    if changed:
        notes.append(f"changed during the log (only the initial values are used): {', '.join(changed)}")
    return out, notes


# QGroundControl's parameter file (its "Save to file"; what landd --params reads and
# --save-params writes, runtime/linux/params_file.h): a header of comment lines, then one
# parameter a line, five tab-separated fields: vehicle id, component id, name, value,
# MAV_PARAM_TYPE (1-8 integers, 9 REAL32, 10 REAL64). QGC writes floats with 18 decimals
# (read back as the same float32), integers as integers.
MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9
CRC_TAG = "# landd-crc32 "
QGC_COLUMNS = "# Vehicle-Id Component-Id Name Value Type"


def qgc_header(stack, vehicle=None, version=None, vehicle_id=1):
    """QGC's own header lines (ParameterManager's): for Vehicle N, Stack, Vehicle, Version,
    then the column names; build/landd --save-params writes the same."""
    lines = [f"# Onboard parameters for Vehicle {vehicle_id}", "#", f"# Stack: {stack}"]
    lines += [f"# Vehicle: {vehicle}"] if vehicle else []
    lines += [f"# Version: {version}"] if version else []
    return "\n".join(lines + ["#", QGC_COLUMNS]) + "\n"


def _float32(v):
    import struct
    return struct.unpack("<f", struct.pack("<f", float(v)))[0]


def write_qgc(path, values, spec=None, vehicle=None, vehicle_id=1, component_id=1):
    """values ({name: value}) as a QGroundControl parameter file, whole or not at all: the
    one writer of the format in landtools (ulog2can --params-from-log, replay's
    inputs.params, landparam save)."""
    from .. import __version__
    spec = spec or spec_params()
    with outfile.replaced(path) as f:
        f.write(qgc_header("landd", vehicle, f"landtools {__version__}", vehicle_id))
        for name in sorted(values):
            t = spec.get(name, {}).get("type", "float")
            v = values[name]
            if t == "float":
                f.write(f"{vehicle_id}\t{component_id}\t{name}\t{_float32(v):.18f}\t{MAV_PARAM_TYPE_REAL32}\n")
            else:
                f.write(f"{vehicle_id}\t{component_id}\t{name}\t{int(round(v))}\t{MAV_PARAM_TYPE_INT32}\n")


class ParamsFileError(ValueError):
    """A parameter file that cannot be applied: "FILE:LINE: what"."""


def read_qgc(path, spec=None):
    """({name: value} of spec's parameters, [names the file holds that the spec does not
    know]) from a QGroundControl parameter file, checked as landd --params checks it
    (runtime/linux/params_file.c, cli.c): every line well formed, a value of the type the
    spec gives the parameter, no name twice, and a landd-crc32 line (landd --save-params)
    matching the bytes above it. Anything else raises ParamsFileError: nothing of a damaged
    file is applied."""
    import re
    import zlib
    spec = spec or spec_params()
    with open(path, "rb") as f:
        raw = f.read()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    values, unknown, seen, crc_line = {}, [], {}, None
    pos = 0
    for n, line in enumerate(raw.splitlines(keepends=True), 1):
        start, pos = pos, pos + len(line)
        text = line.decode("utf-8", "replace").rstrip("\r\n")

        def bad(why):
            return ParamsFileError(f"{path}:{n}: {why}")
        if text.startswith(CRC_TAG):
            hexd = text[len(CRC_TAG):].strip()
            if not re.fullmatch(r"[0-9A-Fa-f]{8}", hexd):
                raise bad(f"landd-crc32 takes 8 hex digits, not {hexd!r}")
            if int(hexd, 16) != zlib.crc32(raw[:start]):
                raise bad(f"landd-crc32 {hexd} does not match the lines above it: the file changed after landd "
                          "wrote it (after an edit by hand, delete this line)")
            crc_line = n
            continue
        if not text.strip() or text.startswith("#"):
            continue
        if crc_line is not None:
            raise bad(f"a parameter after the landd-crc32 line {crc_line} (two files joined?)")
        cells = text.split("\t")
        if len(cells) != 5:
            raise bad(f"expected 5 tab-separated fields (vehicle-id, component-id, name, value, type), "
                      f"found {len(cells)}")
        _, _, name, value, ptype = cells
        if not re.fullmatch(r"[A-Za-z0-9_]{1,16}", name):
            raise bad(f"{name!r} is not a parameter name (1-16 of A-Z, a-z, 0-9, _)")
        try:
            v = float(value)
            t = int(ptype)
        except ValueError:
            raise bad(f"{name}: value {value!r} or type {ptype!r} is not a number") from None
        if v != v or v in (float("inf"), float("-inf")) or not 1 <= t <= 10:
            raise bad(f"{name}: value {value} / type {ptype}: not a finite value of a MAVLink type 1-10")
        if name not in spec:
            unknown.append(name)     # a whole autopilot's export: most are not landd's
            continue
        if name in seen:
            raise bad(f"{name} given twice (first on line {seen[name]})")
        file_float, spec_float = t >= 9, spec[name].get("type", "float") == "float"
        if file_float != spec_float:
            raise bad(f"{name}: type {t} ({'a float' if file_float else 'an integer'}) but landd's {name} is "
                      f"{'a float (type 9)' if spec_float else 'an integer (type 6)'}")
        if not file_float and v != int(v):
            raise bad(f"{name}: value {value} has a fraction but type {t} is an integer type")
        seen[name] = n
        values[name] = v
    return values, unknown
