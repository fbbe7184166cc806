#!/usr/bin/env python3
"""build/firmware/replay: build/replay's offline run, with the firmware in QEMU as the node.

  replay [--vehicle NAME] [--param NAME=VALUE]... [--params FILE] [-o OUT.log] [--iface NAME]
         IN.log [IN2.log ...]

The configuration goes through build/firmware/replay-config (build/replay's own C code:
the same refusals, exit status 2) and reaches the firmware as the store blob it applies.
The input becomes one SLCAN stream: replay mode ("!R"), the configuration ("!V", "!B",
"!A"), "O", then every input frame behind the time it is stamped with ("@" + 16 hex µs,
when it changes): the firmware runs the backup steps due before it (node_loop_advance)
and steps as build/replay does. The stream is loaded into the board's memory
(firmware/replay_source.h says why not over the UART); the firmware sends each of its
frames over the UART behind the time of the step that sent it, and this writes them in
build/replay's format. The firmware ends with its counters and "!END".

Exit status as build/replay: 0, 1 on a bad input line (or a line the firmware refused),
2 on a usage or parameter error.
"""
import argparse
import os
import re
import struct
import subprocess
import sys
import tempfile

ROOT = "@ROOT@"
sys.path.insert(0, os.path.join(ROOT, "tools"))
from landtools.fwqemu import Firmware, FirmwareError  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
STREAM_ADDR = 0x21100000  # firmware/mps2_an386.ld __replay_start
STREAM_MAX = 0x00F00000 - 8
RUN_TIMEOUT_S = 600.0

# tools/replay.c parse_line: "(SEC.FRAC) IFACE ID#DATA" (ID: 3 hex standard, more extended).
_LINE = re.compile(r"\((\d+)\.(\d*)\)[ \t]*\S*[ \t]*([0-9A-Fa-f]+)#(.*)")


def parse_line(line):
    m = _LINE.search(line)
    if not m:
        return None
    sec, frac, cid, body = m.groups()
    t_us = int(sec) * 1_000_000 + int((frac[:6] + "000000")[:6])
    ext = len(cid) > 3
    body = body.rstrip("\r\n")
    if body.startswith("R"):
        return t_us, int(cid, 16), ext, True, b""
    pairs = len(body) // 2
    if pairs > 8 or not re.fullmatch(r"[0-9A-Fa-f]*", body[:2 * pairs]):
        return None
    return t_us, int(cid, 16), ext, False, bytes.fromhex(body[:2 * pairs])


def slcan_frame(can_id, ext, rtr, data):
    kind = ("R" if ext else "r") if rtr else ("T" if ext else "t")
    cid = f"{can_id:08X}" if ext else f"{can_id:03X}"
    return f"{kind}{cid}{len(data)}{data.hex().upper()}\r".encode()


def build_stream(vehicle, blob, inputs, err):
    """(stream bytes, frames, status): what the firmware reads; status 1 after a bad line."""
    out = [b"!R\r", f"!V{vehicle}\r".encode()]
    out += [f"!B{blob[i:i + 64]}\r".encode() for i in range(0, len(blob), 64)]
    if blob:
        out.append(b"!A\r")
    out.append(b"O\r")
    status, clock, frames = 0, None, 0
    for path in inputs:
        try:
            f = open(path)
        except OSError as e:
            print(f"replay: {path}: {e.strerror}", file=err)
            return None, 0, 1
        with f:
            for lineno, line in enumerate(f, 1):
                fr = parse_line(line)
                if fr is None:
                    if line[:1] not in ("#", "\n"):
                        print(f"replay: {path}:{lineno}: not a candump -l frame line", file=err)
                        status = 1
                    continue
                t_us, can_id, ext, rtr, data = fr
                if clock is not None and t_us < clock:
                    print(f"replay: {path}:{lineno}: time goes backwards ({t_us} < {clock})", file=err)
                    return b"".join(out), frames, 1
                if t_us != clock:
                    out.append(b"@%016X\r" % t_us)
                    clock = t_us
                out.append(slcan_frame(can_id, ext, rtr, data))
                frames += 1
    return b"".join(out), frames, status


