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


def write_qgc(path, values, spec=None, vehicle_id=1, component_id=1):
    """A QGroundControl parameter file (what landd --params reads)."""
    spec = spec or spec_params()
    with outfile.replaced(path) as f:
        f.write("# Onboard parameters for Vehicle 1 (landd detector parameters taken from a PX4 log)\n")
        f.write("# Vehicle-Id Component-Id Name Value Type\n")
        for name in sorted(values):
            t = spec.get(name, {}).get("type", "float")
            v = values[name]
            if t == "float":
                f.write(f"{vehicle_id}\t{component_id}\t{name}\t{v:.9g}\t9\n")
            else:
                f.write(f"{vehicle_id}\t{component_id}\t{name}\t{int(round(v))}\t6\n")
