"""Output files the tools write, replaced whole or not at all (as build/replay's outputs,
tools/out_file.h): the text goes to a new temporary file beside the target, created
exclusively, and is renamed over it only when the block ends without an exception. An
error, Ctrl-C or a SIGTERM leaves what was there, and no temporary file. A link to a
regular file replaces the file it names; "-" is standard output; a device or a FIFO
(/dev/null, a pipe) is written where it is."""
import contextlib
import os
import signal
import stat
import sys
import tempfile
import threading
from pathlib import Path
from typing import IO, Iterator, Union

TMP_LETTERS = 8   # what tempfile.mkstemp adds after the prefix


@contextlib.contextmanager
def _sigterm_as_exit() -> Iterator[None]:
    """While a file is being replaced, SIGTERM ends the process by SystemExit, so that the
    temporary file is removed on the way out; Python's default would die on the spot and
    leave it. Only where SIGTERM has its default (a tool's own handler is kept), and only
    in the main thread, which alone may set handlers."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def on_term(signum, _frame):
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextlib.contextmanager
def replaced(path: Union[str, Path], binary: bool = False) -> Iterator[IO]:
    path = str(path)
    mode = "wb" if binary else "w"
    if path == "-":
        out = sys.stdout.buffer if binary else sys.stdout
        yield out
        out.flush()
        return
    try:
        in_place = not stat.S_ISREG(os.stat(path).st_mode)
    except FileNotFoundError:
        in_place = False
    if in_place:
        with open(path, mode) as f:
            yield f
        return
    with _sigterm_as_exit():
        yield from _via_temporary(path, mode)


def _via_temporary(asked: str, mode: str) -> Iterator[IO]:
    target = os.path.realpath(asked)
    folder, name = os.path.split(target)
    # "." + name + "." + mkstemp's 8 letters must fit in one name: a legal long name is cut
    # short in the temporary one rather than refused.
    try:
        name_max = os.pathconf(folder or ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    short = os.fsdecode(os.fsencode(name)[:max(1, name_max - 2 - TMP_LETTERS)])
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{short}.", dir=folder)  # O_EXCL: nothing there is followed
    except OSError as e:
        # Named by the file asked for, not by the hidden temporary one.
        raise type(e)(e.errno, e.strerror, asked) from None
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)  # as open() would have made it, not mkstemp's 0600
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def replaced_path(path: Union[str, Path]) -> Iterator[str]:
    """For a writer that opens its file by name (python-can's can.Logger): a fresh temporary
    path beside path, with its suffix (the writer picks its format by it), renamed over
    path when the block ends without an exception, removed otherwise."""
    asked = str(path)
    target = os.path.realpath(asked)
    folder, name = os.path.split(target)
    with _sigterm_as_exit():
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=os.path.splitext(name)[1], dir=folder)
        except OSError as e:
            raise type(e)(e.errno, e.strerror, asked) from None
        os.close(fd)
        try:
            yield tmp
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(tmp, 0o666 & ~mask)
            os.replace(tmp, target)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise


def fsync_path(path: str) -> None:
    """What a writer closed by name is on the disk before it is renamed into place."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
