"""Output files the tools write, replaced whole or not at all (as build/replay's outputs,
tools/out_file.h): the text goes to a new temporary file beside the target, created
exclusively, and is renamed over it only when the block ends without an exception. An
error or Ctrl-C leaves what was there, and no temporary file (a SIGTERM, which Python
does not turn into an exception, leaves the temporary file too, but the target whole). A link to a regular
file replaces the file it names; "-" is standard output; a device or a FIFO (/dev/null, a
pipe) is written where it is."""
import contextlib
import os
import stat
import sys
import tempfile
from pathlib import Path
from typing import Iterator, TextIO, Union


@contextlib.contextmanager
def replaced(path: Union[str, Path]) -> Iterator[TextIO]:
    path = str(path)
    if path == "-":
        yield sys.stdout
        sys.stdout.flush()
        return
    try:
        in_place = not stat.S_ISREG(os.stat(path).st_mode)
    except FileNotFoundError:
        in_place = False
    if in_place:
        with open(path, "w") as f:
            yield f
        return
    target = os.path.realpath(path)
    folder, name = os.path.split(target)
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", dir=folder)  # O_EXCL: nothing there is followed
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)  # as open() would have made it, not mkstemp's 0600
        with os.fdopen(fd, "w") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
