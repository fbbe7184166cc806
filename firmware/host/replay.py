#!/usr/bin/env python3
"""build/firmware/replay: build/replay's offline run, with the firmware in QEMU as the node.

  replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log] [--iface NAME]
         IN.log [IN2.log ...]

Everything before the firmware runs is build/firmware/replay-prep, build/replay's own C
code (firmware/host/replay_prep.c): the configuration (same refusals, exit status 2) and the
logs (same strict reading: a bad line is reported and skipped, exit status 1) become one
SLCAN stream - replay mode, the configuration as a store blob, "O", every frame behind its
time ("@" + 16 hex µs). QEMU loads the stream into the board's memory (firmware/replay_source.h
says why not over the UART); the firmware runs the backup steps due before each frame
(node_loop_advance) and steps as build/replay does, and sends each of its frames over the
UART behind the time of the step that sent it. This writes them in build/replay's format.
The firmware ends with its counters and "!END".

Exit status as build/replay: 0, 1 on a bad input line (or a line the firmware refused, or
QEMU failing), 2 on a usage or parameter error.
"""
import argparse
import contextlib
import os
import subprocess
import sys
import tempfile

# build/firmware/replay runs this with the clone that built it first on PYTHONPATH
# (mk/firmware.mk): that clone's landtools, not an installed one.
from landtools import outfile
from landtools.fwqemu import FirmwareError, run_stream

HERE = os.path.dirname(os.path.abspath(__file__))
RUN_TIMEOUT_S = 600.0


def prepare(stream_path, config_args, inputs, prep=None):
    """Runs replay-prep; returns (exit status, frames in the stream). Its messages go to stderr."""
    r = subprocess.run([prep or os.path.join(HERE, "replay-prep"), "--stream", stream_path] + config_args + inputs,
                       stdout=subprocess.PIPE, text=True)
    words = r.stdout.split()
    frames = int(words[words.index("frames") + 1]) if "frames" in words else 0
    return r.returncode, frames


def main(argv=None):
    ap = argparse.ArgumentParser(prog="replay")
    ap.add_argument("--vehicle")
    ap.add_argument("--param", action="append", default=[])
    ap.add_argument("--params")
    ap.add_argument("-o", dest="out")
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--elf", default=None, help=argparse.SUPPRESS)
    ap.add_argument("inputs", nargs="+")
    try:
        a = ap.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    config = (["--vehicle", a.vehicle] if a.vehicle else []) + (["--params", a.params] if a.params else [])
    for p in a.param:
        config += ["--param", p]
    if a.out not in (None, "-") and any(os.path.exists(a.out) and os.path.samefile(a.out, i) for i in a.inputs
                                        if os.path.exists(i)):
        print(f"replay: {a.out} is an input and an output: refused (it would be truncated)", file=sys.stderr)
        return 2

    with tempfile.TemporaryDirectory(prefix="landd-replay-") as tmp:
        stream = os.path.join(tmp, "stream.bin")
        status, frames = prepare(stream, config, a.inputs)
        if status not in (0, 1) or not os.path.exists(stream):
            return status or 1
        try:
            # The output replaces its file only once the firmware has run the whole stream
            # (landtools/outfile.py): a failure leaves what was there.
            with (outfile.replaced(a.out) if a.out is not None else contextlib.nullcontext()) as out:
                # The image make built beside this script (whatever BUILD was), unless told otherwise.
                written, refused, st = run_stream(stream, out, a.iface, a.elf or os.path.join(HERE, "landd-fw-test.elf"),
                                                  RUN_TIMEOUT_S)
        except (FirmwareError, OSError) as e:
            print(f"replay: {e}", file=sys.stderr)
            return 1
    if refused:
        # replay-prep checked the configuration with build/replay's code: a refusal here
        # means the firmware and that code disagree (or a line was damaged), not a user error.
        print(f"replay: the firmware refused {len(refused)} line(s), the first: {refused[0]}", file=sys.stderr)
        status = 1
    print(f"replay (firmware): {frames} frames, {written} sent; firmware: "
          + " ".join(f"{k}={st.get(k)}" for k in ("frames", "tx", "tx_failed", "refused", "reset")), file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
