"""Running replay_one over many logs: on this machine (forked workers with a deadline each), or
on an existing Dask cluster. Both hand back the same rows, keyed by log name; the logs are
(name, path) pairs (names.find), or paths, each then named by its file name.

Locally each log gets its own forked process (cheap: the parent has imported everything) in
its own process group, so a log that hangs anywhere — in pyulog, the conversion or the
harness — is killed with all it started when its deadline passes, and its row says so; the
run goes on with the next log. ProcessPoolExecutor cannot kill one hung task without breaking
the pool, hence this small scheduler."""
import multiprocessing
import multiprocessing.connection
import os
import signal
import time

from .worker import log_name, replay_one, store

POLL_S = 0.2


def _named(logs):
    return [x if isinstance(x, tuple) else (log_name(x), x) for x in logs]


def _child(conn, name, path, settings):
    os.setpgid(0, 0)   # the harness joins this group: one kill ends both
    try:
        conn.send(replay_one(path, settings, name))
    finally:
        conn.close()


def _timeout_row(name, path, settings, why):
    row = {"name": name, "log": os.path.abspath(path), "error": why, "timed_out": True,
           "reused": False}
    store(row, settings)
    return row


def run_local(paths, settings, jobs=None, timeout=None, on_row=None):
    """{name: row}. jobs: processes at once (default: all cores); timeout: seconds per log."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401  (imported once here, not in every forked child)
    from . import worker
    worker._encoders(settings)
    ctx = multiprocessing.get_context("fork")
    jobs = max(1, jobs or os.cpu_count() or 1)
    todo = _named(paths)
    running = {}   # conn -> (process, (name, path), deadline)
    rows = {}

    def finish(path, row):
        rows[row["name"]] = row
        if on_row:
            on_row(row)

    while todo or running:
        while todo and len(running) < jobs:
            p = todo.pop(0)
            a, b = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_child, args=(b, *p, settings), daemon=True)
            proc.start()
            b.close()
            running[a] = (proc, p, time.monotonic() + timeout if timeout else None)
        for conn in multiprocessing.connection.wait(list(running), timeout=POLL_S):
            proc, p, _ = running.pop(conn)
            try:
                row = conn.recv()
            except (EOFError, OSError):
                proc.join(5)
                row = _timeout_row(*p, settings, f"worker died (exit {proc.exitcode})")
                row.pop("timed_out")
            conn.close()
            proc.join()
            finish(p, row)
        now = time.monotonic()
        for conn, (proc, p, deadline) in list(running.items()):
            if deadline is not None and now > deadline:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except OSError:   # killed before it had made its group
                    proc.kill()
                proc.join()
                conn.close()
                del running[conn]
                finish(p, _timeout_row(*p, settings, f"timed out: over {timeout:g} s"))
    return rows


def run_dask(paths, settings, address, on_row=None):
    """The same rows from the workers of the Dask scheduler at address (tcp://host:8786); the
    logs, the harness and OUT must be at the same paths on the workers. The harness's own
    timeout bounds each log there (a worker thread cannot be killed from outside)."""
    from distributed import Client, as_completed
    rows = {}
    with Client(address) as client:
        logs = _named(paths)
        # keyword arguments of map go to every task alike: the names go by position
        futs = client.map(replay_one, [p for _, p in logs], [settings] * len(logs), [n for n, _ in logs], pure=False)
        path_of = {f.key: p for f, p in zip(futs, logs)}
        for fut in as_completed(futs):
            try:
                row = fut.result()
            except Exception as e:   # the worker itself was lost
                n, p = path_of[fut.key]
                row = {"name": n, "log": os.path.abspath(p), "reused": False,
                       "error": f"dask: {type(e).__name__}: {e}".splitlines()[0]}
            rows[row["name"]] = row
            if on_row:
                on_row(row)
    return rows
