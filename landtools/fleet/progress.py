"""Progress of a fleet run on stderr: a bar redrawn in place on a terminal, else one line per
finished log (what a CI log or a pipe can keep)."""
import sys
import time

from .names import shown


class Progress:
    def __init__(self, total, stream=None, tty=None):
        self.total, self.done, self.failed, self.reused = total, 0, 0, 0
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.t0 = time.monotonic()

    def update(self, row):
        self.done += 1
        self.failed += "error" in row
        self.reused += bool(row.get("reused")) and "error" not in row   # a stored failure is a failure
        if self.tty:
            self._bar(shown(row["name"]))
        else:
            what = ("reused" if row.get("reused") else "replayed") if "error" not in row else f"error: {row['error']}"
            print(f"landtools replay: [{self.done}/{self.total}] {shown(row['name'])}: {shown(what)}", file=self.stream,
                  flush=True)

    def _bar(self, name):
        width = 30
        frac = self.done / self.total if self.total else 1.0
        fill = int(round(width * frac))
        el = time.monotonic() - self.t0
        eta = el / self.done * (self.total - self.done) if self.done else 0.0
        text = (f"\r[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} "
                f"{self.failed} failed {self.reused} reused {el:5.0f}s eta {eta:5.0f}s {name[:30]:30s}")
        self.stream.write(text)
        if self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()
