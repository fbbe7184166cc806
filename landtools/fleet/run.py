"""`landtools replay --jobs N|--dask ADDR [--timeout S] [--no-resume] [--against REF] [--html FILE]`:
the fleet path of landtools replay (commands/replay.py hands its parsed options here).

Each log is replayed on its own (fresh detector state, unlike the sequential path, which
chains logs of one boot) by worker.replay_one, in parallel; results are
OUT/logs/<name>/row.json (reused by a later run whose inputs did not change), results.json
(keyed by log name; a failed log has "error") and the table on stdout."""
import json
import os
import subprocess
import sys

from .. import outfile
from . import against as against_mod, names, pool, regress, settings as settings_mod, table
from .progress import Progress


def _run_rows(paths, s, a, label=""):
    prog = Progress(len(paths))
    if label:
        print(f"landtools replay: {label}", file=sys.stderr)
    if a.dask:
        return pool.run_dask(paths, s, a.dask, on_row=prog.update)
    return pool.run_local(paths, s, jobs=a.jobs or None, timeout=a.timeout, on_row=prog.update)


def main(a, paths, root):
    """paths: the run's (name, path) pairs (names.find), no name twice."""
    ref = None
    if a.against:   # first: a REF that is neither a file nor a revision costs no replay
        try:
            ref = against_mod.reference(a.against, root, a.out)
        except (against_mod.AgainstError, subprocess.CalledProcessError) as e:
            print(f"landtools replay: {e}", file=sys.stderr)
            return 2
    s = settings_mod.make(a.out, a.replay, a.dbc, a.spec, cadence=a.cadence, hz=a.hz, interp=a.interp,
                          no_png=a.no_png and not a.against,   # a change's side-by-side needs both PNGs
                          timeout=a.timeout, resume=not a.no_resume, params=a.params, transport=a.transport)
    rows = _run_rows(paths, s, a, "this tree" if a.against else "")
    changes, ref_label = None, None
    if ref is not None:
        ref_label = ref.pop("label")
        rs = settings_mod.make(os.path.join(a.out, "against"), ref.get("replay", a.replay), ref.get("dbc", a.dbc),
                               ref.get("spec", a.spec), cadence=a.cadence, hz=a.hz, interp=a.interp,
                               no_png=False, timeout=a.timeout, params_file=ref.get("params_file"),
                               resume=not a.no_resume, params=a.params, transport=a.transport)
        ref_rows = _run_rows(paths, rs, a, f"reference: {ref_label}")
        changes = regress.diff(rows, ref_rows)
        for name, ch in changes:
            rows[name]["change"] = ch
            n, r = rows[name], ref_rows[name]
            if n.get("png") and r.get("png"):
                ch["png"] = regress.side_by_side(r["png"], n["png"], os.path.join(names.folder(a.out, name),
                                                                                  "change.png"),
                                                 f"reference: {ref_label}", "this tree")
    table.print_table(rows, sys.stdout)
    if changes is not None:
        regress.print_changes(changes, sys.stdout, ref_label)
        with outfile.replaced(os.path.join(a.out, "regression.json")) as f:
            json.dump({"against": ref_label, "changed": [{"name": n, **ch} for n, ch in changes]}, f, indent=1)
    if a.json:
        with outfile.replaced(a.json) as f:
            json.dump(dict(sorted(rows.items())), f, indent=1, sort_keys=True)
    if a.html:
        from . import html
        html.write(a.html, rows, changes=changes, against=ref_label)
        print(f"landtools replay: report {a.html}", file=sys.stderr)
    # as the sequential path: a harness that failed or hung (or a lost Dask task) is a failure
    # of the run; a log that cannot be replayed (damaged, nothing to compare with) is only its row
    bad = [n for n, r in rows.items() if r.get("error", "").startswith(("offline harness", "timed out", "dask:"))]
    return 1 if bad else 0