def run_firmware(stream, out, iface, elf=None):
    """Runs the stream; returns (frames written, refusals, the firmware's counters)."""
    with tempfile.NamedTemporaryFile(prefix="landd-replay-", suffix=".bin") as tmp:
        tmp.write(struct.pack("<4sI", b"LDRP", len(stream)) + stream)
        tmp.flush()
        loader = f"loader,file={tmp.name},addr=0x{STREAM_ADDR:08X},force-raw=on"
        kw = {"elf": elf} if elf else {}
        with Firmware(extra=["-device", loader], **kw) as fw:
            stamp, written, refused, last_error, status = None, 0, [], None, {}
            while True:
                tok, term = fw.read_token(RUN_TIMEOUT_S)
                if term == b"\a":
                    refused.append(last_error or "refused")
                    last_error = None
                elif tok.startswith(b"@"):
                    stamp = int(tok[1:], 16)
                elif tok[:1] in (b"t", b"T", b"r", b"R"):
                    written += 1
                    if out is not None:
                        out.write(candump_line(stamp, iface, tok.decode()) + "\n")
                elif tok.startswith(b"!E "):
                    last_error = tok[3:].decode(errors="replace")
                elif tok.startswith(b"!S "):
                    status = dict(kv.split("=", 1) for kv in tok.decode()[3:].split())
                elif tok == b"!END":
                    return written, refused, status
                elif tok.startswith(b"!BOOT"):
                    raise FirmwareError(f"the firmware restarted during the replay: {tok.decode()}")


def candump_line(t, iface, tok):
    """An SLCAN frame as tools/replay.c writes it: "(SEC.USEC) IFACE %03X#DATA"."""
    ext = tok[0] in "TR"
    n = 8 if ext else 3
    can_id, dlc = int(tok[1:1 + n], 16), int(tok[1 + n], 16)
    body = "R" if tok[0] in "rR" else tok[2 + n:2 + n + 2 * dlc]
    return f"({t // 1_000_000}.{t % 1_000_000:06d}) {iface} {can_id:03X}#{body}"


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

    cfg_cmd = [os.path.join(HERE, "replay-config")]
    if a.vehicle:
        cfg_cmd += ["--vehicle", a.vehicle]
    if a.params:
        cfg_cmd += ["--params", a.params]
    for p in a.param:
        cfg_cmd += ["--param", p]
    cfg = subprocess.run(cfg_cmd, capture_output=True, text=True)
    sys.stderr.write(cfg.stderr)
    if cfg.returncode != 0:
        return cfg.returncode
    vehicle, blob = (cfg.stdout.split("\n") + ["", ""])[:2]

    stream, frames, status = build_stream(vehicle, blob, a.inputs, sys.stderr)
    if stream is None:
        return status
    if len(stream) > STREAM_MAX:
        print(f"replay: {len(stream)} bytes of input: more than the firmware's replay area", file=sys.stderr)
        return 1
    out = None
    try:
        if a.out is not None:
            out = sys.stdout if a.out == "-" else open(a.out, "w")
        written, refused, st = run_firmware(stream, out, a.iface, a.elf)
    except (FirmwareError, OSError) as e:
        print(f"replay: {e}", file=sys.stderr)
        return 1
    finally:
        if out is not None and out is not sys.stdout:
            out.close()
    if refused:
        # replay-config checked the configuration with build/replay's code: a refusal here
        # means the firmware and that code disagree (or a line was damaged), not a user error.
        print(f"replay: the firmware refused {len(refused)} line(s), the first: {refused[0]}", file=sys.stderr)
        status = 1
    print(f"replay (firmware): vehicle {vehicle}: {frames} frames, {written} sent; firmware: "
          + " ".join(f"{k}={st.get(k)}" for k in ("frames", "tx", "tx_failed", "refused", "reset")), file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
