#!/usr/bin/env python3
"""A copy of spec/ without param_protocol.secure: the spec of the build without the secured
sets' code (bench/secure/run's flash row; LANDD_SECURE_SETS=0, runtime/node/param_secure.h).

  spec_without_secure.py SPEC_DIR OUT_DIR

The block is cut as text (its `secure:` line under param_protocol and the lines indented
below it), so the rest of frames.yaml stays byte for byte what the shipped build uses."""
import shutil
import sys
from pathlib import Path


def strip_secure(text: str, where: str) -> str:
    lines = text.splitlines(keepends=True)
    out, in_pp, cut, found = [], False, None, False
    for line in lines:
        body = line.rstrip("\n")
        indent = len(body) - len(body.lstrip(" "))
        if cut is not None:
            if body.strip() == "" or indent > cut:
                continue
            cut = None
        if indent == 0 and body.strip():
            in_pp = body.startswith("param_protocol:")
        if in_pp and indent > 0 and body.lstrip().startswith("secure:"):
            cut, found = indent, True
            continue
        out.append(line)
    if not found:
        raise SystemExit(f"{where}: no param_protocol.secure block to leave out")
    return "".join(out)


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: spec_without_secure.py SPEC_DIR OUT_DIR")
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(src, dst)
    frames = dst / "frames.yaml"
    frames.write_text(strip_secure(frames.read_text(), str(src / "frames.yaml")))


if __name__ == "__main__":
    main()
