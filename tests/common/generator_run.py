"""`python3 -m generator ARGS` as the tests run it, hundreds of times per suite.

Each run is its own process, as the CLI is: exit code, stdout and stderr are the process's,
and nothing it does reaches the test's process. But a fresh interpreter spends more time
starting Python and importing the generator (jinja2, yaml, the model) than checking a broken
spec, so the process is forked from this one, where the generator is imported once. Where
fork is missing, or LANDD_GENERATOR_SPAWN=1 asks for it, a real `python3 -m generator` runs
(tests/generator/test_output.py always checks that entry point itself)."""
import os
import signal
import subprocess
import sys
import tempfile
import time
import traceback

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SPAWN = not hasattr(os, "fork") or os.environ.get("LANDD_GENERATOR_SPAWN") == "1"
POLL_S = 0.005


def run(args, timeout=None):
    """subprocess.CompletedProcess of the generator on ARGS (text), from the checkout's root."""
    argv = [str(a) for a in args]
    if SPAWN:
        return subprocess.run([sys.executable, "-m", "generator", *argv], cwd=ROOT,
                              capture_output=True, text=True, timeout=timeout)
    from generator.__main__ import main  # imported once, before the fork: the point of forking
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _child(main, argv, out, err)
        code = _wait(pid, timeout, argv)
        out.seek(0)
        err.seek(0)
        return subprocess.CompletedProcess(["python3", "-m", "generator", *argv], code,
                                           out.read().decode(errors="replace"),
                                           err.read().decode(errors="replace"))


def _child(main, argv, out, err):
    """Runs in the forked process and never returns: the interpreter's own end (exit code of
    main, 2 for a usage error, 1 and a traceback for an uncaught exception), on fresh stdio."""
    code = 1
    try:
        os.chdir(ROOT)
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        sys.stdout = open(1, "w", closefd=False)
        sys.stderr = open(2, "w", closefd=False)
        # The test's own frames are below this one; a fresh interpreter would not have them,
        # so the generator gets the recursion depth it has when started on its own.
        sys.setrecursionlimit(sys.getrecursionlimit() + _depth())
        try:
            code = main(argv)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            if not isinstance(e.code, (int, type(None))):
                print(e.code, file=sys.stderr)
        except BaseException:  # the interpreter's behaviour on an uncaught exception
            traceback.print_exc()
            code = 1
        code = 0 if code is None else code
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code & 0xFF)


def _depth():
    frame, n = sys._getframe(), 0
    while frame is not None:
        frame, n = frame.f_back, n + 1
    return n


def _wait(pid, timeout, argv):
    deadline = None if timeout is None else time.monotonic() + timeout
    while True:
        done, status = os.waitpid(pid, 0 if deadline is None else os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        if time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise subprocess.TimeoutExpired(["python3", "-m", "generator", *argv], timeout)
        time.sleep(POLL_S)
