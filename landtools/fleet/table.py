"""The fleet run's table on stdout: one row per log, failures with their one-line reason, then
a summary. Rows are worker.replay_one's dicts. Names and reasons are shown escaped
(names.shown): a log's name may hold a newline or a terminal escape."""
from .names import shown


def generation(row):
    """The table a row belongs in: its PX4 release (major.minor) and vehicle."""
    m = row.get("meta") or {}
    v = str(m.get("px4_version") or "unknown")
    parts = v.lstrip("v").split(".")
    rel = ".".join(parts[:2]) if len(parts) >= 2 and parts[0].isdigit() else v
    return f"PX4 {rel} / {m.get('vehicle') or 'no vehicle'}"


def landed(row):
    return (row.get("offline") or {}).get("states", {}).get("landed")


def warnings(row):
    """The conversion's warnings (inputs the log left empty for much of the flight)."""
    w = (row.get("meta") or {}).get("warnings")
    return [x for x in w if isinstance(x, str)] if isinstance(w, list) else []


def summary_cells(row):
    ld = landed(row)
    if ld is None:
        return None
    offs = [m["offset_ms"] for m in ld["matched"]]
    return {"agree": ld["agree"], "px4": len(ld["px4_transitions"]), "ours": len(ld["our_transitions"]),
            "matched": len(ld["matched"]), "worst_ms": max((abs(x) for x in offs), default=None)}


def print_table(rows, out):
    hdr = f"{'log':40s} {'generation':24s} {'landed %':>8s} {'px4/ours/match':>14s} {'worst ms':>8s}  status"
    print(hdr, file=out)
    print("-" * len(hdr), file=out)
    agrees = []
    for name in sorted(rows):
        r = rows[name]
        c = summary_cells(r)
        if "error" in r or c is None:
            print(f"{shown(name)[:40]:40s} {'-':24s} {'-':>8s} {'-':>14s} {'-':>8s}  "
                  f"error: {shown(r.get('error', 'no result'))}", file=out)
            continue
        agrees.append(c["agree"])
        worst = f"{c['worst_ms']:8.1f}" if c["worst_ms"] is not None else f"{'-':>8s}"
        tr = f"{c['px4']}/{c['ours']}/{c['matched']}"
        print(f"{shown(name)[:40]:40s} {shown(generation(r))[:24]:24s} {100 * c['agree']:8.2f} {tr:>14s} {worst}  "
              f"{'reused' if r.get('reused') else 'replayed'}", file=out)
        for w in warnings(r):   # an input the log lacks: the figure's cause, beside it
            print(f"{'':40s} warning: {shown(w)}", file=out)
        if r.get("params_file"):
            print(f"{'':40s} parameters: the log's own, with those of {shown(r['params_file'])} over them", file=out)
    print("-" * len(hdr), file=out)
    failed = sum(1 for r in rows.values() if "error" in r)
    # a stored failure reused is a failure, counted once, there
    reused = sum(1 for r in rows.values() if r.get("reused") and "error" not in r)
    mean = f"{100 * sum(agrees) / len(agrees):.2f}%" if agrees else "-"
    print(f"fleet: {len(rows)} logs, {len(rows) - failed} replayed ({reused} reused from a previous run), "
          f"{failed} failed; landed agreement mean {mean}", file=out)
