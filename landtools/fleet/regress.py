"""Regression between two detectors: the same logs replayed under this tree and under a
reference (another spec revision or another params file); which flights' landed or disarm
timelines changed, by how much, the largest change first."""
import os

from ..px4log import agreement
from .names import shown

COMPARED = ("landed", "disarm_request")
PAIR_WINDOW_US = 60_000_000   # one transition of each side is the same event when this close


def diff_row(new, ref):
    """None when nothing changed, else {"size_ms", "shifts": [...], "added": [...], "removed": [...]}.
    A transition only one side has counts as the largest change (size None = 'appeared or vanished')."""
    if ("error" in new) != ("error" in ref):
        return {"size_ms": None, "shifts": [], "added": [], "removed": [],
                "status": f"reference: {ref.get('error', 'replayed')}; this tree: {new.get('error', 'replayed')}"}
    if "error" in new:
        return None
    shifts, added, removed = [], [], []
    for s in COMPARED:
        a = [tuple(x) for x in (ref.get("timeline") or {}).get(s, [])]
        b = [tuple(x) for x in (new.get("timeline") or {}).get(s, [])]
        pairs, missed, extra = agreement.match(a, b, window_us=PAIR_WINDOW_US)
        for ta, tb, v in pairs:
            if ta != tb:
                shifts.append({"state": s, "to": v, "ref_us": ta, "new_us": tb, "shift_ms": (tb - ta) / 1000.0})
        removed += [{"state": s, "to": v, "ref_us": t} for t, v in missed]
        added += [{"state": s, "to": v, "new_us": t} for t, v in extra]
    if not (shifts or added or removed):
        return None
    size = None if (added or removed) else max(abs(x["shift_ms"]) for x in shifts)
    shifts.sort(key=lambda x: -abs(x["shift_ms"]))
    return {"size_ms": size, "shifts": shifts, "added": added, "removed": removed}


def sort_key(item):
    """Largest first; an appeared or vanished transition (size None) before any shift."""
    name, ch = item
    return (0 if ch["size_ms"] is None else 1, -(ch["size_ms"] or 0.0), name)


def diff(new_rows, ref_rows):
    """[(name, change)] of the logs both runs have, the largest change first."""
    out = []
    for name in sorted(set(new_rows) & set(ref_rows)):
        ch = diff_row(new_rows[name], ref_rows[name])
        if ch is not None:
            out.append((name, ch))
    return sorted(out, key=sort_key)


def describe(ch):
    if "status" in ch:
        return ch["status"]
    parts = [f"{x['state']}->{x['to']} {x['shift_ms']:+.1f} ms" for x in ch["shifts"]]
    parts += [f"{x['state']}->{x['to']} only in the reference" for x in ch["removed"]]
    parts += [f"{x['state']}->{x['to']} only in this tree" for x in ch["added"]]
    return ", ".join(parts)


def side_by_side(ref_png, new_png, path, ref_label, new_label):
    """One PNG: the reference run's timeline left, this tree's right."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(20, 5.5))
    for ax, png, label in zip(axs, (ref_png, new_png), (ref_label, new_label)):
        ax.imshow(mpimg.imread(png))
        ax.set_title(shown(label), parse_math=False)   # a "$" in a name or REF is no TeX
        ax.axis("off")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def print_changes(changes, out, ref_label):
    print(f"regression against {ref_label}: {len(changes)} flight(s) whose landed or disarm timeline changed",
          file=out)
    for name, ch in changes:
        size = "appeared/vanished" if ch["size_ms"] is None else f"{ch['size_ms']:.1f} ms"
        print(f"  {shown(name)[:40]:40s} {size:>18s}  {shown(describe(ch))}", file=out)
